//! `glider-plan replan MISSION --logs DIR`: the mission re-planned from
//! the newest surfacing; `glider-plan endurance LOGS --vehicle V`: the
//! battery's days, dives and km left with no mission.

use std::fmt::Write as _;
use std::path::PathBuf;

use clap::Args;

use super::args::PlanOutputArgs;
use super::export::ExportFormat;
use super::{CliError, ModelKind, check_range, declare_inputs, print_stdout};
use crate::app::diff::value_diff;
use crate::app::export::export_text;
use crate::app::optimize::{PlanFiles, plan_files};
use crate::app::replan::{
    DEFAULT_DIVES_MEASURED, DEFAULT_RESERVE_FRACTION, ReplanRequest, deployment_endurance,
    endurance_line, replan, summary_line,
};
use crate::app::{self, status_result};
use crate::io::write::Outputs;
use crate::plan::PlanStatus;

/// Flags of `replan`.
#[derive(Debug, Clone, Args)]
pub struct ReplanArgs {
    /// The mission file (JSON; docs/mission-format.md).
    pub mission: PathBuf,
    /// The folder of the glider's dive logs (basestation `.nc`, or
    /// `.eng`/`.log` pairs); its newest dive is the start.
    #[arg(long, value_name = "DIR")]
    pub logs: PathBuf,
    /// Share of each battery pack's capacity kept in reserve (0..0.9).
    #[arg(long, value_name = "FRACTION", default_value_t = DEFAULT_RESERVE_FRACTION)]
    pub reserve: f64,
    /// Dives the measured battery rate is taken over.
    #[arg(long, value_name = "N", default_value_t = DEFAULT_DIVES_MEASURED)]
    pub dives: usize,
    /// Write the next command files into this folder (with --format),
    /// saying what changed against the files already there.
    #[arg(long, value_name = "DIR", requires = "format")]
    pub export: Option<PathBuf>,
    /// Which glider's command files --export writes.
    #[arg(long, value_enum, requires = "export")]
    pub format: Option<ExportFormat>,
    /// The plan (`-o`; a dive older than the plan already there is
    /// refused), the re-plan's map (`--plot`) and HTML report (warnings
    /// first, map, leg table), as `optimize`'s. All are checked before the
    /// re-plan.
    #[command(flatten)]
    pub out: PlanOutputArgs,
    /// Print the plan JSON on stdout instead of the summary.
    #[arg(long)]
    pub json: bool,
    /// No progress messages.
    #[arg(long, short)]
    pub quiet: bool,
    /// Which cycle model costs the legs.
    #[arg(long, value_enum, default_value_t = ModelKind::Paper)]
    pub model: ModelKind,
    /// Re-plan each time a new dive lands in the logs folder (plan and
    /// exports rewritten atomically, one summary line per surfacing) until
    /// SIGINT or SIGTERM.
    #[arg(long)]
    pub watch: bool,
    /// Plan in the forecast as it is, not corrected by the dives' measured
    /// currents (the mission's `correct_with_logs`).
    #[arg(long)]
    pub raw_forecast: bool,
}

/// `--dives` in 1..=10000.
fn check_dives(n: usize) -> Result<(), CliError> {
    if n == 0 || n > 10_000 {
        return Err(CliError::BadInput(format!(
            "--dives {n}: must be in 1..=10000"
        )));
    }
    Ok(())
}

