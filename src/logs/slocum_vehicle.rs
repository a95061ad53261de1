//! A Slocum's own numbers from its flight and science logs, for a vehicle
//! made from them (`vehicle from-slocum`): the buoyancy pump's power and
//! flow from its moves (`m_is_ballast_pump_moving`, `m_ballast_pumped`) and
//! the coulomb counter's rise over each move, the pitch motor from
//! `m_pitch_energy`, the hotel load from the counter between moves, the
//! science sensors' on-time from the science file's updates, and the
//! battery's capacity (`f_coulomb_battery_capacity`). Decoding the files is
//! `io::logs::dbd`'s job; this module sees numbers.
//!
//! The rules are those of the `slocum-g2` fit (docs/vehicles.md): a move
//! runs from its first flagged record to the first unflagged one; its
//! electrical energy is the counter (`m_coulomb_amphr` x `m_battery`) over
//! the move less the draw of the minute before it, less the pitch motor's
//! own `m_pitch_energy` over the same window.

use super::slocum_envelope::SensorValues;

/// The flight-file sensors the fit reads, in the order of [`Series::v`].
pub const FIT_SENSORS: [&str; 9] = [
    "m_depth",
    "m_ballast_pumped",
    "m_is_ballast_pump_moving",
    "m_battpos",
    "m_is_battpos_moving",
    "m_pitch_energy",
    "m_coulomb_amphr",
    "m_battery",
    "m_ballast_pumped_energy",
];

const DEPTH: usize = 0;
const BALLAST: usize = 1;
const PUMP_MOVING: usize = 2;
const BATTPOS: usize = 3;
const BATT_MOVING: usize = 4;
const PITCH_J: usize = 5;
const AH: usize = 6;
const VOLTS: usize = 7;
const PUMPED_J: usize = 8;

/// Deeper than this a segment is a dive, m (as `io::logs::slocum`).
const DIVING_DEPTH_M: f64 = 2.0;

/// Updates of a science sensor this far apart or closer count as the
/// sensor sampling in between, s.
pub const SAMPLING_GAP_S: f64 = 30.0;

/// One flight file's records, every sensor carried forward from its last
/// update (NaN before the first).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// The segment, for messages.
    pub name: String,
    /// Record times, s since 1970.
    pub t: Vec<f64>,
    /// Values of [`FIT_SENSORS`] at each record, in the glider's units
    /// (m, cc, bool, in, bool, J, Ah, V, J).
    pub v: Vec<[f64; FIT_SENSORS.len()]>,
}

/// A science instrument: the sensor whose updates show it sampling, and
/// the power it is costed at while on (a named default: the logs give no
/// instrument's own draw).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Instrument {
    /// Name in the vehicle's `sensors`.
    pub name: &'static str,
    /// The science sensor updated at each sample.
    pub sensor: &'static str,
    /// Default power while sampling, W.
    pub power_w: f64,
    /// Where the default comes from.
    pub why: &'static str,
}

/// The instruments `vehicle from-slocum` knows, with their default power
/// while sampling (typical draws of the instruments a Slocum G2 carries;
/// the logs give none; the hotel load is reduced by what they are costed,
/// so the counter's total stays the glider's).
pub const INSTRUMENTS: [Instrument; 7] = [
    Instrument {
        name: "ctd41cp",
        sensor: "sci_water_temp",
        power_w: 0.3,
        why: "Sea-Bird SBE 41CP pumped CTD, typical",
    },
    Instrument {
        name: "flntu",
        sensor: "sci_flntu_chlor_units",
        power_w: 0.6,
        why: "WET Labs ECO FLNTU, 50 mA at 12 V",
    },
    Instrument {
        name: "bbfl2s",
        sensor: "sci_bbfl2s_chlor_scaled",
        power_w: 0.6,
        why: "WET Labs ECO puck, 50 mA at 12 V",
    },
    Instrument {
        name: "oxy3835",
        sensor: "sci_oxy3835_oxygen",
        power_w: 0.1,
        why: "Aanderaa 3835 optode, typical",
    },
    Instrument {
        name: "oxy4",
        sensor: "sci_oxy4_oxygen",
        power_w: 0.1,
        why: "Aanderaa 4831 optode, typical",
    },
    Instrument {
        name: "bsipar",
        sensor: "sci_bsipar_par",
        power_w: 0.1,
        why: "Biospherical PAR sensor, typical",
    },
    Instrument {
        name: "dvl",
        sensor: "sci_dvl_bi_x_vel",
        power_w: 3.0,
        why: "Nortek/Teledyne glider DVL, typical",
    },
];

