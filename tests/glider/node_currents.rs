//! The route's node currents (issue 24's 50-member bench samples them at
//! every node of every member): the gridded fields' fast sampling
//! (`RouteField::node_dacs` without building the local current) gives the
//! general path's values bit for bit — water, coasts a floor makes water,
//! land, outside the grid, nodes on different depth axes, single-depth
//! nodes, a later step with land the first has not — and the strongest
//! current per level equals the full `hypot` fold.

use glider_plan::current::{
    Current, CurrentField, CurrentGrid, DepthProfile, FieldSeries, Frame, LocalCurrent, SeaFloor,
};
use glider_plan::plan::Position;
use glider_plan::plan::route::{Lattice, NodeCurrents, OceanView, RouteField};

/// A field seen only through `local` and `time_steps_s`: the general path.
struct Plain<'a>(OceanView<'a>);

impl RouteField for Plain<'_> {
    fn local(&self, pos: &Position) -> Option<LocalCurrent> {
        self.0.local(pos)
    }
    fn time_steps_s(&self) -> Vec<f64> {
        self.0.time_steps_s()
    }
}

const N: usize = 9;
const STEP_M: f64 = 10_000.0;

/// Step `t` of a 9 x 9 grid (10 km): profiles on 0/150/400/900 m, a block
/// on 0/300/800 m (different axis), a block with one depth only, land in
/// one corner (and, from step 2 on, one more land node).
fn grid(t: usize) -> CurrentField {
    let axis: Vec<f64> = (0..N).map(|i| i as f64 * STEP_M).collect();
    let mut nodes = Vec::new();
    let mut land = Vec::new();
    for i in 0..N {
        for j in 0..N {
            let v = 0.1 + 0.03 * i as f64 - 0.02 * j as f64 + 0.05 * t as f64;
            let u = -0.07 + 0.011 * (i * j) as f64 / 3.0 - 0.01 * t as f64;
            let depths = if i >= 6 && j <= 2 {
                vec![0.0]
            } else if (3..=4).contains(&i) && (5..=6).contains(&j) {
                vec![0.0, 300.0, 800.0]
            } else {
                vec![0.0, 150.0, 400.0, 900.0]
            };
            let decay: Vec<f64> = depths.iter().map(|d: &f64| (-d / 500.0).exp()).collect();
            nodes.push(
                DepthProfile::new(
                    depths.clone(),
                    decay.iter().map(|w| v * w).collect(),
                    decay.iter().map(|w| u * w + 0.01).collect(),
                    "t",
                )
                .unwrap(),
            );
            land.push((i <= 1 && j <= 1) || (t >= 2 && i == 5 && j == 2));
        }
    }
    CurrentField::Grid(CurrentGrid {
        frame: Frame::Local,
        axis0: axis.clone(),
        axis1: axis,
        nodes,
        land,
    })
}

/// Water everywhere but the current grid's land corner (so coasts the
/// current calls land are water by the floor), 600 m deep.
fn floor() -> SeaFloor {
    let axis: Vec<f64> = (0..N).map(|i| i as f64 * STEP_M).collect();
    let depth = (0..N * N)
        .map(|k| if k == 0 { f64::NAN } else { 600.0 })
        .collect();
    SeaFloor::new(Frame::Local, axis.clone(), axis, depth, "floor").unwrap()
}

/// Every node's every level at every step and between steps, as bits.
fn bits(c: &NodeCurrents, nodes: usize) -> Vec<u64> {
    let t = &c.times_s;
    let mut moments = t.clone();
    moments.extend(t.windows(2).map(|w| 0.3 * w[0] + 0.7 * w[1]));
    let mut out = Vec::new();
    for n in 0..nodes {
        for k in 0..c.depths_m.len() {
            for &s in &moments {
                let v = c.at(n, k, s);
                out.push(v.north_mps.to_bits());
                out.push(v.east_mps.to_bits());
            }
        }
    }
    out
}

