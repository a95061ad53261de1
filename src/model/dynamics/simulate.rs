//! Work cycles flown by the 6-DOF model under the paper's open-loop control.
//!
//! Per cycle: at the surface the valve lets oil back at q_v (m_b from the
//! ascent value to the descent value) and the battery moves, via its neutral
//! position, to the descent position at v_p (Figure 4); these take place
//! while the glider floats and are charged, not flown. The descent starts
//! from rest at the pitch where the weight moments balance, with m_b and r_p1
//! fixed at the ECM's descent values. At the dive depth the pump moves oil at
//! q_pump(z) (m_b toward the ascent value) while the battery moves to the
//! ascent position; the glider keeps flying meanwhile (the inflection). The
//! ascent then flies with the ascent values until the surface.

use nalgebra::Vector3;

use super::super::ModelError;
use super::super::energy::{CycleConditions, CycleResult, CycleSetting, Ecm, EnergyBreakdown};
use super::super::ocean::DensityModel;
use super::super::vehicle::Vehicle;
use super::integrate::{Integrator, Stepper};
use super::{ControlInputs, DepthCurrent, Dynamics, FlowAngles, SensorLoad, State, THETA, Z};

/// What the open-loop controller is doing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SimMode {
    /// Gliding down with the descent settings.
    Descent,
    /// At the dive depth: pump and battery moving to the ascent settings.
    Inflection,
    /// Gliding up with the ascent settings.
    Ascent,
}

impl SimMode {
    /// Stable name for CSV and JSON.
    pub fn name(self) -> &'static str {
        match self {
            SimMode::Descent => "descent",
            SimMode::Inflection => "inflection",
            SimMode::Ascent => "ascent",
        }
    }
}

/// What to simulate.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationConfig {
    /// The requested cycle (speed and |gamma| per phase, dive depth).
    pub setting: CycleSetting,
    /// Surface and communication times; `current_down_mps` is ignored in
    /// favour of `current_ned_mps[2]`.
    pub conditions: CycleConditions,
    /// Uniform current (north, east, down), m/s.
    pub current_ned_mps: [f64; 3],
    /// Battery rotation xi, rad (0: no roll).
    pub roll_rad: f64,
    /// Initial heading psi, rad (0: north).
    pub heading_rad: f64,
    /// Number of work cycles (at least 1).
    pub cycles: usize,
    /// The integrator.
    pub integrator: Integrator,
    /// Time between recorded samples, s; `None` records none.
    pub sample_interval_s: Option<f64>,
}

impl SimulationConfig {
    /// One cycle of `setting` in still water, adaptive Dormand-Prince
    /// (rtol 1e-7, steps up to 20 s), no time series.
    pub fn new(setting: CycleSetting) -> Self {
        Self {
            setting,
            conditions: CycleConditions::default(),
            current_ned_mps: [0.0; 3],
            roll_rad: 0.0,
            heading_rad: 0.0,
            cycles: 1,
            integrator: Integrator::DormandPrince {
                rtol: 1e-7,
                atol: 1e-9,
                max_step_s: 20.0,
            },
            sample_interval_s: None,
        }
    }
}

/// One recorded instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimSample {
    /// Time since the start of the simulation, s.
    pub time_s: f64,
    /// Work cycle, from 0.
    pub cycle: usize,
    /// Controller mode.
    pub mode: SimMode,
    /// The state (see [`State`]).
    pub state: [f64; 12],
    /// Speed and angles relative to the water.
    pub flow: FlowAngles,
    /// Ballast m_b, kg.
    pub ballast_kg: f64,
    /// Battery position r_p1, m.
    pub r_p1_m: f64,
    /// Energy used so far, by unit, J.
    pub energy: EnergyBreakdown,
}

/// The glider at the end of a phase.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct PhaseEnd {
    /// Time since the start of the cycle's descent, s.
    pub time_s: f64,
    /// Depth, m.
    pub depth_m: f64,
    /// Speed through the water, m/s.
    pub speed_mps: f64,
    /// Glide angle, rad.
    pub gamma_rad: f64,
    /// Pitch, rad.
    pub pitch_rad: f64,
    /// Attack angle, rad.
    pub alpha_rad: f64,
}

/// Times of one simulated cycle, s.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct SimTimes {
    /// Surface to dive depth.
    pub descent_s: f64,
    /// Pump and battery moving at the bottom.
    pub inflection_s: f64,
    /// End of the inflection to the surface.
    pub ascent_s: f64,
    /// Descent + inflection + ascent.
    pub navigation_s: f64,
    /// Valve and battery at the surface (counted within t_add when shorter).
    pub surface_ops_s: f64,
}