/// Runs `replan` (once, or at every surfacing with `--watch`).
pub fn run(a: &ReplanArgs) -> Result<(), CliError> {
    let reserve = check_range("--reserve", a.reserve, 0.0, 0.9)?;
    check_dives(a.dives)?;
    let req = ReplanRequest {
        mission: a.mission.clone(),
        logs: a.logs.clone(),
        reserve_fraction: reserve,
        dives_measured: a.dives,
        model: a.model.into(),
        previous: None,
        correct: !a.raw_forecast,
    };
    // A bad output path is found before any planning, and before a watch
    // starts (not at every surfacing), with no temporary made: a watch
    // sets its own signal handlers first. Each re-plan reserves its files
    // before it plans.
    a.out.check()?;
    a.out.check_folders()?;
    if !a.watch {
        let (r, text) = replan_once(a, &req)?;
        print_stdout(&text)?;
        return Ok(status_result(r.plan.status, r.plan.reason.as_deref())?);
    }
    if a.json {
        return Err(CliError::BadInput(
            "--watch prints one summary line per surfacing: give --output for the plan JSON, not --json".into(),
        ));
    }
    // One line per surfacing: a change that brings no new dive (half a
    // pair, a file touched) re-plans, but says nothing new.
    let mut last: Option<(u32, PathBuf)> = None;
    app::watch::watch(&a.logs, || match replan_once(a, &req) {
        Ok((r, text)) => {
            let key = (r.newest.dive.id, r.newest.file.clone());
            if last.as_ref() != Some(&key) {
                let first = text.lines().next().unwrap_or_default();
                let _ = print_stdout(&format!("{first}; {}", plan_line(&r.plan)));
                last = Some(key);
            }
        }
        Err(e) => eprintln!("error: {e}"),
    })?;
    eprintln!("replan: watch stopped");
    Ok(())
}

/// One re-plan: the plan and exports written (all or none), and the text
/// to print.
fn replan_once(
    a: &ReplanArgs,
    req: &ReplanRequest,
) -> Result<(crate::app::replan::Replanned, String), CliError> {
    let req = ReplanRequest {
        previous: a.out.output.clone().filter(|p| p.is_file()),
        ..req.clone()
    };
    let say = |m: &str| {
        if !a.quiet {
            eprintln!("{m}");
        }
    };
    // Every output is reserved before the re-plan (the files the mission
    // reads are declared after it, and checked at the commit), so a bad
    // path costs no planning.
    let mut outs = Outputs::new();
    outs.input(&a.mission);
    declare_inputs(&mut outs, std::slice::from_ref(&a.logs));
    let ids = a.out.reserve(&mut outs, None)?;
    let r = replan(&req, &say)?;
    for f in &r.loaded.files {
        outs.input(f);
    }

    for w in &r.loaded.warnings {
        eprintln!("warning: {}: {w}", a.mission.display());
    }
    let text = r
        .doc
        .to_text()
        .map_err(|e| CliError::Output(e.to_string()))?;
    // The export is made (and read back) before anything is written, and
    // only of a plan that came out optimal: a failed re-plan changes
    // nothing in the export folder.
    let mut exports = Vec::new();
    let mut notes = String::new();
    if let (Some(dir), Some(f)) = (&a.export, a.format) {
        if r.plan.status == PlanStatus::Optimal {
            let format = match f {
                ExportFormat::Seaglider => app::export::ExportFormat::Seaglider,
                ExportFormat::Slocum => app::export::ExportFormat::Slocum,
            };
            let name = r.loaded.vehicle.name.clone();
            let ex = export_text(
                &text,
                "the re-plan",
                format,
                Some((&name, r.loaded.vehicle.clone())),
            )?;
            for file in ex.files {
                let path = dir.join(&file.name);
                let old = std::fs::read_to_string(&path).ok();
                for l in value_diff(&file.name, old.as_deref(), &file.text) {
                    let _ = writeln!(notes, "changed: {l}");
                }
                exports.push((path, file.text));
            }
            if notes.is_empty() {
                let _ = writeln!(notes, "export: {} unchanged", dir.display());
            }
        } else {
            let _ = writeln!(
                notes,
                "export: {} left as it was (the plan is {})",
                dir.display(),
                r.plan.status.name()
            );
        }
    }
    ids.put(&mut outs, "--output", text.as_bytes())?;
    // The map and the report are those of `optimize`, of the re-plan.
    if ids.has("--plot") || ids.has("--report") {
        let want = PlanFiles {
            plot: a.out.plot.clone(),
            report: a.out.report.clone(),
            mission_file: a.mission.display().to_string(),
            ..PlanFiles::default()
        };
        let json = serde_json::to_value(&r.doc).map_err(|e| CliError::Output(e.to_string()))?;
        for (kind, bytes) in plan_files(&want, &r.loaded, &r.plan, &json)? {
            ids.put(&mut outs, super::plan_file_flag(kind), &bytes)?;
        }
    }
    if let Some(dir) = &a.export
        && !exports.is_empty()
    {
        std::fs::create_dir_all(dir).map_err(|e| {
            CliError::Output(format!("{}: cannot create directory: {e}", dir.display()))
        })?;
    }
    for (path, body) in &exports {
        let id = outs.reserve("--export", path)?;
        outs.put(id, body.as_bytes())?;
    }
    outs.commit()?;
    let shown = if a.json {
        text
    } else {
        summary_line(&r) + &plan_line(&r.plan) + &notes
    };
    Ok((r, shown))
}

