//! The comparison of each setting with the reference: statistics over 8 and 32 directions,
//! the changes and their standard errors, the verdicts, the Pareto front and the choice.

use serde::Serialize;

use super::plan::Setting;
use super::runs::{DENSE_DIRECTION_SETS, RunRecord};
use crate::material::Summary;

/// The largest change of a mean angle the report accepts for a default [deg].
pub const ACCEPTED_ERROR_DEG: f64 = 0.5;

/// One setting's line of the report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SettingRow {
    pub setting: String,
    pub stiffness_scale: f64,
    pub time_step_fraction: f64,
    pub fill_mass_fraction: f64,
    pub lift_speed_m_s: f64,
    pub rest_speed_m_s: f64,
    pub spheres_per_clump: Option<u32>,
    /// Tests run / with a measured deposit.
    pub runs: usize,
    pub measured: usize,
    /// Median wall time of one test [s] and mean steps.
    pub wall_s: f64,
    pub steps: f64,
    pub alpha1_mean_deg: Option<f64>,
    pub alpha2_mean_deg: Option<f64>,
    /// Seed-to-seed standard deviation of the tests' mean angles [deg].
    pub alpha1_sd_deg: Option<f64>,
    pub alpha2_sd_deg: Option<f64>,
    /// Change of the mean angles against the reference [deg].
    pub d_alpha1_deg: Option<f64>,
    pub d_alpha2_deg: Option<f64>,
    /// The same over 32 directions, from the tests measured so ([`DENSE_DIRECTION_SETS`]):
    /// how many, their means and sds, and the changes against the reference's [deg].
    pub dense_measured: usize,
    pub alpha1_dense_mean_deg: Option<f64>,
    pub alpha2_dense_mean_deg: Option<f64>,
    pub alpha1_dense_sd_deg: Option<f64>,
    pub alpha2_dense_sd_deg: Option<f64>,
    pub d_alpha1_dense_deg: Option<f64>,
    pub d_alpha2_dense_deg: Option<f64>,
    /// The directions (8 or 32) of the comparison the verdict uses: the one with the smaller
    /// standard error (both estimate the same change).
    pub compared_directions: usize,
    /// The larger of the two changes of that comparison, in magnitude [deg].
    pub error_deg: Option<f64>,
    /// Standard error of its changes (the larger of the two angles'),
    /// sqrt(sd^2 / n + sd_ref^2 / n_ref) [deg]: a change is resolved when twice this is under
    /// `ACCEPTED_ERROR_DEG`.
    pub error_se_deg: Option<f64>,
    /// Accepted (under 0.5 deg and under the reference's spread) and resolved.
    pub accepted: bool,
    pub pareto: bool,
    pub verdict: String,
}

/// Mean and (with two or more values) sample standard deviation.
fn mean_sd(values: &[f64]) -> (Option<f64>, Option<f64>) {
    let summary = Summary::of(values);
    (
        summary.map(|s| s.mean),
        summary.filter(|s| s.n > 1).map(|s| s.std),
    )
}

