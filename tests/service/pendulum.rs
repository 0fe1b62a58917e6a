//! Pendulum jobs (`"kind": "pendulum"`): queued, run by a worker as one unit of work, stored,
//! shown by the job's view, downloaded as `impacts.csv` and `summary.csv`; every bad field a
//! 422 naming it, a job beyond `max_pendulum_impacts` refused before anything is queued, and
//! an engine failure a failed job with its reason.

use serde_json::{Value, json};

use crate::common::{
    Backend, add_material, csv_rows, get, is_final, m2, post, start, submit, wait_for,
};
use repose::service::Limits;
use repose::service::impacts::IMPACTS_COLUMNS;

/// The fields a 4xx names: its `field` and each of its `errors`.
fn named(r: &Value) -> Vec<String> {
    let mut fields: Vec<String> = r["errors"]
        .as_array()
        .map(|e| {
            e.iter()
                .filter_map(|e| e["field"].as_str().map(String::from))
                .collect()
        })
        .unwrap_or_default();
    fields.extend(r["field"].as_str().map(String::from));
    fields
}

/// Six impacts of bundled M2's grains: polled to done, the summary and both CSV files read;
/// the same request again gives the same impacts.
async fn pendulum_job_runs_and_downloads(backend: Backend) {
    let server = start(backend.db("pendulum-job"), 2, Limits::default()).await;
    let addr = server.addr;
    let id = add_material(addr, &m2()).await;
    let body = json!({ "material_id": id, "kind": "pendulum", "impacts": 6, "seed": 3,
                       "restitution": 0.8, "friction_deg": 25 });
    let job = submit(addr, &body).await;
    let view = wait_for(addr, &job, is_final).await;
    assert_eq!(view["status"], "succeeded", "{view}");
    assert_eq!(view["kind"], "pendulum");
    assert_eq!(view["request"]["impacts"], 6);
    assert_eq!(view["request"]["restitution"], 0.8);
    assert_eq!(view["progress"]["runs_done"], 1);
    let p = &view["summary"]["pendulum"];
    assert_eq!(p["impacts"], 6, "{view}");
    assert_eq!(p["seed"], 3);
    assert_eq!(p["setup"]["friction_deg"], 25.0);
    assert_eq!(p["grains"].as_array().map(Vec::len), Some(4));
    assert!(
        p["lab"]["n"].as_u64().unwrap() >= 2,
        "M2 has pendulum records: {p}"
    );
    assert!(p["calibration"].is_null());
    // Its contact e is the setup's, not the material's.
    assert_eq!(p["setup"]["restitution"], 0.8);
    assert!(view["summary"]["restitution"].is_null(), "{view}");
    let link = view["links"]["impacts_csv"]
        .as_str()
        .expect("impacts_csv link");
    let csv = get(addr, link).await;
    assert_eq!(csv.status, 200);
    let rows = csv_rows(&csv.text());
    assert_eq!(rows.len(), 6, "{}", csv.text());
    assert!(IMPACTS_COLUMNS.contains(&"v_a_before_x_m_s"));
    for column in IMPACTS_COLUMNS {
        assert!(rows[0].contains_key(column), "{column}: {}", csv.text());
    }
    let accepted = rows.iter().filter(|r| r["accepted"] == "true").count();
    assert_eq!(p["accepted_impacts"], accepted);
    for r in &rows {
        assert_ne!(r["grain_a"], r["grain_b"]);
        assert!(
            r["v_a_before_x_m_s"].parse::<f64>().unwrap() > 0.0,
            "A strikes B: {r:?}"
        );
        assert!(r["m_a_kg"].parse::<f64>().unwrap() > 0.0);
    }
    let summary = csv_rows(
        &get(addr, &format!("/v1/jobs/{job}/summary.csv"))
            .await
            .text(),
    );
    let sets: Vec<&str> = summary.iter().map(|r| r["set"].as_str()).collect();
    assert_eq!(sets, ["campaign", "lab"]);
    assert_eq!(summary[0]["contact_e"], "0.8");
    assert_eq!(summary[0]["accepted"], accepted.to_string());
    // The deposit figures are not a pendulum's; runs.csv lists its one run.
    let angles = get(addr, &format!("/v1/jobs/{job}/angles.svg")).await;
    assert_eq!(
        (angles.status, angles.json()["field"].clone()),
        (404, json!("id"))
    );
    let runs = csv_rows(&get(addr, &format!("/v1/jobs/{job}/runs.csv")).await.text());
    assert_eq!(runs.len(), 1);
    assert_eq!(
        (runs[0]["friction_deg"].as_str(), runs[0]["seed"].as_str()),
        ("25", "3")
    );
    // Deterministic: the same request, the same impacts.
    let again = submit(addr, &body).await;
    assert_eq!(
        wait_for(addr, &again, is_final).await["status"],
        "succeeded"
    );
    let twice = get(addr, &format!("/v1/jobs/{again}/impacts.csv"))
        .await
        .text();
    assert_eq!(twice, csv.text());
    server.stop().await.unwrap();
}

