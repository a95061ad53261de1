//! `glider-plan optimize MISSION`: the energy-optimal plan of a mission.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use clap::Args;

use super::args::{PlanOutputArgs, TrackFileArgs};
use super::{CliError, ModelKind, print_stdout};
use crate::app::optimize::{PlanFiles, mission_model, plan_document, plan_files};
use crate::app::{LoadedMission, load_mission, status_result};
use crate::cli::table::plan_table;
use crate::io::write::Outputs;
use crate::plan::WaterUse;

/// Flags of `optimize`.
#[derive(Debug, Clone, Args)]
pub struct OptimizeArgs {
    /// The mission file (JSON; see docs/mission-format.md); `-` reads it
    /// from standard input (its relative paths then resolve against the
    /// working directory).
    pub mission: PathBuf,
    /// The plan (`-o`), its map (`--plot`) and its HTML report.
    #[command(flatten)]
    pub out: PlanOutputArgs,
    /// The route as GeoJSON, KML, GPX.
    #[command(flatten)]
    pub track: TrackFileArgs,
    /// Print the plan JSON on stdout instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Quiet: no progress bar, no table, no summary line (errors and
    /// warnings still go to stderr; `--json` still prints the plan).
    #[arg(long, short)]
    pub quiet: bool,
    /// Every column of the table (default: the columns that fit 100
    /// characters).
    #[arg(long)]
    pub wide: bool,
    /// Which cycle model costs the legs: the paper's (final speeds) or depth-resolved.
    #[arg(long, value_enum, default_value_t = ModelKind::Paper)]
    pub model: ModelKind,
}

/// Checks the outputs that can be refused before any planning: figure
/// extensions, and a globe for GeoJSON and KML.
fn check_outputs(a: &OptimizeArgs, loaded: &LoadedMission) -> Result<(), CliError> {
    a.out.check()?;
    let local = loaded
        .mission
        .legs
        .first()
        .is_some_and(|l| matches!(l.start, crate::plan::Position::Local { .. }));
    if local && loaded.mission.origin.is_none() {
        for (flag, p) in [
            ("--geojson", &a.track.geojson),
            ("--kml", &a.track.kml),
            ("--gpx", &a.track.gpx),
        ] {
            if p.is_some() {
                return Err(CliError::BadInput(format!(
                    "{flag}: {}: {}",
                    a.mission.display(),
                    crate::io::route_out::RouteError::NoOrigin
                )));
            }
        }
    }
    Ok(())
}

/// Runs `optimize`.
pub fn run(a: &OptimizeArgs) -> Result<(), CliError> {
    let loaded = load_mission(&a.mission, WaterUse::Track)?;
    for w in &loaded.warnings {
        eprintln!("warning: {}: {w}", a.mission.display());
    }
    check_outputs(a, &loaded)?;
    // Every output is checked before the work and all are committed
    // together at the end (or none changes).
    let mut outs = Outputs::new();
    outs.input(&a.mission);
    for f in &loaded.files {
        outs.input(f);
    }
    let ids = a.out.reserve(&mut outs, Some(&a.track))?;
    let model = mission_model(&loaded, a.model.into(), &a.mission.display().to_string())?;
    let n = loaded.mission.legs.len() as u64;
    let bar = (!a.quiet && std::io::stderr().is_terminal()).then(|| {
        let b = indicatif::ProgressBar::new(n);
        b.set_style(
            indicatif::ProgressStyle::with_template("{spinner} legs {pos}/{len} [{bar:40}] {eta}")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b
    });
    let tick = || {
        if let Some(b) = &bar {
            b.inc(1);
        }
    };
    let (plan, doc) = plan_document(&loaded, &model, &tick)?;
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let text = doc.to_text().map_err(|e| CliError::Output(e.to_string()))?;
    let json = serde_json::to_value(&doc).map_err(|e| CliError::Output(e.to_string()))?;
    let want = PlanFiles {
        geojson: a.track.geojson.is_some(),
        kml: a.track.kml.is_some(),
        gpx: a.track.gpx.is_some(),
        plot: a.out.plot.clone(),
        report: a.out.report.clone(),
        mission_file: display_name(&a.mission),
    };
    let mut files = vec![("--output", text.as_bytes().to_vec())];
    for (kind, bytes) in plan_files(&want, &loaded, &plan, &json)? {
        files.push((super::plan_file_flag(kind), bytes));
    }
    for (flag, bytes) in files {
        ids.put(&mut outs, flag, &bytes)?;
    }
    outs.commit()?;
    if a.json {
        print_stdout(&text)?;
    } else if !a.quiet {
        let ens = doc.ensemble.as_ref().map(|e| e.table_lines());
        print_stdout(
            &(plan_table(&plan, &loaded.vehicle.name, a.wide) + &ens.unwrap_or_default()),
        )?;
    }
    a.out.say_wrote(a.quiet, Some(&a.track));
    Ok(status_result(plan.status, plan.reason.as_deref())?)
}

fn display_name(p: &Path) -> String {
    if p.as_os_str() == crate::io::mission::STDIN_PATH {
        "<stdin>".into()
    } else {
        p.display().to_string()
    }
}
