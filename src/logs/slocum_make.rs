//! `vehicle from-slocum`: a vehicle from what a Slocum's own logs give
//! ([`super::slocum_vehicle`]), the rest from the built-in Slocum G2, every
//! defaulted value named.

use super::envelope::cap_ballast_at_max_buoy;
use super::slocum_envelope::slocum_envelope;
use super::slocum_vehicle::{
    SensorOnTime, SlocumFacts, SlocumPowers, sensors_on_time, slocum_powers,
};
use crate::model::Vehicle;
use crate::model::vehicle::Sensor;

/// Metres per inch (the Slocum's battery position is in inches).
const M_PER_IN: f64 = 0.0254;

/// A vehicle made from a Slocum's logs, with what the pilot should know.
#[derive(Debug, Clone, PartialEq)]
pub struct SlocumVehicle {
    /// The vehicle.
    pub vehicle: Vehicle,
    /// The powers measured.
    pub powers: SlocumPowers,
    /// The science sensors' sampling.
    pub sensors: Vec<SensorOnTime>,
    /// Values taken from the logs, `field = value (from)`.
    pub from_logs: Vec<String>,
    /// Values defaulted (the built-in slocum-g2's), `field = value`.
    pub defaulted: Vec<String>,
    /// Other notes, one line each.
    pub notes: Vec<String>,
}

impl SlocumVehicle {
    /// The grouped warnings: what was defaulted in one line, then the notes.
    pub fn warnings(&self) -> Vec<String> {
        let mut w = Vec::new();
        if !self.defaulted.is_empty() {
            w.push(format!(
                "defaulted (not in this glider's logs; the built-in slocum-g2's): {}",
                self.defaulted.join("; ")
            ));
        }
        w.extend(self.notes.iter().cloned());
        w
    }
}

/// Sets `slot` from the logs, or records it defaulted.
fn take(
    slot: &mut f64,
    value: Option<f64>,
    field: &str,
    from: &str,
    took: &mut Vec<String>,
    defaulted: &mut Vec<String>,
) {
    match value.filter(|v| v.is_finite() && *v > 0.0) {
        Some(v) => {
            *slot = v;
            took.push(format!("{field} = {v:.6} ({from})"));
        }
        None => defaulted.push(format!("{field} = {slot}")),
    }
}

