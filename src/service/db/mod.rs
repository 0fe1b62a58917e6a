//! The store: materials, jobs and runs, in SQLite (one machine) or PostgreSQL (many hosts),
//! through sqlx's `Any` driver: one set of queries (`$N` parameters, which both take), with the
//! few expressions the two spell differently (the clock) from `Dialect`, and a migration
//! folder for each (`migrations/sqlite`, `migrations/postgres`). Every write is one statement
//! or one short transaction; nothing is held open across a simulation. Timestamps are UTC RFC
//! 3339 text with milliseconds in both, read from the database's clock, so that the hosts'
//! clocks never meet in a lease.
//!
//! Submodules by table: `jobs` (the jobs and their design steps), `runs` (finished
//! simulations), `queue` (the runs waiting or in flight, and the worker processes).

mod jobs;
mod queue;
mod runs;

pub use jobs::StepCommit;
pub use queue::{ClaimedRun, QueuedProgress, RunStored, WorkerEntry};

use serde::Serialize;
use sqlx::AnyPool;
use sqlx::Row;
use sqlx::any::{AnyPoolOptions, AnyRow};

use super::config::Database;

/// Connections a process's pool opens at most, unless told otherwise (`--db-connections`).
pub const DEFAULT_DB_CONNECTIONS: u32 = 8;

/// How long a SQLite connection waits for another writer's lock before failing [ms].
const BUSY_TIMEOUT_MS: u32 = 10_000;

/// The SQL the two databases spell differently.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Dialect {
    Sqlite,
    Postgres,
}

impl Dialect {
    /// The current time as stored timestamps spell it.
    fn now(self) -> &'static str {
        match self {
            Self::Sqlite => "strftime('%Y-%m-%dT%H:%M:%fZ', 'now')",
            Self::Postgres => {
                r#"to_char(clock_timestamp() AT TIME ZONE 'UTC', 'YYYY-MM-DD"T"HH24:MI:SS.MS"Z"')"#
            }
        }
    }

    /// The time `seconds` (an SQL expression, a number) from now, spelled as [`Dialect::now`].
    fn later(self, seconds: &str) -> String {
        match self {
            Self::Sqlite => {
                format!("strftime('%Y-%m-%dT%H:%M:%fZ', 'now', ({seconds}) || ' seconds')")
            }
            Self::Postgres => format!(
                r#"to_char((clock_timestamp() + ({seconds}) * interval '1 second') AT TIME ZONE 'UTC', 'YYYY-MM-DD"T"HH24:MI:SS.MS"Z"')"#
            ),
        }
    }

    /// What a claim's `SELECT` appends to lock the row it picks and skip rows other
    /// transactions hold (PostgreSQL); SQLite serialises writers and needs nothing.
    /// A statement that serialises the transaction it runs in with every other one running
    /// it (PostgreSQL: an advisory lock held to the commit), before a count that must not
    /// change until an insert; SQLite serialises writers already, and needs none.
    fn serialise_backlog(self) -> Option<&'static str> {
        match self {
            Self::Sqlite => None,
            Self::Postgres => Some("SELECT pg_advisory_xact_lock(7265706)"),
        }
    }

    fn skip_locked(self) -> &'static str {
        match self {
            Self::Sqlite => "",
            Self::Postgres => " FOR UPDATE OF q SKIP LOCKED",
        }
    }
}

