//! Energy of one work cycle (Eqs. 68-80): buoyancy engine, pitch motor,
//! control unit, sensors and communication, with the cycle's times.

use serde::Serialize;

use super::ModelError;
use super::glide::{GlideModel, Limit, LimitSink, Phase, PhaseGlide, SteadyGlide, Violations};
use super::margins::{Margins, MarginsKept};
use super::ocean::DensityModel;
use super::vehicle::Vehicle;

/// Speed and glide angle magnitude of one phase.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PhaseSetting {
    /// Final speed through the water V_r, m/s.
    pub speed_mps: f64,
    /// |gamma|, rad (the phase gives the sign).
    pub gamma_rad: f64,
}

impl PhaseSetting {
    /// From a speed in m/s and |gamma| in degrees.
    pub fn from_deg(speed_mps: f64, gamma_deg: f64) -> Self {
        Self {
            speed_mps,
            gamma_rad: gamma_deg.to_radians(),
        }
    }
}

/// The settings of one work cycle: a descent, an ascent and the dive depth.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CycleSetting {
    /// Descent speed and angle.
    pub descent: PhaseSetting,
    /// Ascent speed and angle.
    pub ascent: PhaseSetting,
    /// Dive (inflection) depth z, m.
    pub depth_m: f64,
}

impl CycleSetting {
    /// The same speed and |gamma| (degrees) for both phases (Figure 8's setting).
    pub fn symmetric(speed_mps: f64, gamma_deg: f64, depth_m: f64) -> Self {
        let p = PhaseSetting::from_deg(speed_mps, gamma_deg);
        Self {
            descent: p,
            ascent: p,
            depth_m,
        }
    }
}

/// What surrounds the cycle: vertical current and surface times.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct CycleConditions {
    /// Vertical current V_f3, m/s, positive down (NED).
    pub current_down_mps: f64,
    /// Extra surface time t_add per cycle (control unit on), s.
    pub t_add_s: f64,
    /// Communication time t_com per cycle (modem on), s.
    pub t_com_s: f64,
}

/// Times of one cycle, s; `None` where a phase never ends.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CycleTimes {
    /// Descent time z / w_1, s.
    pub descent: Option<f64>,
    /// Ascent time z / w_2, s.
    pub ascent: Option<f64>,
    /// Navigation time t (Eq. 76, NED-consistent), s.
    pub navigation: Option<f64>,
    /// Navigation plus surface time, t + t_add, s.
    pub cycle: Option<f64>,
}

impl CycleTimes {
    /// No times (before they are known).
    pub const NONE: CycleTimes = CycleTimes {
        descent: None,
        ascent: None,
        navigation: None,
        cycle: None,
    };
}

/// Energy of one cycle by unit, J (Eq. 80).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct EnergyBreakdown {
    /// Buoyancy engine E_b (Eq. 69), J.
    pub buoyancy: f64,
    /// Pitch motor E_p (Eq. 74), J.
    pub pitch: f64,
    /// Control unit E_c (Eq. 77), J.
    pub control: f64,
    /// Sensors E_d (Eq. 78), J.
    pub sensors: f64,
    /// Communication E_com (Eq. 79), J.
    pub comms: f64,
    /// Sum, J.
    pub total: f64,
}

impl EnergyBreakdown {
    /// Every term multiplied by `k` (for fractional cycles on a leg).
    pub fn scaled(&self, k: f64) -> Self {
        Self {
            buoyancy: self.buoyancy * k,
            pitch: self.pitch * k,
            control: self.control * k,
            sensors: self.sensors * k,
            comms: self.comms * k,
            total: self.total * k,
        }
    }

    /// Term-by-term sum.
    pub fn add(&self, o: &Self) -> Self {
        Self {
            buoyancy: self.buoyancy + o.buoyancy,
            pitch: self.pitch + o.pitch,
            control: self.control + o.control,
            sensors: self.sensors + o.sensors,
            comms: self.comms + o.comms,
            total: self.total + o.total,
        }
    }
}