/// The rows of the report from the runs (in plan order): statistics, changes against the first
/// setting, Pareto front of (wall time, error) and verdicts.
pub(super) fn compare(settings: &[Setting], runs: &[RunRecord]) -> Vec<SettingRow> {
    // Per row, the statistics over 8 and over 32 directions.
    let (mut rows, stats): (Vec<SettingRow>, Vec<[AngleStats; 2]>) = settings
        .iter()
        .map(|s| {
            let mine: Vec<&RunRecord> = runs.iter().filter(|r| r.setting == s.label).collect();
            let measured: Vec<&RunRecord> = mine
                .iter()
                .copied()
                .filter(|r| r.status == "ok" && !r.no_deposit && r.alpha1_mean_deg.is_some())
                .collect();
            let eight = AngleStats::of(&measured, |r| (r.alpha1_mean_deg, r.alpha2_mean_deg));
            let dense = AngleStats::of(&measured, |r| {
                (r.alpha1_dense_mean_deg, r.alpha2_dense_mean_deg)
            });
            let walls: Vec<f64> = mine
                .iter()
                .filter(|r| r.status == "ok")
                .map(|r| r.wall_s)
                .collect();
            let f = &s.fidelity;
            let row = SettingRow {
                setting: s.label.clone(),
                stiffness_scale: f.stiffness_scale,
                time_step_fraction: f.time_step_fraction,
                fill_mass_fraction: f.fill_mass_fraction,
                lift_speed_m_s: f.lift_speed_m_s,
                rest_speed_m_s: f.rest_speed_m_s,
                spheres_per_clump: f.spheres_per_clump,
                runs: mine.len(),
                measured: measured.len(),
                wall_s: Summary::of(&walls).map_or(f64::NAN, |s| s.median),
                steps: mine.iter().map(|r| r.steps as f64).sum::<f64>() / mine.len().max(1) as f64,
                alpha1_mean_deg: eight.alpha1.0,
                alpha2_mean_deg: eight.alpha2.0,
                alpha1_sd_deg: eight.alpha1.1,
                alpha2_sd_deg: eight.alpha2.1,
                d_alpha1_deg: None,
                d_alpha2_deg: None,
                dense_measured: dense.n,
                alpha1_dense_mean_deg: dense.alpha1.0,
                alpha2_dense_mean_deg: dense.alpha2.0,
                alpha1_dense_sd_deg: dense.alpha1.1,
                alpha2_dense_sd_deg: dense.alpha2.1,
                d_alpha1_dense_deg: None,
                d_alpha2_dense_deg: None,
                compared_directions: 8,
                error_deg: None,
                error_se_deg: None,
                accepted: false,
                pareto: false,
                verdict: String::new(),
            };
            (row, [eight, dense])
        })
        .unzip();
    let (Some(reference), Some([eight_ref, dense_ref])) = (rows.first().cloned(), stats.first())
    else {
        return rows;
    };
    for (i, row) in rows.iter_mut().enumerate() {
        let failed: Vec<&RunRecord> = runs
            .iter()
            .filter(|r| r.setting == row.setting && r.status == "failed")
            .collect();
        let [eight, dense] = &stats[i];
        let eight = Comparison::between(8, eight, eight_ref);
        let dense = Comparison::between(8 * DENSE_DIRECTION_SETS, dense, dense_ref);
        (row.d_alpha1_deg, row.d_alpha2_deg) = (
            eight.as_ref().map(|c| c.d_alpha1),
            eight.as_ref().map(|c| c.d_alpha2),
        );
        (row.d_alpha1_dense_deg, row.d_alpha2_dense_deg) = (
            dense.as_ref().map(|c| c.d_alpha1),
            dense.as_ref().map(|c| c.d_alpha2),
        );
        let chosen = match (eight, dense) {
            (Some(e), Some(d)) if d.se < e.se => Some(d),
            (None, d) => d,
            (e, _) => e,
        };
        if let Some(c) = &chosen {
            row.compared_directions = c.directions;
            row.error_deg = Some(c.d_alpha1.abs().max(c.d_alpha2.abs()));
            row.error_se_deg = (i > 0).then_some(c.se).flatten();
        }
        row.verdict = if let Some(first) = failed.first() {
            format!(
                "failed in {} of {} tests: {}",
                failed.len(),
                row.runs,
                first.error
            )
        } else if row.measured < row.runs {
            format!(
                "no deposit in {} of {} tests",
                row.runs - row.measured,
                row.runs
            )
        } else if i == 0 {
            "reference".to_string()
        } else {
            verdict(row, &reference, chosen.as_ref())
        };
    }
    let points: Vec<(usize, f64, f64)> = rows
        .iter()
        .enumerate()
        .filter(|(_, r)| r.wall_s.is_finite() && !r.verdict.starts_with("failed"))
        .filter_map(|(i, r)| r.error_deg.map(|e| (i, r.wall_s, e)))
        .collect();
    for &(i, wall, error) in &points {
        let dominated = points
            .iter()
            .any(|&(j, w, e)| j != i && w <= wall && e <= error && (w < wall || e < error));
        rows[i].pareto = !dominated;
    }
    rows
}

