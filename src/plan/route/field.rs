//! What routing asks of a current field (the current at a place and time,
//! the water depth), and the depth-averaged currents at the lattice's
//! nodes, precomputed once per route so an edge costs a few lookups.

use rayon::prelude::*;

use super::RouteError;
use super::lattice::{Extent, Lattice};
use crate::current::{
    Current, CurrentField, DacProbe, DacScratch, LocalCurrent, Ocean, Probe, SeaFloor, Water,
};
use crate::plan::Leg;
use crate::plan::geometry::Position;

/// A current field as the route planner sees it. Times are seconds since
/// 1970-01-01T00:00:00 UTC (or since the mission's start), as the plan's.
pub trait RouteField: Sync {
    /// The current a dive feels at `pos`, against dive depth and, for a
    /// field that changes in time, the moment ([`LocalCurrent::dac_at`]);
    /// `None` where there is no water (land, or outside the field).
    fn local(&self, pos: &Position) -> Option<LocalCurrent>;

    /// Water depth at `pos`, m (0 on land); `None` where no sea floor is
    /// known (every dive depth allowed).
    fn water_depth_m(&self, _pos: &Position) -> Option<f64> {
        None
    }

    /// The field's time steps, increasing; empty for a field that does not
    /// change in time.
    fn time_steps_s(&self) -> Vec<f64> {
        Vec::new()
    }

    /// The native grid spacing in frame units (a default lattice spacing).
    fn spacing(&self) -> Option<(f64, f64)> {
        None
    }

    /// Where the field has data, frame coordinates.
    fn extent(&self) -> Option<Extent> {
        None
    }

    /// The leg from `from` to `to` departing at `depart_s`, dives capped at
    /// `depth_cap_m`; `None` where the field does not cover it.
    fn leg(
        &self,
        index: usize,
        from: Position,
        to: Position,
        depth_cap_m: f64,
        depart_s: f64,
    ) -> Option<Leg> {
        Leg::new(index, from, to, depth_cap_m, |p| self.local(p))
            .ok()
            .map(|l| l.departing_at(depart_s))
    }

    /// The depth-averaged currents (north, east, m/s) at `pos` for each of
    /// `times_s` (the field's [`Self::time_steps_s`], or `[0]`) and each
    /// of `depths_m`, written `[time][depth]` into `out`; `false` (and
    /// `out` to be ignored) where [`Self::local`] has no water. What
    /// [`NodeCurrents`] samples at each node; a field may answer faster
    /// (the gridded fields do, without building the local current) but
    /// must give these values bit for bit.
    fn node_dacs(
        &self,
        pos: &Position,
        times_s: &[f64],
        depths_m: &[f64],
        scratch: &mut DacScratch,
        out: &mut [[f32; 2]],
    ) -> bool {
        let _ = scratch;
        self.local(pos)
            .map(|l| sample_local(&l, times_s, depths_m, out))
            .is_some()
    }
}

/// The depth-averaged currents of a local current at each of `times_s`
/// and `depths_m`, `[time][depth]`, into `out`.
fn sample_local(l: &LocalCurrent, times_s: &[f64], depths_m: &[f64], out: &mut [[f32; 2]]) {
    let k = depths_m.len();
    for (ti, &t) in times_s.iter().enumerate() {
        // At the field's own moments a changing current is its step: one
        // depth average, not two.
        let step = match l {
            LocalCurrent::Timed(tl) if tl.times_s.get(ti) == Some(&t) => &tl.steps[ti],
            other => other,
        };
        for (zi, &z) in depths_m.iter().enumerate() {
            let c = step.dac_at(z, t);
            out[ti * k + zi] = [c.north_mps as f32, c.east_mps as f32];
        }
    }
}

/// A borrowed view of an ocean: a current field and, if known, its sea
/// floor, with the clearance dives keep above the floor. A mission's own
/// water is a [`current::Ocean`](crate::current::Ocean) (which routes as
/// this view); the view lets a field and a floor held apart (synthetic
/// fields, a bare [`CurrentField`]) route without copying them.
#[derive(Debug, Clone, Copy)]
pub struct OceanView<'a> {
    /// The current field.
    pub field: &'a CurrentField,
    /// The sea floor.
    pub floor: Option<&'a SeaFloor>,
    /// Clearance above the sea floor, m.
    pub altitude_m: f64,
}

