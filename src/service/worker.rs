//! The worker: one dispatcher task serves queued jobs in submission order; a job's simulations
//! run on rayon pools (never on a tokio thread) and come back through a channel, each stored
//! the moment it finishes. With [`RunThreads::Auto`] each simulation has a pool of its own: one
//! thread while more runs wait, the free cores otherwise.
//!
//! Failure policy: a simulation that fails (the engine's guard, a panic) is stored as a failed
//! run with its message, and fails its job at once: the engine is deterministic, so the same
//! inputs would fail again, and a sweep or calibration with a hole is not what was asked for.
//! The job's other simulations in flight are stopped; their runs are not stored.
//!
//! Leases: the worker claims a job under its own name (`owner`, one per process) and a lease
//! that a heartbeat renews every third of it while the job runs. Only a job whose lease has
//! expired is requeued (by any process's dispatcher, before it looks for work), so two
//! processes on one database never take each other's jobs, and a killed one's job is resumed
//! by another (or by itself restarted) one lease later. The job's end is written with retries;
//! a worker that lost its lease writes nothing and stops the job's simulations.

use std::collections::{HashMap, VecDeque};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use serde::Serialize;
use tokio::sync::{Notify, OnceCell, mpsc};
use tracing::{Instrument, info, info_span, warn};

use super::config::RunThreads;
use super::db::{JobRow, RunRow, Store, StoreError};
use super::request::{JobSpec, Plan, design};
use super::results::{
    CalibrationOutcome, DesignReport, DesignStep, JobSummary, angles, stored_result,
};
use crate::calibration::{
    Calibration, CalibrationSettings, LabTarget, NextStep, calibrate, next_step, step_seeds,
};
use crate::dem::EngineError;
use crate::deposit::{ProgressUpdate, TestInputs, TestResult, engine_fingerprint, run_test};
use crate::material::{self, BundledMaterial, Material};

/// Tries at writing a job's end: 100 ms doubling to 10 s between them, about a minute in all.
const FINISH_ATTEMPTS: u32 = 10;

/// How long the dispatcher sleeps when the queue is empty and nobody wakes it.
const IDLE_POLL: Duration = Duration::from_secs(1);

/// What a simulation in flight is doing.
#[derive(Debug, Clone, Serialize)]
pub struct RunProgress {
    pub friction_deg: f64,
    pub seed: u64,
    /// `starting`, `fill`, `lift` or `rest`.
    pub phase: String,
    /// Simulated time in the phase [s].
    pub simulated_s: f64,
}

/// A job being executed: its cancel flag and its simulations in flight.
#[derive(Debug, Default)]
pub struct LiveJob {
    pub cancel: Arc<AtomicBool>,
    running: Mutex<Vec<Arc<Mutex<RunProgress>>>>,
}

impl LiveJob {
    pub fn running(&self) -> Vec<RunProgress> {
        self.running
            .lock()
            .map(|r| {
                r.iter()
                    .filter_map(|p| p.lock().ok().map(|p| p.clone()))
                    .collect()
            })
            .unwrap_or_default()
    }
}

/// The jobs being executed, shared with the HTTP side (progress, cancel).
#[derive(Debug, Clone, Default)]
pub struct Live(Arc<Mutex<HashMap<String, Arc<LiveJob>>>>);

impl Live {
    pub fn get(&self, id: &str) -> Option<Arc<LiveJob>> {
        self.0.lock().ok()?.get(id).cloned()
    }

    fn insert(&self, id: &str, job: Arc<LiveJob>) {
        if let Ok(mut m) = self.0.lock() {
            m.insert(id.to_string(), job);
        }
    }

    fn remove(&self, id: &str) {
        if let Ok(mut m) = self.0.lock() {
            m.remove(id);
        }
    }
}

/// Why a job did not succeed.
#[derive(Debug, thiserror::Error)]
pub enum JobError {
    #[error("cancelled")]
    Cancelled,
    /// The heartbeat found the job under another process's lease: it owns the job now.
    #[error("the job's lease was lost to another process")]
    LeaseLost,
    #[error("{0}")]
    Failed(String),
    #[error(transparent)]
    Store(#[from] StoreError),
}

/// How one simulation ended.
enum RunEnd {
    Done(Box<TestResult>),
    Cancelled,
    Failed(String),
}

struct Outcome {
    friction_deg: f64,
    seed: u64,
    end: RunEnd,
    wall_s: f64,
}

/// Executes jobs.
#[derive(Clone)]
pub struct Worker {
    store: Store,
    /// This process's name in the jobs' leases.
    owner: Arc<str>,
    /// How long a claim holds without renewal.
    lease: Duration,
    /// The pool every run shares ([`RunThreads::Shared`]); `None`: a pool per run.
    shared: Option<Arc<rayon::ThreadPool>>,
    workers: usize,
    pub live: Live,
    pub wake: Arc<Notify>,
    /// The engine fingerprint every run is stored with, computed at the first job.
    engine: Arc<OnceCell<String>>,
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "no message".to_string())
}

