//! `glider-plan evaluate`: one work cycle.

use std::fmt::Write as _;

use clap::Args;

use super::args::CycleArgs;
use super::{CliError, ModelKind, build_model, print_stdout};
use crate::io::load_vehicle;
use crate::model::report::{CycleReport, PhaseReport};
use crate::model::{CycleConditions, CycleModel, CycleSetting};

/// Flags of `evaluate`.
#[derive(Debug, Clone, Args)]
pub struct EvaluateArgs {
    /// The cycle.
    #[command(flatten)]
    pub cycle: CycleArgs,
    /// Which cycle model: the paper's (final speeds) or depth-resolved.
    #[arg(long, value_enum, default_value_t = ModelKind::Paper)]
    pub model: ModelKind,
    /// Print one JSON object instead of the readable report.
    #[arg(long)]
    pub json: bool,
}

impl EvaluateArgs {
    /// The cycle setting and conditions these flags describe, range-checked.
    pub fn setting(&self) -> Result<(CycleSetting, CycleConditions), CliError> {
        self.cycle.setting()
    }
}

/// Runs `evaluate`.
pub fn run(a: &EvaluateArgs) -> Result<(), CliError> {
    let (setting, cond) = a.setting()?;
    let vehicle = load_vehicle(&a.cycle.vehicle, None)?;
    let model = build_model(a.model, &vehicle)?;
    let max = model.ecm().glide().density().max_depth_m();
    if setting.depth_m > max {
        return Err(CliError::BadInput(format!(
            "--depth {}: beyond the density table's last row ({max} m)",
            setting.depth_m
        )));
    }
    let r = model.evaluate_cycle(&setting, &cond);
    let report = CycleReport::new(&r, setting.depth_m);
    if a.json {
        #[derive(serde::Serialize)]
        struct Out<'a> {
            model: &'static str,
            #[serde(flatten)]
            report: &'a CycleReport,
        }
        let out = Out {
            model: a.model.name(),
            report: &report,
        };
        let s = serde_json::to_string_pretty(&out).map_err(|e| CliError::Output(e.to_string()))?;
        print_stdout(&(s + "\n"))?;
    } else {
        print_stdout(&readable(&vehicle.name, a.model.name(), &report))?;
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

fn readable(vehicle: &str, model: &str, r: &CycleReport) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{vehicle}: one cycle to {:.1} m ({model} model) — {}",
        r.depth_m,
        if r.feasible { "feasible" } else { "INFEASIBLE" }
    );
    if model == ModelKind::DepthResolved.name() {
        let _ = writeln!(
            out,
            "  (V_r, gamma, w: phase means over depth; alpha, pitch, m_b, r_p1: set at the phase's end)"
        );
    }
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
