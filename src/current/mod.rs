//! Ocean current fields and the depth-averaged current (DAC) a dive feels.
//!
//! A dive to depth z feels the average of the profile over 0..z: profiles
//! are linear between their depths and constant past the last one (and
//! above the first), so the average is an exact integral of a piecewise
//! linear function. Horizontal positions are in the field's own frame:
//! (lat, lon) in degrees or local (x_m north, y_m east).
//!
//! Time belongs to the field: a [`FieldSeries`] holds the field at moments
//! `times_s` (seconds since 1970-01-01T00:00:00 UTC, no leap seconds) and is
//! linear in time between them, holding the first and last step outside.
//! Fields without a time axis answer the same at every moment. The sea
//! floor ([`SeaFloor`]) says how deep the water is and where the land is;
//! an [`Ocean`] holds a mission's field and floor as one value; an
//! [`Ensemble`] holds several oceans (forecast members) with weights.

pub mod agreement;
pub mod correct;
pub mod ensemble;
mod floor;
mod ocean;
mod series;

pub use ensemble::{Ensemble, EnsembleError, Member};
pub use floor::{SeaFloor, Water};
pub use ocean::Ocean;
pub use series::FieldSeries;

/// Errors building a current field.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CurrentError {
    /// A value or shape is wrong; `path` is the JSON path of the field.
    #[error("{path}: {message}")]
    Invalid {
        /// JSON path of the field.
        path: String,
        /// What is wrong.
        message: String,
    },
}

fn invalid(path: impl Into<String>, message: impl Into<String>) -> CurrentError {
    CurrentError::Invalid {
        path: path.into(),
        message: message.into(),
    }
}

/// A horizontal current, north and east components, m/s.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Current {
    /// North component, m/s.
    pub north_mps: f64,
    /// East component, m/s.
    pub east_mps: f64,
}

/// A current against depth at one place: values at knots, linear between,
/// constant outside; with the running integral at each knot so the depth
/// average costs a binary search.
#[derive(Debug, Clone, PartialEq)]
pub struct DepthProfile {
    depth_m: Vec<f64>,
    north_mps: Vec<f64>,
    east_mps: Vec<f64>,
    /// Integral of the profile from 0 to depth_m[k], (m/s) m.
    cum_north: Vec<f64>,
    cum_east: Vec<f64>,
}

impl DepthProfile {
    /// Builds a profile; depths strictly increasing and >= 0, all values finite.
    /// `path` prefixes field names in errors.
    pub fn new(
        depth_m: Vec<f64>,
        north_mps: Vec<f64>,
        east_mps: Vec<f64>,
        path: &str,
    ) -> Result<Self, CurrentError> {
        if depth_m.is_empty() {
            return Err(invalid(
                format!("{path}.depth_m"),
                "needs at least one depth",
            ));
        }
        for (name, v) in [("north_mps", &north_mps), ("east_mps", &east_mps)] {
            if v.len() != depth_m.len() {
                return Err(invalid(
                    format!("{path}.{name}"),
                    format!("has {} values but depth_m has {}", v.len(), depth_m.len()),
                ));
            }
            if let Some(i) = v.iter().position(|x| !x.is_finite()) {
                return Err(invalid(
                    format!("{path}.{name}[{i}]"),
                    "must be a finite number",
                ));
            }
        }
        if let Some(i) = depth_m.iter().position(|d| !(d.is_finite() && *d >= 0.0)) {
            return Err(invalid(
                format!("{path}.depth_m[{i}]"),
                format!("must be a finite depth >= 0, got {}", depth_m[i]),
            ));
        }
        if let Some(i) = depth_m.windows(2).position(|w| w[1] <= w[0]) {
            return Err(invalid(
                format!("{path}.depth_m[{}]", i + 1),
                "depths must increase strictly",
            ));
        }
        let cum = |v: &[f64]| {
            let mut c = Vec::with_capacity(v.len());
            cumulative_into(&depth_m, v, &mut c);
            c
        };
        Ok(Self {
            cum_north: cum(&north_mps),
            cum_east: cum(&east_mps),
            depth_m,
            north_mps,
            east_mps,
        })
    }

