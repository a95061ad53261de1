//! A dive as flown, in the model's terms: its work cycles (a descent and an
//! ascent each, split at the depth's turning points), each phase's time,
//! vertical speed, mean |gamma| and dead-reckoned velocity through the
//! water, and the surface time around them.

use super::dac::DacEstimate;
use super::{Current, Dive, DiveSkip};

/// One phase of a flown cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlownPhase {
    /// Time from turning point to turning point, s.
    pub duration_s: f64,
    /// Vertical distance covered, m.
    pub depth_change_m: f64,
    /// Mean |gamma| over the gliding records, time-weighted, degrees.
    pub gamma_abs_deg: f64,
    /// Mean horizontal velocity through the water (dead reckoning), m/s.
    pub water: Current,
}

impl FlownPhase {
    /// Mean vertical speed, m/s.
    pub fn vertical_speed_mps(&self) -> f64 {
        self.depth_change_m / self.duration_s
    }

    /// Speed through the water that flies this phase in its time at its
    /// angle: V_r = w / sin|gamma|, m/s.
    pub fn water_speed_mps(&self) -> f64 {
        self.vertical_speed_mps() / self.gamma_abs_deg.to_radians().sin()
    }

    /// Speed over ground with current `dac`: the water velocity plus the
    /// current, with the vertical speed, m/s (the paper's "without DAC" V_r).
    pub fn ground_speed_mps(&self, dac: Current) -> f64 {
        let n = self.water.north_mps + dac.north_mps;
        let e = self.water.east_mps + dac.east_mps;
        let w = self.vertical_speed_mps();
        (n * n + e * e + w * w).sqrt()
    }
}

/// One work cycle: down to a turning point and back up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlownCycle {
    /// Cycle depth for the model: the mean of the two phases' excursions, m.
    pub depth_m: f64,
    /// Deepest depth reached, m.
    pub max_depth_m: f64,
    /// The descent.
    pub descent: FlownPhase,
    /// The ascent.
    pub ascent: FlownPhase,
}

/// A dive in the model's terms.
#[derive(Debug, Clone, PartialEq)]
pub struct FlownDive {
    /// Dive number.
    pub id: u32,
    /// Its cycles (one for a Seaglider dive, several yos for a shallow Slocum segment).
    pub cycles: Vec<FlownCycle>,
    /// Time of the energy interval not spent in a cycle, s (the model's t_add).
    pub surface_time_s: f64,
    /// Communication time, s (the model's t_com).
    pub comms_time_s: f64,
    /// The DAC used for "without DAC" ground speeds.
    pub dac: Current,
}

/// Turning points of the depth record with hysteresis `h_m`: indices of
/// alternating tops and bottoms, starting and ending with a top.
fn turning_points(depth: &[f64], h_m: f64) -> Vec<usize> {
    let mut pts = vec![0];
    let mut descending = true;
    let mut ext = 0usize;
    for (i, &z) in depth.iter().enumerate() {
        if descending {
            if z > depth[ext] {
                ext = i;
            } else if z < depth[ext] - h_m {
                pts.push(ext);
                descending = false;
                ext = i;
            }
        } else if z < depth[ext] {
            ext = i;
        } else if z > depth[ext] + h_m {
            pts.push(ext);
            descending = true;
            ext = i;
        }
    }
    let last = depth.len() - 1;
    if descending && ext != last {
        // Ended on the way up from a bottom shallower than the hysteresis.
        pts.push(ext);
    }
    if *pts.last().unwrap_or(&0) != last {
        pts.push(last);
    }
    pts
}

