//! The run queue: runs waiting or in flight, each claimed by one worker process under a
//! lease; and the registry of live worker processes.
//!
//! A claim is one `UPDATE` of the oldest claimable row, picked by a sub-`SELECT` that on
//! PostgreSQL locks it and skips rows other transactions hold (`FOR UPDATE SKIP LOCKED`), so
//! that concurrent claims never wait for each other nor take the same row; SQLite serialises
//! writers. A row is claimable when nobody holds it or its lease expired: the run of a killed
//! worker is claimed again one lease later.

use std::time::Duration;

use serde::Serialize;
use sqlx::Row;

use super::runs::insert_run;
use super::{RunRow, Store, StoreError};

/// A run a worker claimed.
#[derive(Debug, Clone, PartialEq)]
pub struct ClaimedRun {
    /// The job the run belongs to.
    pub job_id: String,
    /// Its contact friction angle \[deg\].
    pub friction_deg: f64,
    /// Its seed.
    pub seed: u64,
    /// How many times it has been claimed, this claim included.
    pub claims: i64,
    /// The reasons of its earlier attempts that failed for their environment, one a line
    /// ([`Store::defer_run`]).
    pub failures: Option<String>,
}

impl ClaimedRun {
    /// This run with `reason` added to its failures, as one line (line breaks in it become
    /// spaces).
    pub fn with_failure(&self, reason: &str) -> Self {
        let reason = reason.replace(['\n', '\r'], " ");
        let failures = match &self.failures {
            Some(earlier) => format!("{earlier}\n{reason}"),
            None => reason,
        };
        Self {
            failures: Some(failures),
            ..self.clone()
        }
    }
}

fn claimed_run(r: &sqlx::any::AnyRow) -> Result<ClaimedRun, sqlx::Error> {
    Ok(ClaimedRun {
        job_id: r.try_get("job_id")?,
        friction_deg: r.try_get("friction_deg")?,
        seed: r.try_get::<i64, _>("seed")? as u64,
        claims: r.try_get("claims")?,
        failures: r.try_get("failures")?,
    })
}

/// A run in flight, as its last heartbeat left it.
#[derive(Debug, Clone, Serialize)]
pub struct QueuedProgress {
    /// Its contact friction angle \[deg\].
    pub friction_deg: f64,
    /// Its seed.
    pub seed: u64,
    /// `starting`, `fill`, `lift` or `rest`.
    pub phase: String,
    /// Simulated time in the phase \[s\].
    pub simulated_s: f64,
    /// The worker process simulating it.
    pub worker: String,
}

/// A live worker process.
#[derive(Debug, Clone, Serialize)]
pub struct WorkerEntry {
    /// The process's name (`<host>-pid<N>-<hex>`).
    pub name: String,
    /// The engine fingerprint it computes with.
    pub engine: String,
    /// Simulation threads it runs.
    pub threads: i64,
    /// When it registered (UTC, RFC 3339).
    pub started_at: String,
    /// When its registration lapses unless renewed (UTC, RFC 3339).
    pub expires_at: String,
}

/// What storing a finished run did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RunStored {
    /// Stored; this many of the job's runs are left in the queue.
    Stored {
        /// Runs of the job still queued.
        left: i64,
    },
    /// The run had left the queue (its job was cancelled or failed, or another worker that
    /// claimed it after this one's lease expired stored it first): nothing written.
    NotWanted,
}

/// The row of a claim: its run (`$4`-`$6`) held by its owner (`$7`).
const OWN_CLAIM: &str =
    "WHERE job_id = $4 AND friction_deg = $5 AND seed = $6 AND lease_owner = $7";

/// A claimable row of an active job of `$1`'s engine, with fewer than `$2` claims, past the
/// backoff of its last failed attempt.
const CLAIMABLE: &str = "FROM run_queue q JOIN jobs j ON j.id = q.job_id \
    WHERE j.status = 'running' AND j.engine = $1 AND q.claims < $2 \
    AND (q.lease_owner IS NULL OR q.lease_expires_at < {now}) \
    AND (q.retry_after IS NULL OR q.retry_after < {now})";

impl Store {
    /// Claims the oldest job's first claimable run for `owner` for `lease`, among the jobs
    /// pinned to `engine`; a run claimed `max_claims` times already is left for
    /// [`Store::exhausted_runs`].
    pub async fn claim_run(
        &self,
        owner: &str,
        lease: Duration,
        engine: &str,
        max_claims: i64,
    ) -> Result<Option<ClaimedRun>, StoreError> {
        let sql = self.sql(&format!(
            "UPDATE run_queue SET lease_owner = $3, lease_expires_at = {later}, \
             claims = claims + 1, phase = 'starting', simulated_s = 0 \
             WHERE id = (SELECT q.id {CLAIMABLE} ORDER BY j.rowid, q.id LIMIT 1{skip}) \
             RETURNING job_id, friction_deg, seed, claims, failures",
            later = self.dialect.later("$4"),
            skip = self.dialect.skip_locked(),
        ));
        let row = sqlx::query(sql)
            .bind(engine)
            .bind(max_claims)
            .bind(owner)
            .bind(lease.as_secs_f64())
            .fetch_optional(&self.pool)
            .await?;
        Ok(row.map(|r| claimed_run(&r)).transpose()?)
    }

