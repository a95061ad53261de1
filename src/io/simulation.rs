//! Outputs of `simulate`: the time series as CSV and the summary as JSON
//! (the depth / speed / pitch figure is `render::simulation`).

use std::path::Path;

use nalgebra::Vector3;
use serde::Serialize;

use super::IoError;
use super::write::AtomicFile;
use crate::model::EnergyBreakdown;
use crate::model::dynamics::{
    PhaseEnd, SimTimes, Simulation, SimulationConfig, rotation_body_to_inertial,
};
use crate::model::report::CycleReport;

/// Column names of the time-series CSV, in order.
pub const CSV_COLUMNS: &[&str] = &[
    "time_s",
    "cycle",
    "mode",
    "x_north_m",
    "y_east_m",
    "depth_m",
    "roll_deg",
    "pitch_deg",
    "heading_deg",
    "u_mps",
    "v_mps",
    "w_mps",
    "u_r_mps",
    "v_r_mps",
    "w_r_mps",
    "p_deg_s",
    "q_deg_s",
    "r_deg_s",
    "speed_mps",
    "alpha_deg",
    "beta_deg",
    "gamma_deg",
    "ballast_kg",
    "r_p1_m",
    "energy_buoyancy_j",
    "energy_pitch_j",
    "energy_control_j",
    "energy_sensors_j",
    "energy_comms_j",
    "energy_total_j",
];

/// Writes the recorded samples as CSV, atomically. Body velocities u, v, w
/// are over ground; u_r, v_r, w_r relative to the water.
pub fn write_csv(sim: &Simulation, cfg: &SimulationConfig, path: &Path) -> Result<(), IoError> {
    let mut f = AtomicFile::new(path);
    let file = path.display().to_string();
    let err = |source| IoError::Write {
        file: file.clone(),
        source,
    };
    write_csv_to(sim, cfg, &mut f).map_err(err)?;
    f.commit()
}

/// The CSV of [`write_csv`], into any writer.
pub fn write_csv_to(
    sim: &Simulation,
    cfg: &SimulationConfig,
    f: &mut impl std::io::Write,
) -> std::io::Result<()> {
    writeln!(f, "{}", CSV_COLUMNS.join(","))?;
    let vf = Vector3::from(cfg.current_ned_mps);
    for s in &sim.samples {
        let x = &s.state;
        let r = rotation_body_to_inertial(x[3], x[4], x[5]);
        let v = Vector3::new(x[6], x[7], x[8]) + r.transpose() * vf;
        let e = &s.energy;
        let d = f64::to_degrees;
        writeln!(
            f,
            "{:.3},{},{},{:.3},{:.3},{:.3},{:.4},{:.4},{:.4},{:.5},{:.5},{:.5},{:.5},{:.5},{:.5},{:.5},{:.5},{:.5},{:.5},{:.4},{:.4},{:.4},{:.6},{:.6},{:.2},{:.2},{:.2},{:.2},{:.2},{:.2}",
            s.time_s,
            // Cycles count from 1 here as legs do everywhere (the model counts from 0).
            s.cycle + 1,
            s.mode.name(),
            x[0],
            x[1],
            x[2],
            d(x[3]),
            d(x[4]),
            d(x[5]),
            v.x,
            v.y,
            v.z,
            x[6],
            x[7],
            x[8],
            d(x[9]),
            d(x[10]),
            d(x[11]),
            s.flow.speed_mps,
            d(s.flow.alpha_rad),
            d(s.flow.beta_rad),
            d(s.flow.gamma_rad),
            s.ballast_kg,
            s.r_p1_m,
            e.buoyancy,
            e.pitch,
            e.control,
            e.sensors,
            e.comms,
            e.total
        )?;
    }
    Ok(())
}

