//! A glider's own numbers from its dive records, for a vehicle made from
//! its files (`vehicle from-seaglider`): the pump's power and flow lines
//! from its buoyancy moves (the `$GC` table), a density profile from its
//! own CTD, a sensor's duty from its on-time, and which battery pack a
//! device draws from. Reading the files is `io`'s job; this module sees
//! numbers.

use super::{DeviceRole, PumpMove};
use crate::model::ocean::DensityTable;
use crate::model::vehicle::{PumpFlowLine, PumpPowerLine, PumpTableRow};

/// The pump's lines fitted on a dive's pumping moves, with what they rest on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PumpLines {
    /// Electrical power against depth, W and W/m.
    pub power: PumpPowerLine,
    /// Oil flow against depth, m^3/s and m^3/s/m.
    pub flow: PumpFlowLine,
    /// Pumping moves used.
    pub moves: usize,
    /// Depth range of those moves, m (shallowest, deepest).
    pub depth_range_m: (f64, f64),
}

/// Least-squares line y = a + b x weighted by `w`; `b` = 0 when the x
/// values span under `min_span` (a slope from one depth is noise).
fn weighted_line(pts: &[(f64, f64, f64)], min_span: f64) -> (f64, f64) {
    let sw: f64 = pts.iter().map(|p| p.2).sum();
    let mx = pts.iter().map(|p| p.0 * p.2).sum::<f64>() / sw;
    let my = pts.iter().map(|p| p.1 * p.2).sum::<f64>() / sw;
    let (lo, hi) = pts
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| {
            (l.min(p.0), h.max(p.0))
        });
    if hi - lo < min_span {
        return (my, 0.0);
    }
    let sxx: f64 = pts.iter().map(|p| p.2 * (p.0 - mx).powi(2)).sum();
    let sxy: f64 = pts.iter().map(|p| p.2 * (p.0 - mx) * (p.1 - my)).sum();
    let b = sxy / sxx;
    (my - b * mx, b)
}

/// The pump's power and flow lines (P = a + b z, q = c + d z) from the
/// pumping moves of a dive (oil pumped out, at least 1 s and 1 cc), each
/// move weighted by its duration; `None` without such a move. With moves
/// spanning under 50 m of depth the slopes are 0 (one depth gives no slope).
pub fn pump_lines(moves: &[PumpMove]) -> Option<PumpLines> {
    let used: Vec<&PumpMove> = moves
        .iter()
        .filter(|m| m.volume_m3 >= 1e-6 && m.duration_s >= 1.0 && m.power_w > 0.0)
        .collect();
    if used.is_empty() {
        return None;
    }
    let p: Vec<_> = used
        .iter()
        .map(|m| (m.depth_m, m.power_w, m.duration_s))
        .collect();
    let q: Vec<_> = used
        .iter()
        .map(|m| (m.depth_m, m.volume_m3 / m.duration_s, m.duration_s))
        .collect();
    let (pa, pb) = weighted_line(&p, 50.0);
    let (qa, qb) = weighted_line(&q, 50.0);
    let lo = used.iter().map(|m| m.depth_m).fold(f64::INFINITY, f64::min);
    let hi = used
        .iter()
        .map(|m| m.depth_m)
        .fold(f64::NEG_INFINITY, f64::max);
    Some(PumpLines {
        power: PumpPowerLine {
            intercept_w: pa,
            slope_w_per_m: pb,
        },
        flow: PumpFlowLine {
            intercept_m3_per_s: qa,
            slope_m3_per_s_per_m: qb,
        },
        moves: used.len(),
        depth_range_m: (lo, hi),
    })
}

/// Depth bins of [`pump_table`], m.
pub const PUMP_TABLE_BIN_M: f64 = 50.0;

/// Moves shallower than this are surface pumping (the antenna lift the
/// ECM has no term for), left out of the pump table, m.
pub const PUMP_TABLE_MIN_DEPTH_M: f64 = 10.0;