    /// The current at depth z (not averaged), m/s.
    pub fn at(&self, depth_m: f64) -> Current {
        profile_at(&self.depth_m, &self.north_mps, &self.east_mps, depth_m)
    }

    /// The depth average over 0..z, (1/z) times the integral, m/s; the
    /// surface value at z = 0.
    pub fn depth_average(&self, depth_m: f64) -> Current {
        ProfileView {
            depth_m: &self.depth_m,
            north_mps: &self.north_mps,
            east_mps: &self.east_mps,
            cum_north: &self.cum_north,
            cum_east: &self.cum_east,
        }
        .depth_average(depth_m)
    }

    /// The knots' depths, m.
    pub fn depths_m(&self) -> &[f64] {
        &self.depth_m
    }
}

/// The running integral of a profile `v` over knots `depth_m` (constant
/// `v[0]` from the surface down to the first knot), into `out`.
fn cumulative_into(depth_m: &[f64], v: &[f64], out: &mut Vec<f64>) {
    out.clear();
    let mut acc = v[0] * depth_m[0];
    out.push(acc);
    for k in 1..v.len() {
        acc += 0.5 * (v[k] + v[k - 1]) * (depth_m[k] - depth_m[k - 1]);
        out.push(acc);
    }
}

/// A profile's current at `depth_m` (not averaged), m/s: linear between
/// knots `d`, constant outside.
fn profile_at(d: &[f64], north: &[f64], east: &[f64], depth_m: f64) -> Current {
    let k = d.partition_point(|&x| x < depth_m);
    let lerp = |v: &[f64]| {
        if k == 0 {
            v[0]
        } else if k == d.len() {
            v[d.len() - 1]
        } else {
            let w = (depth_m - d[k - 1]) / (d[k] - d[k - 1]);
            v[k - 1] + w * (v[k] - v[k - 1])
        }
    };
    Current {
        north_mps: lerp(north),
        east_mps: lerp(east),
    }
}

/// A profile's knots, values and running integrals, borrowed: what the
/// depth average reads, whether the profile is a [`DepthProfile`] or a
/// grid blend held in reused buffers (the node currents' sampling).
struct ProfileView<'a> {
    depth_m: &'a [f64],
    north_mps: &'a [f64],
    east_mps: &'a [f64],
    cum_north: &'a [f64],
    cum_east: &'a [f64],
}

impl ProfileView<'_> {
    /// `LocalCurrent::dac` of the one-part blend (weight 1) of the viewed
    /// profile at each of `depths_m`, as f32 into `out`: the arithmetic of
    /// [`Self::depth_average`] (bit for bit), its knot found by a sweep
    /// while the depths increase and the interpolation weight taken once
    /// for both components.
    fn depth_averages_into(&self, depths_m: &[f64], out: &mut [[f32; 2]]) {
        let d = self.depth_m;
        let (n, e, cn, ce) = (self.north_mps, self.east_mps, self.cum_north, self.cum_east);
        let mut k = 0usize;
        let mut last = f64::NEG_INFINITY;
        for (o, &z) in out.iter_mut().zip(depths_m) {
            let avg = if !(z > 0.0) {
                profile_at(d, n, e, 0.0)
            } else {
                if !(z >= last) {
                    k = 0;
                }
                last = z;
                while k < d.len() && d[k] <= z {
                    k += 1;
                }
                if k == 0 {
                    Current {
                        north_mps: n[0] * z / z,
                        east_mps: e[0] * z / z,
                    }
                } else {
                    let z0 = d[k - 1];
                    let (n0, e0) = (n[k - 1], e[k - 1]);
                    let (n1, e1) = if k < d.len() {
                        let w = (z - z0) / (d[k] - z0);
                        (n0 + w * (n[k] - n0), e0 + w * (e[k] - e0))
                    } else {
                        (n0, e0)
                    };
                    Current {
                        north_mps: (cn[k - 1] + 0.5 * (n0 + n1) * (z - z0)) / z,
                        east_mps: (ce[k - 1] + 0.5 * (e0 + e1) * (z - z0)) / z,
                    }
                }
            };
            let mut c = Current::default();
            c.north_mps += 1.0 * avg.north_mps;
            c.east_mps += 1.0 * avg.east_mps;
            *o = [c.north_mps as f32, c.east_mps as f32];
        }
    }

    /// [`DepthProfile::depth_average`] of the viewed profile.
    #[inline]
    fn depth_average(&self, depth_m: f64) -> Current {
        let d = self.depth_m;
        if !(depth_m > 0.0) {
            return profile_at(d, self.north_mps, self.east_mps, 0.0);
        }
        let k = d.partition_point(|&x| x <= depth_m);
        let integral = |v: &[f64], cum: &[f64]| {
            if k == 0 {
                v[0] * depth_m
            } else {
                let z0 = d[k - 1];
                let v0 = v[k - 1];
                let v1 = if k < d.len() {
                    let w = (depth_m - z0) / (d[k] - z0);
                    v0 + w * (v[k] - v0)
                } else {
                    v0
                };
                cum[k - 1] + 0.5 * (v0 + v1) * (depth_m - z0)
            }
        };
        Current {
            north_mps: integral(self.north_mps, self.cum_north) / depth_m,
            east_mps: integral(self.east_mps, self.cum_east) / depth_m,
        }
    }
}