/// One instrument's sampling over the logs.
#[derive(Debug, Clone, PartialEq)]
pub struct SensorOnTime {
    /// The instrument.
    pub instrument: Instrument,
    /// Time it sampled below 2 m in the diving segments, s.
    pub on_s: f64,
    /// Time the diving segments spent below 2 m, s.
    pub span_s: f64,
    /// Updates counted.
    pub updates: usize,
}

impl SensorOnTime {
    /// Share of the time below 2 m it sampled, 0..1.
    pub fn duty(&self) -> f64 {
        if self.span_s > 0.0 {
            (self.on_s / self.span_s).clamp(0.0, 1.0)
        } else {
            0.0
        }
    }
}

/// Time a sensor sampled: the sum of the gaps between its consecutive
/// updates (times in order) that are at most [`SAMPLING_GAP_S`], s.
pub fn on_time_s(times: &[f64]) -> f64 {
    times
        .windows(2)
        .map(|w| w[1] - w[0])
        .filter(|d| *d > 0.0 && *d <= SAMPLING_GAP_S)
        .sum()
}

/// A run of records with a "moving" flag set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Move {
    /// Record times before and after the move, s.
    pub window: (f64, f64),
    /// Depth at the record before the move, m.
    pub depth_m: f64,
    /// From the first flagged record to the first unflagged one, s.
    pub duration_s: f64,
    /// Change of the moved quantity (cc of ballast, inches of battery).
    pub change: f64,
    /// Battery energy over the move above the draw of the minute before, J.
    pub excess_j: f64,
    /// Rise of `m_pitch_energy` over the move, J (NaN when not written).
    pub pitch_j: f64,
    /// `m_ballast_pumped_energy` after the move, J.
    pub pumped_j: f64,
}

impl Move {
    /// The electrical energy of a ballast move: the battery's excess less
    /// the pitch motor's own over the same window, J.
    pub fn pump_j(&self) -> f64 {
        self.excess_j - self.pitch_j
    }
}

/// The moves of one series flagged by sensor `flag`, with the change of
/// sensor `what`.
pub fn moves(s: &Series, flag: usize, what: usize) -> Vec<Move> {
    let (t, v) = (&s.t, &s.v);
    let mut out = Vec::new();
    let mut k = 1;
    while k < v.len() {
        if v[k][flag] == 1.0 && v[k - 1][flag] == 0.0 {
            let Some(j) = (k..v.len()).find(|&j| v[j][flag] == 0.0) else {
                break;
            };
            let (a, b) = (k - 1, j);
            // The draw over the minute before the move.
            let m = (0..k).rev().find(|&m| t[a] - t[m] >= 60.0).unwrap_or(0);
            let base_ah_per_s = if t[a] > t[m] {
                (v[a][AH] - v[m][AH]) / (t[a] - t[m])
            } else {
                0.0
            };
            let ah = v[b][AH] - v[a][AH] - base_ah_per_s * (t[b] - t[a]);
            out.push(Move {
                window: (t[a], t[b]),
                depth_m: v[a][DEPTH],
                duration_s: t[b] - t[k],
                change: v[b][what] - v[a][what],
                excess_j: ah * 3600.0 * v[a][VOLTS],
                pitch_j: v[b][PITCH_J] - v[a][PITCH_J],
                pumped_j: v[b][PUMPED_J],
            });
            k = j;
        }
        k += 1;
    }
    out
}

/// The median of finite values; `None` when there are none.
fn median(mut x: Vec<f64>) -> Option<f64> {
    x.retain(|v| v.is_finite());
    if x.is_empty() {
        return None;
    }
    x.sort_by(f64::total_cmp);
    let n = x.len();
    Some(if n % 2 == 1 {
        x[n / 2]
    } else {
        0.5 * (x[n / 2 - 1] + x[n / 2])
    })
}

