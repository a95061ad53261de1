//! A Seaglider's operating envelope from the pilot's own parameters (the
//! `$NAME` lines of its `.log`, the `log_NAME` variables of its
//! basestation `.nc`): what `vehicle from-seaglider` puts in the vehicle's
//! `envelope`, and the ballast `$MAX_BUOY` allows. Reading the file is
//! `io::logs::pilot`'s job; this sees numbers.

use crate::model::{Envelope, Vehicle};

/// The pilot's parameters an envelope is made of, as the log gives them
/// (its units: minutes, cc, A/D counts).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PilotParams {
    /// `$SPEED_LIMITS`: the horizontal speeds the glider's flight control
    /// keeps to, m/s (min, max).
    pub speed_limits_mps: Option<[f64; 2]>,
    /// `$GLIDE_SLOPE`: the steepest glide it flies, degrees.
    pub glide_slope_deg: Option<f64>,
    /// `$MAX_BUOY`: the most buoyancy it uses to dive or climb, cc.
    pub max_buoy_cc: Option<f64>,
    /// `$T_DIVE`: the dive's planned duration, minutes.
    pub t_dive_min: Option<f64>,
    /// `$T_MISSION`: the dive's time-out, minutes.
    pub t_mission_min: Option<f64>,
    /// `$D_TGT`: the dive's target depth, m.
    pub d_tgt_m: Option<f64>,
    /// `$D_ABORT`: the abort depth, m.
    pub d_abort_m: Option<f64>,
    /// `$PITCH_MIN`, `$PITCH_MAX`, `$C_PITCH`: the battery's A/D travel and
    /// its level-flight position, counts; `$PITCH_CNV`, cm per count.
    pub pitch_ad: Option<([f64; 3], f64)>,
    /// `$PITCH_GAIN`: the pitch the glider takes per cm of battery moved
    /// from `$C_PITCH`, degrees per cm.
    pub pitch_gain_deg_per_cm: Option<f64>,
    /// `$ROLL_DEG`: the roll it turns with, degrees.
    pub roll_deg: Option<f64>,
    /// `$AH0_24V`, `$AH0_10V`: the packs' capacities, Ah.
    pub capacity_ah: [Option<f64>; 2],
    /// `$MINV_24V`, `$MINV_10V`: the packs' least volts.
    pub min_volts: [Option<f64>; 2],
}