/// Horizontal axes of a gridded field: either geographic or local.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Frame {
    /// First axis latitude, second longitude, degrees.
    LatLon,
    /// First axis x_m (north), second y_m (east), metres.
    Local,
}

/// A gridded field: two horizontal axes, optional depth axis; bilinear in
/// the horizontal, depth-averaged per node. Land nodes (`land[k]`) hold no
/// current: a lookup blends the water nodes around it, and calls the place
/// land when they weigh less than half.
#[derive(Debug, Clone, PartialEq)]
pub struct CurrentGrid {
    /// Which horizontal frame the axes are in.
    pub frame: Frame,
    /// First horizontal axis (lat or x_m), strictly increasing.
    pub axis0: Vec<f64>,
    /// Second horizontal axis (lon or y_m), strictly increasing.
    pub axis1: Vec<f64>,
    /// One profile per node, row-major (axis0 index * len(axis1) + axis1 index).
    pub nodes: Vec<DepthProfile>,
    /// Per node (row-major like `nodes`), true where the source has no
    /// water (land); empty when it knows of no land. Land nodes take no
    /// part in the interpolation (their profile is never read).
    pub land: Vec<bool>,
}

impl CurrentGrid {
    /// Whether (a0, a1) lies within the axes' range.
    pub fn covers(&self, a0: f64, a1: f64) -> bool {
        axes_cover(
            &self.axis0,
            &self.axis1,
            a0,
            wrap_lon(self.frame, &self.axis1, a1),
        )
    }

    /// Axis ranges, for messages: ((min0, max0), (min1, max1)).
    pub fn extent(&self) -> ((f64, f64), (f64, f64)) {
        (
            (self.axis0[0], self.axis0[self.axis0.len() - 1]),
            (self.axis1[0], self.axis1[self.axis1.len() - 1]),
        )
    }

    /// Whether node `k` is land.
    pub fn is_land(&self, k: usize) -> bool {
        self.land.get(k).copied().unwrap_or(false)
    }

    /// Whether (a0, a1) lies within the grid but only land nodes surround
    /// it (every interpolation weight falls on land).
    pub fn over_land(&self, a0: f64, a1: f64) -> bool {
        self.covers(a0, a1) && self.water_weights(a0, a1).is_none()
    }

    /// The bilinear weights with land nodes dropped and the rest scaled to
    /// sum to one: the current near a coast comes from the water nodes
    /// only. `None` where every weight falls on land.
    pub fn water_weights(&self, a0: f64, a1: f64) -> Option<[(usize, f64); 4]> {
        let a1 = wrap_lon(self.frame, &self.axis1, a1);
        let mut w = self.weights(a0, a1);
        if self.land.is_empty() {
            return Some(w);
        }
        let water: f64 = w.iter().filter(|p| !self.is_land(p.0)).map(|p| p.1).sum();
        if !(water > 0.0) {
            return None;
        }
        for p in &mut w {
            p.1 = if self.is_land(p.0) { 0.0 } else { p.1 / water };
        }
        Some(w)
    }

