//! Service configuration: where the database is, where to listen, how many simulations run at
//! once, and the limits that protect the host.

use std::net::SocketAddr;
use std::path::PathBuf;
use std::time::Duration;

/// Where the database lives.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Database {
    /// A SQLite file, created when missing (WAL mode).
    File(PathBuf),
    /// A private in-memory SQLite database, gone with the process (`repose calibrate`).
    Memory,
    /// A PostgreSQL database (`postgres://user:password@host:port/database`), which processes
    /// on many hosts can share.
    Postgres(String),
}

impl Database {
    /// Reads `--db`: a file path, or an SQLite URL in sqlx's spelling: `sqlite://data/repose.db`
    /// (relative), `sqlite:///var/lib/repose.db` (absolute), `sqlite:repose.db`,
    /// `sqlite::memory:`. URL options (`?mode=...`) are refused: the store sets its own (WAL,
    /// busy timeout, foreign keys). A `postgres://` or `postgresql://` URL is a PostgreSQL
    /// database, taken as libpq and sqlx spell it (options included). Any other scheme is
    /// refused, naming what is accepted.
    pub fn from_arg(arg: &str) -> Result<Self, String> {
        if arg.starts_with("postgres://") || arg.starts_with("postgresql://") {
            return Ok(Self::Postgres(arg.to_string()));
        }
        let path = if arg == "sqlite::memory:" {
            return Ok(Self::Memory);
        } else if let Some(rest) = arg.strip_prefix("sqlite://") {
            rest
        } else if let Some(rest) = arg.strip_prefix("sqlite:") {
            rest
        } else if let Some((scheme, _)) = arg.split_once("://") {
            return Err(format!(
                "`{scheme}://` databases are not supported: give a file path, an sqlite:// or a \
                 postgres:// URL"
            ));
        } else {
            arg
        };
        if path.contains('?') {
            return Err(
                "URL options (`?...`) are not taken: repose sets WAL mode, a busy timeout and \
                 foreign keys itself"
                    .to_string(),
            );
        }
        if path.is_empty() {
            return Err("the database path is empty".to_string());
        }
        Ok(Self::File(PathBuf::from(path)))
    }
}

/// Limits that protect the host; exceeding one is a 4xx naming it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limits {
    /// Largest request body \[bytes\].
    pub max_body_bytes: usize,
    /// Most simulations one job may ask for.
    pub max_runs_per_job: usize,
    /// Most spheres one simulation may hold, estimated from the job's fill (the population of
    /// seed 1 at the requested fill mass, spheres per grain from its clump template).
    pub max_spheres_per_run: usize,
    /// Most jobs not finished (queued or running) at once; a submission beyond is a 429.
    pub max_queued_jobs: usize,
    /// Largest mesh body of `POST /v1/clumps` \[bytes\].
    pub max_mesh_bytes: usize,
    /// Most triangles such a mesh may have.
    pub max_mesh_triangles: usize,
    /// Most pendulum impacts one job may simulate: its campaign's `impacts` and as many at
    /// each contact e of its calibration (`impacts x (1 + calibrate_e)`).
    pub max_pendulum_impacts: usize,
}

impl Default for Limits {
    /// 1 MiB bodies (the bundled materials are 20-30 kB), 500 runs per job, 100,000 spheres per
    /// run (a full 8 kg M2 test is about 30,000), 100 queued jobs; meshes of 32 MiB and 500,000
    /// triangles (a binary STL holds 50 bytes a triangle; a grain's scan decimated for
    /// clumping needs tens of thousands); 20,000 pendulum impacts a job (an impact of two M2
    /// clumps takes about 0.1 s of a core: under an hour on two cores).
    fn default() -> Self {
        Self {
            max_body_bytes: 1 << 20,
            max_runs_per_job: 500,
            max_spheres_per_run: 100_000,
            max_queued_jobs: 100,
            max_mesh_bytes: 32 << 20,
            max_mesh_triangles: 500_000,
            max_pendulum_impacts: 20_000,
        }
    }
}

/// How the worker's threads are shared among the simulations it runs at once. On a sweep of
/// six 8% M2 runs on two cores, `Shared` did 150 runs an hour and `Auto` 133 (BENCHMARKS.md
/// 8.8): the default stays `Shared`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum RunThreads {
    /// Each simulation runs on one thread while more of the job's runs wait (one simulation
    /// per core, no thread hand-offs inside a step); a run started with none waiting gets the
    /// cores that are free.
    Auto,
    /// Every simulation parallelises its steps over one pool of `workers` threads shared by all
    /// the runs in flight, whose threads steal each other's work.
    #[default]
    Shared,
}

#[derive(Debug, Clone, PartialEq, Eq)]
/// How a `repose serve` or `repose worker` process runs.
pub struct Config {
    /// Where the store lives.
    pub database: Database,
    /// Address to listen on; port 0 picks a free one (tests).
    pub bind: SocketAddr,
    /// Simulations the local worker runs at once, and the threads they run on in all; 0: no
    /// local worker.
    pub workers: usize,
    /// How those threads are shared among the simulations.
    pub run_threads: RunThreads,
    /// The host's limits on requests and queue.
    pub limits: Limits,
    /// When set, every route but `/health` needs `Authorization: Bearer <token>`.
    pub api_token: Option<String>,
    /// How long a claimed run stays this process's without a renewal of its lease.
    pub lease: Duration,
    /// Most database connections the process opens.
    pub db_connections: u32,
}

/// The default lease: 30 s, renewed every 2 s. A killed worker's runs wait that long before
/// another worker, or the same one restarted, claims them.
pub const DEFAULT_LEASE: Duration = Duration::from_secs(30);

#[cfg(test)]
mod tests {
    use super::*;

    /// `--db` takes a path or an SQLite URL (sqlx's spelling), and refuses what it cannot open
    /// with a reason.
    #[test]
    fn database_argument_takes_paths_and_sqlite_urls() {
        let file = |p: &str| Ok(Database::File(PathBuf::from(p)));
        assert_eq!(Database::from_arg("repose.db"), file("repose.db"));
        assert_eq!(
            Database::from_arg("/data/repose.db"),
            file("/data/repose.db")
        );
        assert_eq!(
            Database::from_arg("sqlite:///data/repose.db"),
            file("/data/repose.db")
        );
        assert_eq!(
            Database::from_arg("sqlite://data/repose.db"),
            file("data/repose.db")
        );
        assert_eq!(Database::from_arg("sqlite:repose.db"), file("repose.db"));
        assert_eq!(Database::from_arg("sqlite::memory:"), Ok(Database::Memory));
        assert_eq!(
            Database::from_arg("postgres://repose@db.lab:5432/repose"),
            Ok(Database::Postgres(
                "postgres://repose@db.lab:5432/repose".into()
            ))
        );
        for bad in ["mysql://host/db", "sqlite://x.db?mode=rwc", "sqlite://", ""] {
            assert!(Database::from_arg(bad).is_err(), "{bad}");
        }
    }
}
