//! `glider-plan simulate`: work cycles flown by the 6-DOF model.

use std::fmt::Write as _;
use std::io::IsTerminal as _;
use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};

use super::args::CycleArgs;
use super::{CliError, check_range, print_stdout};
use crate::app::export::plan_leg;
use crate::app::{LoadedMission, load_mission};
use crate::current::LocalCurrent;
use crate::io::load_vehicle;
use crate::io::simulation::{SimulationReport, write_csv_to};
use crate::io::write::Outputs;
use crate::model::dynamics::{
    DepthCurrent, Integrator, SimError, Simulation, SimulationConfig, Simulator,
};
use crate::render::plot::{check_figure_path, draw_bytes};
use crate::render::simulation::figure;

/// `--integrator`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum IntegratorKind {
    /// Fixed-step 4th-order Runge-Kutta (`--step`).
    Rk4,
    /// Adaptive Dormand-Prince 5(4) (`--rtol`, `--max-step`).
    Adaptive,
}

/// Flags of `simulate`.
#[derive(Debug, Clone, Args)]
// --plan gives the settings instead of --speed, --gamma and --depth.
#[command(
    mut_arg("speed", |a| a.required(false).required_unless_present("plan")),
    mut_arg("gamma", |a| a.required(false).required_unless_present("plan")),
    mut_arg("depth", |a| a.required(false).required_unless_present("plan"))
)]
pub struct SimulateArgs {
    /// The requested cycle (its ECM settings are flown open loop).
    #[command(flatten)]
    pub cycle: CycleArgs,
    /// Current toward north V_f1, m/s.
    #[arg(
        long,
        value_name = "MPS",
        default_value_t = 0.0,
        allow_hyphen_values = true
    )]
    pub current_north: f64,
    /// Current toward east V_f2, m/s.
    #[arg(
        long,
        value_name = "MPS",
        default_value_t = 0.0,
        allow_hyphen_values = true
    )]
    pub current_east: f64,
    /// Battery roll angle xi, degrees (turns the glider).
    #[arg(
        long,
        value_name = "DEG",
        default_value_t = 0.0,
        allow_hyphen_values = true
    )]
    pub roll: f64,
    /// Initial heading, degrees from north.
    #[arg(
        long,
        value_name = "DEG",
        default_value_t = 0.0,
        allow_hyphen_values = true
    )]
    pub heading: f64,
    /// Number of work cycles.
    #[arg(long, value_name = "N", default_value_t = 1)]
    pub cycles: usize,
    /// Integrator.
    #[arg(long, value_enum, default_value_t = IntegratorKind::Adaptive)]
    pub integrator: IntegratorKind,
    /// RK4 step, s (at most about 0.1 s with a roll angle: the roll mode is stiff).
    #[arg(
        long,
        value_name = "S",
        default_value_t = 0.1,
        allow_negative_numbers = true
    )]
    pub step: f64,
    /// Adaptive integrator's relative tolerance.
    #[arg(
        long,
        value_name = "TOL",
        default_value_t = 1e-7,
        allow_negative_numbers = true
    )]
    pub rtol: f64,
    /// Adaptive integrator's longest step, s.
    #[arg(
        long,
        value_name = "S",
        default_value_t = 20.0,
        allow_negative_numbers = true
    )]
    pub max_step: f64,
    /// Time between rows of the time series, s.
    #[arg(
        long,
        value_name = "S",
        default_value_t = 5.0,
        allow_negative_numbers = true
    )]
    pub sample_interval: f64,
    /// Write the time series to this CSV file.
    #[arg(long, short, value_name = "FILE.csv")]
    pub output: Option<PathBuf>,
    /// Draw depth, speed and pitch against time (.svg or .png).
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
    /// Print the summary as one JSON object.
    #[arg(long)]
    pub json: bool,
    /// No progress bar (it is shown on stderr for several cycles, only when
    /// stderr is a terminal).
    #[arg(long, short)]
    pub quiet: bool,
    /// Fly in a mission's conditions: its vehicle, density, surface times,
    /// vertical current, and its current (depth-varying where the field
    /// is) at the start of leg `--leg`, heading along that leg (`-` reads
    /// the mission from standard input).
    #[arg(long, value_name = "FILE.json")]
    pub mission: Option<PathBuf>,
    /// With --mission: which leg, numbered from 1 as in the plan table and plan.json.
    #[arg(long, value_name = "N", default_value_t = 1, requires = "mission")]
    pub leg: usize,
    /// With --mission: fly leg --leg as this plan.json (from `optimize
    /// --plan`) plans it, its speeds, angles and depth, instead of
    /// --speed, --gamma and --depth.
    #[arg(
        long,
        value_name = "PLAN.json",
        requires = "mission",
        conflicts_with_all = ["speed", "gamma", "depth", "speed_ascent", "gamma_ascent"]
    )]
    pub plan: Option<PathBuf>,
}

