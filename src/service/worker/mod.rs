//! The worker: claims runs (one friction angle and seed of a job) from the database's queue,
//! simulates each on rayon threads (never on a tokio one), and stores it the moment it
//! finishes; any number of worker processes, on any hosts, share one queue. With
//! [`RunThreads::Auto`] each simulation has a pool of its own: one thread while more runs
//! wait, the free threads too when it is the last one.
//!
//! Leases: a claimed run is this process's (its `name`) until its lease expires; a heartbeat
//! renews it, with the simulation's progress, every `Worker::beat`. A run whose lease
//! expired (its worker was killed, or lost the database) is claimed again by any worker; one
//! claimed [`MAX_CLAIMS`] times without ending fails its job, so that a run that kills its
//! workers does not go round for ever. A heartbeat that finds the claim gone (the job was
//! cancelled or failed) stops the simulation.
//!
//! Failure policy: a simulation that fails (the engine's guard, a panic) is stored as a failed
//! run with its message, and fails its job at once: the engine is deterministic, so the same
//! inputs would fail again, and a sweep or calibration with a hole is not what was asked for.
//! The job's other runs leave the queue and stop wherever they are simulated. An attempt that
//! fails for its environment instead (the database, no thread to run on) goes back to the
//! queue after a backoff, and fails its job only at the claim limit, with every attempt's
//! reason (`outcome`).
//!
//! A job's design steps (its first batch of runs, each adaptive step of a calibration, its
//! summary) are taken by whichever process stores the job's last queued run (`step`).

mod inputs;
mod outcome;
mod simulate;
mod step;

use std::future::Future;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use tokio::sync::{Notify, OnceCell, OwnedSemaphorePermit, Semaphore};
use tracing::{Instrument, Span, info, info_span, warn};

use super::config::RunThreads;
use super::db::{ClaimedRun, Store};
use super::request::Plan;
use crate::deposit::{TestInputs, engine_fingerprint};
use crate::material::{self, BundledMaterial};
use inputs::{InputsError, JobCacheEntry, JobInputs};
use simulate::{Outcome, RunEnd};

/// Claims of one run after which it is failed instead of claimed again.
pub const MAX_CLAIMS: i64 = 3;

/// How long the dispatcher waits for work when the queue is empty and nobody wakes it, and
/// how often it looks for jobs due a step whatever it is doing.
const IDLE_POLL: Duration = Duration::from_secs(1);

/// A sweep this recent is not repeated when the queue turns out empty.
const JUST_SWEPT: Duration = Duration::from_millis(100);

/// Longest pause between retries at a database that does not answer.
const MAX_BACKOFF: Duration = Duration::from_secs(10);

/// How long a finished run's result is retried at a database that does not answer before it
/// is given up (the run is then claimed again after its lease and recomputed).
const STORE_PATIENCE: Duration = Duration::from_secs(600);

/// Most often a heartbeat writes a run's progress.
const MAX_BEAT: Duration = Duration::from_secs(2);

/// A simulation's cancel flag (checked by the engine every step).
type CancelFlag = Arc<AtomicBool>;

/// Executes runs.
#[derive(Clone)]
pub struct Worker {
    store: Store,
    /// This process's name in the leases and the logs (`<host>-pid<N>-<hex>`).
    name: Arc<str>,
    /// How long a claim holds without renewal.
    lease: Duration,
    /// The pool every run shares ([`RunThreads::Shared`]); `None`: a pool per run.
    shared: Option<Arc<rayon::ThreadPool>>,
    threads: usize,
    /// One permit per thread: a run holds the permits of the threads it runs on.
    permits: Arc<Semaphore>,
    /// Woken by a submission in this process.
    pub wake: Arc<Notify>,
    /// Cancel flags of the runs simulating here, by job.
    local: Arc<Mutex<Vec<(String, CancelFlag)>>>,
    /// The engine fingerprint of this build, computed when the worker starts.
    engine: Arc<OnceCell<String>>,
    /// The inputs of the last jobs this worker ran (a material check is CPU work).
    inputs: Arc<Mutex<Vec<JobCacheEntry>>>,
}