/// The summary of one simulated cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CycleSummary {
    /// The end of the descent (the dive depth reached).
    pub descent_end: PhaseEnd,
    /// The end of the ascent (the surface reached).
    pub ascent_end: PhaseEnd,
    /// Times.
    pub times: SimTimes,
    /// Energy of this cycle by unit, J.
    pub energy: EnergyBreakdown,
    /// Ground displacement over the cycle (north, east), m, including drift
    /// at the surface.
    pub ground_displacement_m: [f64; 2],
    /// Deepest point (the inflection overshoots the dive depth), m.
    pub max_depth_m: f64,
}

/// A finished simulation.
#[derive(Debug, Clone)]
pub struct Simulation {
    /// The ECM's solution of the requested cycle, whose m_b and r_p1 were flown.
    pub plan: CycleResult,
    /// Per-cycle summaries.
    pub cycles: Vec<CycleSummary>,
    /// Recorded time series (empty unless asked for).
    pub samples: Vec<SimSample>,
    /// Integrator steps taken.
    pub steps: usize,
}

/// Why a simulation could not be flown.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// The ECM gives no settings within the vehicle's limits.
    #[error("the requested cycle is infeasible: {0}")]
    Infeasible(String),
    /// The integration blew up (a fixed step too long for the roll mode,
    /// whose damping grows with V_r^2 against a small roll inertia).
    #[error(
        "the integration diverged in the {mode} at {time_s:.1} s into the cycle: use a shorter step or the adaptive integrator"
    )]
    Diverged {
        /// The phase where it happened.
        mode: &'static str,
        /// Time since the cycle's start, s.
        time_s: f64,
    },
    /// A phase did not end within a generous time.
    #[error("the {mode} did not end within {limit_s:.0} s of flight")]
    Stalled {
        /// The phase that did not end.
        mode: &'static str,
        /// The time allowed, s.
        limit_s: f64,
    },
}

/// The simulator: the dynamic model and the ECM that gives its settings.
#[derive(Debug, Clone)]
pub struct Simulator {
    dynamics: Dynamics,
    ecm: Ecm,
    pump_p: (f64, f64),
    pump_q: (f64, f64),
    valve_w: f64,
    valve_q: f64,
    v_p: f64,
    pitch_p: (f64, f64),
    control_w: f64,
    comms_w: f64,
    sensors: SensorLoad,
}

/// Energy accumulators, J.
#[derive(Debug, Clone, Copy, Default)]
struct Acc(EnergyBreakdown);

impl Acc {
    fn total(mut self) -> EnergyBreakdown {
        let e = &mut self.0;
        e.total = e.buoyancy + e.pitch + e.control + e.sensors + e.comms;
        self.0
    }
}

/// A moving actuator within one step: value = v0 + rate (t - t0).
#[derive(Debug, Clone, Copy)]
struct Ramp {
    v0: f64,
    rate: f64,
}

impl Ramp {
    #[inline]
    fn at(&self, dt: f64) -> f64 {
        self.v0 + self.rate * dt
    }
}

impl Simulator {
    /// Builds the simulator for a vehicle (density overridable).
    pub fn new(vehicle: &Vehicle, density: Option<DensityModel>) -> Result<Self, ModelError> {
        let dynamics = Dynamics::new(vehicle, density.clone())?;
        let ecm = Ecm::with_density(vehicle, density)?;
        let p = &vehicle.power;
        Ok(Self {
            dynamics,
            ecm,
            pump_p: (p.pump_power.intercept_w, p.pump_power.slope_w_per_m),
            pump_q: (
                p.pump_flow.intercept_m3_per_s,
                p.pump_flow.slope_m3_per_s_per_m,
            ),
            valve_w: p.valve_power_w,
            valve_q: p.valve_flow_m3_per_s,
            v_p: p.pitch_mass_speed_mps,
            pitch_p: (
                p.pitch_motor_power.intercept_w,
                p.pitch_motor_power.slope_w_per_deg,
            ),
            control_w: p.control_power_w,
            comms_w: p.comms_power_w,
            sensors: SensorLoad::new(vehicle),
        })
    }

    /// The dynamic model.
    pub fn dynamics(&self) -> &Dynamics {
        &self.dynamics
    }

    /// The ECM that sets the open-loop controls.
    pub fn ecm(&self) -> &Ecm {
        &self.ecm
    }

    fn pitch_power_w(&self, gamma_abs_rad: f64) -> f64 {
        self.pitch_p.0 + self.pitch_p.1 * gamma_abs_rad.to_degrees()
    }

