//! The HTTP layer's error: every 4xx is JSON naming the field at fault.

use axum::Json;
use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use serde::Serialize;

use super::db::StoreError;

/// One problem of a request, at a JSON path (`fidelity.stiffness_scale`, `grading[2].size_mm`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FieldError {
    /// The JSON path of the field, or the parameter's name.
    pub field: String,
    /// What is wrong with it, in words.
    pub message: String,
}

impl FieldError {
    /// A problem `message` at `field`.
    pub fn new(field: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            field: field.into(),
            message: message.into(),
        }
    }
}

/// A limit that protects the host.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LimitExceeded {
    /// Name of the limit (`max_runs_per_job`, ...), as `repose serve --help` spells it.
    pub limit: &'static str,
    /// The limit's value.
    pub max: u64,
    /// What the request asked for, when it is a number.
    pub requested: Option<u64>,
}

#[derive(Debug, thiserror::Error)]
/// Why a request failed, with the HTTP status it maps to ([`ApiError::status`]).
pub enum ApiError {
    /// 400: the body is not JSON (or not UTF-8), or a query parameter cannot be read.
    #[error("{}", .0.message)]
    Malformed(FieldError),
    /// 422: readable, but wrong: every problem found.
    #[error("{}", .0.first().map_or("invalid request", |e| e.message.as_str()))]
    Invalid(Vec<FieldError>),
    /// 401: the server needs a bearer token and the request has none, or another.
    #[error("{}", .0.message)]
    Unauthorized(FieldError),
    /// 403: a browser's request from another site's page.
    #[error("{}", .0.message)]
    Forbidden(FieldError),
    /// 404: no such material, job or route.
    #[error("{}", .0.message)]
    NotFound(FieldError),
    /// 405
    #[error("method not allowed")]
    MethodNotAllowed,
    /// 409: the job is already finished.
    #[error("{}", .0.message)]
    Conflict(FieldError),
    /// 413 (body), 422 (runs, spheres) or 429 (queue).
    #[error("{}", .error.message)]
    Limit {
        /// 413, 422 or 429.
        status: StatusCode,
        /// The field that exceeds it, and the message.
        error: FieldError,
        /// Which limit, its value and what was asked.
        limit: LimitExceeded,
    },
    /// 500: something the client cannot fix.
    #[error("internal error: {0}")]
    Internal(String),
    /// 500: the database failed; logged, not detailed to the client.
    #[error(transparent)]
    Store(#[from] StoreError),
}

impl ApiError {
    /// 400 at `field`.
    pub fn malformed(field: impl Into<String>, message: impl Into<String>) -> Self {
        Self::Malformed(FieldError::new(field, message))
    }

    /// 422 with one problem at `field`.
    pub fn invalid(field: impl Into<String>, message: impl Into<String>) -> Self {
        Self::Invalid(vec![FieldError::new(field, message)])
    }

    /// A limit exceeded: `limit` names it, `max` is its value, `requested` what was asked.
    pub fn limit(
        status: StatusCode,
        field: &str,
        message: String,
        limit: &'static str,
        max: usize,
        requested: Option<u64>,
    ) -> Self {
        Self::Limit {
            status,
            error: FieldError::new(field, message),
            limit: LimitExceeded {
                limit,
                max: max as u64,
                requested,
            },
        }
    }

    /// 404 for `field`.
    pub fn not_found(field: impl Into<String>, message: impl Into<String>) -> Self {
        Self::NotFound(FieldError::new(field, message))
    }

    /// The HTTP status of the error.
    pub fn status(&self) -> StatusCode {
        match self {
            Self::Malformed(_) => StatusCode::BAD_REQUEST,
            Self::Unauthorized(_) => StatusCode::UNAUTHORIZED,
            Self::Forbidden(_) => StatusCode::FORBIDDEN,
            Self::Invalid(_) => StatusCode::UNPROCESSABLE_ENTITY,
            Self::NotFound(_) => StatusCode::NOT_FOUND,
            Self::MethodNotAllowed => StatusCode::METHOD_NOT_ALLOWED,
            Self::Conflict(_) => StatusCode::CONFLICT,
            Self::Limit { status, .. } => *status,
            Self::Internal(_) | Self::Store(_) => StatusCode::INTERNAL_SERVER_ERROR,
        }
    }
}

impl ApiError {
    /// The JSON body: `error` (the message) and `field` (the JSON path or parameter at fault,
    /// null when none is), plus `errors` (every problem) or the limit's name and values.
    pub fn body(&self) -> serde_json::Value {
        let message = self.to_string();
        match self {
            Self::Malformed(e)
            | Self::Unauthorized(e)
            | Self::Forbidden(e)
            | Self::NotFound(e)
            | Self::Conflict(e) => serde_json::json!({ "error": message, "field": e.field }),
            Self::Invalid(errors) => serde_json::json!({
                "error": message,
                "field": errors.first().map(|e| e.field.as_str()),
                "errors": errors,
            }),
            Self::Limit { error, limit, .. } => serde_json::json!({
                "error": message,
                "field": error.field,
                "limit": limit.limit,
                "max": limit.max,
                "requested": limit.requested,
            }),
            Self::MethodNotAllowed | Self::Internal(_) => {
                serde_json::json!({ "error": message, "field": null })
            }
            Self::Store(_) => serde_json::json!({
                "error": "internal error (database); see the server log",
                "field": null,
            }),
        }
    }
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        if self.status().is_server_error() {
            tracing::error!(error = %self, "request failed");
        }
        let mut response = (self.status(), Json(self.body())).into_response();
        if matches!(self, Self::Unauthorized(_)) {
            response.headers_mut().insert(
                axum::http::header::WWW_AUTHENTICATE,
                axum::http::HeaderValue::from_static("Bearer"),
            );
        }
        response
    }
}
