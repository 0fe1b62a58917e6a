//! A pendulum job's fields: the campaign (impacts, seed), the apparatus and contact law
//! (`PendulumSetup`, each field in the range the engine takes), and the contact e to
//! calibrate at. Fields of the other kinds are refused with the field named, and these are
//! refused with theirs.

use serde::{Deserialize, Serialize};

use super::sweep::calibration_only;
use super::{FrictionDeg, JobRequest, Plan};
use crate::material::{Material, summarise};
use crate::pendulum::{
    ContactEProblem, DEFAULT_IMPACTS, MAX_CONTACT_E, MAX_IMPACTS, PendulumSetup, contact_e_problems,
};
use crate::service::error::FieldError;

/// A pendulum job's work, every default filled in (stored in the job's request).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PendulumWork {
    /// Impacts of the campaign (and of each calibration point).
    pub impacts: u32,
    /// The seed of the grains drawn and of their orientations.
    pub seed: u64,
    /// The contact law's coefficient of restitution [-].
    pub restitution: f64,
    /// The contact law's friction angle \[deg\].
    pub friction_deg: f64,
    /// Pivot to centre of mass \[m\].
    pub string_length_m: f64,
    /// A's release angle from the vertical \[deg\].
    pub release_deg: f64,
    /// A's string angle where its simulation starts \[deg\].
    pub start_deg: f64,
    /// The time step as a fraction of the engine's stable limit [-].
    pub time_step_fraction: f64,
    /// Largest angle out of the swing plane for an impact to count \[deg\].
    pub max_out_of_plane_deg: f64,
    /// Largest share of the kinetic energy carried away as rotation for an impact to count [-].
    pub max_spin_share: f64,
    /// Empty: no calibration of the contact e.
    #[serde(default)]
    pub calibrate_e: Vec<f64>,
}

impl PendulumWork {
    /// The engine's setup (its `quiet_after_s` the default).
    pub fn setup(&self) -> PendulumSetup {
        PendulumSetup {
            string_length_m: self.string_length_m,
            release_deg: self.release_deg,
            start_deg: self.start_deg,
            restitution: self.restitution,
            friction_deg: self.friction_deg,
            time_step_fraction: self.time_step_fraction,
            max_out_of_plane_deg: self.max_out_of_plane_deg,
            max_spin_share: self.max_spin_share,
            ..PendulumSetup::default()
        }
    }

    /// Impacts simulated in all: the campaign's and as many at each contact e calibrated at,
    /// saturating.
    pub fn total_impacts(&self) -> u64 {
        let sets = 1u64.saturating_add(self.calibrate_e.len() as u64);
        u64::from(self.impacts).saturating_mul(sets)
    }
}

