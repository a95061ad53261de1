//! Battery left at sea and how long it lasts: per pack, the amp-hours used
//! (the glider's cumulative counter) against the capacity less a reserve,
//! and the days, dives and km to the reserve at a rate, as the Seaglider
//! basestation projects its mission energy from the fuel gauge.
//!
//! Energy left is amp-hours left times the pack's volts at the latest
//! surfacing (the voltage sags as a pack drains, so this slightly
//! overstates what is left near the end; the reserve covers it).

use super::Fix;
use super::geo::displacement_m;

/// Seconds per day.
const DAY_S: f64 = 86_400.0;

/// One battery pack's fuel gauge at a surfacing.
#[derive(Debug, Clone, PartialEq)]
pub struct PackCounter {
    /// The pack's name as the log names it (`24V`, `10V`).
    pub pack: String,
    /// The pack's volts at the surfacing, V.
    pub volts: f64,
    /// Amp-hours used since the pack was fitted (the log's cumulative
    /// counter), Ah.
    pub used_ah: f64,
    /// The pack's capacity, Ah (`$AH0_*`); `None` when the log gives none
    /// or gives 0 (no such pack, as on single-pack Seagliders).
    pub capacity_ah: Option<f64>,
}

/// What is left of one pack above the reserve.
#[derive(Debug, Clone, PartialEq)]
pub struct PackLeft {
    /// The pack's name.
    pub pack: String,
    /// Capacity, Ah.
    pub capacity_ah: f64,
    /// Used so far, Ah.
    pub used_ah: f64,
    /// Left above the reserve (capacity times 1 - reserve, less the used),
    /// Ah; negative when the reserve is already broached.
    pub left_ah: f64,
    /// `left_ah` at the pack's latest volts, J.
    pub left_j: f64,
    /// Volts at the latest surfacing, V.
    pub volts: f64,
}

/// Per pack with a capacity: what is left above `reserve_fraction` of it.
pub fn packs_left(packs: &[PackCounter], reserve_fraction: f64) -> Vec<PackLeft> {
    packs
        .iter()
        .filter_map(|p| {
            let cap = p.capacity_ah?;
            let left_ah = cap * (1.0 - reserve_fraction) - p.used_ah;
            Some(PackLeft {
                pack: p.pack.clone(),
                capacity_ah: cap,
                used_ah: p.used_ah,
                left_ah,
                left_j: left_ah * p.volts * 3600.0,
                volts: p.volts,
            })
        })
        .collect()
}

/// How long one pack lasts at one rate.
#[derive(Debug, Clone, PartialEq)]
pub struct PackEndurance {
    /// The pack's name.
    pub pack: String,
    /// The rate it is drained at, Ah per day.
    pub ah_per_day: f64,
    /// Days to the reserve (0 when it is reached; infinite at no drain).
    pub days: f64,
    /// Dives to the reserve, at the rate's dive length.
    pub dives: f64,
    /// Ground distance to the reserve, km, at the rate's ground speed.
    pub km: f64,
    /// When the reserve is reached, s since 1970 (`None` at no drain).
    pub end_time_s: Option<f64>,
}

/// The pace a rate is taken at: seconds per dive and ground metres per
/// second, beside the drain of each pack.
#[derive(Debug, Clone, PartialEq)]
pub struct Pace {
    /// Per pack (as [`packs_left`] names them), Ah per second.
    pub ah_per_s: Vec<f64>,
    /// Mean dive (surfacing to surfacing) length, s.
    pub dive_s: f64,
    /// Mean ground speed, m/s.
    pub ground_mps: f64,
}

/// Each pack's endurance at `pace`, from `now_s`.
pub fn endurance(left: &[PackLeft], pace: &Pace, now_s: f64) -> Vec<PackEndurance> {
    left.iter()
        .zip(&pace.ah_per_s)
        .map(|(l, &rate)| {
            let s = if rate > 0.0 {
                (l.left_ah / rate).max(0.0)
            } else {
                f64::INFINITY
            };
            PackEndurance {
                pack: l.pack.clone(),
                ah_per_day: rate * DAY_S,
                days: s / DAY_S,
                dives: if pace.dive_s > 0.0 {
                    s / pace.dive_s
                } else {
                    0.0
                },
                km: s * pace.ground_mps / 1000.0,
                end_time_s: s.is_finite().then_some(now_s + s),
            }
        })
        .collect()
}