/// The pump's power and flow at each depth it pumped at, from a glider's
/// pumping moves (oil pumped out, at least 1 s and 1 cc, deeper than
/// [`PUMP_TABLE_MIN_DEPTH_M`]): the moves binned every `bin_m` metres,
/// each bin's row at its duration-weighted mean depth, its power the
/// energy over the time (the duration-weighted mean) and its flow the
/// volume over the time, so that a row's power over its flow is the
/// energy per cc the moves spent. `None` with fewer than two rows or rows
/// spanning under `min_span_m` (one depth says nothing of another).
pub fn pump_table(moves: &[PumpMove], bin_m: f64, min_span_m: f64) -> Option<Vec<PumpTableRow>> {
    let mut bins: std::collections::BTreeMap<i64, (f64, f64, f64, f64)> = Default::default();
    for m in moves.iter().filter(|m| {
        m.volume_m3 >= 1e-6
            && m.duration_s >= 1.0
            && m.power_w > 0.0
            && m.depth_m.is_finite()
            && m.depth_m >= PUMP_TABLE_MIN_DEPTH_M
    }) {
        let e = bins
            .entry((m.depth_m / bin_m).floor() as i64)
            .or_insert((0.0, 0.0, 0.0, 0.0));
        e.0 += m.depth_m * m.duration_s;
        e.1 += m.power_w * m.duration_s;
        e.2 += m.volume_m3;
        e.3 += m.duration_s;
    }
    let rows: Vec<PumpTableRow> = bins
        .values()
        .map(|&(zt, et, v, t)| PumpTableRow {
            depth_m: zt / t,
            power_w: et / t,
            flow_m3_per_s: v / t,
        })
        .collect();
    let span = rows.last()?.depth_m - rows.first()?.depth_m;
    (rows.len() >= 2 && span >= min_span_m).then_some(rows)
}

/// The row a pump table gets at `depth_m` past its deepest row: the cost
/// per cc in proportion to the pressure (the pump's hydraulic work at one
/// efficiency: J/m^3 = k z, k fitted through the origin on the rows' power
/// over flow, least squares), the flow the last segment continued
/// ([`crate::model::vehicle::pump_table_at`]'s rule), the power their
/// product. SG561's dives 3-6 rows (94-606 m, 3.7-17.5 J/cc) give k = 0.032
/// J/cc per m, 29 J/cc at 903 m where dive 9's moves spent 30.1 (the last
/// segment continued: 23.4). `None` where `depth_m` is not past the last
/// row or the rows give no positive k.
pub fn pump_row_past_table(rows: &[PumpTableRow], depth_m: f64) -> Option<PumpTableRow> {
    let last = rows.last()?;
    if !(depth_m > last.depth_m) {
        return None;
    }
    let (zc, zz) = rows.iter().fold((0.0, 0.0), |(a, b), r| {
        (
            a + r.depth_m * r.power_w / r.flow_m3_per_s,
            b + r.depth_m * r.depth_m,
        )
    });
    let k = zc / zz;
    let flow = crate::model::vehicle::pump_table_at(rows, depth_m).1;
    (k.is_finite() && k > 0.0 && flow > 0.0).then_some(PumpTableRow {
        depth_m,
        power_w: k * depth_m * flow,
        flow_m3_per_s: flow,
    })
}

/// A density profile from CTD records (depth m, density kg/m^3): the mean
/// depth and density of each `bin_m` bin from the surface to the deepest record, the surface
/// row the shallowest bin's, then one row at `extend_to_m` (when deeper)
/// continued on the gradient of the deepest 100 m, so that a dive a little
/// past the records is flown, not refused. Records outside 990-1060 kg/m^3
/// or not finite are left out. `None` with fewer than two bins.
pub fn density_profile(ctd: &[(f64, f64)], bin_m: f64, extend_to_m: f64) -> Option<DensityTable> {
    let mut bins: std::collections::BTreeMap<i64, (f64, f64, usize)> = Default::default();
    for &(z, r) in ctd {
        if !(z.is_finite() && r.is_finite() && z >= 0.0 && (990.0..=1060.0).contains(&r)) {
            continue;
        }
        let e = bins
            .entry((z / bin_m).floor() as i64)
            .or_insert((0.0, 0.0, 0));
        e.0 += z;
        e.1 += r;
        e.2 += 1;
    }
    let rows: Vec<(f64, f64)> = bins
        .iter()
        .map(|(_, (sz, sr, n))| (sz / *n as f64, sr / *n as f64))
        .collect();
    if rows.len() < 2 {
        return None;
    }
    let mut depth_m = vec![0.0];
    let mut rho = vec![rows[0].1];
    for &(z, r) in rows.iter().filter(|r| r.0 > 0.0) {
        depth_m.push(z);
        rho.push(r);
    }
    let (zl, rl) = *rows.last()?;
    if extend_to_m > zl {
        let base = rows
            .iter()
            .rev()
            .find(|(z, _)| *z <= zl - 100.0)
            .copied()
            .unwrap_or(rows[0]);
        let g = if zl > base.0 {
            (rl - base.1) / (zl - base.0)
        } else {
            0.0
        };
        depth_m.push(extend_to_m);
        rho.push(rl + g.max(0.0) * (extend_to_m - zl));
    }
    Some(DensityTable {
        depth_m,
        density_kg_per_m3: rho,
    })
}

