//! `vehicle from-slocum`: a vehicle from a Slocum's own binary logs, the
//! rest from the built-in Slocum G2 (named in its warnings).

use std::path::PathBuf;

use super::AppError;
use crate::io::logs::slocum_facts::read_slocum_facts;
use crate::logs::slocum_make::{SlocumVehicle, slocum_vehicle};
use crate::model::Vehicle;

/// The vehicle the Slocum logs in `paths` (folders or files) give;
/// `cache_dirs` are searched for factored sensor lists. The built-in
/// `slocum-g2` fills what the logs do not give.
pub fn vehicle_from_slocum(
    paths: &[PathBuf],
    cache_dirs: &[PathBuf],
) -> Result<SlocumVehicle, AppError> {
    let facts = read_slocum_facts(paths, cache_dirs)?;
    let base = Vehicle::builtin("slocum-g2").ok_or_else(|| AppError::Mission {
        file: "slocum-g2".into(),
        message: "the built-in Slocum G2 is missing".into(),
    })?;
    let file = || {
        paths
            .first()
            .map(|p| p.display().to_string())
            .unwrap_or_default()
    };
    let made = slocum_vehicle(&facts, &base).map_err(|message| AppError::Mission {
        file: file(),
        message,
    })?;
    made.vehicle.validate().map_err(|e| AppError::Mission {
        file: file(),
        message: format!("the vehicle these logs give is not valid: {e}"),
    })?;
    Ok(made)
}
