//! `repose pendulum`: a campaign of the bundled M2's clumps as JSON; bad input exits 2 with a
//! JSON error naming the flag.

use std::process::Command;

fn pendulum(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_repose"))
        .arg("pendulum")
        .args([
            "--material",
            concat!(env!("CARGO_MANIFEST_DIR"), "/examples/materials/m2.json"),
        ])
        .args(args)
        .output()
        .expect("repose pendulum runs")
}

#[test]
fn a_campaign_prints_every_impact_and_both_summaries() {
    let o = pendulum(&["--impacts", "4", "--seed", "3"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON");
    let impacts = v["impacts"].as_array().expect("impacts");
    assert_eq!(impacts.len(), 4);
    assert_eq!(v["grains"].as_array().map(Vec::len), Some(4));
    for i in impacts {
        let e = i[2]["result"]["e_velocity"].as_f64().expect("e");
        assert!(e > 0.0 && e <= 0.905, "{e}");
        assert!(i[2]["contacts"].as_u64().is_some_and(|c| c >= 1));
    }
    // The lab's own records, summarised by the same code.
    assert_eq!(v["lab"]["n"], 20);
    assert_eq!(v["setup"]["restitution"], 0.9);
}

#[test]
fn bad_options_name_their_flag() {
    let o = pendulum(&["--impacts", "0"]);
    assert_eq!(o.status.code(), Some(2));
    let e: serde_json::Value = serde_json::from_slice(&o.stdout).expect("error JSON");
    assert_eq!(e["flag"], "--impacts");
    // The setup's ranges are checked before the run and named as their flags.
    for (flag, value) in [
        ("--release-deg", "80"),
        ("--start-deg", "20"),
        ("--string-length-m", "0"),
        ("--max-spin-share", "1.5"),
    ] {
        let o = pendulum(&[flag, value]);
        assert_eq!(o.status.code(), Some(2), "{flag}");
        let e: serde_json::Value = serde_json::from_slice(&o.stdout).expect("error JSON");
        assert_eq!(e["flag"], flag, "{e}");
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(
            stderr.contains(&format!("error: {flag}: must be in")),
            "{stderr}"
        );
    }
}
