//! Job requests: what a client may send, how it is read (serde_path_to_error, so a wrong type
//! names its path; unknown fields rejected), checked, and normalised into the [`JobSpec`] the
//! worker executes. Each kind's fields are checked beside their bounds (`sweep`,
//! `calibration`, `pendulum`, `fidelity`); the work the whole request implies is then bounded by the
//! server's limits (`bounds`) before anything is planned or allocated.

mod bounds;
mod calibration;
mod fidelity;
mod friction;
mod pendulum;
mod sweep;

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};

use super::config::Limits;
use super::error::{ApiError, FieldError};
use crate::calibration::{DesignSettings, Objective, design_points};
use crate::deposit::Fidelity;
use crate::material::Material;

pub use bounds::estimated_spheres;
pub use calibration::{MAX_DESIGN_POINTS, MAX_STEP_POINTS, default_budget};
pub use fidelity::fidelity_from;
pub use friction::FrictionDeg;
pub use pendulum::PendulumWork;

/// Replicates (runs per friction angle) when a request gives none.
pub const DEFAULT_REPLICATES: u32 = 3;
/// Evenly spaced friction angles of a calibration's first stage.
pub const DEFAULT_DESIGN_POINTS: u32 = 5;
/// Angles added by each adaptive step (two: one per worker of a 2-core machine).
pub const DEFAULT_STEP_POINTS: u32 = 2;
/// A calibration stops once its interval is narrower than this \[deg\].
pub const DEFAULT_TARGET_INTERVAL_DEG: f64 = 2.0;
/// Default run budget of a calibration, in angles times the replicates: the first design and
/// five steps of two angles.
pub const DEFAULT_BUDGET_ANGLES: u32 = 15;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
/// What a job does.
pub enum JobKind {
    /// Deposit tests at listed friction angles, no calibration.
    Sweep,
    /// An adaptive calibration of the friction angle against the lab's deposit angles.
    Calibration,
    /// A double-pendulum campaign (the contact e), optionally calibrated.
    Pendulum,
}

/// The body of `POST /v1/jobs`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JobRequest {
    /// The stored material to simulate.
    pub material_id: String,
    /// Sweep (the default), calibration or pendulum.
    pub kind: Option<JobKind>,
    /// Sweep: the friction angles \[deg\] (a list); pendulum: the contact friction angle \[deg\]
    /// (a number).
    pub friction_deg: Option<FrictionDeg>,
    /// Runs per friction angle: a sweep's seeds 1..=replicates, the same at every angle; a
    /// calibration's, seeds of their own (`calibration::step_runs`).
    pub replicates: Option<u32>,
    /// Calibration: the objective (default combined).
    pub objective: Option<Objective>,
    /// Calibration: the range searched \[deg\] (default the material's `test.friction_range_deg`).
    pub friction_range_deg: Option<[f64; 2]>,
    /// Calibration: friction angles of the first design, spread over the range.
    pub design_points: Option<u32>,
    /// Calibration: angles added by each adaptive step (`refine_points` is its former name).
    #[serde(alias = "refine_points")]
    pub step_points: Option<u32>,
    /// Calibration: stop once the interval is narrower \[deg\].
    pub target_interval_deg: Option<f64>,
    /// Calibration: runs it may use in all.
    pub max_runs: Option<u32>,
    /// Fidelity knobs by name; missing ones take their defaults.
    pub fidelity: Option<Map<String, Value>>,
    /// Pendulum: impacts of the campaign, and at each `calibrate_e`.
    pub impacts: Option<u32>,
    /// Pendulum: the seed of the grains drawn and of their orientations.
    pub seed: Option<u64>,
    /// Pendulum: the contact law's coefficient of restitution [-].
    pub restitution: Option<f64>,
    /// Pendulum: the apparatus and the conditions on an impact (`PendulumSetup`).
    pub string_length_m: Option<f64>,
    /// Pendulum: A's release angle from the vertical \[deg\].
    pub release_deg: Option<f64>,
    /// Pendulum: A's string angle where its simulation starts \[deg\].
    pub start_deg: Option<f64>,
    /// Pendulum: the time step as a fraction of the engine's stable limit [-].
    pub time_step_fraction: Option<f64>,
    /// Pendulum: largest angle out of the swing plane for an impact to count \[deg\].
    pub max_out_of_plane_deg: Option<f64>,
    /// Pendulum: largest share of the kinetic energy carried away as rotation for an impact to
    /// count [-].
    pub max_spin_share: Option<f64>,
    /// Pendulum: calibrate the contact e against the material's pendulum records at these
    /// contact e (ascending).
    pub calibrate_e: Option<Vec<f64>>,
}

/// What a job simulates, normalised: every default filled in. Stored as the job's `request`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JobSpec {
    /// Runs per friction angle.
    pub replicates: u32,
    /// The cylinder-lift test's shortcuts, every knob filled in.
    pub fidelity: Fidelity,
    #[serde(flatten)]
    /// What the runs are, by kind.
    pub plan: Plan,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
