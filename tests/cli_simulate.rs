//! `repose simulate` refuses out-of-range knobs before running, naming the flag, with exit 2.

use std::process::Command;

#[test]
fn bad_inputs_name_the_flag() {
    let m2 = format!("{}/examples/materials/m2.json", env!("CARGO_MANIFEST_DIR"));
    for (flag, extra) in [
        ("--friction-deg", vec!["--friction-deg", "95"]),
        (
            "--fill-mass-fraction",
            vec!["--friction-deg", "30", "--fill-mass-fraction", "1.5"],
        ),
        (
            "--restitution",
            vec!["--friction-deg", "30", "--restitution", "0"],
        ),
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_repose"))
            .args(["simulate", "--material", m2.as_str(), "--quiet"])
            .args(&extra)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{flag}");
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert!(v["error"].as_str().unwrap().starts_with(flag), "{v}");
    }
}
