//! One leg: its geometry, its current by segment, and the leg cost (energy
//! and time to fly it at a given cycle setting), the function the optimizer
//! and other planners call.
//!
//! Time: a leg starts at `depart_s` (s since 1970-01-01T00:00:00 UTC, or
//! since the mission's start when it gives no clock time); the leg cost
//! walks the segments in order and takes each one's current at the moment
//! the glider enters it. A current that does not change in time makes the
//! moment irrelevant.

use crate::current::{Current, CurrentField, LocalCurrent, Probe, SeaFloor, Water};
use crate::model::Violations;
use crate::model::{
    CycleConditions, CycleModel, CycleResult, CycleSetting, DiveFlight, EnergyBreakdown,
    MarginsKept, Phase,
};

use super::geometry::{Position, interpolate, length_and_bearing};

/// Segment length for current lookups along a leg, m (pinned: ceil(L / 1000 m) segments).
pub const SEGMENT_LENGTH_M: f64 = 1000.0;
/// Most segments a leg is cut into (past 100,000 km, segments grow longer
/// than [`SEGMENT_LENGTH_M`], so no length can exhaust memory).
pub const MAX_SEGMENTS: usize = 100_000;

/// Longest leg [`Leg::straight`] builds, m (a quarter of the Earth's
/// circumference: a longer one is a typo).
pub const MAX_STRAIGHT_LENGTH_M: f64 = 1.0e7;

/// A stretch of a leg with one current.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    /// Length, m.
    pub length_m: f64,
    /// Midpoint, in the mission's frame.
    pub midpoint: Position,
    /// The current a dive feels there, against dive depth.
    pub current: LocalCurrent,
}

/// What a pilot calls a waypoint: its name and the radius within which
/// the glider counts it reached.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct WaypointTag {
    /// Name (the mission's, or `WP<i>` with i its place in `waypoints`).
    pub name: String,
    /// Arrival radius, m, when the mission gives one.
    pub radius_m: Option<f64>,
}

/// A leg between two waypoints, ready to be costed.
#[derive(Debug, Clone, PartialEq)]
pub struct Leg {
    /// 0-based index in the mission (people see [`Leg::number`]).
    pub index: usize,
    /// The waypoint the leg starts from.
    pub from: WaypointTag,
    /// The waypoint the leg ends at.
    pub to: WaypointTag,
    /// Start waypoint.
    pub start: Position,
    /// End waypoint.
    pub end: Position,
    /// Length, m.
    pub length_m: f64,
    /// Track bearing, rad clockwise from north (initial great-circle bearing).
    pub bearing_rad: f64,
    /// Deepest dive allowed on this leg, m (bounds and the end waypoint's cap).
    pub depth_cap_m: f64,
    /// Equal segments with their currents.
    pub segments: Vec<Segment>,
    /// When the glider starts the leg, s since 1970-01-01T00:00:00 UTC (or
    /// since the mission's start); the planner sets it as it carries the
    /// moment along the legs. 0 from the constructors.
    pub depart_s: f64,
    /// The shallowest water along the leg, m, and where (when known).
    pub shallowest: Option<(f64, Position)>,
    /// Why no setting can fly this leg whatever it is (it crosses land).
    pub blocked: Option<String>,
    /// The bearing the constructor saw with its sine and cosine: `split`
    /// runs in the search's inner loop, and `bearing_rad` may be changed.
    track_trig: [f64; 3],
}

/// `sin_cos` out of line: inline, the compiler computes it ahead of the
/// check that makes it unneeded.
#[cold]
#[inline(never)]
fn sin_cos_cold(x: f64) -> (f64, f64) {
    x.sin_cos()
}

/// `[bearing, sin, cos]` for [`Leg::split`].
fn track_trig(bearing_rad: f64) -> [f64; 3] {
    let (s, c) = bearing_rad.sin_cos();
    [bearing_rad, s, c]
}