/// A job's runs by kind, with its kind's settings (serialised with a `kind` tag).
pub enum Plan {
    /// Deposit tests at fixed friction angles.
    Sweep {
        /// \[deg\], rounded to 1e-3.
        friction_deg: Vec<f64>,
    },
    /// An adaptive calibration ([`crate::calibration`]).
    Calibration {
        /// The objective whose estimate is the answer.
        objective: Objective,
        /// The friction angles searched \[deg\].
        friction_range_deg: [f64; 2],
        /// Friction angles of the first design.
        design_points: u32,
        #[serde(alias = "refine_points")]
        /// Friction angles each adaptive step adds.
        step_points: u32,
        #[serde(default = "default_target_interval")]
        /// Stop once the chosen interval is narrower \[deg\].
        target_interval_deg: f64,
        /// None in jobs stored before the adaptive design: today's default budget.
        #[serde(default)]
        max_runs: Option<u32>,
    },
    /// One campaign of `impacts` impacts (and the calibration of the contact e when
    /// `calibrate_e` lists contact e), one unit of work: its run is (friction_deg, seed).
    Pendulum(PendulumWork),
}

fn default_target_interval() -> f64 {
    DEFAULT_TARGET_INTERVAL_DEG
}

impl JobSpec {
    /// The job's kind.
    pub fn kind(&self) -> JobKind {
        match self.plan {
            Plan::Sweep { .. } => JobKind::Sweep,
            Plan::Calibration { .. } => JobKind::Calibration,
            Plan::Pendulum(_) => JobKind::Pendulum,
        }
    }

    /// The seeds of every friction angle (a pendulum's campaign: its own seed).
    pub fn seeds(&self) -> std::ops::RangeInclusive<u64> {
        match &self.plan {
            Plan::Pendulum(p) => p.seed..=p.seed,
            _ => 1..=u64::from(self.replicates),
        }
    }

    /// Simulations planned: a sweep's, or a calibration's budget (it may stop before); in
    /// `u64`, so that no request's product wraps.
    pub fn planned_runs(&self) -> u64 {
        match &self.plan {
            Plan::Sweep { friction_deg } => {
                (friction_deg.len() as u64).saturating_mul(u64::from(self.replicates))
            }
            Plan::Calibration { .. } => self.design().map_or(0, |d| d.max_runs as u64),
            Plan::Pendulum(_) => 1,
        }
    }

    /// A calibration's design settings.
    pub fn design(&self) -> Option<DesignSettings> {
        let Plan::Calibration {
            design_points,
            step_points,
            target_interval_deg,
            max_runs,
            ..
        } = self.plan
        else {
            return None;
        };
        Some(DesignSettings {
            design_points: design_points as usize,
            step_points: step_points as usize,
            replicates: self.replicates as usize,
            target_interval_deg,
            max_runs: max_runs
                .unwrap_or_else(|| self.replicates.saturating_mul(DEFAULT_BUDGET_ANGLES))
                as usize,
        })
    }
}

/// Reads a JSON body: malformed JSON is a 400 naming `body`; a wrong type or an unknown field
/// is a 422 naming its path (`friction_deg[1]`, `extra`).
pub fn parse_json<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, ApiError> {
    let text = std::str::from_utf8(bytes)
        .map_err(|e| ApiError::malformed("body", format!("the body is not UTF-8 text: {e}")))?;
    let value: Value = serde_json::from_str(text)
        .map_err(|e| ApiError::malformed("body", format!("malformed JSON: {e}")))?;
    serde_path_to_error::deserialize(value).map_err(|e| {
        // The path of an unknown field ends in the field itself.
        let path = e.path().to_string();
        let field = if path == "." {
            "body".to_string()
        } else {
            path
        };
        ApiError::invalid(field, e.into_inner().to_string())
    })
}

/// Checks a request against its material and the limits: every problem of its fields is
/// reported at once (422), then the work it implies against the limits, in turn.
pub fn job_spec(
    request: &JobRequest,
    material: &Material,
    limits: &Limits,
) -> Result<JobSpec, ApiError> {
    let mut errors = Vec::new();
    let pendulum = request.kind == Some(JobKind::Pendulum);
    // A pendulum's campaign is one unit of work: one "replicate", no deposit fidelity.
    let replicates = if pendulum {
        1
    } else {
        request.replicates.unwrap_or(DEFAULT_REPLICATES)
    };
    if replicates == 0 {
        errors.push(FieldError::new("replicates", "must be at least 1"));
    }
    let overrides = if pendulum {
        Map::new()
    } else {
        request.fidelity.clone().unwrap_or_default()
    };
    let fidelity = fidelity_from(&overrides).map_err(|e| errors.extend(e)).ok();
    let plan = match request.kind {
        None => {
            errors.push(FieldError::new(
                "kind",
                "missing: `sweep`, `calibration` or `pendulum`",
            ));
            None
        }
        Some(JobKind::Sweep) => Some(sweep::sweep_plan(request, &mut errors)),
        Some(JobKind::Calibration) => Some(calibration::calibration_plan(
            request,
            material,
            replicates,
            limits,
            &mut errors,
        )),
        Some(JobKind::Pendulum) => Some(pendulum::pendulum_plan(request, material, &mut errors)),
    };
    if !pendulum {
        pendulum::reject_pendulum_fields(request, &mut errors);
    }
    let (Some(fidelity), Some(plan), true) = (fidelity, plan, errors.is_empty()) else {
        return Err(ApiError::Invalid(errors));
    };
    let spec = JobSpec {
        replicates,
        fidelity,
        plan,
    };
    bounds::within_limits(&spec, material, limits)?;
    Ok(spec)
}

/// The first-stage angles of a calibration (a sweep's angles, a pendulum's contact friction).
pub fn design(plan: &Plan) -> Vec<f64> {
    match plan {
        Plan::Sweep { friction_deg } => friction_deg.clone(),
        Plan::Pendulum(p) => vec![p.friction_deg],
        Plan::Calibration {
            friction_range_deg,
            design_points: n,
            ..
        } => design_points(*friction_range_deg, *n as usize),
    }
}