    /// The local profile at (a0, a1) as interpolation weights over nodes:
    /// up to four (node index, weight).
    pub fn weights(&self, a0: f64, a1: f64) -> [(usize, f64); 4] {
        bilinear_weights(&self.axis0, &self.axis1, a0, a1)
    }

    /// The current around (a0, a1): outside the axes, on land (no water
    /// node), near land (water nodes weigh less than half) or in water.
    pub fn probe(&self, a0: f64, a1: f64) -> Probe {
        match self.probe_weights(a0, a1) {
            Err(kind) => kind.probe(),
            Ok((w, kind)) => {
                let local = self.blend(&w);
                match kind {
                    DacProbe::Coast => Probe::Coast(local),
                    _ => Probe::Water(local),
                }
            }
        }
    }

    /// What [`Self::probe`] decides at (a0, a1) before it blends: the
    /// weights over water nodes and `Water` or `Coast`, or `Outside` or
    /// `Land` as the error.
    fn probe_weights(&self, a0: f64, a1: f64) -> Result<([(usize, f64); 4], DacProbe), DacProbe> {
        let a1 = wrap_lon(self.frame, &self.axis1, a1);
        if !self.covers(a0, a1) {
            return Err(DacProbe::Outside);
        }
        let mut w = self.weights(a0, a1);
        let water: f64 = w
            .iter()
            .filter(|(k, _)| !self.is_land(*k))
            .map(|(_, x)| x)
            .sum();
        if !(water > 0.0) {
            return Err(DacProbe::Land);
        }
        if water < 1.0 {
            // Renormalise over the water nodes.
            for (k, x) in &mut w {
                *x = if self.is_land(*k) { 0.0 } else { *x / water };
            }
        }
        Ok((
            w,
            if water < 0.5 {
                DacProbe::Coast
            } else {
                DacProbe::Water
            },
        ))
    }

    /// [`Self::probe`] followed by the depth average at each of `depths_m`,
    /// written into `out` (one per depth) without building the local
    /// profile: the same arithmetic as `probe(..).dac(z)`, bit for bit, in
    /// `scratch`'s reused buffers. `Unsupported` (nothing written) where
    /// the nodes around do not share one depth axis.
    fn probe_dacs(
        &self,
        a0: f64,
        a1: f64,
        depths_m: &[f64],
        scratch: &mut DacScratch,
        out: &mut [[f32; 2]],
    ) -> DacProbe {
        let (w, kind) = match self.probe_weights(a0, a1) {
            Ok(x) => x,
            Err(k) => return k,
        };
        let depths = self.nodes[w[0].0].depths_m();
        let same_axis = w
            .iter()
            .all(|&(k, wk)| wk == 0.0 || self.nodes[k].depths_m() == depths);
        if !same_axis {
            return DacProbe::Unsupported;
        }
        if depths.len() == 1 {
            // As `blend`'s uniform current.
            let mut c = Current::default();
            for &(k, wk) in &w {
                if wk > 0.0 {
                    let v = self.nodes[k].at(0.0);
                    c.north_mps += wk * v.north_mps;
                    c.east_mps += wk * v.east_mps;
                }
            }
            out.fill([c.north_mps as f32, c.east_mps as f32]);
            return kind;
        }
        // As `blend`'s one profile on the shared axis.
        let blend = |f: fn(&DepthProfile, usize) -> f64, v: &mut Vec<f64>| {
            v.clear();
            v.extend((0..depths.len()).map(|i| {
                w.iter()
                    .filter(|&&(_, wk)| wk > 0.0)
                    .map(|&(k, wk)| wk * f(&self.nodes[k], i))
                    .sum::<f64>()
            }));
        };
        let DacScratch {
            north,
            east,
            cum_north,
            cum_east,
        } = scratch;
        blend(|p, i| p.north_mps[i], north);
        blend(|p, i| p.east_mps[i], east);
        if !north.iter().chain(east.iter()).all(|x| x.is_finite()) {
            // `blend` falls back to the nodes' own profiles here.
            return DacProbe::Unsupported;
        }
        cumulative_into(depths, north, cum_north);
        cumulative_into(depths, east, cum_east);
        let view = ProfileView {
            depth_m: depths,
            north_mps: north,
            east_mps: east,
            cum_north,
            cum_east,
        };
        view.depth_averages_into(depths_m, out);
        kind
    }