/// The pace the glider actually kept over its last `n` dives: each pack's
/// counter difference over the time between the surfacings, the mean dive
/// length, and the ground covered fix to fix. `surfacings` are (surfacing
/// fix, counters) in dive order; `None` with fewer than two, or no time
/// between them. Packs are matched by name with `left`.
pub fn measured_pace(
    surfacings: &[(Fix, &[PackCounter])],
    left: &[PackLeft],
    n: usize,
) -> Option<Pace> {
    let k = surfacings.len().saturating_sub(n.max(1) + 1);
    let window = &surfacings[k..];
    let (first, last) = (window.first()?, window.last()?);
    let span_s = last.0.time_s - first.0.time_s;
    if window.len() < 2 || !(span_s > 0.0) {
        return None;
    }
    let used = |s: &(Fix, &[PackCounter]), pack: &str| {
        s.1.iter().find(|p| p.pack == pack).map(|p| p.used_ah)
    };
    let ah_per_s = left
        .iter()
        .map(|l| match (used(first, &l.pack), used(last, &l.pack)) {
            (Some(a), Some(b)) => ((b - a) / span_s).max(0.0),
            _ => 0.0,
        })
        .collect();
    let ground_m: f64 = window
        .windows(2)
        .map(|w| {
            let (n, e) = displacement_m(&w[0].0, &w[1].0);
            n.hypot(e)
        })
        .sum();
    Some(Pace {
        ah_per_s,
        dive_s: span_s / (window.len() - 1) as f64,
        ground_mps: ground_m / span_s,
    })
}

/// The pace of a plan: its energy over its time shared among the packs as
/// they were drained over the measured pace (evenly without one), taken
/// at each pack's volts; its cycles over its time; its distance over its
/// time.
pub fn plan_pace(
    energy_j: f64,
    time_s: f64,
    cycles: f64,
    distance_m: f64,
    left: &[PackLeft],
    measured: Option<&Pace>,
) -> Option<Pace> {
    if !(time_s > 0.0 && energy_j.is_finite() && energy_j >= 0.0) || left.is_empty() {
        return None;
    }
    let watts = energy_j / time_s;
    // Share of the power per pack, by measured watts.
    let measured_w: Vec<f64> = match measured {
        Some(m) => left
            .iter()
            .zip(&m.ah_per_s)
            .map(|(l, r)| r * l.volts)
            .collect(),
        None => vec![1.0; left.len()],
    };
    let sum: f64 = measured_w.iter().sum();
    let share = |i: usize| {
        if sum > 0.0 {
            measured_w[i] / sum
        } else {
            1.0 / left.len() as f64
        }
    };
    let ah_per_s = left
        .iter()
        .enumerate()
        .map(|(i, l)| {
            if l.volts > 0.0 {
                watts * share(i) / (l.volts * 3600.0)
            } else {
                0.0
            }
        })
        .collect();
    Some(Pace {
        ah_per_s,
        dive_s: if cycles > 0.0 { time_s / cycles } else { 0.0 },
        ground_mps: distance_m / time_s,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pack(used_ah: f64) -> PackCounter {
        PackCounter {
            pack: "24V".into(),
            volts: 12.0,
            used_ah,
            capacity_ah: Some(100.0),
        }
    }

    #[test]
    fn left_and_days_by_hand() {
        let left = packs_left(&[pack(30.0)], 0.1);
        // 100 * 0.9 - 30 = 60 Ah, at 12 V = 2.592 MJ.
        assert_eq!(left[0].left_ah, 60.0);
        assert!((left[0].left_j - 60.0 * 12.0 * 3600.0).abs() < 1e-6);
        let a = Fix {
            time_s: 0.0,
            lat_deg: 70.0,
            lon_deg: 8.0,
        };
        let b = Fix {
            time_s: DAY_S,
            lat_deg: 70.0 + 1.0 / 60.0,
            ..a
        };
        let (p0, p1) = ([pack(28.0)], [pack(30.0)]);
        let s = [(a, &p0[..]), (b, &p1[..])];
        let pace = measured_pace(&s, &left, 5).unwrap();
        // 2 Ah a day: 60 Ah last 30 days, 30 dives of a day, 1853 m a day.
        let e = endurance(&left, &pace, DAY_S);
        assert!((e[0].days - 30.0).abs() < 1e-9, "{:?}", e[0]);
        assert!((e[0].dives - 30.0).abs() < 1e-9);
        assert!((e[0].km - 30.0 * 1.85325).abs() < 0.01, "{}", e[0].km);
        assert_eq!(e[0].end_time_s, Some(31.0 * DAY_S));
        // A plan at 1 W on one pack: 2.592 MJ last 30 days.
        let p = plan_pace(86_400.0, 86_400.0, 4.0, 10_000.0, &left, Some(&pace)).unwrap();
        let e = endurance(&left, &p, 0.0);
        assert!((e[0].days - 30.0).abs() < 1e-9, "{:?}", e[0]);
        assert!((e[0].dives - 120.0).abs() < 1e-9);
        assert!((e[0].km - 300.0).abs() < 1e-9);
    }
}
