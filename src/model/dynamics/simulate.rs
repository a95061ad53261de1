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
            return Err(infeasible(&plan));
        };
        let t_limit = |t_ecm: Option<f64>| 20.0 * t_ecm.unwrap_or(3600.0) + 3600.0;
        let fl = Flight {
            mb1: s1.ballast_kg,
            rp_d: s1.r_p1_m,
            mb2: s2.ballast_kg,
            rp_a: s2.r_p1_m,
            depth: cfg.setting.depth_m,
            g1: cfg.setting.descent.gamma_rad.abs(),
            g2: cfg.setting.ascent.gamma_rad.abs(),
            r0: self.ecm.glide().neutral_r_p1_m(),
            rho0: self.dynamics.density_kg_per_m3(0.0),
            limit_desc: t_limit(plan.times.descent),
            limit_asc: t_limit(plan.times.ascent),
            roll_rad: cfg.roll_rad,
        };
        let vf_surface = Vector3::from(current.current_ned_mps(0.0));

        let mut rec = Recorder {
            interval: cfg.sample_interval_s.filter(|d| *d > 0.0),
            next: 0.0,
            samples: Vec::new(),
        };
        let mut stepper = Stepper::new(cfg.integrator);
        let mut summaries = Vec::with_capacity(cfg.cycles.max(1));
        let mut t_global = 0.0;
        let mut pos = [0.0f64; 2];
        let mut psi = cfg.heading_rad;
        // As if a previous cycle had just ended.
        let (mut m_b, mut r_p1) = (fl.mb2, fl.rp_a);
        let mut acc = Acc::default();

        for cycle in 0..cfg.cycles.max(1) {
            let cycle_start = acc;
            let pos_start = pos;
            // Surface: valve, battery via neutral, comms; the glider drifts.
            let (surface_ops, t_surface) = self.charge_surface(&mut acc, &fl, &cond, m_b, r_p1);
            if cycle > 0 {
                pos[0] += vf_surface.x * t_surface;
                pos[1] += vf_surface.y * t_surface;
                t_global += t_surface;
            }
            let mut run = self.start_cycle(&fl, cycle, t_global, pos, psi, surface_ops);
            rec.at_cycle_start(self, &run, acc);
            let ascent_end =
                self.fly_cycle(&fl, current, &mut stepper, &mut run, &mut acc, &mut rec)?;
            let mut times = run.times;
            times.navigation_s = times.descent_s + times.inflection_s + times.ascent_s;
            t_global = run.t;
            pos = [run.y[0], run.y[1]];
            psi = run.y[5];
            (m_b, r_p1) = (run.m_b, run.r_p1);
            summaries.push(CycleSummary {
                descent_end: run.descent_end.unwrap_or(ascent_end),
                ascent_end,
                times,
                energy: cycle_energy(acc, cycle_start),
                ground_displacement_m: [pos[0] - pos_start[0], pos[1] - pos_start[1]],
                max_depth_m: run.max_depth,
            });
            progress(cycle + 1);
        }
        Ok(Simulation {
            plan,
            cycles: summaries,
            samples: rec.samples,
            steps: stepper.steps,
        })
    }

    /// Charges the surface operations before a descent to `acc` (J): the
    /// valve letting oil back from `m_b` (kg) to the descent ballast, the
    /// battery from `r_p1` (m) via neutral to the descent position, comms
    /// and the control unit over t_add. Returns (surface operations, time
    /// at the surface), s.
    fn charge_surface(
        &self,
        acc: &mut Acc,
        fl: &Flight,
        cond: &CycleConditions,
        m_b: f64,
        r_p1: f64,
    ) -> (f64, f64) {
        let v_oil = (m_b - fl.mb1).abs() / fl.rho0;
        let t_valve = v_oil / self.valve_q;
        acc.0.buoyancy += self.valve_w * t_valve;
        let leg1 = (r_p1 - fl.r0).abs();
        let leg2 = (fl.rp_d - fl.r0).abs();
        let t_batt = (leg1 + leg2) / self.v_p;
        acc.0.pitch +=
            (leg1 * self.pitch_power_w(fl.g2) + leg2 * self.pitch_power_w(fl.g1)) / self.v_p;
        acc.0.comms += cond.t_com_s * self.comms_w;
        acc.0.control += cond.t_add_s * self.control_w;
        let surface_ops = t_valve.max(t_batt);
        (surface_ops, cond.t_add_s.max(surface_ops))
    }

    /// The cycle at the start of its descent at `t` (s since the start of
    /// the run) from ground position `pos` (north, east, m) on heading
    /// `psi` (rad): at rest, at the pitch where the weight moments balance
    /// with the descent settings.
    fn start_cycle(
        &self,
        fl: &Flight,
        cycle: usize,
        t: f64,
        pos: [f64; 2],
        psi: f64,
        surface_ops: f64,
    ) -> CycleRun {
        let (m_b, r_p1) = (fl.mb1, fl.rp_d);
        let mut y = State::zeros();
        y[0] = pos[0];
        y[1] = pos[1];
        y[THETA] = self.dynamics.static_pitch_rad(m_b, r_p1);
        y[5] = psi;
        CycleRun {
            cycle,
            t_cycle0: t,
            t,
            y,
            m_b,
            r_p1,
            mode: SimMode::Descent,
            mode_t0: t,
            max_depth: 0.0,
            times: SimTimes {
                surface_ops_s: surface_ops,
                ..Default::default()
            },
            descent_end: None,
            batt_path: self.inflection_battery_path(fl),
            batt_leg: 0,
        }
    }

    /// The battery's path during the inflection: to neutral, then to the
    /// ascent position; each leg as (target r_p1 m, motor power W).
    fn inflection_battery_path(&self, fl: &Flight) -> [(f64, f64); 2] {
        [
            (fl.r0, self.pitch_power_w(fl.g1)),
            (fl.rp_a, self.pitch_power_w(fl.g2)),
        ]
    }

    /// Flies `run` step by step from the surface to the surface, charging
    /// `acc` (J) and recording samples; returns the end of the ascent.
    fn fly_cycle(
        &self,
        fl: &Flight,
        current: &dyn DepthCurrent,
        stepper: &mut Stepper,
        run: &mut CycleRun,
        acc: &mut Acc,
        rec: &mut Recorder,
    ) -> Result<PhaseEnd, SimError> {
        loop {
            let z0 = run.y[Z];
            let ramps = self.ramps(fl, run);
            let u_of = |dt: f64| ControlInputs {
                ballast_kg: ramps.mb.at(dt),
                r_p1_m: ramps.rp.at(dt),
                roll_rad: fl.roll_rad,
            };
            let t0 = run.t;
            let mut f = |tt: f64, s: &State| {
                let z = s[Z];
                let vf = Vector3::from(current.current_ned_mps(z));
                let sh = Vector3::from(current.shear_per_s(z));
                self.dynamics
                    .derivative_sheared(s, &u_of(tt - t0), &vf, &sh, None)
            };
            let (mut h, mut y1) = stepper.advance(&mut f, run.t, &run.y, ramps.h_max);
            if diverged(&y1) {
                return Err(SimError::Diverged {
                    mode: run.mode.name(),
                    time_s: run.t - run.t_cycle0,
                });
            }
            // Land on the phase's end depth.
            let mut ended = false;
            if let Some(zt) = end_depth(run.mode, fl.depth) {
                let crossed = match run.mode {
                    SimMode::Descent => y1[Z] >= zt,
                    _ => y1[Z] <= zt,
                };
                if crossed {
                    (h, y1) = land(stepper, &mut f, run.t, &run.y, run.mode, zt, (h, y1));
                    ended = true;
                }
            }
            let acc0 = *acc;
            self.charge_step(acc, &ramps, h, (y1[Z] - z0).abs() / h);
            let end = StepEnd {
                h,
                y: y1,
                m_b: ramps.mb.at(h),
                r_p1: ramps.rp.at(h),
            };
            rec.within_step(self, run, &acc0, acc, &end);
            run.t += end.h;
            run.y = end.y;
            run.m_b = end.m_b;
            run.r_p1 = end.r_p1;
            run.max_depth = run.max_depth.max(run.y[Z]);
            if let Some(ascent_end) = self.next_phase(fl, run, ended) {
                return Ok(ascent_end);
            }
            check_stall(fl, run)?;
        }
    }

    /// The actuators over the next step: m_b (kg) and r_p1 (m) as ramps,
    /// the longest step (s) that keeps them linear, and the pump's and the
    /// battery motor's power (W). Only the inflection moves them.
    fn ramps(&self, fl: &Flight, run: &CycleRun) -> StepRamps {
        let z0 = run.y[Z];
        let mut r = StepRamps {
            mb: Ramp {
                v0: run.m_b,
                rate: 0.0,
            },
            rp: Ramp {
                v0: run.r_p1,
                rate: 0.0,
            },
            h_max: f64::INFINITY,
            pump_w: 0.0,
            batt_w: 0.0,
        };
        if run.mode == SimMode::Inflection {
            if run.m_b > fl.mb2 {
                let q = self.ecm.pump_flow_m3_per_s(z0);
                let rate = -self.dynamics.density_kg_per_m3(z0) * q.max(1e-12);
                r.mb.rate = rate;
                r.h_max = r.h_max.min((fl.mb2 - run.m_b) / rate);
                r.pump_w = self.ecm.pump_power_w(z0);
            }
            if run.batt_leg < 2 {
                let (target, p) = run.batt_path[run.batt_leg];
                let d = target - run.r_p1;
                if d != 0.0 {
                    r.rp.rate = self.v_p.copysign(d);
                    r.h_max = r.h_max.min(d.abs() / self.v_p);
                    r.batt_w = p;
                }
            }
        }
        r
    }

    /// Charges one step of `h` (s) at mean vertical speed `w_abs` (m/s) to
    /// `acc` (J): pump, battery motor, control unit and sensors.
    fn charge_step(&self, acc: &mut Acc, ramps: &StepRamps, h: f64, w_abs: f64) {
        acc.0.buoyancy += ramps.pump_w * h;
        acc.0.pitch += ramps.batt_w * h;
        acc.0.control += self.control_w * h;
        acc.0.sensors += (self.sensors.continuous_w + self.sensors.sampled_power_w(w_abs)) * h;
    }

    /// After a step: ends the inflection once m_b and the battery are at
    /// the ascent settings (snapping them when within 1e-12, so rounding
    /// cannot leave a sliver of a step), ends the descent at the dive
    /// depth, and returns the ascent's end when `ended` says the surface
    /// was reached.
    fn next_phase(&self, fl: &Flight, run: &mut CycleRun, ended: bool) -> Option<PhaseEnd> {
        if run.mode == SimMode::Inflection {
            if (run.m_b - fl.mb2).abs() < 1e-12 || run.m_b < fl.mb2 {
                run.m_b = fl.mb2;
            }
            if run.batt_leg < 2 && (run.r_p1 - run.batt_path[run.batt_leg].0).abs() < 1e-12 {
                run.r_p1 = run.batt_path[run.batt_leg].0;
                run.batt_leg += 1;
            }
            if run.m_b == fl.mb2 && run.batt_leg == 2 {
                run.times.inflection_s = run.t - run.mode_t0;
                run.mode = SimMode::Ascent;
                run.mode_t0 = run.t;
            }
        } else if ended {
            let y = &run.y;
            let fa = self.dynamics.flow_angles(y);
            let end = PhaseEnd {
                time_s: run.t - run.t_cycle0,
                depth_m: y[Z],
                speed_mps: fa.speed_mps,
                gamma_rad: fa.gamma_rad,
                pitch_rad: y[THETA],
                alpha_rad: fa.alpha_rad,
            };
            if run.mode == SimMode::Descent {
                run.times.descent_s = run.t - run.mode_t0;
                run.descent_end = Some(end);
                run.mode = SimMode::Inflection;
                run.mode_t0 = run.t;
                run.batt_path = self.inflection_battery_path(fl);
                run.batt_leg = 0;
            } else {
                run.times.ascent_s = run.t - run.mode_t0;
                return Some(end);
            }
        }
        None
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

/// The ECM's settings for the run and its fixed limits.
#[derive(Debug, Clone, Copy)]
struct Flight {
    /// Descent ballast m_b, kg, and battery r_p1, m.
    mb1: f64,
    rp_d: f64,
    /// Ascent ballast m_b, kg, and battery r_p1, m.
    mb2: f64,
    rp_a: f64,
    /// Dive depth, m.
    depth: f64,
    /// |gamma| of the descent and of the ascent, rad.
    g1: f64,
    g2: f64,
    /// Battery neutral position r_p1, m.
    r0: f64,
    /// Surface density, kg/m^3 (turns the valve's oil volume into mass).
    rho0: f64,
    /// Time allowed for the descent and the inflection, and for the ascent, s.
    limit_desc: f64,
    limit_asc: f64,
    /// Battery roll xi, rad.
    roll_rad: f64,
}

/// One cycle in flight: what its step loop carries from step to step.
#[derive(Debug, Clone, Copy)]
struct CycleRun {
    /// Work cycle, from 0.
    cycle: usize,
    /// Start of the cycle's descent, s since the start of the run.
    t_cycle0: f64,
    /// Now, s since the start of the run.
    t: f64,
    /// The state now.
    y: State,
    /// Ballast m_b, kg, and battery r_p1, m, now.
    m_b: f64,
    r_p1: f64,
    /// The phase, and when it began (s since the start of the run).
    mode: SimMode,
    mode_t0: f64,
    /// Deepest point so far, m.
    max_depth: f64,
    /// Phase times so far (navigation_s is filled in at the end).
    times: SimTimes,
    /// The end of the descent, once reached.
    descent_end: Option<PhaseEnd>,
    /// The inflection's battery path (see `inflection_battery_path`) and
    /// the leg it is on (2: done).
    batt_path: [(f64, f64); 2],
    batt_leg: usize,
}

/// The actuators over one step (see `Simulator::ramps`).
#[derive(Debug, Clone, Copy)]
struct StepRamps {
    /// Ballast m_b, kg.
    mb: Ramp,
    /// Battery r_p1, m.
    rp: Ramp,
    /// Longest step that keeps both linear, s.
    h_max: f64,
    /// Pump power, W.
    pump_w: f64,
    /// Battery motor power, W.
    batt_w: f64,
}

/// The end of one step, before the cycle takes it.
#[derive(Debug, Clone, Copy)]
struct StepEnd {
    /// Step length, s.
    h: f64,
    /// The state at its end.
    y: State,
    /// Ballast m_b, kg, and battery r_p1, m, at its end.
    m_b: f64,
    r_p1: f64,
}

/// The recorded time series and when the next sample falls.
#[derive(Debug, Clone)]
struct Recorder {
    /// Time between samples, s (`None`: record none).
    interval: Option<f64>,
    /// Time of the next sample, s since the start of the run.
    next: f64,
    samples: Vec<SimSample>,
}

impl Recorder {
    /// Records the cycle's start when a sample falls due by then.
    fn at_cycle_start(&mut self, sim: &Simulator, run: &CycleRun, acc: Acc) {
        if self.interval.is_some() && run.t >= self.next {
            self.samples
                .push(sim.sample(run.t, run.cycle, run.mode, &run.y, run.m_b, run.r_p1, acc));
            self.next = advance_sample(self.interval, run.t, self.next);
        }
    }

    /// Records the samples that fall within the step from `run` to `end`,
    /// interpolating state, actuators and energy (`acc0` to `acc`, J)
    /// linearly: a dense output would cost more than a 5 s series needs.
    fn within_step(
        &mut self,
        sim: &Simulator,
        run: &CycleRun,
        acc0: &Acc,
        acc: &Acc,
        end: &StepEnd,
    ) {
        let Some(dt_s) = self.interval else {
            return;
        };
        let (t, h) = (run.t, end.h);
        while self.next <= t + h {
            let s = (self.next - t) / h;
            let ys = run.y + (end.y - run.y) * s;
            let mut e = *acc0;
            lerp_acc(&mut e, acc, s);
            self.samples.push(sim.sample(
                self.next,
                run.cycle,
                run.mode,
                &ys,
                run.m_b + (end.m_b - run.m_b) * s,
                run.r_p1 + (end.r_p1 - run.r_p1) * s,
                e,
            ));
            self.next += dt_s;
        }
    }
}

/// Why the ECM's plan cannot be flown: its violations, by phase.
fn infeasible(plan: &CycleResult) -> SimError {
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
    SimError::Infeasible(msgs.join("; "))
}

/// The depth where `mode` ends, m (the dive depth `depth`, or the
/// surface); the inflection ends on its actuators instead.
fn end_depth(mode: SimMode, depth: f64) -> Option<f64> {
    match mode {
        SimMode::Descent => Some(depth),
        SimMode::Ascent => Some(0.0),
        SimMode::Inflection => None,
    }
}

/// Shortens a step from `t` (s) at `y` that crossed the end depth `zt`
/// (m) so that it lands on it: up to 8 regula-falsi steps on the step
/// length, re-integrating from `y` each time, stopping within 1 um.
/// `step` is the crossing step (length s, end state); returns the landed one.
fn land<F>(
    stepper: &Stepper,
    f: &mut F,
    t: f64,
    y: &State,
    mode: SimMode,
    zt: f64,
    step: (f64, State),
) -> (f64, State)
where
    F: FnMut(f64, &State) -> State,
{
    let (mut h, mut y1) = step;
    let (mut ha, mut za) = (0.0, y[Z]);
    let (mut hb, mut zb) = (h, y1[Z]);
    for _ in 0..8 {
        let hs = ha + (hb - ha) * (zt - za) / (zb - za);
        let ys = stepper.exact(f, t, y, hs);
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
    (h, y1)
}

/// Fails when the phase has run longer than it is allowed (s).
fn check_stall(fl: &Flight, run: &CycleRun) -> Result<(), SimError> {
    let (limit, name) = match run.mode {
        SimMode::Descent => (fl.limit_desc, "descent"),
        SimMode::Inflection => (fl.limit_desc, "inflection"),
        SimMode::Ascent => (fl.limit_asc, "ascent"),
    };
    if run.t - run.mode_t0 > limit {
        return Err(SimError::Stalled {
            mode: name,
            limit_s: limit,
        });
    }
    Ok(())
}

/// One cycle's energy by unit, J: the accumulators now less at its start.
fn cycle_energy(acc: Acc, start: Acc) -> EnergyBreakdown {
    let e = acc.total();
    let e0 = start.total();
    EnergyBreakdown {
        buoyancy: e.buoyancy - e0.buoyancy,
        pitch: e.pitch - e0.pitch,
        control: e.control - e0.control,
        sensors: e.sensors - e0.sensors,
        comms: e.comms - e0.comms,
        total: e.total - e0.total,
    }
}
