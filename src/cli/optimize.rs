//! `glider-plan optimize MISSION`: the energy-optimal plan of a mission.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use clap::Args;

use super::{CliError, ModelKind, print_stdout, say_wrote};
use crate::app::optimize::{PlanFiles, mission_model, plan_document, plan_files};
use crate::app::{LoadedMission, load_mission, status_result};
use crate::cli::table::plan_table;
use crate::io::write::Outputs;
use crate::plan::WaterUse;
use crate::render::plot::check_figure_path;

/// Flags of `optimize`.
#[derive(Debug, Clone, Args)]
pub struct OptimizeArgs {
    /// The mission file (JSON; see docs/mission-format.md); `-` reads it
    /// from standard input (its relative paths then resolve against the
    /// working directory).
    pub mission: PathBuf,
    /// Write the plan as JSON here (atomically).
    #[arg(long, short, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Write the route as GeoJSON here: legs (cut at the antimeridian) with
    /// their settings, waypoints as points. x/y missions need an `origin`.
    #[arg(long, value_name = "FILE")]
    pub geojson: Option<PathBuf>,
    /// Write the route as KML here (Google Earth): legs with their settings
    /// in the description, named waypoints. x/y missions need an `origin`.
    #[arg(long, value_name = "FILE")]
    pub kml: Option<PathBuf>,
    /// Write the route as GPX 1.1 here (chart plotters, OpenCPN): the
    /// waypoints and one route through them. x/y missions need an `origin`.
    #[arg(long, value_name = "FILE")]
    pub gpx: Option<PathBuf>,
    /// Draw the map of the plan (.svg or .png): true aspect, legs coloured
    /// by energy per km, current arrows at the planned depth, land, scale bar.
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
    /// Write a self-contained HTML report (summary, map, leg table,
    /// energy by leg); it loads nothing from the network.
    #[arg(long, value_name = "FILE.html")]
    pub report: Option<PathBuf>,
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
    if let Some(p) = &a.plot {
        check_figure_path("--plot", p)?;
    }
    let local = loaded
        .mission
        .legs
        .first()
        .is_some_and(|l| matches!(l.start, crate::plan::Position::Local { .. }));
    if local && loaded.mission.origin.is_none() {
        for (flag, p) in [
            ("--geojson", &a.geojson),
            ("--kml", &a.kml),
            ("--gpx", &a.gpx),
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
    let ids = super::reserve_plan_outputs(
        &mut outs,
        [
            ("--output", &a.output),
            ("--geojson", &a.geojson),
            ("--kml", &a.kml),
            ("--gpx", &a.gpx),
            ("--plot", &a.plot),
            ("--report", &a.report),
        ],
    )?;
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
        geojson: a.geojson.is_some(),
        kml: a.kml.is_some(),
        gpx: a.gpx.is_some(),
        plot: a.plot.clone(),
        report: a.report.clone(),
        mission_file: display_name(&a.mission),
    };
    let mut files = vec![("--output", text.as_bytes().to_vec())];
    for (kind, bytes) in plan_files(&want, &loaded, &plan, &json)? {
        files.push((super::plan_file_flag(kind), bytes));
    }
    for (flag, bytes) in files {
        if let Some((_, id)) = ids.iter().find(|(f, _)| *f == flag) {
            outs.put(*id, &bytes)?;
        }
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
    say_wrote(
        a.quiet,
        &[&a.output, &a.geojson, &a.kml, &a.gpx, &a.plot, &a.report],
    );
    Ok(status_result(plan.status, plan.reason.as_deref())?)
}

fn display_name(p: &Path) -> String {
    if p.as_os_str() == crate::io::mission::STDIN_PATH {
        "<stdin>".into()
    } else {
        p.display().to_string()
    }
}
