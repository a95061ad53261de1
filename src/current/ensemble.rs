//! Ensembles: a current source of several members (the members of one
//! ensemble forecast, or several models' forecasts side by side), each a
//! whole ocean, with weights. Planning asks every member for its cost and
//! combines the costs; the members' currents are never averaged into the
//! plan. Their weighted mean field ([`Ensemble::mean_ocean`]) exists only
//! for the comparison pilots ask for ("the plan of the mean field") and
//! for maps.

use std::sync::Arc;

use super::{
    Current, CurrentField, CurrentGrid, DepthProfile, FieldSeries, Frame, LocalCurrent, Ocean,
    Probe,
};

/// Why a set of members is not an ensemble.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EnsembleError {
    /// No member at all.
    #[error("an ensemble needs at least one member")]
    Empty,
    /// A weight that is not a finite number > 0.
    #[error("member {member}: weight must be a finite number > 0, got {weight}")]
    Weight {
        /// The member's name.
        member: String,
        /// The weight given.
        weight: f64,
    },
    /// Two members of one name (names are how results refer to members).
    #[error("member name {name:?} is used twice")]
    DuplicateName {
        /// The name.
        name: String,
    },
    /// Gridded members in different horizontal frames (lat/lon and x/y).
    #[error(
        "member {member}: its grid is in another frame (lat/lon vs x_m/y_m) than member {first}"
    )]
    Frame {
        /// The member whose grid differs.
        member: String,
        /// The first gridded member.
        first: String,
    },
}

/// Most memory the members' fields may hold together, bytes (the members'
/// node currents have their own cap, `plan::route::ensemble`): a mission
/// listing a large forecast a thousand times is refused as its members
/// are read, not when memory runs out.
pub const MAX_MEMBER_FIELD_BYTES: usize = 4 << 30;

/// The memory a field's depth profiles hold, bytes: per profile its five
/// vectors' headers and 40 bytes per depth knot (depth, north, east and
/// their two integrals).
pub fn field_bytes(f: &CurrentField) -> usize {
    let profile = |p: &DepthProfile| 5 * 24 + 40 * p.depths_m().len();
    match f {
        CurrentField::Uniform(_) => 0,
        CurrentField::Profile(p) => profile(p),
        CurrentField::Grid(g) => g
            .nodes
            .iter()
            .map(profile)
            .sum::<usize>()
            .saturating_add(g.land.len()),
        CurrentField::Series(s) => s
            .steps()
            .iter()
            .map(field_bytes)
            .fold(0, usize::saturating_add),
    }
}

/// One member: a name (for reports), its weight (the members' weights sum
/// to 1) and its whole ocean (field, floor, clearance).
#[derive(Debug, Clone, PartialEq)]
pub struct Member {
    /// Name: the file, the model or `member <k>`.
    pub name: String,
    /// Weight, > 0; an ensemble's weights sum to 1.
    pub weight: f64,
    /// The member's water.
    pub ocean: Arc<Ocean>,
}

/// Members in the order given, weights normalised to sum to 1.
#[derive(Debug, Clone, PartialEq)]
pub struct Ensemble {
    members: Vec<Member>,
}

impl Ensemble {
    /// Builds an ensemble of `(name, weight, ocean)`: at least one member,
    /// every weight finite and > 0 (scaled so that they sum to 1), names
    /// distinct, gridded members all in one frame.
    pub fn new(members: Vec<(String, f64, Ocean)>) -> Result<Self, EnsembleError> {
        if members.is_empty() {
            return Err(EnsembleError::Empty);
        }
        let mut first_grid: Option<(&str, Frame)> = None;
        for (k, (name, weight, ocean)) in members.iter().enumerate() {
            if !(weight.is_finite() && *weight > 0.0) {
                return Err(EnsembleError::Weight {
                    member: name.clone(),
                    weight: *weight,
                });
            }
            if members[..k].iter().any(|m| &m.0 == name) {
                return Err(EnsembleError::DuplicateName { name: name.clone() });
            }
            if let Some(g) = ocean.field.grid() {
                match first_grid {
                    None => first_grid = Some((name, g.frame)),
                    Some((first, frame)) if frame != g.frame => {
                        return Err(EnsembleError::Frame {
                            member: name.clone(),
                            first: first.to_string(),
                        });
                    }
                    Some(_) => {}
                }
            }
        }
        let total: f64 = members.iter().map(|m| m.1).sum();
        Ok(Ensemble {
            members: members
                .into_iter()
                .map(|(name, weight, ocean)| Member {
                    name,
                    weight: weight / total,
                    ocean: Arc::new(ocean),
                })
                .collect(),
        })
    }

    /// The members, in the order given.
    pub fn members(&self) -> &[Member] {
        &self.members
    }

    /// How many members.
    pub fn len(&self) -> usize {
        self.members.len()
    }

    /// Never true (an ensemble has a member); for the `len` convention.
    pub fn is_empty(&self) -> bool {
        self.members.is_empty()
    }