/// The vehicle `facts` give on `base` (the built-in slocum-g2). An error
/// (text) when the logs have no coulomb counter over a diving segment:
/// without it no power is measured.
// Long because: one rule per vehicle field, each with its source, read top to bottom.
pub fn slocum_vehicle(facts: &SlocumFacts, base: &Vehicle) -> Result<SlocumVehicle, String> {
    let p = slocum_powers(&facts.series);
    let Some(hotel) = p.hotel_w else {
        return Err(
            "no diving segment with m_coulomb_amphr and m_battery: the hotel load and the pump's energy need the coulomb counter over a dive".into(),
        );
    };
    let mut v = base.clone();
    v.name = format!("Slocum {}, mission {}", facts.glider, facts.mission);
    let (mut took, mut defaulted, mut notes) = (Vec::new(), Vec::new(), Vec::new());
    let pw = &mut v.power;
    let (n_out, n_in, n_pitch) = p.moves;
    // The pump line through the draw-in at the surface and the pump-out at
    // its depth; with no draw-in, the pump-out power at every depth.
    match (p.pump_out, p.draw_in_w) {
        (Some((w_out, z)), Some(w_in)) if z > 1.0 => {
            pw.pump_power.intercept_w = w_in;
            pw.pump_power.slope_w_per_m = (w_out - w_in) / z;
            took.push(format!(
                "power.pump_power = {w_in:.3} W + {:.5} W/m (median draw-in {w_in:.3} W at the surface over {n_in} moves, median pump-out {w_out:.3} W at {z:.2} m over {n_out})",
                pw.pump_power.slope_w_per_m
            ));
        }
        (Some((w_out, z)), _) => {
            pw.pump_power.intercept_w = w_out;
            pw.pump_power.slope_w_per_m = 0.0;
            took.push(format!(
                "power.pump_power = {w_out:.3} W, slope 0 (median of {n_out} pump-outs at {z:.2} m; no draw-in to give a slope)"
            ));
        }
        _ => defaulted.push(format!("power.pump_power = {:?}", pw.pump_power)),
    }
    let moves_from = |n: usize, what: &str| format!("median of {n} {what}");
    take(
        &mut pw.pump_flow.intercept_m3_per_s,
        p.pump_flow_m3_per_s,
        "power.pump_flow.intercept_m3_per_s",
        &moves_from(
            n_out,
            "pump-outs: m_ballast_pumped change over the move's time",
        ),
        &mut took,
        &mut defaulted,
    );
    if p.pump_flow_m3_per_s.is_some() {
        pw.pump_flow.slope_m3_per_s_per_m = 0.0;
    }
    take(
        &mut pw.valve_power_w,
        p.draw_in_w,
        "power.valve_power_w",
        &moves_from(n_in, "draw-ins (the piston drawing oil in at the surface)"),
        &mut took,
        &mut defaulted,
    );
    take(
        &mut pw.valve_flow_m3_per_s,
        p.draw_in_flow_m3_per_s,
        "power.valve_flow_m3_per_s",
        &moves_from(n_in, "draw-ins"),
        &mut took,
        &mut defaulted,
    );
    take(
        &mut pw.pitch_motor_power.intercept_w,
        p.pitch_w,
        "power.pitch_motor_power.intercept_w",
        &format!("m_pitch_energy over {n_pitch} battery moves' time"),
        &mut took,
        &mut defaulted,
    );
    if p.pitch_w.is_some() {
        pw.pitch_motor_power.slope_w_per_deg = 0.0;
    }
    take(
        &mut pw.pitch_mass_speed_mps,
        p.pitch_speed_mps,
        "power.pitch_mass_speed_mps",
        &format!("m_battpos change over {n_pitch} battery moves' time"),
        &mut took,
        &mut defaulted,
    );
    take(
        &mut pw.comms_power_w,
        p.surface_w,
        "power.comms_power_w",
        &format!(
            "the counter over the {} surface-only segments ({:.0} s)",
            p.surface.0, p.surface.1
        ),
        &mut took,
        &mut defaulted,
    );
    // The science sensors, each at its default power times its duty below
    // 2 m (the model costs them over the glide); the hotel load is what is
    // left of the counter after their energy, spread over the diving
    // segments' whole time as the model spreads the control power.
    let on = sensors_on_time(&facts.series, &facts.science);
    let mut sensor_w = 0.0;
    v.sensors = on
        .iter()
        .map(|s| {
            let w = s.instrument.power_w * s.duty();
            if p.diving.1 > 0.0 {
                sensor_w += s.instrument.power_w * s.on_s / p.diving.1;
            }
            Sensor {
                name: s.instrument.name.to_string(),
                power_w: w,
                sample_depth_interval_m: 0.0,
                sample_time_s: 0.0,
            }
        })
        .collect();
    if !on.is_empty() {
        let list: Vec<String> = on
            .iter()
            .map(|s| {
                format!(
                    "{} {} W ({}) x duty {:.3} ({} updates of {}, {:.0} of {:.0} s below 2 m)",
                    s.instrument.name,
                    s.instrument.power_w,
                    s.instrument.why,
                    s.duty(),
                    s.updates,
                    s.instrument.sensor,
                    s.on_s,
                    s.span_s
                )
            })
            .collect();
        defaulted.push(format!(
            "sensor powers while sampling (on-time from the science logs): {}",
            list.join(", ")
        ));
    }
    let control = hotel - sensor_w;
    v.power.control_power_w = control.max(0.0);
    took.push(format!(
        "power.control_power_w = {:.4} W (the counter less every move over the {} diving segments, {:.0} s: {hotel:.4} W, less the sensors' energy below 2 m over that time, {sensor_w:.4} W)",
        v.power.control_power_w, p.diving.0, p.diving.1
    ));
    if control < 0.0 {
        notes.push(format!(
            "the sensors' default powers ({sensor_w:.3} W) exceed the measured hotel load ({hotel:.3} W): power.control_power_w set to 0"
        ));
    }
    if let Some(e) = p.efficiency {
        notes.push(format!(
            "m_ballast_pumped_energy is the hydraulic work p dV, not the battery's: the pump turns {:.0} % of its electrical energy into it (median of {n_out} pump-outs; not used)",
            e * 100.0
        ));
    }
    // The battery's travel: +-x_battpos_max, or the range flown.
    let x_max = facts
        .envelope
        .iter()
        .find(|s| s.name == "x_battpos_max")
        .and_then(|s| s.values.last().copied())
        .filter(|x| *x > 0.0);
    match (x_max, facts.battpos_range_in) {
        (Some(x), range) => {
            let flown = range
                .map(|(lo, hi)| format!("; m_battpos flew {lo:.3} to {hi:.3} in"))
                .unwrap_or_default();
            v.limits.r_p1_min_m = -x * M_PER_IN;
            v.limits.r_p1_max_m = x * M_PER_IN;
            took.push(format!(
                "limits.r_p1 = +-{:.4} m (x_battpos_max {x} in{flown})",
                x * M_PER_IN
            ));
        }
        (None, _) => defaulted.push(format!(
            "limits.r_p1 = {}..{} m",
            v.limits.r_p1_min_m, v.limits.r_p1_max_m
        )),
    }
    let env = slocum_envelope(&facts.envelope, &base.envelope, &facts.files);
    v.envelope = env.envelope;
    notes.extend(env.notes);
    if let Some(cc) = env.ballast_max_cc {
        let rho = base
            .environment
            .density
            .density_kg_per_m3(0.0)
            .unwrap_or(1025.0);
        // A Slocum's pumped volume counts from its neutral point already.
        match cap_ballast_at_max_buoy(&mut v, cc, rho, None) {
            Some(n) => notes.push(n.replace("$MAX_BUOY", "x_ballast_pumped_max")),
            None => notes.push(format!(
                "x_ballast_pumped_max {cc} cc does not bind limits.ballast_max_kg {} kg",
                v.limits.ballast_max_kg
            )),
        }
    } else {
        defaulted.push(format!(
            "limits.ballast_max_kg = {}",
            v.limits.ballast_max_kg
        ));
    }
    if let Some(c) = facts.battery_capacity_ah {
        notes.push(format!(
            "battery: f_coulomb_battery_capacity {c} Ah (replan and endurance read it from the logs)"
        ));
    }
    defaulted.extend([
        format!(
            "mass (stationary {} kg, moving {} kg)",
            v.mass.stationary_mass_kg, v.mass.moving_mass_kg
        ),
        "hydrodynamics (Merckelbach et al. 2019's Slocum G2 flight model)".to_string(),
        "added_mass".to_string(),
        format!("limits.max_attack_deg = {:?}", v.limits.max_attack_deg),
        format!("limits.rated_depth_m = {:?}", v.limits.rated_depth_m),
        "environment.density (1025 + 0.0045 z kg/m^3)".to_string(),
    ]);
    v.description = format!(
        "Made by glider-plan vehicle from-slocum from {} (glider {}, mission {}). From the logs: {}. Defaulted (the built-in slocum-g2's): {}. Notes: {}",
        facts.files,
        facts.glider,
        facts.mission,
        took.join("; "),
        defaulted.join("; "),
        notes.join("; ")
    );
    Ok(SlocumVehicle {
        vehicle: v,
        powers: p,
        sensors: on,
        from_logs: took,
        defaulted,
        notes,
    })
}
