//! The command line: one file per subcommand, each thin (parse, call, print).

use clap::{Parser, Subcommand};

pub mod args;
pub mod batch;
pub mod calibrate;
pub mod currents;
pub mod dac;
pub mod dive_logs;
pub mod evaluate;
pub mod export;
pub mod merge;
pub mod optimize;
pub mod reach;
pub mod replan;
pub mod replay;
pub mod route;
pub mod schema;
pub mod shell;
pub mod simulate;
pub mod sweep;
pub mod table;
pub mod validate;
pub mod vehicle;

/// Energy-optimal mission planning for ocean underwater gliders.
#[derive(Debug, Parser)]
#[command(name = "glider-plan", version, about, long_about = None)]
pub struct Cli {
    /// The subcommand.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Energy, times and settings of one work cycle (descent + ascent).
    #[command(after_help = exit_help(EXIT_EVALUATE))]
    Evaluate(evaluate::EvaluateArgs),
    /// Plan a mission: the least-energy settings for every leg.
    #[command(after_help = exit_help(EXIT_OPTIMIZE))]
    Optimize(optimize::OptimizeArgs),
    /// Route a mission through the currents: the least-energy (or least-time)
    /// path, not only the straight legs, as a plan with the saving stated.
    #[command(after_help = exit_help(EXIT_ROUTE))]
    Route(route::RouteArgs),
    /// Combine the share reports of an ensemble plan (`optimize` or `route`
    /// with --members K/N) into the plan one machine gives.
    #[command(after_help = exit_help(EXIT_MERGE))]
    Merge(merge::MergeArgs),
    /// Where the glider can be by each time (isochrones from a waypoint),
    /// or with --to from where it can reach a point by a time (pickup).
    #[command(after_help = exit_help(EXIT_REACH))]
    Reach(reach::ReachArgs),
    /// Re-plan a mission at sea from the newest dive in a folder of logs:
    /// its fix and time as the start, reached waypoints dropped, the battery
    /// left from the dive's own counters; with the endurance to the reserve.
    #[command(after_help = exit_help(EXIT_OPTIMIZE))]
    Replan(replan::ReplanArgs),
    /// Days, dives and km left to the battery reserve of a deployment, from
    /// its dive logs' counters (no mission).
    #[command(after_help = exit_help(EXIT_LOGS))]
    Endurance(replan::EnduranceArgs),
    /// Glider command files from a plan: Seaglider targets and cmdfiles, or
    /// Slocum goto_l and yo mission files.
    #[command(after_help = exit_help(EXIT_EXPORT))]
    Export(export::ExportArgs),
    /// Print the JSON Schema of an input file.
    #[command(after_help = exit_help(EXIT_SIMPLE))]
    Schema(schema::SchemaArgs),
    /// Fly work cycles with the 6-DOF model under open-loop control.
    #[command(after_help = exit_help(EXIT_SIMULATE))]
    Simulate(simulate::SimulateArgs),
    /// Depth-averaged current of each dive in real logs (Eqs. 81-87).
    #[command(after_help = exit_help(EXIT_LOGS))]
    Dac(dac::DacArgs),
    /// Modelled against measured energy of real dives, with and without DAC.
    #[command(after_help = exit_help(EXIT_LOGS))]
    Validate(validate::ValidateArgs),
    /// A real deployment against the planner: per dive (fix to fix, its
    /// measured DAC as the current) the energy the glider used, the model's
    /// for the pilot's settings and the plan's in the same envelope.
    #[command(after_help = exit_help(EXIT_LOGS))]
    Replay(replay::ReplayArgs),
    /// Fit a vehicle's energy coefficients to real dives (writes a vehicle file).
    #[command(after_help = exit_help(EXIT_CALIBRATE))]
    Calibrate(calibrate::CalibrateArgs),
    /// Make a vehicle file from a glider's own constants or logs.
    #[command(
        after_help = exit_help(EXIT_VEHICLE),
        mut_subcommand("from-seaglider", |c| c.after_help(exit_help(EXIT_VEHICLE))),
        mut_subcommand("from-slocum", |c| c.after_help(exit_help(EXIT_VEHICLE)))
    )]
    Vehicle(vehicle::VehicleArgs),
    /// The model over a grid of settings, to CSV or JSON lines (rows follow
    /// the axes in the order given, the last fastest); --plot draws the
    /// paper's Figure 8 (or 9 with --ground-speed).
    #[command(after_help = exit_help(EXIT_SIMPLE))]
    Sweep(Box<sweep::SweepArgs>),
    /// JSON lines of cases in, one `evaluate --json` object per case out.
    #[command(after_help = exit_help(EXIT_BATCH))]
    Batch(batch::BatchArgs),
    /// The depth-averaged current over a mission's box at one moment: CSV
    /// and a map (the first look at a forecast).
    #[command(after_help = exit_help(EXIT_SIMPLE))]
    Currents(currents::CurrentsArgs),
    /// Print a shell completion script (e.g. `glider-plan completions bash >
    /// ~/.local/share/bash-completion/completions/glider-plan`).
    #[command(after_help = exit_help(EXIT_SIMPLE))]
    Completions(shell::CompletionsArgs),
    /// Print the manual page (`glider-plan man | man -l -`), or write every
    /// page into a folder with --output.
    #[command(after_help = exit_help(EXIT_SIMPLE))]
    Man(shell::ManArgs),
}