impl Worker {
    /// A worker running `workers` simulations at once on `workers` threads in all, shared
    /// among them as `run_threads` says.
    pub fn new(
        store: Store,
        workers: usize,
        run_threads: RunThreads,
        lease: Duration,
    ) -> Result<Self, rayon::ThreadPoolBuildError> {
        let workers = workers.max(1);
        let shared = match run_threads {
            RunThreads::Auto => None,
            RunThreads::Shared => Some(Arc::new(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(workers)
                    .thread_name(|i| format!("repose-sim-{i}"))
                    .build()?,
            )),
        };
        let owner = format!("pid{}-{:08x}", std::process::id(), rand::random::<u32>());
        Ok(Self {
            store,
            owner: Arc::from(owner),
            lease,
            shared,
            workers,
            live: Live::default(),
            wake: Arc::new(Notify::new()),
            engine: Arc::new(OnceCell::new()),
        })
    }

    /// This build's engine fingerprint ([`engine_fingerprint`] of the bundled M2: two tiny
    /// tests, a few seconds, once per process, on a blocking thread).
    async fn engine(&self) -> Result<String, JobError> {
        self.engine
            .get_or_try_init(|| async {
                tokio::task::spawn_blocking(|| {
                    match material::check(&material::bundled_json(BundledMaterial::M2)) {
                        (_, Some(m2)) => Ok(engine_fingerprint(&m2)),
                        (report, None) => Err(JobError::Failed(format!(
                            "the bundled M2 is invalid: {:?}",
                            report.errors
                        ))),
                    }
                })
                .await
                .map_err(|e| JobError::Failed(format!("the engine fingerprint panicked: {e}")))?
            })
            .await
            .cloned()
    }

    pub fn workers(&self) -> usize {
        self.workers
    }

    /// This process's name in the leases.
    pub fn owner(&self) -> &str {
        &self.owner
    }

    /// Renews the lease of `job` every third of it until the job is no longer this process's
    /// (then returns); a cancel asked through any process's API stops the job here. A failed
    /// renewal is retried at the next beat: the lease outlasts two of them.
    async fn keep_lease(&self, job: &str, live: &LiveJob) {
        loop {
            tokio::time::sleep(self.lease / 3).await;
            match self.store.renew(job, &self.owner, self.lease).await {
                Ok(Some(cancel)) => {
                    if cancel {
                        live.cancel.store(true, Ordering::Relaxed);
                    }
                }
                Ok(None) => return,
                Err(e) => warn!(error = %e, "the job's lease could not be renewed; retrying"),
            }
        }
    }

    /// Writes the end of a job, retrying a failed write (a locked or briefly absent database)
    /// with a growing pause, for about a minute; false when the job is no longer this
    /// process's.
    async fn finish(
        &self,
        job: &str,
        status: &str,
        error: Option<&str>,
        summary: Option<&str>,
    ) -> Result<bool, StoreError> {
        let mut pause = Duration::from_millis(100);
        let mut attempt = 1;
        loop {
            match self
                .store
                .finish_job(job, &self.owner, status, error, summary)
                .await
            {
                Err(e) if attempt < FINISH_ATTEMPTS => {
                    warn!(error = %e, attempt, "the job's end could not be stored; retrying");
                    tokio::time::sleep(pause).await;
                    pause = (pause * 2).min(Duration::from_secs(10));
                    attempt += 1;
                }
                done => return done,
            }
        }
    }

    /// Serves the queue for ever.
    pub async fn dispatch(self) {
        loop {
            match self.execute_next().await {
                Ok(true) => {}
                Ok(false) => {
                    let _ = tokio::time::timeout(IDLE_POLL, self.wake.notified()).await;
                }
                Err(e) => {
                    warn!(error = %e, "the dispatcher could not read the queue; retrying");
                    tokio::time::sleep(IDLE_POLL).await;
                }
            }
        }
    }

