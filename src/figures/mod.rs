//! The paper's figures as SVG text, drawn with plotters, so the CLI and the service draw the
//! same picture: the grading (Figure 2), the restitution box plot (Figure 5). Pure: data in,
//! SVG text out, no files and no service.
//!
//! Every figure has axes with ticks and units, a legend entry for every mark and line, and its
//! flags written on it.

mod boxes;
mod grading;
mod restitution;

pub use grading::grading_svg;
pub use restitution::restitution_svg;

/// Why a figure could not be drawn.
#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    /// Nothing to draw (for example a material without restitution data).
    #[error("no data to draw: {0}")]
    NoData(String),
    /// plotters failed while drawing.
    #[error("drawing failed: {0}")]
    Draw(String),
}

impl<E: std::error::Error + Send + Sync> From<plotters::drawing::DrawingAreaErrorKind<E>>
    for FigureError
{
    fn from(e: plotters::drawing::DrawingAreaErrorKind<E>) -> Self {
        Self::Draw(e.to_string())
    }
}

/// Figure size [px] and the fonts every figure uses.
const SIZE: (u32, u32) = (900, 560);
const CAPTION: (&str, u32) = ("sans-serif", 18);
const LABEL: (&str, u32) = ("sans-serif", 13);
