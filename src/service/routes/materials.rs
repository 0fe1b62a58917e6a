use axum::Json;
use axum::extract::{Path, RawQuery, State};
use axum::http::{StatusCode, header};
use axum::response::IntoResponse;
use serde_json::json;

use super::{Body, page, query};
use crate::service::app::{AppState, load_material, submit_material};
use crate::service::error::ApiError;

/// `POST /v1/materials`: the body is a material file's JSON.
pub async fn create(
    State(state): State<AppState>,
    Body(body): Body,
) -> Result<impl IntoResponse, ApiError> {
    let text = std::str::from_utf8(&body)
        .map_err(|e| ApiError::malformed("body", format!("the body is not UTF-8 text: {e}")))?;
    let (row, report) = submit_material(&state.store, text).await?;
    let url = format!("/v1/materials/{}", row.id);
    Ok((
        StatusCode::CREATED,
        [(header::LOCATION, url.clone())],
        Json(
            json!({ "id": row.id, "name": row.name, "created_at": row.created_at, "url": url, "report": report }),
        ),
    ))
}

/// `GET /v1/materials?limit=&offset=`.
pub async fn list(
    State(state): State<AppState>,
    RawQuery(raw): RawQuery,
) -> Result<impl IntoResponse, ApiError> {
    let page = page(&query(raw.as_deref(), &["limit", "offset"])?)?;
    let (rows, total) = state.store.materials(page.limit, page.offset).await?;
    Ok(Json(
        json!({ "materials": rows, "total": total, "limit": page.limit, "offset": page.offset }),
    ))
}

/// `GET /v1/materials/{id}`: the definition and its derived report (grading, restitution,
/// deposit statistics).
pub async fn show(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<impl IntoResponse, ApiError> {
    let (row, material) = load_material(&state.store, &id, "id").await?;
    Ok(Json(json!({
        "id": row.id,
        "name": row.name,
        "created_at": row.created_at,
        "material": material.definition,
        "report": material.report(),
    })))
}
