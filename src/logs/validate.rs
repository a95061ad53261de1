//! Modelled against measured energy, dive by dive (Section 3.8): the model
//! flies each cycle as the log shows it (depth, each phase's |gamma| and
//! speed, the surface time), once with V_r through the water (the DAC taken
//! out) and once with the ground speed as V_r (the paper's "without DAC").

use super::{DeviceRole, Dive, DiveSkip, FlownDive};
use crate::model::ocean::DensityModel;
use crate::model::{
    CycleConditions, CycleSetting, Ecm, EnergyBreakdown, ModelError, PhaseSetting, Vehicle,
};

/// Which speed the model is given as V_r.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SpeedMode {
    /// Speed through the water, w / sin|gamma| (the DAC accounted for).
    Water,
    /// Speed over ground, water velocity plus DAC (the DAC ignored).
    Ground,
}

/// How [`cost_unrecorded_calls`] costs a call the records miss.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CallRule {
    /// The glider's own mean recorded call on every such dive.
    MeanCall,
    /// Where the log gives the surface period the records miss (the
    /// previous dive's `$GPS` to this dive's `$GPS1`), that period times
    /// the share of their surface period (`$GPS1` to `$GPS2`) the recorded
    /// calls spent on the phone; else the mean call.
    SurfaceGap,
}

/// One call [`cost_unrecorded_calls`] costed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CallCosted {
    /// Dive number.
    pub dive: u32,
    /// Comms time costed, s.
    pub call_s: f64,
    /// The surface period the records miss it was costed from (previous
    /// dive's `$GPS` to this dive's `$GPS1`), s; `None`: the mean call.
    pub gap_s: Option<f64>,
}

/// The calls [`cost_unrecorded_calls`] costed: on which dives, how long,
/// and from which dives' records.
#[derive(Debug, Clone, PartialEq)]
pub struct CallsCosted {
    /// Each dive whose records hold no call, with the comms time costed.
    pub costed: Vec<CallCosted>,
    /// The glider's mean recorded call, s.
    pub call_s: f64,
    /// The recorded calls' Iridium on-time over their surface periods
    /// (`$GPS1` to `$GPS2`), where the logs give those periods.
    pub call_share: Option<f64>,
    /// Dives whose records hold a call, the mean's source.
    pub from_dives: Vec<u32>,
    /// The comms power of those calls in their records, W.
    pub power_w: f64,
}

impl CallsCosted {
    /// The dives costed a call.
    pub fn dives(&self) -> Vec<u32> {
        self.costed.iter().map(|c| c.dive).collect()
    }

    /// The warning naming what was costed.
    pub fn warning(&self) -> String {
        let ids = |v: &[u32]| v.iter().map(u32::to_string).collect::<Vec<_>>().join(", ");
        let gap: Vec<String> = self
            .costed
            .iter()
            .filter_map(|c| {
                c.gap_s
                    .map(|g| format!("{} {:.0} s of {g:.0}", c.dive, c.call_s))
            })
            .collect();
        let mean: Vec<u32> = self
            .costed
            .iter()
            .filter(|c| c.gap_s.is_none())
            .map(|c| c.dive)
            .collect();
        let mut parts = Vec::new();
        if let (false, Some(share)) = (gap.is_empty(), self.call_share) {
            parts.push(format!(
                "from the glider's own fixes, the surface period before each dive its records miss (the previous dive's $GPS to its $GPS1) times {share:.3}, the share of their surface period ($GPS1 to $GPS2) the recorded calls spent on the phone: dive {}",
                gap.join(", dive ")
            ));
        }
        if !mean.is_empty() {
            parts.push(format!(
                "dive(s) {}: the glider's own mean recorded call, {:.0} s",
                ids(&mean),
                self.call_s
            ));
        }
        format!(
            "dive(s) {}: the device records hold no call (no Iridium on-time), though a Seaglider calls at every surfacing: each is costed a call at {:.2} W (the Iridium records of dive(s) {}), {}; `--without calls` costs none, `--without call-gap` the mean call on every one",
            ids(&self.dives()),
            self.power_w,
            ids(&self.from_dives),
            parts.join("; ")
        )
    }
}

