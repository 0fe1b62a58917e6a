//! Analytic tier for alpha1's window rule: a flank whose steepest straight stretch spans
//! exactly three quarters of the window (the shortest window the rule accepts: 12 bins of the
//! default 16) reads that stretch's angle, 45 deg, whatever the last bits of the grain
//! diameter the window is expressed in. Before the fix, d50 = 12.4e-3 and 12.4 * 1e-3 (one
//! ulp apart) read a full-size M2 direction 2.3 deg apart.

use nalgebra::Vector3;
use repose::deposit::{MeasureConfig, measure};

#[test]
fn a_window_of_three_quarters_counts_whatever_the_rounding() {
    let d50 = 12.4e-3;
    let bin = 0.25 * d50;
    // One tiny sphere per bin along +y (direction 0's lateral axis), its top at the profile's
    // height: `gentle` bins falling slowly from the peak, then 12 bins falling at 45 deg. Where
    // the 12 bins start decides how the bin centres round, so every start up to 12 is tried.
    let r = 0.1 * bin;
    for gentle in 1..=12 {
        let height = |k: usize| {
            0.1 - 0.1 * bin * k.min(gentle) as f64 - bin * k.saturating_sub(gentle) as f64
        };
        let spheres: Vec<(Vector3<f64>, f64)> = (0..=gentle + 12)
            .map(|k| {
                let y = (k as f64 + 0.5) * bin;
                (Vector3::new(0.0, y, height(k) - r), r)
            })
            .collect();
        for d in [d50, 12.4 * 1e-3, d50 * (1.0 - 1e-15), d50 * (1.0 + 1e-15)] {
            let config = MeasureConfig::new(d);
            let (_, angles) = &measure(&spheres, (0.0, 0.0), 0.0, &config)[0];
            let a = angles.expect("a flank along direction 0");
            assert!(
                (a.alpha1_deg - 45.0).abs() < 1e-6,
                "{gentle} gentle bins, d50 {d:e}: alpha1 {} over {:?}",
                a.alpha1_deg,
                a.alpha1_line.s_m
            );
        }
    }
}