/// How a run can end, as a command's `--help` lists it; [`Outcome::code`]
/// takes the number from [`CliError::exit_code`], so the help cannot say
/// another code than the process exits with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// The command did its work: exit code 0.
    Done,
    /// [`CliError::BadInput`].
    BadInput,
    /// [`CliError::Infeasible`].
    Infeasible,
    /// [`CliError::Output`].
    Output,
}

impl Outcome {
    /// The process exit code of this outcome.
    pub fn code(self) -> i32 {
        match self {
            Outcome::Done => 0,
            Outcome::BadInput => CliError::BadInput(String::new()).exit_code(),
            Outcome::Infeasible => CliError::Infeasible(String::new()).exit_code(),
            Outcome::Output => CliError::Output(String::new()).exit_code(),
        }
    }
}

/// What an output failure is called in every exit-code line.
pub const OUTPUT_FAILED: &str = "an output could not be written";

// What each command's outcomes mean, for its --help (see `exit_help`).
use Outcome::{BadInput, Done, Infeasible, Output};
const EXIT_EVALUATE: &[(Outcome, &str)] = &[
    (
        Done,
        "evaluated (a setting that breaks a limit is still 0; its violations are listed)",
    ),
    (BadInput, "bad input"),
    (Output, OUTPUT_FAILED),
];
const EXIT_OPTIMIZE: &[(Outcome, &str)] = &[
    (Done, "planned"),
    (BadInput, "bad input (nothing written)"),
    (
        Infeasible,
        "planned but infeasible, deadline missed or battery short (the plan is written, \
         with its status and reason)",
    ),
    (Output, OUTPUT_FAILED),
];
const EXIT_ROUTE: &[(Outcome, &str)] = &[
    (Done, "routed"),
    (BadInput, "bad input (nothing written)"),
    (
        Infeasible,
        "no route through the field, or the routed plan infeasible, late or short \
         (a plan found is written, with its status and reason)",
    ),
    (Output, OUTPUT_FAILED),
];
const EXIT_MERGE: &[(Outcome, &str)] = &[
    (Done, "merged"),
    (
        BadInput,
        "bad input: a share of another mission or run, a share missing or given twice (nothing written)",
    ),
    (
        Infeasible,
        "the merged plan infeasible, late or short (written, with its status and reason)",
    ),
    (Output, OUTPUT_FAILED),
];
const EXIT_REACH: &[(Outcome, &str)] = &[
    (Done, "the fronts computed and the files written"),
    (BadInput, "bad input (nothing written)"),
    (Output, OUTPUT_FAILED),
];
const EXIT_EXPORT: &[(Outcome, &str)] = &[
    (Done, "files written and read back"),
    (
        BadInput,
        "bad input (an unreadable plan, or one the format cannot carry: infeasible legs, \
         x/y waypoints; nothing written)",
    ),
    (Output, OUTPUT_FAILED),
];
const EXIT_SIMULATE: &[(Outcome, &str)] = &[
    (Done, "flown"),
    (BadInput, "bad input"),
    (
        Infeasible,
        "the setting has no steady glide or the flight stalls or diverges",
    ),
    (Output, OUTPUT_FAILED),
];
const EXIT_LOGS: &[(Outcome, &str)] = &[
    (Done, "done"),
    (BadInput, "bad input (flags, or logs that cannot be read)"),
    (Output, OUTPUT_FAILED),
];
const EXIT_CALIBRATE: &[(Outcome, &str)] = &[
    (Done, "fitted and written"),
    (BadInput, "bad input"),
    (Infeasible, "the fit did not solve (nothing written)"),
    (Output, OUTPUT_FAILED),
];
const EXIT_BATCH: &[(Outcome, &str)] = &[
    (
        Done,
        "done (a bad case line becomes an error object with its line number)",
    ),
    (BadInput, "bad input (flags or an unreadable file)"),
    (Output, OUTPUT_FAILED),
];
const EXIT_VEHICLE: &[(Outcome, &str)] = &[
    (Done, "vehicle file written"),
    (
        BadInput,
        "bad input (unreadable constants or log; nothing written)",
    ),
    (Output, OUTPUT_FAILED),
];
const EXIT_SIMPLE: &[(Outcome, &str)] = &[
    (Done, "done"),
    (BadInput, "bad input"),
    (Output, OUTPUT_FAILED),
];

