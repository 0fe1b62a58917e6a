//! The comparison of each setting with the reference: statistics over 8 and 32 directions,
//! the changes and their standard errors, the verdicts (an equivalence test per angle), the
//! Pareto front and the choice.

use serde::Serialize;

use super::plan::Setting;
use super::runs::{DENSE_DIRECTION_SETS, RunRecord};
use crate::material::Summary;

/// The largest change of a mean angle the report accepts for a default \[deg\].
pub const ACCEPTED_ERROR_DEG: f64 = 0.5;

/// The one-sided 95% quantile of the normal distribution: a change is shown to lie within
/// +-[`ACCEPTED_ERROR_DEG`] by two one-sided tests at 5% (TOST) when |d| + `TOST_Z` SE is under
/// it. The normal quantile, not Student's t, is a little lenient for a side of few tests (t at
/// 4 degrees of freedom is 2.13); the many-seed plans have tens of tests a side.
pub const TOST_Z: f64 = 1.645;

/// The z of each one-sided test at a report of a campaign that plans `looks` looks at its data
/// (each report of the tests so far, `--report-only` or a resumed run, is one): the 5% of each
/// side spent evenly over the looks (Bonferroni's alpha spending, conservative against any
/// schedule of looks; Jennison & Turnbull, Group Sequential Methods with Applications to
/// Clinical Trials, ch. 7), so that whichever look shows equivalence, the chance it does so
/// falsely stays under 5%. One look: [`TOST_Z`]. Fixed before the data: a campaign that
/// looks more often than it planned has no valid verdict.
pub fn tost_z(looks: usize) -> f64 {
    if looks <= 1 {
        return TOST_Z;
    }
    statrs::distribution::Normal::new(0.0, 1.0)
        .map(|n| {
            use statrs::distribution::ContinuousCDF;
            n.inverse_cdf(1.0 - 0.05 / looks as f64)
        })
        .unwrap_or(f64::INFINITY)
}