    /// The members' weighted mean current as one ocean (with the first
    /// member's floor and clearance). Steady uniform or profile members
    /// give a profile on the union of their depth knots. Otherwise the
    /// mean lives on the first gridded member's grid: at each of its nodes
    /// and at every moment any member has, the weighted mean of the members
    /// that have water there (weights rescaled over them), on the union of
    /// their depth knots. It is exact at those nodes, depths and moments
    /// and linear between them as each member is; between nodes it is
    /// exact where members share the grid (one file's members) and an
    /// interpolation of the nodes' means otherwise. A node no member has
    /// water at is land.
    pub fn mean_ocean(&self) -> Ocean {
        let first = &self.members[0].ocean;
        let floor = self.members.iter().find_map(|m| m.ocean.floor.clone());
        let field = match self.members.iter().find_map(|m| m.ocean.field.grid()) {
            Some(g) => self.mean_on_grid(g),
            None => self.mean_steady(),
        };
        Ocean {
            field,
            floor,
            altitude_m: first.altitude_m,
        }
    }

    /// Uniform and profile members: their mean profile (uniform if all are).
    fn mean_steady(&self) -> CurrentField {
        let locals: Vec<(f64, LocalCurrent)> = self
            .members
            .iter()
            .filter_map(|m| m.ocean.field.local(0.0, 0.0).map(|l| (m.weight, l)))
            .collect();
        if locals
            .iter()
            .all(|(_, l)| matches!(l, LocalCurrent::Uniform(_)))
        {
            return CurrentField::Uniform(weighted_at(&locals, 0.0, 0.0));
        }
        CurrentField::Profile(mean_profile(&locals, 0.0))
    }

    /// The mean on `grid`'s nodes at every member's moments.
    fn mean_on_grid(&self, grid: &CurrentGrid) -> CurrentField {
        let times = self.moments_s();
        let n = grid.axis0.len() * grid.axis1.len();
        let mut steps: Vec<Vec<DepthProfile>> = vec![Vec::with_capacity(n); times.len().max(1)];
        let mut land = vec![false; n];
        for (k, is_land) in land.iter_mut().enumerate() {
            let (i, j) = (k / grid.axis1.len(), k % grid.axis1.len());
            let (a0, a1) = (grid.axis0[i], grid.axis1[j]);
            let mut locals: Vec<(f64, LocalCurrent)> = Vec::with_capacity(self.members.len());
            for m in &self.members {
                if let Probe::Water(l) | Probe::Coast(l) = m.ocean.field.probe(a0, a1) {
                    locals.push((m.weight, l));
                }
            }
            let total: f64 = locals.iter().map(|p| p.0).sum();
            *is_land = locals.is_empty() || grid.is_land(k);
            for p in &mut locals {
                p.0 /= total;
            }
            for (s, step) in steps.iter_mut().enumerate() {
                let t = times.get(s).copied().unwrap_or(0.0);
                step.push(if *is_land {
                    still_profile()
                } else {
                    mean_profile(&locals, t)
                });
            }
        }
        let any_land = land.iter().any(|&l| l);
        let mut grids = steps.into_iter().map(|nodes| {
            CurrentField::Grid(CurrentGrid {
                frame: grid.frame,
                axis0: grid.axis0.clone(),
                axis1: grid.axis1.clone(),
                nodes,
                land: if any_land { land.clone() } else { Vec::new() },
            })
        });
        if times.len() <= 1 {
            return grids.next().expect("one step");
        }
        let steps: Vec<CurrentField> = grids.collect();
        // The moments are distinct, sorted and finite, and no step is a
        // series, so the series is well formed.
        CurrentField::Series(FieldSeries::new(times, steps, "ensemble mean").expect("valid series"))
    }

    /// Every member's moments, sorted, without repeats, s since 1970 UTC.
    fn moments_s(&self) -> Vec<f64> {
        let mut t: Vec<f64> = self
            .members
            .iter()
            .filter_map(|m| match &m.ocean.field {
                CurrentField::Series(s) => Some(s.times_s().to_vec()),
                _ => None,
            })
            .flatten()
            .collect();
        t.sort_by(f64::total_cmp);
        t.dedup();
        t
    }
}

/// A profile of still water (what land nodes hold; never read).
fn still_profile() -> DepthProfile {
    DepthProfile::new(vec![0.0], vec![0.0], vec![0.0], "ensemble mean").expect("valid profile")
}

/// The depth knots of a local current, sorted, without repeats.
fn knots(l: &LocalCurrent, out: &mut Vec<f64>) {
    match l {
        LocalCurrent::Uniform(_) => out.push(0.0),
        LocalCurrent::Blend(parts) => {
            for (_, p) in parts {
                out.extend_from_slice(p.depths_m());
            }
        }
        LocalCurrent::Timed(t) => {
            for s in &t.steps {
                knots(s, out);
            }
        }
    }
}

/// The weighted sum of the locals' currents at `depth_m`, `time_s`.
fn weighted_at(locals: &[(f64, LocalCurrent)], depth_m: f64, time_s: f64) -> Current {
    locals.iter().fold(Current::default(), |a, (w, l)| {
        let c = l.at(depth_m, time_s);
        Current {
            north_mps: a.north_mps + w * c.north_mps,
            east_mps: a.east_mps + w * c.east_mps,
        }
    })
}

