//! The analytic benchmark suite of the engine (Chung & Ooi 2011 style): each scenario runs a
//! small scene and compares what it measures with theory. `repose verify` prints these checks
//! and the regression tests in `tests/` assert them.

mod impact;
mod incline;
mod invariance;
mod mass;
mod oblique;
mod rotation;
mod settle;

pub use impact::{
    ImpactReport, ImpactSetup, ImpactTarget, hertz_duration_factor_by_quadrature, normal_impact,
};
pub use incline::{InclineReport, block_on_incline, block_on_incline_with};
pub use invariance::{falling_clumps, skin_independence, thread_independence};
pub use mass::{lens_checks, separated_spheres_checks};
pub use oblique::{ObliqueReport, oblique_impact, reduced_oblique_model};
pub use rotation::{FreeRotationReport, dzhanibekov_flip_times, free_rotation};
pub use settle::{REST_KINETIC_RATIO, SettleReport, settle_box};

use serde::Serialize;

use crate::dem::EngineError;

/// One verified quantity: measured against theory, with the tolerance it must meet.
#[derive(Debug, Clone, Serialize)]
pub struct Check {
    /// Which benchmark the check belongs to.
    pub benchmark: String,
    /// What is measured.
    pub quantity: String,
    /// The engine's value, in the quantity's unit.
    pub measured: f64,
    /// The theory's value, in the same unit.
    pub theory: f64,
    /// |measured - theory| / |theory| (absolute error when theory is 0).
    pub relative_error: f64,
    /// Largest relative error that passes [-].
    pub tolerance: f64,
    /// `relative_error` is within `tolerance`.
    pub pass: bool,
}

impl Check {
    /// A check of `measured` against `theory` within relative `tolerance`.
    pub fn new(
        benchmark: &str,
        quantity: impl Into<String>,
        measured: f64,
        theory: f64,
        tolerance: f64,
    ) -> Self {
        let relative_error = if theory == 0.0 {
            measured.abs()
        } else {
            ((measured - theory) / theory).abs()
        };
        Self {
            benchmark: benchmark.to_string(),
            quantity: quantity.into(),
            measured,
            theory,
            relative_error,
            tolerance,
            pass: relative_error <= tolerance,
        }
    }

    /// A check whose error is measured against `scale` instead of the theory value (for
    /// quantities that pass through zero): |measured - theory| / |scale| <= tolerance.
    pub fn scaled(
        benchmark: &str,
        quantity: impl Into<String>,
        measured: f64,
        theory: f64,
        scale: f64,
        tolerance: f64,
    ) -> Self {
        let relative_error = ((measured - theory) / scale).abs();
        Self {
            relative_error,
            pass: relative_error <= tolerance,
            ..Self::new(benchmark, quantity, measured, theory, tolerance)
        }
    }
}

/// Every benchmark at its default parameters, in the order of the engine issue's list.
pub fn run_all() -> Result<Vec<Check>, EngineError> {
    let mut checks = Vec::new();
    for target in [ImpactTarget::Sphere, ImpactTarget::Wall] {
        checks.extend(normal_impact(&ImpactSetup::elastic(target))?.checks());
    }
    for e in RESTITUTION_CASES {
        let setup = ImpactSetup {
            restitution: e,
            steps_per_contact: RESTITUTION_STEPS_PER_CONTACT,
            ..ImpactSetup::elastic(ImpactTarget::Sphere)
        };
        checks.extend(normal_impact(&setup)?.restitution_check());
    }
    for psi in OBLIQUE_CASES {
        checks.extend(oblique_impact(psi)?.checks());
    }
    checks.extend(block_on_incline(20.0)?.checks());
    checks.extend(block_on_incline(35.0)?.checks());
    checks.extend(free_rotation(100_000)?.checks());
    checks.extend(lens_checks());
    checks.extend(separated_spheres_checks());
    checks.extend(settle_box(SETTLE_SPHERES)?.checks());
    checks.push(thread_independence()?);
    checks.push(skin_independence()?);
    Ok(checks)
}

/// Restitution coefficients of the damping benchmark.
pub const RESTITUTION_CASES: [f64; 7] = [0.05, 0.1, 0.3, 0.5, 0.7, 0.9, 0.99];

/// Spheres of the settling benchmark.
pub const SETTLE_SPHERES: usize = 2000;

/// Time steps per Hertz contact time of the damping benchmark: realised e converges to the
/// requested value at first order in dt for strong damping (-0.6% at 400 steps for e = 0.05).
pub const RESTITUTION_STEPS_PER_CONTACT: f64 = 1000.0;

/// Normalised incidences psi1 of the oblique-impact benchmark (see [`oblique_impact`]).
pub const OBLIQUE_CASES: [f64; 6] = [0.5, 1.0, 2.0, 4.0, 7.0, 10.0];