/// Everything the model says about one cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CycleResult {
    /// The descent.
    pub descent: PhaseGlide,
    /// The ascent.
    pub ascent: PhaseGlide,
    /// Oil moved per cycle, |m_b1/rho(z)| + |m_b2/rho(0)| (Eq. 68), m^3.
    pub oil_volume_m3: Option<f64>,
    /// Times.
    pub times: CycleTimes,
    /// Energy by unit; present whenever both phases have a steady glide and
    /// reach their ends, even if a ballast or battery limit is broken.
    pub energy: Option<EnergyBreakdown>,
}

impl CycleResult {
    /// Both phases within every limit.
    #[inline]
    pub fn feasible(&self) -> bool {
        self.descent.feasible() && self.ascent.feasible()
    }

    /// Total energy if the point is feasible, J.
    #[inline]
    pub fn feasible_energy_j(&self) -> Option<f64> {
        if self.feasible() {
            self.energy.map(|e| e.total)
        } else {
            None
        }
    }
}

#[derive(Debug, Clone, Copy)]
pub(super) struct SensorConst {
    pub(super) power_w: f64,
    pub(super) dz_m: f64,
    pub(super) dt_s: f64,
}

/// The energy consumption model of one vehicle in one density field: the
/// cost function everything else calls. Cheap to clone, `Send + Sync`.
#[derive(Debug, Clone)]
pub struct Ecm {
    pub(super) glide: GlideModel,
    pub(super) vehicle: Vehicle,
    pub(super) margins: Margins,
    /// Deepest dive the rating and its margin allow, m (infinite without a rating).
    pub(super) dive_depth_limit_m: f64,
    pub(super) pump_p0: f64,
    pub(super) pump_p1: f64,
    pub(super) pump_q0: f64,
    pub(super) pump_q1: f64,
    /// The vehicle's pump table, empty where it flies the lines.
    pub(super) pump_table: Vec<super::vehicle::PumpTableRow>,
    pub(super) valve_cost_j_per_m3: f64,
    pub(super) pitch_p0: f64,
    pub(super) pitch_p1_per_rad: f64,
    pub(super) two_over_vp: f64,
    pub(super) r_p1_neutral: f64,
    pub(super) control_w: f64,
    pub(super) comms_w: f64,
    /// Largest oil volume per phase, m^3 (infinite without a limit).
    pub(super) oil_max_m3: f64,
    pub(super) continuous_sensors_w: f64,
    pub(super) sampled_sensors: Vec<SensorConst>,
}

impl Ecm {
    /// Builds the model; validates the vehicle (set-up errors are `Err`).
    pub fn new(vehicle: &Vehicle) -> Result<Self, ModelError> {
        Self::with_density(vehicle, None)
    }

    /// Builds the model with a density profile in place of the vehicle's,
    /// on the vehicle's bare limits (no margins).
    pub fn with_density(
        vehicle: &Vehicle,
        density: Option<DensityModel>,
    ) -> Result<Self, ModelError> {
        Self::with_margins(vehicle, density, Margins::NONE)
    }

