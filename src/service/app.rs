//! The operations behind the routes, shared with `repose calibrate`: register a material,
//! submit a job, describe a job.

use std::sync::Arc;
use std::time::Duration;

use serde::Serialize;
use serde_json::Value;

use super::config::Limits;
use super::db::QueuedProgress;
use super::db::{JobRow, MaterialRow, Store};
use super::error::{ApiError, FieldError};
use super::request::{JobRequest, JobSpec, job_spec};
use super::worker::Worker;
use crate::material::{self, CheckReport, Material};

/// What every handler shares.
#[derive(Clone)]
pub struct AppState {
    /// The job and material store.
    pub store: Store,
    /// The host's limits on requests and queue.
    pub limits: Limits,
    /// This process's worker (none with `--workers 0`: workers on other processes serve
    /// the queue).
    pub worker: Option<Worker>,
    /// The bearer token every route but `/health` needs (none: no authentication).
    pub api_token: Option<Arc<str>>,
    /// One clump generation at a time (CPU work of seconds to minutes, beside the worker's
    /// simulations): a request while it is taken is a 429.
    pub clump_slot: Arc<tokio::sync::Semaphore>,
    /// The materials last checked here, by id: materials are immutable, so a figure or a job
    /// submission does not rerun the materials check for each request.
    materials: Arc<std::sync::Mutex<Vec<CachedMaterial>>>,
}

/// A material's id and its checked form.
type CachedMaterial = (String, Arc<Material>);

/// Checked materials an API process keeps ([`AppState`]).
const MATERIAL_CACHE: usize = 16;

impl AppState {
    /// The state of an API process; no material is cached yet.
    pub fn new(
        store: Store,
        limits: Limits,
        worker: Option<Worker>,
        api_token: Option<Arc<str>>,
    ) -> Self {
        Self {
            store,
            limits,
            worker,
            api_token,
            clump_slot: Arc::new(tokio::sync::Semaphore::new(1)),
            materials: Arc::default(),
        }
    }

    fn cached_material(&self, id: &str) -> Option<Arc<Material>> {
        let cache = self.materials.lock().ok()?;
        cache.iter().find(|(k, _)| k == id).map(|(_, m)| m.clone())
    }

    fn cache_material(&self, id: &str, material: Arc<Material>) {
        if let Ok(mut cache) = self.materials.lock() {
            if cache.len() >= MATERIAL_CACHE {
                cache.remove(0);
            }
            cache.push((id.to_string(), material));
        }
    }
}

/// Longest a material check may take \[s\] before the request is refused.
const CHECK_BUDGET: Duration = Duration::from_secs(30);

/// The materials check (its mass integration and connectivity test are CPU work) on a blocking
/// thread, so the HTTP threads keep serving, within `CHECK_BUDGET`.
pub async fn check_material(text: String) -> Result<(CheckReport, Option<Material>), ApiError> {
    let task = tokio::task::spawn_blocking(move || material::check(&text));
    match tokio::time::timeout(CHECK_BUDGET, task).await {
        Ok(Ok(checked)) => Ok(checked),
        Ok(Err(e)) => Err(ApiError::Internal(format!(
            "the material check failed: {e}"
        ))),
        Err(_) => Err(ApiError::invalid(
            "clumps",
            format!(
                "checking the material took longer than {} s: fewer or smaller clump templates",
                CHECK_BUDGET.as_secs()
            ),
        )),
    }
}

/// A random id with a prefix naming what it identifies (`m-` materials, `j-` jobs).
fn new_id(prefix: &str) -> String {
    format!("{prefix}{:012x}", rand::random::<u64>() >> 16)
}

/// Validates and stores a material (the JSON of a material file) with its report. Malformed
/// JSON is a 400; an invalid material a 422 listing every problem with its JSON path.
pub async fn submit_material(
    state: &AppState,
    text: &str,
) -> Result<(MaterialRow, CheckReport), ApiError> {
    let store = &state.store;
    if let Err(e) = serde_json::from_str::<Value>(text) {
        return Err(ApiError::malformed("body", format!("malformed JSON: {e}")));
    }
    let (report, material) = check_material(text.to_string()).await?;
    let Some(material) = material else {
        return Err(ApiError::Invalid(
            report
                .errors
                .iter()
                .map(|e| {
                    let field = if e.path.is_empty() { "body" } else { &e.path };
                    FieldError::new(field, &e.message)
                })
                .collect(),
        ));
    };
    let id = new_id("m-");
    let stored_report = serde_json::to_string(&report).unwrap_or_default();
    store
        .insert_material(&id, &material.definition.name, text, &stored_report)
        .await?;
    state.cache_material(&id, Arc::new(material));
    let row = store
        .material(&id)
        .await?
        .ok_or_else(|| ApiError::not_found("id", "the material vanished after it was stored"))?;
    Ok((row, report))
}

