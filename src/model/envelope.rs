//! The operating envelope: the settings a pilot lets the glider fly, as
//! opposed to the physical limits of [`super::vehicle::Limits`]. A glider
//! that surfaces once a day, steers badly at low pitch or creeps at
//! 0.1 m/s is within its physics but outside what a pilot sends; the
//! envelope says so in numbers (a Seaglider's `$SPEED_LIMITS`,
//! `$GLIDE_SLOPE`, `$T_DIVE`, `$T_MISSION`, `$D_TGT`, `$D_ABORT`).
//! Every field is optional: absent means "no such bound". A mission's
//! envelope tightens the vehicle's ([`Envelope::tightened_by`]).
//! docs/envelope.md lists the defaults of the built-in vehicles and where
//! each comes from.

use serde::{Deserialize, Serialize};

use super::ModelError;

/// The settings a pilot lets the glider fly. Angles are magnitudes (the
/// same bound for the descent and the ascent), degrees in the file.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Envelope {
    /// Speed through the water V_r, m/s, [min, max] (a Seaglider's
    /// `$SPEED_LIMITS` bound the horizontal speed; see
    /// `horizontal_speed_mps`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(inner(range(min = 0.01, max = 3.0)))]
    pub speed_mps: Option<[f64; 2]>,
    /// Horizontal speed through the water V_r cos(gamma), m/s, [min, max]
    /// (a Seaglider's `$SPEED_LIMITS`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(inner(range(min = 0.01, max = 3.0)))]
    pub horizontal_speed_mps: Option<[f64; 2]>,
    /// Glide angle |gamma|, degrees, [min, max] (a Seaglider's
    /// `$GLIDE_SLOPE` is the max).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(inner(range(min = 1.0, max = 80.0)))]
    pub gamma_deg: Option<[f64; 2]>,
    /// Pitch |theta| = |gamma + alpha|, degrees, [min, max]: below the min
    /// the glider steers badly, above the max it is near vertical.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(inner(range(min = 1.0, max = 85.0)))]
    pub pitch_deg: Option<[f64; 2]>,
    /// Slowest vertical speed toward each phase's end, m/s: the control
    /// authority a pilot keeps for steering and depth keeping.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(range(min = 0.005, max = 1.0))]
    pub min_vertical_speed_mps: Option<f64>,
    /// Longest dive, descent plus ascent, s (a Seaglider's `$T_DIVE`, in
    /// minutes there).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(range(min = 60.0, max = 864_000.0))]
    pub max_dive_time_s: Option<f64>,
    /// Longest time between surfacings, s: the dive plus the surface time
    /// t_add (a Seaglider's `$T_MISSION`, the dive's hard time-out).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(range(min = 60.0, max = 864_000.0))]
    pub max_surfacing_interval_s: Option<f64>,
    /// Deepest dive, m (a Seaglider's `$D_TGT` cap).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(range(min = 1.0, max = 11_000.0))]
    pub max_dive_depth_m: Option<f64>,
    /// Depth at which the glider aborts the dive, m (a Seaglider's
    /// `$D_ABORT`): a planned dive stays shallower.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(range(min = 1.0, max = 11_000.0))]
    pub abort_depth_m: Option<f64>,
}

/// One bound of the envelope.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EnvelopeLimit {
    /// Speed through the water below the envelope's min, m/s.
    SpeedMin,
    /// Speed through the water above the envelope's max, m/s.
    SpeedMax,
    /// Horizontal speed below the min, m/s.
    HorizontalSpeedMin,
    /// Horizontal speed above the max, m/s.
    HorizontalSpeedMax,
    /// |gamma| below the min, degrees.
    GlideAngleMin,
    /// |gamma| above the max, degrees.
    GlideAngleMax,
    /// |pitch| below the min, degrees.
    PitchMin,
    /// |pitch| above the max, degrees.
    PitchMax,
    /// Vertical speed below the min, m/s.
    VerticalSpeedMin,
    /// Dive longer than the longest dive, s.
    DiveTime,
    /// Dive and surface time longer than the longest interval, s.
    SurfacingInterval,
    /// Dive deeper than the deepest dive, m.
    DiveDepth,
    /// Dive at or past the abort depth, m.
    AbortDepth,
}

