//! The Eq. 1 discrepancy between simulated and measured mean deposit angles.

use serde::{Deserialize, Serialize};

use crate::material::{DepositTest, Summary};

/// Which discrepancy the search minimises. Eq. 1 takes the union of the alpha1 and alpha2
/// criteria without saying how they combine when they disagree, so the choice is the user's.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Objective {
    /// |mu_alpha1(phi) - mu_alpha1,exp| alone.
    Alpha1,
    /// |mu_alpha2(phi) - mu_alpha2,exp| alone.
    Alpha2,
    /// Sum of both errors squared, each standardised by the lab's spread of that angle, so that
    /// the angle the lab measures more precisely weighs more.
    #[default]
    Combined,
}

impl Objective {
    /// The three objectives, in the order reports list them.
    pub const ALL: [Objective; 3] = [Objective::Alpha1, Objective::Alpha2, Objective::Combined];
}

/// Floor of the standardising spread \[deg\]: lab angles are read to about half a degree, and a
/// zero spread (identical observations) must not divide by zero.
pub const MIN_SCALE_DEG: f64 = 0.5;

/// The lab's deposit observations the simulation must match \[deg\], kept per test: the
/// directions of one deposit are one test, not independent observations.
#[derive(Debug, Clone, PartialEq)]
pub struct LabTarget {
    /// The tests, each with its directions' alpha1 and alpha2 \[deg\].
    pub tests: Vec<DepositTest>,
}

impl LabTarget {
    /// The lab's tests that observed both angles; None when there is none.
    pub fn from_tests(tests: &[DepositTest]) -> Option<Self> {
        let tests: Vec<DepositTest> = tests
            .iter()
            .filter(|t| !t.alpha1_deg.is_empty() && !t.alpha2_deg.is_empty())
            .cloned()
            .collect();
        (!tests.is_empty()).then_some(Self { tests })
    }

    /// Every observation of alpha1 and of alpha2, pooled over the tests.
    pub fn pooled(&self) -> (Vec<f64>, Vec<f64>) {
        self.pooled_over(&(0..self.tests.len()).collect::<Vec<_>>())
    }

    /// The observations of the tests `picks` (repeats count again), pooled.
    fn pooled_over(&self, picks: &[usize]) -> (Vec<f64>, Vec<f64>) {
        let of = |f: fn(&DepositTest) -> &Vec<f64>| {
            picks
                .iter()
                .flat_map(|&k| f(&self.tests[k]).iter().copied())
                .collect()
        };
        (of(|t| &t.alpha1_deg), of(|t| &t.alpha2_deg))
    }

    /// Means of all observations of alpha1 and alpha2 \[deg\].
    pub fn means(&self) -> (f64, f64) {
        let (a1, a2) = self.pooled();
        (mean(&a1), mean(&a2))
    }

    /// Means of the observations of the tests `picks` \[deg\]: a resample of whole tests.
    pub fn means_over(&self, picks: &[usize]) -> (f64, f64) {
        let (a1, a2) = self.pooled_over(picks);
        (mean(&a1), mean(&a2))
    }

    /// Variances of the lab's mean alpha1 and alpha2 and their covariance [deg^2], from the
    /// spread of the tests' means (a deposit is one test): zero with one test, whose
    /// directions say nothing about how a second deposit would differ.
    pub fn mean_covariance(&self) -> (f64, f64, f64) {
        let n = self.tests.len();
        if n < 2 {
            return (0.0, 0.0, 0.0);
        }
        let per_test: Vec<(f64, f64)> = (0..n).map(|k| self.means_over(&[k])).collect();
        let (m1, m2) = self.means_over(&(0..n).collect::<Vec<_>>());
        let scale = 1.0 / ((n - 1) * n) as f64;
        let sum = |f: &dyn Fn(&(f64, f64)) -> f64| per_test.iter().map(f).sum::<f64>() * scale;
        (
            sum(&|t| (t.0 - m1).powi(2)),
            sum(&|t| (t.1 - m2).powi(2)),
            sum(&|t| (t.0 - m1) * (t.1 - m2)),
        )
    }

    /// Statistics of the observations of alpha1 and of alpha2.
    pub fn summaries(&self) -> (Summary, Summary) {
        let (a1, a2) = self.pooled();
        let of = |v: &[f64]| Summary::of(v).expect("a lab target has observations");
        (of(&a1), of(&a2))
    }

    /// Standardising spreads of alpha1 and alpha2: the sample standard deviations of all
    /// observations, floored at [`MIN_SCALE_DEG`] \[deg\].
    pub fn scales(&self) -> (f64, f64) {
        let (s1, s2) = self.summaries();
        (s1.std.max(MIN_SCALE_DEG), s2.std.max(MIN_SCALE_DEG))
    }

    /// Observations of alpha1 over all tests (one per direction).
    pub fn observations(&self) -> usize {
        self.tests.iter().map(|t| t.alpha1_deg.len()).sum()
    }
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

/// The discrepancy of simulated mean angles `(alpha1, alpha2)` from lab means `means`, with
/// standardising spreads `scales` (all \[deg\]); dimensionless.
pub fn discrepancy(
    objective: Objective,
    simulated: (f64, f64),
    means: (f64, f64),
    scales: (f64, f64),
) -> f64 {
    let e1 = ((simulated.0 - means.0) / scales.0).powi(2);
    let e2 = ((simulated.1 - means.1) / scales.1).powi(2);
    match objective {
        Objective::Alpha1 => e1,
        Objective::Alpha2 => e2,
        Objective::Combined => e1 + e2,
    }
}