impl<'a> From<&'a Ocean> for OceanView<'a> {
    fn from(o: &'a Ocean) -> Self {
        OceanView {
            field: &o.field,
            floor: o.floor.as_ref(),
            altitude_m: o.altitude_m,
        }
    }
}

/// A mission's ocean routes as its view.
impl RouteField for Ocean {
    fn local(&self, pos: &Position) -> Option<LocalCurrent> {
        OceanView::from(self).local(pos)
    }
    fn water_depth_m(&self, pos: &Position) -> Option<f64> {
        OceanView::from(self).water_depth_m(pos)
    }
    fn time_steps_s(&self) -> Vec<f64> {
        OceanView::from(self).time_steps_s()
    }
    fn spacing(&self) -> Option<(f64, f64)> {
        OceanView::from(self).spacing()
    }
    fn extent(&self) -> Option<Extent> {
        OceanView::from(self).extent()
    }
    fn leg(&self, index: usize, from: Position, to: Position, cap: f64, t: f64) -> Option<Leg> {
        OceanView::from(self).leg(index, from, to, cap, t)
    }
    fn node_dacs(
        &self,
        pos: &Position,
        t: &[f64],
        z: &[f64],
        s: &mut DacScratch,
        out: &mut [[f32; 2]],
    ) -> bool {
        OceanView::from(self).node_dacs(pos, t, z, s, out)
    }
}

impl RouteField for OceanView<'_> {
    fn local(&self, pos: &Position) -> Option<LocalCurrent> {
        let (a0, a1) = pos.coords();
        match self.field.probe(a0, a1) {
            Probe::Water(l) => Some(l),
            // Mostly land in the field: water only where the floor says so.
            Probe::Coast(l) if matches!(self.water(pos), Some(Water::Depth(_))) => Some(l),
            _ => None,
        }
    }

    fn water_depth_m(&self, pos: &Position) -> Option<f64> {
        match self.water(pos)? {
            Water::Depth(d) => Some(d),
            Water::Land => Some(0.0),
        }
    }

    fn time_steps_s(&self) -> Vec<f64> {
        match self.field {
            CurrentField::Series(s) if s.times_s().len() > 1 => s.times_s().to_vec(),
            _ => Vec::new(),
        }
    }

    fn spacing(&self) -> Option<(f64, f64)> {
        let g = self.field.grid()?;
        let min_step = |ax: &[f64]| {
            ax.windows(2)
                .map(|w| w[1] - w[0])
                .fold(f64::INFINITY, f64::min)
        };
        let (s0, s1) = (min_step(&g.axis0), min_step(&g.axis1));
        match (s0.is_finite(), s1.is_finite()) {
            (true, true) => Some((s0, s1)),
            (true, false) => Some((s0, s0)),
            (false, true) => Some((s1, s1)),
            _ => None,
        }
    }

    fn extent(&self) -> Option<Extent> {
        self.field.grid().map(|g| g.extent())
    }

    fn leg(
        &self,
        index: usize,
        from: Position,
        to: Position,
        depth_cap_m: f64,
        depart_s: f64,
    ) -> Option<Leg> {
        Leg::through(
            index,
            from,
            to,
            depth_cap_m,
            self.field,
            self.floor,
            self.altitude_m,
        )
        .ok()
        .map(|l| l.departing_at(depart_s))
    }

    fn node_dacs(
        &self,
        pos: &Position,
        times_s: &[f64],
        depths_m: &[f64],
        scratch: &mut DacScratch,
        out: &mut [[f32; 2]],
    ) -> bool {
        let (a0, a1) = pos.coords();
        // The field's own time steps only (what `time_steps_s` gives).
        let own = match self.field {
            CurrentField::Series(s) if s.times_s().len() > 1 => s.times_s() == times_s,
            _ => times_s.len() < 2,
        };
        let found = if own {
            self.field.probe_dacs(a0, a1, depths_m, scratch, out)
        } else {
            DacProbe::Unsupported
        };
        match found {
            DacProbe::Water => true,
            // As `local`: mostly land in the field, water where the floor says so.
            DacProbe::Coast => matches!(self.water(pos), Some(Water::Depth(_))),
            DacProbe::Outside | DacProbe::Land => false,
            DacProbe::Unsupported => self
                .local(pos)
                .map(|l| sample_local(&l, times_s, depths_m, out))
                .is_some(),
        }
    }
}

impl OceanView<'_> {
    fn water(&self, pos: &Position) -> Option<Water> {
        let (a0, a1) = pos.coords();
        self.floor.and_then(|f| f.water_at(a0, a1))
    }
}