    fn blend(&self, w: &[(usize, f64); 4]) -> LocalCurrent {
        let depths = self.nodes[w[0].0].depths_m();
        let same_axis = w
            .iter()
            .all(|&(k, wk)| wk == 0.0 || self.nodes[k].depths_m() == depths);
        if same_axis && depths.len() == 1 {
            let mut c = Current::default();
            for &(k, wk) in w {
                if wk > 0.0 {
                    let v = self.nodes[k].at(0.0);
                    c.north_mps += wk * v.north_mps;
                    c.east_mps += wk * v.east_mps;
                }
            }
            return LocalCurrent::Uniform(c);
        }
        // Grid nodes sharing one depth axis blend into a profile on that
        // axis: one depth average per lookup instead of four.
        if same_axis {
            let blend = |f: fn(&DepthProfile, usize) -> f64| -> Vec<f64> {
                (0..depths.len())
                    .map(|i| {
                        w.iter()
                            .filter(|&&(_, wk)| wk > 0.0)
                            .map(|&(k, wk)| wk * f(&self.nodes[k], i))
                            .sum()
                    })
                    .collect()
            };
            let n = blend(|p, i| p.north_mps[i]);
            let e = blend(|p, i| p.east_mps[i]);
            if let Ok(p) = DepthProfile::new(depths.to_vec(), n, e, "grid") {
                return LocalCurrent::Blend(vec![(1.0, p)]);
            }
        }
        let parts = w
            .iter()
            .filter(|(_, wk)| *wk > 0.0)
            .map(|&(k, wk)| (wk, self.nodes[k].clone()))
            .collect();
        LocalCurrent::Blend(parts)
    }
}

/// A longitude outside a geographic axis's range brought a whole number of
/// turns toward it (a route given in -180..180 on a 0..360 grid, or across
/// the antimeridian); anything else as it is.
pub(crate) fn wrap_lon(frame: Frame, axis1: &[f64], a1: f64) -> f64 {
    let (lo, hi) = (axis1[0], axis1[axis1.len() - 1]);
    if frame == Frame::LatLon && (a1 < lo || a1 > hi) {
        lo + (a1 - lo).rem_euclid(360.0)
    } else {
        a1
    }
}

/// Whether (a0, a1) lies within two axes' ranges.
pub(crate) fn axes_cover(axis0: &[f64], axis1: &[f64], a0: f64, a1: f64) -> bool {
    let inside = |ax: &[f64], v: f64| v >= ax[0] && v <= ax[ax.len() - 1];
    inside(axis0, a0) && inside(axis1, a1)
}

/// Cell and fraction of `v` on a strictly increasing axis (clamped).
fn axis_cell(ax: &[f64], v: f64) -> (usize, f64) {
    if ax.len() == 1 {
        return (0, 0.0);
    }
    let k = ax.partition_point(|&x| x <= v).clamp(1, ax.len() - 1);
    let w = ((v - ax[k - 1]) / (ax[k] - ax[k - 1])).clamp(0.0, 1.0);
    (k - 1, w)
}

/// Bilinear weights of (a0, a1) over a row-major node grid: four (node
/// index, weight), summing to one.
pub(crate) fn bilinear_weights(
    axis0: &[f64],
    axis1: &[f64],
    a0: f64,
    a1: f64,
) -> [(usize, f64); 4] {
    let (i, wi) = axis_cell(axis0, a0);
    let (j, wj) = axis_cell(axis1, a1);
    let n1 = axis1.len();
    let i1 = (i + 1).min(axis0.len() - 1);
    let j1 = (j + 1).min(n1 - 1);
    [
        (i * n1 + j, (1.0 - wi) * (1.0 - wj)),
        (i * n1 + j1, (1.0 - wi) * wj),
        (i1 * n1 + j, wi * (1.0 - wj)),
        (i1 * n1 + j1, wi * wj),
    ]
}

/// Buffers [`CurrentField::probe_dacs`] reuses from one position to the
/// next (a blended profile and its running integrals).
#[derive(Debug, Clone, Default)]
pub struct DacScratch {
    north: Vec<f64>,
    east: Vec<f64>,
    cum_north: Vec<f64>,
    cum_east: Vec<f64>,
}

