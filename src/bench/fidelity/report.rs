//! The report as a whole: the tests and their comparison, and its files (CSV, Markdown and
//! the SVG plot of wall time against error).

use std::path::Path;

use plotters::prelude::*;

use crate::figures::{LABEL, draw_legend, log_ticks};
use serde::Serialize;

use super::compare::{ACCEPTED_ERROR_DEG, SettingRow, cheapest_accepted, compare, tost_z};
use super::runs::{FidelityJob, RunRecord, collect_runs, write_runs};

/// The report: the reference's spread and one row per setting (the reference first).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FidelityReport {
    /// The material's name.
    pub material: String,
    /// The contact friction angle of every test \[deg\].
    pub friction_deg: f64,
    /// The seeds each setting ran.
    pub seeds: Vec<u64>,
    /// The engine fingerprint the runs were keyed with.
    pub fingerprint: String,
    /// One row per setting, the reference first.
    pub rows: Vec<SettingRow>,
    /// Every test, as recorded.
    pub runs: Vec<RunRecord>,
    /// The cheapest setting whose changes are shown within `ACCEPTED_ERROR_DEG` (both TOST
    /// bounds under it), if any.
    pub choice: Option<String>,
    /// The looks the campaign planned, and the z its verdicts tested at ([`tost_z`]).
    pub planned_looks: usize,
    /// The one-sided z of the equivalence tests at this look [-].
    pub tost_z: f64,
}

/// Runs every setting on every seed, or reuses the tests found in `previous` with the same key
/// (`collect_runs`), and compares each setting with the first.
pub fn run_fidelity(
    job: &FidelityJob,
    previous: &[RunRecord],
    partial: Option<&Path>,
    report_progress: &(dyn Fn(&RunRecord, usize, usize) + Sync),
) -> std::io::Result<FidelityReport> {
    let runs = collect_runs(job, previous, partial, report_progress)?;
    let rows = compare(job.settings, &runs, job.planned_looks);
    let choice = cheapest_accepted(&rows);
    Ok(FidelityReport {
        material: job.material.definition.name.clone(),
        friction_deg: job.friction_deg,
        seeds: job.seeds.to_vec(),
        fingerprint: job.fingerprint.to_string(),
        rows,
        runs,
        choice,
        planned_looks: job.planned_looks.max(1),
        tost_z: tost_z(job.planned_looks),
    })
}

fn cell(v: Option<f64>) -> String {
    v.map_or_else(|| "-".to_string(), |v| format!("{v:.2}"))
}

/// The report as Markdown: the command, the table and the choice.
pub fn fidelity_markdown(report: &FidelityReport, command: &str) -> String {
    let mut s = format!(
        "Fidelity report: {}, phi_mu = {} deg, seeds {:?}, engine fingerprint {}.\n\n`{command}`\n\n",
        report.material, report.friction_deg, report.seeds, report.fingerprint
    );
    s += "| setting | K | dt | fill | lift [m/s] | rest [m/s] | spheres | tests (measured) | median wall [s] | steps | alpha1 mean (sd) | alpha2 mean (sd) | d alpha1 | d alpha2 | tests on 32 directions | alpha1, alpha2 sd on 32 | d alpha1, d alpha2 on 32 | compared on | SE alpha1, alpha2 | \\|d\\| + z SE alpha1, alpha2 | Pareto | verdict |\n";
    s += "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for r in &report.rows {
        s += &format!(
            "| {} | {:e} | {} | {} | {} | {} | {} | {} ({}) | {:.1} | {:.3e} | {} ({}) | {} ({}) | {} | {} | {} | {}, {} | {}, {} | {} | {}, {} | {}, {} | {} | {} |\n",
            r.setting,
            r.stiffness_scale,
            r.time_step_fraction,
            r.fill_mass_fraction,
            r.lift_speed_m_s,
            r.rest_speed_m_s,
            r.spheres_per_clump
                .map_or_else(|| "all".to_string(), |n| n.to_string()),
            r.runs,
            r.measured,
            r.wall_s,
            r.steps,
            cell(r.alpha1_mean_deg),
            cell(r.alpha1_sd_deg),
            cell(r.alpha2_mean_deg),
            cell(r.alpha2_sd_deg),
            cell(r.d_alpha1_deg),
            cell(r.d_alpha2_deg),
            r.dense_measured,
            cell(r.alpha1_dense_sd_deg),
            cell(r.alpha2_dense_sd_deg),
            cell(r.d_alpha1_dense_deg),
            cell(r.d_alpha2_dense_deg),
            r.compared_directions,
            cell(r.alpha1_se_deg),
            cell(r.alpha2_se_deg),
            cell(r.alpha1_tost_bound_deg),
            cell(r.alpha2_tost_bound_deg),
            if r.pareto { "yes" } else { "" },
            // A bare | would end the cell.
            r.verdict.replace('|', "\\|")
        );
    }
    let rule = format!(
        "|d| + {z:.3} SE < {ACCEPTED_ERROR_DEG} deg: two one-sided tests at 5%, spent over {looks} planned look(s)",
        z = report.tost_z,
        looks = report.planned_looks
    );
    s += &match &report.choice {
        Some(c) => format!(
            "\nCheapest setting shown within {ACCEPTED_ERROR_DEG} deg of the reference in both angles ({rule}): **{c}**.\n"
        ),
        None => format!(
            "\nNo cheaper setting is shown within {ACCEPTED_ERROR_DEG} deg of the reference in both angles ({rule}): keep the reference's knobs, or run the tests per side the verdicts name.\n"
        ),
    };
    s
}