/// A field with no sea floor known, 20 m clearance (unused without one).
impl RouteField for CurrentField {
    fn local(&self, pos: &Position) -> Option<LocalCurrent> {
        self.ocean().local(pos)
    }
    fn time_steps_s(&self) -> Vec<f64> {
        self.ocean().time_steps_s()
    }
    fn spacing(&self) -> Option<(f64, f64)> {
        self.ocean().spacing()
    }
    fn extent(&self) -> Option<Extent> {
        self.ocean().extent()
    }
    fn leg(&self, index: usize, from: Position, to: Position, cap: f64, t: f64) -> Option<Leg> {
        self.ocean().leg(index, from, to, cap, t)
    }
    fn node_dacs(
        &self,
        pos: &Position,
        t: &[f64],
        z: &[f64],
        s: &mut DacScratch,
        out: &mut [[f32; 2]],
    ) -> bool {
        self.ocean().node_dacs(pos, t, z, s, out)
    }
}

trait AsOcean {
    fn ocean(&self) -> OceanView<'_>;
}
impl AsOcean for CurrentField {
    fn ocean(&self) -> OceanView<'_> {
        OceanView {
            field: self,
            floor: None,
            altitude_m: 20.0,
        }
    }
}

/// Most depth levels a route search uses.
pub const MAX_DEPTH_LEVELS: usize = 32;

/// Most memory the node currents may take, bytes (beyond: refused).
pub const MAX_NODE_CURRENT_BYTES: usize = 1 << 30;

/// Depth-averaged currents at every lattice node, depth level and field
/// time step (single precision: the fields are known to far less).
#[derive(Debug, Clone)]
pub struct NodeCurrents {
    /// Time steps, s since the start (one for a steady field).
    pub times_s: Vec<f64>,
    /// Dive depth levels, m, increasing.
    pub depths_m: Vec<f64>,
    /// Strongest depth-averaged current per depth level over every node
    /// and time, m/s.
    pub max_speed_mps: Vec<f64>,
    /// [node][time][depth] (north, east), m/s.
    dac: Vec<[f32; 2]>,
}

impl NodeCurrents {
    /// Samples the field at every water node (`water[n]`), depth level
    /// and time step; nodes run in parallel, collected in order.
    pub fn new<F: RouteField + ?Sized>(
        field: &F,
        lattice: &Lattice,
        water: &[bool],
        depths_m: &[f64],
    ) -> Result<Self, RouteError> {
        if depths_m.is_empty() || depths_m.len() > MAX_DEPTH_LEVELS {
            return Err(RouteError::Lattice(format!(
                "{} depth levels: a route search uses 1 to {MAX_DEPTH_LEVELS}",
                depths_m.len()
            )));
        }
        let mut times_s = field.time_steps_s();
        if times_s.is_empty() {
            times_s.push(0.0);
        }
        let bytes = times_s.len() * lattice.len() * depths_m.len() * 8;
        if bytes > MAX_NODE_CURRENT_BYTES {
            return Err(RouteError::Lattice(format!(
                "the currents at {} nodes x {} depths x {} time steps need {} MB (limit {} MB); use a coarser resolution",
                lattice.len(),
                depths_m.len(),
                times_s.len(),
                bytes >> 20,
                MAX_NODE_CURRENT_BYTES >> 20
            )));
        }
        let (k, nt, nodes) = (depths_m.len(), times_s.len(), lattice.len());
        // Node-major, each node's block written in place by whichever
        // thread samples it (its values depend on the node alone).
        let mut dac = vec![[0.0f32; 2]; nodes * nt * k];
        dac.par_chunks_mut(nt * k).enumerate().for_each_init(
            DacScratch::default,
            |scratch, (n, v)| {
                if water[n]
                    && !field.node_dacs(&lattice.position(n), &times_s, depths_m, scratch, v)
                {
                    v.fill([0.0; 2]);
                }
            },
        );
        let max_speed_mps = max_speeds(&dac, k);
        Ok(Self {
            times_s,
            depths_m: depths_m.to_vec(),
            max_speed_mps,
            dac,
        })
    }

    /// Whether the field changes in time.
    pub fn is_steady(&self) -> bool {
        self.times_s.len() < 2
    }