impl EnvelopeLimit {
    /// Stable name used in JSON, tables and messages (`envelope.` and the
    /// field it comes from).
    pub fn name(self) -> &'static str {
        match self {
            EnvelopeLimit::SpeedMin => "envelope.speed_mps min",
            EnvelopeLimit::SpeedMax => "envelope.speed_mps max",
            EnvelopeLimit::HorizontalSpeedMin => "envelope.horizontal_speed_mps min",
            EnvelopeLimit::HorizontalSpeedMax => "envelope.horizontal_speed_mps max",
            EnvelopeLimit::GlideAngleMin => "envelope.gamma_deg min",
            EnvelopeLimit::GlideAngleMax => "envelope.gamma_deg max",
            EnvelopeLimit::PitchMin => "envelope.pitch_deg min",
            EnvelopeLimit::PitchMax => "envelope.pitch_deg max",
            EnvelopeLimit::VerticalSpeedMin => "envelope.min_vertical_speed_mps",
            EnvelopeLimit::DiveTime => "envelope.max_dive_time_s",
            EnvelopeLimit::SurfacingInterval => "envelope.max_surfacing_interval_s",
            EnvelopeLimit::DiveDepth => "envelope.max_dive_depth_m",
            EnvelopeLimit::AbortDepth => "envelope.abort_depth_m",
        }
    }

    /// Unit of the value and bound.
    pub fn unit(self) -> &'static str {
        use EnvelopeLimit::*;
        match self {
            SpeedMin | SpeedMax | HorizontalSpeedMin | HorizontalSpeedMax | VerticalSpeedMin => {
                "m/s"
            }
            GlideAngleMin | GlideAngleMax | PitchMin | PitchMax => "deg",
            DiveTime | SurfacingInterval => "s",
            DiveDepth | AbortDepth => "m",
        }
    }

    /// The scale of one unit of excess a search's penalty divides by (a
    /// cm/s, a tenth of a degree, a minute, a metre).
    pub fn scale(self) -> f64 {
        match self.unit() {
            "m/s" => 0.01,
            "deg" => 0.1,
            "s" => 60.0,
            _ => 1.0,
        }
    }
}

/// One broken bound: which, in which phase (`None`: the cycle's), the
/// value reached and the bound.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EnvelopeViolation {
    /// The bound.
    pub limit: EnvelopeLimit,
    /// "descent", "ascent", or `None` for the whole dive.
    pub phase: Option<&'static str>,
    /// Value reached, in the limit's unit.
    pub value: f64,
    /// The bound, in the limit's unit.
    pub bound: f64,
}

impl std::fmt::Display for EnvelopeViolation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let u = self.limit.unit();
        let what = match self.limit {
            EnvelopeLimit::SpeedMin | EnvelopeLimit::SpeedMax => "speed",
            EnvelopeLimit::HorizontalSpeedMin | EnvelopeLimit::HorizontalSpeedMax => {
                "horizontal speed"
            }
            EnvelopeLimit::GlideAngleMin | EnvelopeLimit::GlideAngleMax => "|gamma|",
            EnvelopeLimit::PitchMin | EnvelopeLimit::PitchMax => "|pitch|",
            EnvelopeLimit::VerticalSpeedMin => "vertical speed",
            EnvelopeLimit::DiveTime => "dive time",
            EnvelopeLimit::SurfacingInterval => "time between surfacings",
            EnvelopeLimit::DiveDepth | EnvelopeLimit::AbortDepth => "dive depth",
        };
        let side = match self.limit {
            EnvelopeLimit::SpeedMin
            | EnvelopeLimit::HorizontalSpeedMin
            | EnvelopeLimit::GlideAngleMin
            | EnvelopeLimit::PitchMin
            | EnvelopeLimit::VerticalSpeedMin => "below",
            EnvelopeLimit::AbortDepth => "at or past",
            _ => "above",
        };
        let phase = self.phase.map(|p| format!("{p} ")).unwrap_or_default();
        write!(
            f,
            "{phase}{what} {:.4} {u} is {side} {} {:.4} {u}",
            self.value,
            self.limit.name(),
            self.bound
        )
    }
}

