//! `glider-plan sweep`: the energy model over a grid of settings, to CSV
//! or JSON lines, optionally drawn as the paper's Figure 8 or 9.

use std::path::PathBuf;

use clap::{ArgMatches, Args, FromArgMatches};

use super::{CliError, ModelKind, progress_bar};
use crate::io::mission::{knots_hint, radians_hint};
use crate::io::rows::{RowFormat, write_sweep_header, write_sweep_row};
use crate::io::write::Outputs;
use crate::io::{Output, load_vehicle};
use crate::model::{AnyCycleModel, CycleModel};
use crate::render::figures::{PlotPoint, check_plottable, sweep_figure};
use crate::render::plot;
use crate::sweep::{Axis, AxisKind, Grid, Shard, SpeedMode, SweepError, blocks_per_chunk, sweep};

/// The flags of `sweep` (see [`SweepArgs`] for the axis order).
#[derive(Debug, Clone, Args)]
pub struct SweepFlags {
    /// Speed through the water V_r, m/s: START:STOP:STEP or A,B,C (both
    /// phases unless --speed-ascent).
    #[arg(long, value_name = "RANGE", allow_hyphen_values = true)]
    pub speed: Option<String>,
    /// Glide angle |gamma|, degrees (both phases unless --gamma-ascent).
    #[arg(long, value_name = "RANGE", allow_hyphen_values = true)]
    pub gamma: Option<String>,
    /// Dive depth z, m.
    #[arg(long, value_name = "RANGE", allow_hyphen_values = true)]
    pub depth: Option<String>,
    /// Ascent speed V_r2, m/s.
    #[arg(long, value_name = "RANGE", allow_hyphen_values = true)]
    pub speed_ascent: Option<String>,
    /// Ascent |gamma_2|, degrees.
    #[arg(long, value_name = "RANGE", allow_hyphen_values = true)]
    pub gamma_ascent: Option<String>,
    /// North current V_f1, m/s (Figure 9 mode, with --ground-speed).
    #[arg(long, value_name = "RANGE", allow_hyphen_values = true)]
    pub current_north: Option<String>,
    /// Vertical current V_f3, m/s, positive down (default 0).
    #[arg(long, value_name = "RANGE", allow_hyphen_values = true)]
    pub current_down: Option<String>,
    /// Surface time per cycle with the control unit on, s (default 0).
    #[arg(long, value_name = "RANGE", allow_hyphen_values = true)]
    pub t_add: Option<String>,
    /// Communication time per cycle, s (default 0).
    #[arg(long, value_name = "RANGE", allow_hyphen_values = true)]
    pub t_com: Option<String>,
    /// Vehicles: built-in names or vehicle JSON files, comma-separated
    /// (default petrel-ii).
    #[arg(long, value_name = "NAMES")]
    pub vehicle: Option<String>,
    /// Figure 9 mode: ground speed V_i1 due north, m/s (no roll); each
    /// phase's V_r = (V_i1 - V_f1) / cos(gamma).
    #[arg(long, value_name = "MPS", allow_hyphen_values = true)]
    pub ground_speed: Option<f64>,
    /// Row format: csv or jsonl (default: jsonl for a .jsonl/.ndjson
    /// output, else csv).
    #[arg(long, value_name = "FORMAT", value_parser = ["csv", "jsonl"])]
    pub format: Option<String>,
    /// Write the rows here (atomically) instead of stdout.
    #[arg(long, short, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Only the K-th of N contiguous slices of the grid (K from 1); the
    /// shards' outputs concatenated in order are the full sweep.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Also draw energy per cycle (Figure 8, or 9 with --ground-speed) to
    /// FILE.svg or FILE.png.
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
    /// Quiet: no progress bar, no "wrote" line.
    #[arg(long, short)]
    pub quiet: bool,
    /// Which cycle model: the paper's (final speeds) or depth-resolved.
    #[arg(long, value_enum, default_value_t = ModelKind::Paper)]
    pub model: ModelKind,
}

/// The axis flags and their kinds (the arg ids are the field names).
const AXIS_IDS: [(&str, AxisKind); 10] = [
    ("speed", AxisKind::Speed),
    ("gamma", AxisKind::Gamma),
    ("depth", AxisKind::Depth),
    ("speed_ascent", AxisKind::SpeedAscent),
    ("gamma_ascent", AxisKind::GammaAscent),
    ("current_north", AxisKind::CurrentNorth),
    ("current_down", AxisKind::CurrentDown),
    ("t_add", AxisKind::TAdd),
    ("t_com", AxisKind::TCom),
    ("vehicle", AxisKind::Vehicle),
];