/// Fields only a pendulum job takes, each with whether the request gives it.
fn pendulum_only(request: &JobRequest) -> [(&'static str, bool); 10] {
    [
        ("impacts", request.impacts.is_some()),
        ("seed", request.seed.is_some()),
        ("restitution", request.restitution.is_some()),
        ("string_length_m", request.string_length_m.is_some()),
        ("release_deg", request.release_deg.is_some()),
        ("start_deg", request.start_deg.is_some()),
        ("time_step_fraction", request.time_step_fraction.is_some()),
        (
            "max_out_of_plane_deg",
            request.max_out_of_plane_deg.is_some(),
        ),
        ("max_spin_share", request.max_spin_share.is_some()),
        ("calibrate_e", request.calibrate_e.is_some()),
    ]
}

/// A sweep's or a calibration's request giving a pendulum's field: each one named.
pub(super) fn reject_pendulum_fields(request: &JobRequest, errors: &mut Vec<FieldError>) {
    for (field, present) in pendulum_only(request) {
        if present {
            errors.push(FieldError::new(field, "only for kind pendulum"));
        }
    }
}

/// A value in its range, or the range's rule.
/// The pendulum's plan, every problem of its fields added to `errors`: each field's range is
/// the engine's own ([`PendulumSetup::problems`]), checked here so that the field is named.
pub(super) fn pendulum_plan(
    request: &JobRequest,
    material: &Material,
    errors: &mut Vec<FieldError>,
) -> Plan {
    for (field, present) in calibration_only(request) {
        if present {
            errors.push(FieldError::new(field, "only for kind calibration"));
        }
    }
    if request.replicates.is_some() {
        errors.push(FieldError::new(
            "replicates",
            "not for kind pendulum: one campaign of `impacts` impacts",
        ));
    }
    if request.fidelity.is_some() {
        errors.push(FieldError::new(
            "fidelity",
            "not for kind pendulum: its grains are at full stiffness, its step is \
             time_step_fraction",
        ));
    }
    let d = PendulumSetup::default();
    let friction = match &request.friction_deg {
        None => d.friction_deg,
        Some(FrictionDeg::One(phi)) => *phi,
        Some(FrictionDeg::List(_)) => {
            errors.push(FieldError::new(
                "friction_deg",
                "a pendulum takes one contact friction angle [deg], a number",
            ));
            d.friction_deg
        }
    };
    let impacts = request.impacts.unwrap_or(DEFAULT_IMPACTS as u32);
    if !(1..=MAX_IMPACTS).contains(&(impacts as usize)) {
        errors.push(FieldError::new(
            "impacts",
            format!("must be in 1..={MAX_IMPACTS}"),
        ));
    }
    let release_deg = request.release_deg.unwrap_or(d.release_deg);
    let work = PendulumWork {
        impacts,
        seed: request.seed.unwrap_or(1),
        restitution: request.restitution.unwrap_or(d.restitution),
        friction_deg: friction,
        string_length_m: request.string_length_m.unwrap_or(d.string_length_m),
        release_deg,
        start_deg: request.start_deg.unwrap_or(d.start_deg.min(release_deg)),
        time_step_fraction: request.time_step_fraction.unwrap_or(d.time_step_fraction),
        max_out_of_plane_deg: request
            .max_out_of_plane_deg
            .unwrap_or(d.max_out_of_plane_deg),
        max_spin_share: request.max_spin_share.unwrap_or(d.max_spin_share),
        calibrate_e: request.calibrate_e.clone().unwrap_or_default(),
    };
    for p in work.setup().problems() {
        errors.push(FieldError::new(
            p.field,
            format!("{} (got {})", p.rule, p.value),
        ));
    }
    if request.calibrate_e.is_some() {
        errors.extend(calibrate_e_problems(&work.calibrate_e, material));
    }
    Plan::Pendulum(work)
}

/// The contact e of a calibration: 2 to [`MAX_CONTACT_E`], each in (0, 1], ascending; and a
/// material with 2 accepted pendulum records or more to calibrate against.
fn calibrate_e_problems(contact_e: &[f64], material: &Material) -> Vec<FieldError> {
    let records = summarise(&material.definition.restitution)
        .summary
        .map_or(0, |s| s.n);
    contact_e_problems(contact_e, records)
        .into_iter()
        .map(|problem| match problem {
            ContactEProblem::Count(_) => FieldError::new(
                "calibrate_e",
                format!("must list 2 to {MAX_CONTACT_E} contact e"),
            ),
            ContactEProblem::OutOfRange { index, .. } => FieldError::new(
                format!("calibrate_e[{index}]"),
                "a contact e must be in (0, 1]",
            ),
            ContactEProblem::NotAscending { index } => {
                FieldError::new(format!("calibrate_e[{index}]"), "the contact e must ascend")
            }
            ContactEProblem::TooFewRecords(records) => FieldError::new(
                "calibrate_e",
                format!(
                    "the material has {records} accepted pendulum records: 2 or more are \
                     needed to calibrate the contact e against"
                ),
            ),
        })
        .collect()
}