/// What a Slocum's flight logs give of its powers; each `None` where the
/// logs have no move (or segment) to measure it on.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SlocumPowers {
    /// Pump-outs (at depth), draw-ins (at the surface), battery moves used.
    pub moves: (usize, usize, usize),
    /// Median power of the pump-outs, W, and their median depth, m.
    pub pump_out: Option<(f64, f64)>,
    /// Median power of the draw-ins, W.
    pub draw_in_w: Option<f64>,
    /// Median flow of the pump-outs, m^3/s.
    pub pump_flow_m3_per_s: Option<f64>,
    /// Median flow of the draw-ins, m^3/s.
    pub draw_in_flow_m3_per_s: Option<f64>,
    /// The pitch motor's power, W (sum of energy over sum of durations).
    pub pitch_w: Option<f64>,
    /// The battery's speed, m/s.
    pub pitch_speed_mps: Option<f64>,
    /// Median hydraulic efficiency of the pump-outs
    /// (`m_ballast_pumped_energy` over the electrical energy).
    pub efficiency: Option<f64>,
    /// The counter less every move's energy over the diving segments'
    /// time, W (everything else the glider draws diving).
    pub hotel_w: Option<f64>,
    /// The same over the surface-only segments, W.
    pub surface_w: Option<f64>,
    /// Diving segments and their total span, s.
    pub diving: (usize, f64),
    /// Surface-only segments and their total span, s.
    pub surface: (usize, f64),
}

/// A segment's (counter energy J, of it in moves J, span s, deepest m).
type SegmentEnergy = (f64, f64, f64, f64);

/// Per segment: its [`SegmentEnergy`], with its ballast and battery moves.
fn segment_energy(s: &Series) -> Option<(SegmentEnergy, Vec<Move>, Vec<Move>)> {
    let ballast = moves(s, PUMP_MOVING, BALLAST);
    let batt = moves(s, BATT_MOVING, BATTPOS);
    let (a, b) = (s.v.first()?, s.v.last()?);
    // m_battery is written now and then: the segment's last reading.
    let volts = b[VOLTS];
    let alone = |m: &&Move| {
        !ballast
            .iter()
            .any(|b| m.window.0 < b.window.1 && b.window.0 < m.window.1)
    };
    let moved = ballast
        .iter()
        .map(|m| m.excess_j)
        .filter(|x| x.is_finite())
        .sum::<f64>()
        + batt
            .iter()
            .filter(alone)
            .map(|m| m.pitch_j)
            .filter(|x| x.is_finite())
            .sum::<f64>();
    let deepest =
        s.v.iter()
            .map(|x| x[DEPTH])
            .filter(|x| x.is_finite())
            .fold(0.0, f64::max);
    let e = (b[AH] - a[AH]) * 3600.0 * volts;
    let span = s.t.last()? - s.t.first()?;
    Some(((e, moved, span, deepest), ballast, batt))
}

