//! The API contract against the running server. Cross-check tier: every JSON body the real app
//! returns, for the routes and statuses a client meets (success, malformed, invalid, missing,
//! wrong method, conflict), must validate against the schema `openapi.yaml` gives for that route
//! and status. The schemas are JSON Schema draft 4 as OpenAPI 3.0 uses it, `nullable: true`
//! read as OpenAPI defines it (null allowed besides the type); response objects list their
//! fields with `additionalProperties: false`, so a field the code adds or renames fails here.

mod common;

use common::{
    call, get, heap_fidelity, is_final, m2, post, start_with_m2, submit, tiny_fidelity, wait_for,
};
use repose::service::Limits;
use repose::service::client::Response;
use serde_json::{Map, Value, json};

/// openapi.yaml as JSON, `nullable` rewritten into draft-4 types.
struct Contract {
    spec: Value,
}

impl Contract {
    fn load() -> Self {
        let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/openapi.yaml"))
            .expect("openapi.yaml");
        let mut spec: Value = serde_yaml_ng::from_str(&text).expect("openapi.yaml parses");
        nullable_to_draft4(&mut spec);
        Self { spec }
    }

    /// Follows a local `$ref` ("#/a/b") to the object it names.
    fn resolve<'a>(&'a self, v: &'a Value) -> &'a Value {
        match v.get("$ref").and_then(Value::as_str) {
            Some(r) => self
                .spec
                .pointer(r.trim_start_matches('#'))
                .unwrap_or_else(|| panic!("openapi.yaml: {r} does not resolve")),
            None => v,
        }
    }

    /// The JSON schema of the response of `method` `path` (a path of the document, with its
    /// `{id}`) with `status`.
    fn response_schema(&self, path: &str, method: &str, status: u16) -> Value {
        let op = &self.spec["paths"][path][method];
        assert!(op.is_object(), "openapi.yaml has no {method} {path}");
        let response = op["responses"]
            .get(status.to_string())
            .unwrap_or_else(|| panic!("openapi.yaml: {method} {path} does not list {status}"));
        self.resolve(response)["content"]["application/json"]["schema"].clone()
    }

    /// Validates `body` against `schema`, whose references point into the document.
    fn validate(&self, what: &str, schema: Value, body: &Value) {
        let root = json!({ "allOf": [schema], "components": self.spec["components"] });
        let validator = jsonschema::draft4::new(&root).expect("a valid draft-4 schema");
        let errors: Vec<String> = validator
            .iter_errors(body)
            .map(|e| format!("{} at {}", e, e.instance_path()))
            .collect();
        assert!(errors.is_empty(), "{what}: {errors:#?}\nbody: {body:#}");
    }

    /// Asserts that `response` has `status` and that its body matches the schema for it.
    fn expect(&self, method: &str, path: &str, status: u16, response: &Response) {
        assert_eq!(
            response.status,
            status,
            "{method} {path}: {}",
            response.text()
        );
        self.check(method, path, status, &response.json());
    }

    fn check(&self, method: &str, path: &str, status: u16, body: &Value) {
        let schema = self.response_schema(path, method, status);
        self.validate(&format!("{method} {path} {status}"), schema, body);
    }

    /// A 405 body (the route exists, not with this method) against the error schema.
    fn check_error(&self, what: &str, body: &Value) {
        self.validate(what, json!({ "$ref": "#/components/schemas/Error" }), body);
    }
}

/// OpenAPI 3.0's `nullable: true` beside `type: T` means `type: [T, "null"]` in JSON Schema.
fn nullable_to_draft4(v: &mut Value) {
    match v {
        Value::Object(map) => {
            if map.remove("nullable") == Some(Value::Bool(true)) {
                allow_null(map);
            }
            map.values_mut().for_each(nullable_to_draft4);
        }
        Value::Array(items) => items.iter_mut().for_each(nullable_to_draft4),
        _ => {}
    }
}