/// A sensor's energy as the model costs it: on for `on_time_s` of a dive
/// flown for `flight_s`, its mean power over the flight (power while on
/// times its duty), W, and the duty. Sensors a Seaglider's science file
/// samples every few seconds in each depth bin are on in proportion to
/// time, so a continuous sensor at the duty-weighted power costs them as
/// the device records do at any depth.
pub fn sensor_mean_power_w(power_on_w: f64, on_time_s: f64, flight_s: f64) -> (f64, f64) {
    let duty = if flight_s > 0.0 {
        (on_time_s / flight_s).clamp(0.0, 1.0)
    } else {
        1.0
    };
    (power_on_w * duty, duty)
}

/// The pack a device draws from on a Seaglider with two packs: the motors
/// (VBD pump and valve, pitch, roll) on the high-voltage pack, the
/// electronics, sensors and radio on the low-voltage one.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pack {
    /// The motors' pack (`$24V_AH`).
    High,
    /// The electronics' pack (`$10V_AH`).
    Low,
}

/// The pack of a device by its role.
pub fn pack_of(role: DeviceRole) -> Pack {
    match role {
        DeviceRole::Pump | DeviceRole::Valve | DeviceRole::Pitch | DeviceRole::Roll => Pack::High,
        DeviceRole::Comms | DeviceRole::Sensor | DeviceRole::Control => Pack::Low,
    }
}

/// The battery volts a device of `role` runs at: its pack's when the
/// glider has two packs (`low_v` given), else the one pack's.
pub fn device_volts(role: DeviceRole, high_v: f64, low_v: Option<f64>) -> f64 {
    match (pack_of(role), low_v) {
        (Pack::Low, Some(v)) => v,
        _ => high_v,
    }
}

/// The Seaglider flight model (Eriksen et al. 2001; the basestation's
/// `hydro_model`) as the ECM's lift and drag coefficients. The basestation
/// flies L = q l^2 hd_a alpha and D = q l^2 (hd_b q^hd_s + hd_c alpha^2),
/// q = rho V^2 / 2 in Pa, alpha in degrees; the ECM flies
/// L = K_L alpha V^2 and D = (K_D0 + K_D alpha^2) V^2, alpha in radians.
/// So K_L = rho l^2 hd_a (180/pi) / 2, K_D = rho l^2 hd_c (180/pi)^2 / 2,
/// and K_D0 = rho l^2 hd_b q^hd_s / 2, exact at every speed when hd_s = 0
/// (SG249's basestation regression) and exact at `v_ref_mps` otherwise
/// (the Seaglider default hd_s = -1/4: profile drag growing as V^1.5).
/// `rho0_kg_per_m3` and `length_m` are the constants' rho0 and
/// glider_length. Returns (K_L kg/m/rad, K_D kg/m/rad^2, K_D0 kg/m).
pub fn flight_model_coefficients(
    [hd_a, hd_b, hd_c, hd_s]: [f64; 4],
    rho0_kg_per_m3: f64,
    length_m: f64,
    v_ref_mps: f64,
) -> (f64, f64, f64) {
    let deg = 180.0 / std::f64::consts::PI;
    let half = rho0_kg_per_m3 * length_m * length_m / 2.0;
    let q_ref_pa = rho0_kg_per_m3 * v_ref_mps * v_ref_mps / 2.0;
    (
        half * hd_a * deg,
        half * hd_c * deg * deg,
        half * hd_b * q_ref_pa.powf(hd_s),
    )
}