/// Flags of `sweep`, with the axes in the order they were given on the
/// command line: the grid's order (the last given varies fastest).
#[derive(Debug, Clone)]
pub struct SweepArgs {
    /// The flags.
    pub flags: SweepFlags,
    /// The axes given, in command-line order.
    pub order: Vec<AxisKind>,
}

fn axis_order(m: &ArgMatches) -> Vec<AxisKind> {
    let mut given: Vec<(usize, AxisKind)> = AXIS_IDS
        .iter()
        .filter_map(|&(id, k)| m.index_of(id).map(|i| (i, k)))
        .collect();
    given.sort_by_key(|&(i, _)| i);
    given.into_iter().map(|(_, k)| k).collect()
}

// clap's derive keeps no record of flag order; these impls wrap the
// derived flags and read the order from the matches.
impl FromArgMatches for SweepArgs {
    fn from_arg_matches(m: &ArgMatches) -> Result<Self, clap::Error> {
        Ok(Self {
            flags: SweepFlags::from_arg_matches(m)?,
            order: axis_order(m),
        })
    }
    fn update_from_arg_matches(&mut self, m: &ArgMatches) -> Result<(), clap::Error> {
        self.flags.update_from_arg_matches(m)?;
        self.order = axis_order(m);
        Ok(())
    }
}

impl Args for SweepArgs {
    fn augment_args(cmd: clap::Command) -> clap::Command {
        SweepFlags::augment_args(cmd)
    }
    fn augment_args_for_update(cmd: clap::Command) -> clap::Command {
        SweepFlags::augment_args_for_update(cmd)
    }
}

impl SweepArgs {
    fn text(&self, k: AxisKind) -> Option<&str> {
        let f = &self.flags;
        match k {
            AxisKind::Speed => f.speed.as_deref(),
            AxisKind::Gamma => f.gamma.as_deref(),
            AxisKind::Depth => f.depth.as_deref(),
            AxisKind::SpeedAscent => f.speed_ascent.as_deref(),
            AxisKind::GammaAscent => f.gamma_ascent.as_deref(),
            AxisKind::CurrentNorth => f.current_north.as_deref(),
            AxisKind::CurrentDown => f.current_down.as_deref(),
            AxisKind::TAdd => f.t_add.as_deref(),
            AxisKind::TCom => f.t_com.as_deref(),
            AxisKind::Vehicle => f.vehicle.as_deref(),
        }
    }

    /// The grid these flags describe. Axes set but missing from `order`
    /// (flags built in code) follow the given ones in column order.
    pub fn grid(&self) -> Result<Grid, CliError> {
        let mut order = self.order.clone();
        for k in AxisKind::ALL {
            if self.text(k).is_some() && !order.contains(&k) {
                order.push(k);
            }
        }
        let vehicles: Vec<String> = match &self.flags.vehicle {
            Some(v) => v.split(',').map(|s| s.trim().to_string()).collect(),
            None => vec!["petrel-ii".to_string()],
        };
        if vehicles.iter().any(String::is_empty) {
            return Err(CliError::BadInput("--vehicle: empty vehicle name".into()));
        }
        let mut axes = Vec::new();
        for k in order {
            let Some(text) = self.text(k) else { continue };
            axes.push(match k {
                AxisKind::Vehicle => Axis::vehicles(vehicles.len()),
                _ => Axis::parse(k, text).map_err(bad)?,
            });
        }
        for a in &axes {
            let (lo, hi) = a
                .values
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |r, &v| {
                    (r.0.min(v), r.1.max(v))
                });
            let hint = match a.kind {
                AxisKind::Speed | AxisKind::SpeedAscent => knots_hint(a.kind.flag(), lo, hi),
                AxisKind::Gamma | AxisKind::GammaAscent => radians_hint(a.kind.flag(), lo, hi),
                _ => None,
            };
            if let Some(h) = hint {
                eprintln!("warning: {h}");
            }
        }
        let mode = match self.flags.ground_speed {
            Some(v) => SpeedMode::Ground {
                ground_speed_mps: v,
            },
            None => SpeedMode::Water,
        };
        Grid::new(axes, mode, vehicles).map_err(bad)
    }

    fn format(&self) -> RowFormat {
        let by_ext = self
            .flags
            .output
            .as_ref()
            .and_then(|p| p.extension())
            .is_some_and(|e| e.eq_ignore_ascii_case("jsonl") || e.eq_ignore_ascii_case("ndjson"));
        match self.flags.format.as_deref() {
            Some("jsonl") => RowFormat::Jsonl,
            Some(_) => RowFormat::Csv,
            None if by_ext => RowFormat::Jsonl,
            None => RowFormat::Csv,
        }
    }
}

