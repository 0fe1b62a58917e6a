//! `repose material check` exits 0 with every derived quantity for a valid file and 2 with the
//! problems for an invalid one; `repose material population` reports the grading comparison.

use std::process::Command;

fn repose(args: &[&str]) -> (Option<i32>, serde_json::Value) {
    let out = Command::new(env!("CARGO_BIN_EXE_repose"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code(),
        serde_json::from_slice(&out.stdout).unwrap_or(serde_json::Value::Null),
    )
}

#[test]
fn check_valid_and_invalid() {
    let m2 = format!("{}/examples/materials/m2.json", env!("CARGO_MANIFEST_DIR"));
    let (code, v) = repose(&["material", "check", &m2]);
    assert_eq!(code, Some(0));
    assert_eq!(v["valid"], true);
    for key in ["d10_mm", "d30_mm", "d50_mm", "d60_mm", "cu", "cc", "uscs"] {
        assert!(!v["grading"][key].is_null(), "{key}");
    }
    assert!(v["restitution"]["records"].as_array().unwrap().len() > 10);
    assert!(v["restitution"]["summary"]["median"].is_number());
    assert!(v["deposit"]["alpha1_deg"]["q3"].is_number());

    let dir = std::env::temp_dir().join(format!("repose-cli-material-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.json");
    let text =
        std::fs::read_to_string(&m2)
            .unwrap()
            .replacen("\"poisson\": 0.25", "\"poisson\": 0.75", 1);
    std::fs::write(&bad, text).unwrap();
    let (code, v) = repose(&["material", "check", bad.to_str().unwrap()]);
    assert_eq!(code, Some(2));
    assert_eq!(v["valid"], false);
    assert_eq!(v["errors"][0]["path"], "poisson");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn population_reports_the_curve() {
    let m3 = format!("{}/examples/materials/m3.json", env!("CARGO_MANIFEST_DIR"));
    let (code, v) = repose(&["material", "population", &m3, "--seed", "3"]);
    assert_eq!(code, Some(0));
    assert!(v["max_deviation_pct"].as_f64().unwrap() < 2.0);
    assert!(v["curve"].as_array().unwrap().len() >= 5);
    assert!(v["relative_errors"]["cc"].is_number());
}

/// `repose plot grading|restitution` write the material's figures (their content is checked in
/// tests/suite/figures.rs).
#[test]
fn plot_writes_the_material_figures() {
    let m2 = format!("{}/examples/materials/m2.json", env!("CARGO_MANIFEST_DIR"));
    let dir = std::env::temp_dir().join(format!("repose-cli-plot-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for figure in ["grading", "restitution"] {
        let out = dir.join(format!("{figure}.svg"));
        let (code, _) = repose(&[
            "plot",
            figure,
            "--material",
            &m2,
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(code, Some(0), "{figure}");
        assert!(std::fs::read_to_string(&out).unwrap().starts_with("<svg"));
    }
}

/// `repose material twin` (cross-check of determinism): the same twin lab on one thread and on
/// two is the same file, bit for bit; each test records eight directions on seeds 1000001 on;
/// a count of tests out of range is refused with the flag named.
#[test]
fn twin_records_are_deterministic_and_bounded() {
    let dir = std::env::temp_dir().join(format!("repose-cli-twin-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let run = |threads: &str, out: &std::path::Path| {
        let status = Command::new(env!("CARGO_BIN_EXE_repose"))
            .env("RAYON_NUM_THREADS", threads)
            .args(["material", "twin", "--bundled", "m2", "--tests", "2"])
            .args(["--fill-mass-fraction", "0.06", "--stiffness-scale", "3e-4"])
            .args([
                "--lift-speed-m-s",
                "0.2",
                "--rest-speed-m-s",
                "0.1",
                "--out",
            ])
            .arg(out)
            .status()
            .unwrap();
        assert!(status.success());
        std::fs::read_to_string(out).unwrap()
    };
    let one = run("1", &dir.join("one.json"));
    let two = run("2", &dir.join("two.json"));
    assert_eq!(one, two, "the thread count changed the twin");
    let v: serde_json::Value = serde_json::from_str(&one).unwrap();
    let tests = v["tests"].as_array().unwrap();
    assert_eq!(tests.len(), 2);
    for (k, t) in tests.iter().enumerate() {
        assert_eq!(t["seed"], 1_000_001 + k as u64);
        assert_eq!(t["alpha1_deg"].as_array().unwrap().len(), 8);
        assert_eq!(t["alpha2_deg"].as_array().unwrap().len(), 8);
    }
    assert_eq!(v["friction_deg"], 30.0);
    let out = dir.join("none.json");
    let (code, v) = repose(&[
        "material",
        "twin",
        "--bundled",
        "m2",
        "--tests",
        "0",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(2));
    assert!(v["error"].as_str().unwrap().starts_with("--tests"), "{v}");
    assert!(!out.exists());
    std::fs::remove_dir_all(&dir).ok();
}

/// `repose material bundle` refuses a radius floor that some stone cannot hold (exit 2, the
/// flag and the stone named) instead of writing a template without spheres.
#[test]
fn bundle_refuses_a_floor_no_sphere_fits() {
    let dir = std::env::temp_dir().join(format!("repose-cli-bundle-{}", std::process::id()));
    let (code, v) = repose(&[
        "material",
        "bundle",
        "--out",
        dir.to_str().unwrap(),
        "--only",
        "m2",
        "--templates",
        "2",
        "--min-radius",
        "0.29",
    ]);
    assert_eq!(code, Some(2), "{v}");
    let error = v["error"].as_str().unwrap();
    assert!(error.starts_with("--min-radius: stone rounded-"), "{error}");
    assert!(!dir.join("m2.json").exists());
    std::fs::remove_dir_all(&dir).ok();
}
