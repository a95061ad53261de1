//! `glider-plan export PLAN --format seaglider|slocum --output DIR`: the
//! files a pilot uploads to the glider, from a plan.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};

use super::{CliError, print_stdout};
use crate::app::{
    self,
    export::{Exported, export_plan},
};
use crate::io::export::{ExportPlan, seaglider};
use crate::io::write::Outputs;
use crate::model::{Ecm, Phase};

/// Which glider's files.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ExportFormat {
    /// Seaglider: `targets` and `cmdfile.legNN` ($D_TGT, $T_DIVE, $T_MISSION,
    /// $GLIDE_SLOPE, $MAX_BUOY, $HEADING).
    Seaglider,
    /// Slocum: `goto_lNN.ma` and `yoNN.ma` per leg.
    Slocum,
}

/// Flags of `export`.
#[derive(Debug, Clone, Args)]
pub struct ExportArgs {
    /// The plan, as `optimize --output` writes it.
    pub plan: PathBuf,
    /// Which glider's command files.
    #[arg(long, value_enum)]
    pub format: ExportFormat,
    /// Directory to write the files into (created if absent; files of the
    /// same names are replaced, each atomically).
    #[arg(long, short = 'o', value_name = "DIR")]
    pub output: PathBuf,
    /// The glider the files are for (built-in name or file): the plan's depths
    /// and oil are checked against it, and it must be of the format's glider
    /// (a plan of another is refused without it). Seaglider: the written
    /// parameters are mapped back through it; the glide they give is printed
    /// beside the plan's.
    #[arg(long, value_name = "NAME|PATH")]
    pub vehicle: Option<String>,
}

/// Runs `export`.
pub fn run(a: &ExportArgs) -> Result<(), CliError> {
    let format = match a.format {
        ExportFormat::Seaglider => app::export::ExportFormat::Seaglider,
        ExportFormat::Slocum => app::export::ExportFormat::Slocum,
    };
    // Every file is made and read back before the first is written.
    let Exported {
        plan,
        files,
        vehicle: ecm,
    } = export_plan(&a.plan, format, a.vehicle.as_deref())?;
    std::fs::create_dir_all(&a.output).map_err(|e| {
        CliError::Output(format!(
            "{}: cannot create directory: {e}",
            a.output.display()
        ))
    })?;
    // The plan and the vehicle are inputs even inside the output folder.
    let mut outs = Outputs::new();
    outs.input(&a.plan);
    if let Some(v) = &a.vehicle {
        outs.input(Path::new(v));
    }
    for f in &files {
        let id = outs.reserve("--output", &a.output.join(&f.name))?;
        outs.put(id, f.text.as_bytes())?;
    }
    outs.commit()?;
    let mut o = String::new();
    let _ = writeln!(
        o,
        "wrote {} file(s) to {}: {}",
        files.len(),
        a.output.display(),
        files
            .iter()
            .map(|f| f.name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    );
    if a.format == ExportFormat::Seaglider {
        o.push_str(&seaglider_summary(&plan, ecm.as_ref()));
    }
    print_stdout(&o)?;
    Ok(())
}

/// Per leg: the parameters, and with a vehicle the glide they give.
fn seaglider_summary(plan: &ExportPlan, ecm: Option<&Ecm>) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "{:>3} {:>6} {:>6} {:>9} {:>11} {:>8} {:>13} {:>22}",
        "leg",
        "D_TGT",
        "T_DIVE",
        "T_MISSION",
        "GLIDE_SLOPE",
        "MAX_BUOY",
        "plan gam d/a",
        "mapped back gam d/a"
    );
    for leg in &plan.legs {
        let p = seaglider::DiveParameters::from_leg(leg);
        let mapped = ecm.map_or("(give --vehicle)".to_string(), |e| {
            let g = |ph| {
                seaglider::mapped_glide(e, &p, ph)
                    .map_or("-".to_string(), |m| format!("{:.1}", m.gamma_abs_deg))
            };
            format!("{}/{}", g(Phase::Descent), g(Phase::Ascent))
        });
        let _ = writeln!(
            o,
            "{:>3} {:>6} {:>6} {:>9} {:>11} {:>8} {:>13} {:>22}",
            leg.number,
            p.d_tgt_m,
            p.t_dive_min,
            p.t_mission_min,
            p.glide_slope_deg,
            p.max_buoy_cc,
            format!(
                "{:.1}/{:.1}",
                leg.phases[0].gamma_abs_deg, leg.phases[1].gamma_abs_deg
            ),
            mapped
        );
    }
    o
}
