//! Jobs: queueing, listing, cancelling, and committing a job's design steps.

use sqlx::Row;

use super::{JOB_COLUMNS, JobRow, Store, StoreError, job_row};

/// A design step to commit ([`Store::commit_step`]): the job's steps so far with the new one,
/// and either the runs it queues or the job's end.
#[derive(Debug, Clone)]
pub struct StepCommit<'a> {
    /// The step count the job must still have (the one the step was computed from).
    pub from_step: i64,
    /// `[DesignStep]` as JSON, the new step included.
    pub design: &'a str,
    /// Runs the job plans in all, after this step.
    pub runs_total: usize,
    /// The engine fingerprint the job is pinned to.
    pub engine: &'a str,
    /// The process taking the step.
    pub owner: &'a str,
    /// (friction \[deg\], seed) of the runs to queue.
    pub queue: &'a [(f64, u64)],
    /// `Some((status, error, summary))` ends the job instead: succeeded or failed.
    pub end: Option<(&'a str, Option<&'a str>, Option<&'a str>)>,
}

impl Store {
    /// Queues a job unless `max_unfinished` jobs are queued or running already: the count and
    /// the insert in one statement, in a transaction that PostgreSQL serialises with every
    /// other submission's (an advisory lock: under READ COMMITTED two submissions could both
    /// count the last place free), SQLite by its single writer. Returns false when the backlog
    /// is full.
    pub async fn insert_job(
        &self,
        id: &str,
        material_id: &str,
        kind: &str,
        request: &str,
        runs_total: usize,
        max_unfinished: usize,
    ) -> Result<bool, StoreError> {
        let mut tx = self.pool.begin().await?;
        if let Some(lock) = self.dialect.serialise_backlog() {
            sqlx::query(lock).execute(&mut *tx).await?;
        }
        let done = sqlx::query(
            "INSERT INTO jobs (id, material_id, kind, request, status, runs_total) \
             SELECT $1, $2, $3, $4, 'queued', $5 \
             WHERE (SELECT COUNT(*) FROM jobs WHERE status IN ('queued', 'running')) < $6",
        )
        .bind(id)
        .bind(material_id)
        .bind(kind)
        .bind(request)
        .bind(i64::try_from(runs_total).unwrap_or(i64::MAX))
        .bind(i64::try_from(max_unfinished).unwrap_or(i64::MAX))
        .execute(&mut *tx)
        .await?;
        tx.commit().await?;
        Ok(done.rows_affected() == 1)
    }

    /// The job of `id`, or None.
    pub async fn job(&self, id: &str) -> Result<Option<JobRow>, StoreError> {
        let sql = sqlx::AssertSqlSafe(format!("SELECT {JOB_COLUMNS} FROM jobs WHERE id = $1"));
        let row = sqlx::query(sql).bind(id).fetch_optional(&self.pool).await?;
        Ok(row.map(|r| job_row(&r)).transpose()?)
    }

    /// A page of jobs in submission order, optionally of one status, and how many match.
    pub async fn jobs(
        &self,
        status: Option<&str>,
        limit: i64,
        offset: i64,
    ) -> Result<(Vec<JobRow>, i64), StoreError> {
        // An empty status matches every job (`$1 IS NULL` leaves PostgreSQL the parameter's
        // type to guess).
        let status = status.unwrap_or("");
        let sql = sqlx::AssertSqlSafe(format!(
            "SELECT {JOB_COLUMNS} FROM jobs WHERE ($1 = '' OR status = $1) \
             ORDER BY rowid LIMIT $2 OFFSET $3"
        ));
        let rows = sqlx::query(sql)
            .bind(status)
            .bind(limit)
            .bind(offset)
            .fetch_all(&self.pool)
            .await?;
        let total: i64 =
            sqlx::query_scalar("SELECT COUNT(*) FROM jobs WHERE ($1 = '' OR status = $1)")
                .bind(status)
                .fetch_one(&self.pool)
                .await?;
        Ok((rows.iter().map(job_row).collect::<Result<_, _>>()?, total))
    }

