//! The deposit angles of a sweep or a calibration (the paper's Figure 3): alpha1 and alpha2 as
//! box plots per contact friction angle, the lab's means dashed with their spread shaded, and
//! for a calibration the fitted curves, the estimate with its interval and its flags.

use plotters::prelude::*;

use super::boxes::{box_legend, draw_box};
use super::{CAPTION, FigureError, LABEL, SIZE, draw_legend, wrap};
use crate::calibration::{Calibration, CurveReport, FrictionSummary};
use crate::material::{DepositSummary, Summary};

/// One panel's data: the angle's name, its box per friction angle, the lab's statistics, the
/// calibration's fit of it.
struct Panel<'a> {
    name: &'static str,
    boxes: Vec<(f64, &'a Summary)>,
    lab: Option<&'a Summary>,
    fit: Option<&'a CurveReport>,
}

/// alpha1 (left) and alpha2 (right) against the friction angle \[deg\] over `range_deg`: a box
/// per friction angle over every direction of its runs with a deposit, the lab's means and
/// standard deviations from the material's report (`lab`), and for a calibration its
/// whole-range fits, the chosen estimate with its interval, and whether it is identified
/// (written under the panels with the reasons).
pub fn angles_svg(
    title: &str,
    frictions: &[FrictionSummary],
    lab: Option<&DepositSummary>,
    calibration: Option<&Calibration>,
    range_deg: [f64; 2],
) -> Result<String, FigureError> {
    let panels = [
        Panel {
            name: "alpha1",
            boxes: frictions
                .iter()
                .filter_map(|f| f.alpha1_deg.as_ref().map(|s| (f.friction_deg, s)))
                .collect(),
            lab: lab.and_then(|l| l.alpha1_deg.as_ref()),
            fit: calibration.map(|c| &c.fit.alpha1),
        },
        Panel {
            name: "alpha2",
            boxes: frictions
                .iter()
                .filter_map(|f| f.alpha2_deg.as_ref().map(|s| (f.friction_deg, s)))
                .collect(),
            lab: lab.and_then(|l| l.alpha2_deg.as_ref()),
            fit: calibration.map(|c| &c.fit.alpha2),
        },
    ];
    if panels.iter().all(|p| p.boxes.is_empty()) {
        return Err(FigureError::NoData(
            "no run with a deposit yet: no angle to draw".into(),
        ));
    }
    let flags = calibration.map(flag_lines).unwrap_or_default();
    let runs: usize = frictions.iter().map(|f| f.runs).sum();
    let deposits: usize = frictions.iter().map(|f| f.deposit_runs).sum();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (SIZE.0 * 3 / 2, SIZE.1)).into_drawing_area();
        root.fill(&WHITE)?;
        let root = root.titled(
            &format!("{title}: deposit angles, {deposits} of {runs} runs with a deposit"),
            CAPTION,
        )?;
        let notes = (18 * flags.len() as u32 + 8).min(SIZE.1 / 3);
        let (plots, below) = root.split_vertically(SIZE.1 - 30 - notes);
        let halves = plots.split_evenly((1, 2));
        for (area, panel) in halves.iter().zip(&panels) {
            draw_panel(area, panel, calibration, range_deg)?;
        }
        for (k, line) in flags.iter().enumerate() {
            below.draw(&Text::new(line.clone(), (20, 4 + 18 * k as i32), LABEL))?;
        }
        root.present()?;
    }
    Ok(svg)
}

/// What a calibration says of its answer, in lines for under the figure.
fn flag_lines(c: &Calibration) -> Vec<String> {
    let chosen = c.chosen();
    let interval = match (c.identified, c.interval_deg) {
        (true, Some([lo, hi])) => format!("interval [{lo:.1}, {hi:.1}] deg"),
        (_, Some([lo, hi])) => format!("consistent with the lab [{lo:.1}, {hi:.1}] deg"),
        (_, None) => "no angle consistent with the lab".to_string(),
    };
    let mut lines = vec![format!(
        "{:?} objective: phi_mu = {:.1} deg, {interval}{}; {}",
        c.objective,
        c.friction_deg,
        if chosen.at_bound { ", AT BOUND" } else { "" },
        if c.identified {
            "identified"
        } else {
            "NOT IDENTIFIED:"
        }
    )];
    lines.extend(c.reasons.iter().flat_map(|r| wrap(&format!("- {r}"), 150)));
    lines
}