/// The `Exit codes: ...` line of a command's `--help`, from its outcomes:
/// the meanings of one code joined with "or", codes in ascending order.
pub fn exit_help(outcomes: &[(Outcome, &str)]) -> String {
    let mut codes: Vec<i32> = outcomes.iter().map(|(o, _)| o.code()).collect();
    codes.sort_unstable();
    codes.dedup();
    let parts: Vec<String> = codes
        .iter()
        .map(|&c| {
            let meanings: Vec<&str> = outcomes
                .iter()
                .filter(|(o, _)| o.code() == c)
                .map(|(_, m)| *m)
                .collect();
            format!("{c} {}", meanings.join(" or "))
        })
        .collect();
    format!("Exit codes: {}.", parts.join(", "))
}

/// What a subcommand can fail with, mapped to exit codes by `main`.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// Bad input: exit code 2.
    #[error("{0}")]
    BadInput(String),
    /// Planned, but infeasible or short: exit code 3 (the output is written).
    #[error("{0}")]
    Infeasible(String),
    /// Writing output failed: exit code 2 (like bad input, the run's
    /// files are left as they were).
    #[error("{0}")]
    Output(String),
}

impl CliError {
    /// The process exit code for this error.
    pub fn exit_code(&self) -> i32 {
        match self {
            CliError::BadInput(_) => 2,
            CliError::Infeasible(_) => 3,
            CliError::Output(_) => 2,
        }
    }
}

impl From<crate::io::IoError> for CliError {
    fn from(e: crate::io::IoError) -> Self {
        match e {
            crate::io::IoError::Write { .. } => CliError::Output(e.to_string()),
            _ => CliError::BadInput(e.to_string()),
        }
    }
}

impl From<crate::app::AppError> for CliError {
    fn from(e: crate::app::AppError) -> Self {
        use crate::app::AppError;
        match e {
            AppError::Io(io) => io.into(),
            AppError::Infeasible { .. } | AppError::NoRoute(_) => {
                CliError::Infeasible(e.to_string())
            }
            e if e.is_output() => CliError::Output(e.to_string()),
            e => CliError::BadInput(e.to_string()),
        }
    }
}

/// Runs a parsed command line.
pub fn run(cli: Cli) -> Result<(), CliError> {
    match cli.command {
        Command::Evaluate(a) => evaluate::run(&a),
        Command::Optimize(a) => optimize::run(&a),
        Command::Route(a) => route::run(&a),
        Command::Merge(a) => merge::run(&a),
        Command::Reach(a) => reach::run(&a),
        Command::Replan(a) => replan::run(&a),
        Command::Endurance(a) => replan::run_endurance(&a),
        Command::Export(a) => export::run(&a),
        Command::Schema(a) => schema::run(&a),
        Command::Simulate(a) => simulate::run(&a),
        Command::Dac(a) => dac::run(&a),
        Command::Validate(a) => validate::run(&a),
        Command::Replay(a) => replay::run(&a),
        Command::Calibrate(a) => calibrate::run(&a),
        Command::Vehicle(a) => vehicle::run(&a),
        Command::Sweep(a) => sweep::run(&a),
        Command::Batch(a) => batch::run(&a),
        Command::Currents(a) => currents::run(&a),
        Command::Completions(a) => shell::completions(&a),
        Command::Man(a) => shell::man(&a),
    }
}

