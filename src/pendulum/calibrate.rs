//! The contact law's e whose simulated pendulum reproduces the lab's mean e: the accepted
//! impacts' e read at several contact e, a least-squares line (or quadratic) through them, its
//! crossing of the lab's mean found by argmin, and the interval of contact e at which the fit
//! is consistent with the lab's mean by a t test (the friction's inversion, BENCHMARKS.md 9).

use serde::Serialize;
use statrs::distribution::{ContinuousCDF, StudentsT};

use super::{PendulumSetup, impacts_between};
use crate::calibration::{ResponseFit, minimise};
use crate::dem::{ClumpTemplate, EngineError, Material as Solid};
use crate::material::Summary;

/// The accepted impacts at one contact e.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RestitutionPoint {
    /// The contact law's e simulated [-].
    pub contact_e: f64,
    /// Impacts simulated at it.
    pub impacts: usize,
    /// e read off the accepted impacts (from the energy balance, Eq. 4, as the lab's summary
    /// reads its records); None when none was accepted.
    pub accepted: Option<Summary>,
}

/// What the calibration of the contact e found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RestitutionCalibration {
    /// The lab's accepted records: their mean e and its standard error, and their number.
    pub lab_mean: f64,
    /// Standard error of the lab's mean e [-].
    pub lab_mean_se: f64,
    /// The lab's accepted records.
    pub lab_records: usize,
    /// The accepted impacts at each contact e tried.
    pub points: Vec<RestitutionPoint>,
    /// The fitted pendulum e over the contact e searched: its lowest and highest [-].
    pub reachable: [f64; 2],
    /// The contact e whose fitted pendulum e is nearest the lab's mean, and the contact e
    /// consistent with it at 95% (None when none is).
    pub contact_e: f64,
    /// The contact e consistent with the lab's mean at 95% [-]; None when none is.
    pub interval: Option<[f64; 2]>,
    /// The lab's mean lies within the fitted pendulum's reach (within 2 standard errors).
    pub identified: bool,
    /// Why the contact e is not identified, in words (empty when it is).
    pub reasons: Vec<String>,
}

/// Contact e tried at most.
pub const MAX_CONTACT_E: usize = 20;

/// What is wrong with the contact e a calibration is asked for, against a lab of
/// `lab_records` accepted records; each caller words it for its own flag or field.
#[derive(Debug, Clone, PartialEq)]
pub enum ContactEProblem {
    /// Not 2 to [`MAX_CONTACT_E`] values: how many were given.
    Count(usize),
    /// The value at `index` is outside (0, 1].
    OutOfRange {
        /// Its place in the list.
        index: usize,
        /// The value \[-\].
        e: f64,
    },
    /// The value at `index` (in range) does not exceed the one before it.
    NotAscending {
        /// Its place in the list.
        index: usize,
    },
    /// The lab has fewer than 2 accepted records to calibrate against: how many.
    TooFewRecords(usize),
}

/// Every problem of a calibration's contact e, in this order: the count, each value out of
/// (0, 1], each value not ascending, the lab's records.
pub fn contact_e_problems(contact_e: &[f64], lab_records: usize) -> Vec<ContactEProblem> {
    let in_range = |e: f64| e > 0.0 && e <= 1.0;
    let mut problems = Vec::new();
    if !(2..=MAX_CONTACT_E).contains(&contact_e.len()) {
        problems.push(ContactEProblem::Count(contact_e.len()));
    }
    problems.extend(
        contact_e
            .iter()
            .enumerate()
            .filter(|&(_, &e)| !in_range(e))
            .map(|(index, &e)| ContactEProblem::OutOfRange { index, e }),
    );
    problems.extend(
        (1..contact_e.len())
            .filter(|&i| {
                in_range(contact_e[i])
                    && contact_e[i].partial_cmp(&contact_e[i - 1])
                        != Some(std::cmp::Ordering::Greater)
            })
            .map(|index| ContactEProblem::NotAscending { index }),
    );
    if lab_records < 2 {
        problems.push(ContactEProblem::TooFewRecords(lab_records));
    }
    problems
}

/// Grid of the interval's inversion over the searched contact e.
const INVERSION_GRID: usize = 1000;

