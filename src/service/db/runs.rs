//! Finished simulations: one row per (job, friction, seed), written once.

use sqlx::{Any, Row, Transaction};

use super::{RUN_COLUMNS, RunRow, Store, StoreError, run_row};

/// Recounts a job's stored runs (`$1` the job).
pub(super) const COUNT_RUNS: &str =
    "UPDATE jobs SET runs_done = (SELECT COUNT(*) FROM runs WHERE job_id = $1) WHERE id = $1";

/// Writes `run` unless one is stored under the same (job, friction, seed): the unique key
/// keeps the first; returns whether this one was written.
pub(super) async fn insert_run(
    tx: &mut Transaction<'_, Any>,
    job_id: &str,
    run: &RunRow,
) -> Result<bool, StoreError> {
    let done = sqlx::query(
        "INSERT INTO runs (job_id, friction_deg, seed, status, result, alpha1_mean_deg, \
         alpha2_mean_deg, no_deposit, mass_on_plate_kg, spilled_mass_kg, error, wall_s, \
         engine, repose_version, worker) \
         VALUES ($1, $2, $3, $4, $5, $6, $7, $8, $9, $10, $11, $12, $13, $14, $15) \
         ON CONFLICT (job_id, friction_deg, seed) DO NOTHING",
    )
    .bind(job_id)
    .bind(run.friction_deg)
    .bind(run.seed as i64)
    .bind(&run.status)
    .bind(&run.result)
    .bind(run.alpha1_mean_deg)
    .bind(run.alpha2_mean_deg)
    .bind(run.no_deposit.map(i64::from))
    .bind(run.mass_on_plate_kg)
    .bind(run.spilled_mass_kg)
    .bind(&run.error)
    .bind(run.wall_s)
    .bind(&run.engine)
    .bind(&run.repose_version)
    .bind(&run.worker)
    .execute(&mut **tx)
    .await?;
    sqlx::query(COUNT_RUNS)
        .bind(job_id)
        .execute(&mut **tx)
        .await?;
    Ok(done.rows_affected() == 1)
}

impl Store {
    /// Stores a finished simulation outside the queue (a test's stale run) and counts it; a run
    /// already stored under the same (job, friction, seed) is kept as it is.
    pub async fn insert_run(&self, job_id: &str, run: &RunRow) -> Result<(), StoreError> {
        let mut tx = self.pool.begin().await?;
        insert_run(&mut tx, job_id, run).await?;
        tx.commit().await?;
        Ok(())
    }
    /// The status and wall time \[s\] of each stored run of a job, without the results (what a
    /// poll of the job needs: its progress and ETA).
    pub async fn run_times(&self, job_id: &str) -> Result<Vec<(String, f64)>, StoreError> {
        let rows = sqlx::query("SELECT status, wall_s FROM runs WHERE job_id = $1")
            .bind(job_id)
            .fetch_all(&self.pool)
            .await?;
        Ok(rows
            .iter()
            .map(|r| Ok((r.try_get("status")?, r.try_get("wall_s")?)))
            .collect::<Result<_, sqlx::Error>>()?)
    }

    /// The job's runs ordered by friction angle, then seed.
    pub async fn runs(&self, job_id: &str) -> Result<Vec<RunRow>, StoreError> {
        let sql = sqlx::AssertSqlSafe(format!(
            "SELECT {RUN_COLUMNS} FROM runs WHERE job_id = $1 ORDER BY friction_deg, seed"
        ));
        let rows = sqlx::query(sql).bind(job_id).fetch_all(&self.pool).await?;
        Ok(rows.iter().map(run_row).collect::<Result<_, _>>()?)
    }

    /// The job's run at `friction_deg` and `seed`, if stored.
    pub async fn run(
        &self,
        job_id: &str,
        friction_deg: f64,
        seed: u64,
    ) -> Result<Option<RunRow>, StoreError> {
        let sql = sqlx::AssertSqlSafe(format!(
            "SELECT {RUN_COLUMNS} FROM runs WHERE job_id = $1 AND friction_deg = $2 AND seed = $3"
        ));
        let row = sqlx::query(sql)
            .bind(job_id)
            .bind(friction_deg)
            .bind(seed as i64)
            .fetch_optional(&self.pool)
            .await?;
        Ok(row.as_ref().map(run_row).transpose()?)
    }

    /// Moves the job's runs computed by another engine than `engine` (or by an unrecorded
    /// one) to `superseded_runs`, so that they are recomputed and never mixed with this
    /// engine's; returns how many moved.
    pub async fn supersede_runs(&self, job_id: &str, engine: &str) -> Result<u64, StoreError> {
        let mut tx = self.pool.begin().await?;
        let sql = self.sql(&format!(
            "INSERT INTO superseded_runs (job_id, {RUN_COLUMNS}, superseded_at) \
             SELECT job_id, {RUN_COLUMNS}, {{now}} \
             FROM runs WHERE job_id = $1 AND (engine IS NULL OR engine != $2)"
        ));
        sqlx::query(sql)
            .bind(job_id)
            .bind(engine)
            .execute(&mut *tx)
            .await?;
        let moved =
            sqlx::query("DELETE FROM runs WHERE job_id = $1 AND (engine IS NULL OR engine != $2)")
                .bind(job_id)
                .bind(engine)
                .execute(&mut *tx)
                .await?
                .rows_affected();
        sqlx::query(COUNT_RUNS)
            .bind(job_id)
            .execute(&mut *tx)
            .await?;
        tx.commit().await?;
        Ok(moved)
    }

    /// How many of the job's runs were superseded (computed by another engine and
    /// recomputed).
    pub async fn superseded_count(&self, job_id: &str) -> Result<u64, StoreError> {
        let n: i64 = sqlx::query_scalar("SELECT COUNT(*) FROM superseded_runs WHERE job_id = $1")
            .bind(job_id)
            .fetch_one(&self.pool)
            .await?;
        Ok(n as u64)
    }
}
