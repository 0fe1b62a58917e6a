//! A bounded load test of a running `repose serve` on loopback (BENCHMARKS.md 12.7).
//!
//! `cargo run --release --example api_load -- ADDR [SECONDS] [POLLERS] [SUBMITTERS]`
//! (defaults 60 s, 32, 4) against a server on a fresh database, for example
//! `repose serve --db /tmp/load.db --bind 127.0.0.1:18090` (its workers take every core).
//!
//! 1. Idle: POLLERS tasks poll `GET /v1/jobs/{id}` of a cancelled job for 10 s, no simulation
//!    running.
//! 2. Loaded: a sweep of 40 short runs keeps every worker busy while the same pollers poll the
//!    same view, 4 more poll the running sweep's, and SUBMITTERS tasks each post a one-run
//!    sweep every 200 ms (429 once the queue is full), for SECONDS.
//! 3. Afterwards the sweep is cancelled, the queue drains, and every stored job is checked:
//!    each accepted id listed exactly once, nothing listed that was not accepted, and every
//!    succeeded job with exactly its runs_total rows in `runs.csv`.
//!
//! Latencies are per request on a fresh connection (the client opens one per request), from
//! connect to the last byte read. Prints the percentiles of each phase and the checks.

use std::collections::HashMap;
use std::net::SocketAddr;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use repose::service::client::{Response, request};
use serde_json::{Value, json};

const IDLE: Duration = Duration::from_secs(10);
const SUBMIT_EVERY: Duration = Duration::from_millis(200);

async fn call(addr: SocketAddr, method: &str, path: &str, body: Option<&Value>) -> Response {
    let text = body.map(Value::to_string);
    request(addr, method, path, text.as_deref().map(str::as_bytes))
        .await
        .expect("the server answers")
}

/// Polls `path` from `pollers` tasks until `until`; returns every latency [s] and the count of
/// answers other than 200.
async fn poll(addr: SocketAddr, path: String, pollers: usize, until: Instant) -> (Vec<f64>, u64) {
    let tasks: Vec<_> = (0..pollers)
        .map(|_| {
            let path = path.clone();
            tokio::spawn(async move {
                let (mut latencies, mut bad) = (Vec::new(), 0u64);
                while Instant::now() < until {
                    let start = Instant::now();
                    let r = call(addr, "GET", &path, None).await;
                    latencies.push(start.elapsed().as_secs_f64());
                    bad += u64::from(r.status != 200);
                }
                (latencies, bad)
            })
        })
        .collect();
    let mut all = (Vec::new(), 0);
    for t in tasks {
        let (l, b) = t.await.expect("a poller");
        all.0.extend(l);
        all.1 += b;
    }
    all
}

fn percentiles(name: &str, latencies: &mut [f64], seconds: f64, bad: u64) {
    latencies.sort_by(f64::total_cmp);
    let at = |q: f64| 1e3 * latencies[((latencies.len() - 1) as f64 * q).round() as usize];
    println!(
        "{name}: {} requests ({:.0}/s), not 200: {bad}; latency p50 {:.2} ms, p95 {:.2} ms, \
         p99 {:.2} ms, max {:.2} ms",
        latencies.len(),
        latencies.len() as f64 / seconds,
        at(0.5),
        at(0.95),
        at(0.99),
        at(1.0)
    );
}

async fn job(addr: SocketAddr, body: &Value) -> String {
    let r = call(addr, "POST", "/v1/jobs", Some(body)).await;
    assert_eq!(r.status, 202, "{}", r.text());
    r.json()["id"].as_str().expect("id").to_string()
}

async fn status(addr: SocketAddr, id: &str) -> Value {
    call(addr, "GET", &format!("/v1/jobs/{id}"), None)
        .await
        .json()
}

