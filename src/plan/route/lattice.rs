//! The lattice a route is searched on: a regular grid of nodes in the
//! mission's frame laid so that the start and the goal are nodes, the moves
//! a glider may make between nodes (16 or 32 headings), and which nodes and
//! moves are water deep enough to dive in.

use std::sync::Arc;

use rayon::prelude::*;

use super::RouteError;
use crate::current::Frame;
use crate::plan::Zones;
use crate::plan::geometry::{EARTH_RADIUS_M, Position, interpolate, length_and_bearing};

/// The 16 moves: the 8 neighbours and the 8 knight moves (headings every
/// 22.5-26.6 degrees).
pub const MOVES_16: [(i32, i32); 16] = [
    (1, 0),
    (0, 1),
    (-1, 0),
    (0, -1),
    (1, 1),
    (1, -1),
    (-1, 1),
    (-1, -1),
    (2, 1),
    (2, -1),
    (-2, 1),
    (-2, -1),
    (1, 2),
    (1, -2),
    (-1, 2),
    (-1, -2),
];

/// The 16 more moves of a 32-heading lattice ((3, 1) and (3, 2) families).
pub const MOVES_32_EXTRA: [(i32, i32); 16] = [
    (3, 1),
    (3, -1),
    (-3, 1),
    (-3, -1),
    (1, 3),
    (1, -3),
    (-1, 3),
    (-1, -3),
    (3, 2),
    (3, -2),
    (-3, 2),
    (-3, -2),
    (2, 3),
    (2, -3),
    (-2, 3),
    (-2, -3),
];

/// Most nodes a lattice may have (a 2000 x 2000 lattice); more is refused.
pub const MAX_NODES: usize = 4_000_000;

/// Most edges (nodes x headings) a lattice may have: 250,000 nodes at 16
/// headings (a 500 x 500 lattice; 125,000 nodes at 32). At the cap a
/// search holds about [`BYTES_PER_EDGE`] x `MAX_EDGES` (440 MB) and runs
/// for seconds; past it the route is refused at once instead of running
/// for minutes in gigabytes.
pub const MAX_EDGES: usize = 4_000_000;

/// Memory a route search holds per lattice edge, bytes, as measured on
/// missions/netcdf-route.json (a six-step forecast; docs/routing.md):
/// each edge's depth cap and its node's share of the currents at every
/// depth level and time step, the search's labels and the water flags.
pub const BYTES_PER_EDGE: usize = 110;

/// Metres per degree of latitude on the pinned sphere.
pub fn metres_per_degree() -> f64 {
    EARTH_RADIUS_M * std::f64::consts::PI / 180.0
}

/// A regular lattice in the mission's frame. Node (i, j) sits at
/// `origin + (i * step.0, j * step.1)` in frame coordinates (degrees of
/// latitude and longitude, or metres north and east).
#[derive(Debug, Clone, PartialEq)]
pub struct Lattice {
    /// The frame of the coordinates.
    pub frame: Frame,
    /// Frame coordinates of node (0, 0).
    pub origin: (f64, f64),
    /// Node spacing along each axis, frame units (> 0).
    pub step: (f64, f64),
    /// Nodes along the first axis (latitude or x_m).
    pub rows: usize,
    /// Nodes along the second axis (longitude or y_m).
    pub cols: usize,
    /// The moves from a node, (d row, d col), in a fixed order.
    pub moves: Vec<(i32, i32)>,
}

/// The box a lattice must stay in, frame coordinates ((lo0, hi0), (lo1, hi1)).
pub type Extent = ((f64, f64), (f64, f64));

