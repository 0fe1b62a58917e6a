//! Whether the runs identify a friction angle: an estimate is a number only where the fitted
//! response reaches the lab's angle, matches it, and changes enough with friction there to pin
//! it. alpha1 levels off with phi_mu (BENCHMARKS.md 8.3), so a lab angle above the plateau has
//! a closest point but no answer.

use serde::Serialize;

use super::analysis::Fits;
use super::fit::ResponseFit;
use super::interval::pooled_test_variance;
use super::objective::{LabTarget, Objective};

/// The fitted angle at an estimate may differ from the lab's mean by at most this many of the
/// lab's standard deviations (over all its observations) [-]: further is a compromise the lab
/// would see, not a match.
pub const MAX_MISFIT_SD: f64 = 1.0;

/// A response is resolved at the estimate when its fitted slope is at least this many of its
/// standard errors from zero [-]; under it the data cannot tell the slope from flat.
pub const MIN_SLOPE_SE: f64 = 2.0;

/// The lab's mean is out of the response's reach when it lies beyond the fitted extreme nearest
/// it by more than this many standard errors of that gap (the extreme's and the lab mean's)
/// [-]; within them neither the runs nor the lab can tell it from reached. One rule for the
/// flag ([`AngleCheck::target_reached`]) and for the design's `unreachable` stop.
pub const REACH_SE: f64 = 2.0;

/// Friction angles scanned for the extremes the fitted response reaches over the range.
const REACH_SCAN: usize = 400;

/// One angle's checks at an estimate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AngleCheck {
    /// The lab's mean angle \[deg\].
    pub lab_mean_deg: f64,
    /// The fitted angle at the estimate \[deg\].
    pub fitted_deg: f64,
    /// Lowest and highest fitted angle over the friction range \[deg\].
    pub reachable_deg: [f64; 2],
    /// How far the lab's mean lies outside `reachable_deg` \[deg\] (0 inside).
    pub reach_gap_deg: f64,
    /// The lab's mean lies inside `reachable_deg`, or outside it by at most [`REACH_SE`]
    /// standard errors of the gap (`reach_gap_se_deg`); without that SE, inside only.
    pub target_reached: bool,
    /// Standard error of the gap between the fitted extreme nearest the lab's mean and that
    /// mean \[deg\]: the extreme's variance plus the lab mean's, a test's scatter pooled from
    /// the runs and the lab as the interval's is (None without residual degrees of freedom).
    /// With the lab's own noise left out, a 2-test lab's alpha2 above M2's plateau stopped
    /// 13-19% of synthetic calibrations at 30 deg as unreachable (BENCHMARKS.md 9.3).
    pub reach_gap_se_deg: Option<f64>,
    /// |fitted - lab mean| over the lab's standard deviation [-].
    pub misfit_sd: f64,
    /// The fitted slope at the estimate and its standard error [deg/deg] (None without
    /// residual degrees of freedom).
    pub slope_deg_per_deg: f64,
    /// Standard error of the fitted slope [deg/deg].
    pub slope_se_deg_per_deg: Option<f64>,
    /// |slope| < [`MIN_SLOPE_SE`] SE (or no SE): the response does not pin the angle.
    pub flat_response: bool,
}

/// Whether an estimate is identified, and why not.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Identification {
    /// Not at a bound, target reached, misfit within [`MAX_MISFIT_SD`], response resolved.
    pub identified: bool,
    /// Every angle the objective uses reaches the lab's mean.
    pub target_reached: bool,
    /// The largest misfit of the angles the objective uses [lab sd].
    pub misfit_sd: f64,
    /// No angle the objective uses is resolved at the estimate.
    pub flat_response: bool,
    /// alpha1's checks.
    pub alpha1: AngleCheck,
    /// alpha2's checks.
    pub alpha2: AngleCheck,
    /// In words, one sentence per failed check.
    pub reasons: Vec<String>,
}

/// One angle of the lab: its mean and standardising scale \[deg\], the variance of its mean from
/// its tests' spread [deg^2], and its tests.
struct LabAngle {
    mean: f64,
    scale: f64,
    mean_variance: f64,
    tests: f64,
}

/// Reach on the whole-range fit `global`, the rest on the `local` fit the estimate comes from.
fn check(
    global: &ResponseFit,
    local: &ResponseFit,
    phi: f64,
    lab: LabAngle,
    range: [f64; 2],
) -> AngleCheck {
    let lab_mean = lab.mean;
    let (lo, hi) = scan(range)
        .map(|phi| global.eval(phi))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    let fitted = local.eval(phi);
    let slope = local.slope(phi);
    let slope_se = local.slope_se(phi);
    let nearest = where_extreme(global, range, lab_mean > 0.5 * (lo + hi));
    let gap_se = global.residual_variance().map(|fit| {
        let test = pooled_test_variance(fit, global.dof as f64, lab.mean_variance, lab.tests);
        (fit * global.leverage(nearest) + test / lab.tests).sqrt()
    });
    let gap = (lab_mean - hi).max(lo - lab_mean).max(0.0);
    AngleCheck {
        lab_mean_deg: lab_mean,
        fitted_deg: fitted,
        reachable_deg: [lo, hi],
        reach_gap_deg: gap,
        target_reached: gap == 0.0 || gap_se.is_some_and(|se| gap <= REACH_SE * se),
        reach_gap_se_deg: gap_se,
        misfit_sd: (fitted - lab_mean).abs() / lab.scale,
        slope_deg_per_deg: slope,
        slope_se_deg_per_deg: slope_se,
        flat_response: slope_se.is_none_or(|se| slope.abs() < MIN_SLOPE_SE * se),
    }
}