/// The envelope the parameters give, the rest taken from `defaults` (the
/// built-in vehicle's), with one note per value: where it came from, or
/// that it was defaulted, or that the model does not use it. `file` names
/// the log in the notes; `rho_kg_per_m3` turns `$MAX_BUOY`'s cc into kg.
pub fn seaglider_envelope(
    p: &PilotParams,
    defaults: &Envelope,
    file: &str,
) -> (Envelope, Vec<String>) {
    let mut e = defaults.clone();
    let mut notes = Vec::new();
    let mut took = Vec::new();
    if let Some(s) = p.speed_limits_mps {
        e.horizontal_speed_mps = Some(s);
        took.push(format!(
            "horizontal_speed_mps [{}, {}] ($SPEED_LIMITS)",
            s[0], s[1]
        ));
    }
    if let Some(g) = p.glide_slope_deg {
        let lo = defaults.gamma_deg.map_or(5.0, |d| d[0]).min(g);
        e.gamma_deg = Some([lo, g]);
        took.push(format!("gamma_deg max {g} ($GLIDE_SLOPE)"));
    }
    if let Some(t) = p.t_dive_min {
        e.max_dive_time_s = Some(t * 60.0);
        took.push(format!("max_dive_time_s {} ($T_DIVE {t} min)", t * 60.0));
    }
    if let Some(t) = p.t_mission_min {
        e.max_surfacing_interval_s = Some(t * 60.0);
        took.push(format!(
            "max_surfacing_interval_s {} ($T_MISSION {t} min)",
            t * 60.0
        ));
    }
    if let Some(d) = p.d_tgt_m {
        e.max_dive_depth_m = Some(d);
        took.push(format!("max_dive_depth_m {d} ($D_TGT)"));
    }
    if let Some(d) = p.d_abort_m {
        e.abort_depth_m = Some(d);
        took.push(format!("abort_depth_m {d} ($D_ABORT)"));
    }
    // A target at or past the abort depth is the pilot's slip, not an
    // envelope: keep the abort depth and cap the target just short of it.
    if let (Some(d), Some(a)) = (e.max_dive_depth_m, e.abort_depth_m)
        && d >= a
    {
        e.max_dive_depth_m = Some(a - 1.0);
        notes.push(format!(
            "envelope.max_dive_depth_m = {} m: $D_TGT {d} m is not shallower than $D_ABORT {a} m",
            a - 1.0
        ));
    }
    if let (Some(t), Some(m)) = (e.max_dive_time_s, e.max_surfacing_interval_s)
        && t > m
    {
        e.max_dive_time_s = Some(m);
    }
    if !took.is_empty() {
        notes.push(format!("envelope from {file}: {}", took.join(", ")));
    }
    // One line for every bound the log could not give (issue 20's grouping).
    let defaulted: Vec<String> = [
        (
            "speed_mps",
            e.speed_mps.is_some() && p.speed_limits_mps.is_none(),
        ),
        ("pitch_deg", e.pitch_deg.is_some()),
        ("min_vertical_speed_mps", e.min_vertical_speed_mps.is_some()),
        ("gamma_deg min", e.gamma_deg.is_some()),
    ]
    .into_iter()
    .filter(|(_, set)| *set)
    .map(|(name, _)| format!("envelope.{name}"))
    .collect();
    if !defaulted.is_empty() {
        notes.push(format!(
            "envelope bounds defaulted (built-in seaglider; the log has no such parameter, docs/envelope.md): {}",
            defaulted.join(", ")
        ));
    }
    if let Some(n) = pitch_from_travel(p, &mut e) {
        notes.push(n);
    }
    if let Some(r) = p.roll_deg {
        notes.push(format!(
            "$ROLL_DEG {r}: not used (the model flies straight glides)"
        ));
    }
    let packs: Vec<String> = ["24V", "10V"]
        .iter()
        .zip(p.capacity_ah.iter().zip(&p.min_volts))
        .filter_map(|(n, (ah, v))| {
            let ah = (*ah).filter(|a| *a > 0.0)?;
            Some(format!(
                "{n} {ah} Ah{}",
                v.map(|v| format!(" to {v} V")).unwrap_or_default()
            ))
        })
        .collect();
    if !packs.is_empty() {
        notes.push(format!(
            "battery {} ($AH0_*, $MINV_*): give it to a mission as objective.battery_j",
            packs.join(", ")
        ));
    }
    (e, notes)
}

/// The pitch the battery's travel allows, (nose down, nose up), degrees:
/// `$PITCH_GAIN` deg/cm times the travel from `$C_PITCH` to `$PITCH_MIN`
/// and to `$PITCH_MAX` (A/D counts x `$PITCH_CNV` cm/count). The
/// Seaglider's own flight control holds pitch = gain x shift about level
/// flight (its pilot's guide); `None` when a parameter is missing or not
/// physical (a gain or scale <= 0, `$C_PITCH` outside the travel).
pub fn pitch_limits_deg(p: &PilotParams) -> Option<(f64, f64)> {
    let ([lo, hi, c], cnv) = p.pitch_ad?;
    let gain = p.pitch_gain_deg_per_cm?;
    let ok = [lo, hi, c, cnv, gain].iter().all(|v| v.is_finite())
        && gain > 0.0
        && cnv > 0.0
        && lo < c
        && c < hi;
    ok.then_some((gain * (c - lo) * cnv, gain * (hi - c) * cnv))
}