/// What the envelope checks of one phase.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhaseFlight {
    /// Speed through the water, m/s.
    pub speed_mps: f64,
    /// |gamma|, rad.
    pub gamma_abs_rad: f64,
    /// |pitch|, rad, when the phase has a steady glide.
    pub pitch_abs_rad: Option<f64>,
    /// Horizontal speed through the water, m/s.
    pub horizontal_speed_mps: f64,
    /// Vertical speed toward the phase's end, m/s.
    pub vertical_speed_mps: f64,
}

/// What the envelope checks of one dive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiveFlight {
    /// Descent and ascent.
    pub phases: [PhaseFlight; 2],
    /// Descent plus ascent, s.
    pub dive_time_s: f64,
    /// Surface time per cycle t_add, s.
    pub surface_time_s: f64,
    /// Dive depth, m.
    pub depth_m: f64,
}

/// How far one phase stays inside the envelope (each `None` where the
/// envelope sets no such bound): the distance to the nearer bound.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct EnvelopeKept {
    /// Speed through the water, m/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub speed_mps: Option<f64>,
    /// Horizontal speed, m/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub horizontal_speed_mps: Option<f64>,
    /// |gamma|, degrees.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gamma_deg: Option<f64>,
    /// |pitch|, degrees.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pitch_deg: Option<f64>,
    /// Vertical speed above the min, m/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub vertical_speed_mps: Option<f64>,
    /// Longest dive less this dive, s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dive_time_s: Option<f64>,
    /// Longest interval less this dive and its surface time, s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub surfacing_interval_s: Option<f64>,
    /// Deepest dive (or the abort depth, whichever is nearer) less this
    /// dive's depth, m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub depth_m: Option<f64>,
}

impl EnvelopeKept {
    /// True when no bound is broken (to a part in 1e9 of its scale).
    pub fn keeps(&self) -> bool {
        [
            self.speed_mps,
            self.horizontal_speed_mps,
            self.gamma_deg,
            self.pitch_deg,
            self.vertical_speed_mps,
            self.dive_time_s,
            self.surfacing_interval_s,
            self.depth_m,
        ]
        .iter()
        .flatten()
        .all(|k| *k >= -1e-9)
    }
}

/// `Some(min(x - lo, hi - x))` for a range.
fn inside(r: Option<[f64; 2]>, x: f64) -> Option<f64> {
    r.map(|[lo, hi]| (x - lo).min(hi - x))
}

impl Envelope {
    /// True when no bound is set.
    pub fn is_empty(&self) -> bool {
        *self == Envelope::default()
    }

    /// The tighter of this and `other` bound by bound: the larger min, the
    /// smaller max (a mission's envelope tightens its vehicle's). Bounds
    /// that cross are left crossed for [`Envelope::validate`] to name.
    pub fn tightened_by(&self, other: &Envelope) -> Envelope {
        fn range(a: Option<[f64; 2]>, b: Option<[f64; 2]>) -> Option<[f64; 2]> {
            match (a, b) {
                (Some(a), Some(b)) => Some([a[0].max(b[0]), a[1].min(b[1])]),
                (a, b) => a.or(b),
            }
        }
        fn lo(a: Option<f64>, b: Option<f64>) -> Option<f64> {
            match (a, b) {
                (Some(a), Some(b)) => Some(a.max(b)),
                (a, b) => a.or(b),
            }
        }
        fn hi(a: Option<f64>, b: Option<f64>) -> Option<f64> {
            match (a, b) {
                (Some(a), Some(b)) => Some(a.min(b)),
                (a, b) => a.or(b),
            }
        }
        Envelope {
            speed_mps: range(self.speed_mps, other.speed_mps),
            horizontal_speed_mps: range(self.horizontal_speed_mps, other.horizontal_speed_mps),
            gamma_deg: range(self.gamma_deg, other.gamma_deg),
            pitch_deg: range(self.pitch_deg, other.pitch_deg),
            min_vertical_speed_mps: lo(self.min_vertical_speed_mps, other.min_vertical_speed_mps),
            max_dive_time_s: hi(self.max_dive_time_s, other.max_dive_time_s),
            max_surfacing_interval_s: hi(
                self.max_surfacing_interval_s,
                other.max_surfacing_interval_s,
            ),
            max_dive_depth_m: hi(self.max_dive_depth_m, other.max_dive_depth_m),
            abort_depth_m: hi(self.abort_depth_m, other.abort_depth_m),
        }
    }