    /// How many runs of `engine`'s jobs could be claimed now.
    pub async fn claimable_runs(&self, engine: &str, max_claims: i64) -> Result<i64, StoreError> {
        let sql = self.sql(&format!("SELECT COUNT(*) {CLAIMABLE}"));
        Ok(sqlx::query_scalar(sql)
            .bind(engine)
            .bind(max_claims)
            .fetch_one(&self.pool)
            .await?)
    }

    /// Extends `owner`'s lease on its claimed run by `lease` from now and records the
    /// simulation's progress; false when the claim is gone (the job was cancelled or failed,
    /// or another worker took the run after the lease expired): the simulation should stop.
    pub async fn renew_run(
        &self,
        run: &ClaimedRun,
        owner: &str,
        lease: Duration,
        phase: &str,
        simulated_s: f64,
    ) -> Result<bool, StoreError> {
        let sql = self.sql(&format!(
            "UPDATE run_queue SET lease_expires_at = {}, phase = $2, simulated_s = $3 {OWN_CLAIM}",
            self.dialect.later("$1")
        ));
        let query = sqlx::query(sql)
            .bind(lease.as_secs_f64())
            .bind(phase)
            .bind(simulated_s);
        self.on_own_claim(query, run, owner).await
    }

    /// Runs `query` (its `$1`-`$3` bound) on `owner`'s claim of `run` ([`OWN_CLAIM`]'s
    /// `$4`-`$7`); false when the claim is gone.
    async fn on_own_claim<'q>(
        &self,
        query: sqlx::query::Query<'q, sqlx::Any, sqlx::any::AnyArguments>,
        run: &'q ClaimedRun,
        owner: &'q str,
    ) -> Result<bool, StoreError> {
        let done = query
            .bind(&run.job_id)
            .bind(run.friction_deg)
            .bind(run.seed as i64)
            .bind(owner)
            .execute(&self.pool)
            .await?;
        Ok(done.rows_affected() == 1)
    }

    /// Gives `owner`'s claimed runs back to the queue at once (a worker shutting down), so
    /// that another worker takes them without waiting for the lease; returns how many.
    pub async fn release_runs(&self, owner: &str) -> Result<u64, StoreError> {
        let done = sqlx::query(
            "UPDATE run_queue SET lease_owner = NULL, lease_expires_at = NULL \
             WHERE lease_owner = $1",
        )
        .bind(owner)
        .execute(&self.pool)
        .await?;
        Ok(done.rows_affected())
    }

    /// Gives `owner`'s claim of `run` back after an attempt that failed for its environment
    /// (not the engine's fault: the same inputs may well succeed): the run is claimable again
    /// `backoff` from now, `reason` is appended to its failures, and its claim stays counted,
    /// so that at the claim limit its job fails with every reason listed. False when the
    /// claim is gone.
    pub async fn defer_run(
        &self,
        run: &ClaimedRun,
        owner: &str,
        reason: &str,
        backoff: Duration,
    ) -> Result<bool, StoreError> {
        let failures = run.with_failure(reason).failures;
        let sql = self.sql(&format!(
            "UPDATE run_queue SET lease_owner = NULL, lease_expires_at = NULL, \
             retry_after = {}, failures = $2, phase = $3 {OWN_CLAIM}",
            self.dialect.later("$1")
        ));
        let query = sqlx::query(sql)
            .bind(backoff.as_secs_f64())
            .bind(failures)
            .bind("waiting");
        self.on_own_claim(query, run, owner).await
    }

    /// Stores a finished run, in one transaction with its leaving the queue, so that it is
    /// written once whoever finishes it: only the process that removes the queue's row
    /// writes (the unique key of `runs` backs this up). A failed run fails its job at once
    /// (with `job_error`) and empties the job's queue, which stops the job's other runs
    /// wherever they are simulated.
    pub async fn store_run(
        &self,
        job_id: &str,
        run: &RunRow,
        job_error: Option<&str>,
    ) -> Result<RunStored, StoreError> {
        let mut tx = self.pool.begin().await?;
        let taken = sqlx::query(
            "DELETE FROM run_queue WHERE job_id = $1 AND friction_deg = $2 AND seed = $3",
        )
        .bind(job_id)
        .bind(run.friction_deg)
        .bind(run.seed as i64)
        .execute(&mut *tx)
        .await?;
        if taken.rows_affected() != 1 {
            tx.rollback().await?;
            return Ok(RunStored::NotWanted);
        }
        insert_run(&mut tx, job_id, run).await?;
        if let Some(error) = job_error {
            let sql = self.sql(
                "UPDATE jobs SET status = 'failed', error = $1, finished_at = {now} \
                 WHERE id = $2 AND status = 'running'",
            );
            sqlx::query(sql)
                .bind(error)
                .bind(job_id)
                .execute(&mut *tx)
                .await?;
            sqlx::query("DELETE FROM run_queue WHERE job_id = $1")
                .bind(job_id)
                .execute(&mut *tx)
                .await?;
        }
        let left: i64 = sqlx::query_scalar("SELECT COUNT(*) FROM run_queue WHERE job_id = $1")
            .bind(job_id)
            .fetch_one(&mut *tx)
            .await?;
        tx.commit().await?;
        Ok(RunStored::Stored { left })
    }

    /// Runs claimed `max_claims` times that nobody holds any more, their last lease expired
    /// or given back: every worker that took them stopped before they ended (killed, stopped,
    /// out of memory), and they are not claimed again, so each must end its job.
    pub async fn exhausted_runs(&self, max_claims: i64) -> Result<Vec<ClaimedRun>, StoreError> {
        let sql = self.sql(
            "SELECT job_id, friction_deg, seed, claims, failures FROM run_queue \
             WHERE claims >= $1 AND (lease_owner IS NULL OR lease_expires_at < {now})",
        );
        let rows = sqlx::query(sql)
            .bind(max_claims)
            .fetch_all(&self.pool)
            .await?;
        Ok(rows
            .iter()
            .map(claimed_run)
            .collect::<Result<_, sqlx::Error>>()?)
    }

    /// The job's runs in flight under a live lease, with their last reported progress.
    pub async fn runs_in_flight(&self, job_id: &str) -> Result<Vec<QueuedProgress>, StoreError> {
        let sql = self.sql(
            "SELECT friction_deg, seed, phase, simulated_s, lease_owner FROM run_queue \
             WHERE job_id = $1 AND lease_owner IS NOT NULL AND lease_expires_at >= {now} \
             ORDER BY friction_deg, seed",
        );
        let rows = sqlx::query(sql).bind(job_id).fetch_all(&self.pool).await?;
        Ok(rows
            .iter()
            .map(|r| {
                Ok(QueuedProgress {
                    friction_deg: r.try_get("friction_deg")?,
                    seed: r.try_get::<i64, _>("seed")? as u64,
                    phase: r.try_get::<Option<String>, _>("phase")?.unwrap_or_default(),
                    simulated_s: r.try_get::<Option<f64>, _>("simulated_s")?.unwrap_or(0.0),
                    worker: r.try_get("lease_owner")?,
                })
            })
            .collect::<Result<_, sqlx::Error>>()?)
    }

    /// Records (or renews) a live worker process: its name, engine and threads, until `lease`
    /// from now.
    pub async fn register_worker(
        &self,
        name: &str,
        engine: &str,
        threads: usize,
        lease: Duration,
    ) -> Result<(), StoreError> {
        let sql = self.sql(&format!(
            "INSERT INTO workers (name, engine, threads, expires_at) VALUES ($1, $2, $3, {}) \
             ON CONFLICT (name) DO UPDATE SET expires_at = excluded.expires_at",
            self.dialect.later("$4")
        ));
        sqlx::query(sql)
            .bind(name)
            .bind(engine)
            .bind(threads as i64)
            .bind(lease.as_secs_f64())
            .execute(&self.pool)
            .await?;
        Ok(())
    }

    /// Removes a worker that stops, and the entries of workers gone for a day.
    pub async fn unregister_worker(&self, name: &str) -> Result<(), StoreError> {
        sqlx::query("DELETE FROM workers WHERE name = $1")
            .bind(name)
            .execute(&self.pool)
            .await?;
        let sql = self.sql(&format!(
            "DELETE FROM workers WHERE expires_at < {}",
            self.dialect.later("-86400")
        ));
        sqlx::query(sql).execute(&self.pool).await?;
        Ok(())
    }

    /// The live workers, oldest first.
    pub async fn live_workers(&self) -> Result<Vec<WorkerEntry>, StoreError> {
        let sql = self.sql(
            "SELECT name, engine, threads, started_at, expires_at FROM workers \
             WHERE expires_at >= {now} ORDER BY started_at, name",
        );
        let rows = sqlx::query(sql).fetch_all(&self.pool).await?;
        Ok(rows
            .iter()
            .map(|r| {
                Ok(WorkerEntry {
                    name: r.try_get("name")?,
                    engine: r.try_get("engine")?,
                    threads: r.try_get("threads")?,
                    started_at: r.try_get("started_at")?,
                    expires_at: r.try_get("expires_at")?,
                })
            })
            .collect::<Result<_, sqlx::Error>>()?)
    }

    /// Threads of the live workers in all (what runs at once, for a job's ETA).
    pub async fn live_threads(&self) -> Result<i64, StoreError> {
        let sql = self.sql("SELECT CAST(COALESCE(SUM(threads), 0) AS BIGINT) FROM workers WHERE expires_at >= {now}");
        Ok(sqlx::query_scalar(sql).fetch_one(&self.pool).await?)
    }
}