/// The plan's totals in one line.
fn plan_line(p: &crate::plan::Plan) -> String {
    format!(
        "plan: {} legs, {:.1} km, {} MJ, {} d, {}\n",
        p.legs.len(),
        p.distance_m / 1000.0,
        p.energy_j
            .map_or("-".to_string(), |e| format!("{:.3}", e / 1e6)),
        p.time_s
            .map_or("-".to_string(), |t| format!("{:.2}", t / 86_400.0)),
        p.status.name()
    )
}

/// Flags of `endurance`.
#[derive(Debug, Clone, Args)]
pub struct EnduranceArgs {
    /// The folder of the glider's dive logs.
    pub logs: PathBuf,
    /// The glider (built-in name or vehicle file); the logs' `$ID` must be
    /// the serial number its name gives.
    #[arg(long, value_name = "NAME|PATH")]
    pub vehicle: String,
    /// Share of each battery pack's capacity kept in reserve (0..0.9).
    #[arg(long, value_name = "FRACTION", default_value_t = DEFAULT_RESERVE_FRACTION)]
    pub reserve: f64,
    /// Dives the measured battery rate is taken over.
    #[arg(long, value_name = "N", default_value_t = DEFAULT_DIVES_MEASURED)]
    pub dives: usize,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Runs `endurance`.
pub fn run_endurance(a: &EnduranceArgs) -> Result<(), CliError> {
    let reserve = check_range("--reserve", a.reserve, 0.0, 0.9)?;
    check_dives(a.dives)?;
    let e = deployment_endurance(&a.logs, &a.vehicle, reserve, a.dives)?;
    for w in &e.warnings {
        eprintln!("warning: {w}");
    }
    let f = e.newest.dive.end_fix;
    if a.json {
        let v = serde_json::json!({
            "dive": e.newest.dive.id,
            "file": e.newest.file.display().to_string(),
            "time": crate::plan::clock::format_rfc3339(f.time_s),
            "dives_measured": e.dives_measured,
            "reserve_fraction": reserve,
            "measured": e.at_measured.as_deref().map(app::replan::endurance_docs),
            "packs": e.left.iter().map(|l| serde_json::json!({
                "pack": l.pack, "capacity_ah": l.capacity_ah, "used_ah": l.used_ah,
                "left_ah": l.left_ah, "left_j": l.left_j, "volts": l.volts,
            })).collect::<Vec<_>>(),
        });
        let text = serde_json::to_string_pretty(&v).map_err(|e| CliError::Output(e.to_string()))?;
        return print_stdout(&(text + "\n"));
    }
    let mut o = format!(
        "dive {} ({}), {}\n",
        e.newest.dive.id,
        e.newest.file.display(),
        crate::plan::clock::format_rfc3339(f.time_s)
    );
    for l in &e.left {
        let _ = writeln!(
            o,
            "{}: used {:.3} of {} Ah; {:.2} Ah left above the {:.0} % reserve",
            l.pack,
            l.used_ah,
            l.capacity_ah,
            l.left_ah,
            reserve * 100.0
        );
    }
    match &e.at_measured {
        Some(m) => {
            o += &endurance_line(
                &format!("endurance at the last {} dives' rate", e.dives_measured),
                m,
            );
            o.push('\n');
        }
        None => o += "endurance: fewer than two dives, no rate\n",
    }
    print_stdout(&o)
}