#[derive(Debug, thiserror::Error)]
/// Why a store operation failed.
pub enum StoreError {
    #[error("database: {0}")]
    /// The database refused a query or the connection failed.
    Sql(#[from] sqlx::Error),
    #[error("database migration: {0}")]
    /// The schema migration at open failed.
    Migrate(#[from] sqlx::migrate::MigrateError),
    #[error("stored JSON of {what} is unreadable: {message}")]
    /// A stored JSON column does not parse.
    Corrupt {
        /// Which row and column.
        what: String,
        /// The parser's message.
        message: String,
    },
}

/// A stored material.
#[derive(Debug, Clone, Serialize)]
pub struct MaterialRow {
    /// The material's id (assigned at registration).
    pub id: String,
    /// The material's name, as submitted.
    pub name: String,
    #[serde(skip)]
    /// The submitted material as JSON.
    pub json: String,
    /// When it was stored (UTC, RFC 3339).
    pub created_at: String,
    /// The materials check's report as JSON, stored at registration (None for materials
    /// stored before it was kept, and in lists).
    #[serde(skip)]
    pub report: Option<String>,
}

/// A stored job.
#[derive(Debug, Clone)]
pub struct JobRow {
    /// The job's id.
    pub id: String,
    /// The material it simulates ([`MaterialRow::id`]).
    pub material_id: String,
    /// `sweep`, `calibration` or `pendulum`.
    pub kind: String,
    /// The request as submitted (`JobRequest`), as JSON.
    pub request: String,
    /// One of [`STATUSES`].
    pub status: String,
    /// Why it failed, when it did.
    pub error: Option<String>,
    /// A cancellation was asked for.
    pub cancel_requested: bool,
    /// Runs (friction angle and seed) the job plans in all.
    pub runs_total: i64,
    /// Runs finished so far.
    pub runs_done: i64,
    /// The `JobSummary` as JSON, once the job has succeeded.
    pub summary: Option<String>,
    /// When it was submitted (UTC, RFC 3339, the database's clock).
    pub created_at: String,
    /// When its first run was claimed.
    pub started_at: Option<String>,
    /// When it ended (succeeded, failed or cancelled).
    pub finished_at: Option<String>,
    /// The worker process that took the job's last design step.
    pub lease_owner: Option<String>,
    /// Design steps committed (0: not started).
    pub step: i64,
    /// Those steps, as JSON (`[DesignStep]`).
    pub design: Option<String>,
    /// The engine fingerprint the job is pinned to (set by its first step).
    pub engine: Option<String>,
}

/// A finished simulation as stored.
#[derive(Debug, Clone, PartialEq)]
pub struct RunRow {
    /// The contact friction angle simulated \[deg\].
    pub friction_deg: f64,
    /// The seed of the random packing.
    pub seed: u64,
    /// `succeeded` or `failed`.
    pub status: String,
    /// The `TestResult` as JSON, when it succeeded.
    pub result: Option<String>,
    /// Mean alpha1 of the deposit \[deg\]; None when it failed or left no deposit.
    pub alpha1_mean_deg: Option<f64>,
    /// Mean alpha2 of the deposit \[deg\]; None when it failed or left no deposit.
    pub alpha2_mean_deg: Option<f64>,
    /// The run left no deposit to measure; None when it failed.
    pub no_deposit: Option<bool>,
    /// Mass left on the plate \[kg\].
    pub mass_on_plate_kg: Option<f64>,
    /// Mass that fell off the plate \[kg\].
    pub spilled_mass_kg: Option<f64>,
    /// Why the run failed, when it did.
    pub error: Option<String>,
    /// Wall time of the simulation \[s\].
    pub wall_s: f64,
    /// Set by the database when the row is written.
    pub finished_at: String,
    /// The engine fingerprint and repose version that computed it (None for runs stored
    /// before they were recorded).
    pub engine: Option<String>,
    /// The repose version that computed it ([`crate::VERSION`]).
    pub repose_version: Option<String>,
    /// The worker process that computed it (None for runs stored before this was recorded).
    pub worker: Option<String>,
}

/// Job statuses; the last three are final.
pub const STATUSES: [&str; 5] = ["queued", "running", "succeeded", "failed", "cancelled"];

#[derive(Debug, Clone)]
/// The store: a pool of connections to SQLite or PostgreSQL, and its dialect.
pub struct Store {
    pool: AnyPool,
    dialect: Dialect,
}

fn job_row(r: &AnyRow) -> Result<JobRow, sqlx::Error> {
    Ok(JobRow {
        id: r.try_get("id")?,
        material_id: r.try_get("material_id")?,
        kind: r.try_get("kind")?,
        request: r.try_get("request")?,
        status: r.try_get("status")?,
        error: r.try_get("error")?,
        cancel_requested: r.try_get::<i64, _>("cancel_requested")? != 0,
        runs_total: r.try_get("runs_total")?,
        runs_done: r.try_get("runs_done")?,
        summary: r.try_get("summary")?,
        created_at: r.try_get("created_at")?,
        started_at: r.try_get("started_at")?,
        finished_at: r.try_get("finished_at")?,
        lease_owner: r.try_get("lease_owner")?,
        step: r.try_get("step")?,
        design: r.try_get("design")?,
        engine: r.try_get("engine")?,
    })
}

fn run_row(r: &AnyRow) -> Result<RunRow, sqlx::Error> {
    Ok(RunRow {
        friction_deg: r.try_get("friction_deg")?,
        seed: r.try_get::<i64, _>("seed")? as u64,
        status: r.try_get("status")?,
        result: r.try_get("result")?,
        alpha1_mean_deg: r.try_get("alpha1_mean_deg")?,
        alpha2_mean_deg: r.try_get("alpha2_mean_deg")?,
        no_deposit: r.try_get::<Option<i64>, _>("no_deposit")?.map(|v| v != 0),
        mass_on_plate_kg: r.try_get("mass_on_plate_kg")?,
        spilled_mass_kg: r.try_get("spilled_mass_kg")?,
        error: r.try_get("error")?,
        wall_s: r.try_get("wall_s")?,
        finished_at: r.try_get("finished_at")?,
        engine: r.try_get("engine")?,
        repose_version: r.try_get("repose_version")?,
        worker: r.try_get("worker")?,
    })
}

const RUN_COLUMNS: &str = "friction_deg, seed, status, result, alpha1_mean_deg, \
    alpha2_mean_deg, no_deposit, mass_on_plate_kg, spilled_mass_kg, error, wall_s, finished_at, \
    engine, repose_version, worker";

const JOB_COLUMNS: &str = "id, material_id, kind, request, status, error, cancel_requested, \
    runs_total, runs_done, summary, created_at, started_at, finished_at, lease_owner, step, design, \
    engine";

impl Store {
    /// Opens (creating a SQLite file when missing) and migrates the database. A SQLite file
    /// runs in WAL mode, so that readers (the HTTP side) never wait for the worker's writes.
    /// Several processes may open one PostgreSQL database at once: its migrations run under
    /// sqlx's advisory lock.
    pub async fn open(database: &Database) -> Result<Self, StoreError> {
        Self::open_with(database, DEFAULT_DB_CONNECTIONS).await
    }

    /// [`Store::open`] with a pool of at most `connections` (a file's or a server's; the
    /// in-memory database has one).
    pub async fn open_with(database: &Database, connections: u32) -> Result<Self, StoreError> {
        sqlx::any::install_default_drivers();
        let (pool, dialect) = match database {
            Database::File(path) => {
                // sqlx percent-decodes the path of the URL.
                let escaped: String = path
                    .display()
                    .to_string()
                    .chars()
                    .map(|c| match c {
                        '%' => "%25".to_string(),
                        '?' => "%3F".to_string(),
                        '#' => "%23".to_string(),
                        c => c.to_string(),
                    })
                    .collect();
                let url = format!("sqlite://{escaped}?mode=rwc");
                let pool = AnyPoolOptions::new()
                    .max_connections(connections)
                    .after_connect(|conn, _| {
                        Box::pin(async move {
                            let pragmas = sqlx::AssertSqlSafe(format!(
                                "PRAGMA busy_timeout = {BUSY_TIMEOUT_MS}; \
                                 PRAGMA foreign_keys = ON; PRAGMA journal_mode = WAL; \
                                 PRAGMA synchronous = NORMAL"
                            ));
                            sqlx::raw_sql(pragmas).execute(conn).await.map(|_| ())
                        })
                    })
                    .connect(&url)
                    .await?;
                (pool, Dialect::Sqlite)
            }
            Database::Memory => {
                // One connection that never closes: each in-memory connection is a database
                // of its own.
                let pool = AnyPoolOptions::new()
                    .max_connections(1)
                    .min_connections(1)
                    .idle_timeout(None)
                    .max_lifetime(None)
                    .after_connect(|conn, _| {
                        Box::pin(async move {
                            sqlx::raw_sql("PRAGMA foreign_keys = ON")
                                .execute(conn)
                                .await
                                .map(|_| ())
                        })
                    })
                    .connect("sqlite::memory:")
                    .await?;
                (pool, Dialect::Sqlite)
            }
            Database::Postgres(url) => {
                let pool = AnyPoolOptions::new()
                    .max_connections(connections)
                    .connect(url)
                    .await?;
                (pool, Dialect::Postgres)
            }
        };
        match dialect {
            Dialect::Sqlite => migrate_sqlite(&pool).await?,
            Dialect::Postgres => sqlx::migrate!("migrations/postgres").run(&pool).await?,
        }
        Ok(Self { pool, dialect })
    }

    /// `sql` with `{now}` replaced by the dialect's clock, as a query string.
    fn sql(&self, sql: &str) -> sqlx::AssertSqlSafe<String> {
        sqlx::AssertSqlSafe(sql.replace("{now}", self.dialect.now()))
    }

    /// Stores a checked material: its JSON as submitted and the check's report (JSON).
    pub async fn insert_material(
        &self,
        id: &str,
        name: &str,
        json: &str,
        report: &str,
    ) -> Result<(), StoreError> {
        sqlx::query("INSERT INTO materials (id, name, json, report) VALUES ($1, $2, $3, $4)")
            .bind(id)
            .bind(name)
            .bind(json)
            .bind(report)
            .execute(&self.pool)
            .await?;
        Ok(())
    }

    /// Keeps the report of a material stored before reports were (computed once, on its
    /// first read).
    pub async fn set_material_report(&self, id: &str, report: &str) -> Result<(), StoreError> {
        sqlx::query("UPDATE materials SET report = $1 WHERE id = $2 AND report IS NULL")
            .bind(report)
            .bind(id)
            .execute(&self.pool)
            .await?;
        Ok(())
    }

    /// The material of `id`, or None.
    pub async fn material(&self, id: &str) -> Result<Option<MaterialRow>, StoreError> {
        let row =
            sqlx::query("SELECT id, name, json, created_at, report FROM materials WHERE id = $1")
                .bind(id)
                .fetch_optional(&self.pool)
                .await?;
        Ok(row.map(|r| material_row(&r)).transpose()?)
    }

    /// A page of materials, oldest first, and how many there are.
    pub async fn materials(
        &self,
        limit: i64,
        offset: i64,
    ) -> Result<(Vec<MaterialRow>, i64), StoreError> {
        let rows = sqlx::query(
            "SELECT id, name, '' AS json, created_at, CAST(NULL AS TEXT) AS report \
             FROM materials ORDER BY rowid \
             LIMIT $1 OFFSET $2",
        )
        .bind(limit)
        .bind(offset)
        .fetch_all(&self.pool)
        .await?;
        let total: i64 = sqlx::query_scalar("SELECT COUNT(*) FROM materials")
            .fetch_one(&self.pool)
            .await?;
        Ok((
            rows.iter().map(material_row).collect::<Result<_, _>>()?,
            total,
        ))
    }

    /// Whether the database answers (`GET /health`).
    pub async fn ping(&self) -> Result<(), StoreError> {
        sqlx::query("SELECT 1").execute(&self.pool).await?;
        Ok(())
    }
}

/// Migrations of a SQLite file, which sqlx cannot lock across processes: two processes
/// started at once on a new file may both apply a migration, and the second's fails (each
/// migration is a transaction, so it leaves nothing behind). Tried again, the migrations the
/// other process applied are found applied and the rest run: a few tries, 100 ms apart.
async fn migrate_sqlite(pool: &AnyPool) -> Result<(), sqlx::migrate::MigrateError> {
    let migrator = sqlx::migrate!("migrations/sqlite");
    let mut tries = 0;
    loop {
        match migrator.run(pool).await {
            Err(
                sqlx::migrate::MigrateError::Execute(_)
                | sqlx::migrate::MigrateError::ExecuteMigration(..),
            ) if tries < 5 => {
                tries += 1;
                tokio::time::sleep(std::time::Duration::from_millis(100)).await;
            }
            done => return done,
        }
    }
}

fn material_row(r: &AnyRow) -> Result<MaterialRow, sqlx::Error> {
    Ok(MaterialRow {
        id: r.try_get("id")?,
        name: r.try_get("name")?,
        json: r.try_get("json")?,
        created_at: r.try_get("created_at")?,
        report: r.try_get("report")?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A SQLite file whose path holds the characters a URL gives meaning to (`?`, `#`, `%`,
    /// a space) is created at that path and reopened with its rows.
    #[tokio::test]
    async fn sqlite_paths_with_url_characters_open_as_files() {
        let dir = std::env::temp_dir().join(format!("repose-db-path-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("lab 1?#%.db");
        let store = Store::open(&Database::File(path.clone())).await.unwrap();
        store
            .insert_material("m-1", "M2", "{}", "{}")
            .await
            .unwrap();
        drop(store);
        assert!(path.is_file(), "{}", path.display());
        let store = Store::open(&Database::File(path)).await.unwrap();
        let row = store.material("m-1").await.unwrap().expect("the row");
        assert_eq!(row.name, "M2");
        std::fs::remove_dir_all(&dir).ok();
    }
}
