//! The material file's published JSON Schema (`schemas/material.schema.json`, draft 4, for
//! editors that validate a lab's file as it is typed). Cross-check tier: it is the schema
//! `openapi.yaml` gives the API's `Material` (the same object, the file adding only `$schema`
//! and `title`), the bundled materials validate against it, and a file the server refuses for
//! a field's type, bound or name fails it too.

use repose::material::{BundledMaterial, bundled_json};
use serde_json::{Value, json};

fn schema_file() -> Value {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/schemas/material.schema.json");
    serde_json::from_str(&std::fs::read_to_string(path).expect("the schema file")).expect("JSON")
}

#[test]
fn the_schema_file_is_openapi_s_material_schema() {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/openapi.yaml"))
        .expect("openapi.yaml");
    let spec: Value = serde_yaml_ng::from_str(&text).expect("openapi.yaml parses");
    let mut file = schema_file();
    let object = file.as_object_mut().expect("an object");
    assert_eq!(
        object.remove("$schema"),
        Some(json!("http://json-schema.org/draft-04/schema#"))
    );
    assert!(object.remove("title").is_some());
    assert_eq!(
        &file, &spec["components"]["schemas"]["Material"],
        "schemas/material.schema.json differs from openapi.yaml's Material"
    );
}

#[test]
fn bundled_materials_validate_and_refused_files_fail() {
    let validator = jsonschema::draft4::new(&schema_file()).expect("a draft-4 schema");
    for m in [
        BundledMaterial::M1,
        BundledMaterial::M2,
        BundledMaterial::M3,
    ] {
        let material: Value = serde_json::from_str(&bundled_json(m)).expect("JSON");
        let errors: Vec<String> = validator
            .iter_errors(&material)
            .map(|e| e.to_string())
            .collect();
        assert!(errors.is_empty(), "{m:?}: {errors:?}");
    }
    let m2: Value = serde_json::from_str(&bundled_json(BundledMaterial::M2)).expect("JSON");
    let refused = |path: &str, value: Value| {
        let mut v = m2.clone();
        *v.pointer_mut(path).expect("the path exists") = value;
        v
    };
    let mut unknown = m2.clone();
    unknown["colour"] = json!("grey");
    for (why, bad) in [
        ("unknown field", unknown),
        ("negative density", refused("/density_kg_m3", json!(-1.0))),
        ("density as text", refused("/density_kg_m3", json!("2650"))),
        ("contact e above 1", {
            let mut v = m2.clone();
            v["restitution"]["contact_e"] = json!(1.5);
            v
        }),
    ] {
        assert!(!validator.is_valid(&bad), "{why} passed the schema");
    }
}