/// "LAT, LON" (or "x_m, y_m") of a position, for messages.
pub fn describe_position(p: &Position) -> String {
    match *p {
        Position::LatLon { lat_deg, lon_deg } => format!("{lat_deg:.4}, {lon_deg:.4}"),
        Position::Local { x_m, y_m } => format!("x_m {x_m:.0}, y_m {y_m:.0}"),
    }
}

impl Leg {
    /// Builds a leg, looking up the current at each segment's midpoint with
    /// `current_at`; `None` from it means the field does not cover the point.
    pub fn new(
        index: usize,
        start: Position,
        end: Position,
        depth_cap_m: f64,
        mut current_at: impl FnMut(&Position) -> Option<LocalCurrent>,
    ) -> Result<Self, Position> {
        let (length_m, bearing_rad) = length_and_bearing(&start, &end);
        let n = (length_m / SEGMENT_LENGTH_M).ceil();
        let n = if n.is_finite() {
            (n as usize).clamp(1, MAX_SEGMENTS)
        } else {
            1
        };
        // Adjacent segments with an identical uniform current cost the same:
        // merged as they come, so a uniform field costs one segment per leg.
        let mut merged: Vec<Segment> = Vec::new();
        for k in 0..n {
            let mid = interpolate(&start, &end, (k as f64 + 0.5) / n as f64);
            let current = current_at(&mid).ok_or(mid)?;
            let s = Segment {
                length_m: length_m / n as f64,
                midpoint: mid,
                current,
            };
            match merged.last_mut() {
                Some(last)
                    if matches!(last.current, LocalCurrent::Uniform(_))
                        && last.current == s.current =>
                {
                    last.length_m += s.length_m;
                }
                _ => merged.push(s),
            }
        }
        Ok(Self {
            index,
            from: WaypointTag::default(),
            to: WaypointTag::default(),
            start,
            end,
            length_m,
            bearing_rad,
            depth_cap_m,
            segments: merged,
            depart_s: 0.0,
            shallowest: None,
            blocked: None,
            track_trig: track_trig(bearing_rad),
        })
    }

    /// A leg with the same `current` all along (a horizontally uniform
    /// field): one segment, whatever the length.
    pub fn with_current(
        index: usize,
        start: Position,
        end: Position,
        depth_cap_m: f64,
        current: LocalCurrent,
    ) -> Self {
        let (length_m, bearing_rad) = length_and_bearing(&start, &end);
        Self {
            index,
            from: WaypointTag::default(),
            to: WaypointTag::default(),
            start,
            end,
            length_m,
            bearing_rad,
            depth_cap_m,
            depart_s: 0.0,
            shallowest: None,
            blocked: None,
            track_trig: track_trig(bearing_rad),
            segments: vec![Segment {
                length_m,
                midpoint: interpolate(&start, &end, 0.5),
                current,
            }],
        }
    }

    /// A straight leg of `length_m` in one current `current`, for costing a
    /// leg given by its length and its along- and cross-track currents
    /// rather than by waypoints: the leg runs due north in a local frame, so
    /// the current's north component is along the track and its east
    /// component across it (positive to starboard), and headings are
    /// relative to the track. `Err` names the bad value (`length_m`,
    /// `current_along_mps`, `current_across_mps`).
    pub fn straight(
        length_m: f64,
        current: LocalCurrent,
        depth_cap_m: f64,
    ) -> Result<Self, crate::model::ModelError> {
        let bad = |path: &str, message: String| crate::model::ModelError::InvalidParameter {
            path: path.into(),
            message,
        };
        if !(length_m.is_finite() && length_m > 0.0 && length_m <= MAX_STRAIGHT_LENGTH_M) {
            return Err(bad(
                "length_m",
                format!(
                    "must be a positive length up to {MAX_STRAIGHT_LENGTH_M} m, got {length_m}"
                ),
            ));
        }
        if let LocalCurrent::Uniform(c) = current {
            for (path, v) in [
                ("current_along_mps", c.north_mps),
                ("current_across_mps", c.east_mps),
            ] {
                if !v.is_finite() {
                    return Err(bad(path, format!("must be a finite number, got {v}")));
                }
            }
        }
        // One current over the whole leg: one segment (segments exist to
        // follow a field that changes along the track).
        Ok(Self {
            index: 0,
            from: WaypointTag::default(),
            to: WaypointTag::default(),
            start: Position::Local { x_m: 0.0, y_m: 0.0 },
            end: Position::Local {
                x_m: length_m,
                y_m: 0.0,
            },
            length_m,
            bearing_rad: 0.0,
            depth_cap_m,
            depart_s: 0.0,
            shallowest: None,
            blocked: None,
            track_trig: track_trig(0.0),
            segments: vec![Segment {
                length_m,
                midpoint: Position::Local {
                    x_m: 0.5 * length_m,
                    y_m: 0.0,
                },
                current,
            }],
        })
    }

