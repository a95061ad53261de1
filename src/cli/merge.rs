//! `glider-plan merge MISSION SHARE...`: the shares of an ensemble plan
//! (`optimize` or `route` with `--members K/N`) combined into the plan the
//! one-machine run gives, byte for byte; and the share runs themselves.

use std::path::PathBuf;

use clap::Args;

use super::CliError;
use super::args::PlanShowArgs;
use super::optimize::PlanOutputs;
use crate::app::ensemble::{Judged, Share};
use crate::app::merge::{
    ShareCommand, check_shares, file_of_candidate, model_kind, read_shares, route_request,
};
use crate::app::optimize::{mission_model, plan_merged};
use crate::app::{LoadedMission, load_mission};
use crate::plan::WaterUse;

/// Flags of `merge`.
#[derive(Debug, Clone, Args)]
pub struct MergeArgs {
    /// The ensemble mission the shares were made for (read again: the
    /// members fly the chosen plan; it must be the same file, byte for
    /// byte, with inputs of the same names and sizes).
    pub mission: PathBuf,
    /// The share reports (`optimize` or `route` with `--members K/N -o
    /// FILE`): every K of one N once, in any order.
    #[arg(required = true, value_name = "SHARE")]
    pub shares: Vec<PathBuf>,
    /// The plan's files (`-o`, `--plot` as the shares' command draws it,
    /// `--report`, track files) and prints (`--json`, `--quiet`, `--wide`,
    /// `--agreement`), as `optimize` and `route` take them.
    #[command(flatten)]
    pub show: PlanShowArgs,
}

/// Runs `merge`.
pub fn run(a: &MergeArgs) -> Result<(), CliError> {
    if let Some(p) = &a.show.out.plot {
        crate::render::plot::check_figure_path("--plot", p)?;
    }
    let shares = read_shares(&a.shares)?;
    let command = shares
        .first()
        .map(|(_, r)| r.command.clone())
        .ok_or_else(|| CliError::BadInput("merge: no share reports given".into()))?;
    let file = a.mission.display().to_string();
    let req = route_request(&command, &file).map_err(|e| named(&shares[0].0, e))?;
    // The mission read as the shares' command read it.
    let use_ = if req.is_some() {
        WaterUse::Route
    } else {
        WaterUse::Track
    };
    let loaded = load_mission(&a.mission, use_)?;
    for w in &loaded.warnings {
        eprintln!("warning: {}: {w}", a.mission.display());
    }
    let judged = check_shares(&a.mission, &loaded, &shares)?;
    // The chosen candidate, made again, must fly as its share said: if
    // not, the share that said it is named.
    let chosen = crate::app::ensemble::decide(&loaded, &judged)?.index;
    let share_file = file_of_candidate(&shares, chosen).map(|p| p.to_path_buf());
    // The route's settings are the shares' (checked alike: the first's).
    let refused = |e: crate::app::AppError| match (&e, &share_file) {
        (crate::app::AppError::Output { file, .. }, Some(f)) if file == "merge" => named(f, e),
        (crate::app::AppError::Argument { flag, .. }, _)
            if ["--resolution-km", "--headings", "--turn-penalty"].contains(&flag.as_str()) =>
        {
            named(&shares[0].0, e)
        }
        _ => e,
    };
    let o = a.show.outputs(&a.mission);
    super::optimize::check_outputs(&o, &loaded)?;
    let reserved = o.reserve(&loaded, &a.shares)?;
    match (&command, req) {
        (_, Some(req)) => {
            let say = |m: &str| {
                if !a.show.quiet {
                    eprintln!("{m}");
                }
            };
            let r =
                crate::app::route::route_merged(&loaded, &req, &say, &judged).map_err(refused)?;
            super::route::emit(&o, reserved, &loaded, &r)
        }
        (ShareCommand::Optimize { model }, None) => {
            let model = mission_model(&loaded, model_kind(model)?, &file)?;
            let (plan, doc) = plan_merged(&loaded, &model, &judged).map_err(refused)?;
            super::optimize::emit(&o, reserved, &loaded, &plan, &doc)
        }
        (ShareCommand::Route { .. }, None) => Err(CliError::BadInput(
            "merge: a route share without its request".into(),
        )),
    }
}

/// `e` as an error of the share report `f` (exit 2, the file named).
fn named(f: &std::path::Path, e: crate::app::AppError) -> crate::app::AppError {
    use crate::app::AppError;
    let message = match e {
        AppError::Argument { flag, message } => format!("command: {flag} {message}"),
        AppError::Output { message, .. } => message,
        other => other.to_string(),
    };
    AppError::Mission {
        file: f.display().to_string(),
        message,
    }
}

/// The share `spec` (`--members K/N`) of a loaded ensemble mission, with
/// the outputs a share run takes checked: `-o` for the report and nothing
/// else (the plan's files come from `merge`).
pub(super) fn share_of(
    loaded: &LoadedMission,
    spec: &str,
    o: &PlanOutputs<'_>,
) -> Result<Share, CliError> {
    let Some(ens) = &loaded.ensemble else {
        return Err(CliError::BadInput(format!(
            "--members {spec}: {}: the mission's current is one source, not an ensemble (nothing to share)",
            o.mission.display()
        )));
    };
    let share = Share::parse(spec, ens.members.len())?;
    for (flag, given) in [
        ("--geojson", o.track.geojson.is_some()),
        ("--kml", o.track.kml.is_some()),
        ("--gpx", o.track.gpx.is_some()),
        ("--plot", o.out.plot.is_some()),
        ("--report", o.out.report.is_some()),
        ("--json", o.json),
        ("--agreement", o.agreement),
    ] {
        if given {
            return Err(CliError::BadInput(format!(
                "--members {spec}: {flag} is for the whole plan: give it to `glider-plan merge`"
            )));
        }
    }
    if o.out.output.is_none() {
        return Err(CliError::BadInput(format!(
            "--members {spec}: -o FILE is needed for the share report"
        )));
    }
    // A mission from standard input cannot be read again by merge.
    crate::app::merge::mission_id(o.mission, loaded)?;
    Ok(share)
}

/// Runs a share: `work` judges its candidates, the report goes to `-o`
/// (atomically; no file changes when anything fails).
pub(super) fn write_share(
    o: &PlanOutputs<'_>,
    loaded: &LoadedMission,
    command: ShareCommand,
    share: Share,
    work: impl FnOnce(Share) -> Result<Vec<Judged>, CliError>,
) -> Result<(), CliError> {
    let (mut outs, ids) = o.reserve(loaded, &[])?;
    let judged = work(share)?;
    let text = crate::app::merge::share_report(o.mission, loaded, command, share, &judged)?;
    ids.put(&mut outs, "--output", text.as_bytes())?;
    outs.commit()?;
    super::say_wrote(o.quiet, &[&o.out.output]);
    Ok(())
}