impl Lattice {
    /// A lattice with `start` and `goal` on nodes, a node spacing near
    /// `resolution_m`, reaching `margin_m` beyond the box of the two, and
    /// clipped to `extent` (where the field has data). `headings` is 16 or 32.
    pub fn between(
        start: &Position,
        goal: &Position,
        resolution_m: f64,
        margin_m: f64,
        headings: usize,
        extent: Option<Extent>,
    ) -> Result<Self, RouteError> {
        let bad = |m: String| Err(RouteError::Lattice(m));
        if !(resolution_m.is_finite() && resolution_m >= 10.0) {
            return bad(format!(
                "resolution {resolution_m} m: must be a finite spacing of at least 10 m"
            ));
        }
        if !(margin_m.is_finite() && margin_m >= 0.0) {
            return bad(format!("margin {margin_m} m: must be finite and >= 0"));
        }
        let moves: Vec<(i32, i32)> = match headings {
            16 => MOVES_16.to_vec(),
            32 => MOVES_16.iter().chain(&MOVES_32_EXTRA).copied().collect(),
            h => return bad(format!("{h} headings: the lattice has 16 or 32")),
        };
        let (frame, (s0, s1), (g0, g1)) = match (start, goal) {
            (Position::LatLon { .. }, Position::LatLon { .. }) => {
                // The goal's longitude unwrapped to within half a turn of
                // the start's: a leg across 180E (or 0E) is laid the short
                // way, in longitudes past 180 (or below 0) that the fields
                // wrap back.
                let (g0, g1) = goal.coords();
                (
                    Frame::LatLon,
                    start.coords(),
                    (g0, unwrap_lon(g1, start.coords().1)),
                )
            }
            (Position::Local { .. }, Position::Local { .. }) => {
                (Frame::Local, start.coords(), goal.coords())
            }
            _ => return bad("start and goal are in different frames".into()),
        };
        // Metres per frame unit along each axis (at the mid latitude).
        let unit = match frame {
            Frame::Local => (1.0, 1.0),
            Frame::LatLon => {
                let c = (0.5 * (s0 + g0)).to_radians().cos();
                if c < 0.05 {
                    return bad("the route is too close to a pole for a lat/lon lattice".into());
                }
                (metres_per_degree(), metres_per_degree() * c)
            }
        };
        // Steps that put the goal on a node, as near the resolution as can be.
        let axis = |s: f64, g: f64, u: f64| -> (f64, usize, usize) {
            let r = resolution_m / u;
            // At least one step where the goal is off the start's line, so
            // it lands on a node (the spacing is then finer on that axis).
            let gap = (g - s).abs();
            let n = ((gap / r).round() as usize).max(usize::from(gap > 1e-9 * r));
            let step = if n > 0 { (g - s).abs() / n as f64 } else { r };
            let k = ((margin_m / (step * u)).ceil() as usize).max(2);
            (step, n, k)
        };
        let (d0, n0, k0) = axis(s0, g0, unit.0);
        let (d1, n1, k1) = axis(s1, g1, unit.1);
        let too_big = |n: usize, k: usize| n.saturating_add(k.saturating_mul(2)) > MAX_NODES;
        if too_big(n0, k0) || too_big(n1, k1) {
            return bad(format!(
                "a {resolution_m:.0} m lattice over this route needs too many nodes (limit {MAX_NODES}); use a coarser resolution"
            ));
        }
        let mut lat = Lattice {
            frame,
            origin: (s0.min(g0) - k0 as f64 * d0, s1.min(g1) - k1 as f64 * d1),
            step: (d0, d1),
            rows: n0 + 2 * k0 + 1,
            cols: n1 + 2 * k1 + 1,
            moves,
        };
        if let Some(((lo0, hi0), (lo1, hi1))) = extent {
            let (lo1, hi1) = match frame {
                Frame::LatLon => turn_toward(lo1, hi1, lat.origin.1, lat.cols, d1),
                Frame::Local => (lo1, hi1),
            };
            let clip = |o: f64, d: f64, n: usize, lo: f64, hi: f64| -> (usize, usize) {
                let a = ((lo - o) / d - 1e-9).ceil().max(0.0) as usize;
                let b = (((hi - o) / d + 1e-9).floor().max(-1.0) as i64).min(n as i64 - 1);
                (a, (b + 1).max(a as i64) as usize)
            };
            let (a0, b0) = clip(lat.origin.0, d0, lat.rows, lo0, hi0);
            let (a1, b1) = clip(lat.origin.1, d1, lat.cols, lo1, hi1);
            lat.origin = (lat.origin.0 + a0 as f64 * d0, lat.origin.1 + a1 as f64 * d1);
            lat.rows = b0 - a0;
            lat.cols = b1 - a1;
        }
        if lat.rows.saturating_mul(lat.cols) > MAX_NODES
            || lat.len().saturating_mul(lat.moves.len()) > MAX_EDGES
        {
            return Err(RouteError::TooLarge {
                resolution_m,
                rows: lat.rows,
                cols: lat.cols,
                headings: lat.moves.len(),
            });
        }
        for (name, p) in [("start", start), ("goal", goal)] {
            if lat.node_at(p).is_none() {
                let (a, b) = p.coords();
                return bad(format!(
                    "the {name} ({a:.5}, {b:.5}) lies outside the current field"
                ));
            }
        }
        Ok(lat)
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.rows * self.cols
    }