#[tokio::main]
async fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let addr: SocketAddr = args
        .first()
        .expect("usage: api_load ADDR [SECONDS] [POLLERS] [SUBMITTERS]")
        .parse()
        .expect("ADDR as host:port");
    let arg = |i: usize, default: u64| {
        args.get(i)
            .map_or(default, |a| a.parse().expect("a number"))
    };
    let (seconds, pollers, submitters) = (arg(1, 60), arg(2, 32) as usize, arg(3, 4) as usize);

    let m2 = repose::material::bundled_json(repose::material::BundledMaterial::M2);
    let r = request(addr, "POST", "/v1/materials", Some(m2.as_bytes()))
        .await
        .expect("the server answers");
    assert_eq!(r.status, 201, "{}", r.text());
    let material = r.json()["id"].as_str().expect("id").to_string();
    let tiny = json!({ "material_id": material, "kind": "sweep", "friction_deg": [30],
        "replicates": 1, "fidelity": { "fill_mass_fraction": 0.01, "rest_speed_m_s": 0.05 } });
    // About 5-8 s per run on one core: the heaping scene of the service tests.
    let busy = json!({ "material_id": material, "kind": "sweep",
        "friction_deg": [20, 25, 30, 35, 40], "replicates": 8,
        "fidelity": { "fill_mass_fraction": 0.08, "stiffness_scale": 3e-4,
                      "lift_speed_m_s": 0.2, "rest_speed_m_s": 0.1 } });

    // The job both phases poll: cancelled at once, so its view is the same throughout.
    let idle_id = job(addr, &tiny).await;
    let r = call(addr, "POST", &format!("/v1/jobs/{idle_id}/cancel"), None).await;
    assert!(r.status == 202 || r.status == 409, "{}", r.text());
    while status(addr, &idle_id).await["status"] == "running" {
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    let view = format!("/v1/jobs/{idle_id}");
    let (mut idle, idle_bad) = poll(addr, view.clone(), pollers, Instant::now() + IDLE).await;
    percentiles("idle", &mut idle, IDLE.as_secs_f64(), idle_bad);

    let busy_id = job(addr, &busy).await;
    while status(addr, &busy_id).await["progress"]["running"]
        .as_array()
        .is_none_or(|r| r.len() < 2)
    {
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    let until = Instant::now() + Duration::from_secs(seconds);
    let accepted = Arc::new(Mutex::new(vec![idle_id, busy_id.clone()]));
    let refused = Arc::new(Mutex::new(HashMap::<u16, u64>::new()));
    let submit: Vec<_> = (0..submitters)
        .map(|_| {
            let (accepted, refused, tiny) = (accepted.clone(), refused.clone(), tiny.clone());
            tokio::spawn(async move {
                while Instant::now() < until {
                    let r = call(addr, "POST", "/v1/jobs", Some(&tiny)).await;
                    if r.status == 202 {
                        let id = r.json()["id"].as_str().expect("id").to_string();
                        accepted.lock().unwrap().push(id);
                    } else {
                        *refused.lock().unwrap().entry(r.status).or_default() += 1;
                    }
                    tokio::time::sleep(SUBMIT_EVERY).await;
                }
            })
        })
        .collect();
    let running_view = tokio::spawn(poll(addr, format!("/v1/jobs/{busy_id}"), 4, until));
    let (mut loaded, loaded_bad) = poll(addr, view, pollers, until).await;
    let (mut running_latencies, running_bad) = running_view.await.expect("pollers");
    for s in submit {
        s.await.expect("a submitter");
    }
    let running = status(addr, &busy_id).await["progress"].clone();
    percentiles("loaded", &mut loaded, seconds as f64, loaded_bad);
    percentiles(
        "loaded, the running sweep's view (4 pollers)",
        &mut running_latencies,
        seconds as f64,
        running_bad,
    );
    let accepted = accepted.lock().unwrap().clone();
    println!(
        "submitted: {} accepted, refused {:?}; the busy sweep at the end: {running}",
        accepted.len() - 2,
        refused.lock().unwrap()
    );

    let r = call(addr, "POST", &format!("/v1/jobs/{busy_id}/cancel"), None).await;
    assert!(r.status == 202 || r.status == 409, "{}", r.text());
    let drain = Instant::now();
    loop {
        let r = call(addr, "GET", "/v1/jobs?status=queued&limit=1", None).await;
        let running = call(addr, "GET", "/v1/jobs?status=running&limit=1", None).await;
        if r.json()["total"] == 0 && running.json()["total"] == 0 {
            break;
        }
        assert!(
            drain.elapsed() < Duration::from_secs(600),
            "the queue does not drain"
        );
        tokio::time::sleep(Duration::from_millis(500)).await;
    }
    println!("queue drained in {:.1} s", drain.elapsed().as_secs_f64());

    let mut listed: Vec<Value> = Vec::new();
    loop {
        let page = call(
            addr,
            "GET",
            &format!("/v1/jobs?limit=1000&offset={}", listed.len()),
            None,
        )
        .await
        .json();
        let jobs = page["jobs"].as_array().expect("jobs").clone();
        if jobs.is_empty() {
            break;
        }
        listed.extend(jobs);
    }
    let mut seen: HashMap<String, usize> = HashMap::new();
    for j in &listed {
        *seen
            .entry(j["id"].as_str().expect("id").to_string())
            .or_default() += 1;
    }
    let lost = accepted.iter().filter(|id| !seen.contains_key(*id)).count();
    let duplicated = seen.values().filter(|&&n| n > 1).count();
    let unknown = seen.keys().filter(|id| !accepted.contains(id)).count();
    let mut by_status: HashMap<String, usize> = HashMap::new();
    let mut wrong_rows = 0;
    for j in &listed {
        let s = j["status"].as_str().expect("status").to_string();
        if s == "succeeded" {
            let id = j["id"].as_str().expect("id");
            let total = status(addr, id).await["progress"]["runs_total"]
                .as_u64()
                .expect("runs_total");
            let csv = call(addr, "GET", &format!("/v1/jobs/{id}/runs.csv"), None).await;
            let rows = csv.text().lines().count().saturating_sub(1) as u64;
            wrong_rows += usize::from(rows != total);
        }
        *by_status.entry(s).or_default() += 1;
    }
    println!(
        "stored: {} jobs {by_status:?}; accepted but not listed: {lost}, listed twice: \
         {duplicated}, listed but never accepted: {unknown}, succeeded with runs.csv rows \
         other than runs_total: {wrong_rows}",
        listed.len()
    );
    assert_eq!((lost, duplicated, unknown, wrong_rows), (0, 0, 0, 0));
}
