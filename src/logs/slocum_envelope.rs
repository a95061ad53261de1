//! A Slocum's operating envelope from its own logs: the sensors of its
//! dbd/ebd files (masterdata names) that carry a bound, each bound with
//! the sensor it came from. What `vehicle from-slocum` puts in the
//! vehicle's `envelope`, and the ballast the pump may use. Decoding the
//! files is `io::logs::dbd`'s job; this sees names and numbers.

use crate::model::Envelope;

/// The sensors [`slocum_envelope`] reads (masterdata names): the target
/// depths the pilot commands, the depth past which the glider aborts, the
/// battery's travel with its pitch calibration, the pump's stroke, the
/// commanded pitch and the crush depth.
pub const ENVELOPE_SENSORS: &[&str] = &[
    "c_dive_target_depth",
    "c_climb_target_depth",
    "f_max_working_depth",
    "x_battpos_max",
    "f_pitch_battpos_cal_m",
    "f_pitch_battpos_cal_b",
    "c_pitch",
    "x_ballast_pumped_max",
    "x_de_oil_vol_max",
    "f_crush_depth",
];

/// One sensor's values as the files carry them: every update, in record
/// order, in the glider's units.
#[derive(Debug, Clone, PartialEq)]
pub struct SensorValues {
    /// Masterdata name (`c_dive_target_depth`).
    pub name: String,
    /// Unit as the file's sensor list gives it (`m`, `rad`, `in`, `cc`).
    pub unit: String,
    /// Every finite value written, in record order.
    pub values: Vec<f64>,
}

/// Where one envelope bound came from.
#[derive(Debug, Clone, PartialEq)]
pub struct BoundSource {
    /// The envelope field (`max_dive_depth_m`, `pitch_deg`).
    pub field: &'static str,
    /// The sensors and the rule, as text (`c_dive_target_depth, deepest
    /// of 3 values`).
    pub source: String,
}

/// What a Slocum's logs give: the envelope (the rest from the defaults),
/// each bound's source, the pump's stroke and notes for the pilot.
#[derive(Debug, Clone, PartialEq)]
pub struct SlocumEnvelope {
    /// The envelope: bounds from the logs, the rest from `defaults`.
    pub envelope: Envelope,
    /// One entry per bound taken from the logs.
    pub sources: Vec<BoundSource>,
    /// The most buoyancy the pump may move, cc (`x_ballast_pumped_max`,
    /// or a deep glider's `x_de_oil_vol_max`): the ballast cap, as
    /// `$MAX_BUOY` is a Seaglider's (`logs::envelope::cap_ballast_at_max_buoy`).
    pub ballast_max_cc: Option<f64>,
    /// What was read but not used, and which bounds stayed defaulted.
    pub notes: Vec<String>,
}

fn find<'a>(sensors: &'a [SensorValues], name: &str) -> Option<&'a SensorValues> {
    sensors
        .iter()
        .find(|s| s.name == name && !s.values.is_empty())
}

/// The last value written of a sensor.
fn last(sensors: &[SensorValues], name: &str) -> Option<f64> {
    find(sensors, name).and_then(|s| s.values.last().copied())
}

/// The pitch the battery's travel allows, (battery forward, aft),
/// degrees: the pitch calibration battpos = pitch / m plus b, with m
/// `f_pitch_battpos_cal_m` (rad/in) and b `f_pitch_battpos_cal_b` (in, as
/// its units say), that is pitch = m (battpos - b), at `+-x_battpos_max`.
/// `None` when a sensor is missing, not physical, or both ends pitch the
/// same way.
pub fn slocum_pitch_limits_deg(sensors: &[SensorValues]) -> Option<(f64, f64)> {
    let x = last(sensors, "x_battpos_max")?;
    let m = last(sensors, "f_pitch_battpos_cal_m")?;
    let b = last(sensors, "f_pitch_battpos_cal_b").unwrap_or(0.0);
    let (p, q) = (m * (x - b), m * (-x - b));
    let ok = x > 0.0 && m != 0.0 && p.is_finite() && q.is_finite() && p * q < 0.0;
    ok.then_some((p.abs().to_degrees(), q.abs().to_degrees()))
}