    /// Builds the model planning against the vehicle's limits tightened by
    /// `margins` (violations then name the tightened bound), while
    /// [`Ecm::vehicle`] stays the true vehicle that [`Ecm::margins_kept`]
    /// measures against. Margin errors have paths under `margins.`.
    pub fn with_margins(
        vehicle: &Vehicle,
        density: Option<DensityModel>,
        margins: Margins,
    ) -> Result<Self, ModelError> {
        vehicle.validate()?;
        margins
            .validate(&vehicle.limits)
            .map_err(|e| e.prefixed("margins"))?;
        let mut tight = vehicle.clone();
        tight.limits = margins.tighten(&vehicle.limits);
        let glide = GlideModel::new(&tight, density)?;
        let p = &vehicle.power;
        let (mut continuous, mut sampled) = (0.0, Vec::new());
        for s in &vehicle.sensors {
            if s.sample_depth_interval_m == 0.0 {
                continuous += s.power_w;
            } else {
                sampled.push(SensorConst {
                    power_w: s.power_w,
                    dz_m: s.sample_depth_interval_m,
                    dt_s: s.sample_time_s,
                });
            }
        }
        Ok(Self {
            r_p1_neutral: glide.neutral_r_p1_m(),
            glide,
            vehicle: vehicle.clone(),
            margins,
            dive_depth_limit_m: margins.dive_depth_limit_m(&vehicle.limits),
            pump_p0: p.pump_power.intercept_w,
            pump_p1: p.pump_power.slope_w_per_m,
            pump_q0: p.pump_flow.intercept_m3_per_s,
            pump_q1: p.pump_flow.slope_m3_per_s_per_m,
            pump_table: p.pump_table.clone().unwrap_or_default(),
            valve_cost_j_per_m3: p.valve_power_w / p.valve_flow_m3_per_s,
            pitch_p0: p.pitch_motor_power.intercept_w,
            // P_p takes |gamma| in degrees: fold the conversion into the slope.
            pitch_p1_per_rad: p.pitch_motor_power.slope_w_per_deg * (180.0 / std::f64::consts::PI),
            two_over_vp: 2.0 / p.pitch_mass_speed_mps,
            control_w: p.control_power_w,
            comms_w: p.comms_power_w,
            oil_max_m3: vehicle.limits.oil_volume_max_m3.unwrap_or(f64::INFINITY),
            continuous_sensors_w: continuous,
            sampled_sensors: sampled,
        })
    }

    /// The vehicle this model was built for.
    pub fn vehicle(&self) -> &Vehicle {
        &self.vehicle
    }

    /// The steady-glide part of the model.
    pub fn glide(&self) -> &GlideModel {
        &self.glide
    }

    /// The margins the model plans with.
    pub fn margins(&self) -> &Margins {
        &self.margins
    }

    /// Deepest dive the model allows, m: the rated depth less its margin,
    /// and no deeper than the density model answers.
    pub fn max_dive_depth_m(&self) -> f64 {
        self.dive_depth_limit_m
            .min(self.glide.density().max_depth_m())
    }

    /// The margins a phase of a dive to `depth_m` keeps on the true
    /// vehicle limits; `None` without a steady glide.
    pub fn margins_kept(&self, phase: &PhaseGlide, depth_m: f64) -> Option<MarginsKept> {
        phase
            .steady
            .map(|s| MarginsKept::of(&self.vehicle.limits, &s, depth_m))
    }

    /// Pump power P_pump(z), W: the vehicle's pump table where it has
    /// one, else the line.
    #[inline]
    pub fn pump_power_w(&self, depth_m: f64) -> f64 {
        if self.pump_table.is_empty() {
            self.pump_p0 + self.pump_p1 * depth_m
        } else {
            super::vehicle::pump_table_at(&self.pump_table, depth_m).0
        }
    }

    /// Pump flow q_pump(z), m^3/s: the vehicle's pump table where it has
    /// one, else the line.
    #[inline]
    pub fn pump_flow_m3_per_s(&self, depth_m: f64) -> f64 {
        if self.pump_table.is_empty() {
            self.pump_q0 + self.pump_q1 * depth_m
        } else {
            super::vehicle::pump_table_at(&self.pump_table, depth_m).1
        }
    }

    /// Pitch motor power P_p(|gamma|), W, for |gamma| in radians.
    #[inline]
    pub fn pitch_motor_power_w(&self, gamma_abs_rad: f64) -> f64 {
        self.pitch_p0 + self.pitch_p1_per_rad * gamma_abs_rad
    }