/// The cycle flags with leg `--leg`'s settings from `--plan` filled in.
fn cycle_of_plan(a: &SimulateArgs, plan: &Path, m: &LoadedMission) -> Result<CycleArgs, CliError> {
    let names = &m.mission.waypoint_names;
    let name = |k: usize| names.get(k).map_or("", String::as_str);
    let i = a.leg.saturating_sub(1);
    let l = plan_leg(plan, a.leg, &m.vehicle, (name(i), name(i + 1)))?;
    let [down, up] = l.phases;
    Ok(CycleArgs {
        speed: Some(down.speed_mps),
        gamma: Some(down.gamma_abs_deg),
        depth: Some(l.depth_m),
        speed_ascent: Some(up.speed_mps),
        gamma_ascent: Some(up.gamma_abs_deg),
        ..a.cycle.clone()
    })
}

/// A leg's current (at its first segment) as the simulator meets it: the
/// field's value at the glider's depth, not its depth average.
struct LegCurrent {
    local: LocalCurrent,
    down_mps: f64,
    /// The moment the current is taken at (the mission's start), s.
    time_s: f64,
}

impl LegCurrent {
    fn horizontal(&self, z: f64) -> (f64, f64) {
        let c = self.local.at(z, self.time_s);
        (c.north_mps, c.east_mps)
    }
}

impl DepthCurrent for LegCurrent {
    fn current_ned_mps(&self, depth_m: f64) -> [f64; 3] {
        let (n, e) = self.horizontal(depth_m);
        [n, e, self.down_mps]
    }
    fn shear_per_s(&self, depth_m: f64) -> [f64; 3] {
        // Piecewise linear in depth: a half-metre central difference is the
        // slope everywhere but within 0.5 m of a knot.
        const H: f64 = 0.5;
        let z0 = (depth_m - H).max(0.0);
        let z1 = depth_m + H;
        let (a, b) = (self.horizontal(z0), self.horizontal(z1));
        [(b.0 - a.0) / (z1 - z0), (b.1 - a.1) / (z1 - z0), 0.0]
    }
}