fn draw_panel(
    area: &DrawingArea<SVGBackend, plotters::coord::Shift>,
    panel: &Panel,
    calibration: Option<&Calibration>,
    range_deg: [f64; 2],
) -> Result<(), FigureError> {
    let xs: Vec<f64> = panel.boxes.iter().map(|b| b.0).collect();
    let (x_lo, x_hi) = xs
        .iter()
        .fold((range_deg[0], range_deg[1]), |(lo, hi), &x| {
            (lo.min(x), hi.max(x))
        });
    let width = (x_hi - x_lo).max(1.0);
    let half = spacing(&xs).map_or(0.04 * width, |s| (0.18 * s).min(0.04 * width));
    // Room for the outer boxes' mean bars (1.5 half-widths beside them).
    let pad = 2.2 * half + 0.02 * width;
    let (x_lo, x_hi) = (x_lo - pad, x_hi + pad);
    let ys = panel.boxes.iter().flat_map(|b| [b.1.min, b.1.max]).chain(
        panel
            .lab
            .into_iter()
            .flat_map(|l| [l.mean - l.std, l.mean + l.std]),
    );
    let (y_lo, y_hi) = ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), y| {
        (lo.min(y), hi.max(y))
    });
    // The data in the lower 65% of the panel, the legend above them.
    let (y_lo, y_hi) = if y_lo.is_finite() {
        let span = (y_hi - y_lo).max(2.0);
        (y_lo - 0.05 * span, y_hi + 0.5 * span)
    } else {
        (0.0, 45.0)
    };
    let mut chart = ChartBuilder::on(area)
        .margin(14)
        .x_label_area_size(44)
        .y_label_area_size(56)
        .build_cartesian_2d(x_lo..x_hi, y_lo..y_hi)?;
    chart
        .configure_mesh()
        .x_desc("contact friction angle phi_mu [deg]")
        .y_desc(format!("{} [deg]", panel.name))
        .label_style(LABEL)
        .draw()?;
    if let Some(l) = panel.lab {
        let grey = RGBColor(90, 90, 90);
        chart
            .draw_series([Rectangle::new(
                [(x_lo, l.mean - l.std), (x_hi, l.mean + l.std)],
                grey.mix(0.12).filled(),
            )])?
            .label(format!(
                "lab: mean {:.1} deg (dashed) +/- sd {:.1} (shaded), n = {}",
                l.mean, l.std, l.n
            ))
            .legend(move |(x, y)| {
                Rectangle::new([(x, y - 5), (x + 20, y + 5)], grey.mix(0.3).filled())
            });
        chart.draw_series(DashedLineSeries::new(
            [(x_lo, l.mean), (x_hi, l.mean)],
            8,
            5,
            grey.stroke_width(2),
        ))?;
    }
    if let Some(c) = calibration {
        let green = RGBColor(20, 140, 60);
        if let Some([a, b]) = c.interval_deg {
            let band = if c.identified {
                "interval"
            } else {
                "consistent with the lab"
            };
            chart
                .draw_series([Rectangle::new(
                    [(a, y_lo), (b, y_hi)],
                    green.mix(0.10).filled(),
                )])?
                .label(format!(
                    "estimate {:.1} deg (line), {band} [{a:.1}, {b:.1}] (band)",
                    c.friction_deg
                ))
                .legend(move |(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 20, y + 5)], green.mix(0.3).filled())
                });
        }
        chart.draw_series([PathElement::new(
            [(c.friction_deg, y_lo), (c.friction_deg, y_hi)],
            green.stroke_width(2),
        )])?;
    }
    if let Some(fit) = panel.fit {
        let red = RGBColor(200, 30, 30);
        let n = 200;
        let curve = (0..=n).map(|i| {
            let x = range_deg[0] + (range_deg[1] - range_deg[0]) * i as f64 / n as f64;
            (x, fit.curve.eval(x))
        });
        chart
            .draw_series(LineSeries::new(curve, red.stroke_width(2)))?
            .label(format!("fit of the runs' means, {}", fit.curve.label()))
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], red.stroke_width(2)));
    }
    let colour = RGBColor(30, 90, 170);
    for &(x, s) in &panel.boxes {
        draw_box(&mut chart, x, half, s, colour)?;
    }
    box_legend(&mut chart, colour)?;
    draw_legend(&mut chart, SeriesLabelPosition::UpperLeft)
}

/// The smallest gap between two friction angles of the boxes \[deg\].
fn spacing(xs: &[f64]) -> Option<f64> {
    let mut xs = xs.to_vec();
    xs.sort_by(f64::total_cmp);
    xs.windows(2)
        .map(|w| w[1] - w[0])
        .filter(|d| *d > 0.0)
        .min_by(f64::total_cmp)
}