    /// Sensor energy of one phase of duration `t_s` covering `depth_m` at
    /// vertical speed `w_mps` (Eq. 78, with the notes' labels), J.
    #[inline]
    fn sensors_phase_j(&self, depth_m: f64, t_s: f64, w_mps: f64) -> f64 {
        let mut e = self.continuous_sensors_w * t_s;
        for s in &self.sampled_sensors {
            let denom = s.dz_m + s.dt_s * w_mps;
            e += s.power_w * depth_m * s.dt_s / denom;
        }
        e
    }

    /// The cost of pumping (at depth z) and venting (at the surface) one
    /// cubic metre of oil, P_pump(z)/q_pump(z) + P_v/q_v(0), J/m^3 (Eq. 69);
    /// `None` where the pump's flow line is not positive.
    #[inline]
    pub fn oil_cost_j_per_m3(&self, depth_m: f64) -> Option<f64> {
        let q = self.pump_flow_m3_per_s(depth_m);
        (q > 0.0).then(|| self.pump_power_w(depth_m) / q + self.valve_cost_j_per_m3)
    }

    /// One phase of a dive to `depth_m`: its steady glide and the parts of
    /// the cycle energy that belong to it alone. The cycle energy is a sum
    /// of the two phases' terms plus surface terms, which is what lets a
    /// planner search descent and ascent settings apart.
    #[inline(always)]
    pub fn phase_terms(
        &self,
        phase: Phase,
        setting: &PhaseSetting,
        depth_m: f64,
        current_down_mps: f64,
    ) -> PhaseTerms {
        let ballast_depth = match phase {
            Phase::Descent => depth_m,
            Phase::Ascent => 0.0,
        };
        let glide = self.glide.phase(
            phase,
            setting.speed_mps,
            setting.gamma_rad,
            ballast_depth,
            current_down_mps,
        );
        let e = self.phase_energy(&glide, setting, depth_m);
        PhaseTerms {
            glide,
            time_s: e.time_s,
            oil_m3: e.oil_m3,
            pitch_j: e.pitch_j,
            sensors_j: e.sensors_j,
        }
    }

    /// The energy terms of a solved phase (everything of [`PhaseTerms`]
    /// but the glide itself, which stays where it is).
    #[inline(always)]
    pub(super) fn phase_energy(
        &self,
        glide: &PhaseGlide,
        setting: &PhaseSetting,
        depth_m: f64,
    ) -> PhaseEnergy {
        self.phase_energy_of(
            glide.steady.as_ref(),
            glide.vertical_speed_mps,
            setting,
            depth_m,
        )
    }

    /// [`Ecm::phase_energy`] from the parts of the glide it reads: the
    /// steady solution and the vertical speed `w`, m/s.
    #[inline(always)]
    fn phase_energy_of(
        &self,
        steady: Option<&SteadyGlide>,
        w: f64,
        setting: &PhaseSetting,
        depth_m: f64,
    ) -> PhaseEnergy {
        let time_s = (depth_m > 0.0 && w > 0.0).then(|| depth_m / w);
        let oil_m3 = steady.map(|s| (s.ballast_kg / s.density_kg_per_m3).abs());
        let (mut pitch_j, mut sensors_j) = (None, None);
        if let (Some(s), Some(t)) = (steady, time_s) {
            pitch_j = Some(
                self.two_over_vp
                    * (s.r_p1_m - self.r_p1_neutral).abs()
                    * self.pitch_motor_power_w(setting.gamma_rad.abs()),
            );
            sensors_j = Some(self.sensors_phase_j(depth_m, t, w));
        }
        PhaseEnergy {
            time_s,
            oil_m3,
            pitch_j,
            sensors_j,
        }
    }