    /// Whether the lattice has no nodes.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Node id of (row, col).
    #[inline]
    pub fn index(&self, i: usize, j: usize) -> usize {
        i * self.cols + j
    }

    /// (row, col) of a node id.
    #[inline]
    pub fn ij(&self, n: usize) -> (usize, usize) {
        (n / self.cols, n % self.cols)
    }

    /// The node spacing, m: the great-circle distance from node 0 to the
    /// point one step along the rows and one along the columns (the
    /// figures the route and reach tables print).
    pub fn spacing_m(&self) -> (f64, f64) {
        let a = self.position(0);
        let (b0, b1) = self.coords_at(1.0, 0.0);
        let (c0, c1) = self.coords_at(0.0, 1.0);
        (
            length_and_bearing(&a, &self.make_position(b0, b1)).0,
            length_and_bearing(&a, &self.make_position(c0, c1)).0,
        )
    }

    /// Frame coordinates of fractional indices.
    #[inline]
    pub fn coords_at(&self, fi: f64, fj: f64) -> (f64, f64) {
        (
            self.origin.0 + fi * self.step.0,
            self.origin.1 + fj * self.step.1,
        )
    }

    /// A position in the lattice's frame from frame coordinates.
    #[inline]
    pub fn make_position(&self, a0: f64, a1: f64) -> Position {
        match self.frame {
            Frame::LatLon => Position::LatLon {
                lat_deg: a0,
                lon_deg: a1,
            },
            Frame::Local => Position::Local { x_m: a0, y_m: a1 },
        }
    }

    /// The position of a node.
    pub fn position(&self, n: usize) -> Position {
        let (i, j) = self.ij(n);
        let (a0, a1) = self.coords_at(i as f64, j as f64);
        self.make_position(a0, a1)
    }

    /// Fractional (row, col) of a position (a longitude a whole turn away
    /// from the lattice's, as -179.8 for 180.2, brought onto it).
    pub fn frac_index(&self, p: &Position) -> (f64, f64) {
        let (a0, a1) = p.coords();
        let a1 = match self.frame {
            Frame::LatLon => {
                let mid = self.origin.1 + 0.5 * self.step.1 * self.cols.saturating_sub(1) as f64;
                unwrap_lon(a1, mid)
            }
            Frame::Local => a1,
        };
        (
            (a0 - self.origin.0) / self.step.0,
            (a1 - self.origin.1) / self.step.1,
        )
    }

    /// The node a position sits on (within a millionth of a cell).
    pub fn node_at(&self, p: &Position) -> Option<usize> {
        let (fi, fj) = self.frac_index(p);
        let (i, j) = (fi.round(), fj.round());
        let ok = (fi - i).abs() < 1e-6
            && (fj - j).abs() < 1e-6
            && i >= 0.0
            && j >= 0.0
            && (i as usize) < self.rows
            && (j as usize) < self.cols;
        ok.then(|| self.index(i as usize, j as usize))
    }

