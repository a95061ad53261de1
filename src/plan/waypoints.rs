//! The waypoints of a plan and their labels, shared by the plan outputs
//! (io) and the maps and reports drawn from them (render).

use crate::plan::{Plan, Position};

/// The waypoints of a plan, in order.
pub fn waypoints(plan: &Plan) -> Vec<Position> {
    let mut w: Vec<Position> = plan.legs.iter().map(|l| l.leg.start).collect();
    if let Some(l) = plan.legs.last() {
        w.push(l.leg.end);
    }
    w
}

/// A waypoint's label: its name, or its number from 1.
pub fn waypoint_label(names: &[String], i: usize) -> String {
    match names.get(i) {
        Some(n) if !n.trim().is_empty() => n.clone(),
        _ => format!("{}", i + 1),
    }
}