/// Runs `simulate`.
pub fn run(a: &SimulateArgs) -> Result<(), CliError> {
    let loaded = match &a.mission {
        Some(p) => Some(load_mission(p, crate::plan::WaterUse::Track)?),
        None => None,
    };
    let cycle = match (&a.plan, &loaded) {
        (Some(plan), Some(m)) => cycle_of_plan(a, plan, m)?,
        _ => a.cycle.clone(),
    };
    let (setting, conditions) = cycle.setting()?;
    let north = check_range("--current-north", a.current_north, -5.0, 5.0)?;
    let east = check_range("--current-east", a.current_east, -5.0, 5.0)?;
    let roll = check_range("--roll", a.roll, -90.0, 90.0)?;
    let heading = check_range("--heading", a.heading, -360.0, 360.0)?;
    if !(1..=10_000).contains(&a.cycles) {
        return Err(CliError::BadInput(format!(
            "--cycles {}: must be between 1 and 10000",
            a.cycles
        )));
    }
    let (integrator, label) = integrator(a)?;
    let interval = check_range("--sample-interval", a.sample_interval, 0.01, 3600.0)?;
    check_output_names(a)?;
    let mut outs = Outputs::new();
    for p in a.mission.iter().chain(&a.plan) {
        outs.input(p);
    }
    outs.input(std::path::Path::new(&a.cycle.vehicle));
    let out_csv = outs.reserve_opt("--output", a.output.as_deref())?;
    let out_plot = outs.reserve_opt("--plot", a.plot.as_deref())?;
    let mut conditions = conditions;
    let mut heading_rad = heading.to_radians();
    let (vehicle, density, leg_current) = match (&a.mission, loaded) {
        (Some(path), Some(m)) => {
            let uniform_given = north != 0.0 || east != 0.0 || a.cycle.current_down != 0.0;
            let surface_given = a.cycle.t_add != 0.0 || a.cycle.t_com != 0.0;
            if uniform_given || surface_given || a.cycle.vehicle != "petrel-ii" {
                return Err(CliError::BadInput(
                    "--mission gives the vehicle, currents and surface times: drop --vehicle, --current-*, --t-add and --t-com".into(),
                ));
            }
            for w in &m.warnings {
                eprintln!("warning: {}: {w}", path.display());
            }
            for f in &m.files {
                outs.input(f);
            }
            let Some(leg) = a.leg.checked_sub(1).and_then(|i| m.mission.legs.get(i)) else {
                return Err(CliError::BadInput(format!(
                    "--leg {}: the mission has legs 1 to {}",
                    a.leg,
                    m.mission.legs.len()
                )));
            };
            let local = leg
                .segments
                .first()
                .map(|s| s.current.clone())
                .unwrap_or(LocalCurrent::Uniform(Default::default()));
            conditions = m.mission.cond;
            heading_rad = leg.bearing_rad;
            let down_mps = conditions.current_down_mps;
            let time_s = m.mission.start_s.unwrap_or(0.0);
            (
                m.vehicle,
                m.density,
                Some(LegCurrent {
                    local,
                    down_mps,
                    time_s,
                }),
            )
        }
        _ => (load_vehicle(&a.cycle.vehicle, None)?, None, None),
    };
    let sim = Simulator::new(&vehicle, density)
        .map_err(|e| CliError::BadInput(format!("vehicle: {e}")))?;
    let max = sim.ecm().glide().density().max_depth_m();
    if setting.depth_m > max {
        return Err(CliError::BadInput(format!(
            "--depth {}: beyond the density table's last row ({max} m)",
            setting.depth_m
        )));
    }
    let cfg = SimulationConfig {
        setting,
        conditions,
        current_ned_mps: match &leg_current {
            // The current at the surface stands for the field in the CSV's
            // over-ground velocities.
            Some(c) => c.current_ned_mps(0.0),
            None => [north, east, conditions.current_down_mps],
        },
        roll_rad: roll.to_radians(),
        heading_rad,
        cycles: a.cycles,
        integrator,
        sample_interval_s: (a.output.is_some() || a.plot.is_some()).then_some(interval),
    };
    let current: &dyn DepthCurrent = match &leg_current {
        Some(c) => c,
        None => &cfg.current_ned_mps,
    };
    let out = fly(a, &sim, &cfg, current)?;
    if let Some(id) = out_csv {
        let s = outs.stream(id);
        write_csv_to(&out, &cfg, s).map_err(|source| crate::io::IoError::Write {
            file: s.path().display().to_string(),
            source,
        })?;
    }
    if let (Some(id), Some(p)) = (out_plot, &a.plot) {
        let title = format!(
            "{}: {} cycle(s) to {:.0} m",
            vehicle.name, a.cycles, setting.depth_m
        );
        outs.put(id, &draw_bytes(&figure(&out, &title), p)?)?;
    }
    outs.commit()?;
    let report = SimulationReport::new(&out, &cfg, &vehicle.name, &label);
    if a.json {
        let s =
            serde_json::to_string_pretty(&report).map_err(|e| CliError::Output(e.to_string()))?;
        print_stdout(&(s + "\n"))?;
    } else if !a.quiet {
        print_stdout(&readable(&report))?;
    }
    super::say_wrote(a.quiet, &[&a.output, &a.plot]);
    Ok(())
}