    /// Checks what a range cannot: finite, each min at most its max, the
    /// deepest dive shallower than the abort depth. Paths are relative to
    /// the envelope.
    pub fn validate(&self) -> Result<(), ModelError> {
        let bad = |path: &str, message: String| {
            Err(ModelError::InvalidParameter {
                path: path.into(),
                message,
            })
        };
        for (k, r) in [
            ("speed_mps", self.speed_mps),
            ("horizontal_speed_mps", self.horizontal_speed_mps),
            ("gamma_deg", self.gamma_deg),
            ("pitch_deg", self.pitch_deg),
        ] {
            if let Some([a, b]) = r {
                if !(a.is_finite() && b.is_finite() && a > 0.0) {
                    return bad(
                        k,
                        format!("must be positive finite numbers, got [{a}, {b}]"),
                    );
                }
                if a > b {
                    return bad(k, format!("min {a} is above max {b}"));
                }
            }
        }
        for (k, v) in [
            ("min_vertical_speed_mps", self.min_vertical_speed_mps),
            ("max_dive_time_s", self.max_dive_time_s),
            ("max_surfacing_interval_s", self.max_surfacing_interval_s),
            ("max_dive_depth_m", self.max_dive_depth_m),
            ("abort_depth_m", self.abort_depth_m),
        ] {
            if let Some(x) = v
                && !(x.is_finite() && x > 0.0)
            {
                return bad(k, format!("must be a positive number, got {x}"));
            }
        }
        if let (Some(d), Some(a)) = (self.max_dive_depth_m, self.abort_depth_m)
            && d >= a
        {
            return bad(
                "max_dive_depth_m",
                format!("{d} m must be shallower than abort_depth_m ({a} m)"),
            );
        }
        if let (Some(t), Some(m)) = (self.max_dive_time_s, self.max_surfacing_interval_s)
            && t > m
        {
            return bad(
                "max_dive_time_s",
                format!("{t} s is longer than max_surfacing_interval_s ({m} s)"),
            );
        }
        Ok(())
    }

    /// The deepest dive the envelope allows, m: the deepest dive, and
    /// shallower than the abort depth (infinite without either).
    pub fn depth_cap_m(&self) -> f64 {
        let abort = self
            .abort_depth_m
            .map_or(f64::INFINITY, |a| a * (1.0 - 1e-9));
        self.max_dive_depth_m.unwrap_or(f64::INFINITY).min(abort)
    }

    /// Every bound `dive` breaks, in field order.
    pub fn check(&self, dive: &DiveFlight) -> Vec<EnvelopeViolation> {
        let mut out = Vec::new();
        self.each_violation(dive, &mut |v| out.push(v));
        out
    }