/// A stored material, checked once per process ([`AppState`] keeps the last few), with its
/// row.
pub async fn load_material(
    state: &AppState,
    id: &str,
    field: &str,
) -> Result<(MaterialRow, Arc<Material>), ApiError> {
    let row = state
        .store
        .material(id)
        .await?
        .ok_or_else(|| ApiError::not_found(field, format!("no material with id `{id}`")))?;
    if let Some(material) = state.cached_material(id) {
        return Ok((row, material));
    }
    let material = match check_material(row.json.clone()).await? {
        (_, Some(m)) => Arc::new(m),
        (report, None) => {
            return Err(ApiError::Invalid(
                report
                    .errors
                    .into_iter()
                    .map(|e| FieldError::new(e.path, e.message))
                    .collect(),
            ));
        }
    };
    if row.report.is_none() {
        let report = serde_json::to_string(&material.report()).unwrap_or_default();
        state.store.set_material_report(id, &report).await?;
    }
    state.cache_material(id, material.clone());
    Ok((row, material))
}

/// A stored material's definition and report as `GET /v1/materials/{id}` shows them: both
/// read from the store (the report computed at registration), without the materials check;
/// a material stored before reports were is checked once and its report kept.
pub async fn material_view(
    state: &AppState,
    id: &str,
) -> Result<(MaterialRow, Value, Value), ApiError> {
    let row = state
        .store
        .material(id)
        .await?
        .ok_or_else(|| ApiError::not_found("id", format!("no material with id `{id}`")))?;
    let unreadable = |e: serde_json::Error| {
        ApiError::Internal(format!("material {id} is stored unreadable: {e}"))
    };
    let (definition, report) = match &row.report {
        // Read as the definition it was checked as (defaults filled), not as the text sent.
        Some(report) => (
            serde_json::from_str::<material::MaterialDefinition>(&row.json)
                .and_then(serde_json::to_value)
                .map_err(unreadable)?,
            serde_json::from_str(report).map_err(unreadable)?,
        ),
        None => {
            let (_, material) = load_material(state, id, "id").await?;
            let definition = serde_json::to_value(&material.definition)
                .map_err(|e| ApiError::Internal(e.to_string()))?;
            let report = serde_json::to_value(material.report())
                .map_err(|e| ApiError::Internal(e.to_string()))?;
            (definition, report)
        }
    };
    Ok((row, definition, report))
}

/// Checks and queues a job; returns its row.
pub async fn submit_job(state: &AppState, request: &JobRequest) -> Result<JobRow, ApiError> {
    let (_, material) = load_material(state, &request.material_id, "material_id").await?;
    let spec = job_spec(request, &material, &state.limits)?;
    let id = new_id("j-");
    let kind = serde_json::to_value(spec.kind())
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default();
    let stored = serde_json::to_string(&spec).unwrap_or_default();
    let queued = state
        .store
        .insert_job(
            &id,
            &request.material_id,
            &kind,
            &stored,
            usize::try_from(spec.planned_runs()).unwrap_or(usize::MAX),
            state.limits.max_queued_jobs,
        )
        .await?;
    if !queued {
        let max = state.limits.max_queued_jobs;
        return Err(ApiError::limit(
            axum::http::StatusCode::TOO_MANY_REQUESTS,
            "kind",
            format!(
                "the backlog is full: {max} jobs are queued or running (limit max_queued_jobs = \
                 {max}); try again when one has finished"
            ),
            "max_queued_jobs",
            max,
            None,
        ));
    }
    if let Some(worker) = &state.worker {
        worker.wake.notify_one();
    }
    state
        .store
        .job(&id)
        .await?
        .ok_or_else(|| ApiError::not_found("id", "the job vanished after it was queued"))
}

/// Cancels a queued or running job at once: its runs leave the queue and stop where they are
/// simulated (here at once, on other processes at their next heartbeat); its finished runs
/// stay. A finished job is a 409.
pub async fn cancel_job(state: &AppState, id: &str) -> Result<JobRow, ApiError> {
    let find = || async {
        state
            .store
            .job(id)
            .await?
            .ok_or_else(|| ApiError::not_found("id", format!("no job with id `{id}`")))
    };
    let job = find().await?;
    if !state.store.cancel(id).await? {
        return Err(ApiError::Conflict(FieldError::new(
            "id",
            format!("the job is already {} and cannot be cancelled", job.status),
        )));
    }
    if let Some(worker) = &state.worker {
        worker.cancel_local(id);
    }
    find().await
}

