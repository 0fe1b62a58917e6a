//! Per-friction statistics of a sweep, as the paper's Figure 3 box plots show them.

use serde::Serialize;

use crate::material::Summary;

/// What one simulation measured, as the calibration reads it.
#[derive(Debug, Clone, PartialEq)]
pub struct RunAngles {
    /// Contact friction angle phi_mu \[deg\].
    pub friction_deg: f64,
    /// The seed of the run's fill.
    pub seed: u64,
    /// alpha1 and alpha2 per observation direction \[deg\] (None where no flank was found).
    pub alpha1_deg: Vec<Option<f64>>,
    /// alpha2 per direction \[deg\] (None where no flank was found).
    pub alpha2_deg: Vec<Option<f64>>,
    /// Mean angles \[deg\]; None when the run left no deposit.
    pub alpha1_mean_deg: Option<f64>,
    /// Mean alpha2 \[deg\]; None when the run left no deposit.
    pub alpha2_mean_deg: Option<f64>,
}

impl RunAngles {
    /// The run's mean angles, when it left a deposit.
    pub fn means(&self) -> Option<(f64, f64)> {
        self.alpha1_mean_deg.zip(self.alpha2_mean_deg)
    }
}

/// Statistics of all runs at one friction angle.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrictionSummary {
    /// \[deg\]
    pub friction_deg: f64,
    /// Runs at this angle, and how many of them left a deposit.
    pub runs: usize,
    /// Runs at this angle that left a deposit.
    pub deposit_runs: usize,
    /// Box-plot statistics over every direction of every run with a deposit \[deg\] (as the lab
    /// pools its observations: two deposits x eight directions).
    pub alpha1_deg: Option<Summary>,
    /// The same for alpha2 \[deg\].
    pub alpha2_deg: Option<Summary>,
}

/// Groups runs by friction angle (ascending). Runs without a deposit are counted but their
/// angles are left out: they measure a heap that is not there.
pub fn summarise_by_friction(runs: &[RunAngles]) -> Vec<FrictionSummary> {
    let mut frictions: Vec<f64> = runs.iter().map(|r| r.friction_deg).collect();
    frictions.sort_by(f64::total_cmp);
    frictions.dedup();
    frictions
        .into_iter()
        .map(|phi| {
            let at: Vec<&RunAngles> = runs.iter().filter(|r| r.friction_deg == phi).collect();
            let deposit: Vec<&RunAngles> =
                at.iter().copied().filter(|r| r.means().is_some()).collect();
            let pooled = |f: fn(&RunAngles) -> &Vec<Option<f64>>| -> Option<Summary> {
                let values: Vec<f64> = deposit
                    .iter()
                    .flat_map(|r| f(r).iter().flatten())
                    .copied()
                    .collect();
                Summary::of(&values)
            };
            FrictionSummary {
                friction_deg: phi,
                runs: at.len(),
                deposit_runs: deposit.len(),
                alpha1_deg: pooled(|r| &r.alpha1_deg),
                alpha2_deg: pooled(|r| &r.alpha2_deg),
            }
        })
        .collect()
}
