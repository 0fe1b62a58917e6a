//! A run's end, stored: a result or an engine failure written once (a failure fails its
//! job), an attempt that failed for its environment given back to the queue after a backoff,
//! and a run at its claim limit ending its job with the reason of every attempt.

use std::time::Duration;

use tracing::{info, warn};

use super::simulate::{Outcome, RunEnd};
use super::{MAX_BACKOFF, MAX_CLAIMS, STORE_PATIENCE, Worker, step};
use crate::deposit::TestResult;
use crate::service::db::{ClaimedRun, RunRow, RunStored};
use crate::service::results::stored_result;

/// The backoff after a run's `claims`-th attempt failed for its environment: 1 s, doubled
/// for each attempt, at most [`MAX_BACKOFF`].
fn retry_backoff(claims: i64) -> Duration {
    let doublings = u32::try_from(claims.saturating_sub(1).max(0))
        .unwrap_or(u32::MAX)
        .min(8);
    (Duration::from_secs(1) * 2u32.pow(doublings)).min(MAX_BACKOFF)
}

/// Why a run at its claim limit ends its job: every attempt that failed for its
/// environment, with its reason, and the others (workers that stopped before it ended).
fn exhausted_text(run: &ClaimedRun) -> String {
    let failures: Vec<&str> = run
        .failures
        .as_deref()
        .map_or(Vec::new(), |f| f.lines().collect());
    let stopped = usize::try_from(run.claims)
        .unwrap_or(0)
        .saturating_sub(failures.len());
    let mut text = format!("claimed {} times without an end:", run.claims);
    for (i, reason) in failures.iter().enumerate() {
        text.push_str(&format!(" attempt {}: {reason};", i + 1));
    }
    if stopped > 0 {
        text.push_str(&format!(
            " {stopped} taken by workers that stopped before it ended (killed, stopped, or out \
             of memory?)"
        ));
    }
    text.trim_end_matches(';').to_string()
}

impl Worker {
    /// Fails the jobs of runs at their claim limit that nobody holds ([`Store::exhausted_runs`]):
    /// a run given back by its third worker (SIGTERM) as much as one whose third lease expired.
    pub(super) async fn fail_exhausted_runs(&self) {
        let runs = match self.store.exhausted_runs(MAX_CLAIMS).await {
            Ok(runs) => runs,
            Err(e) => return warn!(error = %e, "cannot look for exhausted runs"),
        };
        for run in runs {
            self.store_failure(&run, &exhausted_text(&run), 0.0).await;
        }
    }

    /// Stores a failed run, which fails its job.
    async fn store_failure(&self, run: &ClaimedRun, message: &str, wall_s: f64) {
        let row = RunRow {
            status: "failed".to_string(),
            error: Some(message.to_string()),
            ..self.row(run, wall_s)
        };
        let job_error = step::failure_text(run.friction_deg, run.seed, Some(message));
        self.store_row(run, &row, Some(&job_error)).await;
    }

    /// Stores a run's end: its result, its engine failure (which fails the job), or an
    /// attempt failed for its environment, given back to the queue.
    pub(super) async fn store_outcome(&self, run: &ClaimedRun, outcome: Outcome) {
        match &outcome.end {
            RunEnd::Done(result) => {
                let row = self.succeeded_row(run, result, outcome.wall_s);
                self.store_row(run, &row, None).await
            }
            RunEnd::Pendulum(result) => match serde_json::to_string(result) {
                Ok(json) => {
                    let row = RunRow {
                        status: "succeeded".to_string(),
                        result: Some(json),
                        ..self.row(run, outcome.wall_s)
                    };
                    self.store_row(run, &row, None).await
                }
                Err(e) => {
                    let message = format!("the campaign cannot be written as JSON: {e}");
                    self.store_failure(run, &message, outcome.wall_s).await
                }
            },
            RunEnd::Cancelled => {}
            RunEnd::Transient(reason) => self.defer(run, reason).await,
            RunEnd::Failed(message) => self.store_failure(run, message, outcome.wall_s).await,
        }
    }

