//! `glider-plan batch`: JSON lines of cases in, one `evaluate --json`
//! object per case out, in input order, streaming.

use std::io::{BufRead, BufReader, Write};
use std::path::PathBuf;
use std::sync::Arc;

use clap::Args;

use super::{CliError, ModelKind, progress_bar};
use crate::io::rows::write_batch_line;
use crate::io::write::Outputs;
use crate::io::{IoError, Output, load_vehicle};
use crate::model::{AnyCycleModel, ModelError};
use crate::sweep::{CaseOutcome, ModelCache, SweepError, blocks_per_chunk, run_batch};

/// Flags of `batch`.
#[derive(Debug, Clone, Args)]
pub struct BatchArgs {
    /// Input: one JSON case per line (`-` or absent: stdin). Fields:
    /// speed_mps, gamma_deg, depth_m, and optionally speed_ascent_mps,
    /// gamma_ascent_deg, current_down_mps, t_add_s, t_com_s, vehicle, id.
    #[arg(value_name = "FILE")]
    pub input: Option<PathBuf>,
    /// Write the results here (atomically) instead of stdout.
    #[arg(long, short, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Vehicle of cases that name none: built-in name or vehicle JSON file.
    #[arg(long, value_name = "NAME|PATH", default_value = "petrel-ii")]
    pub vehicle: String,
    /// No progress display and no summary on stderr.
    #[arg(long, short)]
    pub quiet: bool,
    /// Which cycle model: the paper's (final speeds) or depth-resolved.
    #[arg(long, value_enum, default_value_t = ModelKind::Paper)]
    pub model: ModelKind,
}

/// Why `batch` cannot build a vehicle's model (cloned onto every case
/// that names the vehicle).
#[derive(Debug, Clone, thiserror::Error)]
pub enum BatchVehicleError {
    /// The vehicle cannot be loaded.
    #[error("{0}")]
    Load(Arc<IoError>),
    /// The vehicle cannot describe a glider.
    #[error("vehicle {name}: {source}")]
    Model {
        /// The vehicle's name or file.
        name: String,
        /// The cause.
        source: Arc<ModelError>,
    },
}

/// Builds the model of a vehicle name or file, once per name.
fn make_model(kind: ModelKind, name: &str) -> Result<AnyCycleModel, BatchVehicleError> {
    let v = load_vehicle(name, None).map_err(|e| BatchVehicleError::Load(Arc::new(e)))?;
    AnyCycleModel::new(kind.into(), &v, None).map_err(|e| BatchVehicleError::Model {
        name: name.to_string(),
        source: Arc::new(e),
    })
}

/// Runs `batch`.
pub fn run(a: &BatchArgs) -> Result<(), CliError> {
    let mut outs = Outputs::new();
    if let Some(p) = &a.input {
        outs.input(p);
    }
    let to_file = a.output.as_deref().filter(|p| p.as_os_str() != "-");
    let out_lines = outs.reserve_opt("--output", to_file)?;
    let input: Box<dyn BufRead + Send> = match &a.input {
        Some(p) if p.as_os_str() != "-" => {
            let f = std::fs::File::open(p)
                .map_err(|e| CliError::BadInput(format!("{}: cannot read: {e}", p.display())))?;
            Box::new(BufReader::with_capacity(1 << 20, f))
        }
        _ => Box::new(BufReader::with_capacity(1 << 20, std::io::stdin())),
    };
    let input_name = a
        .input
        .as_ref()
        .map_or("stdin".to_string(), |p| p.display().to_string());
    let kind = a.model;
    let model_key = format!("\"model\":\"{}\",", kind.name()).into_bytes();
    let mut models = ModelCache::new(&a.vehicle, |n: &str| make_model(kind, n))
        .map_err(|e| CliError::BadInput(format!("--vehicle: {e}")))?;
    let mut stdout = Output::open(None)?;
    let name = to_file.map_or("stdout".to_string(), |p| p.display().to_string());
    let out: &mut (dyn Write + Send) = match out_lines {
        Some(id) => outs.stream(id),
        None => &mut stdout,
    };
    let bar = progress_bar(None, a.quiet);
    let mut bufs: Vec<Vec<u8>> = vec![Vec::new(); blocks_per_chunk()];
    let result = run_batch(
        input,
        &mut models,
        &mut bufs,
        // Each line names its model, as `evaluate --json` does.
        |o: &CaseOutcome, out: &mut Vec<u8>| {
            let start = out.len();
            write_batch_line(o, out);
            out.splice(start + 1..start + 1, model_key.iter().copied());
        },
        |buf| {
            out.write_all(buf)?;
            buf.clear();
            Ok(())
        },
        &mut |lines, _| bar.set_position(lines),
    );
    bar.finish_and_clear();
    let stats = match result {
        Ok(s) => s,
        Err(SweepError::Write { source }) if source.kind() == std::io::ErrorKind::BrokenPipe => {
            return Ok(());
        }
        Err(SweepError::Write { source }) => {
            return Err(CliError::Output(format!("{name}: cannot write: {source}")));
        }
        Err(e @ SweepError::Read { .. }) => {
            return Err(CliError::BadInput(format!("{input_name}: {e}")));
        }
        Err(e) => return Err(CliError::BadInput(e.to_string())),
    };
    stdout.finish()?;
    outs.commit()?;
    if stats.errors > 0 && !a.quiet {
        eprintln!(
            "warning: {input_name}: {} of {} cases were not valid (see the error objects, which give their line numbers)",
            stats.errors,
            stats.errors + stats.cases
        );
    }
    Ok(())
}
