//! The HTTP routes. `table` is the one list of routes: the router is built from it, and the
//! test against `openapi.yaml` reads it through [`routes`].

mod clumps;
mod guard;
mod health;
mod jobs;
mod materials;

use std::collections::HashMap;

use axum::Router;
use axum::body::Bytes;
use axum::extract::{FromRequest, Request};
use axum::handler::Handler;
use axum::http::{Method, StatusCode, header};
use axum::routing::{MethodFilter, MethodRouter, on};

use super::app::AppState;
use axum::response::IntoResponse;

use super::error::ApiError;

pub use guard::{SESSION_COOKIE, session_value};

struct Entry {
    method: &'static str,
    path: &'static str,
    router: MethodRouter<AppState>,
}

fn entry<H, T>(method: &'static str, path: &'static str, handler: H) -> Entry
where
    H: Handler<T, AppState>,
    T: 'static,
{
    let filter = Method::from_bytes(method.as_bytes())
        .ok()
        .and_then(|m| MethodFilter::try_from(m).ok())
        .unwrap_or_else(|| panic!("route table: unknown method {method}"));
    Entry {
        method,
        path,
        router: on(filter, handler),
    }
}

fn table() -> Vec<Entry> {
    vec![
        entry("GET", "/health", health::health),
        entry("POST", "/v1/materials", materials::create),
        entry("GET", "/v1/materials", materials::list),
        entry("GET", "/v1/materials/{id}", materials::show),
        entry(
            "GET",
            "/v1/materials/{id}/grading.svg",
            materials::grading_svg,
        ),
        entry(
            "GET",
            "/v1/materials/{id}/restitution.svg",
            materials::restitution_svg,
        ),
        entry(
            "GET",
            "/v1/materials/{id}/shapes.svg",
            materials::shapes_svg,
        ),
        entry("POST", "/v1/clumps", clumps::create),
        entry("POST", "/v1/jobs", jobs::create),
        entry("GET", "/v1/jobs", jobs::list),
        entry("GET", "/v1/jobs/{id}", jobs::show),
        entry("GET", "/v1/jobs/{id}/runs.csv", jobs::runs_csv),
        entry("GET", "/v1/jobs/{id}/summary.csv", jobs::summary_csv),
        entry("GET", "/v1/jobs/{id}/impacts.csv", jobs::impacts_csv),
        entry("GET", "/v1/jobs/{id}/angles.svg", jobs::angles_svg),
        entry(
            "GET",
            "/v1/jobs/{id}/runs/{run}/deposit.svg",
            jobs::deposit_svg,
        ),
        entry("POST", "/v1/jobs/{id}/cancel", jobs::cancel),
        entry("GET", "/v1/workers", health::workers),
    ]
}

/// A figure drawn off the async threads, as `image/svg+xml`; nothing to draw yet is a 404
/// naming `field`, with why.
async fn svg_response(
    field: &'static str,
    draw: impl FnOnce() -> Result<String, crate::figures::FigureError> + Send + 'static,
) -> Result<axum::response::Response, ApiError> {
    use crate::figures::FigureError;
    match tokio::task::spawn_blocking(draw).await {
        Ok(Ok(svg)) => Ok(([(header::CONTENT_TYPE, "image/svg+xml")], svg).into_response()),
        Ok(Err(FigureError::NoData(why))) => Err(ApiError::not_found(field, why)),
        Ok(Err(e)) => Err(ApiError::Internal(e.to_string())),
        Err(e) => Err(ApiError::Internal(format!("the figure's task failed: {e}"))),
    }
}

/// Every route as (method, path), paths in OpenAPI's template syntax.
pub fn routes() -> Vec<(&'static str, &'static str)> {
    table().into_iter().map(|e| (e.method, e.path)).collect()
}

