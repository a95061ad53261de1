//! Maps, plots, figures and reports drawn from planned or loaded values
//! (SVG, PNG, HTML). Stands on [`crate::io`] (its errors, atomic writes,
//! the plan outputs) and is never used by it.

pub mod agreement_map;
pub mod current_map;
pub mod dive_overlay;
pub mod figures;
pub mod map;
pub mod plot;
pub mod png_text;
pub mod replay;
pub mod replay_report;
pub mod report_html;
pub mod simulation;

use plotters::drawing::DrawingAreaErrorKind;

/// Errors drawing a figure, map or report, and figures that cannot be drawn.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// The drawing backend failed (its own message).
    #[error("{0}")]
    Draw(String),
    /// The pixel buffer does not hold the canvas.
    #[error("image buffer size")]
    ImageBuffer,
    /// PNG encoding failed.
    #[error("{0}")]
    Png(#[from] image::ImageError),
    /// A sweep axis the energy plot cannot show with several values.
    #[error(
        "--plot draws energy against {x_name} with one line per |gamma| and one panel per depth: give {flag} one value"
    )]
    NotPlottable {
        /// The x axis of the plot (`V_r` or `V_f1`).
        x_name: &'static str,
        /// The flag of the axis with several values.
        flag: &'static str,
    },
    /// A sweep with more points than a plot holds.
    #[error("--plot draws at most {max} points; this sweep has {points}")]
    TooManyPoints {
        /// Points the plot holds at most.
        max: usize,
        /// Points of the sweep.
        points: u64,
    },
}

impl RenderError {
    /// A backend error of any plotters backend, by its message.
    pub fn draw<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> Self {
        RenderError::Draw(e.to_string())
    }
}
