//! Each dive's misfit to the forecast: the DAC the glider measured (its own
//! good estimate, else the dead-reckoned one of Eqs. 81-87) less the
//! forecast's DAC at the dive's mean place and time, for a dive to the
//! dive's deepest depth. What `current::correct` spreads near the glider.

use super::dac::{GlideAngleSource, estimate_dac};
use super::{Dive, LogsError};
use crate::current::correct::Misfit;
use crate::current::{Current, CurrentField};

/// One dive's measured DAC and its misfit to the forecast.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiveDac {
    /// Measured less forecast, at the dive's mean place and time.
    pub misfit: Misfit,
    /// The DAC the glider measured, m/s.
    pub measured: Current,
}

/// The misfits of `dives` against `field` (lat/lon), in dive order, and
/// one line per dive that gave none (why).
pub fn dive_misfits(
    dives: &[&Dive],
    field: &CurrentField,
    source: &GlideAngleSource,
) -> Result<(Vec<DiveDac>, Vec<String>), LogsError> {
    let mut out = Vec::new();
    let mut skipped = Vec::new();
    for d in dives {
        let measured = match d.own_dac_good() {
            Some(c) => c,
            None => match estimate_dac(d, source)? {
                Ok(e) => e.dac,
                Err(why) => {
                    skipped.push(format!("dive {}: no DAC: {why}", d.id));
                    continue;
                }
            },
        };
        let (a, b) = (d.start_fix, d.end_fix);
        let (lat, lon, t) = (
            0.5 * (a.lat_deg + b.lat_deg),
            0.5 * (a.lon_deg + b.lon_deg),
            0.5 * (a.time_s + b.time_s),
        );
        let Some(f) = field.dac_at(lat, lon, d.max_depth_m(), t) else {
            skipped.push(format!(
                "dive {}: the forecast has no water at {lat:.4} N {lon:.4} E",
                d.id
            ));
            continue;
        };
        out.push(DiveDac {
            misfit: Misfit {
                lat_deg: lat,
                lon_deg: lon,
                time_s: t,
                misfit: Current {
                    north_mps: measured.north_mps - f.north_mps,
                    east_mps: measured.east_mps - f.east_mps,
                },
            },
            measured: Current {
                north_mps: measured.north_mps,
                east_mps: measured.east_mps,
            },
        });
    }
    Ok((out, skipped))
}
