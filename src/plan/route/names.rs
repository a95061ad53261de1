//! Names and arrival radii through a route: the routed legs keep the
//! mission's waypoint names and radii, the turning points a route adds are
//! named from the mission waypoint they follow (`West+1`, `West+2`, ...),
//! and no waypoint's arrival radius exceeds half of the leg after it (a
//! glider that counts a turning point reached too early cuts the corner
//! the route turned there for, e.g. round a shallow bank).

use crate::plan::{Leg, WaypointTag};

/// The tag of mission waypoint `i` (the first leg's start, then each
/// leg's end), or `WP<i>` with no radius where the legs do not reach it.
pub fn mission_tag(legs: &[Leg], i: usize) -> WaypointTag {
    let tag = if i == 0 {
        legs.first().map(|l| l.from.clone())
    } else {
        legs.get(i - 1).map(|l| l.to.clone())
    };
    match tag {
        Some(t) if !t.name.is_empty() => t,
        Some(t) => WaypointTag {
            name: format!("WP{i}"),
            ..t
        },
        None => WaypointTag {
            name: format!("WP{i}"),
            radius_m: None,
        },
    }
}

/// The name of the `j`-th (1-based) turning point a route added after the
/// waypoint named `after`.
pub fn turning_point_name(after: &str, j: usize) -> String {
    format!("{after}+{j}")
}

/// Tags the routed `legs` in place: `of[k]` is the mission waypoint the
/// routed waypoint k is (`None`: a turning point the route added), `tags`
/// the mission's tags per mission waypoint. Then caps every radius at half
/// of the leg after it; returns a warning per radius of the mission's it
/// lowered.
pub fn tag_routed(legs: &mut [Leg], of: &[Option<usize>], tags: &[WaypointTag]) -> Vec<String> {
    let mut names: Vec<WaypointTag> = Vec::with_capacity(of.len());
    let (mut last, mut j) = (WaypointTag::default(), 0);
    for o in of {
        match o.and_then(|k| tags.get(k)) {
            Some(t) => {
                last = t.clone();
                j = 0;
                names.push(t.clone());
            }
            None => {
                j += 1;
                names.push(WaypointTag {
                    name: turning_point_name(&last.name, j),
                    radius_m: None,
                });
            }
        }
    }
    let mut warnings = Vec::new();
    for (tag, next) in names.iter_mut().zip(legs.iter()) {
        let half = 0.5 * next.length_m;
        if let Some(r) = tag.radius_m
            && r > half
        {
            warnings.push(format!(
                "waypoint {}: its arrival radius {r:.0} m is more than half of the {:.0} m leg after it; lowered to {half:.0} m so the glider cannot skip the turn",
                tag.name, next.length_m
            ));
            tag.radius_m = Some(half);
        }
    }
    for (k, leg) in legs.iter_mut().enumerate() {
        if let (Some(a), Some(b)) = (names.get(k), names.get(k + 1)) {
            leg.from = a.clone();
            leg.to = b.clone();
        }
    }
    warnings
}
