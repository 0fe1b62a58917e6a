//! A job's design steps: its first batch of runs, each adaptive step of a calibration, and its
//! end. A step is computed from what is stored (the request, the steps so far, the stored
//! runs), so that any process computes the same one, and committed once whoever races
//! ([`Store::commit_step`](crate::service::db::Store::commit_step)).

use tracing::{info, warn};

use super::Worker;
use crate::calibration::{
    Calibration, CalibrationSettings, LabTarget, NextStep, calibrate, next_step,
};
use crate::service::db::{JobRow, RunRow, StepCommit, StoreError};
use crate::service::impacts::pendulum_report;
use crate::service::request::{JobSpec, Plan, design};
use crate::service::results::{CalibrationOutcome, DesignReport, DesignStep, JobSummary, angles};

/// A step worked out, to commit.
struct Planned {
    steps: Vec<DesignStep>,
    runs_total: usize,
    queue: Vec<(f64, u64)>,
    /// `(succeeded, summary JSON)` or `(failed, message)`: the job ends.
    end: Option<(&'static str, String)>,
}

impl Planned {
    fn failed(steps: Vec<DesignStep>, runs_total: usize, message: String) -> Self {
        Self {
            steps,
            runs_total,
            queue: Vec::new(),
            end: Some(("failed", message)),
        }
    }
}

pub(super) fn failure_text(friction_deg: f64, seed: u64, error: Option<&str>) -> String {
    format!(
        "the simulation at friction {friction_deg} deg, seed {seed} failed: {}",
        error.unwrap_or("no message")
    )
}

impl Worker {
    /// Takes the steps job `id` is due, until one queues runs or ends the job (a resumed job
    /// whose runs are stored already takes several at once); returns how many this process
    /// committed (0 when another took them first, or the job is not due).
    pub(super) async fn take_steps(&self, id: &str, engine: &str) -> Result<usize, StoreError> {
        let mut taken = 0;
        loop {
            let Some(job) = self.store.job(id).await? else {
                return Ok(taken);
            };
            if !matches!(job.status.as_str(), "queued" | "running") {
                return Ok(taken);
            }
            let planned = self.plan(&job, engine).await?;
            let design = serde_json::to_string(&planned.steps).unwrap_or_default();
            let end = planned.end.as_ref().map(|(status, text)| match *status {
                "failed" => (*status, Some(text.as_str()), None),
                _ => (*status, None, Some(text.as_str())),
            });
            let commit = StepCommit {
                from_step: job.step,
                design: &design,
                runs_total: planned.runs_total,
                engine,
                owner: self.name(),
                queue: &planned.queue,
                end,
            };
            if !self.store.commit_step(id, &commit).await? {
                return Ok(taken);
            }
            taken += 1;
            match &planned.end {
                Some((status, text)) => {
                    match *status {
                        "failed" => warn!(job = %id, error = %text, "job failed"),
                        _ => info!(job = %id, runs = planned.runs_total, "job succeeded"),
                    }
                    return Ok(taken);
                }
                None if !planned.queue.is_empty() => {
                    info!(job = %id, queued = planned.queue.len(), step = job.step + 1, "runs queued");
                    self.wake.notify_one();
                    return Ok(taken);
                }
                // Every run of the step is stored already: on to the next.
                None => {}
            }
        }
    }

