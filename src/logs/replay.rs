//! A real deployment replayed against the planner (issue 21, part 4): each
//! dive's fix-to-fix displacement is a leg, its measured DAC the leg's
//! current, and for every leg the energy the glider used (its counters),
//! the model's energy for the settings the pilot flew (each flown cycle
//! through [`Ecm::evaluate`], as `validate` does) and the least energy the
//! optimizer finds for the same leg inside the same envelope. The saving
//! is stated against the model's own energy for the pilot's settings, so
//! the model's error cancels to first order; a saving smaller than that
//! error on the same dives is not shown by the data.

use super::validate::{SpeedMode, mape_pct, measured_energy_j, model_energy};
use super::{Current, Dive, DiveSkip, Fix, FlownDive};
use crate::model::{CycleConditions, DiveFlight, Ecm, Envelope, EnvelopeViolation};
use crate::plan::{
    Leg, LegFlight, LegProblem, Position, SearchBounds, SearchSettings, binding_constraints,
    optimize_leg,
};

/// The search box of a replayed leg before the envelope cuts it: V_r,
/// m/s. Wider than a mission's default so that the envelope, not the box,
/// is what binds.
pub const REPLAY_SPEED_MPS: (f64, f64) = (0.05, 1.0);
/// |gamma| of the box, degrees.
pub const REPLAY_GAMMA_DEG: (f64, f64) = (5.0, 60.0);
/// Shallowest dive the plan may choose, m (or half the pilot's depth
/// where that is shallower: the comet's yos are 42 m).
pub const REPLAY_MIN_DEPTH_M: f64 = 10.0;

/// One dive to replay: the dive, its flown form and the envelope its leg
/// is planned in (with where that envelope came from).
#[derive(Debug, Clone)]
pub struct ReplayInput<'a> {
    /// The dive (fixes, counters).
    pub dive: &'a Dive,
    /// The dive as flown, with its DAC.
    pub flown: &'a FlownDive,
    /// The envelope of this leg (the vehicle's, a file's, or the dive's own
    /// pilot parameters).
    pub envelope: Envelope,
}

/// The plan for one replayed leg.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannedLeg {
    /// The optimizer's least-energy flight of the leg.
    pub flight: LegFlight,
    /// What holds it where it is (the plan table's `binding` column).
    pub binding: Vec<&'static str>,
}

/// One replayed leg: the three energies side by side.
#[derive(Debug, Clone, PartialEq)]
pub struct ReplayLeg {
    /// Dive number.
    pub dive: u32,
    /// The fix before the dive.
    pub start: Fix,
    /// The fix after it.
    pub end: Fix,
    /// Fix-to-fix distance made good, m.
    pub length_m: f64,
    /// The dive's measured DAC, the leg's current, m/s.
    pub dac: Current,
    /// Time the glider took (the counter interval, surfacing to surfacing), s.
    pub measured_time_s: f64,
    /// Energy the counters measured over the dive, J (their difference,
    /// roll included).
    pub measured_j: f64,
    /// The same less the roll motor's device records (what the model is
    /// compared with, as `validate` does), J.
    pub measured_no_roll_j: f64,
    /// The model's energy for the settings the pilot flew, J.
    pub model_j: f64,
    /// The model's time for those settings (the flown cycles plus the
    /// surface time), s.
    pub model_time_s: f64,
    /// The model's error on this dive, (model - measured) / measured, %.
    pub model_error_pct: f64,
    /// The model's energy for the pilot's mean setting held on the leg's
    /// track (the plan's leg cost at the pilot's setting, envelope not
    /// checked), J, or why it cannot fly the leg: the gap to
    /// [`ReplayLeg::model_j`] is what steering along the fix-to-fix line
    /// instead of where the glider headed is worth, the gap from it to
    /// the plan what the settings are worth.
    pub model_on_track: Result<LegFlight, String>,
    /// Mean |gamma| the pilot flew (time-weighted over the phases), degrees.
    pub pilot_gamma_deg: f64,
    /// Mean speed through the water the pilot flew, m/s.
    pub pilot_speed_mps: f64,
    /// Deepest model cycle depth the pilot flew, m (the plan's depth cap:
    /// the water is known to be at least this deep there).
    pub pilot_depth_m: f64,
    /// Cycles the pilot flew in the dive (1 for a Seaglider dive; a
    /// Slocum segment's yos).
    pub pilot_cycles: usize,
    /// The limits the pilot's own flight broke in the model: the vehicle's
    /// (ballast, battery travel, ...) and the leg's envelope's, each once.
    pub pilot_outside: Vec<String>,
    /// The plan, or why the optimizer found no setting inside the envelope.
    pub plan: Result<PlannedLeg, String>,
}