    /// The node a move leads to, if it stays on the lattice.
    #[inline]
    pub fn neighbour(&self, n: usize, m: usize) -> Option<usize> {
        let (i, j) = self.ij(n);
        let (di, dj) = self.moves[m];
        let (ni, nj) = (i as i64 + di as i64, j as i64 + dj as i64);
        (ni >= 0 && nj >= 0 && (ni as usize) < self.rows && (nj as usize) < self.cols)
            .then(|| self.index(ni as usize, nj as usize))
    }
}

/// `lon` moved by whole turns to within half a turn of `near`, degrees;
/// unchanged (to the bit) when it already is.
pub fn unwrap_lon(lon: f64, near: f64) -> f64 {
    if (lon - near).abs() <= 180.0 {
        lon
    } else {
        lon + 360.0 * ((near - lon) / 360.0).round()
    }
}

/// A field's longitude range (lo, hi) as the lattice starting at `origin`
/// with `cols` columns `step` apart sees it: a global field is not clipped
/// at all (it wraps), a regional one is moved by the whole turns that put
/// the lattice's middle inside it (a 0..360 field under a lattice laid in
/// -180..180, or the reverse); unchanged when the middle already is.
fn turn_toward(lo: f64, hi: f64, origin: f64, cols: usize, step: f64) -> (f64, f64) {
    if hi - lo >= 359.0 {
        return (f64::NEG_INFINITY, f64::INFINITY);
    }
    let mid = origin + 0.5 * step * cols.saturating_sub(1) as f64;
    if (lo..=hi).contains(&mid) {
        return (lo, hi);
    }
    let shift = 360.0 * ((mid - lo) / 360.0).floor();
    if (lo + shift..=hi + shift).contains(&mid) {
        (lo + shift, hi + shift)
    } else {
        (lo, hi)
    }
}

/// What the search sees: the lattice, which nodes are water, and for every
/// node and move the deepest dive allowed on that edge (or none: a wall).
#[derive(Debug, Clone)]
pub struct RouteGraph {
    /// The lattice.
    pub lattice: Lattice,
    /// Per node: water the glider can dive in (not land, not too shallow).
    pub water: Vec<bool>,
    /// Per node: water depth, m (infinite where the field knows no floor).
    pub water_depth_m: Vec<f64>,
    /// Per node and move (node * moves + move): the deepest dive allowed
    /// on the edge, m; NaN where the edge is blocked.
    edge_cap_m: Vec<f32>,
    /// Per row and move: edge length, m, and track bearing, rad.
    geometry: Vec<(f64, f64)>,
    /// Dive depth limits (min, max), m.
    depth_m: (f64, f64),
    /// Clearance kept above the sea floor, m.
    altitude_m: f64,
    /// No-go zones: walls for the edges and the smoothed legs.
    zones: Arc<Zones>,
}

impl RouteGraph {
    /// Builds the graph: `water_depth_m` per node is `None` for land (or no
    /// field), `Some(f64::INFINITY)` where no floor is known. A node is a
    /// wall when its water minus `altitude_m` is shallower than the least
    /// dive depth `depth_m.0`.
    pub fn new(
        lattice: Lattice,
        water_depth_m: Vec<Option<f64>>,
        depth_m: (f64, f64),
        altitude_m: f64,
    ) -> Self {
        let water: Vec<bool> = water_depth_m
            .iter()
            .map(|d| d.is_some_and(|d| d - altitude_m >= depth_m.0))
            .collect();
        let depths: Vec<f64> = water_depth_m.iter().map(|d| d.unwrap_or(0.0)).collect();
        let nm = lattice.moves.len();
        let mut geometry = Vec::with_capacity(lattice.rows * nm);
        for i in 0..lattice.rows {
            // Lengths vary with latitude only: take them at column 0 (or
            // any column: the lattice is regular in longitude).
            let a = lattice.make_position(lattice.coords_at(i as f64, 0.0).0, lattice.origin.1);
            for &(di, dj) in &lattice.moves {
                let (b0, b1) = lattice.coords_at(i as f64 + di as f64, dj as f64);
                geometry.push(length_and_bearing(&a, &lattice.make_position(b0, b1)));
            }
        }
        let mut g = RouteGraph {
            lattice,
            water,
            water_depth_m: depths,
            edge_cap_m: Vec::new(),
            geometry,
            depth_m,
            altitude_m,
            zones: Arc::default(),
        };
        let caps: Vec<f32> = (0..g.lattice.len())
            .into_par_iter()
            .flat_map_iter(|n| {
                let g = &g;
                (0..nm).map(move |m| {
                    let Some(nb) = g.lattice.neighbour(n, m) else {
                        return f32::NAN;
                    };
                    let (i, j) = g.lattice.ij(n);
                    let (k, l) = g.lattice.ij(nb);
                    g.clear_index_line((i as f64, j as f64), (k as f64, l as f64))
                        .map_or(f32::NAN, |c| c as f32)
                })
            })
            .collect();
        g.edge_cap_m = caps;
        g
    }