    /// Works out job's next step from what is stored.
    async fn plan(&self, job: &JobRow, engine: &str) -> Result<Planned, StoreError> {
        let runs_total = job.runs_total as usize;
        let spec: JobSpec = match serde_json::from_str(&job.request) {
            Ok(s) => s,
            Err(e) => {
                let message = format!("the stored request is unreadable: {e}");
                return Ok(Planned::failed(Vec::new(), runs_total, message));
            }
        };
        let mut steps: Vec<DesignStep> = if job.step == 0 {
            let superseded = self.store.supersede_runs(&job.id, engine).await?;
            if superseded > 0 {
                warn!(
                    job = %job.id,
                    superseded,
                    %engine,
                    "stored runs of another engine are recomputed (kept in superseded_runs)"
                );
            }
            vec![match spec.design() {
                Some(d) => DesignStep::per_run(design(&spec.plan), 1, d.replicates),
                None => DesignStep::shared(design(&spec.plan), spec.seeds()),
            }]
        } else {
            match serde_json::from_str(job.design.as_deref().unwrap_or("")) {
                Ok(steps) => steps,
                Err(e) => {
                    let message = format!("the stored design is unreadable: {e}");
                    return Ok(Planned::failed(Vec::new(), runs_total, message));
                }
            }
        };
        let wanted: Vec<(f64, u64)> = steps.iter().flat_map(DesignStep::runs).collect();
        let runs: Vec<RunRow> = self
            .store
            .runs(&job.id)
            .await?
            .into_iter()
            .filter(|r| wanted.contains(&(r.friction_deg, r.seed)))
            .collect();
        if let Some(f) = runs.iter().find(|r| r.status == "failed") {
            let message = failure_text(f.friction_deg, f.seed, f.error.as_deref());
            return Ok(Planned::failed(steps, runs_total, message));
        }
        let last = steps.last().map(DesignStep::runs).unwrap_or_default();
        let pending: Vec<(f64, u64)> = last
            .into_iter()
            .filter(|&(phi, s)| !runs.iter().any(|r| (r.friction_deg, r.seed) == (phi, s)))
            .collect();
        // The first step is committed before anything is decided, and a step's runs before
        // the next is worked out from them.
        if job.step == 0 || !pending.is_empty() {
            return Ok(Planned {
                steps,
                runs_total,
                queue: pending,
                end: None,
            });
        }
        let calibration = match (&spec.plan, spec.design()) {
            (
                Plan::Calibration {
                    objective,
                    friction_range_deg: range,
                    ..
                },
                Some(settings),
            ) => {
                let inputs = match self.job_inputs(&job.id).await {
                    Ok(i) => i,
                    // The database's failure: the step is taken again by a later sweep.
                    Err(super::InputsError::Store(e)) => return Err(e),
                    Err(super::InputsError::Unusable(message)) => {
                        return Ok(Planned::failed(steps, runs_total, message));
                    }
                };
                let Some(lab) = LabTarget::from_tests(&inputs.material.definition.deposit) else {
                    let message = "the material has no deposit measurements".to_string();
                    return Ok(Planned::failed(steps, runs_total, message));
                };
                let c = match calibrate_blocking(
                    &runs,
                    &lab,
                    CalibrationSettings::new(*objective, *range),
                )
                .await
                {
                    Ok(c) => c,
                    Err(message) => return Ok(Planned::failed(steps, runs_total, message)),
                };
                let width = c.chosen().interval_width_deg();
                match next_step(&c, runs.len(), &settings, *range) {
                    NextStep::Run(more) => {
                        let first_seed = steps.last().map_or(1, DesignStep::next_seed);
                        let total = runs.len() + more.len() * settings.replicates;
                        info!(job = %job.id, width_deg = ?width, next = ?more, "adaptive step");
                        steps.push(DesignStep::per_run(more, first_seed, settings.replicates));
                        let queue = steps.last().map(DesignStep::runs).unwrap_or_default();
                        return Ok(Planned {
                            steps,
                            runs_total: total,
                            queue,
                            end: None,
                        });
                    }
                    NextStep::Stop(reason) => {
                        info!(job = %job.id, ?reason, width_deg = ?width, runs = runs.len(), "design done");
                        Some(CalibrationOutcome {
                            design: DesignReport {
                                settings,
                                runs_used: runs.len(),
                                steps: steps.clone(),
                                stop: reason,
                                stop_text: reason.describe(&settings, &c, runs.len()),
                            },
                            calibration: c,
                        })
                    }
                }
            }
            _ => None,
        };
        let mut summary = JobSummary::new(spec.kind(), &runs, calibration);
        if let Plan::Pendulum(_) = spec.plan {
            let stored = runs.iter().find_map(|r| r.result.as_deref()).unwrap_or("");
            match pendulum_report(stored) {
                Ok(report) => summary.pendulum = Some(report),
                Err(message) => return Ok(Planned::failed(steps, runs_total, message)),
            }
        }
        summary.engine = Some(engine.to_string());
        // A deposit job's contact e is the material's; a pendulum job's is in its setup.
        if !matches!(spec.plan, Plan::Pendulum(_)) {
            summary.restitution = match self.job_inputs(&job.id).await {
                Ok(i) => Some(i.material.contact_restitution()),
                Err(super::InputsError::Store(e)) => return Err(e),
                Err(super::InputsError::Unusable(_)) => None,
            };
        }
        summary.superseded_runs = self.store.superseded_count(&job.id).await?;
        Ok(Planned {
            steps,
            runs_total: runs.len(),
            queue: Vec::new(),
            end: Some((
                "succeeded",
                serde_json::to_string(&summary).unwrap_or_default(),
            )),
        })
    }
}

/// Calibrates `runs` on a blocking thread: the fits and the inversions' grids take
/// milliseconds, too long for an async one.
async fn calibrate_blocking(
    runs: &[RunRow],
    lab: &LabTarget,
    settings: CalibrationSettings,
) -> Result<Calibration, String> {
    let (angles, lab) = (angles(runs), lab.clone());
    tokio::task::spawn_blocking(move || calibrate(&angles, &lab, &settings))
        .await
        .map_err(|e| format!("calibration: the analysis panicked: {e}"))?
        .map_err(|e| format!("calibration: {e}"))
}