    /// Flies the configured cycles in the uniform current `cfg.current_ned_mps`.
    pub fn run(&self, cfg: &SimulationConfig) -> Result<Simulation, SimError> {
        self.run_in(cfg, &cfg.current_ned_mps, &mut |_| {})
    }

    /// Flies the configured cycles through `current` (which replaces
    /// `cfg.current_ned_mps`, except that the ECM's settings use its
    /// vertical component), calling `progress` with the number of cycles
    /// done after each one.
    pub fn run_in(
        &self,
        cfg: &SimulationConfig,
        current: &dyn DepthCurrent,
        progress: &mut dyn FnMut(usize),
    ) -> Result<Simulation, SimError> {
        let mut cond = cfg.conditions;
        cond.current_down_mps = cfg.current_ned_mps[2];
        let plan = self.ecm.evaluate(&cfg.setting, &cond);
        let (Some(s1), Some(s2), true) = (plan.descent.steady, plan.ascent.steady, plan.feasible())
        else {
            let msgs: Vec<String> = plan
                .descent
                .violations
                .as_slice()
                .iter()
                .map(|v| format!("descent: {v}"))
                .chain(
                    plan.ascent
                        .violations
                        .as_slice()
                        .iter()
                        .map(|v| format!("ascent: {v}")),
                )
                .collect();
            return Err(SimError::Infeasible(msgs.join("; ")));
        };
        let (mb1, rp_d, mb2, rp_a) = (s1.ballast_kg, s1.r_p1_m, s2.ballast_kg, s2.r_p1_m);
        let depth = cfg.setting.depth_m;
        let g1 = cfg.setting.descent.gamma_rad.abs();
        let g2 = cfg.setting.ascent.gamma_rad.abs();
        let r0 = self.ecm.glide().neutral_r_p1_m();
        let vf_surface = Vector3::from(current.current_ned_mps(0.0));
        let rho0 = self.dynamics.density_kg_per_m3(0.0);
        let t_limit = |t_ecm: Option<f64>| 20.0 * t_ecm.unwrap_or(3600.0) + 3600.0;
        let limit_desc = t_limit(plan.times.descent);
        let limit_asc = t_limit(plan.times.ascent);

        let interval = cfg.sample_interval_s.filter(|d| *d > 0.0);
        let mut stepper = Stepper::new(cfg.integrator);
        let mut samples = Vec::new();
        let mut summaries = Vec::with_capacity(cfg.cycles.max(1));
        let mut t_global = 0.0;
        let mut next_sample = 0.0;
        let mut pos = [0.0f64; 2];
        let mut psi = cfg.heading_rad;
        // As if a previous cycle had just ended.
        let (mut m_b, mut r_p1) = (mb2, rp_a);
        let mut acc = Acc::default();

        for cycle in 0..cfg.cycles.max(1) {
            let cycle_start = acc;
            let pos_start = pos;
            // Surface: valve, battery via neutral, comms; the glider drifts.
            let v_oil = (m_b - mb1).abs() / rho0;
            let t_valve = v_oil / self.valve_q;
            acc.0.buoyancy += self.valve_w * t_valve;
            let leg1 = (r_p1 - r0).abs();
            let leg2 = (rp_d - r0).abs();
            let t_batt = (leg1 + leg2) / self.v_p;
            acc.0.pitch +=
                (leg1 * self.pitch_power_w(g2) + leg2 * self.pitch_power_w(g1)) / self.v_p;
            acc.0.comms += cond.t_com_s * self.comms_w;
            acc.0.control += cond.t_add_s * self.control_w;
            let surface_ops = t_valve.max(t_batt);
            let t_surface = cond.t_add_s.max(surface_ops);
            if cycle > 0 {
                pos[0] += vf_surface.x * t_surface;
                pos[1] += vf_surface.y * t_surface;
                t_global += t_surface;
            }
            m_b = mb1;
            r_p1 = rp_d;

            let mut y = State::zeros();
            y[0] = pos[0];
            y[1] = pos[1];
            y[THETA] = self.dynamics.static_pitch_rad(m_b, r_p1);
            y[5] = psi;
            let t_cycle0 = t_global;
            let mut t = t_global;
            let mut mode = SimMode::Descent;
            let mut mode_t0 = t;
            let mut max_depth = 0.0f64;
            let mut times = SimTimes {
                surface_ops_s: surface_ops,
                ..Default::default()
            };
            let mut descent_end = None;
            let ascent_end;
            // Battery path during the inflection: to neutral, then to r_p1 ascent.
            let mut batt_path: [(f64, f64); 2] =
                [(r0, self.pitch_power_w(g1)), (rp_a, self.pitch_power_w(g2))];
            let mut batt_leg = 0usize;

            let inputs = |m_b: f64, r_p1: f64| ControlInputs {
                ballast_kg: m_b,
                r_p1_m: r_p1,
                roll_rad: cfg.roll_rad,
            };
            if interval.is_some() && t >= next_sample {
                samples.push(self.sample(t, cycle, mode, &y, m_b, r_p1, acc));
                next_sample = advance_sample(interval, t, next_sample);
            }
            loop {
                // Actuator ramps and the longest step that keeps them linear.
                let z0 = y[Z];
                let mut h_max = f64::INFINITY;
                let mut mb_ramp = Ramp { v0: m_b, rate: 0.0 };
                let mut rp_ramp = Ramp {
                    v0: r_p1,
                    rate: 0.0,
                };
                let mut pump_w = 0.0;
                let mut batt_w = 0.0;
                if mode == SimMode::Inflection {
                    if m_b > mb2 {
                        let q = self.pump_q.0 + self.pump_q.1 * z0;
                        let rate = -self.dynamics.density_kg_per_m3(z0) * q.max(1e-12);
                        mb_ramp.rate = rate;
                        h_max = h_max.min((mb2 - m_b) / rate);
                        pump_w = self.pump_p.0 + self.pump_p.1 * z0;
                    }
                    if batt_leg < 2 {
                        let (target, p) = batt_path[batt_leg];
                        let d = target - r_p1;
                        if d != 0.0 {
                            rp_ramp.rate = self.v_p.copysign(d);
                            h_max = h_max.min(d.abs() / self.v_p);
                            batt_w = p;
                        }
                    }
                }
                let u_of = |dt: f64| inputs(mb_ramp.at(dt), rp_ramp.at(dt));
                let t0 = t;
                let mut f = |tt: f64, s: &State| {
                    let z = s[Z];
                    let vf = Vector3::from(current.current_ned_mps(z));
                    let sh = Vector3::from(current.shear_per_s(z));
                    self.dynamics
                        .derivative_sheared(s, &u_of(tt - t0), &vf, &sh, None)
                };
                let (mut h, mut y1) = stepper.advance(&mut f, t, &y, h_max);
                if diverged(&y1) {
                    return Err(SimError::Diverged {
                        mode: mode.name(),
                        time_s: t - t_cycle0,
                    });
                }
                // Land on the phase's end depth.
                let target = match mode {
                    SimMode::Descent => Some(depth),
                    SimMode::Ascent => Some(0.0),
                    SimMode::Inflection => None,
                };
                let mut ended = false;
                if let Some(zt) = target {
                    let crossed = match mode {
                        SimMode::Descent => y1[Z] >= zt,
                        _ => y1[Z] <= zt,
                    };
                    if crossed {
                        let (mut ha, mut za) = (0.0, z0);
                        let (mut hb, mut zb) = (h, y1[Z]);
                        for _ in 0..8 {
                            let hs = ha + (hb - ha) * (zt - za) / (zb - za);
                            let ys = stepper.exact(&mut f, t, &y, hs);
                            let zs = ys[Z];
                            h = hs;
                            y1 = ys;
                            if (zs - zt).abs() < 1e-6 {
                                break;
                            }
                            let before = match mode {
                                SimMode::Descent => zs < zt,
                                _ => zs > zt,
                            };
                            if before {
                                (ha, za) = (hs, zs);
                            } else {
                                (hb, zb) = (hs, zs);
                            }
                        }
                        ended = true;
                    }
                }
                // Energy of the step.
                let w_abs = (y1[Z] - z0).abs() / h;
                let acc0 = acc;
                acc.0.buoyancy += pump_w * h;
                acc.0.pitch += batt_w * h;
                acc.0.control += self.control_w * h;
                acc.0.sensors +=
                    (self.sensors.continuous_w + self.sensors.sampled_power_w(w_abs)) * h;
                let (mb_new, rp_new) = (mb_ramp.at(h), rp_ramp.at(h));
                // Record samples inside the step (linear interpolation).
                if let Some(dt_s) = interval {
                    while next_sample <= t + h {
                        let s = (next_sample - t) / h;
                        let ys = y + (y1 - y) * s;
                        let mut e = acc0;
                        lerp_acc(&mut e, &acc, s);
                        samples.push(self.sample(
                            next_sample,
                            cycle,
                            mode,
                            &ys,
                            m_b + (mb_new - m_b) * s,
                            r_p1 + (rp_new - r_p1) * s,
                            e,
                        ));
                        next_sample += dt_s;
                    }
                }
                t += h;
                y = y1;
                m_b = mb_new;
                r_p1 = rp_new;
                max_depth = max_depth.max(y[Z]);
                if mode == SimMode::Inflection {
                    if (m_b - mb2).abs() < 1e-12 || m_b < mb2 {
                        m_b = mb2;
                    }
                    if batt_leg < 2 && (r_p1 - batt_path[batt_leg].0).abs() < 1e-12 {
                        r_p1 = batt_path[batt_leg].0;
                        batt_leg += 1;
                    }
                    if m_b == mb2 && batt_leg == 2 {
                        times.inflection_s = t - mode_t0;
                        mode = SimMode::Ascent;
                        mode_t0 = t;
                    }
                } else if ended {
                    let fa = self.dynamics.flow_angles(&y);
                    let end = PhaseEnd {
                        time_s: t - t_cycle0,
                        depth_m: y[Z],
                        speed_mps: fa.speed_mps,
                        gamma_rad: fa.gamma_rad,
                        pitch_rad: y[THETA],
                        alpha_rad: fa.alpha_rad,
                    };
                    if mode == SimMode::Descent {
                        times.descent_s = t - mode_t0;
                        descent_end = Some(end);
                        mode = SimMode::Inflection;
                        mode_t0 = t;
                        batt_path = [(r0, self.pitch_power_w(g1)), (rp_a, self.pitch_power_w(g2))];
                        batt_leg = 0;
                    } else {
                        times.ascent_s = t - mode_t0;
                        ascent_end = end;
                        break;
                    }
                }
                let (limit, name) = match mode {
                    SimMode::Descent => (limit_desc, "descent"),
                    SimMode::Inflection => (limit_desc, "inflection"),
                    SimMode::Ascent => (limit_asc, "ascent"),
                };
                if t - mode_t0 > limit {
                    return Err(SimError::Stalled {
                        mode: name,
                        limit_s: limit,
                    });
                }
            }
            times.navigation_s = times.descent_s + times.inflection_s + times.ascent_s;
            t_global = t;
            pos = [y[0], y[1]];
            psi = y[5];
            let mut e = acc.total();
            let e0 = cycle_start.total();
            e = EnergyBreakdown {
                buoyancy: e.buoyancy - e0.buoyancy,
                pitch: e.pitch - e0.pitch,
                control: e.control - e0.control,
                sensors: e.sensors - e0.sensors,
                comms: e.comms - e0.comms,
                total: e.total - e0.total,
            };
            summaries.push(CycleSummary {
                descent_end: descent_end.unwrap_or(ascent_end),
                ascent_end,
                times,
                energy: e,
                ground_displacement_m: [pos[0] - pos_start[0], pos[1] - pos_start[1]],
                max_depth_m: max_depth,
            });
            progress(cycle + 1);
        }
        Ok(Simulation {
            plan,
            cycles: summaries,
            samples,
            steps: stepper.steps,
        })
    }