    /// Executes the oldest queued job, if any; returns whether there was one.
    pub async fn execute_next(&self) -> Result<bool, StoreError> {
        let requeued = self.store.recover().await?;
        if requeued > 0 {
            info!(requeued, "jobs whose lease expired are queued again");
        }
        let Some(job) = self.store.next_queued().await? else {
            return Ok(false);
        };
        let live = Arc::new(LiveJob::default());
        self.live.insert(&job.id, live.clone());
        if !self.store.claim(&job.id, &self.owner, self.lease).await? {
            self.live.remove(&job.id);
            return Ok(true);
        }
        let span = info_span!("job", id = %job.id, kind = %job.kind, worker = %self.owner);
        let outcome = tokio::select! {
            outcome = self.run_job(&job, &live).instrument(span.clone()) => outcome,
            () = self.keep_lease(&job.id, &live) => Err(JobError::LeaseLost),
        };
        // Stops whatever may still run (only after an early error, or a lost lease).
        live.cancel.store(true, Ordering::Relaxed);
        let _enter = span.enter();
        let finished = match outcome {
            Ok(summary) => {
                info!(runs = summary.runs, "job succeeded");
                let json = serde_json::to_string(&summary).ok();
                self.finish(&job.id, "succeeded", None, json.as_deref())
                    .await
            }
            Err(JobError::Cancelled) => {
                info!("job cancelled");
                self.finish(&job.id, "cancelled", None, None).await
            }
            Err(JobError::LeaseLost) => {
                warn!("the job's lease expired and another process took it; stopped here");
                Ok(true)
            }
            Err(e) => {
                warn!(error = %e, "job failed");
                let message = match &e {
                    JobError::Store(s) => format!("internal error: {s}"),
                    other => other.to_string(),
                };
                self.finish(&job.id, "failed", Some(&message), None).await
            }
        };
        self.live.remove(&job.id);
        if let Ok(false) = finished {
            warn!("the job's end was not stored: it is another process's now");
        }
        finished.map(|_| true)
    }

    async fn run_job(&self, job: &JobRow, live: &LiveJob) -> Result<JobSummary, JobError> {
        let spec: JobSpec = serde_json::from_str(&job.request)
            .map_err(|e| JobError::Failed(format!("the stored request is unreadable: {e}")))?;
        let row = self
            .store
            .material(&job.material_id)
            .await?
            .ok_or_else(|| JobError::Failed(format!("material {} is gone", job.material_id)))?;
        let material = match crate::service::app::check_material(row.json.clone())
            .await
            .map_err(|e| JobError::Failed(e.to_string()))?
        {
            (_, Some(m)) => Arc::new(m),
            (report, None) => {
                return Err(JobError::Failed(format!(
                    "the stored material is invalid: {:?}",
                    report.errors
                )));
            }
        };
        let engine = self.engine().await?;
        let superseded = self.store.supersede_runs(&job.id, &engine).await?;
        if superseded > 0 {
            warn!(
                superseded,
                engine = %engine,
                "stored runs of another engine are recomputed (kept in superseded_runs)"
            );
        }
        let angles = design(&spec.plan);
        let mut runs = self
            .run_batch(job, &material, &spec, &angles, spec.seeds(), live)
            .await?;
        let calibration = match (&spec.plan, spec.design()) {
            (
                Plan::Calibration {
                    objective,
                    friction_range_deg: range,
                    ..
                },
                Some(design),
            ) => {
                let lab = LabTarget::from_tests(&material.definition.deposit).ok_or_else(|| {
                    JobError::Failed("the material has no deposit measurements".to_string())
                })?;
                let settings = CalibrationSettings::new(*objective, *range);
                let mut steps = vec![DesignStep::new(angles.clone(), spec.seeds())];
                loop {
                    let c = calibrate_blocking(&runs, &lab, settings).await?;
                    let width = c.chosen().interval_width_deg();
                    match next_step(&c, runs.len(), &design, *range) {
                        NextStep::Run(more) => {
                            let seeds = step_seeds(steps.len(), design.replicates);
                            let total = runs.len() + more.len() * design.replicates;
                            self.store.set_runs_total(&job.id, total).await?;
                            info!(
                                width_deg = width,
                                next = ?more,
                                "adaptive step"
                            );
                            runs.extend(
                                self.run_batch(job, &material, &spec, &more, seeds.clone(), live)
                                    .await?,
                            );
                            steps.push(DesignStep::new(more, seeds));
                        }
                        NextStep::Stop(reason) => {
                            self.store.set_runs_total(&job.id, runs.len()).await?;
                            info!(?reason, width_deg = width, runs = runs.len(), "design done");
                            break Some(CalibrationOutcome {
                                design: DesignReport {
                                    settings: design,
                                    runs_used: runs.len(),
                                    steps: steps.clone(),
                                    stop: reason,
                                    stop_text: reason.describe(&design, width, runs.len()),
                                },
                                calibration: c,
                            });
                        }
                    }
                }
            }
            _ => None,
        };
        let mut summary = JobSummary::new(spec.kind(), &runs, calibration);
        summary.engine = Some(engine);
        summary.superseded_runs = superseded;
        Ok(summary)
    }

