//! Every stored run records the engine that computed it, and a job resumed on another engine
//! recomputes that engine's runs instead of mixing two engines in one result (cross-check
//! tier: the same job's runs against the worker's own fingerprint). The stale run is kept in
//! `superseded_runs` and the job's summary counts it; the summary also names the contact e the
//! runs used and its source.

use crate::common::*;
use repose::deposit::Fidelity;
use repose::service::db::RunRow;
use repose::service::request::{JobSpec, Plan};
use repose::service::{DEFAULT_LEASE, RunThreads, Store, Worker};

async fn runs_of_another_engine_are_recomputed(backend: Backend) {
    let db = backend.db("engine-fingerprint");
    let store = Store::open(&crate::common::database(&db).await)
        .await
        .unwrap();
    let state = repose::service::AppState::new(store.clone(), Default::default(), None, None);
    let (material, _) = repose::service::app::submit_material(&state, &m2())
        .await
        .unwrap();
    let spec = JobSpec {
        replicates: 2,
        fidelity: Fidelity {
            fill_mass_fraction: 0.01,
            rest_speed_m_s: 0.05,
            ..Fidelity::default()
        },
        plan: Plan::Sweep {
            friction_deg: vec![25.0],
        },
    };
    let request = serde_json::to_string(&spec).unwrap();
    assert!(
        store
            .insert_job("j-engine", &material.id, "sweep", &request, 2, 10)
            .await
            .unwrap()
    );
    // A run "resumed" from another build: same key, another fingerprint, made-up angles.
    let stale = RunRow {
        friction_deg: 25.0,
        seed: 1,
        status: "succeeded".to_string(),
        result: Some(r#"{"alpha1_deg":[70.0],"alpha2_deg":[60.0]}"#.to_string()),
        alpha1_mean_deg: Some(70.0),
        alpha2_mean_deg: Some(60.0),
        no_deposit: Some(false),
        mass_on_plate_kg: Some(1.0),
        spilled_mass_kg: Some(0.0),
        error: None,
        wall_s: 1.0,
        finished_at: String::new(),
        engine: Some("0000000000000000".to_string()),
        repose_version: Some("0.0.0".to_string()),
        worker: Some("old-host-pid1-000000".to_string()),
    };
    store.insert_run("j-engine", &stale).await.unwrap();

    let worker = Worker::new(store.clone(), 2, RunThreads::Auto, DEFAULT_LEASE).unwrap();
    let name = worker.name().to_string();
    worker.run_until_over("j-engine").await.unwrap();
    let job = store.job("j-engine").await.unwrap().unwrap();
    assert_eq!(job.status, "succeeded", "{:?}", job.error);
    let summary: serde_json::Value = serde_json::from_str(job.summary.as_deref().unwrap()).unwrap();
    assert_eq!(summary["superseded_runs"], 1, "{summary}");
    // The contact e every run used, and where it came from: M2 has no calibrated one.
    assert_eq!(summary["restitution"]["source"], "lab_mean", "{summary}");
    let e = summary["restitution"]["e"].as_f64().unwrap();
    assert!((e - 0.896).abs() < 0.001, "{summary}");
    let engine = summary["engine"].as_str().unwrap().to_string();
    assert_eq!(engine.len(), 16);
    assert_ne!(engine, "0000000000000000");
    let runs = store.runs("j-engine").await.unwrap();
    assert_eq!(runs.len(), 2);
    for r in &runs {
        assert_eq!(r.engine.as_deref(), Some(engine.as_str()));
        assert_eq!(r.repose_version.as_deref(), Some(repose::VERSION));
        assert_ne!(r.alpha1_mean_deg, Some(70.0), "the stale run was reused");
        assert_eq!(r.worker.as_deref(), Some(name.as_str()));
    }
}

crate::common::on_both_backends!(runs_of_another_engine_are_recomputed,);