    /// Builds a leg in a current field over a sea floor: the current at each
    /// segment's midpoint, the water along the leg (each segment's ends and
    /// midpoint) from `floor` where it covers them, the depth cap lowered to
    /// the shallowest water less `altitude_m`. A leg that meets land is
    /// built `blocked` ("crosses land near LAT, LON"). `Err` names a point
    /// the field does not cover.
    pub fn through(
        index: usize,
        start: Position,
        end: Position,
        depth_cap_m: f64,
        field: &CurrentField,
        floor: Option<&SeaFloor>,
        altitude_m: f64,
    ) -> Result<Self, Position> {
        let mut land: Option<Position> = None;
        let water_at = |p: &Position| {
            let (a0, a1) = p.coords();
            floor.and_then(|f| f.water_at(a0, a1))
        };
        let mut leg = Self::new(index, start, end, depth_cap_m, |p| {
            let (a0, a1) = p.coords();
            match field.probe(a0, a1) {
                Probe::Outside => None,
                Probe::Water(l) => Some(l),
                // Mostly land in the field: water only where the floor says so.
                Probe::Coast(l) if matches!(water_at(p), Some(Water::Depth(_))) => Some(l),
                Probe::Coast(_) | Probe::Land => {
                    land.get_or_insert(*p);
                    Some(LocalCurrent::Uniform(Current::default()))
                }
            }
        })?;
        let n = ((leg.length_m / SEGMENT_LENGTH_M).ceil() as usize).max(1);
        for k in 0..=2 * n {
            let p = interpolate(&start, &end, k as f64 / (2 * n) as f64);
            match water_at(&p) {
                Some(Water::Land) => {
                    land.get_or_insert(p);
                }
                Some(Water::Depth(d)) if leg.shallowest.is_none_or(|(s, _)| d < s) => {
                    leg.shallowest = Some((d, p));
                }
                _ => {}
            }
        }
        if let Some(p) = land {
            leg.blocked = Some(format!("crosses land near {}", describe_position(&p)));
        }
        if let Some((d, _)) = leg.shallowest {
            leg.depth_cap_m = leg.depth_cap_m.min(d - altitude_m);
        }
        Ok(leg)
    }

    /// Whether any segment's current changes in time.
    pub fn depends_on_time(&self) -> bool {
        self.segments.iter().any(|s| s.current.depends_on_time())
    }

    /// The latest moment any segment's current is known at, s since 1970
    /// UTC; `None` for a steady current.
    pub fn last_time_s(&self) -> Option<f64> {
        self.segments
            .iter()
            .filter_map(|s| s.current.time_range_s())
            .map(|(_, b)| b)
            .reduce(f64::max)
    }

    /// The same leg starting at `depart_s` (s since 1970 UTC).
    pub fn departing_at(&self, depart_s: f64) -> Self {
        Self {
            depart_s,
            ..self.clone()
        }
    }

    /// The leg's number as people see it: 1-based, as in the plan table,
    /// plan.json, error messages and `simulate --leg`.
    pub fn number(&self) -> usize {
        self.index + 1
    }

    /// The same leg with its waypoints named.
    pub fn with_tags(mut self, from: WaypointTag, to: WaypointTag) -> Self {
        self.from = from;
        self.to = to;
        self
    }

