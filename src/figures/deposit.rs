//! A deposit as the measurement saw it: in each of the 8 directions the deposit's side view
//! (the profile the angles are read off, both flanks), the steepest fitted line alpha1 is the
//! slope of, and alpha2's right triangle (height H at the centre over the radius R).
//!
//! Both axes of a panel have the same scale, so the drawn slopes are the measured angles.

use plotters::prelude::*;

use super::{CAPTION, FigureError, LABEL};
use crate::deposit::{DirectionAngles, Profile, ProfileMode, RadiusSource};

const COLUMNS: usize = 2;
const PANEL_WIDTH: u32 = 640;
const LEGEND_HEIGHT: u32 = 34;
/// Pixels of a panel around its plotting area: caption and x labels, y labels and margins.
const PANEL_FRAME: (u32, u32) = (54 + 2 * 8, 24 + 44 + 2 * 8);

const MEASURED: RGBColor = RGBColor(120, 120, 120);
const OPPOSITE: RGBColor = RGBColor(200, 200, 200);
const ALPHA1: RGBColor = RGBColor(200, 30, 30);
const ALPHA2: RGBColor = RGBColor(30, 90, 170);

/// The 8 directions of one deposit: `profiles[k]` and `angles[k]` of direction k (as
/// [`crate::deposit::measure`] returns them: the flank at s > 0; direction k + 4 looks the
/// other way, so its profile mirrored is the flank at s < 0), over the plate of radius
/// `plate_radius_m` \[m\] when known. `mode` names what a profile is. Lengths on the axes in
/// mm.
pub fn deposit_svg(
    title: &str,
    profiles: &[Profile],
    angles: &[Option<DirectionAngles>],
    plate_radius_m: Option<f64>,
    mode: ProfileMode,
) -> Result<String, FigureError> {
    if profiles.len() != 8 || angles.len() != 8 {
        return Err(FigureError::NoData(format!(
            "a deposit figure needs the 8 directions' profiles and angles, got {} and {}",
            profiles.len(),
            angles.len()
        )));
    }
    if profiles.iter().all(|p| p.s_m.is_empty()) {
        return Err(FigureError::NoData(
            "the deposit's profiles are empty".into(),
        ));
    }
    let bin = bin_width(profiles);
    let reach = profiles
        .iter()
        .flat_map(|p| p.s_m.iter().map(|s| s + 0.5 * bin))
        .chain(plate_radius_m)
        .fold(0.0, f64::max);
    let top = profiles
        .iter()
        .flat_map(|p| p.h_m.iter().copied())
        .fold(0.0, f64::max);
    let x_mm = 1e3 * 1.04 * reach;
    let y_mm = 1e3 * 1.25 * top.max(0.05 * reach);
    let plot_width = PANEL_WIDTH - PANEL_FRAME.0;
    let plot_height = ((plot_width as f64 * y_mm / (2.0 * x_mm)).ceil() as u32).max(40);
    let panel_height = plot_height + PANEL_FRAME.1;
    let rows = 8 / COLUMNS as u32;
    let size = (
        PANEL_WIDTH * COLUMNS as u32,
        40 + rows * panel_height + LEGEND_HEIGHT,
    );
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE)?;
        let root = root.titled(
            &format!(
                "{title}: the deposit from the side, 8 directions (equal scales; lengths in mm)"
            ),
            CAPTION,
        )?;
        let (grid, legend) = root.split_vertically(rows * panel_height);
        let panels = grid.split_evenly((rows as usize, COLUMNS));
        for (k, area) in panels.iter().enumerate() {
            let opposite = &profiles[(k + 4) % 8];
            draw_panel(
                area,
                &profiles[k],
                opposite,
                angles[k].as_ref(),
                plate_radius_m,
                bin,
                (x_mm, y_mm),
            )?;
        }
        draw_legend_strip(&legend, mode)?;
        root.present()?;
    }
    Ok(svg)
}

/// The profiles' bin width \[m\]: their bin centres lie at odd multiples of half of it.
fn bin_width(profiles: &[Profile]) -> f64 {
    profiles
        .iter()
        .flat_map(|p| p.s_m.windows(2).map(|w| w[1] - w[0]))
        .chain(
            profiles
                .iter()
                .filter_map(|p| p.s_m.first().map(|s| 2.0 * s)),
        )
        .filter(|d| *d > 0.0)
        .fold(f64::INFINITY, f64::min)
}