/// One setting's line of the report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SettingRow {
    /// The setting's label (the first row is the reference).
    pub setting: String,
    /// Its [`Fidelity::stiffness_scale`](crate::deposit::Fidelity::stiffness_scale) [-].
    pub stiffness_scale: f64,
    /// Its time step as a fraction of the stable limit [-].
    pub time_step_fraction: f64,
    /// Its share of the test's fill mass [-].
    pub fill_mass_fraction: f64,
    /// Its lift speed [m/s].
    pub lift_speed_m_s: f64,
    /// Its rest speed [m/s].
    pub rest_speed_m_s: f64,
    /// Its cap on spheres per clump (None: the templates as they are).
    pub spheres_per_clump: Option<u32>,
    /// Tests run / with a measured deposit.
    pub runs: usize,
    /// Tests with a measured deposit.
    pub measured: usize,
    /// Median wall time of one test \[s\] and mean steps.
    pub wall_s: f64,
    /// Mean engine steps of one test.
    pub steps: f64,
    /// Mean over the tests of their mean alpha1 \[deg\].
    pub alpha1_mean_deg: Option<f64>,
    /// Mean over the tests of their mean alpha2 \[deg\].
    pub alpha2_mean_deg: Option<f64>,
    /// Seed-to-seed standard deviation of the tests' mean angles \[deg\].
    pub alpha1_sd_deg: Option<f64>,
    /// The same for alpha2 \[deg\].
    pub alpha2_sd_deg: Option<f64>,
    /// Change of the mean angles against the reference \[deg\].
    pub d_alpha1_deg: Option<f64>,
    /// The same for alpha2 \[deg\].
    pub d_alpha2_deg: Option<f64>,
    /// The same over 32 directions, from the tests measured so ([`DENSE_DIRECTION_SETS`]):
    /// how many, their means and sds, and the changes against the reference's \[deg\].
    pub dense_measured: usize,
    /// Mean alpha1 over 32 directions \[deg\].
    pub alpha1_dense_mean_deg: Option<f64>,
    /// Mean alpha2 over 32 directions \[deg\].
    pub alpha2_dense_mean_deg: Option<f64>,
    /// Seed-to-seed standard deviation of alpha1 over 32 directions \[deg\].
    pub alpha1_dense_sd_deg: Option<f64>,
    /// Seed-to-seed standard deviation of alpha2 over 32 directions \[deg\].
    pub alpha2_dense_sd_deg: Option<f64>,
    /// Change of the 32-direction alpha1 against the reference's \[deg\].
    pub d_alpha1_dense_deg: Option<f64>,
    /// Change of the 32-direction alpha2 against the reference's \[deg\].
    pub d_alpha2_dense_deg: Option<f64>,
    /// The directions (8 or 32) of the comparison the verdict uses, by a rule fixed before the
    /// data: 32 when every measured test of the row and of the reference has its 32-direction
    /// means (and two or more a side), else 8 (the lab's). Never the one that looks better.
    pub compared_directions: usize,
    /// The larger of the two changes of that comparison, in magnitude \[deg\].
    pub error_deg: Option<f64>,
    /// Each angle's standard error of its change, sqrt(sd^2 / n + sd_ref^2 / n_ref) \[deg\].
    pub alpha1_se_deg: Option<f64>,
    /// The same for alpha2 \[deg\].
    pub alpha2_se_deg: Option<f64>,
    /// Each angle's |d| + z SE \[deg\] ([`tost_z`] of the planned looks): the change is shown
    /// within [`ACCEPTED_ERROR_DEG`] at 5% when this is under it.
    pub alpha1_tost_bound_deg: Option<f64>,
    /// The same for alpha2 \[deg\].
    pub alpha2_tost_bound_deg: Option<f64>,
    /// Tests per side that would show both changes within [`ACCEPTED_ERROR_DEG`] if the changes
    /// and sds stay as measured; none when already shown, or when a change is 0.5 deg or more.
    pub equivalence_tests_per_side: Option<usize>,
    /// Shown equivalent: both TOST bounds under [`ACCEPTED_ERROR_DEG`].
    pub accepted: bool,
    /// On the Pareto front of (wall time, error): no other row is both faster and closer.
    pub pareto: bool,
    /// `reference`, equivalent, shifted, not shown, or why the row failed, in words.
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
/// setting, Pareto front of (wall time, error) and verdicts at this look of `looks` planned
/// ([`tost_z`]).
pub(super) fn compare(settings: &[Setting], runs: &[RunRecord], looks: usize) -> Vec<SettingRow> {
    let z = tost_z(looks);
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
                alpha1_se_deg: None,
                alpha2_se_deg: None,
                alpha1_tost_bound_deg: None,
                alpha2_tost_bound_deg: None,
                equivalence_tests_per_side: None,
                accepted: false,
                pareto: false,
                verdict: String::new(),
            };
            (row, [eight, dense])
        })
        .unzip();
    let Some([eight_ref, dense_ref]) = stats.first() else {
        return rows;
    };
    for (i, row) in rows.iter_mut().enumerate() {
        let failed: Vec<&RunRecord> = runs
            .iter()
            .filter(|r| r.setting == row.setting && r.status == "failed")
            .collect();
        let [eight, dense] = &stats[i];
        let all_dense =
            dense.n == eight.n && dense_ref.n == eight_ref.n && dense.n >= 2 && dense_ref.n >= 2;
        let eight = Comparison::between(8, eight, eight_ref, z);
        let dense = Comparison::between(8 * DENSE_DIRECTION_SETS, dense, dense_ref, z);
        (row.d_alpha1_deg, row.d_alpha2_deg) = (
            eight.as_ref().map(|c| c.alpha1.d_deg),
            eight.as_ref().map(|c| c.alpha2.d_deg),
        );
        (row.d_alpha1_dense_deg, row.d_alpha2_dense_deg) = (
            dense.as_ref().map(|c| c.alpha1.d_deg),
            dense.as_ref().map(|c| c.alpha2.d_deg),
        );
        let chosen = if all_dense && dense.is_some() {
            dense
        } else {
            eight
        };
        if let Some(c) = &chosen {
            row.compared_directions = c.directions;
            row.error_deg = Some(c.alpha1.d_deg.abs().max(c.alpha2.d_deg.abs()));
            if i > 0 {
                (row.alpha1_se_deg, row.alpha2_se_deg) = (c.alpha1.se_deg, c.alpha2.se_deg);
                (row.alpha1_tost_bound_deg, row.alpha2_tost_bound_deg) = c.bounds();
                row.equivalence_tests_per_side = c.tests_per_side();
            }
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
            verdict(row, chosen.as_ref())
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

/// The cheapest setting after the reference that is shown equivalent, and cheaper than the
/// reference (a dearer one is no shortcut).
pub(super) fn cheapest_accepted(rows: &[SettingRow]) -> Option<String> {
    let reference_wall = rows.first().map_or(f64::INFINITY, |r| r.wall_s);
    rows.iter()
        .skip(1)
        .filter(|r| r.accepted && r.wall_s < reference_wall)
        .min_by(|a, b| a.wall_s.total_cmp(&b.wall_s))
        .map(|r| r.setting.clone())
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

/// One angle's change of the mean against the reference's.
#[derive(Clone, Copy)]
struct Change {
    d_deg: f64,
    /// sqrt(sd^2 + sd_ref^2): the standard error the change would have with one test a side,
    /// so with n a side it is this / sqrt(n) \[deg\].
    unit_se_deg: Option<f64>,
    /// sqrt(sd^2 / n + sd_ref^2 / n_ref), with two or more tests on each side \[deg\].
    se_deg: Option<f64>,
}

impl Change {
    /// The change of `row`'s (mean, sd) over `n` tests against `reference`'s over `n_ref`,
    /// None unless both have a mean.
    fn between(
        row: (Option<f64>, Option<f64>),
        n: usize,
        reference: (Option<f64>, Option<f64>),
        n_ref: usize,
    ) -> Option<Self> {
        let sds = row.1.zip(reference.1);
        Some(Self {
            d_deg: row.0? - reference.0?,
            unit_se_deg: sds.map(|(s, r)| s.hypot(r)),
            se_deg: sds.map(|(s, r)| (s * s / n as f64 + r * r / n_ref as f64).sqrt()),
        })
    }

    /// |d| + z SE: the change is shown within +-[`ACCEPTED_ERROR_DEG`] when this is under it.
    fn tost_bound_deg(&self, z: f64) -> Option<f64> {
        self.se_deg.map(|se| self.d_deg.abs() + z * se)
    }

    /// Shown within +-[`ACCEPTED_ERROR_DEG`] at 5% (TOST at z).
    fn equivalent(&self, z: f64) -> bool {
        self.tost_bound_deg(z)
            .is_some_and(|b| b < ACCEPTED_ERROR_DEG)
    }

    /// Over 0.5 deg and beyond twice its standard error: a change that is there, and larger
    /// than the tolerance as measured.
    fn shifted(&self) -> bool {
        self.se_deg
            .is_some_and(|se| self.d_deg.abs() > ACCEPTED_ERROR_DEG.max(2.0 * se))
    }

    /// The fewest tests per side with |d| + z unit_se / sqrt(n) under [`ACCEPTED_ERROR_DEG`], if
    /// d and the sds stay; None when |d| is 0.5 deg or more.
    fn tests_per_side(&self, z: f64) -> Option<usize> {
        let margin = ACCEPTED_ERROR_DEG - self.d_deg.abs();
        let unit = self.unit_se_deg?;
        (margin > 0.0).then(|| ((z * unit / margin).powi(2).floor() as usize + 1).max(2))
    }
}

/// The change of a setting's mean angles against the reference's, over 8 or 32 directions,
/// tested at `z` ([`tost_z`]).
struct Comparison {
    directions: usize,
    alpha1: Change,
    alpha2: Change,
    z: f64,
}

impl Comparison {
    /// `row`'s change against `reference`, None unless both have mean angles.
    fn between(
        directions: usize,
        row: &AngleStats,
        reference: &AngleStats,
        z: f64,
    ) -> Option<Self> {
        Some(Self {
            directions,
            alpha1: Change::between(row.alpha1, row.n, reference.alpha1, reference.n)?,
            alpha2: Change::between(row.alpha2, row.n, reference.alpha2, reference.n)?,
            z,
        })
    }

    fn bounds(&self) -> (Option<f64>, Option<f64>) {
        (
            self.alpha1.tost_bound_deg(self.z),
            self.alpha2.tost_bound_deg(self.z),
        )
    }

    fn equivalent(&self) -> bool {
        self.alpha1.equivalent(self.z) && self.alpha2.equivalent(self.z)
    }

    /// Tests per side that would show both changes equivalent, if they and the sds stay; None
    /// when both are shown already or one cannot be.
    fn tests_per_side(&self) -> Option<usize> {
        if self.equivalent() {
            return None;
        }
        Some(
            self.alpha1
                .tests_per_side(self.z)?
                .max(self.alpha2.tests_per_side(self.z)?),
        )
    }
}

/// The verdict on a setting from the chosen comparison of its changes, per angle: equivalent
/// (both TOST bounds under 0.5 deg); "shifted" when a change is over 0.5 deg and beyond twice
/// its standard error; otherwise not shown equivalent, with the tests per side that would show
/// it if the changes stay, or why it cannot be. The reference's seed-to-seed spread takes no
/// part: it is the scatter of one test, not how well a mean's change is known.
fn verdict(row: &mut SettingRow, chosen: Option<&Comparison>) -> String {
    let Some(c) = chosen else {
        return "no comparison".to_string();
    };
    let (Some(b1), Some(b2)) = c.bounds() else {
        return "not shown equivalent: no SE with one test on a side".to_string();
    };
    let bounds = format!("|d| + {:.3} SE: alpha1 {b1:.2}, alpha2 {b2:.2} deg", c.z);
    let angles = [("alpha1", &c.alpha1), ("alpha2", &c.alpha2)];
    let named = |pick: fn(&Change) -> bool| {
        angles
            .iter()
            .filter(|(_, a)| pick(a))
            .map(|(name, a)| format!("d {name} = {:+.2} deg", a.d_deg))
            .collect::<Vec<_>>()
            .join(" and ")
    };
    if c.equivalent() {
        row.accepted = true;
        format!("equivalent within 0.5 deg ({bounds})")
    } else if c.alpha1.shifted() || c.alpha2.shifted() {
        format!(
            "shifted: {}, over 0.5 deg and beyond 2 SE ({bounds})",
            named(Change::shifted)
        )
    } else if let Some(n) = c.tests_per_side() {
        format!(
            "not shown equivalent ({bounds}): needs about {n} tests per side if the changes stay"
        )
    } else {
        format!(
            "not shown equivalent ({bounds}): {}, over 0.5 deg but within 2 SE, cannot be shown \
             equivalent while it stays (more tests tell whether it is shifted)",
            named(|a| a.d_deg.abs() >= ACCEPTED_ERROR_DEG)
        )
    }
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

    /// `n` tests of `setting` whose angles have exactly the given (mean, sample sd): half a
    /// step above the mean and half below, and one at the mean when `n` is odd.
    fn runs_with(
        setting: &str,
        n: usize,
        alpha1: (f64, f64),
        alpha2: (f64, f64),
        wall_s: f64,
    ) -> Vec<RunRecord> {
        let pairs = n / 2;
        // The step whose 2 * pairs squared deviations sum to (n - 1) sd^2.
        let step = |sd: f64| sd * ((n - 1) as f64 / (2 * pairs) as f64).sqrt();
        (0..n)
            .map(|k| {
                let sign = match k {
                    k if k < pairs => 1.0,
                    k if k < 2 * pairs => -1.0,
                    _ => 0.0,
                };
                let a1 = alpha1.0 + sign * step(alpha1.1);
                let a2 = alpha2.0 + sign * step(alpha2.1);
                run(setting, k as u64 + 1, a1, a2, wall_s)
            })
            .collect()
    }

    /// Cross-check of the comparison on made-up runs whose statistics are known by hand:
    /// reference alpha1 26 +- 1.41 (sd), alpha2 22 +- 1.41, so every two-test row has SE 1.41
    /// per angle (alpha2 1.0 where the row's sd is 0) and a TOST bound |d| + 2.33. "close"
    /// moves alpha1 by +0.3: not shown equivalent, and 271 tests per side would show it
    /// (1.645 * sqrt(2 + 2) / 0.2 = 16.45, squared 270.6); "far" by +4.0 (shifted: over 0.5 deg
    /// and beyond 2 SE = 2.83), "noisy" by +0.8 and "unsure" by +2.0 (over 0.5 deg, within 2 SE:
    /// cannot be shown equivalent); "single" by +0.1 on one test, which has no SE; the failed
    /// setting is named; the front is the cheapest good setting and the reference; nothing is
    /// chosen. With a precise reference (sd 0.07) a change of 0.025 deg is shown equivalent and
    /// chosen.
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
        let rows = compare(&settings, &runs, 1);
        let sd = 2f64.sqrt();
        assert!((rows[0].alpha1_sd_deg.unwrap() - sd).abs() < 1e-12);
        assert_eq!(rows[0].verdict, "reference");
        assert_eq!(rows[0].alpha1_tost_bound_deg, None);
        let close = &rows[1];
        assert!((close.d_alpha1_deg.unwrap() - 0.3).abs() < 1e-9);
        assert!((close.alpha1_se_deg.unwrap() - sd).abs() < 1e-9);
        assert!((close.alpha2_se_deg.unwrap() - sd).abs() < 1e-9);
        assert!((close.alpha1_tost_bound_deg.unwrap() - (0.3 + TOST_Z * sd)).abs() < 1e-9);
        assert_eq!(close.equivalence_tests_per_side, Some(271));
        assert!(!close.accepted);
        assert_eq!(
            close.verdict,
            "not shown equivalent (|d| + 1.645 SE: alpha1 2.63, alpha2 2.33 deg): needs about \
             271 tests per side if the changes stay"
        );
        let far = &rows[2];
        assert!((far.alpha2_se_deg.unwrap() - 1.0).abs() < 1e-9);
        assert!(
            far.verdict
                .starts_with("shifted: d alpha1 = +4.00 deg, over 0.5 deg and beyond 2 SE"),
            "{}",
            far.verdict
        );
        for row in [&rows[3], &rows[5]] {
            assert!(
                row.verdict
                    .contains("over 0.5 deg but within 2 SE, cannot be shown equivalent"),
                "{}",
                row.verdict
            );
            assert_eq!(row.equivalence_tests_per_side, None);
        }
        assert!(rows[3].verdict.contains("d alpha1 = +0.80 deg"));
        assert_eq!(
            rows[6].verdict,
            "not shown equivalent: no SE with one test on a side"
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
        let rows = compare(&settings, &runs, 1);
        assert!(
            rows[1].verdict.starts_with("equivalent within 0.5 deg"),
            "{}",
            rows[1].verdict
        );
        assert_eq!(cheapest_accepted(&rows).as_deref(), Some("precise"));
    }

    /// Analytic check of the equivalence rule (TOST), on runs built to exact means and sds, 8
    /// tests a side, reference sd 0.48 in both angles. A change of +0.45 deg in alpha1 with SE
    /// 0.24 (sqrt(2 * 0.48^2 / 8)) was accepted by the old rule (|d| < 0.5, under the spread
    /// 0.48, 2 SE = 0.48 < 0.5) but its 95% interval reaches 0.84 deg: refused, with its bound
    /// |d| + 1.645 SE = 0.8448 and the 499 tests per side that would show it
    /// (1.645 * 0.48 sqrt(2) / 0.05 = 22.33, squared 498.8). The same means and sds on 498 tests
    /// a side give a bound of 0.50004 (refused), on 499 of 0.49999 (accepted). Changes of +0.10
    /// and -0.05 deg with sd 0.40 (SE 0.221, bounds 0.463 and 0.413) pass and are chosen.
    #[test]
    fn equivalence_needs_both_tost_bounds_under_half_a_degree() {
        let settings = [
            setting("reference", 0.1),
            setting("old rule accepted", 0.2),
            setting("equivalent", 0.3),
        ];
        let mut runs = runs_with("reference", 8, (26.0, 0.48), (22.0, 0.48), 100.0);
        runs.extend(runs_with(
            "old rule accepted",
            8,
            (26.45, 0.48),
            (22.0, 0.48),
            50.0,
        ));
        runs.extend(runs_with("equivalent", 8, (26.1, 0.4), (21.95, 0.4), 60.0));
        let rows = compare(&settings, &runs, 1);

        let refused = &rows[1];
        assert!((refused.d_alpha1_deg.unwrap() - 0.45).abs() < 1e-9);
        assert!((refused.alpha1_se_deg.unwrap() - 0.24).abs() < 1e-9);
        assert!((refused.alpha1_tost_bound_deg.unwrap() - 0.8448).abs() < 1e-9);
        assert!(refused.alpha2_tost_bound_deg.unwrap() < ACCEPTED_ERROR_DEG);
        assert!(!refused.accepted);
        assert_eq!(refused.equivalence_tests_per_side, Some(499));
        assert!(
            refused.verdict.starts_with(
                "not shown equivalent (|d| + 1.645 SE: alpha1 0.84, alpha2 0.39 deg): needs \
                 about 499 tests per side"
            ),
            "{}",
            refused.verdict
        );

        let passed = &rows[2];
        let se = (0.4f64.powi(2) / 8.0 + 0.48f64.powi(2) / 8.0).sqrt();
        assert!((passed.alpha2_se_deg.unwrap() - se).abs() < 1e-9);
        assert!((passed.alpha1_tost_bound_deg.unwrap() - (0.1 + TOST_Z * se)).abs() < 1e-9);
        assert!((passed.alpha2_tost_bound_deg.unwrap() - (0.05 + TOST_Z * se)).abs() < 1e-9);
        assert!(passed.accepted, "{}", passed.verdict);
        assert_eq!(passed.equivalence_tests_per_side, None);
        assert_eq!(
            passed.verdict,
            "equivalent within 0.5 deg (|d| + 1.645 SE: alpha1 0.46, alpha2 0.41 deg)"
        );
        assert_eq!(cheapest_accepted(&rows).as_deref(), Some("equivalent"));

        for (n, accepted) in [(498, false), (499, true)] {
            let mut runs = runs_with("reference", n, (26.0, 0.48), (22.0, 0.48), 100.0);
            runs.extend(runs_with(
                "old rule accepted",
                n,
                (26.45, 0.48),
                (22.0, 0.48),
                50.0,
            ));
            let rows = compare(&settings[..2], &runs, 1);
            assert_eq!(rows[1].accepted, accepted, "{n}: {}", rows[1].verdict);
        }
    }

    /// Cross-check of the rule that picks the comparison, fixed before the data, on made-up
    /// runs: the 8-direction means are noisy (alpha1 sd 2 and 2.8, SE 2.3 deg: not shown
    /// equivalent), the 32-direction means of the same tests precise (sd 0.07, SE 0.07 per
    /// angle, changes +0.05, TOST bounds 0.17). With every test measured on 32 directions the
    /// verdict uses them and is equivalent; with one test on either side lacking them (an
    /// older build's record) it uses the 8 directions, and is not, however much more precise
    /// the 32 would have been.
    #[test]
    fn the_dense_comparison_decides_only_when_every_test_has_it() {
        let settings = [setting("reference", 0.1), setting("cheap", 0.2)];
        let dense = |mut r: RunRecord, a1: f64, a2: f64| {
            r.alpha1_dense_mean_deg = Some(a1);
            r.alpha2_dense_mean_deg = Some(a2);
            r
        };
        let runs = [
            dense(run("reference", 1, 24.0, 22.0, 100.0), 26.0, 22.0),
            dense(run("reference", 2, 28.0, 22.1, 100.0), 26.1, 22.1),
            dense(run("cheap", 1, 28.0, 22.0, 50.0), 26.05, 22.05),
            dense(run("cheap", 2, 24.0, 22.1, 50.0), 26.15, 22.15),
        ];
        let rows = compare(&settings, &runs, 1);
        assert_eq!((rows[0].measured, rows[0].dense_measured), (2, 2));
        assert_eq!(rows[1].compared_directions, 32);
        assert!((rows[1].d_alpha1_dense_deg.unwrap() - 0.05).abs() < 1e-9);
        assert!((rows[1].alpha1_se_deg.unwrap() - 0.005f64.sqrt()).abs() < 1e-9);
        assert!((rows[1].alpha2_se_deg.unwrap() - 0.005f64.sqrt()).abs() < 1e-9);
        assert!(rows[1].accepted, "{}", rows[1].verdict);

        let mut one_short = runs.to_vec();
        one_short.push(run("reference", 3, 26.0, 22.0, 100.0));
        let rows = compare(&settings, &one_short, 1);
        assert_eq!(rows[0].dense_measured, 2);
        assert_eq!(rows[1].compared_directions, 8);
        assert!(
            rows[1].verdict.starts_with("not shown equivalent"),
            "{}",
            rows[1].verdict
        );
    }

    /// Analytic: the planned looks spend the 5% of each side evenly (z = the normal quantile
    /// at 1 - 0.05 / looks: 1.645, 1.960, 2.241 for 1, 2, 4 looks), and a change shown
    /// equivalent at one look is not at four when its bound needs the smaller z.
    #[test]
    fn planned_looks_raise_the_equivalence_quantile() {
        assert_eq!(tost_z(1), TOST_Z);
        assert!((tost_z(2) - 1.959_964).abs() < 1e-5);
        assert!((tost_z(4) - 2.241_403).abs() < 1e-5);
        let settings = [setting("reference", 0.1), setting("cheap", 0.2)];
        let mut runs = runs_with("reference", 100, (26.0, 1.0), (22.0, 1.0), 100.0);
        // d = 0.2, SE = sqrt(2 / 100) = 0.141: 0.2 + 1.645 SE = 0.433, 0.2 + 2.241 SE = 0.517.
        runs.extend(runs_with("cheap", 100, (26.2, 1.0), (22.0, 1.0), 50.0));
        let one = compare(&settings, &runs, 1);
        let four = compare(&settings, &runs, 4);
        assert!(one[1].accepted, "{}", one[1].verdict);
        assert!(!four[1].accepted, "{}", four[1].verdict);
        assert!(
            four[1].verdict.contains("|d| + 2.241 SE"),
            "{}",
            four[1].verdict
        );
    }
}