    /// Writes a run's row (`job_error`: its failure, which fails the job), retrying a
    /// database that does not answer for [`STORE_PATIENCE`]; the job's last run takes its
    /// next step.
    async fn store_row(&self, run: &ClaimedRun, row: &RunRow, job_error: Option<&str>) {
        let started = tokio::time::Instant::now();
        let mut backoff = Duration::from_millis(100);
        let stored = loop {
            match self.store.store_run(&run.job_id, row, job_error).await {
                Ok(stored) => break stored,
                Err(e) if started.elapsed() < STORE_PATIENCE => {
                    warn!(error = %e, retry_s = backoff.as_secs_f64(), "cannot store the run; retrying");
                    tokio::time::sleep(backoff).await;
                    backoff = (backoff * 2).min(MAX_BACKOFF);
                }
                Err(e) => {
                    warn!(error = %e, "the run could not be stored; it will be claimed again");
                    return;
                }
            }
        };
        match stored {
            RunStored::Stored { left: 0 } if job_error.is_none() => {
                let Some(engine) = self.engine.get() else {
                    return;
                };
                if let Err(e) = self.take_steps(&run.job_id, engine).await {
                    warn!(error = %e, "cannot take the job's next step; a sweep will");
                }
            }
            RunStored::Stored { .. } => {}
            RunStored::NotWanted => {
                info!("the run had left the queue (stored by another worker, or its job ended)")
            }
        }
    }

    fn row(&self, run: &ClaimedRun, wall_s: f64) -> RunRow {
        RunRow {
            friction_deg: run.friction_deg,
            seed: run.seed,
            status: String::new(),
            result: None,
            alpha1_mean_deg: None,
            alpha2_mean_deg: None,
            no_deposit: None,
            mass_on_plate_kg: None,
            spilled_mass_kg: None,
            error: None,
            wall_s,
            finished_at: String::new(),
            engine: self.engine.get().cloned(),
            repose_version: Some(crate::VERSION.to_string()),
            worker: Some(self.name.to_string()),
        }
    }

    fn succeeded_row(&self, run: &ClaimedRun, result: &TestResult, wall_s: f64) -> RunRow {
        RunRow {
            status: "succeeded".to_string(),
            result: stored_result(result),
            alpha1_mean_deg: result.alpha1_mean_deg,
            alpha2_mean_deg: result.alpha2_mean_deg,
            no_deposit: Some(result.no_deposit),
            mass_on_plate_kg: Some(result.mass_on_plate_kg),
            spilled_mass_kg: Some(result.spilled_mass_kg),
            ..self.row(run, wall_s)
        }
    }

    /// Gives a run whose attempt failed for its environment back to the queue after a
    /// backoff ([`Store::defer_run`](crate::service::db::Store::defer_run)); at its claim limit
    /// its job fails now with every attempt's reason. (A database that fails the deferral
    /// leaves the run to its lease, and the limit to the sweep.)
    async fn defer(&self, run: &ClaimedRun, reason: &str) {
        let backoff = retry_backoff(run.claims);
        warn!(error = %reason, claim = run.claims, retry_s = backoff.as_secs_f64(),
              "the run's attempt failed for its environment; it goes back to the queue");
        if run.claims >= MAX_CLAIMS {
            let last = run.with_failure(reason);
            return self.store_failure(&last, &exhausted_text(&last), 0.0).await;
        }
        if let Err(e) = self.store.defer_run(run, &self.name, reason, backoff).await {
            warn!(error = %e, "cannot give the run back; it waits for its lease");
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(claims: i64, failures: Option<&str>) -> ClaimedRun {
        ClaimedRun {
            job_id: "j-1".to_string(),
            friction_deg: 30.0,
            seed: 1,
            claims,
            failures: failures.map(str::to_string),
        }
    }

    /// The reason of a run at its limit lists each attempt that failed for its environment,
    /// and counts the claims whose workers stopped.
    #[test]
    fn an_exhausted_run_lists_every_attempt() {
        assert_eq!(
            exhausted_text(&run(3, Some("database: gone\nno thread to run on"))),
            "claimed 3 times without an end: attempt 1: database: gone; attempt 2: no thread \
             to run on; 1 taken by workers that stopped before it ended (killed, stopped, or out \
             of memory?)"
        );
        assert_eq!(
            exhausted_text(&run(3, Some("a\nb\nc"))),
            "claimed 3 times without an end: attempt 1: a; attempt 2: b; attempt 3: c"
        );
        assert!(exhausted_text(&run(3, None)).contains("3 taken by workers that stopped"));
    }

    /// Backoffs double from 1 s and stop at the cap, whatever the claim count.
    #[test]
    fn retry_backoff_doubles_to_its_cap() {
        let secs: Vec<u64> = [1, 2, 3, 4, 5, i64::MAX, 0, -1]
            .map(|c| retry_backoff(c).as_secs())
            .to_vec();
        assert_eq!(secs, [1, 2, 4, 8, 10, 10, 1, 1]);
    }
}
