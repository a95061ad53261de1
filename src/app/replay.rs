//! `replay`: a real deployment against the planner. Each dive becomes a
//! leg (its fix before to its fix after), its measured DAC the leg's
//! current; per leg and in total: the energy the glider used (counters),
//! the model's energy for the settings the pilot flew, and the plan's
//! energy for the same leg inside the same envelope, with km/day each
//! ([`crate::logs::replay`]). This file reads the envelopes, and writes
//! the table, CSV, JSON and figure.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::AppError;
use crate::io::IoError;
use crate::io::json::{MAX_JSON_BYTES, parse_explained, read_text};
use crate::io::logs::pilot::read_pilot_params;
use crate::logs::envelope::seaglider_envelope;
use crate::logs::replay::{Replay, ReplayInput, ReplayLeg, replay};
use crate::logs::{DiveSet, GlideAngleSource, estimate_dac, flown_dive};
use crate::model::{Ecm, Envelope, Vehicle};

/// Which envelope the plan of each leg keeps.
#[derive(Debug, Clone, PartialEq)]
pub enum EnvelopeChoice {
    /// The vehicle file's own `envelope`.
    Vehicle,
    /// Each dive's own pilot parameters (`$SPEED_LIMITS`, `$T_DIVE`, ...
    /// of its `.log` or `.nc`), over the vehicle's envelope for what the
    /// log does not give; a dive without such a log keeps the vehicle's.
    FromLogs,
    /// An envelope file (JSON, the vehicle file's `envelope` object),
    /// tightening the vehicle's as a mission's does.
    File(PathBuf),
}

/// What to replay.
#[derive(Debug, Clone)]
pub struct ReplayRequest {
    /// The vehicle (its model and its envelope).
    pub vehicle: Vehicle,
    /// The dives read from the logs.
    pub dives: DiveSet,
    /// Where each record's gliding angle comes from.
    pub angle: GlideAngleSource,
    /// The envelope the plans keep.
    pub envelope: EnvelopeChoice,
}

/// A replayed deployment with what a pilot should know.
#[derive(Debug, Clone)]
pub struct ReplayReport {
    /// The vehicle's name.
    pub vehicle: String,
    /// The legs and the dives left out.
    pub replay: Replay,
    /// Where the envelope came from, and anything defaulted.
    pub notes: Vec<String>,
}

/// The log a dive's pilot parameters are in: a `.nc` source itself, the
/// `.log` of an `.eng + .log` pair; `None` for other logs (Slocum, CSV).
fn pilot_log(source: &str) -> Option<PathBuf> {
    let ends = |s: &str, ext: &str| {
        Path::new(s)
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case(ext))
    };
    let last = source.rsplit(" + ").next()?.trim();
    (ends(last, "nc") || ends(last, "log")).then(|| PathBuf::from(last))
}

/// An envelope file (the JSON of a vehicle's `envelope`) tightening
/// `vehicle`'s, checked as a vehicle file's envelope is: a bad field is
/// named with the file and line.
fn read_envelope(path: &Path, vehicle: &Vehicle) -> Result<Envelope, AppError> {
    let file = path.display().to_string();
    let text = read_text(path, MAX_JSON_BYTES)?;
    let e: Envelope = parse_explained(&text, &file)?;
    let mut v = vehicle.clone();
    v.envelope = vehicle.envelope.tightened_by(&e);
    v.validate().map_err(|m| {
        // The file is the `envelope` object itself.
        let field = m.path().strip_prefix("envelope.").unwrap_or(m.path());
        IoError::invalid(&file, &text, field, m.message())
    })?;
    Ok(v.envelope)
}