/// Bad fields, fields of other kinds, and a job beyond the impacts limit: each refused naming
/// its field, nothing queued; an engine failure (too few accepted impacts to fit the contact
/// e) fails the job with its reason.
async fn pendulum_bad_fields_limits_and_failure(backend: Backend) {
    let limits = Limits {
        max_pendulum_impacts: 100,
        ..Limits::default()
    };
    let server = start(backend.db("pendulum-bad"), 1, limits).await;
    let addr = server.addr;
    let id = add_material(addr, &m2()).await;
    let mut bare: Value = serde_json::from_str(&m2()).unwrap();
    bare["restitution"] = json!({ "values": [0.8] });
    let bare = add_material(addr, &bare.to_string()).await;
    let pendulum = |extra: Value| {
        let mut b = json!({ "material_id": id, "kind": "pendulum", "impacts": 4 });
        for (k, v) in extra.as_object().unwrap() {
            b[k] = v.clone();
        }
        b
    };
    let cases = [
        (pendulum(json!({ "impacts": 0 })), "impacts"),
        (pendulum(json!({ "impacts": 10001 })), "impacts"),
        (pendulum(json!({ "restitution": 0 })), "restitution"),
        (pendulum(json!({ "restitution": 1.5 })), "restitution"),
        (pendulum(json!({ "friction_deg": 90 })), "friction_deg"),
        (pendulum(json!({ "friction_deg": [30] })), "friction_deg"),
        (pendulum(json!({ "string_length_m": 0 })), "string_length_m"),
        (pendulum(json!({ "release_deg": 61 })), "release_deg"),
        (pendulum(json!({ "start_deg": 20 })), "start_deg"),
        (
            pendulum(json!({ "time_step_fraction": 2 })),
            "time_step_fraction",
        ),
        (
            pendulum(json!({ "max_out_of_plane_deg": -1 })),
            "max_out_of_plane_deg",
        ),
        (pendulum(json!({ "max_spin_share": 1.1 })), "max_spin_share"),
        (pendulum(json!({ "seed": -1 })), "seed"),
        (pendulum(json!({ "calibrate_e": [0.5] })), "calibrate_e"),
        (
            pendulum(json!({ "calibrate_e": [0.9, 0.5] })),
            "calibrate_e[1]",
        ),
        (
            pendulum(json!({ "calibrate_e": [0.5, 1.2] })),
            "calibrate_e[1]",
        ),
        (
            json!({ "material_id": bare, "kind": "pendulum", "calibrate_e": [0.5, 1] }),
            "calibrate_e",
        ),
        (
            pendulum(json!({ "friction_range_deg": [10, 40] })),
            "friction_range_deg",
        ),
        (pendulum(json!({ "replicates": 2 })), "replicates"),
        (pendulum(json!({ "fidelity": {} })), "fidelity"),
        (
            json!({ "material_id": id, "kind": "sweep", "friction_deg": [30], "impacts": 4 }),
            "impacts",
        ),
        (
            json!({ "material_id": id, "kind": "sweep", "friction_deg": 30 }),
            "friction_deg",
        ),
        (
            json!({ "material_id": id, "kind": "calibration", "calibrate_e": [0.5, 1] }),
            "calibrate_e",
        ),
    ];
    for (body, field) in &cases {
        let r = post(addr, "/v1/jobs", body).await;
        assert_eq!(r.status, 422, "{body}: {}", r.text());
        assert!(
            named(&r.json()).contains(&field.to_string()),
            "{body}: {}",
            r.text()
        );
    }
    // 40 impacts at 2 contact e besides the campaign: 120 > 100.
    let r = post(
        addr,
        "/v1/jobs",
        &pendulum(json!({ "impacts": 40, "calibrate_e": [0.5, 1] })),
    )
    .await;
    assert_eq!(r.status, 422, "{}", r.text());
    let r = r.json();
    assert_eq!(
        (r["field"].as_str(), r["limit"].as_str()),
        (Some("impacts"), Some("max_pendulum_impacts"))
    );
    assert_eq!(
        (r["max"].as_u64(), r["requested"].as_u64()),
        (Some(100), Some(120))
    );
    assert_eq!(
        get(addr, "/v1/jobs").await.json()["total"],
        0,
        "nothing queued"
    );
    // Two impacts at each of two contact e leave too few accepted ones to fit.
    let job = submit(
        addr,
        &pendulum(json!({ "impacts": 2, "calibrate_e": [0.5, 1] })),
    )
    .await;
    let view = wait_for(addr, &job, is_final).await;
    assert_eq!(view["status"], "failed", "{view}");
    let error = view["error"].as_str().unwrap();
    assert!(error.contains("too few accepted impacts"), "{error}");
    let impacts = get(addr, &format!("/v1/jobs/{job}/impacts.csv")).await;
    assert_eq!(
        csv_rows(&impacts.text()).len(),
        0,
        "nothing stored of a failed job"
    );
    server.stop().await.unwrap();
}

crate::common::on_both_backends!(
    pendulum_job_runs_and_downloads,
    pendulum_bad_fields_limits_and_failure,
);
