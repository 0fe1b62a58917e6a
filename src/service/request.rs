//! Job requests: what a client may send, how it is read (serde_path_to_error, so a wrong type
//! names its path; unknown fields rejected), checked, and normalised into the [`JobSpec`] the
//! worker executes.

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};

use super::config::Limits;
use axum::http::StatusCode;

use super::error::{ApiError, FieldError};
use crate::calibration::{DesignSettings, Objective, design_points, round_friction};
use crate::deposit::Fidelity;
use crate::material::Material;

/// Replicates (seeds 1..=n at every friction angle) when a request gives none.
pub const DEFAULT_REPLICATES: u32 = 3;
/// Evenly spaced friction angles of a calibration's first stage.
pub const DEFAULT_DESIGN_POINTS: u32 = 5;
/// Angles added by each adaptive step (two: one per worker of a 2-core machine).
pub const DEFAULT_STEP_POINTS: u32 = 2;
/// A calibration stops once its interval is narrower than this [deg].
pub const DEFAULT_TARGET_INTERVAL_DEG: f64 = 2.0;
/// Default run budget of a calibration, in angles times the replicates: the first design and
/// five steps of two angles.
pub const DEFAULT_BUDGET_ANGLES: u32 = 15;
const MAX_DESIGN_POINTS: u32 = 50;
const MAX_STEP_POINTS: u32 = 10;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum JobKind {
    Sweep,
    Calibration,
}

/// The body of `POST /v1/jobs`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JobRequest {
    pub material_id: String,
    pub kind: Option<JobKind>,
    /// Sweep: the friction angles [deg].
    pub friction_deg: Option<Vec<f64>>,
    /// Seeds 1..=replicates, the same at every friction angle.
    pub replicates: Option<u32>,
    /// Calibration: the objective (default combined).
    pub objective: Option<Objective>,
    /// Calibration: the range searched [deg] (default the material's `test.friction_range_deg`).
    pub friction_range_deg: Option<[f64; 2]>,
    pub design_points: Option<u32>,
    /// Calibration: angles added by each adaptive step (`refine_points` is its former name).
    #[serde(alias = "refine_points")]
    pub step_points: Option<u32>,
    /// Calibration: stop once the interval is narrower [deg].
    pub target_interval_deg: Option<f64>,
    /// Calibration: runs it may use in all.
    pub max_runs: Option<u32>,
    /// Fidelity knobs by name; missing ones take their defaults.
    pub fidelity: Option<Map<String, Value>>,
}

/// What a job simulates, normalised: every default filled in. Stored as the job's `request`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JobSpec {
    pub replicates: u32,
    pub fidelity: Fidelity,
    #[serde(flatten)]
    pub plan: Plan,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum Plan {
    Sweep {
        /// [deg], rounded to 1e-3.
        friction_deg: Vec<f64>,
    },
    Calibration {
        objective: Objective,
        friction_range_deg: [f64; 2],
        design_points: u32,
        #[serde(alias = "refine_points")]
        step_points: u32,
        #[serde(default = "default_target_interval")]
        target_interval_deg: f64,
        /// None in jobs stored before the adaptive design: today's default budget.
        #[serde(default)]
        max_runs: Option<u32>,
    },
}

fn default_target_interval() -> f64 {
    DEFAULT_TARGET_INTERVAL_DEG
}

impl JobSpec {
    pub fn kind(&self) -> JobKind {
        match self.plan {
            Plan::Sweep { .. } => JobKind::Sweep,
            Plan::Calibration { .. } => JobKind::Calibration,
        }
    }

    /// The seeds of every friction angle.
    pub fn seeds(&self) -> std::ops::RangeInclusive<u64> {
        1..=u64::from(self.replicates)
    }

