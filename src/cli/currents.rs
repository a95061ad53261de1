//! `glider-plan currents MISSION`: the depth-averaged current a glider
//! would see over the mission's box, as CSV and as a map.

use std::path::PathBuf;

use clap::Args;

use super::{CliError, print_stdout};
use crate::app::agreement::{AgreementRequest, agreement};
use crate::app::currents::{CurrentsRequest, currents};
use crate::app::load_mission;
use crate::current::agreement::AgreeWithin;
use crate::io::netcdf::format_rfc3339;
use crate::io::write::Outputs;
use crate::render::plot::check_figure_path;

/// Flags of `currents`.
#[derive(Debug, Clone, Args)]
pub struct CurrentsArgs {
    /// The mission file (JSON; see docs/mission-format.md).
    pub mission: PathBuf,
    /// Dive depth the current is averaged over, m (default: the mission's
    /// deepest allowed dive); capped where the water is shallower (less the
    /// altitude margin).
    #[arg(long, value_name = "M")]
    pub depth: Option<f64>,
    /// The moment (RFC 3339, e.g. 2026-03-01T06:00:00Z; default: the
    /// mission's start_time, else the field's first time).
    #[arg(long, visible_alias = "at", value_name = "RFC3339")]
    pub time: Option<String>,
    /// Write the CSV here (atomically; with --agreement also .geojson);
    /// without it and --plot, CSV goes to stdout.
    #[arg(long, short, value_name = "FILE.csv")]
    pub output: Option<PathBuf>,
    /// Draw the map (.png or .svg).
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
    /// A folder of the glider's dive logs: the field shown is the forecast
    /// corrected by their measured currents (as `replan` does, at the
    /// newest surfacing unless --time says), and the map adds the raw
    /// forecast's arrows (grey) and each dive's measured DAC (orange).
    #[arg(long, value_name = "DIR")]
    pub logs: Option<PathBuf>,
    /// Where the ensemble's members agree: per point their mean, the
    /// spread of speed and direction and the weight of members within
    /// the tolerance of the mean; the map is shaded by that weight. Needs
    /// an ensemble current (a NetCDF file with a member dimension, or a
    /// list of members).
    #[arg(long, conflicts_with = "logs")]
    pub agreement: bool,
    /// With --agreement: a member agrees when its current is within
    /// max(this, --agree-rel x |mean|) of the mean, m/s.
    #[arg(
        long,
        value_name = "MPS",
        default_value_t = 0.05,
        requires = "agreement"
    )]
    pub agree_mps: f64,
    /// With --agreement: the tolerance's part relative to the mean's speed.
    #[arg(
        long,
        value_name = "FRACTION",
        default_value_t = 0.25,
        requires = "agreement"
    )]
    pub agree_rel: f64,
    /// Quiet: no "wrote" line (warnings still go to stderr).
    #[arg(long, short)]
    pub quiet: bool,
}

/// Whether `p` ends in `.ext` (any case).
fn has_ext(p: &std::path::Path, ext: &str) -> bool {
    p.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case(ext))
}

/// Runs `currents`.
pub fn run(a: &CurrentsArgs) -> Result<(), CliError> {
    let m = load_mission(&a.mission, crate::plan::WaterUse::Route)?;
    let req = CurrentsRequest {
        depth_m: a.depth,
        time: a.time.clone(),
    };
    req.depth_for(&m)?;
    if let Some(p) = &a.plot {
        check_figure_path("--plot", p)?;
    }
    // Both outputs are checked before the work and committed together.
    let mut outs = Outputs::new();
    outs.input(&a.mission);
    for f in &m.files {
        outs.input(f);
    }
    if let Some(dir) = &a.logs {
        super::declare_inputs(&mut outs, std::slice::from_ref(dir));
    }
    let out_csv = outs.reserve_opt("--output", a.output.as_deref())?;
    let out_plot = outs.reserve_opt("--plot", a.plot.as_deref())?;
    if a.agreement {
        let req = AgreementRequest {
            at: req,
            within: AgreeWithin {
                abs_mps: a.agree_mps,
                rel: a.agree_rel,
            },
        };
        let g = agreement(&m, &req)?;
        let text = match &a.output {
            Some(p) if has_ext(p, "geojson") => g.geojson()?,
            _ => g.csv(),
        };
        if let Some(id) = out_csv {
            outs.put(id, text.as_bytes())?;
        }
        if let (Some(id), Some(p)) = (out_plot, &a.plot) {
            outs.put(id, &g.map(&m, p)?)?;
        }
        outs.commit()?;
        if a.output.is_none() && a.plot.is_none() {
            print_stdout(&text)?;
        }
        super::say_wrote(a.quiet, &[&a.output, &a.plot]);
        return Ok(());
    }
    let (c, drawing) = match &a.logs {
        Some(dir) => {
            let k = crate::app::correct::corrected_currents(&m, dir, &req)?;
            for w in &k.warnings {
                eprintln!("warning: {w}");
            }
            match &k.doc.not_applied {
                None => eprintln!(
                    "currents: corrected by {} dives (L {} km, T {} d)",
                    k.doc.dives_used, k.doc.length_km, k.doc.time_days
                ),
                Some(why) => eprintln!("warning: currents: not corrected: {why}"),
            }
            (k.corrected, Some(k.drawing))
        }
        None => (currents(&m, &req)?, None),
    };
    let csv = c.csv();
    if let Some(id) = out_csv {
        outs.put(id, csv.as_bytes())?;
    }
    if let (Some(id), Some(p)) = (out_plot, &a.plot) {
        let bytes = match &drawing {
            Some(d) => crate::render::plot::encode(d, p)?,
            None => c.map(&m, p)?,
        };
        outs.put(id, &bytes)?;
    }
    outs.commit()?;
    if a.output.is_none() && a.plot.is_none() {
        print_stdout(&csv)?;
    }
    super::say_wrote(a.quiet, &[&a.output, &a.plot]);
    if let Some(t1) = c.past_last_time_s(&m) {
        eprintln!(
            "warning: {} is past the current's last time {}: the last step is shown",
            format_rfc3339(c.time_s),
            format_rfc3339(t1)
        );
    }
    Ok(())
}