/// A fix of issues 20 and 21 that a researcher may turn off (`--without`)
/// to see what it was worth: each restores the behaviour it replaced, for
/// real, so that `docs/validation.md`'s per-cause table can be re-run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Fix {
    /// Cause 1: sensors continuous at their duty-weighted mean power. Off:
    /// each sensor at its power while on, one 1 s sample every
    /// 2 z_max / on-time metres (Eq. 78 then spaces them by dz + dt w).
    SensorDuty,
    /// Cause 2: each device at its pack's volts. Off: all at the 24 V pack's.
    TwoPacks,
    /// Cause 3: the density from the glider's own CTD. Off: SG561's fit.
    OwnDensity,
    /// Cause 3: the stall limit from the glider's own lift and drag. Off: SG561's.
    OwnStall,
    /// Cause 3: the rated depth from `$D_ABORT`. Off: SG561's.
    OwnDepth,
    /// Cause 4: dives a little past the density profile extrapolated, and
    /// fewer than half the dives used exits 3. Off: they are skipped and the
    /// MAPE is over what is left, exit 0 (`validate`, `calibrate`).
    Accounting,
    /// Cause 5: with a `.m`, the pilot's `$HD_A/B/C` (what the glider flies
    /// by) before the `.m`'s commented-out lines and the `.nc`'s
    /// `sg_cal_hd_*`. Off: not read.
    PilotHd,
    /// Cause 6: the last of several commented-out assignments. Off: the
    /// first (`FM_ignore`-labelled first).
    Assignments,
    /// Cause 7: the pump's lines from the dive's own `$GC` moves. Off: the
    /// constants' lines (or SG561's).
    PumpGc,
    /// Cause 7: the `$GC` fit only over moves spanning 200 m or more (else
    /// the sheet's lines). Off: over moves at any depths.
    PumpSpan,
    /// Cause 7: every fitted power within 20 % of the device records
    /// (`calibrate`). Off: unbounded but for the defaults (powers >= 0).
    Bands,
    /// The glider's sheet (the `.m`'s commented-out lines) before the
    /// `.nc`'s per-dive `sg_cal_*`. Off: the `sg_cal_*` first.
    SheetOrder,
    /// Issue 21: `hd_s` read (K_D0 = rho l^2 hd_b q^hd_s / 2). Off: hd_s = -1/4.
    HdS,
    /// Issue 21: a `.nc` alone flies its `sg_cal_hd_*` (the basestation's
    /// flight model). Off: the pilot's `$HD_*`.
    NcFlightModel,
    /// Issue 21: `$MAX_BUOY` counted from the neutral point, the VBD range
    /// from the `vbdCC` flown. Off: `$MAX_BUOY` from zero, SG561's range.
    NeutralCap,
    /// Issue 20 (round 5): the pump's power and flow per depth from the
    /// glider's own `$GC` moves ([`pump_table`]), in place of Eq. 69's
    /// lines. Off: the lines.
    PumpTable,
    /// Issue 20 (round 5): the hull compressibility the basestation flies
    /// with (the `.nc`'s `sg_cal_abs_compress`, the pair of its
    /// `density_insitu`) before the sheet's commented-out line. Off: the
    /// sheet's.
    NcCompress,
    /// Issue 20 (round 5): a dive whose device records hold no call (no
    /// Iridium on-time) is costed the glider's own mean recorded call
    /// (`validate`, `calibrate`). Off: no call costed there.
    Calls,
    /// Issue 20 (round 6): such a dive's call costed from its own surface
    /// period the records miss (the previous dive's `$GPS` to its `$GPS1`)
    /// times the recorded calls' share of their surface period
    /// (`validate`, `calibrate`; [`crate::logs::validate::CallRule`]). Off:
    /// the mean recorded call on every one.
    CallGap,
    /// Issue 20 (round 6): `calibrate`'s pump table (from the fitted
    /// dives' moves) continued past its deepest row to the rated depth
    /// with a cost per cc in proportion to the pressure (the pump's
    /// hydraulic work at one efficiency, fitted on the table's rows). Off:
    /// the last segment continued.
    PumpDeep,
}