/// The integrator the flags ask for, checked, and its label for the report.
fn integrator(a: &SimulateArgs) -> Result<(Integrator, String), CliError> {
    let h = check_range("--step", a.step, 1e-3, 5.0)?;
    let rtol = check_range("--rtol", a.rtol, 1e-12, 1e-2)?;
    let max = check_range("--max-step", a.max_step, 1e-2, 600.0)?;
    Ok(match a.integrator {
        IntegratorKind::Rk4 => (Integrator::Rk4 { step_s: h }, format!("rk4, step {h} s")),
        IntegratorKind::Adaptive => (
            Integrator::DormandPrince {
                rtol,
                atol: rtol * 1e-2,
                max_step_s: max,
            },
            format!("dormand-prince, rtol {rtol}, max step {max} s"),
        ),
    })
}

/// Refuses `--output` and `--plot` paths that name no file, and a plot
/// that is not `.svg` or `.png`, before any work is done.
fn check_output_names(a: &SimulateArgs) -> Result<(), CliError> {
    for (flag, p) in [("--output", &a.output), ("--plot", &a.plot)] {
        if let Some(p) = p
            && p.file_name().is_none()
        {
            return Err(CliError::BadInput(format!(
                "{flag} {}: not a file name",
                p.display()
            )));
        }
    }
    if let Some(p) = &a.plot {
        check_figure_path("--plot", p)?;
    }
    Ok(())
}

/// Flies the cycles, with a progress bar on a terminal unless `--quiet`.
fn fly(
    a: &SimulateArgs,
    sim: &Simulator,
    cfg: &SimulationConfig,
    current: &dyn DepthCurrent,
) -> Result<Simulation, CliError> {
    let bar = (!a.quiet && a.cycles > 1 && std::io::stderr().is_terminal()).then(|| {
        let b = indicatif::ProgressBar::new(a.cycles as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} cycles {elapsed}")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b
    });
    let result = sim.run_in(cfg, current, &mut |n| {
        if let Some(b) = &bar {
            b.set_position(n as u64);
        }
    });
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    result.map_err(|e| match e {
        SimError::Infeasible(_) => CliError::Infeasible(e.to_string()),
        SimError::Stalled { .. } | SimError::Diverged { .. } => CliError::Infeasible(e.to_string()),
    })
}

fn readable(r: &SimulationReport) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "{}: {} simulated cycle(s), {} ({} steps)",
        r.vehicle,
        r.cycles.len(),
        r.integrator,
        r.steps
    );
    for c in &r.cycles {
        let (d, u) = (&c.descent_end, &c.ascent_end);
        let _ = writeln!(
            o,
            "  cycle {}: descent end V_r {:.4} m/s gamma {:+.2} deg pitch {:+.2} deg at {:.1} s; ascent end V_r {:.4} m/s gamma {:+.2} deg pitch {:+.2} deg at {:.1} s",
            c.cycle,
            d.speed_mps,
            d.gamma_deg,
            d.pitch_deg,
            d.time_s,
            u.speed_mps,
            u.gamma_deg,
            u.pitch_deg,
            u.time_s
        );
        let t = &c.time_s;
        let _ = writeln!(
            o,
            "    time descent {:.1} s  inflection {:.1} s  ascent {:.1} s  navigation {:.1} s; deepest {:.1} m; ground {:.1} m N {:.1} m E",
            t.descent_s,
            t.inflection_s,
            t.ascent_s,
            t.navigation_s,
            c.max_depth_m,
            c.ground_displacement.north_m,
            c.ground_displacement.east_m
        );
        let e = &c.energy_j;
        let _ = writeln!(
            o,
            "    energy buoyancy {:.1} J  pitch {:.1} J  control {:.1} J  sensors {:.1} J  comms {:.1} J  total {:.1} J",
            e.buoyancy, e.pitch, e.control, e.sensors, e.comms, e.total
        );
    }
    let p = &r.plan;
    let _ = writeln!(
        o,
        "  paper model: navigation {} s, total {} J",
        p.time_s
            .navigation
            .map_or("-".into(), |v| format!("{v:.1}")),
        p.energy_j.total.map_or("-".into(), |v| format!("{v:.1}"))
    );
    o
}