/// The cheapest setting after the reference that is accepted and resolved, and cheaper than
/// the reference (a dearer one is no shortcut).
pub(super) fn cheapest_accepted(rows: &[SettingRow]) -> Option<String> {
    let reference_wall = rows.first().map_or(f64::INFINITY, |r| r.wall_s);
    rows.iter()
        .skip(1)
        .filter(|r| r.accepted && r.wall_s < reference_wall)
        .min_by(|a, b| a.wall_s.total_cmp(&b.wall_s))
        .map(|r| r.setting.clone())
}

/// Standard error of a difference of two means from their sds and counts [deg].
fn difference_se(a: (Option<f64>, usize), b: (Option<f64>, usize)) -> Option<f64> {
    let ((Some(sa), na), (Some(sb), nb)) = (a, b) else {
        return None;
    };
    Some((sa * sa / na as f64 + sb * sb / nb as f64).sqrt())
}

/// Mean and sample sd of alpha1 and alpha2 over the tests that have both of one measurement.
struct AngleStats {
    n: usize,
    alpha1: (Option<f64>, Option<f64>),
    alpha2: (Option<f64>, Option<f64>),
}

impl AngleStats {
    fn of(runs: &[&RunRecord], pick: fn(&RunRecord) -> (Option<f64>, Option<f64>)) -> Self {
        let (a1, a2): (Vec<f64>, Vec<f64>) = runs
            .iter()
            .filter_map(|r| match pick(r) {
                (Some(a), Some(b)) => Some((a, b)),
                _ => None,
            })
            .unzip();
        Self {
            n: a1.len(),
            alpha1: mean_sd(&a1),
            alpha2: mean_sd(&a2),
        }
    }
}

/// The change of a setting's mean angles against the reference's, over 8 or 32 directions.
struct Comparison {
    directions: usize,
    d_alpha1: f64,
    d_alpha2: f64,
    /// The larger of the two angles' standard errors, with two or more tests on each side.
    se: Option<f64>,
}

impl Comparison {
    /// `row`'s change against `reference`, None unless both have mean angles.
    fn between(directions: usize, row: &AngleStats, reference: &AngleStats) -> Option<Self> {
        let change = |a: (Option<f64>, _), b: (Option<f64>, _)| a.0.zip(b.0).map(|(a, b)| a - b);
        let se = |a: (_, Option<f64>), b: (_, Option<f64>)| {
            difference_se((a.1, row.n), (b.1, reference.n))
        };
        Some(Self {
            directions,
            d_alpha1: change(row.alpha1, reference.alpha1)?,
            d_alpha2: change(row.alpha2, reference.alpha2)?,
            se: se(row.alpha1, reference.alpha1)
                .zip(se(row.alpha2, reference.alpha2))
                .map(|(a, b)| a.max(b)),
        })
    }
}

/// The verdict on a setting from the chosen comparison of its changes; the spread is the
/// reference's seed-to-seed sd of the 8 directions' means (what one test reports). A change
/// over 0.5 deg and over the spread is "shifted" only when it is also beyond twice its
/// standard error: with a few seeds the reference's sd can fall far below the true spread
/// (M2 alpha2: 0.21 deg on 3 seeds, 1.0 on 97), so beating it alone proves nothing.
fn verdict(row: &mut SettingRow, reference: &SettingRow, chosen: Option<&Comparison>) -> String {
    let Some(&Comparison {
        d_alpha1: d1,
        d_alpha2: d2,
        se,
        ..
    }) = chosen
    else {
        return "no comparison".to_string();
    };
    let (Some(sd1), Some(sd2)) = (reference.alpha1_sd_deg, reference.alpha2_sd_deg) else {
        return "no spread at the reference (one seed)".to_string();
    };
    let small = d1.abs() < ACCEPTED_ERROR_DEG && d2.abs() < ACCEPTED_ERROR_DEG;
    let noise = d1.abs() < sd1 && d2.abs() < sd2;
    let resolved = se.is_some_and(|se| 2.0 * se < ACCEPTED_ERROR_DEG);
    let beyond_se = se.is_some_and(|se| d1.abs().max(d2.abs()) > 2.0 * se);
    match (small, noise) {
        (true, true) if resolved => {
            row.accepted = true;
            "accepted: under 0.5 deg and under the spread".to_string()
        }
        (true, true) => format!(
            "under 0.5 deg and under the spread, but not resolved ({}): more seeds",
            two_se(se)
        ),
        (true, false) => "under 0.5 deg but above the spread".to_string(),
        (false, true) => "above 0.5 deg but under the spread: noise, more seeds needed".to_string(),
        (false, false) if beyond_se => {
            "shifted: above 0.5 deg, above the spread and beyond 2 SE".to_string()
        }
        (false, false) => format!(
            "above 0.5 deg and above the spread, but within 2 SE ({}): more seeds",
            two_se(se)
        ),
    }
}

