//! The service's commands: serve the API, run a worker alone, ask a running service for its
//! health.

use std::net::SocketAddr;

use super::{CliError, LogFormat, default_workers, init_logging, runtime};
use crate::service::{
    self, Config, DEFAULT_DB_CONNECTIONS, DEFAULT_LEASE, Database, Limits, RunThreads,
};

#[derive(Debug, clap::Args)]
pub struct ServeArgs {
    /// Database: a SQLite file path (created when missing), an SQLite URL
    /// (`sqlite:///abs/path.db`, `sqlite://rel/path.db`, `sqlite::memory:`), or a PostgreSQL
    /// URL (`postgres://user:password@host:5432/repose`) that servers on several hosts share.
    #[arg(long, env = "REPOSE_DB", default_value = "repose.db", value_parser = Database::from_arg)]
    pub db: Database,
    /// Address to listen on.
    #[arg(long, env = "REPOSE_BIND", default_value = "127.0.0.1:8080")]
    pub bind: SocketAddr,
    /// Simulations run at once, and threads in all, by the local worker; default the machine's
    /// cores; 0: no local worker (`repose worker` processes serve the queue).
    #[arg(long, env = "REPOSE_WORKERS")]
    pub workers: Option<usize>,
    #[command(flatten)]
    pub worker: WorkerOptions,
    /// Largest request body [bytes].
    #[arg(long, env = "REPOSE_MAX_BODY_BYTES", default_value_t = Limits::default().max_body_bytes)]
    pub max_body_bytes: usize,
    /// Most simulations one job may ask for.
    #[arg(long, env = "REPOSE_MAX_RUNS_PER_JOB", default_value_t = Limits::default().max_runs_per_job)]
    pub max_runs_per_job: usize,
    /// Most spheres one simulation may hold (estimated from the fill).
    #[arg(long, env = "REPOSE_MAX_SPHERES_PER_RUN", default_value_t = Limits::default().max_spheres_per_run)]
    pub max_spheres_per_run: usize,
    /// Most jobs waiting in the queue.
    #[arg(long, env = "REPOSE_MAX_QUEUED_JOBS", default_value_t = Limits::default().max_queued_jobs)]
    pub max_queued_jobs: usize,
    /// Largest mesh body of POST /v1/clumps [bytes].
    #[arg(long, env = "REPOSE_MAX_MESH_BYTES", default_value_t = Limits::default().max_mesh_bytes)]
    pub max_mesh_bytes: usize,
    /// Most triangles a mesh of POST /v1/clumps may have.
    #[arg(long, env = "REPOSE_MAX_MESH_TRIANGLES", default_value_t = Limits::default().max_mesh_triangles)]
    pub max_mesh_triangles: usize,
    /// Most pendulum impacts one job may simulate (its impacts x (1 + its calibrate_e)).
    #[arg(long, env = "REPOSE_MAX_PENDULUM_IMPACTS", default_value_t = Limits::default().max_pendulum_impacts)]
    pub max_pendulum_impacts: usize,
    /// API token: when set, every route but /health needs `Authorization: Bearer <token>`
    /// (prefer the environment variable: a flag shows in the process list); default none: no
    /// token asked.
    #[arg(long, env = "REPOSE_API_TOKEN", hide_env_values = true)]
    pub api_token: Option<String>,
}

/// What every process on the queue takes: a worker, and `serve` with its local worker.
#[derive(Debug, clap::Args)]
pub struct WorkerOptions {
    /// How the simulations share the threads: one pool for all (shared), or one thread each
    /// while runs wait (auto).
    #[arg(long, env = "REPOSE_RUN_THREADS", value_enum, default_value_t = RunThreads::Shared)]
    pub run_threads: RunThreads,
    /// Log format on standard error: text lines, or JSON lines for a log collector.
    #[arg(long, env = "REPOSE_LOG_FORMAT", value_enum, default_value_t = LogFormat::Text)]
    pub log_format: LogFormat,
    /// Lease of a claimed run [s]: renewed every third of it (at most every 2 s); a run whose
    /// lease expires (its worker was killed) is claimed again by any worker on the database.
    #[arg(long, env = "REPOSE_LEASE_S", default_value_t = DEFAULT_LEASE.as_secs_f64(), value_parser = lease_seconds)]
    pub lease_s: f64,
    /// Most database connections the process opens (2-1000); at least its simulations at
    /// once + 2, whose heartbeats each want one. Lower it, or put PgBouncer in front, where
    /// many processes share one PostgreSQL.
    #[arg(long, env = "REPOSE_DB_CONNECTIONS", default_value_t = DEFAULT_DB_CONNECTIONS, value_parser = clap::value_parser!(u32).range(2..=1000))]
    pub db_connections: u32,
}