fn phase(est: &DacEstimate, times: &[f64], depth: &[f64], a: usize, b: usize) -> FlownPhase {
    let (t0, t1) = (times[a], times[b]);
    let (mut g, mut gt, mut n, mut e) = (0.0, 0.0, 0.0, 0.0);
    for s in &est.steps {
        if s.t0_s >= t0 && s.t1_s <= t1 {
            let dt = s.t1_s - s.t0_s;
            if let Some(gamma) = s.gamma_rad {
                g += gamma.abs() * dt;
                gt += dt;
            }
            n += s.water.north_mps * dt;
            e += s.water.east_mps * dt;
        }
    }
    let dur = t1 - t0;
    FlownPhase {
        duration_s: dur,
        depth_change_m: (depth[b] - depth[a]).abs(),
        gamma_abs_deg: if gt > 0.0 {
            (g / gt).to_degrees()
        } else {
            f64::NAN
        },
        water: Current {
            north_mps: n / dur,
            east_mps: e / dur,
        },
    }
}

/// The dive as flown; `Err(reason)` when it has no usable cycle.
pub fn flown_dive(dive: &Dive, est: &DacEstimate) -> Result<FlownDive, DiveSkip> {
    let times: Vec<f64> = dive.samples.iter().map(|s| s.time_s).collect();
    let depth: Vec<f64> = dive.samples.iter().map(|s| s.depth_m).collect();
    let max = depth.iter().cloned().fold(f64::MIN, f64::max);
    let min = depth.iter().cloned().fold(f64::MAX, f64::min);
    if !(max - min > 2.0) {
        return Err(DiveSkip::NoDepthRange {
            range_m: (max - min).max(0.0),
        });
    }
    // A turn must undo a fifth of the dive's depth range (at least 3 m) to
    // count: wave and pump noise at a turning point is not a yo.
    let pts = turning_points(&depth, (0.2 * (max - min)).max(3.0));
    let mut cycles = Vec::new();
    let mut k = 0;
    // Complete (top, bottom, top) triples only.
    while k + 2 < pts.len() {
        let (top, bot, next) = (pts[k], pts[k + 1], pts[k + 2]);
        let descent = phase(est, &times, &depth, top, bot);
        let ascent = phase(est, &times, &depth, bot, next);
        for (name, p) in [("descent", &descent), ("ascent", &ascent)] {
            if !p.gamma_abs_deg.is_finite() {
                return Err(DiveSkip::NoGlidingRecord {
                    cycle: cycles.len() + 1,
                    phase: name,
                });
            }
            if !(p.duration_s > 0.0 && p.depth_change_m > 0.0) {
                return Err(DiveSkip::NoDepthCovered {
                    cycle: cycles.len() + 1,
                    phase: name,
                });
            }
        }
        cycles.push(FlownCycle {
            depth_m: 0.5 * (descent.depth_change_m + ascent.depth_change_m),
            max_depth_m: depth[bot],
            descent,
            ascent,
        });
        k += 2;
    }
    if cycles.is_empty() {
        return Err(DiveSkip::NoCycle);
    }
    let nav: f64 = cycles
        .iter()
        .map(|c| c.descent.duration_s + c.ascent.duration_s)
        .sum();
    let span = dive
        .energy
        .map(|e| e.span_s)
        .unwrap_or(dive.end_fix.time_s - dive.start_fix.time_s);
    Ok(FlownDive {
        id: dive.id,
        cycles,
        surface_time_s: (span - nav).max(0.0),
        comms_time_s: dive.comms_time_s,
        dac: est.dac,
    })
}

#[cfg(test)]
mod tests {
    use super::turning_points;

    #[test]
    fn finds_yos_with_hysteresis() {
        // Surface, 40 m, 5 m (with a 1 m wiggle), 40 m, surface.
        let z = [
            0.0, 20.0, 40.0, 39.0, 20.0, 5.0, 6.0, 5.5, 20.0, 40.0, 20.0, 0.0,
        ];
        assert_eq!(turning_points(&z, 8.0), vec![0, 2, 5, 9, 11]);
        // One dive: top, bottom, top.
        let z = [0.0, 100.0, 300.0, 150.0, 1.0];
        assert_eq!(turning_points(&z, 60.0), vec![0, 2, 4]);
    }
}