/// A Seaglider calls home at every surfacing, but one that takes a new
/// `$GPS1` after the call starts its device records there, so the call
/// before the dive is in its counter and not in its records (SG561 dives
/// 3-6 and 9: 1.40-2.33 kJ past every record; SG249 dives 11-12). Each
/// dive with device records holding no comms on-time (and no comms time
/// of its own) is given a call, by `rule` ([`CallRule`]): the surface
/// period its records miss (the previous dive's end fix to its
/// `first_fix_time_s`, where the dive before it is among `dives`) times
/// the recorded calls' share of their own surface periods, or the mean
/// comms on-time of the dives whose records hold one. `None` (nothing
/// changed) where no dive lacks a call or none records one.
pub fn cost_unrecorded_calls<'a>(
    dives: impl IntoIterator<Item = &'a mut Dive>,
    rule: CallRule,
) -> Option<CallsCosted> {
    let mut dives: Vec<&mut Dive> = dives.into_iter().collect();
    let call_of = |d: &Dive| {
        d.devices
            .as_ref()
            .filter(|l| !l.devices.is_empty())
            .map(|l| l.on_time_s(DeviceRole::Comms))
    };
    let rec: Vec<(u32, f64)> = dives
        .iter()
        .filter_map(|d| call_of(d).filter(|t| *t > 0.0).map(|t| (d.id, t)))
        .collect();
    if rec.is_empty() {
        return None;
    }
    let call_s = rec.iter().map(|r| r.1).sum::<f64>() / rec.len() as f64;
    let recorded = |d: &&&mut Dive| rec.iter().any(|r| r.0 == d.id);
    let energy_j: f64 = dives
        .iter()
        .filter(&recorded)
        .filter_map(|d| d.devices.as_ref().map(|l| l.energy_j(DeviceRole::Comms)))
        .sum();
    let power_w = energy_j / (call_s * rec.len() as f64);
    // The recorded calls' share of their surface periods ($GPS1 to $GPS2).
    let period = |d: &Dive| {
        d.first_fix_time_s
            .map(|t| d.start_fix.time_s - t)
            .filter(|p| *p > 0.0)
    };
    let periods: Vec<f64> = dives
        .iter()
        .filter(&recorded)
        .filter_map(|d| period(d))
        .collect();
    let call_share = (periods.len() == rec.len())
        .then(|| rec.iter().map(|r| r.1).sum::<f64>() / periods.iter().sum::<f64>())
        .filter(|s| s.is_finite() && *s > 0.0 && *s <= 1.0);
    // Each dive's surface period its records miss: the previous dive's
    // end fix to its first fix.
    let ends: Vec<(u32, f64)> = dives.iter().map(|d| (d.id, d.end_fix.time_s)).collect();
    let gap_of = |d: &Dive| {
        let prev = ends.iter().find(|e| e.0 + 1 == d.id)?.1;
        d.first_fix_time_s.map(|t| t - prev).filter(|g| *g > 0.0)
    };
    let mut costed = Vec::new();
    for d in dives.iter_mut() {
        if call_of(d) == Some(0.0) && d.comms_time_s == 0.0 {
            let gap_s = match (rule, call_share) {
                (CallRule::SurfaceGap, Some(_)) => gap_of(d),
                _ => None,
            };
            let s = match (gap_s, call_share) {
                (Some(g), Some(share)) => g * share,
                _ => call_s,
            };
            d.comms_time_s = s;
            costed.push(CallCosted {
                dive: d.id,
                call_s: s,
                gap_s,
            });
        }
    }
    (!costed.is_empty()).then(|| CallsCosted {
        costed,
        call_s,
        call_share,
        from_dives: rec.iter().map(|r| r.0).collect(),
        power_w,
    })
}

/// Energy the model gives for a flown dive, J, or why it gives none.
pub fn model_energy_j(ecm: &Ecm, flown: &FlownDive, mode: SpeedMode) -> Result<f64, DiveSkip> {
    model_energy(ecm, flown, mode).map(|e| e.total)
}

