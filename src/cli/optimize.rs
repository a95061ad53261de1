//! `glider-plan optimize MISSION`: the energy-optimal plan of a mission.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use clap::Args;

use super::args::{PlanShowArgs, ReservedOutputs};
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
    /// The plan's files (`-o`, `--plot`, `--report`, track files) and
    /// prints (`--json`, `--quiet`, `--wide`, `--agreement`).
    #[command(flatten)]
    pub show: PlanShowArgs,
    /// Which cycle model costs the legs: the paper's (final speeds) or depth-resolved.
    #[arg(long, value_enum, default_value_t = ModelKind::Paper)]
    pub model: ModelKind,
    /// An ensemble mission's share K of N (1 <= K <= N <= members): plan
    /// only members K's own candidates (share 1 also the mean field's),
    /// each flown in every member, and write the share report to -o for
    /// `glider-plan merge` (a cluster job array; docs/sweeps.md).
    #[arg(long, value_name = "K/N")]
    pub members: Option<String>,
}

/// The files and prints of a plan, as `optimize`, `route` and `merge`
/// make them: the flags (`o.out`, `o.json`, ... through `Deref`) and the
/// mission they are for.
pub(super) struct PlanOutputs<'a> {
    /// The mission file.
    pub mission: &'a Path,
    /// The flags.
    pub flags: &'a PlanShowArgs,
}

impl std::ops::Deref for PlanOutputs<'_> {
    type Target = PlanShowArgs;
    fn deref(&self) -> &PlanShowArgs {
        self.flags
    }
}

impl PlanShowArgs {
    /// The outputs these flags ask for, of the mission `mission`.
    pub(super) fn outputs<'a>(&'a self, mission: &'a Path) -> PlanOutputs<'a> {
        PlanOutputs {
            mission,
            flags: self,
        }
    }
}

/// Outputs reserved before the work: the set and each flag's id.
pub(super) type Reserved = (Outputs, ReservedOutputs);

impl PlanOutputs<'_> {
    /// Every output reserved (none may overwrite the mission, its inputs
    /// or `more`), before any work.
    pub(super) fn reserve(
        &self,
        loaded: &LoadedMission,
        more: &[PathBuf],
    ) -> Result<Reserved, CliError> {
        let mut outs = Outputs::new();
        outs.input(self.mission);
        for f in loaded.files.iter().chain(more) {
            outs.input(f);
        }
        let ids = self.out.reserve(&mut outs, Some(&self.track))?;
        Ok((outs, ids))
    }

    /// The side files wanted.
    pub(super) fn want(&self, loaded: &LoadedMission) -> Result<PlanFiles, CliError> {
        let shade = if self.agreement && (self.out.plot.is_some() || self.out.report.is_some()) {
            Some(crate::app::agreement::plan_shade(loaded)?)
        } else {
            None
        };
        Ok(PlanFiles {
            geojson: self.track.geojson.is_some(),
            kml: self.track.kml.is_some(),
            gpx: self.track.gpx.is_some(),
            plot: self.out.plot.clone(),
            report: self.out.report.clone(),
            mission_file: display_name(self.mission),
            agreement: shade,
        })
    }

    /// Writes plan.json `text` and `files` (all or none), then prints the
    /// JSON or `table` and says what was written.
    pub(super) fn finish(
        &self,
        (outs, ids): Reserved,
        text: &str,
        files: Vec<(crate::app::optimize::PlanFile, Vec<u8>)>,
        table: impl FnOnce() -> String,
    ) -> Result<(), CliError> {
        let mut outs = outs;
        let mut all = vec![("--output", text.as_bytes().to_vec())];
        for (kind, bytes) in files {
            all.push((super::plan_file_flag(kind), bytes));
        }
        for (flag, bytes) in all {
            ids.put(&mut outs, flag, &bytes)?;
        }
        outs.commit()?;
        if self.json {
            print_stdout(text)?;
        } else if !self.quiet {
            print_stdout(&table())?;
        }
        self.out.say_wrote(self.quiet, Some(&self.track));
        Ok(())
    }

    /// Refuses `--agreement` for a mission with one current source.
    pub(super) fn check_agreement(&self, loaded: &LoadedMission) -> Result<(), CliError> {
        if self.agreement {
            crate::app::agreement::ensemble_of(loaded)?;
        }
        Ok(())
    }
}