/// What [`CurrentField::probe_dacs`] found at a position: [`Probe`]'s
/// cases without the current, or that the field needs the general path.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DacProbe {
    /// The field does not cover the position.
    Outside,
    /// Land: no water node around.
    Land,
    /// Mostly land (see [`Probe::Coast`]); the currents were written.
    Coast,
    /// Water; the currents were written.
    Water,
    /// Not answered this way (a field that is not a grid or a series of
    /// grids, nodes on different depth axes): use
    /// [`CurrentField::probe`] and [`LocalCurrent::dac_at`].
    Unsupported,
}

impl DacProbe {
    /// The probe of a position with no current.
    fn probe(self) -> Probe {
        match self {
            DacProbe::Land => Probe::Land,
            _ => Probe::Outside,
        }
    }
}

/// What a field says about one horizontal position.
#[derive(Debug, Clone, PartialEq)]
pub enum Probe {
    /// The field does not cover the position.
    Outside,
    /// Land: no water node around the position.
    Land,
    /// Mostly land (the water nodes around weigh less than half): the field
    /// calls it land, but a current can be had from the water nodes (used
    /// where a finer bathymetry says there is water).
    Coast(LocalCurrent),
    /// Water, with the current a dive feels there.
    Water(LocalCurrent),
}

impl Probe {
    /// The current in water, `None` outside, on land or near it.
    pub fn water(self) -> Option<LocalCurrent> {
        match self {
            Probe::Water(c) => Some(c),
            _ => None,
        }
    }
}

/// A current field as a mission gives it.
#[derive(Debug, Clone, PartialEq)]
pub enum CurrentField {
    /// The same current everywhere and at every depth.
    Uniform(Current),
    /// Horizontally uniform, varying with depth.
    Profile(DepthProfile),
    /// Gridded in the horizontal (and optionally in depth).
    Grid(CurrentGrid),
    /// Changing in time: one of the above at each moment, linear between.
    Series(FieldSeries),
}

/// The current a dive feels at one place, as a function of dive depth (and
/// of the moment, for a field that changes in time): what a leg's segment
/// keeps after the horizontal lookup is done once.
#[derive(Debug, Clone, PartialEq)]
pub enum LocalCurrent {
    /// Same at every depth.
    Uniform(Current),
    /// Weighted sum of node profiles (bilinear weights), or one profile.
    Blend(Vec<(f64, DepthProfile)>),
    /// Changing in time: one of the above at each moment, linear between.
    Timed(series::TimedLocal),
}

impl LocalCurrent {
    /// Depth-averaged current for a dive to `depth_m`, m/s; a current that
    /// changes in time answers for its first moment (see [`Self::dac_at`]).
    pub fn dac(&self, depth_m: f64) -> Current {
        match self {
            LocalCurrent::Uniform(c) => *c,
            LocalCurrent::Blend(parts) => {
                let mut c = Current::default();
                for (w, p) in parts {
                    let d = p.depth_average(depth_m);
                    c.north_mps += w * d.north_mps;
                    c.east_mps += w * d.east_mps;
                }
                c
            }
            LocalCurrent::Timed(t) => t.steps[0].dac(depth_m),
        }
    }

    /// Depth-averaged current for a dive to `depth_m` at moment `time_s`
    /// (s since 1970-01-01T00:00:00 UTC), m/s: linear in time between a
    /// series' moments, its first or last step outside them.
    #[inline]
    pub fn dac_at(&self, depth_m: f64, time_s: f64) -> Current {
        match self {
            LocalCurrent::Timed(t) => t.dac_at(depth_m, time_s),
            other => other.dac(depth_m),
        }
    }

    /// The current at `depth_m` itself (not averaged) at `time_s`, m/s.
    pub fn at(&self, depth_m: f64, time_s: f64) -> Current {
        match self {
            LocalCurrent::Uniform(c) => *c,
            LocalCurrent::Blend(parts) => parts.iter().fold(Current::default(), |a, (w, p)| {
                let c = p.at(depth_m);
                Current {
                    north_mps: a.north_mps + w * c.north_mps,
                    east_mps: a.east_mps + w * c.east_mps,
                }
            }),
            LocalCurrent::Timed(t) => t.at(depth_m, time_s),
        }
    }

