//! `replan`'s forecast corrected by the glider's own currents
//! (`current.correct_with_logs`): the misfits of the recent dives (their
//! measured DAC less the forecast's) spread near the glider by optimal
//! interpolation (`current::correct`) and added to the forecast before the
//! legs are built in it.

use super::{AppError, LoadedMission};
use crate::current::Ocean;
use crate::current::correct::{DacCorrection, LatLonBox};
use crate::io::mission::{CorrectWithLogs, MissionSpec};
use crate::logs::misfit::{DiveDac, dive_misfits};
use crate::logs::{Dive, GlideAngleSource};
use crate::model::{GlideModel, Vehicle};
use crate::plan::doc::replan::CurrentCorrectionDoc;
use crate::plan::{Position, WaterUse};

/// Most recent dives the correction takes (the solve is cubic in them).
pub const MAX_CORRECTION_DIVES: usize = 200;

/// Dives older than this many time scales before the re-plan's start are
/// left out: their weight there is below exp(-4.5) = 1 %.
const TIME_SCALES_BACK: f64 = 3.0;

/// Corrects `ocean`'s current with `dives` (in dive order; the recent ones
/// within three time scales of `time_s` are used) as at `time_s`, over
/// `cover`. Says what was done, and why not when it was not, in the doc;
/// dives that gave no misfit are named in the warnings. Also gives the
/// dives' measured DACs.
pub fn correct_ocean(
    ocean: &mut Ocean,
    dives: &[&Dive],
    vehicle: &Vehicle,
    settings: &CorrectWithLogs,
    time_s: f64,
    cover: LatLonBox,
    warnings: &mut Vec<String>,
) -> (CurrentCorrectionDoc, Vec<DiveDac>) {
    let scales = settings.scales();
    let mut doc = CurrentCorrectionDoc {
        applied: false,
        dives_used: 0,
        length_km: settings.length_km,
        noise_ratio: settings.noise_ratio,
        not_applied: None,
        time_days: settings.time_days,
    };
    let not = |doc: &mut CurrentCorrectionDoc, why: String| doc.not_applied = Some(why);
    if !settings.enabled {
        not(&mut doc, "correct_with_logs.enabled is false".into());
        return (doc, Vec::new());
    }
    let recent: Vec<&Dive> = dives
        .iter()
        .filter(|d| d.end_fix.time_s >= time_s - TIME_SCALES_BACK * scales.time_s)
        .copied()
        .collect();
    let recent = &recent[recent.len().saturating_sub(MAX_CORRECTION_DIVES)..];
    let source = GlideAngleSource {
        vehicle: GlideModel::new(vehicle, None).ok(),
        ..Default::default()
    };
    let (dacs, skipped) = match dive_misfits(recent, &ocean.field, &source) {
        Ok(m) => m,
        Err(e) => {
            not(&mut doc, format!("no measured DAC: {e}"));
            return (doc, Vec::new());
        }
    };
    warnings.extend(
        skipped
            .into_iter()
            .map(|s| format!("current correction: {s}")),
    );
    if dacs.is_empty() {
        not(&mut doc, "no recent dive gave a measured DAC".into());
        return (doc, dacs);
    }
    let misfits: Vec<_> = dacs.iter().map(|d| d.misfit).collect();
    let n = misfits.len();
    let field = DacCorrection::new(misfits, scales)
        .ok()
        .and_then(|c| c.apply(&ocean.field, time_s, cover));
    match field {
        Some(f) => {
            ocean.field = f;
            doc.applied = true;
            doc.dives_used = n;
        }
        None => not(
            &mut doc,
            "the current is a grid in x_m/y_m: the dives are lat/lon".into(),
        ),
    }
    (doc, dacs)
}

/// The box around the lat/lon `positions` and the dives' start fixes.
fn cover_of(positions: impl Iterator<Item = Position>, dives: &[&Dive]) -> LatLonBox {
    bounding_box(
        positions
            .filter_map(|p| match p {
                Position::LatLon { lat_deg, lon_deg } => Some((lat_deg, lon_deg)),
                Position::Local { .. } => None,
            })
            .chain(
                dives
                    .iter()
                    .map(|d| (d.start_fix.lat_deg, d.start_fix.lon_deg)),
            ),
    )
}

/// The box around lat/lon points, degrees.
pub fn bounding_box(points: impl IntoIterator<Item = (f64, f64)>) -> LatLonBox {
    let mut b = (
        (f64::INFINITY, -f64::INFINITY),
        (f64::INFINITY, -f64::INFINITY),
    );
    for (lat, lon) in points {
        b.0 = (b.0.0.min(lat), b.0.1.max(lat));
        b.1 = (b.1.0.min(lon), b.1.1.max(lon));
    }
    b
}