fn check(field: &CurrentField, floor: Option<&SeaFloor>) -> (usize, usize) {
    let view = OceanView {
        field,
        floor,
        altitude_m: 20.0,
    };
    // A lattice reaching 10 km past the grid on every side.
    let (a, b) = (
        Position::Local {
            x_m: 5_000.0,
            y_m: 5_000.0,
        },
        Position::Local {
            x_m: 75_000.0,
            y_m: 75_000.0,
        },
    );
    let lat = Lattice::between(&a, &b, 2_500.0, 15_000.0, 16, None).unwrap();
    let water = vec![true; lat.len()];
    let levels = [0.0, 50.0, 150.0, 275.0, 400.0, 650.0, 900.0, 1000.0];
    let fast = NodeCurrents::new(&view, &lat, &water, &levels).unwrap();
    let plain = NodeCurrents::new(&Plain(view), &lat, &water, &levels).unwrap();
    assert_eq!(fast.times_s, plain.times_s);
    assert_eq!(bits(&fast, lat.len()), bits(&plain, lat.len()));
    let speeds = |c: &NodeCurrents| c.max_speed_mps.iter().map(|v| v.to_bits()).collect();
    let (f, p): (Vec<u64>, Vec<u64>) = (speeds(&fast), speeds(&plain));
    assert_eq!(f, p);
    // The strongest current per level: the full fold of `hypot`.
    for (k, &m) in fast.max_speed_mps.iter().enumerate() {
        let full = (0..lat.len())
            .flat_map(|n| fast.times_s.iter().map(move |&t| (n, t)))
            .map(|(n, t)| {
                let c = fast.at(n, k, t);
                c.north_mps.hypot(c.east_mps)
            })
            .fold(0.0f64, f64::max);
        assert_eq!(m.to_bits(), full.to_bits(), "level {k}");
        assert!(m > 0.05, "level {k}: {m}");
    }
    // Nodes with a current and nodes without (outside, land).
    let t0 = fast.times_s[0];
    let moving = (0..lat.len())
        .filter(|&n| fast.at(n, 1, t0) != Current::default())
        .count();
    (moving, lat.len() - moving)
}

#[test]
fn fast_node_currents_equal_the_general_path_bit_for_bit() {
    let series = CurrentField::Series(
        FieldSeries::new(
            vec![0.0, 86_400.0, 172_800.0],
            (0..3).map(grid).collect(),
            "s",
        )
        .unwrap(),
    );
    let steady = grid(0);
    // 41 x 41 nodes (2.5 km from 10 km before the grid to 10 km past
    // it), of which the grid covers 33 x 33 (a few of them land).
    for (field, floor) in [
        (&series, None),
        (&series, Some(floor())),
        (&steady, None),
        (&steady, Some(floor())),
    ] {
        let (moving, still) = check(field, floor.as_ref());
        assert!(moving > 1000 && still > 590, "{moving} {still}");
    }
    // A hand check at a grid node in water (x = 40 km, y = 20 km, step 0,
    // 275 m): the profile's own depth average, in single precision.
    let g = match &steady {
        CurrentField::Grid(g) => g,
        _ => unreachable!(),
    };
    let d = g.nodes[4 * N + 2].depth_average(275.0);
    let view = OceanView {
        field: &steady,
        floor: None,
        altitude_m: 20.0,
    };
    let lat = Lattice::between(
        &Position::Local { x_m: 0.0, y_m: 0.0 },
        &Position::Local {
            x_m: 80_000.0,
            y_m: 80_000.0,
        },
        10_000.0,
        0.0,
        16,
        None,
    )
    .unwrap();
    let n = lat
        .node_at(&Position::Local {
            x_m: 40_000.0,
            y_m: 20_000.0,
        })
        .unwrap();
    let c = NodeCurrents::new(&view, &lat, &vec![true; lat.len()], &[275.0]).unwrap();
    let v = c.at(n, 0, 0.0);
    assert_eq!(v.north_mps, d.north_mps as f32 as f64);
    assert_eq!(v.east_mps, d.east_mps as f32 as f64);
    assert!(v.north_mps.abs() > 0.05);
}