/// [`model_energy_j`] term by term (buoyancy engine, pitch, control,
/// sensors, comms), J.
pub fn model_energy(
    ecm: &Ecm,
    flown: &FlownDive,
    mode: SpeedMode,
) -> Result<EnergyBreakdown, DiveSkip> {
    let mut total = EnergyBreakdown::default();
    for (i, c) in flown.cycles.iter().enumerate() {
        let speed = |p: &super::flown::FlownPhase| match mode {
            SpeedMode::Water => p.water_speed_mps(),
            SpeedMode::Ground => p.ground_speed_mps(flown.dac),
        };
        let setting = CycleSetting {
            descent: PhaseSetting::from_deg(speed(&c.descent), c.descent.gamma_abs_deg),
            ascent: PhaseSetting::from_deg(speed(&c.ascent), c.ascent.gamma_abs_deg),
            depth_m: c.depth_m,
        };
        // The surface time and calls belong to the dive, once.
        let cond = CycleConditions {
            current_down_mps: 0.0,
            t_add_s: if i == 0 { flown.surface_time_s } else { 0.0 },
            t_com_s: if i == 0 { flown.comms_time_s } else { 0.0 },
        };
        let r = ecm.evaluate(&setting, &cond);
        match r.energy {
            Some(e) => total = total.add(&e),
            None => {
                let why: Vec<String> = r
                    .descent
                    .violations
                    .as_slice()
                    .iter()
                    .chain(r.ascent.violations.as_slice())
                    .map(|v| v.to_string())
                    .collect();
                return Err(DiveSkip::NoModelEnergy {
                    cycle: i + 1,
                    violations: why.join("; "),
                });
            }
        }
    }
    Ok(total)
}

/// The energy to compare with the model: the counters' energy less the
/// roll motor's where the log records it (the ECM has no roll, and Section
/// 3.8 subtracts it), J.
pub fn measured_energy_j(dive: &Dive) -> Option<f64> {
    let e = dive.energy?;
    let roll = dive
        .devices
        .as_ref()
        .map(|d| d.energy_j(DeviceRole::Roll))
        .unwrap_or(0.0);
    Some(e.energy_j - roll)
}

/// One dive's validation.
#[derive(Debug, Clone, PartialEq)]
pub struct DiveValidation {
    /// Dive number.
    pub dive: u32,
    /// Deepest depth, m.
    pub max_depth_m: f64,
    /// Number of cycles modelled.
    pub cycles: usize,
    /// Measured energy (less roll), J.
    pub measured_j: f64,
    /// Model with V_r through the water, J.
    pub model_water_j: f64,
    /// Model with ground speed as V_r, J.
    pub model_ground_j: f64,
    /// The model with V_r through the water, term by term, J.
    pub model_water_terms: EnergyBreakdown,
}

impl DiveValidation {
    /// Percentage error of the model with DAC, (model - measured) / measured * 100.
    pub fn error_water_pct(&self) -> f64 {
        100.0 * (self.model_water_j - self.measured_j) / self.measured_j
    }
    /// Percentage error of the model without DAC.
    pub fn error_ground_pct(&self) -> f64 {
        100.0 * (self.model_ground_j - self.measured_j) / self.measured_j
    }
}

/// MAPE over dives, percent; NaN for none.
pub fn mape_pct(errors_pct: impl Iterator<Item = f64>) -> f64 {
    let (mut s, mut n) = (0.0, 0usize);
    for e in errors_pct {
        s += e.abs();
        n += 1;
    }
    if n == 0 { f64::NAN } else { s / n as f64 }
}

/// The validation of a set of dives.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ValidationSummary {
    /// Dives compared.
    pub dives: Vec<DiveValidation>,
    /// Dives left out, with the reason.
    pub skipped: Vec<(u32, DiveSkip)>,
}

impl ValidationSummary {
    /// MAPE of the model with DAC, percent.
    pub fn mape_water_pct(&self) -> f64 {
        mape_pct(self.dives.iter().map(|d| d.error_water_pct()))
    }
    /// MAPE of the model without DAC, percent.
    pub fn mape_ground_pct(&self) -> f64 {
        mape_pct(self.dives.iter().map(|d| d.error_ground_pct()))
    }
}

