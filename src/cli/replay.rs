//! `glider-plan replay`: flags only; the use case is [`crate::app::replay`].

use std::path::PathBuf;

use clap::Args;

use super::args::PlanOutputArgs;
use super::dive_logs::LogArgs;
use super::{CliError, print_stdout};
use crate::app::replay::{EnvelopeChoice, ReplayRequest, replay_deployment};
use crate::io::load_vehicle;
use crate::io::write::Outputs;

/// Flags of `replay`.
#[derive(Debug, Clone, Args)]
pub struct ReplayArgs {
    /// The logs.
    #[command(flatten)]
    pub logs: LogArgs,
    /// The vehicle to model and plan with (built-in name or file).
    #[arg(long, value_name = "NAME|PATH")]
    pub vehicle: String,
    /// The envelope the plans keep: `from-logs` (each dive's own pilot
    /// parameters), or an envelope file (JSON) tightening the vehicle's.
    /// Default: the vehicle's own envelope.
    #[arg(long, value_name = "from-logs|FILE")]
    pub envelope: Option<String>,
    /// The per-leg table as CSV (`-o`), the figure of measured, modelled
    /// and planned energy per km along the deployment (`--plot`), the HTML
    /// report (notes, totals and the verdict on the saving, the figure, the
    /// leg table).
    #[command(flatten)]
    pub out: PlanOutputArgs,
    /// Print the result as JSON instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Quiet: no table on stdout, no "wrote" line.
    #[arg(long, short)]
    pub quiet: bool,
}

/// Runs `replay`.
pub fn run(a: &ReplayArgs) -> Result<(), CliError> {
    let mut outs = Outputs::new();
    super::declare_inputs(&mut outs, &a.logs.logs);
    outs.input(std::path::Path::new(&a.vehicle));
    let envelope = match a.envelope.as_deref() {
        None => EnvelopeChoice::Vehicle,
        Some("from-logs") => EnvelopeChoice::FromLogs,
        Some(p) => {
            outs.input(std::path::Path::new(p));
            EnvelopeChoice::File(PathBuf::from(p))
        }
    };
    let ids = a.out.reserve(&mut outs, None)?;
    let vehicle = load_vehicle(&a.vehicle, None)?;
    let angle = a.logs.angle_source(Some(&vehicle))?;
    let dives = a.logs.read()?;
    let report = replay_deployment(&ReplayRequest {
        vehicle,
        dives,
        angle,
        envelope,
    })?;
    if report.replay.legs.is_empty() {
        return Err(CliError::BadInput(format!(
            "no dive could be replayed{}",
            report
                .replay
                .skipped
                .iter()
                .map(|(d, why)| format!("\n  dive {d}: {why}"))
                .collect::<String>()
        )));
    }
    let text = if a.json {
        serde_json::to_string_pretty(&report.json())
            .map(|s| s + "\n")
            .map_err(|e| CliError::Output(e.to_string()))?
    } else {
        report.table()
    };
    if ids.has("--output") {
        ids.put(&mut outs, "--output", report.csv().as_bytes())?;
    }
    if let Some(p) = &a.out.plot {
        ids.put(&mut outs, "--plot", &report.plot(p)?)?;
    }
    if ids.has("--report") {
        ids.put(&mut outs, "--report", report.report_html()?.as_bytes())?;
    }
    outs.commit()?;
    if !a.quiet {
        print_stdout(&text)?;
    }
    a.out.say_wrote(a.quiet, None);
    Ok(())
}