    /// The graph with every edge that enters a zone of `zones` or its
    /// buffer a wall, as land is; smoothing's shortcuts keep out too.
    pub fn with_zones(mut self, zones: Arc<Zones>) -> Self {
        if zones.is_empty() {
            return self;
        }
        let nm = self.lattice.moves.len();
        let blocked: Vec<bool> = (0..self.edge_cap_m.len())
            .into_par_iter()
            .map(|e| {
                let (n, m) = (e / nm, e % nm);
                !self.edge_cap_m[e].is_nan()
                    && self.lattice.neighbour(n, m).is_some_and(|nb| {
                        zones
                            .blocking(&self.lattice.position(n), &self.lattice.position(nb))
                            .is_some()
                    })
            })
            .collect();
        for (c, b) in self.edge_cap_m.iter_mut().zip(blocked) {
            if b {
                *c = f32::NAN;
            }
        }
        self.zones = zones;
        self
    }

    /// The deepest dive allowed on the edge from `n` by move `m`, m, or
    /// `None` if the edge is blocked or leaves the lattice.
    #[inline]
    pub fn edge_cap_m(&self, n: usize, m: usize) -> Option<f64> {
        let c = self.edge_cap_m[n * self.lattice.moves.len() + m];
        (!c.is_nan()).then_some(c as f64)
    }

    /// Length, m, and track bearing, rad, of move `m` from node `n`.
    #[inline]
    pub fn edge_geometry(&self, n: usize, m: usize) -> (f64, f64) {
        let (i, _) = self.lattice.ij(n);
        self.geometry[i * self.lattice.moves.len() + m]
    }

    /// The dive cap over water of depth `d`, m, or `None` if too shallow.
    fn cap_for(&self, d: f64) -> Option<f64> {
        let c = (d - self.altitude_m).min(self.depth_m.1);
        (c >= self.depth_m.0).then_some(c)
    }

    /// Whether the straight line between fractional indices `a` and `b`
    /// crosses only water cells (every corner of every cell it touches is
    /// water), and if so the deepest dive allowed along it, m.
    pub fn clear_index_line(&self, a: (f64, f64), b: (f64, f64)) -> Option<f64> {
        let cells = (b.0 - a.0).abs().max((b.1 - a.1).abs());
        let n = (4.0 * cells).ceil().max(1.0) as usize;
        let mut shallowest = f64::INFINITY;
        for k in 0..=n {
            let f = k as f64 / n as f64;
            let p = (a.0 + f * (b.0 - a.0), a.1 + f * (b.1 - a.1));
            shallowest = shallowest.min(self.cell_floor(p)?);
        }
        self.cap_for(shallowest)
    }