/// Progress of a job.
#[derive(Debug, Clone, Serialize)]
pub struct Progress {
    /// Runs finished (succeeded or failed).
    pub runs_done: i64,
    /// Runs the job plans in all.
    pub runs_total: i64,
    /// Finished runs that failed.
    pub runs_failed: usize,
    /// Simulations in flight on any worker, with their phase as of their last heartbeat.
    pub running: Vec<QueuedProgress>,
    /// Remaining runs x mean wall time of the finished ones / the live workers' threads \[s\];
    /// None before the first run finishes or once the job is over.
    pub eta_s: Option<f64>,
}

#[derive(Debug, Clone, Serialize)]
/// The routes of one job, as paths.
pub struct Links {
    #[serde(rename = "self")]
    /// The job itself (`GET`).
    pub this: String,
    /// Its finished runs as CSV.
    pub runs_csv: String,
    /// Its result as CSV.
    pub summary_csv: String,
    /// Pendulum jobs only: their impacts.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub impacts_csv: Option<String>,
    /// Cancels it (`POST`).
    pub cancel: String,
}

impl Links {
    fn of(id: &str, kind: &str) -> Self {
        Self {
            this: format!("/v1/jobs/{id}"),
            runs_csv: format!("/v1/jobs/{id}/runs.csv"),
            summary_csv: format!("/v1/jobs/{id}/summary.csv"),
            impacts_csv: (kind == "pendulum").then(|| format!("/v1/jobs/{id}/impacts.csv")),
            cancel: format!("/v1/jobs/{id}/cancel"),
        }
    }
}

/// `GET /v1/jobs/{id}`.
#[derive(Debug, Clone, Serialize)]
pub struct JobView {
    /// The job's id.
    pub id: String,
    /// The material it simulates.
    pub material_id: String,
    /// `sweep`, `calibration` or `pendulum`.
    pub kind: String,
    /// `queued`, `running`, `succeeded`, `failed` or `cancelled`.
    pub status: String,
    /// The request as checked and stored (None if it no longer parses).
    pub request: Option<JobSpec>,
    /// Why it failed, when it did.
    pub error: Option<String>,
    /// A cancellation was asked for.
    pub cancel_requested: bool,
    /// When it was submitted (UTC, RFC 3339).
    pub created_at: String,
    /// When its first run was claimed.
    pub started_at: Option<String>,
    /// When it ended.
    pub finished_at: Option<String>,
    /// The worker process that took the job's last design step (`<host>-pid<N>-<hex>`, as
    /// its logs name it); runs.csv names the worker of each run.
    pub worker: Option<String>,
    /// Runs done, failed and in flight, and the time left.
    pub progress: Progress,
    /// The job's result (`JobSummary` as JSON) once it succeeded.
    pub summary: Option<Value>,
    /// Its routes.
    pub links: Links,
}

/// The view of a stored job: its row, with progress and an estimate of the time left.
pub async fn job_view(state: &AppState, job: JobRow) -> Result<JobView, ApiError> {
    let runs = state.store.run_times(&job.id).await?;
    let walls: Vec<f64> = runs
        .iter()
        .filter(|(status, _)| status == "succeeded")
        .map(|&(_, wall_s)| wall_s)
        .collect();
    let remaining = (job.runs_total - job.runs_done).max(0);
    let active = matches!(job.status.as_str(), "queued" | "running");
    let threads = if active {
        state.store.live_threads().await?
    } else {
        0
    };
    let eta_s = (active && !walls.is_empty()).then(|| {
        let mean = walls.iter().sum::<f64>() / walls.len() as f64;
        let parallel = threads.clamp(1, remaining.max(1)) as f64;
        remaining as f64 * mean / parallel
    });
    let running = if active {
        state.store.runs_in_flight(&job.id).await?
    } else {
        Vec::new()
    };
    Ok(JobView {
        links: Links::of(&job.id, &job.kind),
        request: serde_json::from_str(&job.request).ok(),
        summary: job
            .summary
            .as_deref()
            .and_then(|s| serde_json::from_str(s).ok()),
        progress: Progress {
            runs_done: job.runs_done,
            runs_total: job.runs_total,
            runs_failed: runs.iter().filter(|(status, _)| status == "failed").count(),
            running,
            eta_s,
        },
        id: job.id,
        material_id: job.material_id,
        kind: job.kind,
        status: job.status,
        error: job.error,
        cancel_requested: job.cancel_requested,
        created_at: job.created_at,
        started_at: job.started_at,
        finished_at: job.finished_at,
        worker: job.lease_owner,
    })
}