/// Validates one dive; `Err(reason)` when it cannot be compared.
pub fn validate_dive(
    ecm: &Ecm,
    dive: &Dive,
    flown: &FlownDive,
) -> Result<DiveValidation, DiveSkip> {
    let measured = measured_energy_j(dive).ok_or(DiveSkip::NoCounterReading)?;
    if !(measured > 0.0) {
        return Err(DiveSkip::MeasuredNotPositive {
            measured_j: measured,
        });
    }
    let terms = model_energy(ecm, flown, SpeedMode::Water)?;
    let water = terms.total;
    let ground = model_energy_j(ecm, flown, SpeedMode::Ground)?;
    Ok(DiveValidation {
        dive: dive.id,
        max_depth_m: flown
            .cycles
            .iter()
            .map(|c| c.max_depth_m)
            .fold(0.0, f64::max),
        cycles: flown.cycles.len(),
        measured_j: measured,
        model_water_j: water,
        model_ground_j: ground,
        model_water_terms: terms,
    })
}

/// Validates dives paired with their flown forms (`Err` = why a dive cannot be flown).
pub fn validate_dives(
    ecm: &Ecm,
    dives: &[(&Dive, Result<FlownDive, DiveSkip>)],
) -> ValidationSummary {
    let mut out = ValidationSummary::default();
    for (d, f) in dives {
        match f
            .as_ref()
            .map_err(|e| e.clone())
            .and_then(|f| validate_dive(ecm, d, f))
        {
            Ok(v) => out.dives.push(v),
            Err(e) => out.skipped.push((d.id, e)),
        }
    }
    out
}

/// A dive may go this far past the depth a vehicle's density model (or
/// rating) holds to and still be modelled, extrapolated, m: the larger of
/// this and [`EXTRAPOLATE_FRACTION`] of that depth.
pub const EXTRAPOLATE_MIN_M: f64 = 20.0;
/// The fraction of the modelled depth range a dive may go past it.
pub const EXTRAPOLATE_FRACTION: f64 = 0.02;