impl ReplayLeg {
    /// km/day made good at `time_s` over the leg.
    fn km_per_day(&self, time_s: f64) -> f64 {
        self.length_m / 1e3 / (time_s / 86_400.0)
    }
    /// km/day the glider made good.
    pub fn measured_km_per_day(&self) -> f64 {
        self.km_per_day(self.measured_time_s)
    }
    /// km/day of the model's flight of the pilot's settings.
    pub fn model_km_per_day(&self) -> f64 {
        self.km_per_day(self.model_time_s)
    }
    /// The plan's energy, J, when it has one.
    pub fn plan_j(&self) -> Option<f64> {
        self.plan.as_ref().ok().map(|p| p.flight.energy_j.total)
    }
    /// The plan's km/day, when it has one.
    pub fn plan_km_per_day(&self) -> Option<f64> {
        let p = self.plan.as_ref().ok()?;
        Some(self.km_per_day(p.flight.time_s))
    }
    /// The plan's saving against the model's energy for the pilot's
    /// settings, (model - plan) / model, %.
    pub fn saving_pct(&self) -> Option<f64> {
        self.plan_j()
            .map(|p| 100.0 * (self.model_j - p) / self.model_j)
    }
    /// The model's energy for the pilot's setting held on the track, J.
    pub fn model_on_track_j(&self) -> Option<f64> {
        self.model_on_track.as_ref().ok().map(|f| f.energy_j.total)
    }
    /// Whether the saving is larger than the model's error on this dive
    /// (`None` without a plan).
    pub fn saving_shown(&self) -> Option<bool> {
        self.saving_pct().map(|s| s > self.model_error_pct.abs())
    }
}

/// The sums over the legs that have all three energies.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReplayTotals {
    /// Legs summed.
    pub legs: usize,
    /// Distance made good, m.
    pub length_m: f64,
    /// Measured energy (counters), J.
    pub measured_j: f64,
    /// The same less roll, J.
    pub measured_no_roll_j: f64,
    /// Model energy of the pilot's settings, J.
    pub model_j: f64,
    /// Plan energy, J.
    pub plan_j: f64,
    /// Time the glider took, s.
    pub measured_time_s: f64,
    /// The model's time of the pilot's settings, s.
    pub model_time_s: f64,
    /// The plan's time, s.
    pub plan_time_s: f64,
    /// MAPE of the model on these dives, %.
    pub model_mape_pct: f64,
}

impl ReplayTotals {
    /// The plan's saving against the model's energy for the pilot's settings, %.
    pub fn saving_pct(&self) -> f64 {
        100.0 * (self.model_j - self.plan_j) / self.model_j
    }
    /// The model's error on the summed energy, (model - measured) / measured, %.
    pub fn model_error_pct(&self) -> f64 {
        100.0 * (self.model_j - self.measured_no_roll_j) / self.measured_no_roll_j
    }
    /// Whether the saving is larger than the model's MAPE on these dives.
    pub fn saving_shown(&self) -> bool {
        self.saving_pct() > self.model_mape_pct
    }
    /// km/day at `time_s` over the summed distance.
    pub fn km_per_day(&self, time_s: f64) -> f64 {
        self.length_m / 1e3 / (time_s / 86_400.0)
    }
}

/// A replayed deployment.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Replay {
    /// The legs, in dive order.
    pub legs: Vec<ReplayLeg>,
    /// Dives left out, with the reason.
    pub skipped: Vec<(u32, String)>,
}

impl Replay {
    /// The sums over the legs with a plan; `None` when no leg has one.
    pub fn totals(&self) -> Option<ReplayTotals> {
        let full: Vec<&ReplayLeg> = self.legs.iter().filter(|l| l.plan.is_ok()).collect();
        if full.is_empty() {
            return None;
        }
        let sum = |f: &dyn Fn(&ReplayLeg) -> f64| full.iter().map(|l| f(l)).sum::<f64>();
        Some(ReplayTotals {
            legs: full.len(),
            length_m: sum(&|l| l.length_m),
            measured_j: sum(&|l| l.measured_j),
            measured_no_roll_j: sum(&|l| l.measured_no_roll_j),
            model_j: sum(&|l| l.model_j),
            plan_j: sum(&|l| l.plan_j().unwrap_or(0.0)),
            measured_time_s: sum(&|l| l.measured_time_s),
            model_time_s: sum(&|l| l.model_time_s),
            plan_time_s: sum(&|l| l.plan.as_ref().map_or(0.0, |p| p.flight.time_s)),
            model_mape_pct: mape_pct(full.iter().map(|l| l.model_error_pct)),
        })
    }
}