    /// Puts two phases' terms together into a cycle (Eqs. 68-80).
    #[inline(always)]
    pub fn combine(
        &self,
        descent: PhaseTerms,
        ascent: PhaseTerms,
        depth_m: f64,
        cond: &CycleConditions,
    ) -> CycleResult {
        let energy_of = |t: &PhaseTerms| PhaseEnergy {
            time_s: t.time_s,
            oil_m3: t.oil_m3,
            pitch_j: t.pitch_j,
            sensors_j: t.sensors_j,
        };
        let (d, a) = (energy_of(&descent), energy_of(&ascent));
        let mut r = CycleResult {
            descent: descent.glide,
            ascent: ascent.glide,
            oil_volume_m3: None,
            times: CycleTimes::NONE,
            energy: None,
        };
        self.finish(&mut r, &d, &a, depth_m, cond);
        r
    }

    /// Fills a cycle's shared checks, times, oil and energy in place.
    #[inline(always)]
    fn finish(
        &self,
        r: &mut CycleResult,
        descent: &PhaseEnergy,
        ascent: &PhaseEnergy,
        depth_m: f64,
        cond: &CycleConditions,
    ) {
        let oil_cost = self.oil_cost_j_per_m3(depth_m);
        self.cycle_checks(
            descent,
            ascent,
            depth_m,
            oil_cost,
            &mut r.descent.violations,
            &mut r.ascent.violations,
        );
        (r.times, r.oil_volume_m3, r.energy) = self.cycle_sums(descent, ascent, oil_cost, cond);
    }

    /// The cycle's own checks: depth, rating and pump flow (told with the
    /// descent's limits), and each phase's oil volume. `oil_cost` is
    /// [`Ecm::oil_cost_j_per_m3`] at `depth_m`.
    #[inline(always)]
    fn cycle_checks<S: LimitSink>(
        &self,
        descent: &PhaseEnergy,
        ascent: &PhaseEnergy,
        depth_m: f64,
        oil_cost: Option<f64>,
        descent_limits: &mut S,
        ascent_limits: &mut S,
    ) {
        let z = depth_m;
        if !(z > 0.0) {
            descent_limits.push(Limit::Depth, z, 0.0);
        } else if z > self.dive_depth_limit_m {
            descent_limits.push(Limit::DepthRating, z, self.dive_depth_limit_m);
        }
        if oil_cost.is_none() {
            descent_limits.push(Limit::PumpFlow, self.pump_flow_m3_per_s(z), 0.0);
        }
        for (v, oil) in [
            (descent_limits, descent.oil_m3),
            (ascent_limits, ascent.oil_m3),
        ] {
            if let Some(o) = oil
                && o > self.oil_max_m3
            {
                v.push(Limit::OilVolume, o, self.oil_max_m3);
            }
        }
    }

    /// A cycle's times, oil volume (m^3) and energy from its phases' terms
    /// (Eqs. 68-80).
    #[inline(always)]
    fn cycle_sums(
        &self,
        descent: &PhaseEnergy,
        ascent: &PhaseEnergy,
        oil_cost: Option<f64>,
        cond: &CycleConditions,
    ) -> (CycleTimes, Option<f64>, Option<EnergyBreakdown>) {
        let nav = match (descent.time_s, ascent.time_s) {
            (Some(a), Some(b)) => Some(a + b),
            _ => None,
        };
        let times = CycleTimes {
            descent: descent.time_s,
            ascent: ascent.time_s,
            navigation: nav,
            cycle: nav.map(|t| t + cond.t_add_s),
        };
        let oil = match (descent.oil_m3, ascent.oil_m3) {
            (Some(a), Some(b)) => Some(a + b),
            _ => None,
        };
        let energy = match (oil, oil_cost, nav, descent.pitch_j, ascent.pitch_j) {
            (Some(v_oil), Some(c), Some(t), Some(p1), Some(p2)) => {
                let buoyancy = v_oil * c;
                let pitch = p1 + p2;
                let control = (t + cond.t_add_s) * self.control_w;
                let sensors = descent.sensors_j.unwrap_or(0.0) + ascent.sensors_j.unwrap_or(0.0);
                let comms = cond.t_com_s * self.comms_w;
                Some(EnergyBreakdown {
                    buoyancy,
                    pitch,
                    control,
                    sensors,
                    comms,
                    total: buoyancy + pitch + control + sensors + comms,
                })
            }
            _ => None,
        };
        (times, oil, energy)
    }