/// Calibrates the contact e against a lab whose accepted records have the summary `lab`:
/// `impacts` impacts of `grains` at each of `contact_e` (ascending, in (0, 1]), each contact e
/// with seeds of its own from `seed` (independent draws, as the fit's standard errors assume).
pub fn calibrate_restitution(
    solid: Solid,
    setup: &PendulumSetup,
    grains: &[(&ClumpTemplate, f64)],
    (contact_e, impacts, seed): (&[f64], usize, u64),
    lab: &Summary,
) -> Result<RestitutionCalibration, EngineError> {
    if contact_e.len() < 2
        || contact_e.len() > MAX_CONTACT_E
        || !contact_e.windows(2).all(|w| w[0] < w[1])
    {
        return Err(EngineError::InvalidInput(format!(
            "pendulum contact e: 2 to {MAX_CONTACT_E} ascending values needed"
        )));
    }
    if lab.n < 2 {
        return Err(EngineError::InvalidInput(
            "pendulum calibration: the lab needs 2 accepted records or more".to_string(),
        ));
    }
    let mut points = Vec::new();
    let mut data = Vec::new();
    for (k, &e) in contact_e.iter().enumerate() {
        let at = PendulumSetup {
            restitution: e,
            ..*setup
        };
        let seed = seed.wrapping_add(1_000_003u64.wrapping_mul(k as u64));
        let read: Vec<f64> = impacts_between(solid, &at, grains, impacts, seed)?
            .into_iter()
            .filter(|(_, _, i)| i.accepted)
            .filter_map(|(_, _, i)| i.result.e_energy)
            .collect();
        data.extend(read.iter().map(|&r| (e, r)));
        points.push(RestitutionPoint {
            contact_e: e,
            impacts,
            accepted: Summary::of(&read),
        });
    }
    let degree = if contact_e.len() >= 3 { 2 } else { 1 };
    let fit = ResponseFit::fit(&data, degree).ok_or_else(|| {
        EngineError::InvalidInput(
            "pendulum calibration: too few accepted impacts to fit".to_string(),
        )
    })?;
    let (lo, hi) = (contact_e[0], contact_e[contact_e.len() - 1]);
    let lab_mean_se = lab.std / (lab.n as f64).sqrt();
    let best = minimise(|e| (fit.eval(e) - lab.mean).powi(2), lo, hi)
        .map_err(|e| EngineError::InvalidInput(format!("pendulum calibration: {e}")))?;
    let scan = (0..=INVERSION_GRID).map(|k| lo + (hi - lo) * k as f64 / INVERSION_GRID as f64);
    let fitted: Vec<f64> = scan.clone().map(|e| fit.eval(e)).collect();
    let reachable = [
        fitted.iter().copied().fold(f64::INFINITY, f64::min),
        fitted.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    ];
    let dof = (fit.dof + lab.n - 1) as f64;
    let t = StudentsT::new(0.0, 1.0, dof.max(1.0))
        .map(|d| d.inverse_cdf(0.975))
        .unwrap_or(f64::INFINITY);
    let consistent: Vec<f64> = scan
        .filter(|&e| {
            let se = fit.value_se(e).unwrap_or(f64::INFINITY);
            (fit.eval(e) - lab.mean).abs() <= t * (se * se + lab_mean_se * lab_mean_se).sqrt()
        })
        .collect();
    let interval = consistent
        .first()
        .zip(consistent.last())
        .map(|(&a, &b)| [a, b]);
    let gap = (lab.mean - reachable[1])
        .max(reachable[0] - lab.mean)
        .max(0.0);
    let gap_se = (fit.value_se(best).unwrap_or(0.0).powi(2) + lab_mean_se.powi(2)).sqrt();
    let mut reasons = Vec::new();
    if gap > 2.0 * gap_se {
        reasons.push(format!(
            "the lab's mean e of {:.3} lies outside what the simulated pendulum reads over contact \
             e {lo}-{hi} ({:.3}-{:.3}): no contact e in the range reproduces it",
            lab.mean, reachable[0], reachable[1]
        ));
    }
    Ok(RestitutionCalibration {
        lab_mean: lab.mean,
        lab_mean_se,
        lab_records: lab.n,
        points,
        reachable,
        contact_e: best,
        interval,
        identified: reasons.is_empty(),
        reasons,
    })
}
