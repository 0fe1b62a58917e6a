//! One simulation on rayon threads, never on a tokio one: on the worker's shared pool, or on a
//! pool of its own on a thread of its own; its end comes back through a channel. A simulation
//! is a deposit test, or a pendulum job's campaign (one unit of work, its impacts in parallel).

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::atomic::AtomicBool;
use std::sync::{Arc, Mutex};
use std::time::Instant;

use tokio::sync::oneshot;
use tracing::{Span, info, warn};

use crate::dem::EngineError;
use crate::deposit::{ProgressUpdate, TestInputs, TestResult, run_test};
use crate::material::Material;
use crate::pendulum::PendulumRun;
use crate::service::impacts::run_pendulum_job;
use crate::service::request::PendulumWork;

/// What a run simulates.
pub enum Task {
    /// A cylinder-lift test at one friction angle and seed.
    Deposit(TestInputs),
    /// A pendulum job's campaign (and calibration): it takes no cancel flag nor reports
    /// progress, so a cancelled one is found out when it is stored (and not stored).
    Pendulum(PendulumWork),
}

/// How one simulation ended.
pub enum RunEnd {
    Done(Box<TestResult>),
    Pendulum(Box<PendulumRun>),
    Cancelled,
    /// The engine failed (its guard, a panic): the same inputs would fail again.
    Failed(String),
    /// The attempt failed for its environment (the database, a thread the OS refused): it
    /// may succeed elsewhere or later.
    Transient(String),
}

/// A simulation's end and its wall time \[s\].
pub struct Outcome {
    pub end: RunEnd,
    pub wall_s: f64,
}

/// The phase and simulated time \[s\] in it of a simulation in flight, as the engine reports
/// them.
pub type Progress = Arc<Mutex<(String, f64)>>;

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "no message".to_string())
}

/// Starts the simulation of `task` on `shared`, or on `threads` threads of its own; a panic
/// is a failed run with its message, `cancel` stops a deposit test within a step.
pub fn start(
    material: Arc<Material>,
    task: Task,
    shared: Option<&Arc<rayon::ThreadPool>>,
    threads: usize,
    cancel: Arc<AtomicBool>,
    progress: Progress,
    span: Span,
) -> oneshot::Receiver<Outcome> {
    let (tx, rx) = oneshot::channel();
    let (tx, tx_failed) = {
        let tx = Arc::new(Mutex::new(Some(tx)));
        (tx.clone(), tx)
    };
    let send = |tx: &Mutex<Option<oneshot::Sender<Outcome>>>, outcome| {
        if let Some(tx) = tx.lock().ok().and_then(|mut t| t.take()) {
            // The worker may have stopped waiting (its database went): nobody to tell then.
            let _ = tx.send(outcome);
        }
    };
    let execute = move || {
        let _enter = span.enter();
        let start = Instant::now();
        let mut report = |u: &ProgressUpdate| {
            if let Ok(mut p) = progress.lock() {
                if p.0 != u.phase {
                    p.0 = u.phase.to_string();
                }
                p.1 = u.simulated_s;
            }
        };
        let end = match catch_unwind(AssertUnwindSafe(|| match &task {
            Task::Deposit(inputs) => run_test(&material, inputs, &mut report, Some(cancel))
                .map(|r| RunEnd::Done(Box::new(r))),
            Task::Pendulum(work) => {
                if let Ok(mut p) = progress.lock() {
                    p.0 = "pendulum".to_string();
                }
                run_pendulum_job(&material, work).map(|r| RunEnd::Pendulum(Box::new(r)))
            }
        })) {
            Ok(Ok(end)) => end,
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
            RunEnd::Pendulum(r) => info!(
                wall_s,
                impacts = r.campaign.impacts.len(),
                accepted = r.accepted(),
                calibrated = r.calibration.is_some(),
                "pendulum campaign finished"
            ),
            RunEnd::Cancelled => info!(wall_s, "run cancelled"),
            RunEnd::Failed(m) | RunEnd::Transient(m) => warn!(wall_s, error = %m, "run failed"),
        }
        send(&tx, Outcome { end, wall_s });
    };
    match shared {
        Some(pool) => pool.spawn(execute),
        None => {
            // The run's pool lives on a thread of its own and goes with it; without a pool
            // (the OS refused threads) the run uses rayon's global one.
            let started = std::thread::Builder::new()
                .name("repose-run".to_string())
                .spawn(move || {
                    match rayon::ThreadPoolBuilder::new()
                        .num_threads(threads)
                        .thread_name(|i| format!("repose-sim-{i}"))
                        .build()
                    {
                        Ok(pool) => pool.install(execute),
                        Err(_) => execute(),
                    }
                });
            if let Err(e) = started {
                send(
                    &tx_failed,
                    Outcome {
                        end: RunEnd::Transient(format!("no thread to run on: {e}")),
                        wall_s: 0.0,
                    },
                );
            }
        }
    }
    rx
}
