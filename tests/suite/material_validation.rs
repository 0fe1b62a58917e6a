//! Validation of material definitions: each problem the materials issue lists is reported with
//! its JSON path, all at once, and the file is refused (exit 2 from `repose material check`).

use repose::material::{BundledMaterial, ValidationError, bundled_json, parse};
use serde_json::{Value, json};

fn m2() -> Value {
    serde_json::from_str(&bundled_json(BundledMaterial::M2)).unwrap()
}

fn errors(v: &Value) -> Vec<ValidationError> {
    parse(&v.to_string()).err().unwrap_or_default()
}

fn has(errors: &[ValidationError], path: &str, words: &str) -> bool {
    errors
        .iter()
        .any(|e| e.path == path && e.message.contains(words))
}

#[test]
fn bundled_material_is_valid() {
    assert!(errors(&m2()).is_empty());
}

#[test]
fn grading_problems() {
    let mut v = m2();
    v["grading"][2]["passing_pct"] = json!(5.0);
    let e = errors(&v);
    assert!(has(&e, "grading[2].passing_pct", "cannot fall"), "{e:?}");

    let mut v = m2();
    v["grading"][1]["size_mm"] = json!(1.0);
    assert!(has(&errors(&v), "grading[1].size_mm", "fine to coarse"));

    let mut v = m2();
    v["grading"][3]["passing_pct"] = json!(120.0);
    assert!(has(&errors(&v), "grading[3].passing_pct", "[0, 100]"));

    let mut v = m2();
    v["grading"] = json!([{"size_mm": 10.0, "passing_pct": 50.0}]);
    assert!(has(&errors(&v), "grading", "at least two sieves"));

    let mut v = m2();
    v["grading"] =
        json!([{"size_mm": 10.0, "passing_pct": 20.0}, {"size_mm": 20.0, "passing_pct": 100.0}]);
    assert!(has(&errors(&v), "grading", "never reaches 10%"));

    let mut v = m2();
    v["grading"] =
        json!([{"size_mm": 10.0, "passing_pct": 0.0}, {"size_mm": 20.0, "passing_pct": 50.0}]);
    assert!(has(&errors(&v), "grading", "never reaches 60%"));
}

#[test]
fn clump_problems() {
    let mut v = m2();
    v["clumps"][0]["spheres"] = json!([]);
    v["clumps"][1]["spheres"][2][3] = json!(-0.1);
    v["clumps"][2]["spheres"] = json!([[0.0, 0.0, 0.0, 1.0], [5.0, 0.0, 0.0, 1.0]]);
    v["clumps"][3]["weight"] = json!(0.0);
    v["clumps"][4]["source_volume"] = json!(-1.0);
    let e = errors(&v);
    assert!(has(&e, "clumps[0].spheres", "at least one sphere"), "{e:?}");
    assert!(has(&e, "clumps[1].spheres[2]", "radius"), "{e:?}");
    assert!(has(&e, "clumps[2].spheres", "one body"), "{e:?}");
    assert!(has(&e, "clumps[3].weight", "positive"), "{e:?}");
    assert!(has(&e, "clumps[4].source_volume", "positive"), "{e:?}");
    let mut v = m2();
    v["clumps"] = json!([]);
    assert!(has(&errors(&v), "clumps", "at least one"));
}

#[test]
fn physical_values_restitution_and_angles() {
    let mut v = m2();
    v["density_kg_m3"] = json!(-2650.0);
    v["youngs_pa"] = json!(0.0);
    v["poisson"] = json!(0.7);
    v["wall"]["friction_deg"] = json!(95.0);
    v["wall"]["plate_friction_deg"] = json!(-3.0);
    v["restitution"]["values"] = json!([1.2]);
    v["restitution"]["pendulum"][0]["m_a_kg"] = json!(-1.0);
    v["deposit"][1]["alpha1_deg"][3] = json!(0.0);
    v["deposit"][0]["alpha2_deg"][7] = json!(91.0);
    v["test"]["plate_diameter_mm"] = json!(100.0);
    v["test"]["friction_range_deg"] = json!([40.0, 20.0]);
    v["test"]["fill_mass_kg"] = json!(0.0);
    let e = errors(&v);
    for (path, words) in [
        ("density_kg_m3", "greater than 0"),
        ("youngs_pa", "greater than 0"),
        ("poisson", "(-1, 0.5)"),
        ("wall.friction_deg", "[0, 90)"),
        ("wall.plate_friction_deg", "[0, 90)"),
        ("restitution.values[0]", "[0, 1]"),
        ("restitution.pendulum[0].m_a_kg", "positive"),
        ("deposit[1].alpha1_deg[3]", "(0, 90)"),
        ("deposit[0].alpha2_deg[7]", "(0, 90)"),
        ("test.plate_diameter_mm", "wider than the cylinder"),
        ("test.friction_range_deg", "low < high"),
        ("test.fill_mass_kg", "greater than 0"),
    ] {
        assert!(has(&e, path, words), "{path}: {e:?}");
    }
    assert!(e.len() >= 11, "all problems at once: {e:?}");
}