/// Writes `fidelity.csv`, `runs.csv`, `fidelity.md` and `fidelity.svg` into `dir`; `runs.csv`
/// also keeps the tests of `previous` this report did not use (another plan's, for a later
/// `--resume`).
pub fn write_fidelity_report(
    report: &FidelityReport,
    previous: &[RunRecord],
    dir: &Path,
    command: &str,
) -> Result<(), Box<dyn std::error::Error>> {
    std::fs::create_dir_all(dir)?;
    let mut w = csv::Writer::from_path(dir.join("fidelity.csv"))?;
    for r in &report.rows {
        w.serialize(r)?;
    }
    w.flush()?;
    write_runs(&dir.join("runs.csv"), report.runs.iter().chain(previous))?;
    std::fs::write(dir.join("fidelity.md"), fidelity_markdown(report, command))?;
    plot(report, &dir.join("fidelity.svg"))?;
    Ok(())
}

/// Wall time against error, each setting with its standard error as a bar (the larger of the
/// two angles'), the Pareto front joined, the 0.5 deg line and the reference's spread (the
/// smaller of the two angles' sd) dashed; every mark and line in the legend.
fn plot(report: &FidelityReport, path: &Path) -> Result<(), Box<dyn std::error::Error>> {
    let points: Vec<(&SettingRow, f64, f64)> = report
        .rows
        .iter()
        .filter(|r| r.wall_s.is_finite() && r.wall_s > 0.0)
        .filter_map(|r| r.error_deg.map(|e| (r, r.wall_s, e)))
        .collect();
    let se = |r: &SettingRow| {
        r.alpha1_se_deg
            .into_iter()
            .chain(r.alpha2_se_deg)
            .fold(0.0, f64::max)
    };
    let root = SVGBackend::new(path, (900, 560)).into_drawing_area();
    root.fill(&WHITE)?;
    let (w_lo, w_hi) = points.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), p| {
        (lo.min(p.1), hi.max(p.1))
    });
    let (w_lo, w_hi) = if points.is_empty() {
        (1.0, 10.0)
    } else {
        (0.7 * w_lo, 1.4 * w_hi)
    };
    let spread = report
        .rows
        .first()
        .and_then(|r| r.alpha1_sd_deg.zip(r.alpha2_sd_deg))
        .map(|(a, b)| a.min(b));
    let e_hi = points
        .iter()
        .map(|p| p.2 + se(p.0))
        .chain(spread)
        .fold(ACCEPTED_ERROR_DEG, f64::max)
        * 1.35;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!(
                "{}: wall time per test against the change of the mean angles",
                report.material
            ),
            ("sans-serif", 18),
        )
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(
            (w_lo..w_hi)
                .log_scale()
                .with_key_points(log_ticks(w_lo, w_hi)),
            0.0..e_hi,
        )?;
    chart
        .configure_mesh()
        .x_desc("median wall time of one test [s]")
        .y_desc("max |change| of mean alpha1, alpha2 [deg]")
        .x_label_formatter(&|x| format!("{x}"))
        .label_style(LABEL)
        .draw()?;
    let mut front: Vec<(f64, f64)> = points
        .iter()
        .filter(|p| p.0.pareto)
        .map(|p| (p.1, p.2))
        .collect();
    front.sort_by(|a, b| a.0.total_cmp(&b.0));
    chart
        .draw_series(LineSeries::new(front, RED.stroke_width(2)))?
        .label("Pareto front: no setting both faster and closer")
        .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], RED.stroke_width(2)));
    let grey = BLACK.mix(0.5);
    chart
        .draw_series(LineSeries::new(
            [(w_lo, ACCEPTED_ERROR_DEG), (w_hi, ACCEPTED_ERROR_DEG)],
            grey,
        ))?
        .label(format!("accepted change, {ACCEPTED_ERROR_DEG} deg"))
        .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], grey));
    if let Some(sd) = spread {
        let blue = BLUE.mix(0.6);
        chart
            .draw_series(DashedLineSeries::new(
                [(w_lo, sd), (w_hi, sd)],
                6,
                4,
                blue.into(),
            ))?
            .label(format!(
                "reference's spread: smaller sd of the two angles, {sd:.2} deg"
            ))
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], blue));
    }
    chart.draw_series(points.iter().map(|p| {
        let colour = if p.0.pareto { RED } else { BLUE };
        ErrorBar::new_vertical(
            p.1,
            p.2 - se(p.0),
            p.2,
            p.2 + se(p.0),
            colour.stroke_width(1),
            6,
        )
    }))?;
    for (on_front, colour, label) in [
        (
            true,
            RED,
            "setting on the front, +/- the larger standard error",
        ),
        (
            false,
            BLUE,
            "setting off the front, +/- the larger standard error",
        ),
    ] {
        let marks: Vec<_> = points
            .iter()
            .filter(|p| p.0.pareto == on_front)
            .map(|p| Circle::new((p.1, p.2), 5, colour.filled()))
            .collect();
        if !marks.is_empty() {
            chart
                .draw_series(marks)?
                .label(label)
                .legend(move |(x, y)| Circle::new((x + 10, y), 5, colour.filled()));
        }
    }
    // Names beside their points, not on them.
    chart.draw_series(
        points.iter().map(|p| {
            EmptyElement::at((p.1, p.2)) + Text::new(p.0.setting.clone(), (9, -16), LABEL)
        }),
    )?;
    draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    root.present()?;
    Ok(())
}