    /// Runs every (friction, seed) of `frictions` x `seeds` that is not stored yet, `workers`
    /// at a time, storing each as it finishes; returns the batch's runs.
    async fn run_batch(
        &self,
        job: &JobRow,
        material: &Arc<Material>,
        spec: &JobSpec,
        frictions: &[f64],
        seeds: std::ops::RangeInclusive<u64>,
        live: &LiveJob,
    ) -> Result<Vec<RunRow>, JobError> {
        let wanted: Vec<(f64, u64)> = frictions
            .iter()
            .flat_map(|&phi| seeds.clone().map(move |s| (phi, s)))
            .collect();
        let is_wanted = |r: &RunRow| wanted.contains(&(r.friction_deg, r.seed));
        let stored = self.store.runs(&job.id).await?;
        if let Some(f) = stored.iter().find(|r| r.status == "failed") {
            return Err(JobError::Failed(failure_text(
                f.friction_deg,
                f.seed,
                f.error.as_deref(),
            )));
        }
        let mut pending: VecDeque<(f64, u64)> = wanted
            .iter()
            .copied()
            .filter(|&(phi, s)| !stored.iter().any(|r| r.friction_deg == phi && r.seed == s))
            .collect();
        let (tx, mut rx) = mpsc::unbounded_channel();
        let mut in_flight = 0;
        let mut failure: Option<String> = None;
        loop {
            while failure.is_none()
                && !live.cancel.load(Ordering::Relaxed)
                && in_flight < self.workers
            {
                let Some((phi, seed)) = pending.pop_front() else {
                    break;
                };
                // One thread per run while others wait; the last ones share the free cores.
                let threads = if pending.is_empty() {
                    self.workers - in_flight
                } else {
                    1
                };
                self.spawn_run(material, spec, (phi, seed), threads, live, tx.clone());
                in_flight += 1;
            }
            if in_flight == 0 {
                break;
            }
            let Some(outcome) = rx.recv().await else {
                break;
            };
            in_flight -= 1;
            if let Ok(mut r) = live.running.lock() {
                r.retain(|p| {
                    p.lock().is_ok_and(|p| {
                        (p.friction_deg, p.seed) != (outcome.friction_deg, outcome.seed)
                    })
                });
            }
            match &outcome.end {
                RunEnd::Done(result) => {
                    let row = RunRow {
                        engine: self.engine.get().cloned(),
                        ..succeeded_row(&outcome, result)
                    };
                    self.store.insert_run(&job.id, &row).await?;
                }
                RunEnd::Cancelled => {}
                RunEnd::Failed(message) => {
                    let row = RunRow {
                        friction_deg: outcome.friction_deg,
                        seed: outcome.seed,
                        status: "failed".to_string(),
                        result: None,
                        alpha1_mean_deg: None,
                        alpha2_mean_deg: None,
                        no_deposit: None,
                        mass_on_plate_kg: None,
                        spilled_mass_kg: None,
                        error: Some(message.clone()),
                        wall_s: outcome.wall_s,
                        finished_at: String::new(),
                        engine: self.engine.get().cloned(),
                        repose_version: Some(crate::VERSION.to_string()),
                    };
                    self.store.insert_run(&job.id, &row).await?;
                    if failure.is_none() {
                        failure = Some(failure_text(
                            outcome.friction_deg,
                            outcome.seed,
                            Some(message),
                        ));
                        // Stop the job's other simulations: the job has failed.
                        live.cancel.store(true, Ordering::Relaxed);
                    }
                }
            }
        }
        if let Some(f) = failure {
            return Err(JobError::Failed(f));
        }
        if live.cancel.load(Ordering::Relaxed) {
            return Err(JobError::Cancelled);
        }
        Ok(self
            .store
            .runs(&job.id)
            .await?
            .into_iter()
            .filter(is_wanted)
            .collect())
    }

