//! `export`: the command files a pilot uploads, made from a plan.json:
//! Seaglider `targets` and `cmdfile.legNN`, or Slocum `goto_lNN.ma` and
//! `yoNN.ma`; every file is made and read back before any is written.

use std::path::Path;

use super::AppError;
use crate::io::export::{self, ExportFile, ExportPlan, seaglider, slocum};
use crate::io::{IoError, load_vehicle};
use crate::model::Ecm;

/// Which glider's files.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExportFormat {
    /// Seaglider: `targets` and `cmdfile.legNN` ($D_TGT, $T_DIVE, $T_MISSION,
    /// $GLIDE_SLOPE, $MAX_BUOY, $HEADING).
    Seaglider,
    /// Slocum: `goto_lNN.ma` and `yoNN.ma` per leg.
    Slocum,
}

/// A plan's command files, checked, not yet written.
pub struct Exported {
    /// The plan as the exporters read it.
    pub plan: ExportPlan,
    /// The files, each read back and checked.
    pub files: Vec<ExportFile>,
    /// Seaglider only: the vehicle the parameters are mapped back through.
    pub vehicle: Option<Ecm>,
}

/// Reads the plan at `plan_path` and makes its `format` files; `vehicle`
/// (a built-in name or a file; Seaglider only) maps the written
/// parameters back to the glide they give.
pub fn export_plan(
    plan_path: &Path,
    format: ExportFormat,
    vehicle: Option<&str>,
) -> Result<Exported, AppError> {
    let file = plan_path.display().to_string();
    let text = std::fs::read_to_string(plan_path).map_err(|source| IoError::Read {
        file: file.clone(),
        source,
    })?;
    let plan = export::read_plan(&text, &file)?;
    let vehicle = match (vehicle, format) {
        (Some(v), ExportFormat::Seaglider) => {
            let v = load_vehicle(v, None)?;
            Some(Ecm::new(&v).map_err(AppError::VehicleModel)?)
        }
        (Some(_), ExportFormat::Slocum) => {
            return Err(AppError::Argument {
                flag: "--vehicle".into(),
                message: "maps Seaglider parameters back; Slocum files carry pitch and pump volume directly".into(),
            });
        }
        (None, _) => None,
    };
    let files = match format {
        ExportFormat::Seaglider => seaglider::files(&plan),
        ExportFormat::Slocum => slocum::files(&plan),
    }
    .map_err(AppError::ExportCheck)?;
    Ok(Exported {
        plan,
        files,
        vehicle,
    })
}
