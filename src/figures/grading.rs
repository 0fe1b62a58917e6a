//! The grading figure (the paper's Figure 2): percent passing by mass against sieve size on a
//! log axis, the lab's curve and a numerical population's, the lab's d10, d30 and d60 marked.

use plotters::prelude::*;

use super::{CAPTION, FigureError, LABEL, SIZE, draw_legend, log_ticks};
use crate::material::{Grading, Material, Population};

/// Most grains the figure's numerical population holds: a step of its curve per grain, so the
/// figure's size and the work to draw it stay bounded whatever the fill (the bundled
/// materials' full 8 kg fills hold fewer, and are drawn whole).
pub const GRADING_FIGURE_MAX_GRAINS: usize = 5_000;

/// The population the grading figure draws for a fill of `fill_mass_kg` \[kg\] and `seed`: the
/// fill's own when it holds at most [`GRADING_FIGURE_MAX_GRAINS`] grains by expectation
/// (counted without making one), else a sample of the same grading scaled down to that many,
/// which draws the same curve to within its sampling scatter.
pub fn grading_sample(material: &Material, fill_mass_kg: f64, seed: u64) -> Population {
    let cap = GRADING_FIGURE_MAX_GRAINS as f64;
    let (grains, _) = material.expected_counts(fill_mass_kg, None);
    let fill = if grains <= cap {
        fill_mass_kg
    } else if grains.is_finite() {
        fill_mass_kg * cap / grains
    } else {
        0.0
    };
    material.population(fill, seed)
}

/// The population's curve: percent of its mass in grains of a sieve size at most d, at each
/// grain's size (a step per grain), from (smallest, its share) to (largest, 100).
fn population_curve(population: &Population) -> Vec<(f64, f64)> {
    let mut grains: Vec<(f64, f64)> = population
        .grains
        .iter()
        .map(|g| (g.sieve_size_mm, g.mass_kg))
        .collect();
    grains.sort_by(|a, b| a.0.total_cmp(&b.0));
    let total: f64 = grains.iter().map(|g| g.1).sum();
    let mut passed = 0.0;
    grains
        .iter()
        .map(|&(d, m)| {
            passed += m;
            (d, 100.0 * passed / total)
        })
        .collect()
}

/// The grading of material `name`: the lab's sieves (points joined) and, if given, the
/// numerical population's curve; the lab's d10, d30 and d60 as dashed drop lines with their
/// values. Sizes in mm, passing in percent by mass.
pub fn grading_svg(
    name: &str,
    lab: &Grading,
    population: Option<&Population>,
) -> Result<String, FigureError> {
    let sieves: Vec<(f64, f64)> = lab
        .points()
        .iter()
        .map(|p| (p.size_mm, p.passing_pct))
        .collect();
    let numerical = population.map(population_curve).unwrap_or_default();
    let (lo, hi) = sieves
        .iter()
        .chain(&numerical)
        .fold((f64::INFINITY, 0.0f64), |(lo, hi), p| {
            (lo.min(p.0), hi.max(p.0))
        });
    if !(lo > 0.0 && hi > lo) {
        return Err(FigureError::NoData(
            "a grading needs two sieve sizes".into(),
        ));
    }
    let (lo, hi) = (lo / 1.3, hi * 1.3);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
        root.fill(&WHITE)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(format!("{name}: grading"), CAPTION)
            .margin(14)
            .x_label_area_size(48)
            .y_label_area_size(62)
            .build_cartesian_2d(
                (lo..hi).log_scale().with_key_points(log_ticks(lo, hi)),
                0.0..100.0,
            )?;
        chart
            .configure_mesh()
            .x_desc("sieve size [mm]")
            .y_desc("passing by mass [%]")
            .x_label_formatter(&|x| format!("{x}"))
            .y_labels(11)
            .label_style(LABEL)
            .draw()?;
        let lab_colour = BLACK;
        chart
            .draw_series(LineSeries::new(sieves.clone(), lab_colour.stroke_width(2)))?
            .label(format!("lab, {} sieves", sieves.len()))
            .legend(move |(x, y)| {
                PathElement::new([(x, y), (x + 20, y)], lab_colour.stroke_width(2))
            });
        chart.draw_series(
            sieves
                .iter()
                .map(|&p| Circle::new(p, 4, lab_colour.filled())),
        )?;
        if let Some(p) = population {
            chart
                .draw_series(LineSeries::new(numerical, RED.stroke_width(2)))?
                .label(format!(
                    "numerical, seed {} ({} grains, {:.2} kg)",
                    p.seed,
                    p.grains.len(),
                    p.total_mass_kg
                ))
                .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], RED.stroke_width(2)));
        }
        let marks: Vec<(f64, f64)> = [10.0, 30.0, 60.0]
            .into_iter()
            .filter_map(|pct| lab.diameter_at(pct).map(|d| (d, pct)))
            .collect();
        let blue = BLUE.mix(0.8);
        for &(d, pct) in &marks {
            chart.draw_series(DashedLineSeries::new(
                [(d, 0.0), (d, pct), (lo, pct)],
                5,
                4,
                blue.into(),
            ))?;
            chart.draw_series([Text::new(
                format!("d{pct:.0} = {d:.1} mm"),
                (d * 1.03, pct - 4.0),
                LABEL,
            )])?;
        }
        if !marks.is_empty() {
            chart
                .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())?
                .label("lab d10, d30, d60")
                .legend(move |(x, y)| {
                    PathElement::new(
                        [(x, y), (x + 20, y)],
                        ShapeStyle::from(blue).stroke_width(1),
                    )
                });
        }
        draw_legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
        root.present()?;
    }
    Ok(svg)
}
