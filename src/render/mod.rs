//! Maps, plots, figures and reports drawn from planned or loaded values
//! (SVG, PNG, HTML). Stands on [`crate::io`] (its errors, atomic writes,
//! the plan outputs) and is never used by it.

pub mod current_map;
pub mod figures;
pub mod map;
pub mod plot;
pub mod report_html;
pub mod route_map;
pub mod simulation;
