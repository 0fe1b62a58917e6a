//! A sweep's fields: the friction angles, each in (0, 90) deg and listed once.

use super::{FrictionDeg, JobRequest, Plan};
use crate::calibration::round_friction;
use crate::service::error::FieldError;

/// Fields only a calibration takes, each with whether the request gives it.
pub(super) fn calibration_only(request: &JobRequest) -> [(&'static str, bool); 6] {
    [
        ("objective", request.objective.is_some()),
        ("friction_range_deg", request.friction_range_deg.is_some()),
        ("design_points", request.design_points.is_some()),
        ("step_points", request.step_points.is_some()),
        ("target_interval_deg", request.target_interval_deg.is_some()),
        ("max_runs", request.max_runs.is_some()),
    ]
}

pub(super) fn friction_problem(phi: f64) -> Option<&'static str> {
    (!(phi > 0.0 && phi < 90.0)).then_some("a friction angle must lie in (0, 90) deg")
}

/// The sweep's plan, every problem of its fields added to `errors`.
pub(super) fn sweep_plan(request: &JobRequest, errors: &mut Vec<FieldError>) -> Plan {
    for (field, present) in calibration_only(request) {
        if present {
            errors.push(FieldError::new(field, "only for kind calibration"));
        }
    }
    let given: &[f64] = match &request.friction_deg {
        None => {
            errors.push(FieldError::new(
                "friction_deg",
                "missing: a sweep needs the friction angles [deg]",
            ));
            &[]
        }
        Some(FrictionDeg::One(_)) => {
            errors.push(FieldError::new(
                "friction_deg",
                "a sweep takes a list of friction angles [deg], e.g. [30]",
            ));
            &[]
        }
        Some(FrictionDeg::List(list)) => {
            if list.is_empty() {
                errors.push(FieldError::new(
                    "friction_deg",
                    "must list at least one friction angle [deg]",
                ));
            }
            list
        }
    };
    let list: Vec<f64> = given.iter().map(|&phi| round_friction(phi)).collect();
    for (i, &phi) in list.iter().enumerate() {
        if let Some(p) = friction_problem(phi) {
            errors.push(FieldError::new(format!("friction_deg[{i}]"), p));
        }
    }
    errors.extend(repeated_angles(&list));
    Plan::Sweep { friction_deg: list }
}

/// Each angle listed again after its first place, in O(n log n): a sort of the indices by
/// angle (stable, so the first of equals comes first), then neighbours compared. NaNs are
/// reported by the range check and never equal anything.
fn repeated_angles(list: &[f64]) -> Vec<FieldError> {
    let mut order: Vec<usize> = (0..list.len()).collect();
    order.sort_by(|&a, &b| list[a].total_cmp(&list[b]));
    let mut repeats: Vec<usize> = order
        .windows(2)
        .filter(|w| list[w[0]] == list[w[1]])
        .map(|w| w[1])
        .collect();
    repeats.sort_unstable();
    repeats
        .into_iter()
        .map(|i| {
            FieldError::new(
                format!("friction_deg[{i}]"),
                "listed twice (angles are compared to 1e-3 deg)",
            )
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A repeat is named at each later place, never at the first, whatever the order.
    #[test]
    fn repeats_are_named_after_their_first_place() {
        let fields = |list: &[f64]| -> Vec<String> {
            repeated_angles(list).into_iter().map(|e| e.field).collect()
        };
        assert_eq!(
            fields(&[30.0, 20.0, 30.0, 30.0, 20.0]),
            ["friction_deg[2]", "friction_deg[3]", "friction_deg[4]"]
        );
        assert!(fields(&[10.0, 20.0, f64::NAN, f64::NAN]).is_empty());
        let many: Vec<f64> = (0..100_000).map(|i| f64::from(i) * 1e-3).collect();
        assert!(fields(&many).is_empty());
    }
}