fn scan(range: [f64; 2]) -> impl Iterator<Item = f64> {
    (0..=REACH_SCAN).map(move |i| range[0] + (range[1] - range[0]) * i as f64 / REACH_SCAN as f64)
}

/// The friction angle \[deg\] where the fit is highest (or lowest), for the messages.
fn where_extreme(fit: &ResponseFit, range: [f64; 2], want_high: bool) -> f64 {
    let pick = |a: &f64, b: &f64| fit.eval(*a).total_cmp(&fit.eval(*b));
    if want_high {
        scan(range).max_by(pick)
    } else {
        scan(range).min_by(pick)
    }
    .unwrap_or(range[0])
}

/// Checks the estimate `phi` \[deg\] of `objective`, read from the `local` fit; what the
/// response reaches over the range comes from the whole-range fit `global`. `single` holds the
/// alpha1-alone and alpha2-alone estimates, to say when the two angles disagree.
pub(crate) fn identify(
    objective: Objective,
    phi: f64,
    at_bound: bool,
    (global, local): (&Fits, &Fits),
    lab: &LabTarget,
    range: [f64; 2],
    single: (f64, f64),
) -> Identification {
    let means = lab.means();
    let scales = lab.scales();
    let (v1, v2, _) = lab.mean_covariance();
    let tests = lab.tests.len() as f64;
    let angle = |fits: (&ResponseFit, &ResponseFit), mean, scale, mean_variance| {
        let lab = LabAngle {
            mean,
            scale,
            mean_variance,
            tests,
        };
        check(fits.0, fits.1, phi, lab, range)
    };
    let alpha1 = angle((&global.alpha1, &local.alpha1), means.0, scales.0, v1);
    let alpha2 = angle((&global.alpha2, &local.alpha2), means.1, scales.1, v2);
    // Each angle the objective uses, with the whole-range fit its reach is read from.
    let used: Vec<(&str, &AngleCheck, &ResponseFit)> = match objective {
        Objective::Alpha1 => vec![("alpha1", &alpha1, &global.alpha1)],
        Objective::Alpha2 => vec![("alpha2", &alpha2, &global.alpha2)],
        Objective::Combined => vec![
            ("alpha1", &alpha1, &global.alpha1),
            ("alpha2", &alpha2, &global.alpha2),
        ],
    };
    let mut reasons = Vec::new();
    if at_bound {
        reasons.push(format!(
            "the estimate lies on an end of the searched range ({phi:.1} deg of {:.1}-{:.1}): \
             the answer may lie beyond it",
            range[0], range[1]
        ));
    }
    for (name, c, fit) in &used {
        if !c.target_reached {
            let above = c.lab_mean_deg > c.reachable_deg[1];
            let (bound, word) = if above {
                (c.reachable_deg[1], "above every fitted")
            } else {
                (c.reachable_deg[0], "below every fitted")
            };
            let by = match c.reach_gap_se_deg {
                Some(se) => format!(", by {:.1} standard errors of it", c.reach_gap_deg / se),
                None => String::new(),
            };
            reasons.push(format!(
                "the lab's {name} of {:.1} deg lies {word} {name} over {:.1}-{:.1} deg \
                 ({} {:.1} deg, at {:.1} deg{by}): no friction angle in the range reproduces it",
                c.lab_mean_deg,
                range[0],
                range[1],
                if above { "at most" } else { "at least" },
                bound,
                where_extreme(fit, range, above),
            ));
        }
    }
    let target_reached = used.iter().all(|(_, c, _)| c.target_reached);
    let misfit_sd = used.iter().map(|(_, c, _)| c.misfit_sd).fold(0.0, f64::max);
    if target_reached && misfit_sd > MAX_MISFIT_SD {
        let text: Vec<String> = used
            .iter()
            .map(|(name, c, _)| {
                format!(
                    "{name} {:.1} deg against the lab's {:.1} ({:.1} lab sd)",
                    c.fitted_deg, c.lab_mean_deg, c.misfit_sd
                )
            })
            .collect();
        let disagree = if objective == Objective::Combined {
            format!(
                "; alpha1 alone calls for {:.1} deg and alpha2 alone for {:.1} deg",
                single.0, single.1
            )
        } else {
            String::new()
        };
        reasons.push(format!(
            "at the estimate the fit misses the lab by more than {MAX_MISFIT_SD} lab standard \
             deviation: {}{disagree}",
            text.join(", ")
        ));
    }
    let flat_response = used.iter().all(|(_, c, _)| c.flat_response);
    if flat_response {
        let text: Vec<String> = used
            .iter()
            .map(|(name, c, _)| match c.slope_se_deg_per_deg {
                Some(se) => format!(
                    "{name} changes by {:.3} deg per deg (standard error {se:.3})",
                    c.slope_deg_per_deg
                ),
                None => format!("{name}'s slope has no standard error (no residual runs)"),
            })
            .collect();
        reasons.push(format!(
            "the response is flat at the estimate: {}; under {MIN_SLOPE_SE} standard errors the \
             data cannot pin the friction angle",
            text.join(", ")
        ));
    }
    Identification {
        identified: reasons.is_empty(),
        target_reached,
        misfit_sd,
        flat_response,
        alpha1,
        alpha2,
        reasons,
    }
}