fn allow_null(map: &mut Map<String, Value>) {
    if let Some(Value::String(t)) = map.get("type").cloned() {
        map.insert("type".to_string(), json!([t, "null"]));
    }
    if let Some(Value::Array(values)) = map.get_mut("enum") {
        values.push(Value::Null);
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn every_response_matches_its_schema() {
    let contract = Contract::load();
    let (server, addr, m2_id) = start_with_m2("contract", 2, Limits::default()).await;

    let health = get(addr, "/health").await;
    contract.check("get", "/health", health.status, &health.json());

    let created = call(addr, "POST", "/v1/materials", Some(&m2())).await;
    contract.check("post", "/v1/materials", created.status, &created.json());
    let listed = get(addr, "/v1/materials").await;
    contract.check("get", "/v1/materials", listed.status, &listed.json());
    let material = get(addr, &format!("/v1/materials/{m2_id}")).await;
    contract.check(
        "get",
        "/v1/materials/{id}",
        material.status,
        &material.json(),
    );
    let missing = get(addr, "/v1/materials/m-000000000000").await;
    contract.expect("get", "/v1/materials/{id}", 404, &missing);
    let bad_material = call(addr, "POST", "/v1/materials", Some("{\"name\": 1")).await;
    contract.expect("post", "/v1/materials", 400, &bad_material);
    let invalid_material = post(addr, "/v1/materials", &json!({ "schema_version": 1 })).await;
    contract.expect("post", "/v1/materials", 422, &invalid_material);

    // A sweep whose runs leave no deposit, and a calibration that heaps: both summaries.
    let sweep = json!({ "material_id": m2_id, "kind": "sweep", "friction_deg": [30],
                        "replicates": 1, "fidelity": tiny_fidelity() });
    let queued = post(addr, "/v1/jobs", &sweep).await;
    contract.check("post", "/v1/jobs", queued.status, &queued.json());
    let sweep_id = queued.json()["id"].as_str().expect("id").to_string();
    let calibration = submit(
        addr,
        &json!({ "material_id": m2_id, "kind": "calibration", "friction_range_deg": [20, 40],
                 "design_points": 2, "step_points": 0, "replicates": 1,
                 "fidelity": heap_fidelity() }),
    )
    .await;
    let in_flight = get(addr, &format!("/v1/jobs/{calibration}")).await;
    contract.check("get", "/v1/jobs/{id}", in_flight.status, &in_flight.json());
    for id in [&sweep_id, &calibration] {
        let done = wait_for(addr, id, is_final).await;
        assert!(
            done["status"] == "succeeded" || done["status"] == "failed",
            "{done}"
        );
        contract.check("get", "/v1/jobs/{id}", 200, &done);
        let conflict = call(addr, "POST", &format!("/v1/jobs/{id}/cancel"), None).await;
        contract.expect("post", "/v1/jobs/{id}/cancel", 409, &conflict);
    }
    let jobs = get(addr, "/v1/jobs?limit=10").await;
    contract.check("get", "/v1/jobs", jobs.status, &jobs.json());

    let to_cancel = submit(addr, &sweep).await;
    let cancelled = call(addr, "POST", &format!("/v1/jobs/{to_cancel}/cancel"), None).await;
    contract.check(
        "post",
        "/v1/jobs/{id}/cancel",
        cancelled.status,
        &cancelled.json(),
    );

    for (path, status) in [
        ("/v1/jobs?limit=abc", 400),
        ("/v1/jobs?limit=0", 422),
        ("/v1/jobs?status=done", 422),
    ] {
        let r = get(addr, path).await;
        contract.expect("get", "/v1/jobs", status, &r);
    }
    let unknown_job = get(addr, "/v1/jobs/j-000000000000").await;
    contract.expect("get", "/v1/jobs/{id}", 404, &unknown_job);
    let malformed_job = call(addr, "POST", "/v1/jobs", Some("[")).await;
    contract.expect("post", "/v1/jobs", 400, &malformed_job);
    let invalid_job = post(
        addr,
        "/v1/jobs",
        &json!({ "material_id": m2_id, "kind": "x" }),
    )
    .await;
    contract.expect("post", "/v1/jobs", 422, &invalid_job);
    let no_material = post(
        addr,
        "/v1/jobs",
        &json!({ "material_id": "m-0", "kind": "sweep",
                                                      "friction_deg": [30] }),
    )
    .await;
    contract.expect("post", "/v1/jobs", 404, &no_material);
    let wrong_method = call(addr, "DELETE", "/v1/jobs", None).await;
    assert_eq!(wrong_method.status, 405);
    contract.check_error("DELETE /v1/jobs 405", &wrong_method.json());

    server.stop().await.unwrap();
}
