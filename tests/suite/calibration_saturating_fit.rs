//! The local fit that levels off, c0 + c1 (1 - exp(-kappa u)) / kappa
//! (`ResponseFit::fit_saturating`). Analytic tier: noiseless points of such a curve give back
//! its values and slopes, and of a straight line kappa 0. Cross-check: the linearised standard
//! error of the fitted angle (Seber & Wild, Nonlinear Regression, ch. 5) against the spread of
//! the fitted angle over many noisy draws of the same design, and each angle's leverage and the
//! two fits' cross leverage against their spread and covariance over such draws.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use repose::calibration::{LevellingCurve, ResponseFit, Saturating, Shape};

/// M2's full-size alpha2 (BENCHMARKS.md 9.2): a rise of 7.28 deg over a 4 deg scale from 10 deg.
const ALPHA2: Saturating = Saturating {
    base_deg: 20.77,
    rise_deg: 7.28,
    start_deg: 10.0,
    scale_deg: 4.0,
};

fn design(replicates: usize) -> Vec<f64> {
    [10.0, 12.8, 17.2, 18.75, 27.5]
        .iter()
        .flat_map(|&x| std::iter::repeat_n(x, replicates))
        .collect()
}

#[test]
fn noiseless_points_of_a_levelling_curve_are_fitted_exactly() {
    let points: Vec<(f64, f64)> = design(2).iter().map(|&x| (x, ALPHA2.eval(x))).collect();
    let fit = ResponseFit::fit_saturating(&points).expect("five angles");
    for x in [10.0, 14.0, 20.0, 27.5] {
        assert!((fit.eval(x) - ALPHA2.eval(x)).abs() < 1e-6, "{x}");
        let slope =
            ALPHA2.rise_deg / ALPHA2.scale_deg * (-(x - ALPHA2.start_deg) / ALPHA2.scale_deg).exp();
        assert!((fit.slope(x) - slope).abs() < 1e-5, "{x}: {}", fit.slope(x));
    }
    // kappa is the width over the scale: 17.5 / 4.
    let Shape::Saturating(LevellingCurve { kappa, .. }) = fit.shape() else {
        panic!("a saturating fit")
    };
    assert!((kappa - 17.5 / 4.0).abs() < 1e-4, "{kappa}");
    assert!(fit.residual_ss < 1e-10 && fit.dof == 10 - 3);
    // A straight line is the curve at kappa 0; fewer than 4 angles are refused.
    let line: Vec<(f64, f64)> = design(2).iter().map(|&x| (x, 3.0 + 0.4 * x)).collect();
    let fit = ResponseFit::fit_saturating(&line).expect("five angles");
    assert!((fit.slope(40.0) - 0.4).abs() < 1e-6 && (fit.eval(40.0) - 19.0).abs() < 1e-6);
    assert!(
        ResponseFit::fit_saturating(&line[..6]).is_none(),
        "three angles"
    );
}