impl Fix {
    /// Every fix, in the order of the causes.
    pub const ALL: [Fix; 20] = [
        Fix::SensorDuty,
        Fix::TwoPacks,
        Fix::OwnDensity,
        Fix::OwnStall,
        Fix::OwnDepth,
        Fix::Accounting,
        Fix::PilotHd,
        Fix::Assignments,
        Fix::PumpGc,
        Fix::PumpSpan,
        Fix::Bands,
        Fix::SheetOrder,
        Fix::HdS,
        Fix::NcFlightModel,
        Fix::NeutralCap,
        Fix::PumpTable,
        Fix::NcCompress,
        Fix::Calls,
        Fix::CallGap,
        Fix::PumpDeep,
    ];

    /// The switch's name (`--without NAME`).
    pub fn name(self) -> &'static str {
        match self {
            Fix::SensorDuty => "sensor-duty",
            Fix::TwoPacks => "two-packs",
            Fix::OwnDensity => "own-density",
            Fix::OwnStall => "own-stall",
            Fix::OwnDepth => "own-depth",
            Fix::Accounting => "accounting",
            Fix::PilotHd => "pilot-hd",
            Fix::Assignments => "assignments",
            Fix::PumpGc => "pump-gc",
            Fix::PumpSpan => "pump-span",
            Fix::Bands => "bands",
            Fix::SheetOrder => "sheet-order",
            Fix::HdS => "hd-s",
            Fix::NcFlightModel => "nc-flight-model",
            Fix::NeutralCap => "neutral-cap",
            Fix::PumpTable => "pump-table",
            Fix::NcCompress => "nc-compress",
            Fix::Calls => "calls",
            Fix::CallGap => "call-gap",
            Fix::PumpDeep => "pump-deep",
        }
    }

    /// True for the fixes in how a vehicle is made (`vehicle
    /// from-seaglider`); the others live in `validate` / `calibrate`.
    pub fn in_vehicle(self) -> bool {
        !matches!(
            self,
            Fix::Accounting | Fix::Bands | Fix::Calls | Fix::CallGap | Fix::PumpDeep
        )
    }
}

/// The fixes turned off (none by default).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Without(Vec<Fix>);

impl Without {
    /// True when `f` is turned off.
    pub fn has(&self, f: Fix) -> bool {
        self.0.contains(&f)
    }

    /// True when no fix is turned off.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// The names turned off, comma separated.
    pub fn names(&self) -> String {
        self.0
            .iter()
            .map(|f| f.name())
            .collect::<Vec<_>>()
            .join(",")
    }

    /// Parses `--without` values (each a comma-separated list; `all` is
    /// every fix `allowed` keeps), refusing a name that is not one of the
    /// allowed fixes with the list of those.
    pub fn parse(values: &[String], allowed: impl Fn(Fix) -> bool) -> Result<Self, String> {
        let ok: Vec<Fix> = Fix::ALL.into_iter().filter(|f| allowed(*f)).collect();
        let mut out = Vec::new();
        let listed = || ok.iter().map(|f| f.name()).collect::<Vec<_>>().join(", ");
        for v in values {
            for n in v.split(',').map(str::trim) {
                if n.is_empty() {
                    return Err(format!(
                        "`{v}` has an empty name: give fix names separated by commas; one of: all, {}",
                        listed()
                    ));
                }
                if n == "all" {
                    out.extend(ok.iter().copied());
                    continue;
                }
                if let Some(f) = ok.iter().find(|f| f.name() == n) {
                    out.push(*f);
                    continue;
                }
                // Why not: another command's fix, or a near miss.
                let near = n.to_ascii_lowercase().replace('_', "-");
                let hint = match Fix::ALL.iter().find(|f| f.name() == near) {
                    Some(f) if !ok.contains(f) => {
                        " (it is another command's: `validate`/`calibrate` take accounting, `calibrate` bands, `vehicle from-seaglider` the rest)".to_string()
                    }
                    Some(f) => format!(" (did you mean `{}`?)", f.name()),
                    None => String::new(),
                };
                return Err(format!(
                    "`{n}` is not a fix this command can turn off{hint}; one of: all, {}",
                    listed()
                ));
            }
        }
        out.sort();
        out.dedup();
        Ok(Without(out))
    }
}