/// The powers the flight logs give (the rules of the module's
/// documentation).
pub fn slocum_powers(series: &[Series]) -> SlocumPowers {
    let (mut out, mut inn, mut pitch) = (Vec::new(), Vec::new(), Vec::new());
    let mut segs = Vec::new();
    for s in series {
        let Some((seg, ballast, batt)) = segment_energy(s) else {
            continue;
        };
        if seg.0.is_finite() && seg.2 > 0.0 {
            segs.push(seg);
        }
        for m in ballast {
            // A move whose pitch overlap is unknown (m_pitch_energy not yet
            // written in this file) cannot be split.
            if m.pitch_j.is_finite() && m.excess_j.is_finite() && m.duration_s > 0.0 {
                if m.change > 0.0 { &mut out } else { &mut inn }.push(m);
            }
        }
        pitch.extend(
            batt.into_iter()
                .filter(|m| m.pitch_j.is_finite() && m.duration_s > 0.0),
        );
    }
    let p_out = median(out.iter().map(|m| m.pump_j() / m.duration_s).collect());
    let z_out = median(out.iter().map(|m| m.depth_m).collect());
    let pitch_s: f64 = pitch.iter().map(|m| m.duration_s).sum();
    let rate = |segs: &[&SegmentEnergy]| {
        let span: f64 = segs.iter().map(|s| s.2).sum();
        (span > 0.0).then(|| segs.iter().map(|s| s.0 - s.1).sum::<f64>() / span)
    };
    let (dive, surf): (Vec<_>, Vec<_>) = segs.iter().partition(|s| s.3 > DIVING_DEPTH_M);
    SlocumPowers {
        moves: (out.len(), inn.len(), pitch.len()),
        pump_out: p_out.zip(z_out),
        draw_in_w: median(inn.iter().map(|m| m.pump_j() / m.duration_s).collect()),
        pump_flow_m3_per_s: median(out.iter().map(|m| m.change * 1e-6 / m.duration_s).collect()),
        draw_in_flow_m3_per_s: median(
            inn.iter()
                .map(|m| -m.change * 1e-6 / m.duration_s)
                .collect(),
        ),
        pitch_w: (pitch_s > 0.0).then(|| pitch.iter().map(|m| m.pitch_j).sum::<f64>() / pitch_s),
        pitch_speed_mps: (pitch_s > 0.0)
            .then(|| pitch.iter().map(|m| m.change.abs() * 0.0254).sum::<f64>() / pitch_s),
        efficiency: median(out.iter().map(|m| m.pumped_j / m.pump_j()).collect()),
        hotel_w: rate(&dive),
        surface_w: rate(&surf),
        diving: (dive.len(), dive.iter().map(|s| s.2).sum()),
        surface: (surf.len(), surf.iter().map(|s| s.2).sum()),
    }
}

/// The part of a series deeper than 2 m (its first to its last record
/// there), s since 1970: where the model costs the sensors (it costs them
/// over the glide, not at the surface); `None` for a surface-only series.
pub fn diving_span(s: &Series) -> Option<(f64, f64)> {
    let deep = |k: &usize| s.v[*k][DEPTH].is_finite() && s.v[*k][DEPTH] > DIVING_DEPTH_M;
    let first = (0..s.v.len()).find(deep)?;
    let last = (0..s.v.len()).rev().find(deep)?;
    (s.t[last] > s.t[first]).then(|| (s.t[first], s.t[last]))
}

/// Each known instrument's on-time below 2 m in the diving segments
/// ([`diving_span`]): `updates` holds, per science sensor name, its update
/// times over all files.
pub fn sensors_on_time(series: &[Series], updates: &[(String, Vec<f64>)]) -> Vec<SensorOnTime> {
    let spans: Vec<(f64, f64)> = series.iter().filter_map(diving_span).collect();
    let span_s: f64 = spans.iter().map(|s| s.1 - s.0).sum();
    INSTRUMENTS
        .iter()
        .filter_map(|ins| {
            let (_, times) = updates.iter().find(|(n, _)| n == ins.sensor)?;
            let mut on_s = 0.0;
            let mut n = 0;
            for (a, b) in &spans {
                let within: Vec<f64> = times.iter().copied().filter(|t| t >= a && t <= b).collect();
                n += within.len();
                on_s += on_time_s(&within);
            }
            (on_s > 0.0).then_some(SensorOnTime {
                instrument: *ins,
                on_s,
                span_s,
                updates: n,
            })
        })
        .collect()
}

/// Everything a Slocum's logs give for a vehicle.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SlocumFacts {
    /// The glider's name (the files' `full_filename` before its date).
    pub glider: String,
    /// The mission (`mission_name`).
    pub mission: String,
    /// The files read, for notes.
    pub files: String,
    /// Each flight file's series.
    pub series: Vec<Series>,
    /// Science sensors' update times, over all science files.
    pub science: Vec<(String, Vec<f64>)>,
    /// The envelope sensors ([`super::slocum_envelope::ENVELOPE_SENSORS`]).
    pub envelope: Vec<SensorValues>,
    /// `f_coulomb_battery_capacity`, Ah (last written).
    pub battery_capacity_ah: Option<f64>,
    /// `m_battpos` range over the logs, in (least, most).
    pub battpos_range_in: Option<(f64, f64)>,
}