/// Twice the standard error for a verdict's text; with one test on a side there is none.
fn two_se(se: Option<f64>) -> String {
    se.map_or_else(
        || "no SE with one test on a side".to_string(),
        |se| format!("2 SE = {:.2} deg", 2.0 * se),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::deposit::Fidelity;

    fn setting(label: &str, dt: f64) -> Setting {
        Setting {
            label: label.to_string(),
            fidelity: Fidelity {
                time_step_fraction: dt,
                ..Fidelity::default()
            },
        }
    }

    fn run(setting: &str, seed: u64, a1: f64, a2: f64, wall_s: f64) -> RunRecord {
        RunRecord {
            key: format!("{setting} {seed}"),
            setting: setting.to_string(),
            seed,
            status: "ok".to_string(),
            error: String::new(),
            alpha1_mean_deg: Some(a1),
            alpha2_mean_deg: Some(a2),
            alpha1_dense_mean_deg: None,
            alpha2_dense_mean_deg: None,
            no_deposit: false,
            spheres: 100,
            steps: 1000,
            simulated_s: 1.0,
            wall_s,
        }
    }

    /// Cross-check of the comparison on made-up runs whose statistics are known by hand:
    /// reference alpha1 26 +- 1.41 (sd), alpha2 22 +- 1.41; "close" moves alpha1 by +0.3
    /// (under 0.5 deg and the spread, but two seeds cannot resolve it: 2 SE = 2.8 deg), "far"
    /// by +4.0 (shifted: beyond the spread and 2 SE = 2.8), "unsure" by +2.0 (beyond the
    /// spread, within 2 SE), "noisy" by 0.8 (above 0.5 deg, under the spread); "single" by
    /// +0.1 on one test, which has no SE and so is not resolved; the failed setting is named;
    /// the front is the cheapest good setting and the reference; nothing is chosen. With a
    /// precise reference (sd 0.07) a change of 0.025 deg is resolved and chosen.
    #[test]
    fn comparison_statistics_verdicts_and_front() {
        let settings = [
            setting("reference", 0.1),
            setting("close", 0.2),
            setting("far", 0.4),
            setting("noisy", 0.3),
            setting("broken", 0.5),
            setting("unsure", 0.6),
            setting("single", 0.7),
        ];
        let mut runs = vec![
            run("reference", 1, 25.0, 21.0, 100.0),
            run("reference", 2, 27.0, 23.0, 100.0),
            run("close", 1, 25.3, 21.0, 50.0),
            run("close", 2, 27.3, 23.0, 50.0),
            run("far", 1, 29.0, 22.0, 20.0),
            run("far", 2, 31.0, 22.0, 20.0),
            run("noisy", 1, 25.8, 21.0, 60.0),
            run("noisy", 2, 27.8, 23.0, 60.0),
        ];
        let mut broken = run("broken", 1, 0.0, 0.0, 0.0);
        broken.status = "failed".to_string();
        broken.error = "overlap beyond the limit".to_string();
        runs.push(broken);
        runs.push(run("unsure", 1, 27.0, 22.0, 200.0));
        runs.push(run("unsure", 2, 29.0, 22.0, 200.0));
        runs.push(run("single", 1, 26.1, 22.0, 300.0));
        let rows = compare(&settings, &runs);
        let sd = 2f64.sqrt();
        assert!((rows[0].alpha1_sd_deg.unwrap() - sd).abs() < 1e-12);
        assert_eq!(rows[0].verdict, "reference");
        assert!((rows[1].d_alpha1_deg.unwrap() - 0.3).abs() < 1e-9);
        assert!(
            rows[1].verdict.contains("not resolved"),
            "{}",
            rows[1].verdict
        );
        assert!((rows[1].error_se_deg.unwrap() - sd).abs() < 1e-9);
        assert!(
            rows[2].verdict.starts_with("shifted"),
            "{}",
            rows[2].verdict
        );
        assert!(rows[3].verdict.contains("noise"), "{}", rows[3].verdict);
        assert!(
            rows[5].verdict.contains("within 2 SE (2 SE = 2.83 deg)"),
            "{}",
            rows[5].verdict
        );
        assert!(
            rows[6]
                .verdict
                .contains("not resolved (no SE with one test on a side)"),
            "{}",
            rows[6].verdict
        );
        assert!(rows[4].verdict.contains("overlap beyond the limit"));
        let front: Vec<&str> = rows
            .iter()
            .filter(|r| r.pareto)
            .map(|r| r.setting.as_str())
            .collect();
        assert_eq!(front, ["reference", "close", "far"]);
        assert_eq!(cheapest_accepted(&rows), None);

        let settings = [setting("reference", 0.1), setting("precise", 0.2)];
        let runs = [
            run("reference", 1, 26.0, 22.0, 100.0),
            run("reference", 2, 26.1, 22.1, 100.0),
            run("precise", 1, 26.05, 22.0, 50.0),
            run("precise", 2, 26.1, 22.1, 50.0),
        ];
        let rows = compare(&settings, &runs);
        assert!(
            rows[1].verdict.starts_with("accepted"),
            "{}",
            rows[1].verdict
        );
        assert_eq!(cheapest_accepted(&rows).as_deref(), Some("precise"));
    }

    /// Cross-check of the choice between the two comparisons on made-up runs: the 8-direction
    /// means are noisy (sd 2 and 2.8, 2 SE = 4.6 deg: not resolved), the 32-direction means of the
    /// same tests precise (sd 0.07, SE 0.07): the verdict uses the 32 directions, whose change (+0.05)
    /// is resolved and accepted; records without 32-direction means (older builds) count for
    /// the 8-direction comparison only.
    #[test]
    fn the_more_precise_comparison_decides() {
        let settings = [setting("reference", 0.1), setting("cheap", 0.2)];
        let dense = |mut r: RunRecord, a1: f64, a2: f64| {
            r.alpha1_dense_mean_deg = Some(a1);
            r.alpha2_dense_mean_deg = Some(a2);
            r
        };
        let runs = [
            dense(run("reference", 1, 24.0, 22.0, 100.0), 26.0, 22.0),
            dense(run("reference", 2, 28.0, 22.1, 100.0), 26.1, 22.1),
            run("reference", 3, 26.0, 22.0, 100.0),
            dense(run("cheap", 1, 28.0, 22.0, 50.0), 26.05, 22.05),
            dense(run("cheap", 2, 24.0, 22.1, 50.0), 26.15, 22.15),
        ];
        let rows = compare(&settings, &runs);
        assert_eq!((rows[0].measured, rows[0].dense_measured), (3, 2));
        assert_eq!(rows[1].compared_directions, 32);
        assert!((rows[1].d_alpha1_dense_deg.unwrap() - 0.05).abs() < 1e-9);
        assert!((rows[1].error_se_deg.unwrap() - 0.005f64.sqrt()).abs() < 1e-9);
        assert!(
            rows[1].verdict.starts_with("accepted"),
            "{}",
            rows[1].verdict
        );

        let eight_only: Vec<RunRecord> = runs
            .iter()
            .map(|r| RunRecord {
                alpha1_dense_mean_deg: None,
                alpha2_dense_mean_deg: None,
                ..r.clone()
            })
            .collect();
        let rows = compare(&settings, &eight_only);
        assert_eq!(rows[1].compared_directions, 8);
        assert!(
            rows[1].verdict.contains("not resolved"),
            "{}",
            rows[1].verdict
        );
    }
}