fn bad(e: SweepError) -> CliError {
    CliError::BadInput(e.to_string())
}

/// One model per vehicle of the grid, checked against the grid's depths.
pub fn build_models(grid: &Grid, kind: ModelKind) -> Result<Vec<AnyCycleModel>, CliError> {
    grid.vehicles()
        .iter()
        .map(|name| {
            let v = load_vehicle(name, None)?;
            let ecm = AnyCycleModel::new(kind.into(), &v, None)
                .map_err(|e| CliError::BadInput(format!("vehicle {name}: {e}")))?;
            let max = ecm.ecm().glide().density().max_depth_m();
            if grid.max_depth_m() > max {
                return Err(CliError::BadInput(format!(
                    "--depth {}: beyond the density table's last row of vehicle {name} ({max} m)",
                    grid.max_depth_m()
                )));
            }
            Ok(ecm)
        })
        .collect()
}

/// Runs `sweep`.
pub fn run(a: &SweepArgs) -> Result<(), CliError> {
    let grid = a.grid()?;
    let shard = match &a.flags.shard {
        Some(s) => Shard::parse(s).map_err(bad)?,
        None => Shard::whole(),
    };
    let range = shard.range(grid.len());
    if let Some(p) = &a.flags.plot {
        plot::check_figure_path("--plot", p)?;
        check_plottable(&grid, range.end - range.start)
            .map_err(|e| CliError::BadInput(e.to_string()))?;
    }
    let models = build_models(&grid, a.flags.model)?;
    let format = a.format();
    let plotting = a.flags.plot.is_some();
    let mode = grid.mode();
    // The rows and the figure are committed together, after the work.
    let mut outs = Outputs::new();
    for v in grid.vehicles() {
        outs.input(std::path::Path::new(v));
    }
    let to_file = a.flags.output.as_deref().filter(|p| p.as_os_str() != "-");
    let out_rows = outs.reserve_opt("--output", to_file)?;
    let out_plot = outs.reserve_opt("--plot", a.flags.plot.as_deref())?;
    let mut stdout = Output::open(None)?;
    let name = to_file.map_or("stdout".to_string(), |p| p.display().to_string());
    let write_err = |e: std::io::Error| CliError::Output(format!("{name}: cannot write: {e}"));
    let mut head = Vec::new();
    if shard.is_first() {
        write_sweep_header(format, &mut head);
    }
    use std::io::Write;
    let mut points: Vec<PlotPoint> = Vec::new();
    let bar = progress_bar(Some(range.end - range.start), a.flags.quiet);
    let mut bufs: Vec<(Vec<u8>, Vec<PlotPoint>)> = vec![Default::default(); blocks_per_chunk()];
    let out: &mut (dyn Write + Send) = match out_rows {
        Some(id) => outs.stream(id),
        None => &mut stdout,
    };
    let result = out.write_all(&head).and_then(|_| {
        sweep(
            &grid,
            &models,
            range,
            &mut bufs,
            |row, (bytes, pts)| {
                write_sweep_row(format, row, bytes);
                if plotting {
                    pts.push(PlotPoint::of(row, mode));
                }
            },
            |(bytes, pts)| {
                out.write_all(bytes)?;
                bytes.clear();
                points.append(pts);
                Ok(())
            },
            &mut |done, _| bar.set_position(done),
        )
    });
    bar.finish_and_clear();
    match result {
        // A closed stdout (`| head`) ends the run quietly.
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => return Ok(()),
        Err(e) => return Err(write_err(e)),
        Ok(()) => {}
    }
    stdout.finish()?;
    if let (Some(id), Some(path)) = (out_plot, &a.flags.plot) {
        outs.put(id, &plot::draw_bytes(&sweep_figure(&grid, &points), path)?)?;
    }
    outs.commit()?;
    super::say_wrote(a.flags.quiet, &[&a.flags.output, &a.flags.plot]);
    Ok(())
}