/// The glider at a phase's end, in degrees.
#[derive(Debug, Clone, Serialize)]
pub struct PhaseEndReport {
    /// Time since the cycle's start, s.
    pub time_s: f64,
    /// Depth, m.
    pub depth_m: f64,
    /// Speed through the water, m/s.
    pub speed_mps: f64,
    /// Glide angle, degrees.
    pub gamma_deg: f64,
    /// Pitch, degrees.
    pub pitch_deg: f64,
    /// Attack angle, degrees.
    pub alpha_deg: f64,
}

impl From<&PhaseEnd> for PhaseEndReport {
    fn from(p: &PhaseEnd) -> Self {
        Self {
            time_s: p.time_s,
            depth_m: p.depth_m,
            speed_mps: p.speed_mps,
            gamma_deg: p.gamma_rad.to_degrees(),
            pitch_deg: p.pitch_rad.to_degrees(),
            alpha_deg: p.alpha_rad.to_degrees(),
        }
    }
}

/// Ground displacement, m.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Displacement {
    /// North, m.
    pub north_m: f64,
    /// East, m.
    pub east_m: f64,
}

/// One simulated cycle as written out.
#[derive(Debug, Clone, Serialize)]
pub struct SimCycleReport {
    /// The cycle's number, from 1 (as the CSV's `cycle` column and the text).
    pub cycle: usize,
    /// End of the descent.
    pub descent_end: PhaseEndReport,
    /// End of the ascent.
    pub ascent_end: PhaseEndReport,
    /// Times, s.
    pub time_s: SimTimes,
    /// Energy by unit, J.
    pub energy_j: EnergyBreakdown,
    /// Ground displacement over the cycle.
    pub ground_displacement: Displacement,
    /// Deepest point, m.
    pub max_depth_m: f64,
}

/// The object `simulate --json` prints.
#[derive(Debug, Clone, Serialize)]
pub struct SimulationReport {
    /// Vehicle name.
    pub vehicle: String,
    /// Integrator description.
    pub integrator: String,
    /// Integrator steps taken.
    pub steps: usize,
    /// Current (north, east, down), m/s.
    pub current_ned_mps: [f64; 3],
    /// Battery roll angle, degrees.
    pub roll_deg: f64,
    /// The paper's model for the requested cycle (its m_b and r_p1 were flown).
    pub plan: CycleReport,
    /// Each simulated cycle.
    pub cycles: Vec<SimCycleReport>,
    /// Sum of the cycles' energies, J.
    pub total_energy_j: EnergyBreakdown,
    /// Ground displacement over all cycles.
    pub total_ground_displacement: Displacement,
}

impl SimulationReport {
    /// Builds the report.
    pub fn new(sim: &Simulation, cfg: &SimulationConfig, vehicle: &str, integrator: &str) -> Self {
        let cycles: Vec<SimCycleReport> = sim
            .cycles
            .iter()
            .enumerate()
            .map(|(i, c)| SimCycleReport {
                cycle: i + 1,
                descent_end: (&c.descent_end).into(),
                ascent_end: (&c.ascent_end).into(),
                time_s: c.times,
                energy_j: c.energy,
                ground_displacement: Displacement {
                    north_m: c.ground_displacement_m[0],
                    east_m: c.ground_displacement_m[1],
                },
                max_depth_m: c.max_depth_m,
            })
            .collect();
        let total = sim
            .cycles
            .iter()
            .fold(EnergyBreakdown::default(), |a, c| a.add(&c.energy));
        let (n, e) = sim.cycles.iter().fold((0.0, 0.0), |a, c| {
            (
                a.0 + c.ground_displacement_m[0],
                a.1 + c.ground_displacement_m[1],
            )
        });
        Self {
            vehicle: vehicle.to_string(),
            integrator: integrator.to_string(),
            steps: sim.steps,
            current_ned_mps: cfg.current_ned_mps,
            roll_deg: cfg.roll_rad.to_degrees(),
            plan: CycleReport::new(&sim.plan, cfg.setting.depth_m),
            cycles,
            total_energy_j: total,
            total_ground_displacement: Displacement {
                north_m: n,
                east_m: e,
            },
        }
    }
}