    /// Whether the current changes with dive depth.
    pub fn depends_on_depth(&self) -> bool {
        match self {
            LocalCurrent::Uniform(_) => false,
            LocalCurrent::Blend(parts) => parts.iter().any(|(_, p)| p.depths_m().len() > 1),
            LocalCurrent::Timed(t) => t.steps.iter().any(|s| s.depends_on_depth()),
        }
    }

    /// Whether the current changes in time.
    pub fn depends_on_time(&self) -> bool {
        matches!(self, LocalCurrent::Timed(_))
    }

    /// The moments of a current that changes in time, s since 1970 UTC
    /// (first, last); `None` for a steady one.
    pub fn time_range_s(&self) -> Option<(f64, f64)> {
        match self {
            LocalCurrent::Timed(t) => Some((t.times_s[0], t.times_s[t.times_s.len() - 1])),
            _ => None,
        }
    }
}

impl CurrentField {
    /// The local current at a horizontal position (frame coordinates), or
    /// `None` outside a grid or on (or near) its land.
    pub fn local(&self, a0: f64, a1: f64) -> Option<LocalCurrent> {
        self.probe(a0, a1).water()
    }

    /// What the field says about a horizontal position (frame coordinates).
    pub fn probe(&self, a0: f64, a1: f64) -> Probe {
        match self {
            CurrentField::Uniform(c) => Probe::Water(LocalCurrent::Uniform(*c)),
            CurrentField::Profile(p) => Probe::Water(LocalCurrent::Blend(vec![(1.0, p.clone())])),
            CurrentField::Grid(g) => g.probe(a0, a1),
            CurrentField::Series(s) => s.probe(a0, a1),
        }
    }

    /// The depth-averaged currents at (a0, a1) for each of `depths_m` (m)
    /// at each of the field's time steps (one for a steady field), written
    /// `[step][depth]` (north, east, m/s) into `out` (steps x depths
    /// long): bit for bit what [`Self::probe`] then
    /// [`LocalCurrent::dac_at`] at each step's moment give, without
    /// building the local current (the route's node currents call this at
    /// every node of every member). A step other than the first that has
    /// no current there holds still water, as [`FieldSeries::probe`]'s.
    pub fn probe_dacs(
        &self,
        a0: f64,
        a1: f64,
        depths_m: &[f64],
        scratch: &mut DacScratch,
        out: &mut [[f32; 2]],
    ) -> DacProbe {
        let k = depths_m.len();
        match self {
            CurrentField::Grid(g) => g.probe_dacs(a0, a1, depths_m, scratch, &mut out[..k]),
            CurrentField::Series(s) if s.steps().len() == 1 => {
                s.steps()[0].probe_dacs(a0, a1, depths_m, scratch, out)
            }
            CurrentField::Series(s) => {
                let steps = s.steps();
                if out.len() < steps.len() * k || steps.iter().any(|f| f.grid().is_none()) {
                    return DacProbe::Unsupported;
                }
                let first = steps[0].probe_dacs(a0, a1, depths_m, scratch, &mut out[..k]);
                if !matches!(first, DacProbe::Water | DacProbe::Coast) {
                    return first;
                }
                for (i, f) in steps.iter().enumerate().skip(1) {
                    let o = &mut out[i * k..(i + 1) * k];
                    match f.probe_dacs(a0, a1, depths_m, scratch, o) {
                        DacProbe::Water | DacProbe::Coast => {}
                        DacProbe::Unsupported => return DacProbe::Unsupported,
                        _ => o.fill([0.0; 2]),
                    }
                }
                first
            }
            _ => DacProbe::Unsupported,
        }
    }

    /// The depth-averaged current a dive to `depth_m` feels at (a0, a1) at
    /// moment `time_s` (s since 1970-01-01T00:00:00 UTC), m/s; `None`
    /// outside the field or on land. The caller caps `depth_m` at the water
    /// (see [`SeaFloor::water_at`]).
    pub fn dac_at(&self, a0: f64, a1: f64, depth_m: f64, time_s: f64) -> Option<Current> {
        self.local(a0, a1).map(|l| l.dac_at(depth_m, time_s))
    }

