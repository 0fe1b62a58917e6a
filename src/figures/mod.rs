//! The paper's figures as SVG text, drawn with plotters, so the CLI and the service draw the
//! same picture: the grading (Figure 2), the deposit angles per friction angle (Figure 3), the
//! restitution box plot (Figure 5), a deposit seen from the side with what was measured on
//! it, a Zingg diagram of a material's template shapes, and a grain's mesh beside its clump
//! (Figure 1). Pure: data in,
//! SVG text out, no files and no service.
//!
//! Every figure has axes with ticks and units, a legend entry for every mark and line, and its
//! flags written on it.

mod angles;
mod boxes;
mod clump;
mod deposit;
mod grading;
mod restitution;
mod shapes;

pub use angles::angles_svg;
pub use clump::clump_svg;
pub use deposit::deposit_svg;
pub use grading::{GRADING_FIGURE_MAX_GRAINS, grading_sample, grading_svg};
pub use restitution::restitution_svg;
pub use shapes::shapes_svg;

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
pub(crate) const LABEL: (&str, u32) = ("sans-serif", 13);

/// The legend of every series with a label, framed, at `position`.
pub(crate) fn draw_legend<'a, DB, CT>(
    chart: &mut plotters::chart::ChartContext<'a, DB, CT>,
    position: plotters::chart::SeriesLabelPosition,
) -> Result<(), FigureError>
where
    DB: plotters::prelude::DrawingBackend + 'a,
    CT: plotters::coord::CoordTranslate,
{
    use plotters::style::{BLACK, Color, WHITE};
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .label_font(LABEL)
        .draw()?;
    Ok(())
}

/// `text` in lines of at most `width` characters, broken at spaces, the later ones indented.
fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines = vec![String::new()];
    for word in text.split(' ') {
        let line = lines.last_mut().expect("a line");
        if !line.trim().is_empty() && line.len() + 1 + word.len() > width {
            lines.push(format!("    {word}"));
        } else {
            if !line.is_empty() {
                line.push(' ');
            }
            line.push_str(word);
        }
    }
    lines
}

/// Ticks of a log axis from `lo` to `hi`: 1, 2 and 5 per decade over more than two decades,
/// 1, 1.5, 2, 3, 4, 5, 6 and 8 over fewer (a gravel's grading spans about one).
pub(crate) fn log_ticks(lo: f64, hi: f64) -> Vec<f64> {
    let steps: &[f64] = if hi / lo > 100.0 {
        &[1.0, 2.0, 5.0]
    } else {
        &[1.0, 1.5, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0]
    };
    let mut out = Vec::new();
    let mut decade = 10f64.powf(lo.log10().floor());
    while decade <= hi {
        for &m in steps {
            let t = m * decade;
            if (lo..=hi).contains(&t) {
                out.push(t);
            }
        }
        decade *= 10.0;
    }
    out
}
