//! The operating envelope in the planner: the search box inside it, and
//! which bounds hold a planned flight (the table's `binding` column).

use super::{LegFlight, SearchBounds};
use crate::model::Margins;

impl SearchBounds {
    /// The box inside an operating envelope: its speed, |gamma| and depth
    /// bounds intersected with the box's. `Err` says which pair does not
    /// overlap.
    pub fn within(&self, e: &crate::model::Envelope) -> Result<SearchBounds, String> {
        let mut b = *self;
        let cut = |r: (f64, f64), e: Option<[f64; 2]>, k: f64, what: &str, unit: &str| {
            let Some([lo, hi]) = e else { return Ok(r) };
            let (lo, hi) = (lo * k, hi * k);
            let out = (r.0.max(lo), r.1.min(hi));
            if out.0 > out.1 {
                Err(format!(
                    "the mission's bounds {what} [{:.4}, {:.4}] {unit} and the envelope's [{:.4}, {:.4}] {unit} do not overlap",
                    r.0 / k,
                    r.1 / k,
                    lo / k,
                    hi / k
                ))
            } else {
                Ok(out)
            }
        };
        b.speed_mps = cut(b.speed_mps, e.speed_mps, 1.0, "speed_mps", "m/s")?;
        b.gamma_rad = cut(
            b.gamma_rad,
            e.gamma_deg,
            std::f64::consts::PI / 180.0,
            "gamma_deg",
            "deg",
        )?;
        // The fastest horizontal speed needs V_r cos(gamma_min) >= its min:
        // no use searching speeds slower than that min.
        if let Some([u_lo, _]) = e.horizontal_speed_mps {
            b.speed_mps.0 = b.speed_mps.0.max(u_lo.min(b.speed_mps.1));
        }
        b.depth_m.1 = b.depth_m.1.min(e.depth_cap_m());
        Ok(b)
    }
}

/// What holds a flight where it is: the margins it uses up (ballast,
/// battery travel, stall, depth rating), the leg's depth cap and the
/// envelope bounds it sits on, by name, or `"none"` when the energy alone
/// put it there. "On" a bound: within 0.5 % of the ballast or battery
/// reserve, 0.1 deg, 2 mm/s, 1 mm/s vertical, a minute or a metre.
pub fn binding_constraints(
    f: &LegFlight,
    margins: &Margins,
    depth_cap_m: f64,
) -> Vec<&'static str> {
    let mut out = Vec::new();
    if (f.setting.depth_m - depth_cap_m).abs() <= 1.0 {
        out.push("depth cap");
    }
    for k in f.margins_kept.iter().flatten() {
        if k.ballast_fraction <= margins.ballast_fraction + 0.005 {
            out.push("ballast");
        }
        if k.r_p1_m <= margins.r_p1_m + 5e-4 {
            out.push("battery travel");
        }
        if k.attack_deg.is_some_and(|a| a <= 0.1) {
            out.push("stall");
        }
        if let Some(e) = &k.envelope {
            let near = |v: Option<f64>, tol: f64| v.is_some_and(|x| x <= tol);
            for (v, tol, name) in [
                (e.speed_mps, 0.002, "speed"),
                (e.horizontal_speed_mps, 0.002, "horizontal speed"),
                (e.gamma_deg, 0.1, "glide angle"),
                (e.pitch_deg, 0.1, "pitch"),
                (e.vertical_speed_mps, 0.001, "vertical speed"),
                (e.dive_time_s, 60.0, "dive time"),
                (e.surfacing_interval_s, 60.0, "surfacing interval"),
                (e.depth_m, 1.0, "envelope depth"),
            ] {
                if near(v, tol) {
                    out.push(name);
                }
            }
        }
    }
    out.sort_unstable();
    out.dedup();
    if out.is_empty() {
        out.push("none");
    }
    out
}