/// The old sensor costing [`Fix::SensorDuty`] restores: power while on,
/// one `sample_time_s` = 1 s sample every 2 z_max / on-time metres.
/// Returns (`sample_depth_interval_m`, `sample_time_s`).
pub fn sampled_sensor_spacing(max_depth_m: f64, on_time_s: f64) -> (f64, f64) {
    let profiled = 2.0 * max_depth_m;
    (
        if profiled > 0.0 && on_time_s > 0.0 {
            profiled / on_time_s
        } else {
            0.0
        },
        1.0,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pump_lines_through_two_depths() {
        // 20 W at the surface, 30 W at 1000 m; flow 1.2 cc/s and 1.0 cc/s.
        let m = |z: f64, p: f64, q_cc: f64| PumpMove {
            depth_m: z,
            duration_s: 100.0,
            volume_m3: q_cc * 100.0 * 1e-6,
            power_w: p,
        };
        let l = pump_lines(&[m(0.0, 20.0, 1.2), m(1000.0, 30.0, 1.0)]).unwrap();
        assert!((l.power.intercept_w - 20.0).abs() < 1e-9);
        assert!((l.power.slope_w_per_m - 0.01).abs() < 1e-12);
        assert!((l.flow.intercept_m3_per_s - 1.2e-6).abs() < 1e-15);
        assert!((l.flow.slope_m3_per_s_per_m + 2e-10).abs() < 1e-18);
        // One depth: no slope, the duration-weighted mean.
        let one = pump_lines(&[m(990.0, 30.0, 1.0), m(995.0, 20.0, 1.0)]).unwrap();
        assert_eq!(one.power.slope_w_per_m, 0.0);
        assert!((one.power.intercept_w - 25.0).abs() < 1e-9);
        // Bleeds are not pumping.
        assert!(pump_lines(&[m(0.0, 20.0, -1.0)]).is_none());
    }

    #[test]
    fn pump_row_past_the_table_is_the_hydraulic_work() {
        // 3 and 9 J/cc at 100 and 300 m: k = (100 x 3 + 300 x 9) / (100^2
        // + 300^2) = 0.03 J/cc per m, 18 J/cc at 600 m; the flow (1 cc/s
        // on both rows) the last segment continued, so 18 W.
        let r = |z: f64, p: f64| PumpTableRow {
            depth_m: z,
            power_w: p,
            flow_m3_per_s: 1e-6,
        };
        let t = [r(100.0, 3.0), r(300.0, 9.0)];
        let row = pump_row_past_table(&t, 600.0).unwrap();
        assert!((row.power_w - 18.0).abs() < 1e-9, "{row:?}");
        assert!((row.flow_m3_per_s - 1e-6).abs() < 1e-18, "{row:?}");
        assert_eq!(row.depth_m, 600.0);
        // Not past the table: nothing.
        assert!(pump_row_past_table(&t, 300.0).is_none());
        assert!(pump_row_past_table(&[], 600.0).is_none());
    }

    #[test]
    fn pump_table_bins_by_depth_and_weights_by_duration() {
        let m = |z: f64, p: f64, t: f64, cc: f64| PumpMove {
            depth_m: z,
            duration_s: t,
            volume_m3: cc * 1e-6,
            power_w: p,
        };
        // Two moves at ~300 m (100 s at 10 W, 300 s at 20 W: 17.5 W over
        // 400 s, 500 cc), one at 900 m; surface pumping and bleeds out.
        let t = pump_table(
            &[
                m(302.0, 10.0, 100.0, 150.0),
                m(306.0, 20.0, 300.0, 350.0),
                m(903.0, 34.0, 100.0, 113.0),
                m(2.0, 50.0, 100.0, 200.0),
                m(500.0, 5.0, 100.0, -100.0),
            ],
            PUMP_TABLE_BIN_M,
            200.0,
        )
        .unwrap();
        assert_eq!(t.len(), 2);
        assert!((t[0].depth_m - 305.0).abs() < 1e-12);
        assert!((t[0].power_w - 17.5).abs() < 1e-12);
        assert!((t[0].flow_m3_per_s - 1.25e-6).abs() < 1e-18);
        assert!((t[1].power_w / t[1].flow_m3_per_s * 1e-6 - 34.0 / 1.13).abs() < 1e-9);
        // One depth (or under the span) gives no table.
        assert!(pump_table(&[m(903.0, 34.0, 100.0, 113.0)], 50.0, 200.0).is_none());
        assert!(
            pump_table(
                &[m(300.0, 9.0, 9.0, 9.0), m(420.0, 9.0, 9.0, 9.0)],
                50.0,
                200.0
            )
            .is_none()
        );
        // Through the model's rule: interpolated, the first row above it,
        // the last segment continued below.
        use crate::model::vehicle::pump_table_at;
        let r = |z: f64, p: f64, q: f64| PumpTableRow {
            depth_m: z,
            power_w: p,
            flow_m3_per_s: q,
        };
        let t = [r(100.0, 10.0, 2e-6), r(300.0, 20.0, 1e-6)];
        assert_eq!(pump_table_at(&t, 200.0), (15.0, 1.5e-6));
        assert_eq!(pump_table_at(&t, 0.0), (10.0, 2e-6));
        assert_eq!(pump_table_at(&t, 400.0), (25.0, 0.5e-6));
        assert_eq!(pump_table_at(&t, 900.0), (50.0, 0.5e-6));
    }

    #[test]
    fn density_profile_bins_and_extends() {
        // Linear 1025 + 0.005 z from 2 to 500 m.
        let ctd: Vec<_> = (2..=500)
            .map(|z| (z as f64, 1025.0 + 0.005 * z as f64))
            .collect();
        let t = density_profile(&ctd, 10.0, 600.0).unwrap();
        assert_eq!(t.depth_m[0], 0.0);
        assert_eq!(*t.depth_m.last().unwrap(), 600.0);
        let r600 = *t.density_kg_per_m3.last().unwrap();
        assert!((r600 - (1025.0 + 0.005 * 600.0)).abs() < 0.01, "{r600}");
        let m = crate::model::DensityModel::Table(t);
        assert!((m.density_kg_per_m3(255.0).unwrap() - 1026.275).abs() < 0.01);
        assert!(density_profile(&[(1.0, 1025.0)], 10.0, 0.0).is_none());
    }

    #[test]
    fn duty_and_packs() {
        assert_eq!(sensor_mean_power_w(0.2, 50.0, 100.0), (0.1, 0.5));
        assert_eq!(sensor_mean_power_w(0.2, 150.0, 100.0), (0.2, 1.0));
        assert_eq!(device_volts(DeviceRole::Pump, 24.0, Some(10.0)), 24.0);
        assert_eq!(device_volts(DeviceRole::Sensor, 24.0, Some(10.0)), 10.0);
        assert_eq!(device_volts(DeviceRole::Comms, 14.6, None), 14.6);
    }

    #[test]
    fn without_parses_names() {
        let all = |_| true;
        let w = Without::parse(&["hd-s,own-stall".into(), "hd-s".into()], all).unwrap();
        assert!(w.has(Fix::HdS) && w.has(Fix::OwnStall) && !w.has(Fix::TwoPacks));
        assert_eq!(w.names(), "own-stall,hd-s");
        let v = Without::parse(&["all".into()], Fix::in_vehicle).unwrap();
        assert!(!v.has(Fix::Accounting) && v.has(Fix::NeutralCap));
        let e = Without::parse(&["bands".into()], Fix::in_vehicle).unwrap_err();
        assert!(e.contains("`bands`") && e.contains("sensor-duty"), "{e}");
        assert_eq!(sampled_sensor_spacing(500.0, 2000.0), (0.5, 1.0));
    }
}