/// Time-weighted mean |gamma| (degrees) and water speed (m/s) of a flown
/// dive's phases.
fn pilot_means(flown: &FlownDive) -> (f64, f64) {
    let (mut g, mut v, mut t) = (0.0, 0.0, 0.0);
    for c in &flown.cycles {
        for p in [&c.descent, &c.ascent] {
            g += p.gamma_abs_deg * p.duration_s;
            v += p.water_speed_mps() * p.duration_s;
            t += p.duration_s;
        }
    }
    (g / t, v / t)
}

/// The vehicle limits and envelope bounds the pilot's flown cycles broke
/// (each cycle through the model, as the plan's would be checked), each
/// limit once (the first cycle's value).
fn pilot_outside(ecm: &Ecm, flown: &FlownDive, envelope: &Envelope) -> Vec<String> {
    let mut out: Vec<EnvelopeViolation> = Vec::new();
    let mut limits: Vec<String> = Vec::new();
    let n = flown.cycles.len() as f64;
    for c in &flown.cycles {
        let setting = crate::model::CycleSetting {
            descent: crate::model::PhaseSetting::from_deg(
                c.descent.water_speed_mps(),
                c.descent.gamma_abs_deg,
            ),
            ascent: crate::model::PhaseSetting::from_deg(
                c.ascent.water_speed_mps(),
                c.ascent.gamma_abs_deg,
            ),
            depth_m: c.depth_m,
        };
        let r = ecm.evaluate(&setting, &CycleConditions::default());
        for (phase, vs) in [
            ("descent", &r.descent.violations),
            ("ascent", &r.ascent.violations),
        ] {
            for v in vs.as_slice() {
                let name = format!("{phase}: {v}");
                let key = name.split(' ').take(3).collect::<Vec<_>>().join(" ");
                if !limits.iter().any(|l| l.starts_with(&key)) {
                    limits.push(name);
                }
            }
        }
        if let Some(d) = DiveFlight::of_result(&r, c.depth_m, flown.surface_time_s / n) {
            for v in envelope.check(&d) {
                if !out
                    .iter()
                    .any(|o: &EnvelopeViolation| o.limit == v.limit && o.phase == v.phase)
                {
                    out.push(v);
                }
            }
        }
    }
    limits.extend(out.iter().map(|v| v.to_string()));
    limits
}

/// The pilot's setting as one cycle: each phase's speed and |gamma| the
/// duration-weighted mean over the flown cycles, the mean cycle depth.
fn pilot_setting(flown: &FlownDive) -> crate::model::CycleSetting {
    let mean = |f: &dyn Fn(&super::FlownCycle) -> &super::flown::FlownPhase| {
        let (mut v, mut g, mut t) = (0.0, 0.0, 0.0);
        for c in &flown.cycles {
            let p = f(c);
            v += p.water_speed_mps() * p.duration_s;
            g += p.gamma_abs_deg * p.duration_s;
            t += p.duration_s;
        }
        crate::model::PhaseSetting::from_deg(v / t, g / t)
    };
    let n = flown.cycles.len() as f64;
    crate::model::CycleSetting {
        descent: mean(&|c| &c.descent),
        ascent: mean(&|c| &c.ascent),
        depth_m: flown.cycles.iter().map(|c| c.depth_m).sum::<f64>() / n,
    }
}

/// The surface time and calls of one cycle as the pilot flew them (a
/// Slocum segment's shared over its yos).
fn pilot_conditions(flown: &FlownDive) -> CycleConditions {
    let n = flown.cycles.len() as f64;
    CycleConditions {
        current_down_mps: 0.0,
        t_add_s: flown.surface_time_s / n,
        t_com_s: flown.comms_time_s / n,
    }
}

