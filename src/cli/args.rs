//! Flags shared by several subcommands: one work cycle, and the files a
//! planning command writes.

use std::path::PathBuf;

use clap::Args;

use super::{CliError, check_range};
use crate::io::mission::{knots_hint, radians_hint};
use crate::io::write::{OutputId, Outputs};
use crate::model::{CycleConditions, CycleSetting, PhaseSetting};
use crate::render::plot::check_figure_path;

/// The flags that describe one work cycle.
#[derive(Debug, Clone, Args)]
pub struct CycleArgs {
    /// Speed through the water V_r, m/s (both phases unless --speed-ascent).
    #[arg(
        long,
        value_name = "MPS",
        allow_negative_numbers = true,
        required = true
    )]
    pub speed: Option<f64>,
    /// Glide angle |gamma|, degrees (both phases unless --gamma-ascent).
    #[arg(
        long,
        value_name = "DEG",
        allow_negative_numbers = true,
        required = true
    )]
    pub gamma: Option<f64>,
    /// Dive depth z, m.
    #[arg(long, value_name = "M", allow_negative_numbers = true, required = true)]
    pub depth: Option<f64>,
    /// Ascent speed V_r2, m/s.
    #[arg(long, value_name = "MPS", allow_negative_numbers = true)]
    pub speed_ascent: Option<f64>,
    /// Ascent |gamma_2|, degrees.
    #[arg(long, value_name = "DEG", allow_negative_numbers = true)]
    pub gamma_ascent: Option<f64>,
    /// Vertical current V_f3, m/s, positive down (NED).
    #[arg(
        long,
        value_name = "MPS",
        default_value_t = 0.0,
        allow_hyphen_values = true
    )]
    pub current_down: f64,
    /// Surface time per cycle with the control unit on, s.
    #[arg(
        long,
        value_name = "S",
        default_value_t = 0.0,
        allow_negative_numbers = true
    )]
    pub t_add: f64,
    /// Communication time per cycle, s.
    #[arg(
        long,
        value_name = "S",
        default_value_t = 0.0,
        allow_negative_numbers = true
    )]
    pub t_com: f64,
    /// Built-in vehicle name or a vehicle JSON file.
    #[arg(long, value_name = "NAME|PATH", default_value = "petrel-ii")]
    pub vehicle: String,
}

impl CycleArgs {
    /// The cycle setting and conditions these flags describe, range-checked.
    pub fn setting(&self) -> Result<(CycleSetting, CycleConditions), CliError> {
        // Clap requires the three (simulate --plan fills them from plan.json).
        let given = |flag: &str, v: Option<f64>| {
            v.ok_or_else(|| CliError::BadInput(format!("{flag} is required")))
        };
        let speed = check_range("--speed", given("--speed", self.speed)?, 1e-6, 10.0)?;
        let gamma = check_range("--gamma", given("--gamma", self.gamma)?, 1e-6, 89.999)?;
        let depth = check_range("--depth", given("--depth", self.depth)?, 1e-3, 12_000.0)?;
        let speed2 = match self.speed_ascent {
            Some(v) => check_range("--speed-ascent", v, 1e-6, 10.0)?,
            None => speed,
        };
        let gamma2 = match self.gamma_ascent {
            Some(v) => check_range("--gamma-ascent", v, 1e-6, 89.999)?,
            None => gamma,
        };
        let hints = [
            knots_hint("--speed", speed, speed),
            self.speed_ascent
                .and_then(|v| knots_hint("--speed-ascent", v, v)),
            radians_hint("--gamma", gamma, gamma),
            self.gamma_ascent
                .and_then(|g| radians_hint("--gamma-ascent", g, g)),
        ];
        for h in hints.into_iter().flatten() {
            eprintln!("warning: {h}");
        }
        let cond = CycleConditions {
            current_down_mps: check_range("--current-down", self.current_down, -10.0, 10.0)?,
            t_add_s: check_range("--t-add", self.t_add, 0.0, 1e7)?,
            t_com_s: check_range("--t-com", self.t_com, 0.0, 1e7)?,
        };
        // As missions refuse surface.t_com_s > surface.t_add_s.
        if cond.t_com_s > cond.t_add_s {
            return Err(CliError::BadInput(format!(
                "--t-com {}: the modem time is part of the surface time and cannot exceed --t-add ({} s)",
                self.t_com, self.t_add
            )));
        }
        Ok((
            CycleSetting {
                descent: PhaseSetting::from_deg(speed, gamma),
                ascent: PhaseSetting::from_deg(speed2, gamma2),
                depth_m: depth,
            },
            cond,
        ))
    }
}

/// The files a planning command writes beside its table (`optimize`,
/// `route`, `replan`, `replay`): its result, its figure and its report.
/// Each is reserved before the work ([`PlanOutputArgs::reserve`]) and all
/// are committed together at the end, or none changes.
#[derive(Debug, Clone, Default, Args)]
pub struct PlanOutputArgs {
    /// Write the result here (atomically): the plan as JSON (`replan`: a
    /// dive older than the plan already there is refused); `replay`: the
    /// per-leg table as CSV.
    #[arg(long, short, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Draw the figure (.svg or .png): the plan's map at true aspect (legs
    /// coloured by energy per km, current arrows, land; `route` adds the
    /// straight legs and the GGS2-style route); `replay`: measured,
    /// modelled and planned energy per km along the deployment.
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
    /// Write a self-contained HTML report (warnings first, summary, the
    /// figure, the leg table); it loads nothing from the network.
    #[arg(long, value_name = "FILE.html")]
    pub report: Option<PathBuf>,
}