impl WorkerOptions {
    fn lease(&self) -> std::time::Duration {
        std::time::Duration::from_secs_f64(self.lease_s)
    }
}

#[derive(Debug, clap::Args)]
pub struct WorkerArgs {
    /// The shared database: a PostgreSQL URL (`postgres://user:password@host:5432/repose`),
    /// or the SQLite file of a server on this host.
    #[arg(long, env = "REPOSE_DB", default_value = "repose.db", value_parser = Database::from_arg)]
    pub db: Database,
    /// Simulations run at once, and threads in all; default the machine's cores.
    #[arg(long, env = "REPOSE_THREADS")]
    pub threads: Option<usize>,
    #[command(flatten)]
    pub worker: WorkerOptions,
}

/// A lease of 0.3 s to 1 h: below, renewals would load the database; above, a killed job
/// would wait hours.
fn lease_seconds(text: &str) -> Result<f64, String> {
    let s: f64 = text.parse().map_err(|e| format!("{e}"))?;
    if (0.3..=3600.0).contains(&s) {
        Ok(s)
    } else {
        Err(format!("must be in 0.3..=3600 s, got {s}"))
    }
}

pub fn run_serve(args: ServeArgs) -> Result<(), CliError> {
    init_logging(args.worker.log_format);
    let config = Config {
        database: args.db,
        bind: args.bind,
        workers: args.workers.unwrap_or_else(default_workers),
        run_threads: args.worker.run_threads,
        limits: Limits {
            max_body_bytes: args.max_body_bytes,
            max_runs_per_job: args.max_runs_per_job,
            max_spheres_per_run: args.max_spheres_per_run,
            max_queued_jobs: args.max_queued_jobs,
            max_mesh_bytes: args.max_mesh_bytes,
            max_mesh_triangles: args.max_mesh_triangles,
            max_pendulum_impacts: args.max_pendulum_impacts,
        },
        api_token: args.api_token.filter(|t| !t.is_empty()),
        lease: args.worker.lease(),
        db_connections: args.worker.db_connections,
    };
    let rt = runtime()?;
    rt.block_on(service::run(config))
        .map_err(|e| CliError::failed(format!("serve: {e}")))
}

pub fn run_worker(args: WorkerArgs) -> Result<(), CliError> {
    init_logging(args.worker.log_format);
    let rt = runtime()?;
    let threads = args.threads.unwrap_or_else(default_workers);
    let run = service::run_worker(
        &args.db,
        threads,
        args.worker.run_threads,
        args.worker.lease(),
        args.worker.db_connections,
    );
    rt.block_on(run)
        .map_err(|e| CliError::failed(format!("worker: {e}")))
}

pub fn run_health(addr: SocketAddr) -> Result<(), CliError> {
    let mut addr = addr;
    if addr.ip().is_unspecified() {
        addr.set_ip(std::net::Ipv4Addr::LOCALHOST.into());
    }
    let rt = runtime()?;
    let r = rt
        .block_on(service::client::request(addr, "GET", "/health", None))
        .map_err(|e| CliError::failed(format!("health: cannot reach {addr}: {e}")))?;
    println!("{}", r.text());
    if r.status == 200 {
        Ok(())
    } else {
        Err(CliError::failed(format!(
            "health: {addr} answered HTTP {}",
            r.status
        )))
    }
}
