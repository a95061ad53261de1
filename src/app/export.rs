//! `export`: the command files a pilot uploads, made from a plan.json:
//! Seaglider `targets` and `cmdfile.legNN`, or Slocum `goto_lNN.ma` and
//! `yoNN.ma`; every file is made and read back before any is written.

use std::path::Path;

use super::AppError;
use crate::io::export::{self, ExportFile, ExportPlan, seaglider, slocum};
use crate::io::{IoError, load_vehicle};
use crate::model::{Ecm, Vehicle};

/// The glider family a vehicle belongs to, as the export formats know them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GliderKind {
    /// A Seaglider (the `seaglider` format's).
    Seaglider,
    /// A Slocum (the `slocum` format's).
    Slocum,
    /// A Petrel-II (no command-file format).
    Petrel,
}

impl GliderKind {
    /// The family's name as messages give it.
    pub fn name(self) -> &'static str {
        match self {
            GliderKind::Seaglider => "Seaglider",
            GliderKind::Slocum => "Slocum",
            GliderKind::Petrel => "Petrel",
        }
    }
}

/// The family a vehicle's name says it is of (`Seaglider SG561`,
/// `Slocum G2`, `Petrel-II`, or a built-in name); `None` when it names none.
pub fn glider_kind(name: &str) -> Option<GliderKind> {
    let n = name.to_ascii_lowercase();
    if n.contains("seaglider") {
        Some(GliderKind::Seaglider)
    } else if n.contains("slocum") {
        Some(GliderKind::Slocum)
    } else if n.contains("petrel") {
        Some(GliderKind::Petrel)
    } else {
        None
    }
}

/// Which glider's files.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExportFormat {
    /// Seaglider: `targets` and `cmdfile.legNN` ($D_TGT, $T_DIVE, $T_MISSION,
    /// $GLIDE_SLOPE, $MAX_BUOY, $HEADING).
    Seaglider,
    /// Slocum: `goto_lNN.ma` and `yoNN.ma` per leg.
    Slocum,
}

impl ExportFormat {
    /// The format's name as `--format` gives it.
    pub fn name(self) -> &'static str {
        match self {
            ExportFormat::Seaglider => "seaglider",
            ExportFormat::Slocum => "slocum",
        }
    }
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
/// (a built-in name or a file) is the glider the files are for: the plan's
/// depths and oil are checked against it (else against the built-in vehicle
/// the plan names), and for Seaglider the written parameters are mapped back
/// through it to the glide they give.
///
/// The plan's vehicle must be of the format's glider, unless `vehicle`
/// names one that is: a Petrel-II plan, one of a vehicle of no known
/// family, and a Seaglider plan as Slocum files (or the reverse) are
/// refused, naming the plan's vehicle and the format.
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
    let given = vehicle.map(|v| load_vehicle(v, None)).transpose()?;
    export_text(
        &text,
        &file,
        format,
        given.map(|v| (vehicle.unwrap_or_default(), v)),
    )
}

/// [`export_plan`] of a plan.json's text; `file` names it in errors,
/// `given` is the vehicle the files are for with the name it was given by.
pub fn export_text(
    text: &str,
    file: &str,
    format: ExportFormat,
    given: Option<(&str, Vehicle)>,
) -> Result<Exported, AppError> {
    let (vehicle, given) = match given {
        Some((n, v)) => (Some(n), Some(v)),
        None => (None, None),
    };
    let (text, file) = (text.to_string(), file.to_string());
    let plan = export::read_plan_for(&text, &file, given.as_ref())?;
    let want = match format {
        ExportFormat::Seaglider => GliderKind::Seaglider,
        ExportFormat::Slocum => GliderKind::Slocum,
    };
    match &given {
        Some(v) => match glider_kind(&v.name) {
            // A vehicle of no known family is the user's own: taken as named.
            Some(k) if k != want => {
                return Err(AppError::Argument {
                    flag: "--vehicle".into(),
                    message: format!(
                        "{}: `{}` is a {} vehicle; {} files need a {} vehicle",
                        vehicle.unwrap_or_default(),
                        v.name,
                        k.name(),
                        want.name(),
                        want.name()
                    ),
                });
            }
            _ => {}
        },
        None => match glider_kind(&plan.vehicle) {
            Some(k) if k == want => {}
            k => {
                let what = k.map_or("a vehicle of no known glider family".to_string(), |k| {
                    format!("a {}", k.name())
                });
                return Err(AppError::Io(IoError::invalid(
                    &file,
                    &text,
                    "vehicle",
                    format!(
                        "the plan is for `{}` ({what}), not a {}: its pitch, oil and depth are not a {}'s, \
                         so no {} files are made from it; --vehicle can name the {} it is to be flown by",
                        plan.vehicle,
                        want.name(),
                        want.name(),
                        format.name(),
                        want.name()
                    ),
                )));
            }
        },
    }
    let vehicle = match (given, format) {
        (Some(v), ExportFormat::Seaglider) => Some(Ecm::new(&v).map_err(AppError::VehicleModel)?),
        _ => None,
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

/// Leg `leg` (numbered from 1) of the plan.json at `plan_path`, checked as
/// [`export_plan`] checks it (against `vehicle`): the settings
/// `simulate --plan` flies. Refused, naming the file, when the plan has no
/// such leg or the leg joins other waypoints than `names` (the mission's
/// leg, start and end names; an empty name matches any).
pub fn plan_leg(
    plan_path: &Path,
    leg: usize,
    vehicle: &Vehicle,
    names: (&str, &str),
) -> Result<export::ExportLeg, AppError> {
    let file = plan_path.display().to_string();
    let text = crate::io::json::read_text(plan_path, crate::io::json::MAX_JSON_BYTES)?;
    let plan = export::read_plan_for(&text, &file, Some(vehicle))?;
    let n = plan.legs.len();
    let Some(l) = leg.checked_sub(1).and_then(|i| plan.legs.get(i)) else {
        return Err(AppError::Argument {
            flag: "--leg".into(),
            message: format!("{leg}: {file} has legs 1 to {n}"),
        });
    };
    let same = |a: &str, b: &str| a.is_empty() || b.is_empty() || a == b;
    if !(same(&l.from.0, names.0) && same(&l.to.0, names.1)) {
        return Err(AppError::Argument {
            flag: "--plan".into(),
            message: format!(
                "{file}: leg {leg} runs {} to {}, but the mission's leg {leg} runs {} to {}: a plan of another mission?",
                l.from.0, l.to.0, names.0, names.1
            ),
        });
    }
    Ok(l.clone())
}