    /// What a cost function needs of one cycle, or the limits it breaks:
    /// [`Ecm::evaluate`]'s numbers and lists bit for bit, with none of the
    /// record a cost does not read (the steady solutions, the energy by
    /// unit), and no energy at all for a cycle that breaks a limit.
    #[inline]
    // Large Err by value on purpose: a search meets it at every infeasible
    // point, where a Box would allocate.
    #[allow(clippy::result_large_err)]
    pub fn cycle_cost(
        &self,
        setting: &CycleSetting,
        cond: &CycleConditions,
    ) -> Result<CycleCost, BrokenLimits> {
        let z = setting.depth_m;
        let w = cond.current_down_mps;
        let mut broken = BrokenLimits {
            descent: Violations::default(),
            ascent: Violations::default(),
        };
        let (ds, as_) = (&setting.descent, &setting.ascent);
        let (dv, av) = (&mut broken.descent, &mut broken.ascent);
        let g = &self.glide;
        let d = g.phase_with(Phase::Descent, ds.speed_mps, ds.gamma_rad, z, w, dv);
        let a = g.phase_with(Phase::Ascent, as_.speed_mps, as_.gamma_rad, 0.0, w, av);
        let de = self.phase_energy_of(d.steady.as_ref(), d.vertical_speed_mps, ds, z);
        let ae = self.phase_energy_of(a.steady.as_ref(), a.vertical_speed_mps, as_, z);
        let oil_cost = self.oil_cost_j_per_m3(z);
        self.cycle_checks(&de, &ae, z, oil_cost, dv, av);
        if !(dv.is_empty() && av.is_empty()) {
            return Err(broken);
        }
        let (times, _, energy) = self.cycle_sums(&de, &ae, oil_cost, cond);
        let (Some(e), Some(t1), Some(t2)) = (energy, times.descent, times.ascent) else {
            return Err(broken);
        };
        Ok(CycleCost {
            total_j: e.total,
            descent_s: t1,
            ascent_s: t2,
            horizontal_speed_mps: [d.horizontal_speed_mps, a.horizontal_speed_mps],
        })
    }

    /// Evaluates one cycle: every phase quantity, the limits broken, the
    /// times and the energy by unit.
    #[inline]
    pub fn evaluate(&self, setting: &CycleSetting, cond: &CycleConditions) -> CycleResult {
        let z = setting.depth_m;
        let w = cond.current_down_mps;
        // The glides are built where the result keeps them: no copies of
        // the (large) phase records on the hot path.
        let mut r = CycleResult {
            descent: self.glide.phase(
                Phase::Descent,
                setting.descent.speed_mps,
                setting.descent.gamma_rad,
                z,
                w,
            ),
            ascent: self.glide.phase(
                Phase::Ascent,
                setting.ascent.speed_mps,
                setting.ascent.gamma_rad,
                0.0,
                w,
            ),
            oil_volume_m3: None,
            times: CycleTimes::NONE,
            energy: None,
        };
        let d = self.phase_energy(&r.descent, &setting.descent, z);
        let a = self.phase_energy(&r.ascent, &setting.ascent, z);
        self.finish(&mut r, &d, &a, z, cond);
        r
    }
}

/// The energy terms of one phase, without its glide.
#[derive(Debug, Clone, Copy)]
pub(super) struct PhaseEnergy {
    pub(super) time_s: Option<f64>,
    pub(super) oil_m3: Option<f64>,
    pub(super) pitch_j: Option<f64>,
    pub(super) sensors_j: Option<f64>,
}