/// Checks the outputs that can be refused before any planning: figure
/// extensions, and a globe for GeoJSON and KML.
pub(super) fn check_outputs(o: &PlanOutputs<'_>, loaded: &LoadedMission) -> Result<(), CliError> {
    o.out.check()?;
    let local = loaded
        .mission
        .legs
        .first()
        .is_some_and(|l| matches!(l.start, crate::plan::Position::Local { .. }));
    if local && loaded.mission.origin.is_none() {
        for (flag, p) in [
            ("--geojson", &o.track.geojson),
            ("--kml", &o.track.kml),
            ("--gpx", &o.track.gpx),
        ] {
            if p.is_some() {
                return Err(CliError::BadInput(format!(
                    "{flag}: {}: {}",
                    o.mission.display(),
                    crate::io::route_out::RouteError::NoOrigin
                )));
            }
        }
    }
    o.check_agreement(loaded)
}

/// Runs `optimize`.
pub fn run(a: &OptimizeArgs) -> Result<(), CliError> {
    let loaded = load_mission(&a.mission, WaterUse::Track)?;
    for w in &loaded.warnings {
        eprintln!("warning: {}: {w}", a.mission.display());
    }
    if let Some(spec) = &a.members {
        return run_share(a, &loaded, spec);
    }
    let o = a.show.outputs(&a.mission);
    check_outputs(&o, &loaded)?;
    // Every output is checked before the work and all are committed
    // together at the end (or none changes).
    let reserved = o.reserve(&loaded, &[])?;
    let model = mission_model(&loaded, a.model.into(), &a.mission.display().to_string())?;
    let n = loaded.mission.legs.len() as u64;
    let bar = (!a.show.quiet && std::io::stderr().is_terminal()).then(|| {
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
    emit(&o, reserved, &loaded, &plan, &doc)
}

/// Writes and prints a plan as `optimize` does (`merge` too), and exits as
/// its status says.
pub(super) fn emit(
    o: &PlanOutputs<'_>,
    reserved: Reserved,
    loaded: &LoadedMission,
    plan: &crate::plan::Plan,
    doc: &crate::plan::doc::PlanDoc,
) -> Result<(), CliError> {
    let text = doc.to_text().map_err(|e| CliError::Output(e.to_string()))?;
    let json = serde_json::to_value(doc).map_err(|e| CliError::Output(e.to_string()))?;
    let files = plan_files(&o.want(loaded)?, loaded, plan, &json)?;
    o.finish(reserved, &text, files, || {
        let ens = doc.ensemble.as_ref().map(|e| e.table_lines());
        plan_table(plan, &loaded.vehicle.name, o.wide) + &ens.unwrap_or_default()
    })?;
    Ok(status_result(plan.status, plan.reason.as_deref())?)
}

/// `optimize --members K/N`: the share report to -o.
fn run_share(a: &OptimizeArgs, loaded: &LoadedMission, spec: &str) -> Result<(), CliError> {
    let o = a.show.outputs(&a.mission);
    let share = super::merge::share_of(loaded, spec, &o)?;
    let model = mission_model(loaded, a.model.into(), &a.mission.display().to_string())?;
    let command = crate::app::merge::ShareCommand::Optimize {
        model: a.model.name().into(),
    };
    super::merge::write_share(&o, loaded, command, share, |s| {
        Ok(crate::app::optimize::plan_share(loaded, &model, s)?)
    })
}

fn display_name(p: &Path) -> String {
    if p.as_os_str() == crate::io::mission::STDIN_PATH {
        "<stdin>".into()
    } else {
        p.display().to_string()
    }
}