/// The weighted mean of the locals at `time_s` as one profile on the union
/// of their knots: each is linear between its own knots and constant
/// outside them, so the mean is exactly linear between the union's.
fn mean_profile(locals: &[(f64, LocalCurrent)], time_s: f64) -> DepthProfile {
    let mut depth_m = Vec::new();
    for (_, l) in locals {
        knots(l, &mut depth_m);
    }
    depth_m.sort_by(f64::total_cmp);
    depth_m.dedup();
    let (north, east): (Vec<f64>, Vec<f64>) = depth_m
        .iter()
        .map(|&z| {
            let c = weighted_at(locals, z, time_s);
            (c.north_mps, c.east_mps)
        })
        .unzip();
    // Knots come from valid profiles (finite, >= 0) and are now distinct
    // and sorted; the values are weighted sums of finite currents.
    DepthProfile::new(depth_m, north, east, "ensemble mean").expect("valid profile")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn uniform(n: f64, e: f64) -> Ocean {
        Ocean::of_field(CurrentField::Uniform(Current {
            north_mps: n,
            east_mps: e,
        }))
    }

    fn grid(v: f64) -> CurrentField {
        let p =
            |x: f64| DepthProfile::new(vec![0.0, 100.0], vec![x, 0.0], vec![0.0, -x], "g").unwrap();
        CurrentField::Grid(CurrentGrid {
            frame: Frame::LatLon,
            axis0: vec![0.0, 1.0],
            axis1: vec![0.0, 1.0],
            nodes: vec![p(v), p(2.0 * v), p(3.0 * v), p(4.0 * v)],
            land: Vec::new(),
        })
    }

    #[test]
    fn weights_normalised_and_checked() {
        let e = Ensemble::new(vec![
            ("a".into(), 1.0, uniform(0.1, 0.0)),
            ("b".into(), 3.0, uniform(0.5, -0.2)),
        ])
        .unwrap();
        assert_eq!(e.len(), 2);
        assert_eq!(e.members()[0].weight, 0.25);
        assert_eq!(e.members()[1].weight, 0.75);
        // 0.25 * 0.1 + 0.75 * 0.5 = 0.4; 0.75 * -0.2 = -0.15.
        let CurrentField::Uniform(c) = e.mean_ocean().field else {
            panic!("uniform members give a uniform mean")
        };
        assert!((c.north_mps - 0.4).abs() < 1e-15);
        assert!((c.east_mps + 0.15).abs() < 1e-15);
        for w in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let err = Ensemble::new(vec![("a".into(), w, uniform(0.0, 0.0))]).unwrap_err();
            assert!(matches!(err, EnsembleError::Weight { .. }), "{w}");
        }
        assert_eq!(Ensemble::new(vec![]).unwrap_err(), EnsembleError::Empty);
        let dup = Ensemble::new(vec![
            ("a".into(), 1.0, uniform(0.0, 0.0)),
            ("a".into(), 1.0, uniform(0.0, 0.0)),
        ]);
        assert!(matches!(dup, Err(EnsembleError::DuplicateName { .. })));
    }

    #[test]
    fn mean_of_gridded_series_is_exact_at_nodes_depths_and_moments() {
        let a = CurrentField::Series(
            FieldSeries::new(vec![0.0, 100.0], vec![grid(0.1), grid(0.3)], "a").unwrap(),
        );
        let b = grid(-0.2);
        let e = Ensemble::new(vec![
            ("a".into(), 1.0, Ocean::of_field(a.clone())),
            ("b".into(), 1.0, Ocean::of_field(b.clone())),
        ])
        .unwrap();
        let mean = e.mean_ocean().field;
        assert_eq!(mean.time_range_s(), Some((0.0, 100.0)));
        for (a0, a1) in [(0.0, 0.0), (1.0, 1.0), (0.5, 0.25)] {
            for t in [0.0, 40.0, 100.0] {
                for z in [0.0, 30.0, 100.0, 400.0] {
                    let got = mean.local(a0, a1).unwrap().at(z, t);
                    let ca = a.local(a0, a1).unwrap().at(z, t);
                    let cb = b.local(a0, a1).unwrap().at(z, t);
                    // Members share the grid: exact everywhere.
                    assert!((got.north_mps - 0.5 * (ca.north_mps + cb.north_mps)).abs() < 1e-12);
                    assert!((got.east_mps - 0.5 * (ca.east_mps + cb.east_mps)).abs() < 1e-12);
                }
            }
        }
    }

    #[test]
    fn frames_must_agree() {
        let CurrentField::Grid(mut g) = grid(0.1) else {
            unreachable!()
        };
        g.frame = Frame::Local;
        let err = Ensemble::new(vec![
            ("a".into(), 1.0, Ocean::of_field(grid(0.1))),
            ("b".into(), 1.0, Ocean::of_field(CurrentField::Grid(g))),
        ])
        .unwrap_err();
        assert!(matches!(err, EnsembleError::Frame { .. }));
    }
}