/// The glider's name in a Slocum file's `full_filename`
/// (`comet-2016-174-5-0` is `comet`): everything before the last four
/// dash-separated fields (year, day, mission, segment).
pub fn glider_of_full_filename(full: &str) -> Option<String> {
    let parts: Vec<&str> = full.rsplitn(5, '-').collect();
    (parts.len() == 5
        && parts[..4]
            .iter()
            .all(|p| p.chars().all(|c| c.is_ascii_digit())))
    .then(|| parts[4].to_string())
    .filter(|g| !g.is_empty())
}

/// The Slocum glider a vehicle's name names (`Slocum comet, mission
/// SUBEX.MI` is `comet`); `None` for a model name (`Slocum G2`).
pub fn slocum_glider_in_name(name: &str) -> Option<String> {
    let rest = name.strip_prefix("Slocum ")?;
    let g: String = rest
        .chars()
        .take_while(|c| !c.is_whitespace() && *c != ',')
        .collect();
    let model =
        g.len() == 2 && g.starts_with(['G', 'g']) && g[1..].chars().all(|c| c.is_ascii_digit());
    (!g.is_empty() && !model).then_some(g)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_of_gliders() {
        assert_eq!(
            glider_of_full_filename("comet-2016-174-5-0").as_deref(),
            Some("comet")
        );
        assert_eq!(
            glider_of_full_filename("unit-345-2020-12-0-3").as_deref(),
            Some("unit-345")
        );
        assert_eq!(glider_of_full_filename("00990000"), None);
        assert_eq!(
            slocum_glider_in_name("Slocum comet, mission SUBEX.MI").as_deref(),
            Some("comet")
        );
        assert_eq!(slocum_glider_in_name("Slocum G2"), None);
        assert_eq!(slocum_glider_in_name("Seaglider SG561"), None);
    }

    #[test]
    fn on_time_counts_close_updates_only() {
        // Sampling every 2 s for 10 s, a 100 s pause, then 3 s more.
        let t = [0.0, 2.0, 4.0, 6.0, 8.0, 10.0, 110.0, 111.0, 113.0];
        assert_eq!(on_time_s(&t), 13.0);
    }

    /// A series at 1 s records: a counter rising 1 mAh/s (at 10 V: 36 W)
    /// and a pump move from 10 s to 20 s adding 2 mAh/s more.
    #[test]
    fn a_pump_move_costs_the_counter_rise_above_the_draw_before() {
        let mut s = Series::default();
        let mut ah = 0.0;
        for k in 0..100 {
            let moving = (10..20).contains(&k);
            let t = k as f64;
            let ballast = if k < 10 {
                0.0
            } else {
                (k.min(20) - 10) as f64 * 10.0
            };
            s.t.push(t);
            s.v.push([
                40.0,
                ballast,
                moving as u8 as f64,
                0.0,
                0.0,
                0.0,
                ah,
                10.0,
                0.0,
            ]);
            ah += if moving { 3e-3 } else { 1e-3 };
        }
        // The move: 10..20 flagged, the record before at 9, after at 20.
        let m = moves(&s, PUMP_MOVING, BALLAST);
        assert_eq!(m.len(), 1);
        assert_eq!(m[0].duration_s, 10.0);
        assert_eq!(m[0].change, 100.0);
        // Excess 2 mAh/s x 10 s x 10 V x 3600 = 720 J (1 s at the base
        // rate before the first flag is the base rate).
        assert!((m[0].excess_j - 720.0).abs() < 1e-9, "{}", m[0].excess_j);
        let p = slocum_powers(&[s]);
        assert!((p.pump_out.unwrap().0 - 72.0).abs() < 1e-9);
        assert!((p.pump_flow_m3_per_s.unwrap() - 1e-5).abs() < 1e-15);
        // The counter less the move over 99 s.
        let total = (0.099 + 0.02) * 3600.0 * 10.0;
        assert!((p.hotel_w.unwrap() - (total - 720.0) / 99.0).abs() < 1e-9);
    }
}