    /// Cancels a job that is queued or running, in one transaction: the job is `cancelled` at
    /// once (its finished runs stay) and its runs leave the queue, so that the workers
    /// simulating them find their claims gone at their next heartbeat and stop. False when
    /// the job is neither.
    pub async fn cancel(&self, id: &str) -> Result<bool, StoreError> {
        let mut tx = self.pool.begin().await?;
        let sql = self.sql(
            "UPDATE jobs SET status = 'cancelled', cancel_requested = 1, finished_at = {now} \
             WHERE id = $1 AND status IN ('queued', 'running')",
        );
        let done = sqlx::query(sql).bind(id).execute(&mut *tx).await?;
        sqlx::query("DELETE FROM run_queue WHERE job_id = $1")
            .bind(id)
            .execute(&mut *tx)
            .await?;
        tx.commit().await?;
        Ok(done.rows_affected() == 1)
    }

    /// Jobs due a design step, oldest first: queued ones (their first), and running ones with
    /// no run left in the queue (the process that stored their last run takes the step at
    /// once; this finds the ones it could not, because it died or lost the database).
    pub async fn jobs_due_a_step(&self) -> Result<Vec<String>, StoreError> {
        let rows = sqlx::query(
            "SELECT id FROM jobs WHERE status = 'queued' OR (status = 'running' AND NOT EXISTS \
             (SELECT 1 FROM run_queue q WHERE q.job_id = jobs.id)) ORDER BY rowid",
        )
        .fetch_all(&self.pool)
        .await?;
        Ok(rows
            .iter()
            .map(|r| r.try_get("id"))
            .collect::<Result<_, _>>()?)
    }

    /// Commits a design step, exactly once across processes: in one transaction, the job's
    /// step count moves on only if it is still `from_step` and the job is queued or running
    /// (another process that took the same step first makes it a no-op), with the runs the step
    /// queues or the job's end. False when the step was not this process's to take.
    pub async fn commit_step(&self, id: &str, step: &StepCommit<'_>) -> Result<bool, StoreError> {
        let (status, error, summary) = step.end.unwrap_or(("running", None, None));
        let mut tx = self.pool.begin().await?;
        let sql = self.sql(
            "UPDATE jobs SET step = step + 1, design = $1, runs_total = $2, engine = $3, \
             lease_owner = $4, status = $5, error = $6, summary = $7, \
             started_at = COALESCE(started_at, {now}), \
             finished_at = CASE WHEN $5 = 'running' THEN NULL ELSE {now} END \
             WHERE id = $8 AND step = $9 AND status IN ('queued', 'running')",
        );
        let done = sqlx::query(sql)
            .bind(step.design)
            .bind(step.runs_total as i64)
            .bind(step.engine)
            .bind(step.owner)
            .bind(status)
            .bind(error)
            .bind(summary)
            .bind(id)
            .bind(step.from_step)
            .execute(&mut *tx)
            .await?;
        if done.rows_affected() != 1 {
            tx.rollback().await?;
            return Ok(false);
        }
        // A run stored since the step was worked out (its row left the queue as it was
        // written) is not queued again.
        for &(friction_deg, seed) in step.queue {
            sqlx::query(
                "INSERT INTO run_queue (job_id, friction_deg, seed) SELECT $1, $2, $3 \
                 WHERE NOT EXISTS (SELECT 1 FROM runs r WHERE r.job_id = $1 \
                 AND r.friction_deg = $2 AND r.seed = $3) \
                 ON CONFLICT (job_id, friction_deg, seed) DO NOTHING",
            )
            .bind(id)
            .bind(friction_deg)
            .bind(seed as i64)
            .execute(&mut *tx)
            .await?;
        }
        tx.commit().await?;
        Ok(true)
    }

    /// Jobs pinned to an engine that no live worker runs (every process of that build has
    /// stopped: the service was upgraded mid-job) go back to the queue, so that a worker of
    /// this build (`engine`) takes their first step again: it recomputes the old engine's runs
    /// instead of mixing two engines. Returns how many.
    pub async fn requeue_orphaned(&self, engine: &str) -> Result<u64, StoreError> {
        let mut tx = self.pool.begin().await?;
        let sql = self.sql(
            "UPDATE jobs SET status = 'queued', step = 0 WHERE status = 'running' \
             AND (engine IS NULL OR engine != $1) AND NOT EXISTS (SELECT 1 FROM workers w \
             WHERE w.engine = jobs.engine AND w.expires_at >= {now})",
        );
        let requeued = sqlx::query(sql)
            .bind(engine)
            .execute(&mut *tx)
            .await?
            .rows_affected();
        if requeued > 0 {
            sqlx::query(
                "DELETE FROM run_queue WHERE job_id IN \
                 (SELECT id FROM jobs WHERE status = 'queued')",
            )
            .execute(&mut *tx)
            .await?;
        }
        tx.commit().await?;
        Ok(requeued)
    }
}