    #[allow(clippy::too_many_arguments)]
    fn sample(
        &self,
        t: f64,
        cycle: usize,
        mode: SimMode,
        y: &State,
        m_b: f64,
        r_p1: f64,
        acc: Acc,
    ) -> SimSample {
        let mut s = [0.0; 12];
        s.copy_from_slice(y.as_slice());
        SimSample {
            time_s: t,
            cycle,
            mode,
            state: s,
            flow: self.dynamics.flow_angles(y),
            ballast_kg: m_b,
            r_p1_m: r_p1,
            energy: acc.total(),
        }
    }
}

/// A state no glider can reach: non-finite, or spinning or speeding far
/// beyond anything the forces allow.
fn diverged(y: &State) -> bool {
    !y.iter().all(|v| v.is_finite())
        || y.fixed_rows::<3>(6).norm() > 20.0
        || y.fixed_rows::<3>(9).norm() > 20.0
}

fn advance_sample(interval: Option<f64>, t: f64, next: f64) -> f64 {
    match interval {
        Some(dt) if dt > 0.0 => {
            let mut n = next;
            while n <= t {
                n += dt;
            }
            n
        }
        _ => f64::INFINITY,
    }
}

fn lerp_acc(e: &mut Acc, to: &Acc, s: f64) {
    let (a, b) = (&mut e.0, &to.0);
    a.buoyancy += (b.buoyancy - a.buoyancy) * s;
    a.pitch += (b.pitch - a.pitch) * s;
    a.control += (b.control - a.control) * s;
    a.sensors += (b.sensors - a.sensors) * s;
    a.comms += (b.comms - a.comms) * s;
}
