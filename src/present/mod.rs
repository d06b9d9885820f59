//! Everything people read: the report's tables, the comparison, the validation and plan
//! tables, the study's findings and the demo's text, the HTML page and the plots. The layers
//! below return typed results; this one turns them into text, HTML, PNG and SVG, and every
//! number in a table goes through [`cells`].

pub mod cells;
pub mod compare;
pub mod demo_text;
pub mod html;
pub mod plan_table;
#[cfg(feature = "plots")]
pub mod plots;
pub mod report_tables;
pub mod study;
pub mod validation_table;

/// Why a presentation could not be made.
#[derive(Debug, thiserror::Error)]
pub enum PresentError {
    #[error("cannot draw a plot: the bundled font does not load")]
    Font,
    /// plotters' own error, whichever backend drew.
    #[error("cannot draw a plot")]
    Draw(#[source] Box<dyn std::error::Error + Send + Sync>),
    #[error("cannot draw a plot: the plot buffer has the wrong size")]
    PlotBuffer,
    #[cfg(feature = "plots")]
    #[error("cannot encode the plot as PNG")]
    Png(#[source] image::ImageError),
    #[error("cannot encode a result: {0}")]
    Json(#[from] serde_json::Error),
    #[error("cannot write a CSV row: {0}")]
    Csv(#[from] csv::Error),
}
