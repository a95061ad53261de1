//! All of a mission's water as one value: the current field (steady or a
//! time series), the sea floor where it is known, and the clearance a dive
//! keeps above it.

use super::{Current, CurrentField, SeaFloor, Water};
use crate::model::margins::DEFAULT_ALTITUDE_M;

/// A mission's ocean: its current field and, if known, its sea floor (land
/// and water depth), with the clearance dives keep above the floor.
#[derive(Debug, Clone, PartialEq)]
pub struct Ocean {
    /// The current field (uniform, profile, grid or time series).
    pub field: CurrentField,
    /// The sea floor; `None` where no bathymetry is known (every dive
    /// depth is then allowed).
    pub floor: Option<SeaFloor>,
    /// Least height a dive keeps above the sea floor, m.
    pub altitude_m: f64,
}

impl Ocean {
    /// An ocean of `field` with no sea floor known and the default clearance
    /// ([`DEFAULT_ALTITUDE_M`]).
    pub fn of_field(field: CurrentField) -> Self {
        Ocean {
            field,
            floor: None,
            altitude_m: DEFAULT_ALTITUDE_M,
        }
    }

    /// Still water, no sea floor known.
    pub fn still() -> Self {
        Self::of_field(CurrentField::Uniform(Current::default()))
    }

    /// Land or water depth at (`a0`, `a1`) in the field's frame; `None`
    /// where no floor is known there.
    pub fn water_at(&self, a0: f64, a1: f64) -> Option<Water> {
        self.floor.as_ref().and_then(|f| f.water_at(a0, a1))
    }
}

impl Default for Ocean {
    fn default() -> Self {
        Self::still()
    }
}
