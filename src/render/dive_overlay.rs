//! The glider's dives over a currents map (`currents --logs`): the map's
//! colours and black arrows are the forecast corrected by the dives; over
//! them, the raw forecast's arrows in grey at the same nodes and each
//! dive's measured DAC as an orange arrow at its mean place, all on the
//! map's one scale (the colour bar's top drawn 0.9 of the arrow spacing),
//! with a key. Kept apart from `current_map` (which draws the field) so
//! the two change independently.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::RenderError;
use super::current_map::{DacMap, map_chart, map_frame};
use super::plot::Drawing;

/// What the overlay adds to the map.
#[derive(Debug, Clone)]
pub struct DiveOverlay {
    /// The raw forecast's DAC at the map's nodes, (east, north) m/s,
    /// row-major like the map's cells (`None` on land or outside).
    pub forecast_mps: Vec<Option<(f64, f64)>>,
    /// Each dive with a measured DAC: (x, y) in the map's units and
    /// (east, north) m/s.
    pub dives: Vec<((f64, f64), (f64, f64))>,
    /// The key's lines, top to bottom.
    pub key: Vec<String>,
}

/// A currents map with the dives over it.
#[derive(Debug, Clone)]
pub struct OverlaidMap {
    /// The map (the corrected field).
    pub map: DacMap,
    /// The dives and the raw forecast.
    pub overlay: DiveOverlay,
}

/// An arrow from `at` for a current (east, north): `len` y units for
/// `vmax`, x units shrunk by `kx` (the cosine of the latitude for degrees);
/// the shaft and two head strokes at 25 degrees.
fn arrow(at: (f64, f64), c: (f64, f64), vmax: f64, len: f64, kx: f64) -> [Vec<(f64, f64)>; 3] {
    let (ux, uy) = (c.0 / vmax * len, c.1 / vmax * len);
    let tip = (at.0 + ux / kx, at.1 + uy);
    let h = 0.35 * ux.hypot(uy);
    let ang = uy.atan2(ux);
    let head = |d: f64| {
        vec![
            tip,
            (
                tip.0 + h * (ang + d).cos() / kx,
                tip.1 + h * (ang + d).sin(),
            ),
        ]
    };
    [vec![at, tip], head(2.7), head(-2.7)]
}

impl OverlaidMap {
    /// Height of the key's band below the map, px: a line per key entry.
    fn key_band_px(&self) -> u32 {
        match self.overlay.key.len() {
            0 => 0,
            n => 18 * n as u32 + 12,
        }
    }
}

impl Drawing for OverlaidMap {
    fn size_px(&self) -> (u32, u32) {
        let (w, h) = self.map.size_px();
        (w, h + self.key_band_px())
    }
    fn render<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), RenderError> {
        // The map at its own size (true aspect), the key in a band below it,
        // so the key never covers a dive or the field.
        let (root, band) = root.split_vertically(self.map.size_px().1);
        let root = &root;
        self.map.render(root)?;
        let e = RenderError::draw::<DB::ErrorType>;
        let (area, xr, yr, vmax) = map_frame(&self.map, root);
        let mut chart = map_chart(&area, xr, yr).map_err(e)?;
        let m = &self.map;
        let (nx, ny) = (m.xs.len(), m.ys.len());
        let kx = if m.geographic {
            (0.5 * (m.ys[0] + m.ys[ny - 1]))
                .to_radians()
                .cos()
                .max(0.05)
        } else {
            1.0
        };
        // The map's own arrow spacing (its stride of about 22 arrows).
        let stride = (nx.max(ny) / 22).max(1);
        let dy = if ny > 1 {
            (m.ys[ny - 1] - m.ys[0]) / (ny - 1) as f64
        } else {
            1.0
        };
        let len = 0.9 * dy * stride as f64;
        let grey = RGBColor(150, 150, 150);
        let orange = RGBColor(255, 140, 0);
        let mut raw = Vec::new();
        for i in (0..ny).step_by(stride) {
            for j in (0..nx).step_by(stride) {
                if let Some(Some(c)) = self.overlay.forecast_mps.get(i * nx + j) {
                    raw.extend(arrow((m.xs[j], m.ys[i]), *c, vmax, len, kx));
                }
            }
        }
        chart
            .draw_series(
                raw.into_iter()
                    .map(|l| PathElement::new(l, grey.stroke_width(1))),
            )
            .map_err(e)?;
        let mut measured = Vec::new();
        for &(at, c) in &self.overlay.dives {
            measured.extend(arrow(at, c, vmax, len, kx));
        }
        chart
            .draw_series(
                measured
                    .into_iter()
                    .map(|l| PathElement::new(l, orange.stroke_width(3))),
            )
            .map_err(e)?;
        chart
            .draw_series(
                self.overlay
                    .dives
                    .iter()
                    .map(|&(at, _)| Circle::new(at, 3, orange.filled())),
            )
            .map_err(e)?;
        band.fill(&WHITE).map_err(e)?;
        let key_style = ("sans-serif", 14).into_font().color(&BLACK);
        for (k, line) in self.overlay.key.iter().enumerate() {
            let y = 4 + 18 * k as i32;
            band.draw(&Text::new(line.clone(), (100, y), key_style.clone()))
                .map_err(e)?;
        }
        Ok(())
    }
}
