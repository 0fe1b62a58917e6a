//! Box plots drawn from the statistics repose reports ([`Summary`]: quartiles by numpy's linear
//! rule), so a figure shows the numbers of the JSON and CSV, not plotters' own quartiles.

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use super::FigureError;
use crate::material::Summary;

pub(super) type Chart<'a, 'b> =
    ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// One box at `x`, `half` wide each side: the box from q1 to q3, a thick median, whiskers to
/// the minimum and the maximum, and beside it the mean as a dot with its standard error
/// (std / sqrt(n)) as an error bar.
pub(super) fn draw_box<'a>(
    chart: &mut Chart<'a, 'a>,
    x: f64,
    half: f64,
    s: &Summary,
    colour: RGBColor,
) -> Result<(), FigureError> {
    let style = colour.stroke_width(2);
    chart.draw_series([Rectangle::new(
        [(x - half, s.q1), (x + half, s.q3)],
        colour.mix(0.15).filled(),
    )])?;
    chart.draw_series([Rectangle::new([(x - half, s.q1), (x + half, s.q3)], style)])?;
    chart.draw_series([PathElement::new(
        [(x - half, s.median), (x + half, s.median)],
        colour.stroke_width(3),
    )])?;
    for (from, to) in [(s.q3, s.max), (s.q1, s.min)] {
        chart.draw_series([PathElement::new([(x, from), (x, to)], style)])?;
        chart.draw_series([PathElement::new(
            [(x - 0.5 * half, to), (x + 0.5 * half, to)],
            style,
        )])?;
    }
    let se = if s.n > 1 {
        s.std / (s.n as f64).sqrt()
    } else {
        0.0
    };
    let xm = x + 1.5 * half;
    chart.draw_series([ErrorBar::new_vertical(
        xm,
        s.mean - se,
        s.mean,
        s.mean + se,
        colour.stroke_width(2),
        8,
    )])?;
    Ok(())
}

/// Legend entries of a box plot's marks, drawn as empty series.
pub(super) fn box_legend<'a>(
    chart: &mut Chart<'a, 'a>,
    colour: RGBColor,
) -> Result<(), FigureError> {
    chart
        .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())?
        .label("box: quartiles, thick line: median, whiskers: min and max")
        .legend(move |(x, y)| {
            Rectangle::new([(x, y - 5), (x + 20, y + 5)], colour.stroke_width(2))
        });
    chart
        .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())?
        .label("dot and bar: mean +/- standard error")
        .legend(move |(x, y)| {
            ErrorBar::new_vertical(x + 10, y - 6, y, y + 6, colour.stroke_width(2), 8)
        });
    Ok(())
}