fn draw_panel(
    area: &DrawingArea<SVGBackend, plotters::coord::Shift>,
    profile: &Profile,
    opposite: &Profile,
    angles: Option<&DirectionAngles>,
    plate_radius_m: Option<f64>,
    bin: f64,
    (x_mm, y_mm): (f64, f64),
) -> Result<(), FigureError> {
    let caption = match angles {
        Some(a) => format!(
            "direction {:.1} deg: alpha1 {:.1} deg, alpha2 {:.1} deg (H {:.0} mm, R {:.0} mm, {})",
            profile.direction_deg,
            a.alpha1_deg,
            a.alpha2_deg,
            1e3 * a.height_m,
            1e3 * a.radius_m,
            match a.radius_source {
                RadiusSource::Plate => "the plate's",
                RadiusSource::Silhouette => "the foot",
            }
        ),
        None => format!(
            "direction {:.1} deg: no flank to measure",
            profile.direction_deg
        ),
    };
    let mut chart = ChartBuilder::on(area)
        .margin(8)
        .caption(caption, LABEL)
        .x_label_area_size(44)
        .y_label_area_size(54)
        .build_cartesian_2d(-x_mm..x_mm, 0.0..y_mm)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("lateral position s [mm]")
        .y_desc("height [mm]")
        .x_label_formatter(&|v| format!("{v:.0}"))
        .y_label_formatter(&|v| format!("{v:.0}"))
        .y_labels(4)
        .label_style(LABEL)
        .draw()?;
    let bars = |p: &Profile, sign: f64, colour: RGBColor| {
        let half = 0.5e3 * bin;
        p.s_m
            .iter()
            .zip(&p.h_m)
            .map(move |(s, h)| {
                let centre = sign * 1e3 * s;
                Rectangle::new(
                    [(centre - half, 0.0), (centre + half, 1e3 * h)],
                    colour.filled(),
                )
            })
            .collect::<Vec<_>>()
    };
    chart.draw_series(bars(opposite, -1.0, OPPOSITE))?;
    chart.draw_series(bars(profile, 1.0, MEASURED))?;
    if let Some(r) = plate_radius_m {
        chart.draw_series([PathElement::new(
            [(-1e3 * r, 0.0), (1e3 * r, 0.0)],
            BLACK.stroke_width(4),
        )])?;
    }
    if let Some(a) = angles {
        let (h, r) = (1e3 * a.height_m, 1e3 * a.radius_m);
        chart.draw_series([PathElement::new(
            [(0.0, 0.0), (0.0, h), (r, 0.0), (0.0, 0.0)],
            ALPHA2.stroke_width(2),
        )])?;
        let line = a.alpha1_line;
        chart.draw_series([PathElement::new(
            [
                (1e3 * line.s_m[0], 1e3 * line.h_m[0]),
                (1e3 * line.s_m[1], 1e3 * line.h_m[1]),
            ],
            ALPHA1.stroke_width(3),
        )])?;
    }
    Ok(())
}

/// One legend for the 8 panels, under them, so that no label covers a deposit.
fn draw_legend_strip(
    area: &DrawingArea<SVGBackend, plotters::coord::Shift>,
    mode: ProfileMode,
) -> Result<(), FigureError> {
    let seen = match mode {
        ProfileMode::Silhouette => "silhouette",
        ProfileMode::Sector => "sector profile",
    };
    let entries = [
        (format!("measured flank ({seen})"), MEASURED, true),
        (
            "the other flank (the opposite direction's)".into(),
            OPPOSITE,
            true,
        ),
        ("alpha1: steepest fitted line".into(), ALPHA1, false),
        ("alpha2: triangle H over R".into(), ALPHA2, false),
        ("plate".into(), BLACK, false),
    ];
    let mut x = 20;
    for (text, colour, filled) in entries {
        if filled {
            area.draw(&Rectangle::new([(x, 8), (x + 22, 20)], colour.filled()))?;
        } else {
            area.draw(&PathElement::new(
                [(x, 14), (x + 22, 14)],
                colour.stroke_width(3),
            ))?;
        }
        area.draw(&Text::new(text.clone(), (x + 28, 7), LABEL))?;
        x += 28 + 7 * text.len() as i32 + 18;
    }
    Ok(())
}