    /// Along-track and cross-track (positive to starboard of the track)
    /// components of a current, m/s.
    #[inline]
    pub fn split(&self, c: Current) -> (f64, f64) {
        let [b, s, co] = self.track_trig;
        let (s, co) = if b == self.bearing_rad {
            (s, co)
        } else {
            sin_cos_cold(self.bearing_rad)
        };
        (
            c.north_mps * co + c.east_mps * s,
            -c.north_mps * s + c.east_mps * co,
        )
    }
}

/// Why a setting cannot fly a leg.
#[derive(Debug, Clone, PartialEq)]
pub enum LegInfeasibility {
    /// The cycle breaks a model or vehicle limit (the phases' violations).
    Cycle(Box<(Violations, Violations)>),
    /// The cross-track current is at least the horizontal speed.
    CrossCurrent {
        /// Phase that cannot hold the track.
        phase: Phase,
        /// |cross-track current|, m/s.
        cross_mps: f64,
        /// Horizontal speed through the water, m/s.
        horizontal_mps: f64,
    },
    /// The setting is outside the vehicle's (and mission's) operating
    /// envelope: each bound it breaks, named.
    Envelope(Vec<crate::model::EnvelopeViolation>),
    /// The along-track current leaves no forward ground speed.
    HeadCurrent {
        /// Phase that cannot make way.
        phase: Phase,
        /// Ground speed it would have, m/s.
        ground_mps: f64,
    },
}

impl std::fmt::Display for LegInfeasibility {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let ph = |p: &Phase| match p {
            Phase::Descent => "descent",
            Phase::Ascent => "ascent",
        };
        match self {
            LegInfeasibility::Cycle(v) => {
                let (d, a) = (&v.0, &v.1);
                let mut sep = "";
                for (name, vs) in [("descent", d), ("ascent", a)] {
                    for v in vs.as_slice() {
                        write!(f, "{sep}{name}: {v}")?;
                        sep = "; ";
                    }
                }
                if sep.is_empty() {
                    write!(f, "the model gives no energy")?;
                }
                Ok(())
            }
            LegInfeasibility::CrossCurrent {
                phase,
                cross_mps,
                horizontal_mps,
            } => write!(
                f,
                "cross-current {cross_mps:.3} m/s exceeds the {} horizontal speed {horizontal_mps:.3} m/s",
                ph(phase)
            ),
            LegInfeasibility::Envelope(vs) => {
                let mut sep = "outside the operating envelope: ";
                for v in vs {
                    write!(f, "{sep}{v}")?;
                    sep = "; ";
                }
                Ok(())
            }
            LegInfeasibility::HeadCurrent { phase, ground_mps } => write!(
                f,
                "head current leaves the {} a ground speed of {ground_mps:.3} m/s",
                ph(phase)
            ),
        }
    }
}

/// A leg flown at one setting.
#[derive(Debug, Clone, PartialEq)]
pub struct LegFlight {
    /// The setting.
    pub setting: CycleSetting,
    /// The cycle as the model sees it.
    pub cycle: CycleResult,
    /// Energy of one cycle by unit, J.
    pub cycle_energy_j: EnergyBreakdown,
    /// Fractional cycles to cover the leg.
    pub cycles: f64,
    /// Leg energy by unit, J.
    pub energy_j: EnergyBreakdown,
    /// Leg time including surface time, s.
    pub time_s: f64,
    /// Time gliding (no surface time), s.
    pub navigation_time_s: f64,
    /// Mean true heading of each phase (circular mean over cycles), rad.
    pub heading_rad: [f64; 2],
    /// Mean ground speed of each phase, m/s (cycle-weighted).
    pub phase_ground_speed_mps: [f64; 2],
    /// Leg length over gliding time, m/s.
    pub ground_speed_mps: f64,
    /// The margin each phase (descent, ascent) keeps on the vehicle's true
    /// limits; `None` where the model that flew the leg was not consulted
    /// ([`fly_leg_with_cycle`] alone) or a phase has no steady glide.
    pub margins_kept: [Option<MarginsKept>; 2],
}

