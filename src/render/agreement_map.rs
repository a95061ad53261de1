//! The agreement map: the currents map of an ensemble's mean, each water
//! cell shaded by the weight of the members that agree with the mean
//! there (red: they disagree, blue: they agree), the mean's arrows, the
//! route and a colour key on top (as GGS2's model comparison).

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::RenderError;
use super::current_map::{DacMap, Shading, ramp, render_shaded};
use super::plot::{Drawing, encode};
use crate::io::IoError;

/// What the map shows: the mean's map and, per cell (row-major like its
/// cells), the members' agreement fraction (0 to 1; `None` for no water).
#[derive(Debug, Clone)]
pub struct AgreementMap {
    /// The mean field's map: title, axes, cells with the mean's DAC,
    /// route, waypoints, the bar's label.
    pub dac: DacMap,
    /// The agreement fraction of each cell.
    pub fraction: Vec<Option<f64>>,
}

/// A colour for an agreement fraction `f` in 0..1: red where no member
/// agrees with the mean, through yellow, to blue where all do (ColorBrewer
/// RdYlBu, 5 stops, linear between; light enough for black arrows).
pub fn agreement_colour(f: f64) -> RGBColor {
    const S: [(u8, u8, u8); 5] = [
        (215, 48, 39),
        (252, 141, 89),
        (254, 224, 144),
        (171, 217, 233),
        (116, 173, 209),
    ];
    ramp(&S, f)
}

/// The route on the agreement map: a dark purple, apart from the scale's
/// red (no member agrees), yellow and blue and from the black arrows.
pub const ROUTE: RGBColor = RGBColor(84, 39, 136);

/// The map's bytes in the format `path`'s extension names (.svg or .png).
pub fn agreement_map_bytes(m: &AgreementMap, path: &Path) -> Result<Vec<u8>, IoError> {
    encode(m, path)
}

impl Drawing for AgreementMap {
    fn size_px(&self) -> (u32, u32) {
        self.dac.size_px()
    }
    fn render<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), RenderError> {
        let cell = |k: usize| {
            self.fraction
                .get(k)
                .copied()
                .flatten()
                .map(agreement_colour)
        };
        let shading = Shading {
            cell: &cell,
            bar_top: 1.0,
            bar: &agreement_colour,
            route: ROUTE,
        };
        render_shaded(&self.dac, root, &shading)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colour_scale_ends_and_middle() {
        assert_eq!(agreement_colour(0.0), RGBColor(215, 48, 39));
        assert_eq!(agreement_colour(0.5), RGBColor(254, 224, 144));
        assert_eq!(agreement_colour(1.0), RGBColor(116, 173, 209));
        assert_eq!(agreement_colour(-3.0), agreement_colour(0.0));
        assert_eq!(agreement_colour(f64::NAN), agreement_colour(0.0));
    }
}