    /// The time step before `time_s` and the weight of the next one
    /// (linear in time; held constant before the first and after the
    /// last): what [`Self::at_step`] takes.
    #[inline]
    pub fn time_weight(&self, time_s: f64) -> (usize, f64) {
        let t = &self.times_s;
        if t.len() < 2 || !(time_s > t[0]) {
            return (0, 0.0);
        }
        let k = t.partition_point(|&x| x <= time_s);
        if k >= t.len() {
            return (t.len() - 1, 0.0);
        }
        (k - 1, (time_s - t[k - 1]) / (t[k] - t[k - 1]))
    }

    /// The depth-averaged current at node `n` at `time_s` for depth level
    /// `k`, m/s.
    #[inline]
    pub fn at(&self, n: usize, k: usize, time_s: f64) -> Current {
        self.at_step(n, k, self.time_weight(time_s))
    }

    /// [`Self::at`] with the moment given as [`Self::time_weight`]'s step
    /// and weight (an edge reads every depth level at one moment), m/s.
    #[inline]
    pub fn at_step(&self, n: usize, k: usize, (s, w): (usize, f64)) -> Current {
        let nk = self.depths_m.len();
        let i = (n * self.times_s.len() + s) * nk + k;
        let a = self.dac[i];
        let (mut north, mut east) = (a[0] as f64, a[1] as f64);
        if w > 0.0 {
            let b = self.dac[i + nk];
            north += w * (b[0] as f64 - north);
            east += w * (b[1] as f64 - east);
        }
        Current {
            north_mps: north,
            east_mps: east,
        }
    }
}

impl NodeCurrents {
    /// Asks the CPU to bring node `n`'s block at step `s` (and the next
    /// step, which [`Self::at_step`] blends) into cache: a members' search
    /// reads one block per member per edge, each a miss in memory far
    /// larger than the cache, and asking for them all before reading any
    /// overlaps the misses. Changes no value; a no-op off x86-64.
    #[inline]
    pub fn prefetch(&self, n: usize, (s, _): (usize, f64)) {
        #[cfg(target_arch = "x86_64")]
        {
            use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
            let nk = self.depths_m.len();
            let i = (n * self.times_s.len() + s) * nk;
            let end = (i + 2 * nk).min(self.dac.len());
            // 64-byte lines of the two steps' entries (8 bytes each).
            for j in (i..end).step_by(8) {
                // SAFETY: SSE is part of every x86-64 CPU, and a prefetch
                // reads nothing and cannot fault; the pointer is in `dac`.
                unsafe { _mm_prefetch::<_MM_HINT_T0>(self.dac[j..].as_ptr().cast()) };
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        let _ = (n, s);
    }
}

/// Nodes per block of the strongest-current fold.
const SPEED_BLOCK_NODES: usize = 1024;

/// The strongest current per depth level over `dac` (levels of `k`),
/// m/s: the largest `hypot` of any entry, found by screening on the
/// squared speed and taking `hypot` only of entries within 1e-9 of the
/// largest square (any other entry's `hypot` is smaller, `hypot` being
/// within an ulp of the true speed), so the value is the full fold's bit
/// for bit at a few `hypot` calls per level. Blocks run in parallel;
/// `max` is exact, so the answer is the same in any order.
fn max_speeds(dac: &[[f32; 2]], k: usize) -> Vec<f64> {
    let sq = |c: &[f32; 2]| {
        let (a, b) = (c[0] as f64, c[1] as f64);
        a * a + b * b
    };
    let top = fold_levels(dac, k, |_, c| sq(c));
    fold_levels(dac, k, |z, c| {
        if top[z] > 0.0 && sq(c) >= top[z] * (1.0 - 1e-9) {
            (c[0] as f64).hypot(c[1] as f64)
        } else {
            0.0
        }
    })
}

/// The largest `f(level, entry)` per level over `dac` (0 at least), in
/// parallel blocks of whole nodes.
fn fold_levels<F: Fn(usize, &[f32; 2]) -> f64 + Sync>(
    dac: &[[f32; 2]],
    k: usize,
    f: F,
) -> Vec<f64> {
    dac.par_chunks(SPEED_BLOCK_NODES * k)
        .map(|block| {
            let mut m = vec![0.0f64; k];
            for node in block.chunks_exact(k) {
                for (z, (m, c)) in m.iter_mut().zip(node).enumerate() {
                    *m = m.max(f(z, c));
                }
            }
            m
        })
        .reduce(
            || vec![0.0f64; k],
            |a, b| a.iter().zip(&b).map(|(x, y)| x.max(*y)).collect(),
        )
}
