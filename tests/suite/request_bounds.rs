//! Issue 33, item 2: a property test over the whole job-request surface. Arbitrary values in
//! every numeric field of a job request (each integer's zero and maximum among them) and in
//! any one numeric field of the material it names go through the materials check, the
//! request's validation and the planning of the job's first step: the outcome is either a 4xx
//! naming a field, or a plan whose runs, seeds and spheres lie within the server's limits.
//! Analytic tier: bounds that must hold exactly.

use proptest::prelude::*;
use repose::material::{self, BundledMaterial};
use repose::service::Limits;
use repose::service::request::{
    FrictionDeg, JobKind, JobRequest, design, estimated_spheres, job_spec,
};
use serde_json::{Map, Value, json};

/// Integers as a client may send them: small, near a limit, and each width's extremes.
fn any_u32() -> impl Strategy<Value = u32> {
    prop_oneof![
        Just(0u32),
        Just(1),
        Just(u32::MAX),
        Just(1 << 30),
        Just(1 << 16),
        0u32..64,
        any::<u32>()
    ]
}

/// Finite numbers as JSON carries them, the awkward ones first.
fn any_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(0.0),
        Just(-0.0),
        Just(-1.0),
        Just(1e-300),
        Just(1e300),
        Just(f64::MAX),
        Just(f64::MIN_POSITIVE),
        Just(u32::MAX as f64),
        -100.0f64..100.0,
        any::<f64>().prop_filter("finite", |v| v.is_finite()),
    ]
}

/// The JSON paths of every number in `v`.
fn number_paths(v: &Value, at: &mut Vec<Value>, out: &mut Vec<Vec<Value>>) {
    match v {
        Value::Number(_) => out.push(at.clone()),
        Value::Array(items) => items.iter().enumerate().for_each(|(i, x)| {
            at.push(json!(i));
            number_paths(x, at, out);
            at.pop();
        }),
        Value::Object(map) => map.iter().for_each(|(k, x)| {
            at.push(json!(k));
            number_paths(x, at, out);
            at.pop();
        }),
        _ => {}
    }
}

fn at_path<'a>(v: &'a mut Value, path: &[Value]) -> &'a mut Value {
    path.iter().fold(v, |v, key| match key {
        Value::Number(i) => &mut v[i.as_u64().unwrap_or(0) as usize],
        Value::String(k) => &mut v[k.as_str()],
        _ => v,
    })
}

fn m2() -> Value {
    serde_json::from_str(&material::bundled_json(BundledMaterial::M2)).unwrap()
}

fn limits() -> Limits {
    Limits {
        max_runs_per_job: 200,
        max_spheres_per_run: 20_000,
        ..Limits::default()
    }
}

prop_compose! {
    fn any_request()(
        kind in prop::option::of(prop_oneof![Just(JobKind::Sweep), Just(JobKind::Calibration)]),
        friction in prop::option::of(prop::collection::vec(any_f64(), 0..12)),
        replicates in prop::option::of(any_u32()),
        range in prop::option::of([any_f64(), any_f64()]),
        design_points in prop::option::of(any_u32()),
        step_points in prop::option::of(any_u32()),
        target in prop::option::of(any_f64()),
        max_runs in prop::option::of(any_u32()),
        fill in prop::option::of(any_f64()),
        stiffness in prop::option::of(any_f64()),
        time_step in prop::option::of(any_f64()),
        lift in prop::option::of(any_f64()),
        rest in prop::option::of(any_f64()),
        spheres_per_clump in prop::option::of(any_u32()),
        candidates in prop::option::of(any_u32()),
    ) -> JobRequest {
        let mut fidelity = Map::new();
        let knobs = [
            ("fill_mass_fraction", fill.map(|v| json!(v))),
            ("stiffness_scale", stiffness.map(|v| json!(v))),
            ("time_step_fraction", time_step.map(|v| json!(v))),
            ("lift_speed_m_s", lift.map(|v| json!(v))),
            ("rest_speed_m_s", rest.map(|v| json!(v))),
            ("spheres_per_clump", spheres_per_clump.map(|v| json!(v))),
            ("fill_candidates", candidates.map(|v| json!(v))),
        ];
        for (knob, value) in knobs {
            if let Some(v) = value {
                fidelity.insert(knob.to_string(), v);
            }
        }
        JobRequest {
            material_id: "m-1".to_string(),
            kind,
            friction_deg: friction.map(FrictionDeg::List),
            replicates,
            objective: None,
            friction_range_deg: range,
            design_points,
            step_points,
            target_interval_deg: target,
            max_runs,
            fidelity: Some(fidelity),
            ..JobRequest::default()
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn request_bounds_hold_for_any_request_and_material(
        request in any_request(),
        field in any::<prop::sample::Index>(),
        value in any_f64(),
        change_material in any::<bool>(),
    ) {
        let mut definition = m2();
        if change_material {
            let mut paths = Vec::new();
            number_paths(&definition, &mut Vec::new(), &mut paths);
            *at_path(&mut definition, &paths[field.index(paths.len())]) = json!(value);
        }
        let (report, checked) = material::check(&definition.to_string());
        let Some(material) = checked else {
            // A refused material names where it is wrong.
            prop_assert!(!report.errors.is_empty());
            return Ok(());
        };
        let limits = limits();
        match job_spec(&request, &material, &limits) {
            Err(e) => {
                let status = e.status().as_u16();
                prop_assert!((400..500).contains(&status), "{e}: {status}");
                let body = e.body();
                let field = body["field"].as_str().unwrap_or_default();
                prop_assert!(!field.is_empty(), "{body}");
            }
            Ok(spec) => {
                prop_assert!(spec.planned_runs() <= limits.max_runs_per_job as u64);
                let first = design(&spec.plan).len() as u64 * spec.seeds().count() as u64;
                prop_assert!(first <= spec.planned_runs(), "first step {first}");
                let spheres = estimated_spheres(&material, &spec.fidelity);
                prop_assert!(spheres > 0 && spheres <= limits.max_spheres_per_run as u64);
            }
        }
    }
}