    /// The field's moments (first, last), s since 1970 UTC; `None` for a
    /// field that does not change in time.
    pub fn time_range_s(&self) -> Option<(f64, f64)> {
        match self {
            CurrentField::Series(s) => Some(s.time_range_s()),
            _ => None,
        }
    }

    /// The horizontal grid of a gridded field (the first step's for a
    /// series), for extents and maps.
    pub fn grid(&self) -> Option<&CurrentGrid> {
        match self {
            CurrentField::Grid(g) => Some(g),
            CurrentField::Series(s) => match &s.steps()[0] {
                CurrentField::Grid(g) => Some(g),
                _ => None,
            },
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn depth_average_is_the_exact_integral() {
        // 0.2 m/s at the surface falling linearly to 0 at 200 m, then 0.
        let p = DepthProfile::new(vec![0.0, 200.0], vec![0.2, 0.0], vec![0.0, 0.1], "p").unwrap();
        let d = p.depth_average(100.0);
        // Integral 0..100 of 0.2(1 - z/200) = 20 - 5 = 15 -> 0.15.
        assert!((d.north_mps - 0.15).abs() < 1e-15);
        assert!((d.east_mps - 0.025).abs() < 1e-15);
        // Past the last knot the value holds: 0..400 = 20 + 0 -> 0.05.
        assert!((p.depth_average(400.0).north_mps - 0.05).abs() < 1e-15);
        // East: 10 over 0..200 then 0.1 * 200 = 20 -> 30 / 400.
        assert!((p.depth_average(400.0).east_mps - 0.075).abs() < 1e-15);
        assert_eq!(p.depth_average(0.0).north_mps, 0.2);
    }

    #[test]
    fn profile_starting_below_the_surface_holds_its_first_value_above() {
        let p = DepthProfile::new(vec![50.0, 150.0], vec![0.1, 0.3], vec![0.0, 0.0], "p").unwrap();
        // 0..50 at 0.1 = 5; 50..150 trapezoid = 20; total 25 over 150.
        assert!((p.depth_average(150.0).north_mps - 25.0 / 150.0).abs() < 1e-15);
        assert!((p.depth_average(20.0).north_mps - 0.1).abs() < 1e-15);
    }

    #[test]
    fn rejects_bad_profiles() {
        assert!(DepthProfile::new(vec![0.0, 0.0], vec![0.0, 0.0], vec![0.0, 0.0], "p").is_err());
        assert!(DepthProfile::new(vec![0.0], vec![f64::NAN], vec![0.0], "p").is_err());
        assert!(DepthProfile::new(vec![0.0, 1.0], vec![0.0], vec![0.0, 0.0], "p").is_err());
    }

    #[test]
    fn grid_is_bilinear() {
        let node = |n: f64| DepthProfile::new(vec![0.0], vec![n], vec![0.0], "n").unwrap();
        let g = CurrentGrid {
            frame: Frame::Local,
            axis0: vec![0.0, 10.0],
            axis1: vec![0.0, 10.0],
            nodes: vec![node(0.0), node(1.0), node(2.0), node(3.0)],
            land: Vec::new(),
        };
        let f = CurrentField::Grid(g.clone());
        let c = f.local(5.0, 5.0).unwrap().dac(100.0);
        assert!((c.north_mps - 1.5).abs() < 1e-15);
        let c = f.local(10.0, 0.0).unwrap().dac(100.0);
        assert!((c.north_mps - 2.0).abs() < 1e-15);
        assert!(f.local(11.0, 0.0).is_none());
        // Land at the node of 3 m/s: the centre blends the other three
        // (weights 1/4 each, renormalised to 1/3): (0 + 1 + 2) / 3.
        let coast = CurrentField::Grid(CurrentGrid {
            land: vec![false, false, false, true],
            ..g.clone()
        });
        let c = coast.local(5.0, 5.0).unwrap().dac(100.0);
        assert!((c.north_mps - 1.0).abs() < 1e-15);
        // On the land node itself no water node has weight.
        assert!(coast.local(10.0, 10.0).is_none());
        let CurrentField::Grid(cg) = &coast else {
            unreachable!()
        };
        assert!(cg.over_land(10.0, 10.0) && !cg.over_land(5.0, 5.0));
    }
}