/// At the knee (15 deg) and past it (25 deg), with M2's alpha2 scatter of a test (1.0 deg) and
/// 3 replicates: the mean of the linearised SEs within 10% of the fitted angles' sd over 2000
/// draws (the SE of an sd from 2000 draws is 1.6%), and the fitted angle unbiased within 3 of
/// its standard errors.
#[test]
fn the_linearised_standard_error_matches_the_spread_over_draws() {
    let xs = design(3);
    let mut rng = ChaCha8Rng::seed_from_u64(35);
    for x0 in [15.0, 25.0] {
        let draws = 2000;
        let (mut values, mut ses) = (Vec::new(), Vec::new());
        for _ in 0..draws {
            let points: Vec<(f64, f64)> = xs
                .iter()
                .map(|&x| {
                    let z: f64 = StandardNormal.sample(&mut rng);
                    (x, ALPHA2.eval(x) + z)
                })
                .collect();
            let fit = ResponseFit::fit_saturating(&points).expect("five angles");
            values.push(fit.eval(x0));
            ses.push(fit.value_se(x0).expect("residual degrees of freedom"));
        }
        let n = draws as f64;
        let mean = values.iter().sum::<f64>() / n;
        let sd = (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        let se = ses.iter().sum::<f64>() / n;
        assert!(
            (se / sd - 1.0).abs() < 0.10,
            "at {x0}: SE {se} against sd {sd}"
        );
        assert!(
            (mean - ALPHA2.eval(x0)).abs() < 3.0 * sd / n.sqrt(),
            "at {x0}: {mean} against {}",
            ALPHA2.eval(x0)
        );
    }
}

/// M2's full-size alpha1 (BENCHMARKS.md 9.2): nearly a line over the range.
const ALPHA1: Saturating = Saturating {
    base_deg: 26.85,
    rise_deg: 39.36,
    start_deg: 10.0,
    scale_deg: 99.75,
};

/// Cross-check: alpha1 and alpha2 fitted to the same runs bend differently, so each has a
/// leverage of its own, and their fitted angles covary by the runs' residual covariance times
/// `cross_leverage` (the dot product of the two fits' weights of the runs). Over 2000 draws
/// with M2's curves, a test's sd of 1 deg in each and a correlation of 0.5: each fitted
/// angle's variance within 10% of its own leverage, and the covariance within 3 of its standard
/// errors of 0.5 times the cross leverage, at the knee (12 deg) and past it (25 deg). One
/// angle's leverage does not stand for the other's: at 12 deg they differ by more than 20%. Two
/// polynomial fits of one degree on one design have one leverage, and the cross leverage is it.
#[test]
fn each_angle_has_its_own_leverage_and_the_two_covary_by_the_cross_leverage() {
    let xs = design(3);
    let rho: f64 = 0.5;
    let exact =
        |curve: Saturating| -> Vec<(f64, f64)> { xs.iter().map(|&x| (x, curve.eval(x))).collect() };
    let fit1 = ResponseFit::fit_saturating(&exact(ALPHA1)).expect("five angles");
    let fit2 = ResponseFit::fit_saturating(&exact(ALPHA2)).expect("five angles");
    let (h1, h2) = (fit1.leverage(12.0), fit2.leverage(12.0));
    assert!((h2 / h1 - 1.0).abs() > 0.2, "leverages {h1} and {h2}");
    let mut rng = ChaCha8Rng::seed_from_u64(36);
    for x0 in [12.0, 25.0] {
        let draws = 2000;
        let mut samples = Vec::new();
        for _ in 0..draws {
            let (mut p1, mut p2) = (Vec::new(), Vec::new());
            for &x in &xs {
                let z1: f64 = StandardNormal.sample(&mut rng);
                let z2: f64 = StandardNormal.sample(&mut rng);
                p1.push((x, ALPHA1.eval(x) + z1));
                p2.push((x, ALPHA2.eval(x) + rho * z1 + (1.0 - rho * rho).sqrt() * z2));
            }
            let f1 = ResponseFit::fit_saturating(&p1).expect("five angles");
            let f2 = ResponseFit::fit_saturating(&p2).expect("five angles");
            let cross = f1.cross_leverage(&f2, &f1.cross_gram(&f2), x0);
            samples.push([
                f1.eval(x0),
                f2.eval(x0),
                f1.leverage(x0),
                f2.leverage(x0),
                cross,
            ]);
        }
        let n = draws as f64;
        let mean = |k: usize| samples.iter().map(|s: &[f64; 5]| s[k]).sum::<f64>() / n;
        let (m1, m2) = (mean(0), mean(1));
        let moment = |f: &dyn Fn(&[f64; 5]) -> f64| samples.iter().map(f).sum::<f64>() / (n - 1.0);
        let v1 = moment(&|s| (s[0] - m1).powi(2));
        let v2 = moment(&|s| (s[1] - m2).powi(2));
        let c12 = moment(&|s| (s[0] - m1) * (s[1] - m2));
        let (h1, h2, h12) = (mean(2), mean(3), mean(4));
        assert!(
            (v1 / h1 - 1.0).abs() < 0.10,
            "at {x0}: alpha1 {v1} against {h1}"
        );
        assert!(
            (v2 / h2 - 1.0).abs() < 0.10,
            "at {x0}: alpha2 {v2} against {h2}"
        );
        let se = ((v1 * v2 + c12 * c12) / n).sqrt();
        assert!(
            (c12 - rho * h12).abs() < 3.0 * se,
            "at {x0}: covariance {c12} against {} (SE {se})",
            rho * h12
        );
    }
    let line = |a: f64, b: f64| -> Vec<(f64, f64)> { xs.iter().map(|&x| (x, a + b * x)).collect() };
    let (q1, q2) = (
        ResponseFit::fit(&line(1.0, 0.3), 2).expect("five angles"),
        ResponseFit::fit(&line(4.0, -0.1), 2).expect("five angles"),
    );
    let cross = q1.cross_leverage(&q2, &q1.cross_gram(&q2), 20.0);
    assert!((cross / q1.leverage(20.0) - 1.0).abs() < 1e-9, "{cross}");
}