/// The leg cost: flies `leg` at `setting` with `model`; `Err` says why not.
pub fn fly_leg<M: CycleModel + ?Sized>(
    model: &M,
    leg: &Leg,
    setting: &CycleSetting,
    cond: &CycleConditions,
) -> Result<LegFlight, LegInfeasibility> {
    let cycle = model.evaluate_cycle(setting, cond);
    let ecm = model.ecm();
    let envelope = &ecm.vehicle().envelope;
    let dive = DiveFlight::of_result(&cycle, setting.depth_m, cond.t_add_s);
    if cycle.feasible()
        && let Some(d) = &dive
    {
        let broken = envelope.check(d);
        if !broken.is_empty() {
            return Err(LegInfeasibility::Envelope(broken));
        }
    }
    let mut f = fly_leg_with_cycle(leg, setting, cond, cycle)?;
    f.margins_kept = [
        ecm.margins_kept(&f.cycle.descent, setting.depth_m),
        ecm.margins_kept(&f.cycle.ascent, setting.depth_m),
    ];
    if !envelope.is_empty()
        && let Some(d) = &dive
    {
        for (k, m) in f.margins_kept.iter_mut().enumerate() {
            if let Some(m) = m {
                m.envelope = Some(envelope.kept(d, k));
            }
        }
    }
    Ok(f)
}

/// As [`fly_leg`], with the cycle already evaluated.
pub fn fly_leg_with_cycle(
    leg: &Leg,
    setting: &CycleSetting,
    cond: &CycleConditions,
    cycle: CycleResult,
) -> Result<LegFlight, LegInfeasibility> {
    if !cycle.feasible() {
        return Err(LegInfeasibility::Cycle(Box::new((
            cycle.descent.violations,
            cycle.ascent.violations,
        ))));
    }
    let (Some(e), Some(t1), Some(t2)) = (cycle.energy, cycle.times.descent, cycle.times.ascent)
    else {
        return Err(LegInfeasibility::Cycle(Box::default()));
    };
    let u = [
        cycle.descent.horizontal_speed_mps,
        cycle.ascent.horizontal_speed_mps,
    ];
    let t = [t1, t2];
    let z = setting.depth_m;
    let mut cycles = 0.0;
    let mut sin_sum = [0.0; 2];
    let mut cos_sum = [0.0; 2];
    let mut s_sum = [0.0; 2];
    let per_cycle_s = t1 + t2 + cond.t_add_s;
    for seg in &leg.segments {
        // The moment the glider enters the segment.
        let now = leg.depart_s + cycles * per_cycle_s;
        let (ca, cc) = leg.split(seg.current.dac_at(z, now));
        let s = ground_speeds(u, ca, cc)?;
        let d = s[0] * t[0] + s[1] * t[1];
        // sin(psi - psi_track) = -c_c / U keeps the ground track on the leg.
        let crab = [(-cc / u[0]).asin(), (-cc / u[1]).asin()];
        let n = seg.length_m / d;
        cycles += n;
        for k in 0..2 {
            let h = leg.bearing_rad + crab[k];
            sin_sum[k] += n * h.sin();
            cos_sum[k] += n * h.cos();
            s_sum[k] += n * s[k];
        }
    }
    let tau = std::f64::consts::TAU;
    let nav = cycles * (t1 + t2);
    Ok(LegFlight {
        setting: *setting,
        cycle_energy_j: e,
        energy_j: e.scaled(cycles),
        cycles,
        time_s: cycles * (t1 + t2 + cond.t_add_s),
        navigation_time_s: nav,
        heading_rad: [
            sin_sum[0].atan2(cos_sum[0]).rem_euclid(tau),
            sin_sum[1].atan2(cos_sum[1]).rem_euclid(tau),
        ],
        phase_ground_speed_mps: [s_sum[0] / cycles, s_sum[1] / cycles],
        ground_speed_mps: leg.length_m / nav,
        margins_kept: [None, None],
        cycle,
    })
}