/// The vehicle to model flown dives with: where some dives' cycle depths
/// go past the deepest depth `vehicle`'s density model holds to (a table's
/// last row, a fit's stated range) by at most the tolerance (the larger of
/// [`EXTRAPOLATE_MIN_M`] and [`EXTRAPOLATE_FRACTION`] of that depth), the
/// density is continued on its deepest gradient (a table gets one row more;
/// a fit's range is widened, the fit continued), with a warning naming
/// them. Dives further past are left to be skipped with their reason. (The
/// rated depth skips no flown dive.) The vehicle unchanged and `None` when
/// no dive needs it.
pub fn extend_to_dives(
    vehicle: &Vehicle,
    dives: &[&FlownDive],
) -> Result<(Vehicle, Option<String>), ModelError> {
    vehicle.validate()?;
    let range_m = vehicle.environment.density.valid_depth_m();
    let tol_m = EXTRAPOLATE_MIN_M.max(EXTRAPOLATE_FRACTION * range_m);
    let mut ids = Vec::new();
    let mut deepest_m = range_m;
    for d in dives {
        let z = d.cycles.iter().map(|c| c.depth_m).fold(0.0, f64::max);
        if z > range_m && z <= range_m + tol_m {
            ids.push(d.id.to_string());
            deepest_m = deepest_m.max(z);
        }
    }
    if ids.is_empty() {
        return Ok((vehicle.clone(), None));
    }
    let mut v = vehicle.clone();
    let density = &mut v.environment.density;
    if density.max_depth_m() < deepest_m {
        match density {
            DensityModel::Table(t) => {
                let n = t.depth_m.len();
                let (z1, r1) = (t.depth_m[n - 1], t.density_kg_per_m3[n - 1]);
                let slope = if n >= 2 {
                    (r1 - t.density_kg_per_m3[n - 2]) / (z1 - t.depth_m[n - 2])
                } else {
                    0.0
                };
                t.depth_m.push(deepest_m);
                t.density_kg_per_m3.push(r1 + slope * (deepest_m - z1));
            }
            DensityModel::Polynomial(p) => p.max_depth_m = Some(deepest_m),
        }
    }
    // The extension must itself be a valid vehicle (a fit continued out of
    // seawater is not): else the dives stay past the range, and are skipped.
    if Ecm::new(&v).is_err() {
        return Ok((vehicle.clone(), None));
    }
    let warning = format!(
        "dive(s) {} reach {:.1} m, past the {range_m:.1} m the density profile of {} holds to by at most {tol_m:.0} m (the tolerance: the larger of {EXTRAPOLATE_MIN_M} m and {} % of that depth): modelled with the density continued on its deepest gradient, not skipped",
        ids.join(", "),
        deepest_m,
        vehicle.name,
        EXTRAPOLATE_FRACTION * 100.0
    );
    Ok((v, Some(warning)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::logs::{DeviceLog, DeviceUse, Fix};

    /// Dive `id` ending at `end_s`, its first fix at `first_s`, `start_s`
    /// its last before diving, with `call_s` of Iridium at 3 W in its records.
    fn dive(id: u32, first_s: f64, start_s: f64, end_s: f64, call_s: f64) -> Dive {
        let fix = |t| Fix {
            time_s: t,
            lat_deg: 50.0,
            lon_deg: 0.0,
        };
        let dev = |name: &str, role, t: f64| DeviceUse {
            name: name.into(),
            role,
            on_time_s: t,
            energy_j: 3.0 * t,
        };
        Dive {
            id,
            source: "synthetic".into(),
            samples: Vec::new(),
            start_fix: fix(start_s),
            end_fix: fix(end_s),
            first_fix_time_s: Some(first_s),
            energy: None,
            own_dac: None,
            own_dac_qc: None,
            comms_time_s: call_s,
            devices: Some(DeviceLog {
                devices: vec![
                    dev("Iridium", DeviceRole::Comms, call_s),
                    dev("CTD", DeviceRole::Sensor, 100.0),
                ],
                ..Default::default()
            }),
        }
    }

    #[test]
    fn a_call_the_records_miss_is_costed_from_its_own_surface_gap() {
        // Dive 1 records its call: 400 s of its 500 s surface period
        // ($GPS1 at 0, $GPS2 at 500): share 0.8. Dive 2's $GPS1 comes
        // 1000 s after dive 1's $GPS (at 10500): 800 s costed. Dive 4 has
        // no dive 3 before it: the mean call, 400 s.
        let mut d = [
            dive(1, 0.0, 500.0, 10_500.0, 400.0),
            dive(2, 11_500.0, 11_700.0, 20_000.0, 0.0),
            dive(4, 40_000.0, 40_200.0, 50_000.0, 0.0),
        ];
        let c = cost_unrecorded_calls(d.iter_mut(), CallRule::SurfaceGap).unwrap();
        assert_eq!(c.call_share, Some(0.8));
        assert_eq!(
            (c.call_s, c.power_w, c.from_dives.clone()),
            (400.0, 3.0, vec![1])
        );
        assert_eq!(
            c.costed,
            vec![
                CallCosted {
                    dive: 2,
                    call_s: 800.0,
                    gap_s: Some(1000.0)
                },
                CallCosted {
                    dive: 4,
                    call_s: 400.0,
                    gap_s: None
                },
            ]
        );
        assert_eq!((d[1].comms_time_s, d[2].comms_time_s), (800.0, 400.0));
        assert!(
            c.warning().contains("dive 2 800 s of 1000"),
            "{}",
            c.warning()
        );
        // The mean-call rule (`--without call-gap`): 400 s on both.
        let mut d2 = [
            dive(1, 0.0, 500.0, 10_500.0, 400.0),
            dive(2, 11_500.0, 11_700.0, 20_000.0, 0.0),
        ];
        let c = cost_unrecorded_calls(d2.iter_mut(), CallRule::MeanCall).unwrap();
        assert_eq!(c.costed[0].gap_s, None);
        assert_eq!(d2[1].comms_time_s, 400.0);
    }
}
