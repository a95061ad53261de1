//! `glider-plan evaluate`: one work cycle.

use std::fmt::Write as _;

use clap::Args;

use super::{CliError, check_range, print_stdout};
use crate::io::load_vehicle;
use crate::io::report::{CycleReport, PhaseReport};
use crate::model::{CycleConditions, CycleSetting, Ecm, PhaseSetting};

/// Flags of `evaluate`.
#[derive(Debug, Clone, Args)]
pub struct EvaluateArgs {
    /// Speed through the water V_r, m/s (both phases unless --speed-ascent).
    #[arg(long, value_name = "MPS")]
    pub speed: f64,
    /// Glide angle |gamma|, degrees (both phases unless --gamma-ascent).
    #[arg(long, value_name = "DEG")]
    pub gamma: f64,
    /// Dive depth z, m.
    #[arg(long, value_name = "M")]
    pub depth: f64,
    /// Ascent speed V_r2, m/s.
    #[arg(long, value_name = "MPS")]
    pub speed_ascent: Option<f64>,
    /// Ascent |gamma_2|, degrees.
    #[arg(long, value_name = "DEG")]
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
    #[arg(long, value_name = "S", default_value_t = 0.0)]
    pub t_add: f64,
    /// Communication time per cycle, s.
    #[arg(long, value_name = "S", default_value_t = 0.0)]
    pub t_com: f64,
    /// Built-in vehicle name or a vehicle JSON file.
    #[arg(long, value_name = "NAME|PATH", default_value = "petrel-ii")]
    pub vehicle: String,
    /// Print one JSON object instead of the readable report.
    #[arg(long)]
    pub json: bool,
}

impl EvaluateArgs {
    /// The cycle setting and conditions these flags describe, range-checked.
    pub fn setting(&self) -> Result<(CycleSetting, CycleConditions), CliError> {
        let speed = check_range("--speed", self.speed, 1e-6, 10.0)?;
        let gamma = check_range("--gamma", self.gamma, 1e-6, 89.999)?;
        let depth = check_range("--depth", self.depth, 1e-3, 12_000.0)?;
        let speed2 = match self.speed_ascent {
            Some(v) => check_range("--speed-ascent", v, 1e-6, 10.0)?,
            None => speed,
        };
        let gamma2 = match self.gamma_ascent {
            Some(v) => check_range("--gamma-ascent", v, 1e-6, 89.999)?,
            None => gamma,
        };
        let cond = CycleConditions {
            current_down_mps: check_range("--current-down", self.current_down, -10.0, 10.0)?,
            t_add_s: check_range("--t-add", self.t_add, 0.0, 1e7)?,
            t_com_s: check_range("--t-com", self.t_com, 0.0, 1e7)?,
        };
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

/// Runs `evaluate`.
pub fn run(a: &EvaluateArgs) -> Result<(), CliError> {
    let (setting, cond) = a.setting()?;
    let vehicle = load_vehicle(&a.vehicle, None)?;
    let ecm = Ecm::new(&vehicle).map_err(|e| CliError::BadInput(format!("vehicle: {e}")))?;
    let max = ecm.glide().density().max_depth_m();
    if setting.depth_m > max {
        return Err(CliError::BadInput(format!(
            "--depth {}: beyond the density table's last row ({max} m)",
            setting.depth_m
        )));
    }
    let r = ecm.evaluate(&setting, &cond);
    let report = CycleReport::new(&r, setting.depth_m);
    if a.json {
        let s =
            serde_json::to_string_pretty(&report).map_err(|e| CliError::Output(e.to_string()))?;
        print_stdout(&(s + "\n"));
    } else {
        print_stdout(&readable(&vehicle.name, &report));
    }
    Ok(())
}

fn opt(v: Option<f64>, scale: f64, prec: usize) -> String {
    match v {
        Some(x) => format!("{:.*}", prec, x * scale),
        None => "-".into(),
    }
}

fn phase_lines(out: &mut String, name: &str, p: &PhaseReport) {
    let _ = writeln!(
        out,
        "  {name:<8} V_r {:.3} m/s  gamma {:+.2} deg  alpha {} deg  pitch {} deg  m_b {} kg  oil {} mL  r_p1 {} mm  w {:.3} m/s  {}",
        p.speed_mps,
        p.gamma_deg,
        opt(p.alpha_deg, 1.0, 2),
        opt(p.pitch_deg, 1.0, 2),
        opt(p.ballast_kg, 1.0, 4),
        opt(p.oil_ml, 1.0, 1),
        opt(p.r_p1_m, 1e3, 2),
        p.vertical_speed_mps,
        if p.feasible { "ok" } else { "INFEASIBLE" }
    );
    for v in &p.violations {
        let _ = writeln!(out, "           - {}", v.message);
    }
}

fn readable(vehicle: &str, r: &CycleReport) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{vehicle}: one cycle to {:.1} m — {}",
        r.depth_m,
        if r.feasible { "feasible" } else { "INFEASIBLE" }
    );
    phase_lines(&mut out, "descent", &r.descent);
    phase_lines(&mut out, "ascent", &r.ascent);
    let t = &r.time_s;
    let _ = writeln!(
        out,
        "  time     descent {} s  ascent {} s  navigation {} s  cycle {} s",
        opt(t.descent, 1.0, 1),
        opt(t.ascent, 1.0, 1),
        opt(t.navigation, 1.0, 1),
        opt(t.cycle, 1.0, 1)
    );
    let _ = writeln!(
        out,
        "  oil moved {} mL per cycle",
        opt(r.oil_volume_m3, 1e6, 1)
    );
    let e = &r.energy_j;
    let _ = writeln!(
        out,
        "  energy   buoyancy {} J  pitch {} J  control {} J  sensors {} J  comms {} J  total {} J ({} kJ)",
        opt(e.buoyancy, 1.0, 1),
        opt(e.pitch, 1.0, 1),
        opt(e.control, 1.0, 1),
        opt(e.sensors, 1.0, 1),
        opt(e.comms, 1.0, 1),
        opt(e.total, 1.0, 1),
        opt(e.total, 1e-3, 2),
    );
    out
}