/// Ground speed of each phase (descent, ascent) in one segment, crabbing
/// to hold the track: s = sqrt(U^2 - c_c^2) + c_a; `Err` where |c_c| >= U
/// or s <= 0.
#[inline]
fn ground_speeds(u: [f64; 2], ca: f64, cc: f64) -> Result<[f64; 2], LegInfeasibility> {
    let mut s = [0.0; 2];
    for (k, phase) in [Phase::Descent, Phase::Ascent].into_iter().enumerate() {
        if cc.abs() >= u[k] {
            return Err(LegInfeasibility::CrossCurrent {
                phase,
                cross_mps: cc.abs(),
                horizontal_mps: u[k],
            });
        }
        s[k] = (u[k] * u[k] - cc * cc).sqrt() + ca;
        if !(s[k] > 0.0) {
            return Err(LegInfeasibility::HeadCurrent {
                phase,
                ground_mps: s[k],
            });
        }
    }
    Ok(s)
}

/// The fractional cycles a feasible cycle needs to cover the leg: the leg
/// cost without the headings and speeds a plan reports, for the search's
/// inner loop. `horizontal_speed_mps` is the descent's and the ascent's
/// speed through the water in the horizontal, m/s, with their times;
/// `t_add_s` is the surface time per cycle (it moves the clock along the
/// leg).
#[inline]
pub fn leg_cycles(
    leg: &Leg,
    horizontal_speed_mps: [f64; 2],
    depth_m: f64,
    t_descent_s: f64,
    t_ascent_s: f64,
    t_add_s: f64,
) -> Result<f64, LegInfeasibility> {
    let u = horizontal_speed_mps;
    let per_cycle_s = t_descent_s + t_ascent_s + t_add_s;
    let mut cycles = 0.0;
    for seg in &leg.segments {
        let now = leg.depart_s + cycles * per_cycle_s;
        let (ca, cc) = leg.split(seg.current.dac_at(depth_m, now));
        let s = ground_speeds(u, ca, cc)?;
        cycles += seg.length_m / (s[0] * t_descent_s + s[1] * t_ascent_s);
    }
    Ok(cycles)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::current::FieldSeries;
    use crate::model::{Ecm, Vehicle};

    fn uniform(north_mps: f64) -> CurrentField {
        CurrentField::Uniform(Current {
            north_mps,
            east_mps: 0.0,
        })
    }

    fn leg_in(field: &CurrentField) -> Leg {
        let a = Position::Local { x_m: 0.0, y_m: 0.0 };
        let b = Position::Local {
            x_m: 20_000.0,
            y_m: 0.0,
        };
        Leg::through(0, a, b, 500.0, field, None, 20.0).unwrap()
    }

    #[test]
    fn each_segment_takes_the_current_of_its_moment() {
        let ecm = Ecm::new(&Vehicle::petrel_ii()).unwrap();
        let cond = CycleConditions {
            current_down_mps: 0.0,
            t_add_s: 600.0,
            t_com_s: 300.0,
        };
        let s = CycleSetting::symmetric(0.4, 25.0, 300.0);
        let fly = |f: &CurrentField, t: f64| {
            fly_leg(&ecm, &leg_in(f).departing_at(t), &s, &cond)
                .unwrap()
                .time_s
        };
        // A following current that switches on at t = 1e6 s (over a second).
        let series = CurrentField::Series(
            FieldSeries::new(vec![1e6, 1e6 + 1.0], vec![uniform(0.0), uniform(0.2)], "s").unwrap(),
        );
        let still = fly(&uniform(0.0), 0.0);
        let pushed = fly(&uniform(0.2), 0.0);
        assert!(pushed < 0.8 * still);
        // Departing long before or after the switch: the steady answers.
        // (A steady field merges its 20 segments into one: same up to rounding.)
        assert!((fly(&series, 0.0) - still).abs() < 1e-9 * still);
        assert!((fly(&series, 2e6) - pushed).abs() < 1e-9 * pushed);
        // Departing halfway through the still leg: the first half is flown
        // still (to the segment the switch falls in), the rest pushed.
        let mid = fly(&series, 1e6 - 0.5 * still);
        assert!(mid > pushed && mid < still, "{pushed} < {mid} < {still}");
        let first_half = 0.5 * still;
        let rest = 0.5 * pushed;
        assert!((mid - (first_half + rest)).abs() < 0.05 * still);
    }
}
