//! Helpers of the service tests: a real server on port 0 with a temporary SQLite file, a small
//! HTTP client, polling, and the small scenes the tests simulate.
#![allow(dead_code)] // each test file uses its own share of the helpers

use std::net::SocketAddr;
use std::path::PathBuf;
use std::time::Duration;

use repose::service::client::{Response, request};
use repose::service::{self, Config, Database, Limits, Server};
use serde_json::{Value, json};

/// A fresh folder under the system's temporary directory.
pub fn temp_dir(name: &str) -> PathBuf {
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos());
    let dir = std::env::temp_dir().join(format!("repose-{name}-{}-{nanos}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// Starts the service on 127.0.0.1:0 with the database `db`.
pub async fn start(db: PathBuf, workers: usize, limits: Limits) -> Server {
    service::start(Config {
        database: Database::File(db),
        bind: "127.0.0.1:0".parse().expect("address"),
        workers,
        limits,
    })
    .await
    .expect("the service starts")
}

/// A server on a fresh database (`workers` simulations at once) with bundled M2 registered;
/// returns the server, its address and M2's id.
pub async fn start_with_m2(
    name: &str,
    workers: usize,
    limits: Limits,
) -> (Server, SocketAddr, String) {
    let server = start(temp_dir(name).join("repose.db"), workers, limits).await;
    let addr = server.addr;
    let id = add_material(addr, &m2()).await;
    (server, addr, id)
}

pub async fn call(addr: SocketAddr, method: &str, path: &str, body: Option<&str>) -> Response {
    request(addr, method, path, body.map(str::as_bytes))
        .await
        .expect("the server answers")
}

pub async fn get(addr: SocketAddr, path: &str) -> Response {
    call(addr, "GET", path, None).await
}

pub async fn post(addr: SocketAddr, path: &str, body: &Value) -> Response {
    call(addr, "POST", path, Some(&body.to_string())).await
}

/// Registers a material from its JSON text; returns its id.
pub async fn add_material(addr: SocketAddr, json: &str) -> String {
    let r = call(addr, "POST", "/v1/materials", Some(json)).await;
    assert_eq!(r.status, 201, "{}", r.text());
    r.json()["id"].as_str().expect("id").to_string()
}

/// Submits a job; returns its id.
pub async fn submit(addr: SocketAddr, body: &Value) -> String {
    let r = post(addr, "/v1/jobs", body).await;
    assert_eq!(r.status, 202, "{}", r.text());
    r.json()["id"].as_str().expect("id").to_string()
}

/// Polls the job every 100 ms until `done` holds for its view (a hang guard of 30,000 polls
/// stops a broken test; no timing is asserted).
pub async fn wait_for(addr: SocketAddr, id: &str, done: impl Fn(&Value) -> bool) -> Value {
    for _ in 0..30_000 {
        let r = get(addr, &format!("/v1/jobs/{id}")).await;
        assert_eq!(r.status, 200, "{}", r.text());
        let job = r.json();
        if done(&job) {
            return job;
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    panic!("job {id} never reached the awaited state");
}

pub fn is_final(job: &Value) -> bool {
    matches!(
        job["status"].as_str(),
        Some("succeeded" | "failed" | "cancelled")
    )
}

/// About 1-2 s per run: 33 M2 grains, which leave no deposit (means None).
pub fn tiny_fidelity() -> Value {
    json!({ "fill_mass_fraction": 0.01, "rest_speed_m_s": 0.05 })
}

/// About 4-5 s per run: 190 soft M2 grains that do heap (measured angles).
pub fn heap_fidelity() -> Value {
    json!({
        "fill_mass_fraction": 0.06,
        "stiffness_scale": 3e-4,
        "lift_speed_m_s": 0.2,
        "rest_speed_m_s": 0.1,
    })
}

pub fn m2() -> String {
    repose::material::bundled_json(repose::material::BundledMaterial::M2)
}

/// The rows of a CSV text as maps from header to cell.
pub fn csv_rows(text: &str) -> Vec<std::collections::HashMap<String, String>> {
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let headers = reader.headers().expect("header").clone();
    reader
        .records()
        .map(|r| {
            let r = r.expect("record");
            headers
                .iter()
                .zip(r.iter())
                .map(|(h, v)| (h.to_string(), v.to_string()))
                .collect()
        })
        .collect()
}