/// Tightens `e.pitch_deg` to the pitch the battery's travel allows (the
/// smaller of nose down and nose up: the envelope bounds |pitch| in both
/// phases) when that is under its max; the note says what was done.
fn pitch_from_travel(p: &PilotParams, e: &mut Envelope) -> Option<String> {
    let ([lo, hi, c], cnv) = p.pitch_ad?;
    let travel = format!(
        "$PITCH_MIN/$PITCH_MAX/$C_PITCH/$PITCH_CNV: battery travel {:.1} to {:.1} mm about level flight",
        (lo - c) * cnv * 10.0,
        (hi - c) * cnv * 10.0
    );
    let Some((down, up)) = pitch_limits_deg(p) else {
        return Some(format!(
            "{travel}; no pitch bound from it (no physical $PITCH_GAIN, or $C_PITCH outside the travel)"
        ));
    };
    let gain = p.pitch_gain_deg_per_cm.unwrap_or(0.0);
    let most = down.min(up);
    let [min, max] = e.pitch_deg.unwrap_or([0.0, 90.0]);
    if most < max {
        e.pitch_deg = Some([min.min(most), most]);
        Some(format!(
            "envelope.pitch_deg max {most:.1} deg: {travel} x $PITCH_GAIN {gain} deg/cm gives {down:.1} deg nose down, {up:.1} deg nose up"
        ))
    } else {
        Some(format!(
            "{travel} x $PITCH_GAIN {gain} deg/cm allows {down:.1} deg nose down and {up:.1} deg nose up, past envelope.pitch_deg max {max} deg: not binding"
        ))
    }
}

/// Caps the vehicle's ballast range at what `$MAX_BUOY` allows: `cc` of
/// oil below `$C_VBD` on the dive, at density `rho_kg_per_m3`, kg.
/// `$MAX_BUOY` and the logs' `vbdCC` count from `$C_VBD`, not from the
/// neutral point: a glider neutral at `neutral_cc` above `$C_VBD` (at the
/// surface, `neutral_vbd_cc`) starts a dive `cc + neutral_cc` heavy (SG249:
/// `vbdCC` -117 cc on every descent, 0.27-0.32 kg heavy in its first 20 m,
/// neutral there 190-230 cc above `$C_VBD`). Without a
/// neutral point (or one that would leave nothing) `cc` alone. Returns the
/// note, if the cap binds.
pub fn cap_ballast_at_max_buoy(
    v: &mut Vehicle,
    cc: f64,
    rho_kg_per_m3: f64,
    neutral_cc: Option<f64>,
) -> Option<String> {
    let below = neutral_cc.map_or(cc, |n| if cc + n > 0.0 { cc + n } else { cc });
    let kg = below * 1e-6 * rho_kg_per_m3;
    let was = v.limits.ballast_max_kg;
    if kg > 0.0 && kg < was {
        v.limits.ballast_max_kg = kg;
        let from = match neutral_cc {
            Some(n) => format!(" + the neutral point {n:.1} cc above $C_VBD"),
            None => String::new(),
        };
        return Some(format!(
            "limits.ballast_max_kg = {kg:.4} kg: $MAX_BUOY {cc} cc{from} at {rho_kg_per_m3} kg/m^3 (the VBD range gave {was:.4} kg)"
        ));
    }
    None
}

/// `v` (sampled at times `t`, increasing) at each time of `at`, linearly
/// interpolated; `None` outside `t`'s span or next to a NaN.
pub fn vbd_at(t: &[f64], v: &[f64], at: &[f64]) -> Vec<Option<f64>> {
    at.iter()
        .map(|&x| {
            let i = t.partition_point(|&ti| ti <= x);
            if i == 0 || i >= t.len() || t.len() != v.len() {
                return None;
            }
            let (t0, t1, v0, v1) = (t[i - 1], t[i], v[i - 1], v[i]);
            let y = if t1 > t0 {
                v0 + (v1 - v0) * (x - t0) / (t1 - t0)
            } else {
                v0
            };
            y.is_finite().then_some(y)
        })
        .collect()
}