/// The envelope a Slocum's sensors give, the rest from `defaults` (the
/// built-in vehicle's): `max_dive_depth_m` from the deepest
/// `c_dive_target_depth` commanded, `abort_depth_m` from
/// `f_max_working_depth` (the glider aborts past it), the max |pitch| from
/// the battery's travel (`x_battpos_max` through the pitch calibration)
/// where that is under the default, and the pump's stroke as the ballast
/// cap. `file` names the logs in the notes. Sensors a dbd does not carry
/// leave their bound defaulted, said in a note.
// Long because: one rule per sensor, each with its note, read top to bottom.
pub fn slocum_envelope(
    sensors: &[SensorValues],
    defaults: &Envelope,
    file: &str,
) -> SlocumEnvelope {
    let mut e = defaults.clone();
    let mut sources = Vec::new();
    let mut notes = Vec::new();
    let positive = |name: &str| {
        find(sensors, name).map(|s| {
            s.values
                .iter()
                .copied()
                .filter(|v| v.is_finite() && *v > 0.0)
                .collect::<Vec<f64>>()
        })
    };
    if let Some(d) = positive("c_dive_target_depth").filter(|v| !v.is_empty()) {
        let deepest = d.iter().copied().fold(0.0, f64::max);
        e.max_dive_depth_m = Some(deepest);
        sources.push(BoundSource {
            field: "max_dive_depth_m",
            source: format!(
                "c_dive_target_depth, deepest of {} values written ({deepest} m)",
                d.len()
            ),
        });
    }
    if let Some(a) = last(sensors, "f_max_working_depth").filter(|a| *a > 0.0) {
        e.abort_depth_m = Some(a);
        sources.push(BoundSource {
            field: "abort_depth_m",
            source: format!("f_max_working_depth ({a} m; the glider aborts past it)"),
        });
    }
    // A target at or past the abort depth: keep the abort depth, as for a
    // Seaglider's $D_TGT (logs::envelope).
    if let (Some(d), Some(a)) = (e.max_dive_depth_m, e.abort_depth_m)
        && d >= a
    {
        e.max_dive_depth_m = Some(a - 1.0);
        notes.push(format!(
            "envelope.max_dive_depth_m = {} m: c_dive_target_depth {d} m is not shallower than f_max_working_depth {a} m",
            a - 1.0
        ));
    }
    if let Some((one, other)) = slocum_pitch_limits_deg(sensors) {
        let most = one.min(other);
        let [min, max] = e.pitch_deg.unwrap_or([0.0, 90.0]);
        let how = format!(
            "x_battpos_max {} in through f_pitch_battpos_cal_m/_b: {one:.1} and {other:.1} deg at the ends",
            last(sensors, "x_battpos_max").unwrap_or(f64::NAN)
        );
        if most < max {
            e.pitch_deg = Some([min.min(most), most]);
            sources.push(BoundSource {
                field: "pitch_deg",
                source: format!("max {most:.1} deg, {how}"),
            });
        } else {
            notes.push(format!(
                "{how}: past envelope.pitch_deg max {max} deg, not binding"
            ));
        }
    }
    let ballast_max_cc = ["x_ballast_pumped_max", "x_de_oil_vol_max"]
        .iter()
        .find_map(|n| last(sensors, n).filter(|v| *v > 0.0).map(|v| (*n, v)))
        .map(|(n, v)| {
            notes.push(format!(
                "pump stroke {v} cc ({n}): the ballast cap (limits.ballast_max_kg at the water's density)"
            ));
            v
        });
    if let Some(c) = find(sensors, "c_pitch") {
        let a: Vec<f64> = c
            .values
            .iter()
            .map(|v| v.abs().to_degrees())
            .filter(|v| *v > 0.5)
            .collect();
        if let (Some(lo), Some(hi)) = (
            a.iter().copied().reduce(f64::min),
            a.iter().copied().reduce(f64::max),
        ) {
            notes.push(format!(
                "c_pitch: the pilot commanded {lo:.1} to {hi:.1} deg |pitch|; a setting, not a bound (not used)"
            ));
        }
    }
    if let Some(c) = last(sensors, "f_crush_depth") {
        notes.push(format!(
            "f_crush_depth {c} m: the hull's, not the envelope's (limits.rated_depth_m is the vehicle's)"
        ));
    }
    if !sources.is_empty() {
        let took: Vec<String> = sources
            .iter()
            .map(|s| format!("{} ({})", s.field, s.source))
            .collect();
        notes.insert(0, format!("envelope from {file}: {}", took.join(", ")));
    }
    let from_logs = |f: &str| sources.iter().any(|s| s.field == f);
    let defaulted: Vec<String> = [
        ("speed_mps", e.speed_mps.is_some()),
        ("horizontal_speed_mps", e.horizontal_speed_mps.is_some()),
        ("gamma_deg", e.gamma_deg.is_some()),
        (
            "pitch_deg",
            e.pitch_deg.is_some() && !from_logs("pitch_deg"),
        ),
        ("min_vertical_speed_mps", e.min_vertical_speed_mps.is_some()),
        ("max_dive_time_s", e.max_dive_time_s.is_some()),
        (
            "max_surfacing_interval_s",
            e.max_surfacing_interval_s.is_some(),
        ),
        (
            "max_dive_depth_m",
            e.max_dive_depth_m.is_some() && !from_logs("max_dive_depth_m"),
        ),
        (
            "abort_depth_m",
            e.abort_depth_m.is_some() && !from_logs("abort_depth_m"),
        ),
    ]
    .into_iter()
    .filter(|(_, set)| *set)
    .map(|(n, _)| format!("envelope.{n}"))
    .collect();
    if !defaulted.is_empty() {
        notes.push(format!(
            "envelope bounds defaulted (the built-in vehicle's; no Slocum sensor gives them, docs/envelope.md): {}",
            defaulted.join(", ")
        ));
    }
    SlocumEnvelope {
        envelope: e,
        sources,
        ballast_max_cc,
        notes,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(name: &str, values: &[f64]) -> SensorValues {
        SensorValues {
            name: name.into(),
            unit: String::new(),
            values: values.to_vec(),
        }
    }

    #[test]
    fn target_depths_abort_depth_and_battery_travel_make_the_envelope() {
        let sensors = [
            s("c_dive_target_depth", &[30.0, 38.0, 35.0]),
            s("f_max_working_depth", &[102.0]),
            // 1.0 in of travel each way at -0.5 rad/in, level at 0.05 in:
            // -0.475 and 0.525 rad at the ends, 27.2 and 30.1 deg.
            s("x_battpos_max", &[1.0]),
            s("f_pitch_battpos_cal_m", &[-0.5]),
            s("f_pitch_battpos_cal_b", &[0.05]),
            s("x_ballast_pumped_max", &[268.0]),
        ];
        let d = Envelope {
            pitch_deg: Some([12.0, 35.0]),
            max_dive_depth_m: Some(190.0),
            ..Envelope::default()
        };
        let r = slocum_envelope(&sensors, &d, "comet");
        assert_eq!(r.envelope.max_dive_depth_m, Some(38.0));
        assert_eq!(r.envelope.abort_depth_m, Some(102.0));
        let [lo, hi] = r.envelope.pitch_deg.unwrap();
        assert_eq!(lo, 12.0);
        assert!((hi - 0.475f64.to_degrees()).abs() < 1e-9, "{hi}");
        assert_eq!(r.ballast_max_cc, Some(268.0));
        let fields: Vec<&str> = r.sources.iter().map(|b| b.field).collect();
        assert_eq!(fields, ["max_dive_depth_m", "abort_depth_m", "pitch_deg"]);
        assert!(r.envelope.validate().is_ok());
    }

    #[test]
    fn missing_sensors_leave_the_defaults_and_say_so() {
        let d = Envelope {
            max_dive_depth_m: Some(190.0),
            ..Envelope::default()
        };
        let r = slocum_envelope(&[s("c_pitch", &[-0.45, 0.45])], &d, "x");
        assert_eq!(r.envelope, d);
        assert!(r.sources.is_empty());
        assert!(
            r.notes
                .iter()
                .any(|n| n.contains("defaulted") && n.contains("max_dive_depth_m")),
            "{:?}",
            r.notes
        );
        assert!(
            r.notes.iter().any(|n| n.contains("25.8 to 25.8")),
            "{:?}",
            r.notes
        );
        // A target past the abort depth is capped short of it.
        let r = slocum_envelope(
            &[
                s("c_dive_target_depth", &[120.0]),
                s("f_max_working_depth", &[102.0]),
            ],
            &d,
            "x",
        );
        assert_eq!(r.envelope.max_dive_depth_m, Some(101.0));
    }
}