    /// Starts the simulation of (friction [deg], seed) on `threads` threads of its own, or on
    /// the shared pool.
    fn spawn_run(
        &self,
        material: &Arc<Material>,
        spec: &JobSpec,
        (friction_deg, seed): (f64, u64),
        threads: usize,
        live: &LiveJob,
        tx: mpsc::UnboundedSender<Outcome>,
    ) {
        let material = material.clone();
        let inputs = TestInputs::for_material(&material, friction_deg, seed, spec.fidelity);
        let cancel = live.cancel.clone();
        let progress = Arc::new(Mutex::new(RunProgress {
            friction_deg,
            seed,
            phase: "starting".to_string(),
            simulated_s: 0.0,
        }));
        if let Ok(mut r) = live.running.lock() {
            r.push(progress.clone());
        }
        let span = info_span!("run", friction_deg, seed);
        let tx_failed = tx.clone();
        let execute = move || {
            let _enter = span.enter();
            let start = Instant::now();
            let mut report = |u: &ProgressUpdate| {
                if let Ok(mut p) = progress.lock() {
                    if p.phase != u.phase {
                        p.phase = u.phase.to_string();
                    }
                    p.simulated_s = u.simulated_s;
                }
            };
            let end = match catch_unwind(AssertUnwindSafe(|| {
                run_test(&material, &inputs, &mut report, Some(cancel))
            })) {
                Ok(Ok(result)) => RunEnd::Done(Box::new(result)),
                Ok(Err(EngineError::Cancelled { .. })) => RunEnd::Cancelled,
                Ok(Err(e)) => RunEnd::Failed(e.to_string()),
                Err(payload) => RunEnd::Failed(format!(
                    "the simulation panicked: {}",
                    panic_message(payload.as_ref())
                )),
            };
            let wall_s = start.elapsed().as_secs_f64();
            match &end {
                RunEnd::Done(r) => info!(
                    wall_s,
                    alpha1_mean_deg = r.alpha1_mean_deg,
                    alpha2_mean_deg = r.alpha2_mean_deg,
                    no_deposit = r.no_deposit,
                    "run finished"
                ),
                RunEnd::Cancelled => info!(wall_s, "run cancelled"),
                RunEnd::Failed(m) => warn!(wall_s, error = %m, "run failed"),
            }
            // The job may have gone (a database error ended it): nothing to report to then.
            let _ = tx.send(Outcome {
                friction_deg,
                seed,
                end,
                wall_s,
            });
        };
        match &self.shared {
            Some(pool) => pool.spawn(execute),
            None => {
                // The run's pool lives on a thread of its own and goes with it; without a pool
                // (the OS refused threads) the run uses rayon's global one.
                let started = std::thread::Builder::new()
                    .name(format!("repose-run-{seed}"))
                    .spawn(move || {
                        match rayon::ThreadPoolBuilder::new()
                            .num_threads(threads)
                            .thread_name(move |i| format!("repose-sim-{seed}-{i}"))
                            .build()
                        {
                            Ok(pool) => pool.install(execute),
                            Err(_) => execute(),
                        }
                    });
                if let Err(e) = started {
                    let _ = tx_failed.send(Outcome {
                        friction_deg,
                        seed,
                        end: RunEnd::Failed(format!("no thread to run on: {e}")),
                        wall_s: 0.0,
                    });
                }
            }
        }
    }
}

/// Calibrates `runs` on a blocking thread: the resamples take tens of milliseconds, too long
/// for an async one.
async fn calibrate_blocking(
    runs: &[RunRow],
    lab: &LabTarget,
    settings: CalibrationSettings,
) -> Result<Calibration, JobError> {
    let (angles, lab) = (angles(runs), lab.clone());
    tokio::task::spawn_blocking(move || calibrate(&angles, &lab, &settings))
        .await
        .map_err(|e| JobError::Failed(format!("calibration: the analysis panicked: {e}")))?
        .map_err(|e| JobError::Failed(format!("calibration: {e}")))
}

fn failure_text(friction_deg: f64, seed: u64, error: Option<&str>) -> String {
    format!(
        "the simulation at friction {friction_deg} deg, seed {seed} failed: {}",
        error.unwrap_or("no message")
    )
}

fn succeeded_row(outcome: &Outcome, result: &TestResult) -> RunRow {
    RunRow {
        friction_deg: outcome.friction_deg,
        seed: outcome.seed,
        status: "succeeded".to_string(),
        result: stored_result(result),
        alpha1_mean_deg: result.alpha1_mean_deg,
        alpha2_mean_deg: result.alpha2_mean_deg,
        no_deposit: Some(result.no_deposit),
        mass_on_plate_kg: Some(result.mass_on_plate_kg),
        spilled_mass_kg: Some(result.spilled_mass_kg),
        error: None,
        wall_s: outcome.wall_s,
        finished_at: String::new(),
        engine: None,
        repose_version: Some(crate::VERSION.to_string()),
    }
}