/// The least-energy flight of one replayed leg: the same surface time per
/// cycle as the pilot's (a Slocum segment's surface time shared over its
/// yos), no deeper than the pilot dived, inside `envelope`.
fn plan_leg(
    ecm: &Ecm,
    leg: &Leg,
    flown: &FlownDive,
    depth_cap_m: f64,
) -> Result<PlannedLeg, String> {
    let cond = pilot_conditions(flown);
    let cap = depth_cap_m.min(ecm.max_dive_depth_m());
    let bounds = SearchBounds {
        speed_mps: REPLAY_SPEED_MPS,
        gamma_rad: (
            REPLAY_GAMMA_DEG.0.to_radians(),
            REPLAY_GAMMA_DEG.1.to_radians(),
        ),
        depth_m: (REPLAY_MIN_DEPTH_M.min(0.5 * cap), cap),
    };
    let p = LegProblem {
        model: ecm,
        leg,
        cond,
        bounds,
        symmetric: false,
        time_weight_w: 0.0,
    };
    let flight = optimize_leg(&p, &SearchSettings::default()).best?;
    let binding = binding_constraints(&flight, ecm.margins(), cap);
    Ok(PlannedLeg { flight, binding })
}

/// Replays one dive; `Err` says why it cannot be (no counters, no model
/// energy for the flown settings).
fn replay_dive(ecm: &Ecm, input: &ReplayInput<'_>) -> Result<ReplayLeg, DiveSkip> {
    let (dive, flown) = (input.dive, input.flown);
    let counters = dive.energy.ok_or(DiveSkip::NoCounterReading)?;
    let no_roll = measured_energy_j(dive).ok_or(DiveSkip::NoCounterReading)?;
    if !(no_roll > 0.0) {
        return Err(DiveSkip::MeasuredNotPositive {
            measured_j: no_roll,
        });
    }
    let model = model_energy(ecm, flown, SpeedMode::Water)?;
    let nav: f64 = flown
        .cycles
        .iter()
        .map(|c| c.descent.duration_s + c.ascent.duration_s)
        .sum();
    let start = Position::LatLon {
        lat_deg: dive.start_fix.lat_deg,
        lon_deg: dive.start_fix.lon_deg,
    };
    let end = Position::LatLon {
        lat_deg: dive.end_fix.lat_deg,
        lon_deg: dive.end_fix.lon_deg,
    };
    let depth = flown.cycles.iter().map(|c| c.depth_m).fold(0.0, f64::max);
    let current = crate::current::Current {
        north_mps: flown.dac.north_mps,
        east_mps: flown.dac.east_mps,
    };
    let leg = Leg::with_current(
        0,
        start,
        end,
        depth,
        crate::current::LocalCurrent::Uniform(current),
    );
    let mut planner = ecm.vehicle().clone();
    planner.envelope = input.envelope.clone();
    let plan = Ecm::with_margins(&planner, None, *ecm.margins())
        .map_err(|e| format!("the leg's envelope: {e}"))
        .and_then(|m| {
            if leg.length_m > 0.0 {
                plan_leg(&m, &leg, flown, depth)
            } else {
                Err("the glider surfaced where it dived (no distance made good)".into())
            }
        });
    let (gamma, speed) = pilot_means(flown);
    let setting = pilot_setting(flown);
    let cond = pilot_conditions(flown);
    let model_on_track =
        crate::plan::leg::fly_leg_with_cycle(&leg, &setting, &cond, ecm.evaluate(&setting, &cond))
            .map_err(|e| e.to_string());
    Ok(ReplayLeg {
        dive: dive.id,
        start: dive.start_fix,
        end: dive.end_fix,
        length_m: leg.length_m,
        dac: flown.dac,
        measured_time_s: counters.span_s,
        measured_j: counters.energy_j,
        measured_no_roll_j: no_roll,
        model_j: model.total,
        model_time_s: nav + flown.surface_time_s,
        model_error_pct: 100.0 * (model.total - no_roll) / no_roll,
        model_on_track,
        pilot_gamma_deg: gamma,
        pilot_speed_mps: speed,
        pilot_depth_m: depth,
        pilot_cycles: flown.cycles.len(),
        pilot_outside: pilot_outside(ecm, flown, &input.envelope),
        plan,
    })
}

/// Replays the dives in order with `ecm` (the vehicle's model, its
/// margins; each leg planned inside its input's envelope). Dives that
/// cannot be replayed are listed with the reason.
pub fn replay(ecm: &Ecm, inputs: &[ReplayInput<'_>]) -> Replay {
    let mut out = Replay::default();
    for i in inputs {
        match replay_dive(ecm, i) {
            Ok(l) => out.legs.push(l),
            Err(e) => out.skipped.push((i.dive.id, e.to_string())),
        }
    }
    out
}