    /// Whether the leg between two positions (along the great circle for
    /// lat/lon) crosses only water cells, and the deepest dive allowed, m.
    pub fn clear_between(&self, a: &Position, b: &Position) -> Option<f64> {
        let ia = self.lattice.frac_index(a);
        let ib = self.lattice.frac_index(b);
        let cells = (ib.0 - ia.0).abs().max((ib.1 - ia.1).abs());
        let n = (4.0 * cells).ceil().max(1.0) as usize;
        let mut shallowest = f64::INFINITY;
        for k in 0..=n {
            let p = interpolate(a, b, k as f64 / n as f64);
            shallowest = shallowest.min(self.cell_floor(self.lattice.frac_index(&p))?);
        }
        if self.zones.blocking(a, b).is_some() {
            return None;
        }
        self.cap_for(shallowest)
    }

    /// The shallowest water among the nodes of the cell holding the
    /// fractional index `p` (a point on a cell side needs only that side's
    /// two nodes), or `None` if one of them is a wall or off the lattice.
    fn cell_floor(&self, p: (f64, f64)) -> Option<f64> {
        let span = |x: f64, n: usize| -> Option<(usize, usize)> {
            let r = x.round();
            let (lo, hi) = if (x - r).abs() < 1e-9 {
                (r, r)
            } else {
                (x.floor(), x.ceil())
            };
            (lo >= 0.0 && (hi as usize) < n).then_some((lo as usize, hi as usize))
        };
        let (i0, i1) = span(p.0, self.lattice.rows)?;
        let (j0, j1) = span(p.1, self.lattice.cols)?;
        let mut d = f64::INFINITY;
        for i in [i0, i1] {
            for j in [j0, j1] {
                let n = self.lattice.index(i, j);
                if !self.water[n] {
                    return None;
                }
                d = d.min(self.water_depth_m[n]);
            }
        }
        Some(d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn local(x: f64, y: f64) -> Position {
        Position::Local { x_m: x, y_m: y }
    }

    #[test]
    fn start_and_goal_are_nodes() {
        let l = Lattice::between(
            &local(0.0, 0.0),
            &local(10_000.0, 33_000.0),
            1000.0,
            3000.0,
            16,
            None,
        )
        .unwrap();
        let s = l.node_at(&local(0.0, 0.0)).unwrap();
        let g = l.node_at(&local(10_000.0, 33_000.0)).unwrap();
        assert_eq!(l.ij(s), (3, 3));
        assert_eq!(l.ij(g), (13, 36));
        assert_eq!((l.rows, l.cols), (17, 40));
        assert!(Lattice::between(&local(0.0, 0.0), &local(1.0, 1.0), 1.0, 0.0, 16, None).is_err());
        assert!(
            Lattice::between(&local(0.0, 0.0), &local(1e9, 0.0), 100.0, 0.0, 16, None).is_err()
        );
    }

    #[test]
    fn walls_block_edges_and_diagonal_gaps() {
        let l = Lattice::between(
            &local(0.0, 0.0),
            &local(4000.0, 4000.0),
            1000.0,
            0.0,
            16,
            None,
        )
        .unwrap();
        assert_eq!((l.rows, l.cols), (9, 9));
        // Land at (3, 2) and (2, 3): the diagonal (2,2)->(3,3) slips between them.
        let mut depth = vec![Some(f64::INFINITY); l.len()];
        depth[l.index(3, 2)] = None;
        depth[l.index(2, 3)] = None;
        // Shallow water at (5, 5): 100 m, dives down to 80 m there.
        depth[l.index(5, 5)] = Some(100.0);
        let g = RouteGraph::new(l, depth, (50.0, 1000.0), 20.0);
        let n = g.lattice.index(2, 2);
        let diag = g.lattice.moves.iter().position(|&m| m == (1, 1)).unwrap();
        assert!(g.edge_cap_m(n, diag).is_none());
        let up = g.lattice.moves.iter().position(|&m| m == (1, 0)).unwrap();
        assert!(g.edge_cap_m(n, up).is_none());
        let right = g.lattice.moves.iter().position(|&m| m == (0, 1)).unwrap();
        assert!(g.edge_cap_m(g.lattice.index(5, 4), right).unwrap() == 80.0);
        assert_eq!(g.edge_cap_m(g.lattice.index(0, 0), up), Some(1000.0));
    }
}
