//! A calibration's fields: the range searched, the first design, the adaptive steps, the
//! target width and the run budget. Products of request fields are taken in `u64`, so that no
//! product of two `u32`s wraps before it meets the server's limit.

use super::sweep::friction_problem;
use super::{
    DEFAULT_BUDGET_ANGLES, DEFAULT_DESIGN_POINTS, DEFAULT_STEP_POINTS, DEFAULT_TARGET_INTERVAL_DEG,
    JobRequest, Plan,
};
use crate::calibration::round_friction;
use crate::material::Material;
use crate::service::config::Limits;
use crate::service::error::FieldError;

/// Most evenly spaced angles of a first design.
pub const MAX_DESIGN_POINTS: u32 = 50;
/// Most angles one adaptive step adds.
pub const MAX_STEP_POINTS: u32 = 10;

/// The default budget: [`DEFAULT_BUDGET_ANGLES`] angles of `replicates` seeds, yielding to the
/// server's limit.
pub fn default_budget(replicates: u32, limits: &Limits) -> u32 {
    let wanted = u64::from(DEFAULT_BUDGET_ANGLES) * u64::from(replicates.max(1));
    let cap = u64::try_from(limits.max_runs_per_job).unwrap_or(u64::MAX);
    u32::try_from(wanted.min(cap)).unwrap_or(u32::MAX)
}

/// The calibration's plan, every problem of its fields added to `errors`.
pub(super) fn calibration_plan(
    request: &JobRequest,
    material: &Material,
    replicates: u32,
    limits: &Limits,
    errors: &mut Vec<FieldError>,
) -> Plan {
    if request.friction_deg.is_some() {
        errors.push(FieldError::new(
            "friction_deg",
            "only for kind sweep or pendulum",
        ));
    }
    let range = request
        .friction_range_deg
        .unwrap_or(material.definition.test.friction_range_deg)
        .map(round_friction);
    let source = if request.friction_range_deg.is_some() {
        "friction_range_deg"
    } else {
        "material_id"
    };
    for (i, &phi) in range.iter().enumerate() {
        if let Some(p) = friction_problem(phi) {
            errors.push(FieldError::new(format!("{source}[{i}]"), p));
        }
    }
    if range[0] >= range[1] {
        errors.push(FieldError::new(
            source,
            "the range must run from a lower to a higher angle",
        ));
    }
    if material.definition.deposit.is_empty() {
        errors.push(FieldError::new(
            "material_id",
            "the material has no deposit measurements (`deposit`): nothing to calibrate against",
        ));
    }
    let design = request.design_points.unwrap_or(DEFAULT_DESIGN_POINTS);
    if !(2..=MAX_DESIGN_POINTS).contains(&design) {
        errors.push(FieldError::new(
            "design_points",
            format!("must lie in 2..={MAX_DESIGN_POINTS} (a fit needs two angles)"),
        ));
    }
    let step = request.step_points.unwrap_or(DEFAULT_STEP_POINTS);
    if step > MAX_STEP_POINTS {
        errors.push(FieldError::new(
            "step_points",
            format!("must lie in 0..={MAX_STEP_POINTS}"),
        ));
    }
    let target = request
        .target_interval_deg
        .unwrap_or(DEFAULT_TARGET_INTERVAL_DEG);
    if !(target > 0.0 && target.is_finite()) {
        errors.push(FieldError::new(
            "target_interval_deg",
            "must be a positive width [deg]",
        ));
    }
    // The default budget yields to the server's limit; one asked for is checked against it.
    let budget = request
        .max_runs
        .unwrap_or_else(|| default_budget(replicates, limits));
    let first = u64::from(design) * u64::from(replicates);
    if u64::from(budget) < first {
        let field = if request.max_runs.is_some() {
            "max_runs"
        } else {
            "replicates"
        };
        errors.push(FieldError::new(
            field,
            format!(
                "the run budget ({budget}) must hold at least the first design: design_points x \
                 replicates = {first}"
            ),
        ));
    }
    Plan::Calibration {
        objective: request.objective.unwrap_or_default(),
        friction_range_deg: range,
        design_points: design,
        step_points: step,
        target_interval_deg: target,
        max_runs: Some(budget),
    }
}