/// The host's name, for the workers' names (`HOSTNAME`, else `/etc/hostname`, else `host`).
fn host_name() -> String {
    std::env::var("HOSTNAME")
        .ok()
        .or_else(|| std::fs::read_to_string("/etc/hostname").ok())
        .map(|h| h.trim().to_string())
        .filter(|h| !h.is_empty())
        .unwrap_or_else(|| "host".to_string())
}

impl Worker {
    /// A worker running simulations on `threads` threads in all, shared among them as
    /// `run_threads` says.
    pub fn new(
        store: Store,
        threads: usize,
        run_threads: RunThreads,
        lease: Duration,
    ) -> Result<Self, rayon::ThreadPoolBuildError> {
        let threads = threads.max(1);
        let shared = match run_threads {
            RunThreads::Auto => None,
            RunThreads::Shared => Some(Arc::new(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .thread_name(|i| format!("repose-sim-{i}"))
                    .build()?,
            )),
        };
        let name = format!(
            "{}-pid{}-{:06x}",
            host_name(),
            std::process::id(),
            rand::random::<u32>() >> 8
        );
        Ok(Self {
            store,
            name: Arc::from(name),
            lease,
            shared,
            threads,
            permits: Arc::new(Semaphore::new(threads)),
            wake: Arc::new(Notify::new()),
            local: Arc::default(),
            engine: Arc::new(OnceCell::new()),
            inputs: Arc::default(),
        })
    }

    /// This process's name in the leases.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Simulation threads this worker runs in all.
    pub fn threads(&self) -> usize {
        self.threads
    }

    /// How often a claimed run's lease is renewed: a third of the lease, at most
    /// [`MAX_BEAT`] (the progress a poll shows is that fresh).
    fn beat(&self) -> Duration {
        (self.lease / 3).min(MAX_BEAT)
    }

    /// This build's engine fingerprint ([`engine_fingerprint`] of the bundled M1, whose few
    /// coarse grains make its two tiny tests 3x cheaper than M2's: 1.7 s against 5.7 s on a
    /// shared core, measured with `repose simulate` at their fidelities; once per process, on
    /// a blocking thread).
    async fn engine(&self) -> Result<String, String> {
        self.engine
            .get_or_try_init(|| async {
                tokio::task::spawn_blocking(|| {
                    match material::check(&material::bundled_json(BundledMaterial::M1)) {
                        (_, Some(m1)) => Ok(engine_fingerprint(&m1)),
                        (report, None) => {
                            Err(format!("the bundled M1 is invalid: {:?}", report.errors))
                        }
                    }
                })
                .await
                .map_err(|e| format!("the engine fingerprint panicked: {e}"))?
            })
            .await
            .cloned()
    }

    /// Stops the runs of `job` simulating in this process (its cancel through this
    /// process's API; other processes' runs stop at their next heartbeat).
    pub fn cancel_local(&self, job: &str) {
        if let Ok(local) = self.local.lock() {
            for (_, flag) in local.iter().filter(|(j, _)| j == job) {
                flag.store(true, Ordering::Relaxed);
            }
        }
    }