    /// Calls `sink` with every bound `dive` breaks (no allocation: a
    /// search's cost function sums them).
    pub fn each_violation(&self, dive: &DiveFlight, sink: &mut dyn FnMut(EnvelopeViolation)) {
        use EnvelopeLimit::*;
        let mut push = |limit, phase, value: f64, bound: f64| {
            sink(EnvelopeViolation {
                limit,
                phase,
                value,
                bound,
            })
        };
        let tol = 1e-9;
        for (p, name) in dive.phases.iter().zip(["descent", "ascent"]) {
            let ph = Some(name);
            let mut range = |r: Option<[f64; 2]>, x: f64, lo, hi| {
                if let Some([a, b]) = r {
                    if x < a * (1.0 - tol) {
                        push(lo, ph, x, a);
                    } else if x > b * (1.0 + tol) {
                        push(hi, ph, x, b);
                    }
                }
            };
            range(self.speed_mps, p.speed_mps, SpeedMin, SpeedMax);
            range(
                self.horizontal_speed_mps,
                p.horizontal_speed_mps,
                HorizontalSpeedMin,
                HorizontalSpeedMax,
            );
            range(
                self.gamma_deg,
                p.gamma_abs_rad.to_degrees(),
                GlideAngleMin,
                GlideAngleMax,
            );
            if let Some(t) = p.pitch_abs_rad {
                range(self.pitch_deg, t.to_degrees(), PitchMin, PitchMax);
            }
            if let Some(w) = self.min_vertical_speed_mps
                && p.vertical_speed_mps < w * (1.0 - tol)
            {
                push(VerticalSpeedMin, ph, p.vertical_speed_mps, w);
            }
        }
        if let Some(t) = self.max_dive_time_s
            && dive.dive_time_s > t * (1.0 + tol)
        {
            push(DiveTime, None, dive.dive_time_s, t);
        }
        let interval = dive.dive_time_s + dive.surface_time_s;
        if let Some(t) = self.max_surfacing_interval_s
            && interval > t * (1.0 + tol)
        {
            push(SurfacingInterval, None, interval, t);
        }
        if let Some(d) = self.max_dive_depth_m
            && dive.depth_m > d * (1.0 + tol)
        {
            push(DiveDepth, None, dive.depth_m, d);
        }
        if let Some(a) = self.abort_depth_m
            && dive.depth_m >= a
        {
            push(AbortDepth, None, dive.depth_m, a);
        }
    }

    /// How far phase `k` (0 descent, 1 ascent) of `dive` stays inside.
    pub fn kept(&self, dive: &DiveFlight, k: usize) -> EnvelopeKept {
        let p = &dive.phases[k];
        let depth = match (self.max_dive_depth_m, self.abort_depth_m) {
            (None, None) => None,
            _ => Some(self.depth_cap_m() - dive.depth_m),
        };
        EnvelopeKept {
            speed_mps: inside(self.speed_mps, p.speed_mps),
            horizontal_speed_mps: inside(self.horizontal_speed_mps, p.horizontal_speed_mps),
            gamma_deg: inside(self.gamma_deg, p.gamma_abs_rad.to_degrees()),
            pitch_deg: p
                .pitch_abs_rad
                .and_then(|t| inside(self.pitch_deg, t.to_degrees())),
            vertical_speed_mps: self
                .min_vertical_speed_mps
                .map(|w| p.vertical_speed_mps - w),
            dive_time_s: self.max_dive_time_s.map(|t| t - dive.dive_time_s),
            surfacing_interval_s: self
                .max_surfacing_interval_s
                .map(|t| t - dive.dive_time_s - dive.surface_time_s),
            depth_m: depth,
        }
    }

    /// Which bounds `dive` sits on, within `rel` of each bound's value
    /// (0.5 % is what a table calls "at the bound"), by name.
    pub fn binding(&self, dive: &DiveFlight, rel: f64) -> Vec<&'static str> {
        let mut out = Vec::new();
        for k in 0..2 {
            let p = &dive.phases[k];
            let mut on = |r: Option<[f64; 2]>, x: f64, lo: &'static str, hi: &'static str| {
                if let Some([a, b]) = r {
                    if (x - a).abs() <= rel * a {
                        out.push(lo);
                    } else if (x - b).abs() <= rel * b {
                        out.push(hi);
                    }
                }
            };
            on(self.speed_mps, p.speed_mps, "speed min", "speed max");
            on(
                self.horizontal_speed_mps,
                p.horizontal_speed_mps,
                "horizontal speed min",
                "horizontal speed max",
            );
            on(
                self.gamma_deg,
                p.gamma_abs_rad.to_degrees(),
                "glide angle min",
                "glide angle max",
            );
            if let Some(t) = p.pitch_abs_rad {
                on(self.pitch_deg, t.to_degrees(), "pitch min", "pitch max");
            }
            if let Some(w) = self.min_vertical_speed_mps
                && (p.vertical_speed_mps - w).abs() <= rel * w
            {
                out.push("vertical speed min");
            }
        }
        if let Some(t) = self.max_dive_time_s
            && (dive.dive_time_s - t).abs() <= rel * t
        {
            out.push("dive time");
        }
        if let Some(t) = self.max_surfacing_interval_s
            && (dive.dive_time_s + dive.surface_time_s - t).abs() <= rel * t
        {
            out.push("surfacing interval");
        }
        let cap = self.depth_cap_m();
        if cap.is_finite() && (dive.depth_m - cap).abs() <= rel * cap {
            out.push("dive depth");
        }
        out.sort_unstable();
        out.dedup();
        out
    }
}

