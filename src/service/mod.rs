//! The calibration service: a REST API over a job queue in SQLite (one machine) or PostgreSQL
//! (many hosts), and workers that claim the jobs' runs from it and simulate them on rayon
//! pools: in the API's process (`repose serve`), in processes of their own (`repose worker`),
//! or both.
//!
//! Layers: `routes` (HTTP, thin; `page` the browser's HTML over the same operations) -> `app` (operations shared with `repose calibrate`) ->
//! `request` (reading and checking job requests), `worker` (executing jobs) -> `db` (the
//! store) and `results` (summaries, CSV). The calibration's mathematics is in
//! [`crate::calibration`], pure.

pub mod app;
pub mod client;
pub mod config;
pub mod db;
pub mod error;
pub mod impacts;
pub mod page;
pub mod request;
pub mod results;
pub mod routes;
pub mod worker;

use std::net::SocketAddr;
use std::sync::Arc;

use tokio::net::TcpListener;
use tokio::sync::oneshot;
use tokio::task::JoinHandle;
use tracing::{info, warn};

pub use app::AppState;
pub use config::{Config, DEFAULT_LEASE, Database, Limits, RunThreads};
pub use db::{DEFAULT_DB_CONNECTIONS, Store, StoreError};
pub use worker::Worker;

/// Why the service could not start or stopped.
#[derive(Debug, thiserror::Error)]
pub enum ServiceError {
    #[error(transparent)]
    /// The store could not open or failed.
    Store(#[from] StoreError),
    #[error("cannot build the simulation pool: {0}")]
    /// The simulation thread pool could not be built.
    Pool(#[from] rayon::ThreadPoolBuildError),
    #[error("cannot listen: {0}")]
    /// The listener could not bind or serve.
    Io(#[from] std::io::Error),
    #[error("the worker could not start: {0}")]
    /// The worker could not start, with the reason.
    Worker(String),
}

/// A started service.
pub struct Server {
    /// The address it listens on (the port chosen when the configuration asked for 0).
    pub addr: SocketAddr,
    shutdown: oneshot::Sender<()>,
    http: JoinHandle<std::io::Result<()>>,
    /// The local worker, and what stops it.
    worker: Option<RunningWorker>,
}

/// A worker serving the queue in a task: what stops it, and the task.
pub type RunningWorker = (oneshot::Sender<()>, JoinHandle<Result<(), String>>);

/// Starts a worker serving the queue until the returned sender is used (or dropped).
pub fn spawn_worker(worker: Worker) -> RunningWorker {
    let (stop, stopped) = oneshot::channel::<()>();
    let handle = tokio::spawn(worker.serve(async {
        let _ = stopped.await;
    }));
    (stop, handle)
}

/// Opens and migrates the database, starts the local worker (none when `workers` is 0) and
/// the HTTP server.
pub async fn start(config: Config) -> Result<Server, ServiceError> {
    let store = Store::open_with(&config.database, config.db_connections).await?;
    let worker = if config.workers > 0 {
        let worker = Worker::new(
            store.clone(),
            config.workers,
            config.run_threads,
            config.lease,
        )?;
        info!(
            worker = worker.name(),
            "this process's name in the runs' leases"
        );
        Some(worker)
    } else {
        info!("no local worker (--workers 0): worker processes serve the queue");
        None
    };
    let state = AppState::new(
        store,
        config.limits,
        worker.clone(),
        config.api_token.as_deref().map(Arc::from),
    );
    let listener = TcpListener::bind(config.bind).await?;
    let addr = listener.local_addr()?;
    if config.api_token.is_none() && !addr.ip().is_loopback() {
        warn!(
            %addr,
            "listening beyond loopback without an API token: anyone who can reach this address \
             can queue and cancel jobs; set --api-token or REPOSE_API_TOKEN"
        );
    }
    let worker = worker.map(spawn_worker);
    let (shutdown, stop) = oneshot::channel::<()>();
    let http = tokio::spawn(
        axum::serve(listener, routes::router(state))
            .with_graceful_shutdown(async {
                let _ = stop.await;
            })
            .into_future(),
    );
    info!(%addr, workers = config.workers, "listening");
    Ok(Server {
        addr,
        shutdown,
        http,
        worker,
    })
}

impl Server {
    /// Stops serving: the local worker stops its simulations and gives their runs back to the
    /// queue (another worker, or this one restarted, takes them at once), then HTTP stops.
    pub async fn stop(self) -> Result<(), ServiceError> {
        if let Some((stop, handle)) = self.worker {
            let _ = stop.send(());
            if let Ok(Err(e)) = handle.await {
                warn!(error = %e, "the worker could not start");
            }
        }
        let _ = self.shutdown.send(());
        match self.http.await {
            Ok(r) => Ok(r?),
            Err(_) => Ok(()),
        }
    }
}

/// Resolves on Ctrl-C or SIGTERM (`docker stop`).
pub async fn shutdown_signal() {
    let ctrl_c = tokio::signal::ctrl_c();
    #[cfg(unix)]
    {
        let mut term =
            match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
                Ok(s) => s,
                Err(_) => {
                    let _ = ctrl_c.await;
                    return;
                }
            };
        tokio::select! {
            _ = ctrl_c => {}
            _ = term.recv() => {}
        }
    }
    #[cfg(not(unix))]
    let _ = ctrl_c.await;
}

/// `repose worker`: serves the queue until Ctrl-C or SIGTERM, then gives the runs in hand
/// back to the queue.
pub async fn run_worker(
    database: &Database,
    threads: usize,
    run_threads: RunThreads,
    lease: std::time::Duration,
    db_connections: u32,
) -> Result<(), ServiceError> {
    let store = Store::open_with(database, db_connections).await?;
    let worker = Worker::new(store, threads, run_threads, lease)?;
    println!("worker {} started", worker.name());
    worker
        .serve(async {
            shutdown_signal().await;
            info!("shutting down");
        })
        .await
        .map_err(ServiceError::Worker)
}

/// `repose serve`: starts, prints the address, serves until Ctrl-C or SIGTERM.
pub async fn run(config: Config) -> Result<(), ServiceError> {
    let server = start(config).await?;
    println!("listening on http://{}", server.addr);
    shutdown_signal().await;
    info!("shutting down");
    server.stop().await
}