    /// Serves the queue until `stop` resolves, then stops the runs in hand and gives them
    /// back to the queue (another worker takes them at once), and leaves the registry.
    pub async fn serve(self, stop: impl Future<Output = ()>) -> Result<(), String> {
        let span = info_span!("worker", name = %self.name);
        async {
            let engine = self.engine().await?;
            info!(%engine, threads = self.threads, "worker started");
            tokio::select! {
                () = self.dispatch(&engine) => {}
                () = self.keep_registered(&engine) => {}
                () = stop => {}
            }
            if let Ok(local) = self.local.lock() {
                for (_, flag) in local.iter() {
                    flag.store(true, Ordering::Relaxed);
                }
            }
            match self.store.release_runs(&self.name).await {
                Ok(released) => info!(released, "worker stopped; its runs in hand are released"),
                Err(e) => warn!(error = %e, "worker stopped; its runs wait for their leases"),
            }
            // A run this process gave back at its claim limit ends its job now, not at the
            // next worker's sweep.
            self.fail_exhausted_runs().await;
            let _ = self.store.unregister_worker(&self.name).await;
            Ok(())
        }
        .instrument(span)
        .await
    }

    /// Serves the queue until job `id` is over (`repose calibrate`, tests).
    pub async fn run_until_over(self, id: &str) -> Result<(), String> {
        let store = self.store.clone();
        let over = async {
            loop {
                match store.job(id).await {
                    Ok(Some(j)) if !matches!(j.status.as_str(), "queued" | "running") => return,
                    Ok(None) => return,
                    _ => tokio::time::sleep(Duration::from_millis(50)).await,
                }
            }
        };
        self.serve(over).await
    }

    /// Keeps this process in the workers' registry (renewed every third of the lease), so
    /// that its engine's jobs are not taken for orphans.
    async fn keep_registered(&self, engine: &str) {
        loop {
            if let Err(e) = self
                .store
                .register_worker(&self.name, engine, self.threads, self.lease)
                .await
            {
                warn!(error = %e, "the worker's registration could not be renewed; retrying");
            }
            tokio::time::sleep(self.lease / 3).await;
        }
    }

    /// Claims and starts runs as threads free up, for ever; looks for jobs due a step when
    /// the queue is empty, and every [`IDLE_POLL`] in any case.
    async fn dispatch(&self, engine: &str) {
        let mut backoff = Duration::from_millis(100);
        let mut swept = tokio::time::Instant::now();
        loop {
            if swept.elapsed() >= IDLE_POLL {
                self.sweep(engine).await;
                swept = tokio::time::Instant::now();
            }
            let Ok(permit) = self.permits.clone().acquire_owned().await else {
                return;
            };
            match self
                .store
                .claim_run(&self.name, self.lease, engine, MAX_CLAIMS)
                .await
            {
                Ok(Some(run)) => {
                    backoff = Duration::from_millis(100);
                    let mut permits = vec![permit];
                    if self.shared.is_none()
                        && self.permits.available_permits() > 0
                        && let Ok(0) = self.store.claimable_runs(engine, MAX_CLAIMS).await
                    {
                        // The last run waiting: the free threads are its.
                        let free = self.permits.available_permits() as u32;
                        permits.extend(self.permits.clone().try_acquire_many_owned(free).ok());
                    }
                    let worker = self.clone();
                    tokio::spawn(worker.execute(run, permits));
                }
                Ok(None) => {
                    drop(permit);
                    // Unless the loop just swept: jobs queued meanwhile get their first step.
                    let stepped = if swept.elapsed() >= JUST_SWEPT {
                        swept = tokio::time::Instant::now();
                        self.sweep(engine).await
                    } else {
                        0
                    };
                    if stepped == 0 {
                        let _ = tokio::time::timeout(IDLE_POLL, self.wake.notified()).await;
                    }
                }
                Err(e) => {
                    drop(permit);
                    warn!(error = %e, retry_s = backoff.as_secs_f64(), "cannot claim a run; retrying");
                    tokio::time::sleep(backoff).await;
                    backoff = (backoff * 2).min(MAX_BACKOFF);
                }
            }
        }
    }