/// Replays the dives of `req`: estimates each one's DAC, flies it in the
/// model, plans its leg. Bad input (a vehicle the model refuses, an
/// unreadable envelope or pilot log) is `Err`; a dive that cannot be
/// replayed is listed in the result's `skipped` with the reason.
pub fn replay_deployment(req: &ReplayRequest) -> Result<ReplayReport, AppError> {
    let ecm = Ecm::new(&req.vehicle).map_err(AppError::VehicleModel)?;
    let mut notes = Vec::new();
    let file_envelope = match &req.envelope {
        EnvelopeChoice::File(p) => {
            let e = read_envelope(p, &req.vehicle)?;
            notes.push(format!(
                "envelope: {} tightening the vehicle's",
                p.display()
            ));
            Some(e)
        }
        EnvelopeChoice::Vehicle => {
            notes.push(format!("envelope: the vehicle's ({})", req.vehicle.name));
            None
        }
        EnvelopeChoice::FromLogs => None,
    };
    let mut skipped: Vec<(u32, String)> = req
        .dives
        .skipped
        .iter()
        .map(|s| (s.dive, s.reason.clone()))
        .collect();
    let mut flown = Vec::new();
    let mut without_log = Vec::new();
    for d in &req.dives.dives {
        let est = match estimate_dac(d, &req.angle) {
            Ok(Ok(e)) => e,
            Ok(Err(why)) => {
                skipped.push((d.id, why.to_string()));
                continue;
            }
            Err(e) => {
                return Err(AppError::Argument {
                    flag: "--vehicle".into(),
                    message: e.to_string(),
                });
            }
        };
        let f = match flown_dive(d, &est) {
            Ok(f) => f,
            Err(why) => {
                skipped.push((d.id, why.to_string()));
                continue;
            }
        };
        let envelope = match (&req.envelope, &file_envelope) {
            (_, Some(e)) => e.clone(),
            (EnvelopeChoice::FromLogs, _) => match pilot_log(&d.source) {
                Some(p) => {
                    let params = read_pilot_params(&p)?;
                    let file = p.display().to_string();
                    let (e, _) = seaglider_envelope(&params, &req.vehicle.envelope, &file);
                    e.validate().map_err(|m| IoError::Invalid {
                        file,
                        line: 0,
                        path: m.path().to_string(),
                        message: format!("{} (from the pilot's parameters)", m.message()),
                    })?;
                    e
                }
                None => {
                    without_log.push(d.id);
                    req.vehicle.envelope.clone()
                }
            },
            _ => req.vehicle.envelope.clone(),
        };
        flown.push((d, f, envelope));
    }
    if matches!(req.envelope, EnvelopeChoice::FromLogs) {
        notes.push(
            "envelope: each dive's own pilot parameters ($SPEED_LIMITS, $GLIDE_SLOPE, $T_DIVE, \
             $T_MISSION, $D_TGT, $D_ABORT of its log), the vehicle's for the rest"
                .into(),
        );
        if !without_log.is_empty() {
            notes.push(format!(
                "warning: dives {} have no Seaglider log with pilot parameters: their legs keep the vehicle's envelope ({})",
                join_ids(&without_log),
                req.vehicle.name
            ));
        }
    }
    let inputs: Vec<ReplayInput<'_>> = flown
        .iter()
        .map(|(d, f, e)| ReplayInput {
            dive: d,
            flown: f,
            envelope: e.clone(),
        })
        .collect();
    let mut r = replay(&ecm, &inputs);
    r.skipped.extend(skipped);
    r.skipped.sort_by_key(|s| s.0);
    if req.vehicle.envelope.is_empty() && file_envelope.is_none() {
        notes.push(format!(
            "warning: {} has no operating envelope: the plans keep only its physical limits and the search box",
            req.vehicle.name
        ));
    }
    Ok(ReplayReport {
        vehicle: req.vehicle.name.clone(),
        replay: r,
        notes,
    })
}