/// What a whole plan writes and prints (`optimize`, `route`, `merge`): its
/// files, its track files and how the result shows on the terminal. With
/// the mission's path it makes the command's
/// [`PlanOutputs`](super::optimize::PlanOutputs).
#[derive(Debug, Clone, Default, Args)]
pub struct PlanShowArgs {
    /// The plan (`-o`), its map (`--plot`: `route`'s also draws the
    /// straight legs dashed and the GGS2-style route) and its HTML report.
    #[command(flatten)]
    pub out: PlanOutputArgs,
    /// The route as GeoJSON, KML, GPX.
    #[command(flatten)]
    pub track: TrackFileArgs,
    /// Print the plan JSON on stdout instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Quiet: no progress bar or messages, no table, no summary line
    /// (errors and warnings still go to stderr; `--json` still prints the
    /// plan).
    #[arg(long, short)]
    pub quiet: bool,
    /// Every column of the table (default: the columns that fit 100
    /// characters).
    #[arg(long)]
    pub wide: bool,
    /// Shade the map (--plot, --report) where the ensemble's members
    /// disagree (red) and agree (blue) at the start, for the deepest dive;
    /// ensemble missions only.
    #[arg(long)]
    pub agreement: bool,
}

/// A plan's track files (`optimize`, `route`). x/y missions need an
/// `origin` for them.
#[derive(Debug, Clone, Default, Args)]
pub struct TrackFileArgs {
    /// Write the route as GeoJSON here: legs (cut at the antimeridian) with
    /// their settings, waypoints as points.
    #[arg(long, value_name = "FILE")]
    pub geojson: Option<PathBuf>,
    /// Write the route as KML here (Google Earth): legs coloured by energy
    /// per km, their settings in the pop-ups, named waypoints.
    #[arg(long, value_name = "FILE")]
    pub kml: Option<PathBuf>,
    /// Write the route as GPX 1.1 here (chart plotters, OpenCPN): the
    /// waypoints and one route through them.
    #[arg(long, value_name = "FILE")]
    pub gpx: Option<PathBuf>,
}

impl TrackFileArgs {
    /// The flags given a file, with it.
    fn flags(&self) -> [(&'static str, &Option<PathBuf>); 3] {
        [
            ("--geojson", &self.geojson),
            ("--kml", &self.kml),
            ("--gpx", &self.gpx),
        ]
    }
}

/// The outputs a command reserved: each flag given and its file.
#[derive(Debug, Default)]
pub struct ReservedOutputs(Vec<(&'static str, OutputId)>);

impl ReservedOutputs {
    /// Writes `bytes` to the file of `flag` (`"--output"`, `"--plot"`, ...);
    /// nothing when the flag was not given.
    pub fn put(&self, outs: &mut Outputs, flag: &str, bytes: &[u8]) -> Result<(), CliError> {
        if let Some((_, id)) = self.0.iter().find(|(f, _)| *f == flag) {
            outs.put(*id, bytes)?;
        }
        Ok(())
    }

    /// True when `flag` was given a file.
    pub fn has(&self, flag: &str) -> bool {
        self.0.iter().any(|(f, _)| *f == flag)
    }
}

impl PlanOutputArgs {
    /// Refuses what the names alone tell is wrong (a figure not .svg or
    /// .png), before anything is read.
    pub fn check(&self) -> Result<(), CliError> {
        if let Some(p) = &self.plot {
            check_figure_path("--plot", p)?;
        }
        Ok(())
    }

    /// Refuses a file whose folder does not exist, naming the flag, with
    /// no temporary made (so before a `--watch` sets its signal handlers).
    pub fn check_folders(&self) -> Result<(), CliError> {
        for (flag, p) in self.files(None) {
            let Some(p) = p.as_deref().filter(|p| p.as_os_str() != "-") else {
                continue;
            };
            let dir = p
                .parent()
                .filter(|d| !d.as_os_str().is_empty())
                .unwrap_or(std::path::Path::new("."));
            if !dir.is_dir() {
                return Err(CliError::Output(format!(
                    "{flag} {}: the folder {} does not exist",
                    p.display(),
                    dir.display()
                )));
            }
        }
        Ok(())
    }

    /// The flags given a file, in the order they are reserved and named:
    /// `--output`, the `track` files (where the command has them),
    /// `--plot`, `--report`.
    pub fn files<'a>(
        &'a self,
        track: Option<&'a TrackFileArgs>,
    ) -> Vec<(&'static str, &'a Option<PathBuf>)> {
        let mut v = vec![("--output", &self.output)];
        v.extend(track.iter().flat_map(|t| t.flags()));
        v.extend([("--plot", &self.plot), ("--report", &self.report)]);
        v
    }

    /// Checks every output given ([`PlanOutputArgs::check`], then each can
    /// be written, is not a folder, not an input declared in `outs`, not
    /// given twice) and reserves it. Call it before the work, so a bad
    /// path costs no planning; inputs declared later are checked at the
    /// commit.
    pub fn reserve(
        &self,
        outs: &mut Outputs,
        track: Option<&TrackFileArgs>,
    ) -> Result<ReservedOutputs, CliError> {
        self.check()?;
        let mut ids = Vec::new();
        for (flag, p) in self.files(track) {
            if let Some(id) = outs.reserve_opt(flag, p.as_deref())? {
                ids.push((flag, id));
            }
        }
        Ok(ReservedOutputs(ids))
    }

    /// The "wrote ..." line's files, in [`PlanOutputArgs::files`]' order.
    pub fn say_wrote(&self, quiet: bool, track: Option<&TrackFileArgs>) {
        let files: Vec<&Option<PathBuf>> = self.files(track).into_iter().map(|(_, p)| p).collect();
        super::say_wrote(quiet, &files);
    }
}