/// Where the glider is neutral at the surface, cc of `vbdCC` (above
/// `$C_VBD`): the median over its records (VBD cc, the basestation's
/// buoyancy g, density kg/m^3, depth m) shallower than 20 m of the oil
/// volume less the volume its buoyancy is worth, `vbd - 1000 b / rho`.
/// The surface, because the model's ballast is zero where the hull is
/// neutral in its surface water (deeper, the model's density and hull
/// compression move the neutral point itself: SG249 dive 12, 231 cc at
/// 0-5 m, 68 cc at 600-1000 m). `None` under 5 such records.
pub fn neutral_vbd_cc(records: &[(f64, f64, f64, f64)]) -> Option<f64> {
    let mut n: Vec<f64> = records
        .iter()
        .filter(|(v, b, r, z)| v.is_finite() && b.is_finite() && *r > 900.0 && *z < 20.0)
        .map(|(v, b, r, _)| v - 1000.0 * b / r)
        .collect();
    if n.len() < 5 {
        return None;
    }
    n.sort_by(f64::total_cmp);
    Some(n[n.len() / 2])
}

/// Half the span of `vbdCC` the records show, cc: the VBD's travel either
/// side of its middle that the glider demonstrably has. `None` under 20
/// finite records.
pub fn flown_vbd_half_span_cc(records: &[(f64, f64, f64, f64)]) -> Option<f64> {
    let v: Vec<f64> = records
        .iter()
        .map(|r| r.0)
        .filter(|x| x.is_finite())
        .collect();
    if v.len() < 20 {
        return None;
    }
    let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    Some(0.5 * (hi - lo))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sg561_dive_9_parameters_make_its_envelope() {
        // $SPEED_LIMITS,0.173,0.260 $GLIDE_SLOPE,30 $T_DIVE,300
        // $T_MISSION,350 $D_TGT,900 $D_ABORT,1020 (p5610009.log).
        let p = PilotParams {
            speed_limits_mps: Some([0.173, 0.26]),
            glide_slope_deg: Some(30.0),
            t_dive_min: Some(300.0),
            t_mission_min: Some(350.0),
            d_tgt_m: Some(900.0),
            d_abort_m: Some(1020.0),
            ..PilotParams::default()
        };
        let (e, notes) = seaglider_envelope(&p, &Envelope::default(), "p5610009.log");
        assert_eq!(e.horizontal_speed_mps, Some([0.173, 0.26]));
        assert_eq!(e.gamma_deg, Some([5.0, 30.0]));
        assert_eq!(e.max_dive_time_s, Some(18_000.0));
        assert_eq!(e.max_surfacing_interval_s, Some(21_000.0));
        assert_eq!(e.max_dive_depth_m, Some(900.0));
        assert_eq!(e.abort_depth_m, Some(1020.0));
        assert!(e.validate().is_ok());
        assert!(notes[0].contains("$SPEED_LIMITS"), "{notes:?}");
    }

    #[test]
    fn sg561s_battery_travel_allows_more_pitch_than_any_glide() {
        // p5610009.log: $PITCH_MIN 271, $PITCH_MAX 3942, $C_PITCH 2700,
        // $PITCH_CNV 0.003125763 cm/count, $PITCH_GAIN 36 deg/cm.
        let p = PilotParams {
            pitch_ad: Some(([271.0, 3942.0, 2700.0], 0.003125763)),
            pitch_gain_deg_per_cm: Some(36.0),
            ..PilotParams::default()
        };
        let (down, up) = pitch_limits_deg(&p).unwrap();
        // 2429 counts = 7.593 cm forward, 1242 counts = 3.882 cm aft.
        assert!((down - 36.0 * 2429.0 * 0.003125763).abs() < 1e-9, "{down}");
        assert!((up - 36.0 * 1242.0 * 0.003125763).abs() < 1e-9, "{up}");
        let d = Envelope {
            pitch_deg: Some([10.0, 45.0]),
            ..Envelope::default()
        };
        let (e, notes) = seaglider_envelope(&p, &d, "p5610009.log");
        assert_eq!(e.pitch_deg, Some([10.0, 45.0]));
        assert!(notes.iter().any(|n| n.contains("not binding")), "{notes:?}");
    }

    #[test]
    fn a_short_battery_travel_caps_the_pitch() {
        // 300 counts aft at 0.003125763 cm/count and 30 deg/cm: 28.1 deg.
        let p = PilotParams {
            pitch_ad: Some(([271.0, 3000.0, 2700.0], 0.003125763)),
            pitch_gain_deg_per_cm: Some(30.0),
            ..PilotParams::default()
        };
        let d = Envelope {
            pitch_deg: Some([10.0, 45.0]),
            ..Envelope::default()
        };
        let (e, notes) = seaglider_envelope(&p, &d, "x.log");
        let [lo, hi] = e.pitch_deg.unwrap();
        assert_eq!(lo, 10.0);
        assert!((hi - 30.0 * 300.0 * 0.003125763).abs() < 1e-9, "{hi}");
        assert!(
            notes
                .iter()
                .any(|n| n.contains("envelope.pitch_deg max 28.1")),
            "{notes:?}"
        );
        // No gain: reported, not converted.
        let q = PilotParams {
            pitch_gain_deg_per_cm: None,
            ..p
        };
        let (e, _) = seaglider_envelope(&q, &d, "x.log");
        assert_eq!(e.pitch_deg, Some([10.0, 45.0]));
    }

    #[test]
    fn max_buoy_caps_the_ballast() {
        let mut v = Vehicle::builtin("seaglider").unwrap();
        // 150 cc at 1027 kg/m^3 is 0.15405 kg, under SG561's 0.42 kg.
        let n = cap_ballast_at_max_buoy(&mut v, 150.0, 1027.0, None);
        assert!((v.limits.ballast_max_kg - 0.15405).abs() < 1e-12);
        assert!(n.is_some());
        // A cap above the range changes nothing.
        assert!(cap_ballast_at_max_buoy(&mut v, 1000.0, 1027.0, None).is_none());
    }

    #[test]
    fn max_buoy_counts_from_c_vbd_not_from_neutral() {
        // Neutral 90 cc above $C_VBD: vbdCC = 90 + 1000 b / rho; 0-19.5 m.
        let rec: Vec<_> = (0..40)
            .map(|i| {
                let v = -120.0 + 10.0 * i as f64;
                (v, (v - 90.0) * 1.025, 1025.0, 0.5 * i as f64)
            })
            .collect();
        let n = neutral_vbd_cc(&rec).unwrap();
        assert!((n - 90.0).abs() < 1e-9, "{n}");
        assert_eq!(flown_vbd_half_span_cc(&rec), Some(195.0));
        assert!(neutral_vbd_cc(&rec[..4]).is_none());
        let mut v = Vehicle::builtin("seaglider").unwrap();
        // A VBD range wider than the cap (the built-in's is SG561's cap).
        v.limits.ballast_max_kg = 0.42;
        // $MAX_BUOY 120 cc: the dive is (120 + 90) cc heavy, 0.2158 kg.
        assert!(cap_ballast_at_max_buoy(&mut v, 120.0, 1027.5, Some(n)).is_some());
        assert!((v.limits.ballast_max_kg - 210.0e-6 * 1027.5).abs() < 1e-12);
        assert_eq!(
            vbd_at(&[0.0, 10.0], &[0.0, 100.0], &[-1.0, 2.5, 10.0]),
            vec![None, Some(25.0), None]
        );
    }
}