/// The mission of `spec` built in its water corrected by `dives` (when
/// `correct` and the mission's `correct_with_logs` say so) as at `time_s`,
/// over the box of its waypoints and the dives, and what was done.
pub fn build_corrected(
    spec: MissionSpec,
    use_: WaterUse,
    dives: &[&Dive],
    correct: bool,
    time_s: f64,
    warnings: &mut Vec<String>,
) -> Result<(LoadedMission, CurrentCorrectionDoc), AppError> {
    let mut settings = spec.correct_with_logs;
    settings.enabled &= correct;
    let cover = cover_of(spec.waypoints.iter().map(|w| w.position), dives);
    let vehicle = spec.vehicle.clone();
    let mut doc = None;
    let loaded = super::mission::build_with(spec, use_, |ocean| {
        doc = Some(correct_ocean(ocean, dives, &vehicle, &settings, time_s, cover, warnings).0);
        Ok(())
    })?;
    let doc = doc.unwrap_or(CurrentCorrectionDoc {
        applied: false,
        dives_used: 0,
        length_km: settings.length_km,
        noise_ratio: settings.noise_ratio,
        not_applied: Some("no water was read".into()),
        time_days: settings.time_days,
    });
    Ok((loaded, doc))
}

/// `currents MISSION --logs DIR`: the mission's water corrected by the
/// dives in `logs` as at the newest surfacing (or the request's moment),
/// sampled at the raw forecast's nodes, and the map of it with the raw
/// forecast's arrows and the dives' measured DACs over it.
pub struct CorrectedCurrents {
    /// The corrected field at the raw forecast's nodes (its CSV, its map).
    pub corrected: super::currents::Currents,
    /// What was done.
    pub doc: CurrentCorrectionDoc,
    /// The map's drawing: the corrected field, the raw forecast, the dives.
    pub drawing: crate::render::dive_overlay::OverlaidMap,
    /// Dives that gave no measured DAC, and the like.
    pub warnings: Vec<String>,
}

/// See [`CorrectedCurrents`].
pub fn corrected_currents(
    m: &LoadedMission,
    logs: &std::path::Path,
    req: &super::currents::CurrentsRequest,
) -> Result<CorrectedCurrents, AppError> {
    use super::currents::{CurrentsRequest, currents, currents_at_nodes_of};
    let (all, read_warnings) =
        crate::io::logs::surfacing::read_surfacings(logs, &Default::default())?;
    let Some(newest) = all.last() else {
        return Err(AppError::Unreadable {
            flag: "--logs".into(),
            message: format!("{}: no dive", logs.display()),
        });
    };
    let req = CurrentsRequest {
        time: req.time.clone().or_else(|| {
            Some(crate::plan::clock::format_rfc3339(
                newest.dive.end_fix.time_s,
            ))
        }),
        ..req.clone()
    };
    let raw = currents(m, &req)?;
    let dives: Vec<&Dive> = all.iter().map(|s| &s.dive).collect();
    let cover = cover_of(m.mission.legs.iter().flat_map(|l| [l.start, l.end]), &dives);
    let mut warnings = read_warnings;
    let mut ocean = (*m.mission.ocean).clone();
    let (doc, dacs) = correct_ocean(
        &mut ocean,
        &dives,
        &m.vehicle,
        &CorrectWithLogs::default(),
        raw.time_s,
        cover,
        &mut warnings,
    );
    let mut mc = m.clone();
    mc.mission.ocean = std::sync::Arc::new(ocean);
    let corrected = currents_at_nodes_of(&mc, m, &req)?;
    let mut map = corrected.dac_map(m);
    map.title = format!("{}, corrected by the dives", map.title);
    let key = vec![
        match &doc.not_applied {
            None => format!(
                "colour, black: corrected by {} dives (L {} km, T {} d)",
                doc.dives_used, doc.length_km, doc.time_days
            ),
            Some(why) => format!("not corrected: {why}"),
        },
        "grey: the forecast".to_string(),
        "orange: each dive's measured DAC".to_string(),
    ];
    let overlay = crate::render::dive_overlay::DiveOverlay {
        forecast_mps: raw.dac_cells(),
        dives: dacs
            .iter()
            .map(|d| {
                (
                    (d.misfit.lon_deg, d.misfit.lat_deg),
                    (d.measured.east_mps, d.measured.north_mps),
                )
            })
            .collect(),
        key,
    };
    Ok(CorrectedCurrents {
        corrected,
        doc,
        drawing: crate::render::dive_overlay::OverlaidMap { map, overlay },
        warnings,
    })
}
