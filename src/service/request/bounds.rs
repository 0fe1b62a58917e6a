//! The work a valid request implies, bounded by the server's limits before anything is
//! allocated: the simulations a job may run, and the spheres of one simulation, both computed
//! in widened arithmetic from the request's fields.

use axum::http::StatusCode;

use super::{JobKind, JobSpec, Plan};
use crate::deposit::Fidelity;
use crate::material::Material;
use crate::service::config::Limits;
use crate::service::error::ApiError;

/// Below this many expected grains the sphere count is that of seed 1's population itself
/// (a fill that holds none is seen); above it the expectation, computed without one.
const COUNTED_GRAINS: f64 = 100.0;

/// Spheres of one simulation of `material` at `fidelity`, about: the expected count of a
/// population at the simulated fill mass, computed without making one (a huge fill or tiny
/// sieves cost nothing to refuse); below `COUNTED_GRAINS` expected grains, the population of
/// seed 1 itself, each grain counted with its template's spheres (so that a fill holding none
/// is seen). Saturating: an absurd fill reads as `u64::MAX`.
pub fn estimated_spheres(material: &Material, fidelity: &Fidelity) -> u64 {
    let fill = material.definition.test.fill_mass_kg * fidelity.fill_mass_fraction;
    let (grains, spheres) = material.expected_counts(fill, fidelity.spheres_per_clump);
    if grains >= COUNTED_GRAINS || grains.is_nan() {
        // `as` saturates, and reads NaN as 0: refused as a fill that holds nothing.
        return spheres.round() as u64;
    }
    material
        .population(fill, 1)
        .grains
        .iter()
        .map(|g| material.grain_spheres(g.template, fidelity.spheres_per_clump) as u64)
        .sum()
}

/// Checks the work of a valid spec against the limits: its runs, then its spheres a run (a
/// pendulum's: its impacts in all).
pub(super) fn within_limits(
    spec: &JobSpec,
    material: &Material,
    limits: &Limits,
) -> Result<(), ApiError> {
    if let Plan::Pendulum(work) = &spec.plan {
        let impacts = work.total_impacts();
        if impacts > limits.max_pendulum_impacts as u64 {
            return Err(ApiError::limit(
                StatusCode::UNPROCESSABLE_ENTITY,
                "impacts",
                format!(
                    "the job asks for {impacts} impacts (impacts x (1 + the {} contact e of \
                     calibrate_e)), more than the limit max_pendulum_impacts = {}: fewer \
                     impacts or contact e",
                    work.calibrate_e.len(),
                    limits.max_pendulum_impacts
                ),
                "max_pendulum_impacts",
                limits.max_pendulum_impacts,
                Some(impacts),
            ));
        }
        return Ok(());
    }
    let runs = spec.planned_runs();
    if runs > limits.max_runs_per_job as u64 {
        return Err(ApiError::limit(
            StatusCode::UNPROCESSABLE_ENTITY,
            if spec.kind() == JobKind::Calibration {
                "max_runs"
            } else {
                "replicates"
            },
            format!(
                "the job asks for up to {runs} simulations, more than the limit max_runs_per_job \
                 = {}: fewer angles, replicates or a smaller max_runs",
                limits.max_runs_per_job
            ),
            "max_runs_per_job",
            limits.max_runs_per_job,
            Some(runs),
        ));
    }
    let spheres = estimated_spheres(material, &spec.fidelity);
    if spheres == 0 {
        let fill = material.definition.test.fill_mass_kg * spec.fidelity.fill_mass_fraction;
        return Err(ApiError::invalid(
            "fidelity.fill_mass_fraction",
            format!(
                "the simulated fill ({fill:.3e} kg) holds no grain of the grading: a larger \
                 fill_mass_fraction"
            ),
        ));
    }
    if spheres > limits.max_spheres_per_run as u64 {
        return Err(ApiError::limit(
            StatusCode::UNPROCESSABLE_ENTITY,
            "fidelity.fill_mass_fraction",
            format!(
                "one simulation would hold about {spheres} spheres, more than the limit \
                 max_spheres_per_run = {}: a smaller fill_mass_fraction",
                limits.max_spheres_per_run
            ),
            "max_spheres_per_run",
            limits.max_spheres_per_run,
            Some(spheres),
        ));
    }
    Ok(())
}