/// One phase's share of a cycle: its glide and the energy terms that
/// depend on it alone.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhaseTerms {
    /// The steady glide and its violations.
    pub glide: PhaseGlide,
    /// Phase duration z / w, s (`None` if it never ends).
    pub time_s: Option<f64>,
    /// Oil volume |m_b / rho| moved for this phase, m^3.
    pub oil_m3: Option<f64>,
    /// Pitch motor energy 2 |r_p1 - r_p1^0| / v_p P_p(|gamma|), J.
    pub pitch_j: Option<f64>,
    /// Sensor energy over the phase, J.
    pub sensors_j: Option<f64>,
}

/// The parts of a feasible cycle a cost function reads.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CycleCost {
    /// Energy of the cycle, J.
    pub total_j: f64,
    /// Descent time, s.
    pub descent_s: f64,
    /// Ascent time, s.
    pub ascent_s: f64,
    /// Horizontal speed through the water of the descent and the ascent, m/s.
    pub horizontal_speed_mps: [f64; 2],
}

impl CycleCost {
    /// From a full result: the limits it breaks unless it is within every
    /// limit with its energy and times.
    #[allow(clippy::result_large_err)]
    pub fn of(r: &CycleResult) -> Result<Self, BrokenLimits> {
        let broken = || BrokenLimits {
            descent: r.descent.violations,
            ascent: r.ascent.violations,
        };
        if !r.feasible() {
            return Err(broken());
        }
        let (Some(e), Some(t1), Some(t2)) = (r.energy, r.times.descent, r.times.ascent) else {
            return Err(broken());
        };
        Ok(Self {
            total_j: e.total,
            descent_s: t1,
            ascent_s: t2,
            horizontal_speed_mps: [
                r.descent.horizontal_speed_mps,
                r.ascent.horizontal_speed_mps,
            ],
        })
    }
}

/// The limits a cycle breaks, as [`CycleResult`] lists them: each phase's,
/// the cycle's own checks (depth, rating, pump flow) with the descent's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BrokenLimits {
    /// The descent's (and the cycle's) violations.
    pub descent: Violations,
    /// The ascent's violations.
    pub ascent: Violations,
}

/// A model of one work cycle: the paper's steady-state ECM ([`Ecm`]) or a
/// refinement of it. Planners, sweeps and batch runs are generic over this,
/// so `--model` can swap the physics without touching them.
pub trait CycleModel: Send + Sync {
    /// Evaluates one cycle.
    fn evaluate_cycle(&self, setting: &CycleSetting, cond: &CycleConditions) -> CycleResult;
    /// What a cost function needs of one cycle: its numbers exactly when
    /// [`CycleModel::evaluate_cycle`] finds it within every limit, else
    /// the limits it breaks. A model may give it more cheaply than the
    /// full record, but must give the same numbers.
    #[inline]
    // Large Err by value on purpose: a search meets it at every infeasible
    // point, where a Box would allocate.
    #[allow(clippy::result_large_err)]
    fn cycle_cost(
        &self,
        setting: &CycleSetting,
        cond: &CycleConditions,
    ) -> Result<CycleCost, BrokenLimits> {
        CycleCost::of(&self.evaluate_cycle(setting, cond))
    }
    /// The underlying steady-state model (vehicle, limits, density).
    fn ecm(&self) -> &Ecm;
}

impl CycleModel for Ecm {
    #[inline]
    fn evaluate_cycle(&self, setting: &CycleSetting, cond: &CycleConditions) -> CycleResult {
        self.evaluate(setting, cond)
    }
    #[inline]
    fn cycle_cost(
        &self,
        setting: &CycleSetting,
        cond: &CycleConditions,
    ) -> Result<CycleCost, BrokenLimits> {
        Ecm::cycle_cost(self, setting, cond)
    }
    fn ecm(&self) -> &Ecm {
        self
    }
}
