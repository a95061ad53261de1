//! Text in PNGs set as the SVGs set it: a drawing backend that wraps
//! another (the bitmap one) and draws text itself with `ab_glyph`.
//!
//! plotters' own ab_glyph text drops each glyph's left side bearing and
//! rounds every pen position down to a whole pixel (so "0.1" kerns as
//! "0 .1" and narrow glyphs crowd), scales the em to 0.86 of the font size
//! (the SVG's text is 16 % larger), and spreads a decimal point over four
//! pale pixels. Here glyphs sit at their true sub-pixel advances (with
//! kerning) on a baseline snapped to a whole pixel, the em is the font size
//! as in the SVG (`font-size` px), the baseline sits where the SVG's `dy`
//! puts it, and coverage is lifted by a gamma of 0.7 so thin strokes and
//! points read as dark as in a browser's rendering of the SVG.

use ab_glyph::{Font, FontRef, PxScale, ScaleFont, point};
use plotters::prelude::DrawingBackend;
use plotters_backend::text_anchor::{HPos, VPos};
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingErrorKind, FontStyle,
};

/// Coverage exponent: below 1 darkens partly covered pixels.
const GAMMA: f32 = 0.7;
/// DejaVu Sans's x-height over its em (1120/2048), for the SVG's `0.5ex`.
const X_HEIGHT_EM: f32 = 0.547;
/// The SVG's baseline below a top-anchored point, em (plotters' `dy="0.76em"`).
const TOP_BASELINE_EM: f32 = 0.76;

/// A backend whose text is drawn by [`PngText::draw_text`]; everything
/// else goes to the wrapped backend.
pub struct PngText<B> {
    inner: B,
    regular: FontRef<'static>,
    bold: FontRef<'static>,
}

impl<B: DrawingBackend> PngText<B> {
    /// Wraps `inner`, with the embedded DejaVu Sans faces; `None` if they
    /// do not parse (they are the `dejavu` crate's TTFs: never).
    pub fn new(inner: B) -> Option<Self> {
        Some(Self {
            inner,
            regular: FontRef::try_from_slice(dejavu::sans::regular()).ok()?,
            bold: FontRef::try_from_slice(dejavu::sans::bold()).ok()?,
        })
    }

    /// The face and scale of a style: the em is `size` pixels.
    fn face<S: BackendTextStyle>(&self, style: &S) -> (&FontRef<'static>, PxScale) {
        let f = match style.style() {
            FontStyle::Bold => &self.bold,
            _ => &self.regular,
        };
        let em = style.size() as f32;
        let units = f.units_per_em().unwrap_or(2048.0);
        (f, PxScale::from(em * f.height_unscaled() / units))
    }
}

/// The advance width of `text`, pixels, with kerning.
fn advance<F: Font, S: ScaleFont<F>>(font: &S, text: &str) -> f32 {
    let mut w = 0.0;
    let mut prev = None;
    for c in text.chars() {
        let g = font.glyph_id(c);
        if let Some(p) = prev {
            w += font.kern(p, g);
        }
        w += font.h_advance(g);
        prev = Some(g);
    }
    w
}

impl<B: DrawingBackend> DrawingBackend for PngText<B> {
    type ErrorType = B::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.inner.get_size()
    }
    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.ensure_prepared()
    }
    fn present(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.present()
    }
    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        color: BackendColor,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_pixel(point, color)
    }
    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_line(from, to, style)
    }
    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_rect(upper_left, bottom_right, style, fill)
    }
    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_path(path, style)
    }
    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_circle(center, radius, style, fill)
    }
    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.fill_polygon(vert, style)
    }
    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        size: (u32, u32),
        src: &[u8],
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.blit_bitmap(pos, size, src)
    }

    fn estimate_text_size<S: BackendTextStyle>(
        &self,
        text: &str,
        style: &S,
    ) -> Result<(u32, u32), DrawingErrorKind<Self::ErrorType>> {
        let (f, scale) = self.face(style);
        let font = f.as_scaled(scale);
        let h = font.ascent() - font.descent();
        Ok((advance(&font, text).ceil() as u32, h.ceil() as u32))
    }

    fn draw_text<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        let color = style.color();
        if color.alpha == 0.0 {
            return Ok(());
        }
        let (f, scale) = self.face(style);
        let font = f.as_scaled(scale);
        let em = style.size() as f32;
        let width = advance(&font, text);
        let x0 = match style.anchor().h_pos {
            HPos::Left => 0.0,
            HPos::Center => -0.5 * width,
            HPos::Right => -width,
        };
        // The baseline where the SVG backend's `dy` puts it, on a whole pixel.
        let baseline = match style.anchor().v_pos {
            VPos::Top => TOP_BASELINE_EM * em,
            VPos::Center => 0.5 * X_HEIGHT_EM * em,
            VPos::Bottom => -0.5 * X_HEIGHT_EM * em,
        }
        .round();
        let trans = style.transform();
        let (w, h) = self.inner.get_size();
        let mut pixels: Vec<(i32, i32, f32)> = Vec::new();
        let mut pen = x0;
        let mut prev = None;
        for c in text.chars() {
            let id = font.glyph_id(c);
            if let Some(p) = prev {
                pen += font.kern(p, id);
            }
            prev = Some(id);
            let glyph = id.with_scale_and_position(scale, point(pen, baseline));
            pen += font.h_advance(id);
            if let Some(q) = f.outline_glyph(glyph) {
                let b = q.px_bounds();
                let (bx, by) = (b.min.x as i32, b.min.y as i32);
                q.draw(|x, y, cov| {
                    if cov > 0.0 {
                        pixels.push((bx + x as i32, by + y as i32, cov.min(1.0).powf(GAMMA)));
                    }
                });
            }
        }
        for (x, y, cov) in pixels {
            let (dx, dy) = trans.transform(x, y);
            let (px, py) = (pos.0 + dx, pos.1 + dy);
            if px >= 0 && py >= 0 && (px as u32) < w && (py as u32) < h {
                self.inner.draw_pixel(
                    (px, py),
                    BackendColor {
                        alpha: color.alpha * f64::from(cov),
                        rgb: color.rgb,
                    },
                )?;
            }
        }
        Ok(())
    }
}