impl DiveFlight {
    /// The envelope's quantities of an evaluated cycle; `None` when a phase
    /// never ends (no times).
    pub fn of_result(r: &super::CycleResult, depth_m: f64, surface_time_s: f64) -> Option<Self> {
        let phase = |p: &super::PhaseGlide| PhaseFlight {
            speed_mps: p.speed_mps,
            gamma_abs_rad: p.gamma_rad.abs(),
            pitch_abs_rad: p.steady.map(|s| s.pitch_rad.abs()),
            horizontal_speed_mps: p.horizontal_speed_mps,
            vertical_speed_mps: p.vertical_speed_mps,
        };
        Some(Self {
            phases: [phase(&r.descent), phase(&r.ascent)],
            dive_time_s: r.times.descent? + r.times.ascent?,
            surface_time_s,
            depth_m,
        })
    }

    /// The same from a cost function's [`super::CycleCost`] and its
    /// setting: pitch from the steady attack angle at each |gamma| (the
    /// ECM's alpha depends on gamma alone), vertical speed as depth over
    /// the phase's time (the mean for a depth-resolved model).
    pub fn of_cost(
        glide: &super::GlideModel,
        c: &super::CycleCost,
        s: &super::CycleSetting,
        surface_time_s: f64,
    ) -> Self {
        let z = s.depth_m;
        let phase = |p: &super::PhaseSetting, sign: f64, u: f64, t: f64| PhaseFlight {
            speed_mps: p.speed_mps,
            gamma_abs_rad: p.gamma_rad.abs(),
            pitch_abs_rad: glide
                .attack_angle_rad(sign * p.gamma_rad)
                .map(|a| (sign * p.gamma_rad + a).abs()),
            horizontal_speed_mps: u,
            vertical_speed_mps: z / t,
        };
        Self {
            phases: [
                phase(&s.descent, -1.0, c.horizontal_speed_mps[0], c.descent_s),
                phase(&s.ascent, 1.0, c.horizontal_speed_mps[1], c.ascent_s),
            ],
            dive_time_s: c.descent_s + c.ascent_s,
            surface_time_s,
            depth_m: z,
        }
    }
}

impl Envelope {
    /// Whether one phase keeps the envelope's per-phase bounds (speeds,
    /// angles, vertical speed); the dive's own (times, depth) aside.
    pub fn phase_ok(&self, p: &PhaseFlight) -> bool {
        let tol = 1e-9;
        let within = |r: Option<[f64; 2]>, x: f64| {
            r.is_none_or(|[a, b]| x >= a * (1.0 - tol) && x <= b * (1.0 + tol))
        };
        within(self.speed_mps, p.speed_mps)
            && within(self.horizontal_speed_mps, p.horizontal_speed_mps)
            && within(self.gamma_deg, p.gamma_abs_rad.to_degrees())
            && p.pitch_abs_rad
                .is_none_or(|t| within(self.pitch_deg, t.to_degrees()))
            && (self.pitch_deg.is_none() || p.pitch_abs_rad.is_some())
            && self
                .min_vertical_speed_mps
                .is_none_or(|w| p.vertical_speed_mps >= w * (1.0 - tol))
    }

    /// Whether a dive of `dive_time_s` plus `surface_time_s` keeps the
    /// envelope's times.
    pub fn times_ok(&self, dive_time_s: f64, surface_time_s: f64) -> bool {
        let tol = 1e-9;
        self.max_dive_time_s
            .is_none_or(|t| dive_time_s <= t * (1.0 + tol))
            && self
                .max_surfacing_interval_s
                .is_none_or(|t| dive_time_s + surface_time_s <= t * (1.0 + tol))
    }
}
