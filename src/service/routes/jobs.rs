use axum::Json;
use axum::extract::{Path, RawQuery, State};
use axum::http::{StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde_json::json;

use super::{Body, page, query, svg_response};
use crate::service::app::{AppState, cancel_job, job_view, load_material, submit_job};
use crate::service::db::{JobRow, STATUSES};
use crate::service::error::ApiError;
use crate::service::impacts::{impacts_csv as write_impacts, pendulum_summary_csv};
use crate::service::request::{JobRequest, JobSpec, parse_json};
use crate::service::results::{
    AnglesPlan, JobSummary, angles, angles_figure, answer_of, deposit_figure,
    runs_csv as write_runs, summary_csv as write_summary,
};

async fn find(state: &AppState, id: &str) -> Result<JobRow, ApiError> {
    state
        .store
        .job(id)
        .await?
        .ok_or_else(|| ApiError::not_found("id", format!("no job with id `{id}`")))
}

/// `POST /v1/jobs`: 202 with the job's id and where to poll it.
pub async fn create(
    State(state): State<AppState>,
    Body(body): Body,
) -> Result<impl IntoResponse, ApiError> {
    let request: JobRequest = parse_json(&body)?;
    let job = submit_job(&state, &request).await?;
    let url = format!("/v1/jobs/{}", job.id);
    Ok((
        StatusCode::ACCEPTED,
        [(header::LOCATION, url.clone())],
        Json(json!({
            "id": job.id,
            "status": job.status,
            "status_url": url,
            "runs_total": job.runs_total,
        })),
    ))
}

/// `GET /v1/jobs?status=&limit=&offset=`, in submission order.
pub async fn list(
    State(state): State<AppState>,
    RawQuery(raw): RawQuery,
) -> Result<impl IntoResponse, ApiError> {
    let q = query(raw.as_deref(), &["status", "limit", "offset"])?;
    let page = page(&q)?;
    let status = q.get("status").map(String::as_str);
    if let Some(s) = status
        && !STATUSES.contains(&s)
    {
        return Err(ApiError::invalid(
            "status",
            format!("unknown status `{s}`; one of {}", STATUSES.join(", ")),
        ));
    }
    let (rows, total) = state.store.jobs(status, page.limit, page.offset).await?;
    let jobs: Vec<_> = rows
        .iter()
        .map(|j| {
            json!({
                "id": j.id, "material_id": j.material_id, "kind": j.kind, "status": j.status,
                "runs_done": j.runs_done, "runs_total": j.runs_total,
                "created_at": j.created_at, "finished_at": j.finished_at,
                "status_url": format!("/v1/jobs/{}", j.id),
            })
        })
        .collect();
    Ok(Json(
        json!({ "jobs": jobs, "total": total, "limit": page.limit, "offset": page.offset }),
    ))
}

/// `GET /v1/jobs/{id}`.
pub async fn show(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<impl IntoResponse, ApiError> {
    let job = find(&state, &id).await?;
    Ok(Json(job_view(&state, job).await?))
}

fn csv_response(name: &str, body: Result<String, csv::Error>) -> Result<Response, ApiError> {
    let body = body.map_err(|e| ApiError::Internal(format!("cannot write {name}: {e}")))?;
    Ok(([(header::CONTENT_TYPE, "text/csv; charset=utf-8")], body).into_response())
}

/// `GET /v1/jobs/{id}/runs.csv`: the runs stored so far, one row each.
pub async fn runs_csv(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<Response, ApiError> {
    find(&state, &id).await?;
    let runs = state.store.runs(&id).await?;
    csv_response("runs.csv", write_runs(&runs))
}

/// The job `id` unless it is a pendulum job, which has no deposit to draw (404 naming `id`).
async fn find_deposit_job(state: &AppState, id: &str) -> Result<JobRow, ApiError> {
    let job = find(state, id).await?;
    if job.kind == "pendulum" {
        return Err(ApiError::not_found(
            "id",
            format!("job `{id}` is a pendulum job: no deposit (its impacts are impacts.csv)"),
        ));
    }
    Ok(job)
}

/// `GET /v1/jobs/{id}/impacts.csv`: a pendulum job's impacts, one row each (none until its
/// campaign is stored); 404 naming `id` for a job of another kind.
pub async fn impacts_csv(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<Response, ApiError> {
    let job = find(&state, &id).await?;
    if job.kind != "pendulum" {
        return Err(ApiError::not_found(
            "id",
            format!("job `{id}` is a {} job: no pendulum impacts", job.kind),
        ));
    }
    let runs = state.store.runs(&id).await?;
    csv_response("impacts.csv", write_impacts(&runs))
}

/// `GET /v1/jobs/{id}/summary.csv`: per friction angle, from the runs stored so far (a
/// pendulum job's: its campaign, each contact e calibrated at, and the lab).
pub async fn summary_csv(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<Response, ApiError> {
    let job = find(&state, &id).await?;
    let runs = state.store.runs(&id).await?;
    if job.kind == "pendulum" {
        return csv_response("summary.csv", pendulum_summary_csv(&runs));
    }
    let kind = serde_json::from_value(json!(job.kind))
        .map_err(|e| ApiError::Internal(format!("stored job kind unreadable: {e}")))?;
    let summary = JobSummary::new(kind, &runs, None);
    let answer = job.summary.as_deref().and_then(answer_of);
    csv_response(
        "summary.csv",
        write_summary(&summary.frictions, answer.as_ref()),
    )
}

/// `GET /v1/jobs/{id}/angles.svg`: the deposit angles of the runs stored so far (the paper's
/// Figure 3), so it grows while the job runs; 404 until a run has left a deposit.
pub async fn angles_svg(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<Response, ApiError> {
    let job = find_deposit_job(&state, &id).await?;
    let spec: JobSpec = serde_json::from_str(&job.request)
        .map_err(|e| ApiError::Internal(format!("stored job request unreadable: {e}")))?;
    let (row, material) = load_material(&state, &job.material_id, "material_id").await?;
    let runs = angles(&state.store.runs(&id).await?);
    svg_response("id", move || {
        let title = format!("{} (job {id})", row.name);
        angles_figure(&title, &runs, &material, &AnglesPlan::of(&spec))
    })
    .await
}

/// `GET /v1/jobs/{id}/runs/{run}/deposit.svg`: a run's deposit from the side in the 8
/// directions with the fitted alpha1 lines and alpha2 triangles; `run` is
/// `<friction_deg>_<seed>` as in runs.csv (`30_2`, `27.5_1`).
pub async fn deposit_svg(
    State(state): State<AppState>,
    Path((id, run)): Path<(String, String)>,
) -> Result<Response, ApiError> {
    let rule = "must be <friction_deg>_<seed> as in runs.csv, for example 30_2";
    let (friction_deg, seed) = run
        .split_once('_')
        .and_then(|(f, s)| Some((f.parse::<f64>().ok()?, s.parse::<u64>().ok()?)))
        .filter(|(f, _)| f.is_finite())
        .ok_or_else(|| ApiError::malformed("run", format!("{rule}, got `{run}`")))?;
    let job = find_deposit_job(&state, &id).await?;
    let row = state
        .store
        .run(&id, friction_deg, seed)
        .await?
        .ok_or_else(|| {
            ApiError::not_found(
                "run",
                format!(
                    "job `{id}` has no finished run at friction {friction_deg} deg, seed {seed}"
                ),
            )
        })?;
    // Only the name: the figure is the stored run's, with nothing of the material to check.
    let name = state
        .store
        .material(&job.material_id)
        .await?
        .map_or_else(|| job.material_id.clone(), |m| m.name);
    let title = format!("{name}, phi_mu {friction_deg} deg, seed {seed} (job {id})");
    svg_response("run", move || deposit_figure(&title, &row)).await
}

/// `POST /v1/jobs/{id}/cancel`: a queued job is cancelled at once; a running one stops within
/// about a second (the engine checks the flag every step) and keeps its finished runs.
pub async fn cancel(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<impl IntoResponse, ApiError> {
    let job = cancel_job(&state, &id).await?;
    Ok((StatusCode::ACCEPTED, Json(job_view(&state, job).await?)))
}