/// `--model`: which cycle model answers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum ModelKind {
    /// The paper's steady-state ECM (every phase at its final speed).
    #[default]
    Paper,
    /// The same settings, with the steady glide solved at every depth.
    DepthResolved,
}

impl ModelKind {
    /// The flag value, as printed in reports.
    pub fn name(self) -> &'static str {
        crate::model::CycleModelKind::from(self).name()
    }
}

impl From<ModelKind> for crate::model::CycleModelKind {
    fn from(k: ModelKind) -> Self {
        match k {
            ModelKind::Paper => crate::model::CycleModelKind::Paper,
            ModelKind::DepthResolved => crate::model::CycleModelKind::DepthResolved,
        }
    }
}

/// Builds the `--model` cycle model for a vehicle (a set-up error is bad input).
pub fn build_model(
    kind: ModelKind,
    vehicle: &crate::model::Vehicle,
) -> Result<crate::model::AnyCycleModel, CliError> {
    crate::model::AnyCycleModel::new(kind.into(), vehicle, None)
        .map_err(|e| CliError::BadInput(format!("vehicle: {e}")))
}

/// Checks that a number given on the command line is finite and within
/// `[lo, hi]`; `flag` names it in the error.
pub fn check_range(flag: &str, v: f64, lo: f64, hi: f64) -> Result<f64, CliError> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(v)
    } else {
        Err(CliError::BadInput(format!(
            "{flag} {v}: must be a finite number in [{lo}, {hi}]"
        )))
    }
}

/// Declares the files of `paths` (folders: the files in them) as inputs
/// of `outs`, so no output of the run can overwrite them.
pub fn declare_inputs(outs: &mut crate::io::write::Outputs, paths: &[std::path::PathBuf]) {
    for p in paths {
        match std::fs::read_dir(p) {
            Ok(entries) => {
                for e in entries.flatten() {
                    outs.input(&e.path());
                }
            }
            Err(_) => {
                outs.input(p);
            }
        }
    }
}

/// The flag that names where a plan's side file goes (optimize and route).
fn plan_file_flag(kind: crate::app::optimize::PlanFile) -> &'static str {
    use crate::app::optimize::PlanFile;
    match kind {
        PlanFile::Geojson => "--geojson",
        PlanFile::Kml => "--kml",
        PlanFile::Gpx => "--gpx",
        PlanFile::Plot => "--plot",
        PlanFile::Report => "--report",
    }
}

/// The one line a command that wrote files says on stderr, unless
/// `quiet`: "wrote plan.json, map.png" (stdout, `-`, is not named).
pub fn say_wrote(quiet: bool, files: &[&Option<std::path::PathBuf>]) {
    let names: Vec<String> = files
        .iter()
        .filter_map(|p| p.as_ref())
        .filter(|p| p.as_os_str() != "-")
        .map(|p| p.display().to_string())
        .collect();
    if !quiet && !names.is_empty() {
        eprintln!("wrote {}", names.join(", "));
    }
}

/// Writes `text` to stdout. A closed pipe (as `head` causes) is not an
/// error; any other failure (`/dev/full`) is.
pub fn print_stdout(text: &str) -> Result<(), CliError> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
            Err(CliError::Output(format!("stdout: cannot write: {e}")))
        }
        _ => Ok(()),
    }
}

/// A progress display on stderr (a bar with a known `len`, else a counter),
/// hidden with `quiet` or when stderr is not a terminal.
pub fn progress_bar(len: Option<u64>, quiet: bool) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if quiet || !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let style = match len {
        Some(_) => "{bar:40} {human_pos}/{human_len} points ({percent}%), eta {eta}",
        None => "{spinner} {human_pos} lines",
    };
    let bar = match len {
        Some(n) => indicatif::ProgressBar::new(n),
        None => indicatif::ProgressBar::new_spinner(),
    };
    if let Ok(s) = indicatif::ProgressStyle::with_template(style) {
        bar.set_style(s);
    }
    bar
}