    /// Simulations planned: a sweep's, or a calibration's budget (it may stop before).
    pub fn planned_runs(&self) -> usize {
        match &self.plan {
            Plan::Sweep { friction_deg } => friction_deg.len() * self.replicates as usize,
            Plan::Calibration { .. } => self.design().map_or(0, |d| d.max_runs),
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
            max_runs: max_runs.map_or(DEFAULT_BUDGET_ANGLES * self.replicates, |m| m) as usize,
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

/// The fidelity of a request: the defaults with the given knobs replaced. Unknown knobs, wrong
/// types and out-of-range values are reported at `fidelity.<knob>`.
pub fn fidelity_from(overrides: &Map<String, Value>) -> Result<Fidelity, Vec<FieldError>> {
    let Value::Object(mut merged) = serde_json::to_value(Fidelity::default()).unwrap_or_default()
    else {
        unreachable!("Fidelity serialises as an object");
    };
    let known: Vec<String> = merged.keys().cloned().collect();
    let mut errors: Vec<FieldError> = overrides
        .keys()
        .filter(|k| !merged.contains_key(*k))
        .map(|k| {
            FieldError::new(
                format!("fidelity.{k}"),
                format!("unknown fidelity knob; the knobs are {}", known.join(", ")),
            )
        })
        .collect();
    if !errors.is_empty() {
        return Err(errors);
    }
    merged.extend(overrides.clone());
    let fidelity: Fidelity =
        serde_path_to_error::deserialize(Value::Object(merged)).map_err(|e| {
            vec![FieldError::new(
                format!("fidelity.{}", e.path()),
                e.into_inner().to_string(),
            )]
        })?;
    errors.extend(
        fidelity
            .problems()
            .into_iter()
            .map(|(knob, rule)| FieldError::new(format!("fidelity.{knob}"), rule)),
    );
    if errors.is_empty() {
        Ok(fidelity)
    } else {
        Err(errors)
    }
}

fn friction_problem(phi: f64) -> Option<&'static str> {
    (!(phi > 0.0 && phi < 90.0)).then_some("a friction angle must lie in (0, 90) deg")
}

/// Spheres of one simulation of `material` at `fidelity`, about: the expected count of a
/// population at the simulated fill mass, computed without making one (a huge fill or tiny
/// sieves cost nothing to refuse); below 100 expected grains, the population of seed 1 itself,
/// each grain counted with its template's spheres (so that a fill holding none is seen).
pub fn estimated_spheres(material: &Material, fidelity: &Fidelity) -> usize {
    let fill = material.definition.test.fill_mass_kg * fidelity.fill_mass_fraction;
    let (grains, spheres) = material.expected_counts(fill, fidelity.spheres_per_clump);
    if grains >= 100.0 {
        // Saturating: an absurd fill reads as usize::MAX and is refused by the limit.
        return spheres.round() as usize;
    }
    material
        .population(fill, 1)
        .grains
        .iter()
        .map(|g| material.grain_spheres(g.template, fidelity.spheres_per_clump))
        .sum()
}

/// Checks a request against its material and the limits; every problem of the request is
/// reported at once (422), then the limits in turn.
pub fn job_spec(
    request: &JobRequest,
    material: &Material,
    limits: &Limits,
) -> Result<JobSpec, ApiError> {
    let mut errors = Vec::new();
    let only = |field: &str, present: bool, kind: &str, errors: &mut Vec<FieldError>| {
        if present {
            errors.push(FieldError::new(field, format!("only for kind {kind}")));
        }
    };
    let replicates = request.replicates.unwrap_or(DEFAULT_REPLICATES);
    if replicates == 0 {
        errors.push(FieldError::new("replicates", "must be at least 1"));
    }
    let fidelity = match fidelity_from(&request.fidelity.clone().unwrap_or_default()) {
        Ok(f) => Some(f),
        Err(e) => {
            errors.extend(e);
            None
        }
    };
    let plan = match request.kind {
        None => {
            errors.push(FieldError::new("kind", "missing: `sweep` or `calibration`"));
            None
        }
        Some(JobKind::Sweep) => {
            let calibration_only = [
                ("objective", request.objective.is_some()),
                ("friction_range_deg", request.friction_range_deg.is_some()),
                ("design_points", request.design_points.is_some()),
                ("step_points", request.step_points.is_some()),
                ("target_interval_deg", request.target_interval_deg.is_some()),
                ("max_runs", request.max_runs.is_some()),
            ];
            for (field, present) in calibration_only {
                only(field, present, "calibration", &mut errors);
            }
            match &request.friction_deg {
                None => errors.push(FieldError::new(
                    "friction_deg",
                    "missing: a sweep needs the friction angles [deg]",
                )),
                Some(list) if list.is_empty() => errors.push(FieldError::new(
                    "friction_deg",
                    "must list at least one friction angle [deg]",
                )),
                Some(_) => {}
            }
            let list: Vec<f64> = request
                .friction_deg
                .iter()
                .flatten()
                .map(|&phi| round_friction(phi))
                .collect();
            for (i, &phi) in list.iter().enumerate() {
                if let Some(p) = friction_problem(phi) {
                    errors.push(FieldError::new(format!("friction_deg[{i}]"), p));
                } else if list[..i].contains(&phi) {
                    errors.push(FieldError::new(
                        format!("friction_deg[{i}]"),
                        "listed twice (angles are compared to 1e-3 deg)",
                    ));
                }
            }
            Some(Plan::Sweep { friction_deg: list })
        }
        Some(JobKind::Calibration) => {
            only(
                "friction_deg",
                request.friction_deg.is_some(),
                "sweep",
                &mut errors,
            );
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
                    "the material has no deposit measurements (`deposit`): nothing to calibrate \
                     against",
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
            let budget = request.max_runs.unwrap_or_else(|| {
                (DEFAULT_BUDGET_ANGLES * replicates.max(1))
                    .min(u32::try_from(limits.max_runs_per_job).unwrap_or(u32::MAX))
            });
            if budget < design * replicates {
                errors.push(FieldError::new(
                    "max_runs",
                    format!(
                        "must hold at least the first design: design_points x replicates = {}",
                        design * replicates
                    ),
                ));
            }
            Some(Plan::Calibration {
                objective: request.objective.unwrap_or_default(),
                friction_range_deg: range,
                design_points: design,
                step_points: step,
                target_interval_deg: target,
                max_runs: Some(budget),
            })
        }
    };
    let (Some(fidelity), Some(plan), true) = (fidelity, plan, errors.is_empty()) else {
        return Err(ApiError::Invalid(errors));
    };
    let spec = JobSpec {
        replicates,
        fidelity,
        plan,
    };
    let runs = spec.planned_runs();
    if runs > limits.max_runs_per_job {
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
            Some(runs as u64),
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
    if spheres > limits.max_spheres_per_run {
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
            Some(spheres as u64),
        ));
    }
    Ok(spec)
}

/// The first-stage angles of a calibration.
pub fn design(plan: &Plan) -> Vec<f64> {
    match plan {
        Plan::Sweep { friction_deg } => friction_deg.clone(),
        Plan::Calibration {
            friction_range_deg,
            design_points: n,
            ..
        } => design_points(*friction_range_deg, *n as usize),
    }
}