/// The service's router.
pub fn router(state: AppState) -> Router {
    let mut paths: HashMap<&'static str, MethodRouter<AppState>> = HashMap::new();
    for e in table() {
        let merged = match paths.remove(e.path) {
            Some(r) => r.merge(e.router),
            None => e.router,
        };
        paths.insert(e.path, merged);
    }
    let max_body_bytes = state.limits.max_body_bytes;
    paths
        .into_iter()
        .fold(Router::new(), |r, (path, m)| {
            r.route(path, m.fallback(method_not_allowed))
        })
        .merge(super::page::router(max_body_bytes))
        .fallback(not_found)
        .layer(axum::middleware::from_fn_with_state(
            state.clone(),
            guard::guard,
        ))
        .with_state(state)
}

async fn not_found(method: Method, uri: axum::http::Uri) -> ApiError {
    ApiError::not_found("path", format!("no route {method} {}", uri.path()))
}

async fn method_not_allowed() -> ApiError {
    ApiError::MethodNotAllowed
}

/// A request body read under the `max_body_bytes` limit.
pub struct Body(pub Bytes);

impl FromRequest<AppState> for Body {
    type Rejection = ApiError;

    async fn from_request(req: Request, state: &AppState) -> Result<Self, ApiError> {
        read_body(req, state.limits.max_body_bytes, "max_body_bytes")
            .await
            .map(Body)
    }
}

/// The body of `req` if it holds at most `max` bytes; a larger one (declared or sent) is a 413
/// naming the limit `limit`.
async fn read_body(req: Request, max: usize, limit: &'static str) -> Result<Bytes, ApiError> {
    let too_large = |requested: Option<u64>| {
        ApiError::limit(
            StatusCode::PAYLOAD_TOO_LARGE,
            "body",
            format!("the request body is larger than the limit {limit} = {max}"),
            limit,
            max,
            requested,
        )
    };
    let declared = req
        .headers()
        .get(header::CONTENT_LENGTH)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.parse::<u64>().ok());
    if declared.is_some_and(|n| n > max as u64) {
        return Err(too_large(declared));
    }
    axum::body::to_bytes(req.into_body(), max)
        .await
        .map_err(|e| {
            let over = std::error::Error::source(&e)
                .is_some_and(|s| s.is::<http_body_util::LengthLimitError>());
            if over {
                too_large(None)
            } else {
                ApiError::malformed("body", format!("the body could not be read: {e}"))
            }
        })
}

/// Paging of list routes: `limit` (1..=1000, default 50) and `offset` (default 0).
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct Page {
    /// Items on the page (1..=1000).
    pub limit: i64,
    /// Items skipped before it.
    pub offset: i64,
}

/// Reads a query string (percent-decoded, `+` as a space) with the keys `allowed`; an unknown
/// key is a 400 naming it.
fn query(raw: Option<&str>, allowed: &[&str]) -> Result<HashMap<String, String>, ApiError> {
    let mut out = HashMap::new();
    for (k, v) in form_urlencoded::parse(raw.unwrap_or("").as_bytes()) {
        if !allowed.contains(&k.as_ref()) {
            return Err(ApiError::malformed(
                k,
                format!("unknown query parameter; known: {}", allowed.join(", ")),
            ));
        }
        out.insert(k.into_owned(), v.into_owned());
    }
    Ok(out)
}

fn page(q: &HashMap<String, String>) -> Result<Page, ApiError> {
    // Not an integer: 400 (unreadable); an integer out of range: 422 (invalid).
    let number = |key: &str, default: i64, lo: i64, hi: i64| -> Result<i64, ApiError> {
        let Some(v) = q.get(key) else {
            return Ok(default);
        };
        let rule = format!("must be an integer in {lo}..={hi}, got `{v}`");
        match v.parse::<i64>() {
            Err(_) => Err(ApiError::malformed(key, rule)),
            Ok(n) if !(lo..=hi).contains(&n) => Err(ApiError::invalid(key, rule)),
            Ok(n) => Ok(n),
        }
    };
    Ok(Page {
        limit: number("limit", 50, 1, 1000)?,
        offset: number("offset", 0, 0, i64::MAX)?,
    })
}