#[test]
fn unknown_fields_and_types() {
    let mut v = m2();
    v["colour"] = json!("grey");
    v["wall"]["roughness"] = json!(1);
    let e = errors(&v);
    assert!(
        has(&e, "colour", "unknown field") && has(&e, "wall.roughness", "unknown field"),
        "{e:?}"
    );

    let mut v = m2();
    v["grading"][0]["passing_pct"] = json!("ten");
    let e = errors(&v);
    assert_eq!(e.len(), 1);
    assert!(e[0].path.starts_with("grading[0]"), "{e:?}");

    let mut v = m2();
    v["grading"][0]["mesh"] = json!(3);
    assert!(errors(&v)[0].message.contains("unknown field"));

    // Unknown fields at every depth come together, with the semantic problems.
    let mut v = m2();
    v["grading"][1]["mesh"] = json!(3);
    v["clumps"][2]["colour"] = json!("red");
    v["restitution"]["pendulum"][4]["angle"] = json!(1);
    v["test"]["lid"] = json!(true);
    v["poisson"] = json!(0.9);
    let e = errors(&v);
    for path in [
        "grading[1].mesh",
        "clumps[2].colour",
        "restitution.pendulum[4].angle",
        "test.lid",
    ] {
        assert!(has(&e, path, "unknown field"), "{path}: {e:?}");
    }
    assert!(has(&e, "poisson", "(-1, 0.5)"), "{e:?}");

    let e = parse("{ not json").unwrap_err();
    assert_eq!(e.len(), 1);

    let mut v = m2();
    v["schema_version"] = json!(7);
    assert!(has(&errors(&v), "schema_version", "schema 1"));
    let mut v = m2();
    v["restitution"] = json!({});
    assert!(has(
        &errors(&v),
        "restitution",
        "pendulum records or measured values"
    ));
}

/// NaN cannot be written in JSON; a huge number that overflows to infinity is refused as a
/// type error, and non-finite values in clump coordinates are caught by validation.
#[test]
fn non_finite_values() {
    let text = bundled_json(BundledMaterial::M2).replacen(
        "\"density_kg_m3\": 2650.0",
        "\"density_kg_m3\": 1e999",
        1,
    );
    assert!(parse(&text).is_err());
}

/// Issue 34, item 5: the lab's alpha1 protocol is part of the test description. A window of
/// flank in mm must be positive and within the plate's radius; a valid one sets the simulated
/// test's window in d50 (31 mm on M2's 12.4 mm d50: 2.5 grains), and none leaves the default
/// 4 (analytic tier: the conversion).
#[test]
fn the_alpha1_window_is_the_labs_protocol() {
    for bad in [json!(0.0), json!(-5.0), json!(104.0)] {
        let mut v = m2();
        v["test"]["alpha1_window_mm"] = bad.clone();
        assert!(
            has(&errors(&v), "test.alpha1_window_mm", "plate's radius"),
            "{bad}: {:?}",
            errors(&v)
        );
    }
    let window = |v: &Value| {
        let m = repose::material::Material::new(parse(&v.to_string()).unwrap()).unwrap();
        let d50 = m.grading.summary().unwrap().d50_mm;
        let inputs = repose::deposit::TestInputs::for_material(
            &m,
            30.0,
            1,
            repose::deposit::Fidelity::default(),
        );
        (inputs.measure.window_grains, d50)
    };
    let mut v = m2();
    v["test"]["alpha1_window_mm"] = json!(31.0);
    let (grains, d50) = window(&v);
    assert!(
        (grains - 31.0 / d50).abs() < 1e-12,
        "{grains} for d50 {d50}"
    );
    assert!((d50 - 12.4).abs() < 0.05);
    assert_eq!(window(&m2()).0, repose::deposit::DEFAULT_WINDOW_GRAINS);
}

/// A contact e calibrated to the pendulum (`restitution.contact_e`) is what the deposit tests
/// simulate with, and the material says so; without it, the mean of the accepted records (the
/// paper's practice). Out of (0, 1] it is refused, naming the field.
#[test]
fn a_calibrated_contact_e_replaces_the_records_mean() {
    use repose::material::{Material, RestitutionSource};
    let restitution = |v: &Value| {
        let m = Material::new(parse(&v.to_string()).unwrap()).unwrap();
        let inputs = repose::deposit::TestInputs::for_material(
            &m,
            30.0,
            1,
            repose::deposit::Fidelity::default(),
        );
        (m.contact_restitution(), inputs.restitution)
    };
    let (raw, e) = restitution(&m2());
    assert_eq!(raw.source, RestitutionSource::LabMean);
    assert!((raw.e - 0.896).abs() < 0.001 && e == raw.e, "{raw:?}");
    let mut v = m2();
    v["restitution"]["contact_e"] = json!(0.93);
    let (calibrated, e) = restitution(&v);
    assert_eq!(calibrated.source, RestitutionSource::Calibrated);
    assert!(calibrated.e == 0.93 && e == 0.93, "{calibrated:?}");
    for bad in [json!(0.0), json!(1.5), json!(-0.2)] {
        let mut v = m2();
        v["restitution"]["contact_e"] = bad.clone();
        assert!(
            has(&errors(&v), "restitution.contact_e", "(0, 1]"),
            "{bad}: {:?}",
            errors(&v)
        );
    }
}