fn join_ids(ids: &[u32]) -> String {
    ids.iter()
        .map(|i| i.to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

/// The CSV header of [`ReplayReport::csv`].
pub const CSV_HEADER: &str = "dive,length_m,dac_north_mps,dac_east_mps,pilot_gamma_deg,pilot_speed_mps,pilot_depth_m,measured_j,measured_km_per_day,model_j,model_km_per_day,model_error_pct,model_on_track_j,plan_j,plan_km_per_day,plan_descent_speed_mps,plan_descent_gamma_deg,plan_ascent_speed_mps,plan_ascent_gamma_deg,plan_depth_m,saving_pct,saving_shown,binding,pilot_outside_envelope,plan_reason";

fn plan_cells(l: &ReplayLeg) -> [String; 8] {
    match &l.plan {
        Ok(p) => {
            let s = &p.flight.setting;
            [
                format!("{:.1}", p.flight.energy_j.total),
                format!("{:.3}", l.plan_km_per_day().unwrap_or(f64::NAN)),
                format!("{:.4}", s.descent.speed_mps),
                format!("{:.3}", s.descent.gamma_rad.to_degrees()),
                format!("{:.4}", s.ascent.speed_mps),
                format!("{:.3}", s.ascent.gamma_rad.to_degrees()),
                format!("{:.1}", s.depth_m),
                format!("{:.2}", l.saving_pct().unwrap_or(f64::NAN)),
            ]
        }
        Err(_) => Default::default(),
    }
}

fn outside(l: &ReplayLeg) -> String {
    l.pilot_outside.join("; ")
}

impl ReplayReport {
    /// One row per leg (`--output`), [`CSV_HEADER`] first.
    pub fn csv(&self) -> String {
        let mut s = format!("{CSV_HEADER}\n");
        for l in &self.replay.legs {
            let [pj, pk, dv, dg, av, ag, pd, sv] = plan_cells(l);
            let shown = match l.saving_shown() {
                Some(true) => "yes",
                Some(false) => "not shown",
                None => "",
            };
            let binding = l
                .plan
                .as_ref()
                .map(|p| p.binding.join("; "))
                .unwrap_or_default();
            let reason = l.plan.as_ref().err().cloned().unwrap_or_default();
            let _ = writeln!(
                s,
                "{},{:.1},{:.4},{:.4},{:.2},{:.4},{:.1},{:.1},{:.3},{:.1},{:.3},{:.2},{},{pj},{pk},{dv},{dg},{av},{ag},{pd},{sv},{shown},\"{binding}\",\"{}\",\"{}\"",
                l.dive,
                l.length_m,
                l.dac.north_mps,
                l.dac.east_mps,
                l.pilot_gamma_deg,
                l.pilot_speed_mps,
                l.pilot_depth_m,
                l.measured_j,
                l.measured_km_per_day(),
                l.model_j,
                l.model_km_per_day(),
                l.model_error_pct,
                l.model_on_track_j()
                    .map_or(String::new(), |j| format!("{j:.1}")),
                outside(l).replace('"', "'"),
                reason.replace('"', "'"),
            );
        }
        s
    }

    /// The table the command prints: per leg, then the totals and the
    /// verdict on the saving.
    pub fn table(&self) -> String {
        let mut s = format!("vehicle: {}\n", self.vehicle);
        for n in &self.notes {
            let _ = writeln!(s, "{n}");
        }
        let _ = writeln!(
            s,
            "{:>5} {:>7} {:>6} {:>5} {:>6} | {:>9} {:>7} | {:>9} {:>7} {:>6} {:>9} | {:>9} {:>7} {:>5} {:>5} {:>6} | {:>7} {:<9} binding",
            "dive",
            "km",
            "DAC",
            "gam",
            "V_r",
            "meas kJ",
            "km/d",
            "model kJ",
            "km/d",
            "err %",
            "track kJ",
            "plan kJ",
            "km/d",
            "gam",
            "V_r",
            "z m",
            "save %",
            "shown",
        );
        for l in &self.replay.legs {
            let dac = l.dac.north_mps.hypot(l.dac.east_mps);
            let _ = write!(
                s,
                "{:>5} {:>7.2} {:>6.3} {:>5.1} {:>6.3} | {:>9.2} {:>7.2} | {:>9.2} {:>7.2} {:>+6.1} {:>9} | ",
                l.dive,
                l.length_m / 1e3,
                dac,
                l.pilot_gamma_deg,
                l.pilot_speed_mps,
                l.measured_j / 1e3,
                l.measured_km_per_day(),
                l.model_j / 1e3,
                l.model_km_per_day(),
                l.model_error_pct,
                l.model_on_track_j()
                    .map_or("-".to_string(), |j| format!("{:.2}", j / 1e3)),
            );
            match &l.plan {
                Ok(p) => {
                    let st = &p.flight.setting;
                    let _ = writeln!(
                        s,
                        "{:>9.2} {:>7.2} {:>5.1} {:>5.3} {:>6.0} | {:>+7.1} {:<9} {}",
                        p.flight.energy_j.total / 1e3,
                        l.plan_km_per_day().unwrap_or(f64::NAN),
                        0.5 * (st.descent.gamma_rad + st.ascent.gamma_rad).to_degrees(),
                        0.5 * (st.descent.speed_mps + st.ascent.speed_mps),
                        st.depth_m,
                        l.saving_pct().unwrap_or(f64::NAN),
                        if l.saving_shown() == Some(true) {
                            "yes"
                        } else {
                            "not shown"
                        },
                        p.binding.join(", ")
                    );
                }
                Err(why) => {
                    let _ = writeln!(s, "no plan: {why}");
                }
            }
            if !l.pilot_outside.is_empty() {
                let _ = writeln!(
                    s,
                    "      dive {}: the pilot's flight breaks, in the model: {}",
                    l.dive,
                    outside(l)
                );
            }
        }
        for (d, why) in &self.replay.skipped {
            let _ = writeln!(s, "dive {d}: not replayed: {why}");
        }
        match self.replay.totals() {
            Some(t) => {
                let _ = writeln!(
                    s,
                    "total over {} legs, {:.2} km: measured {:.2} kJ at {:.2} km/day; model (pilot's settings) {:.2} kJ at {:.2} km/day, error {:+.1} % (MAPE {:.1} %); plan {:.2} kJ at {:.2} km/day",
                    t.legs,
                    t.length_m / 1e3,
                    t.measured_j / 1e3,
                    t.km_per_day(t.measured_time_s),
                    t.model_j / 1e3,
                    t.km_per_day(t.model_time_s),
                    t.model_error_pct(),
                    t.model_mape_pct,
                    t.plan_j / 1e3,
                    t.km_per_day(t.plan_time_s),
                );
                let _ = writeln!(
                    s,
                    "saving against the model's energy for the pilot's settings: {:.1} % ({})",
                    t.saving_pct(),
                    if t.saving_shown() {
                        "larger than the model's MAPE on these dives"
                    } else {
                        "not shown: no larger than the model's MAPE on these dives"
                    }
                );
            }
            None => s.push_str("no leg could be planned: no totals\n"),
        }
        s
    }

    /// The `--json` report.
    pub fn json(&self) -> serde_json::Value {
        let num = |x: f64| {
            if x.is_finite() {
                serde_json::json!(x)
            } else {
                serde_json::Value::Null
            }
        };
        let legs: Vec<_> = self
            .replay
            .legs
            .iter()
            .map(|l| {
                let plan = match &l.plan {
                    Ok(p) => {
                        let st = &p.flight.setting;
                        serde_json::json!({
                            "energy_j": p.flight.energy_j.total,
                            "time_s": p.flight.time_s,
                            "km_per_day": l.plan_km_per_day().map(num),
                            "cycles": p.flight.cycles,
                            "descent": {"speed_mps": st.descent.speed_mps, "gamma_deg": st.descent.gamma_rad.to_degrees()},
                            "ascent": {"speed_mps": st.ascent.speed_mps, "gamma_deg": st.ascent.gamma_rad.to_degrees()},
                            "depth_m": st.depth_m,
                            "binding": p.binding,
                        })
                    }
                    Err(why) => serde_json::json!({"infeasible": why}),
                };
                serde_json::json!({
                    "dive": l.dive,
                    "start": {"time_s": l.start.time_s, "lat_deg": l.start.lat_deg, "lon_deg": l.start.lon_deg},
                    "end": {"time_s": l.end.time_s, "lat_deg": l.end.lat_deg, "lon_deg": l.end.lon_deg},
                    "length_m": l.length_m,
                    "dac": {"north_mps": l.dac.north_mps, "east_mps": l.dac.east_mps},
                    "measured": {"energy_j": l.measured_j, "energy_no_roll_j": l.measured_no_roll_j, "time_s": l.measured_time_s, "km_per_day": num(l.measured_km_per_day())},
                    "model": {"energy_j": l.model_j, "time_s": l.model_time_s, "km_per_day": num(l.model_km_per_day()), "error_pct": num(l.model_error_pct),
                        "on_track": match &l.model_on_track {
                            Ok(f) => serde_json::json!({"energy_j": f.energy_j.total, "time_s": f.time_s, "cycles": f.cycles}),
                            Err(why) => serde_json::json!({"infeasible": why}),
                        }},
                    "pilot": {"gamma_deg": l.pilot_gamma_deg, "speed_mps": l.pilot_speed_mps, "depth_m": l.pilot_depth_m, "cycles": l.pilot_cycles, "outside_limits": l.pilot_outside},
                    "plan": plan,
                    "saving_pct": l.saving_pct().map(num),
                    "saving_shown": l.saving_shown(),
                })
            })
            .collect();
        let totals = self.replay.totals().map(|t| {
            serde_json::json!({
                "legs": t.legs,
                "length_m": t.length_m,
                "measured_j": t.measured_j,
                "measured_no_roll_j": t.measured_no_roll_j,
                "model_j": t.model_j,
                "plan_j": t.plan_j,
                "measured_km_per_day": num(t.km_per_day(t.measured_time_s)),
                "model_km_per_day": num(t.km_per_day(t.model_time_s)),
                "plan_km_per_day": num(t.km_per_day(t.plan_time_s)),
                "model_error_pct": num(t.model_error_pct()),
                "model_mape_pct": num(t.model_mape_pct),
                "saving_pct": num(t.saving_pct()),
                "saving_shown": t.saving_shown(),
            })
        });
        serde_json::json!({
            "vehicle": self.vehicle,
            "notes": self.notes,
            "legs": legs,
            "skipped": self.replay.skipped.iter().map(|(d, r)| serde_json::json!({"dive": d, "reason": r})).collect::<Vec<_>>(),
            "totals": totals,
        })
    }

    /// The HTML report (`--report`): notes, totals, the figure, the legs.
    pub fn report_html(&self) -> Result<String, AppError> {
        let fig = crate::render::replay::replay_figure(&self.vehicle, &self.replay);
        crate::render::replay_report::replay_report(&self.json(), &fig).map_err(|e| {
            AppError::Output {
                file: "the replay report".into(),
                message: e.to_string(),
            }
        })
    }

    /// The figure (`--plot`), encoded as `path`'s extension says.
    pub fn plot(&self, path: &Path) -> Result<Vec<u8>, AppError> {
        let fig = crate::render::replay::replay_figure(&self.vehicle, &self.replay);
        Ok(crate::render::plot::draw_bytes(&fig, path)?)
    }
}