    /// Housekeeping any process may do, each step of it once whoever races: jobs of a build
    /// no worker runs any more back to the queue, runs that exhausted their claims failed,
    /// and the design steps of the jobs due one taken. Returns the steps taken.
    async fn sweep(&self, engine: &str) -> usize {
        match self.store.requeue_orphaned(engine).await {
            Ok(0) => {}
            Ok(n) => info!(
                jobs = n,
                "jobs of an engine no worker runs any more are restarted"
            ),
            Err(e) => warn!(error = %e, "cannot look for orphaned jobs"),
        }
        self.fail_exhausted_runs().await;
        let due = match self.store.jobs_due_a_step().await {
            Ok(due) => due,
            Err(e) => {
                warn!(error = %e, "cannot look for jobs due a step");
                return 0;
            }
        };
        let mut taken = 0;
        for job in due {
            match self.take_steps(&job, engine).await {
                Ok(n) => taken += n,
                Err(e) => {
                    warn!(job = %job, error = %e, "cannot take the job's step; retrying later")
                }
            }
        }
        taken
    }

    /// Simulates a claimed run on the threads of `permits`, renewing its lease, and stores its
    /// end; takes the job's next step when it was the job's last run in the queue.
    async fn execute(self, run: ClaimedRun, permits: Vec<OwnedSemaphorePermit>) {
        let span = info_span!(
            "run",
            worker = %self.name,
            job = %run.job_id,
            friction_deg = run.friction_deg,
            seed = run.seed,
            claim = run.claims
        );
        async {
            let threads = permits.iter().map(|p| p.num_permits()).sum::<usize>();
            let outcome = match self.job_inputs(&run.job_id).await {
                Ok(inputs) => self.simulate(&run, &inputs, threads).await,
                Err(e) => {
                    let end = match e {
                        InputsError::Store(e) => RunEnd::Transient(e.to_string()),
                        InputsError::Unusable(message) => RunEnd::Failed(message),
                    };
                    Some(Outcome { end, wall_s: 0.0 })
                }
            };
            drop(permits);
            self.wake.notify_one();
            if let Some(outcome) = outcome {
                self.store_outcome(&run, outcome).await;
            }
        }
        .instrument(span)
        .await
    }

    /// Runs the simulation, renewing the claim every beat; None when it could not report
    /// back.
    async fn simulate(
        &self,
        run: &ClaimedRun,
        inputs: &JobInputs,
        threads: usize,
    ) -> Option<Outcome> {
        let cancel = Arc::new(AtomicBool::new(false));
        if let Ok(mut local) = self.local.lock() {
            local.push((run.job_id.clone(), cancel.clone()));
        }
        let progress: simulate::Progress = Arc::new(Mutex::new(("starting".to_string(), 0.0)));
        let task = match &inputs.spec.plan {
            Plan::Pendulum(work) => simulate::Task::Pendulum(work.clone()),
            _ => simulate::Task::Deposit(TestInputs::for_material(
                &inputs.material,
                run.friction_deg,
                run.seed,
                inputs.spec.fidelity,
            )),
        };
        let mut done = simulate::start(
            inputs.material.clone(),
            task,
            self.shared.as_ref(),
            threads,
            cancel.clone(),
            progress.clone(),
            Span::current(),
        );
        let outcome = loop {
            tokio::select! {
                outcome = &mut done => break outcome.ok(),
                () = tokio::time::sleep(self.beat()) => {
                    let (phase, simulated_s) = progress
                        .lock()
                        .map(|p| p.clone())
                        .unwrap_or_default();
                    match self
                        .store
                        .renew_run(run, &self.name, self.lease, &phase, simulated_s)
                        .await
                    {
                        Ok(true) => {}
                        Ok(false) => {
                            if !cancel.swap(true, Ordering::Relaxed) {
                                info!("the run's claim is gone (its job was cancelled or failed, \
                                       or another worker took it); stopping");
                            }
                        }
                        Err(e) => warn!(error = %e, "cannot renew the run's lease; retrying"),
                    }
                }
            }
        };
        if let Ok(mut local) = self.local.lock() {
            local.retain(|(_, flag)| !Arc::ptr_eq(flag, &cancel));
        }
        outcome
    }
}
