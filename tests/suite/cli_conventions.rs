//! The command line's conventions (issue 37): every flag that takes a value says its default
//! (clap's `[default: ...]`, or in words) unless it is required; units on the flags that
//! carry one; the exit codes of `repose --help` (0 success, 1 a failed run, 2 a usage or
//! input error); and errors as one line `error: <flag or field>: <why>` on standard error.

use std::process::{Command, Output};

use crate::common::temp_dir;

fn repose(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_repose"))
        .args(args)
        .output()
        .expect("repose runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn help(path: &[&str]) -> String {
    let mut args = path.to_vec();
    args.push("--help");
    let o = repose(&args);
    assert_eq!(o.status.code(), Some(0), "{path:?}: {}", stderr(&o));
    String::from_utf8(o.stdout).expect("UTF-8 help")
}

/// The names in a help's `Commands:` section (without `help`).
fn subcommands(help: &str) -> Vec<String> {
    help.split("\nCommands:\n")
        .nth(1)
        .map(|rest| {
            rest.lines()
                .take_while(|l| !l.trim().is_empty())
                .filter(|l| l.starts_with("  ") && !l.starts_with("    "))
                .filter_map(|l| l.split_whitespace().next())
                .filter(|name| *name != "help")
                .map(str::to_string)
                .collect()
        })
        .unwrap_or_default()
}

/// Every leaf command's path, `repose` itself left out.
fn leaf_commands() -> Vec<Vec<String>> {
    let mut leaves = Vec::new();
    let mut todo = vec![Vec::<String>::new()];
    while let Some(path) = todo.pop() {
        let args: Vec<&str> = path.iter().map(String::as_str).collect();
        let subs = subcommands(&help(&args));
        if subs.is_empty() {
            leaves.push(path);
        } else {
            for s in subs {
                let mut p = path.clone();
                p.push(s);
                todo.push(p);
            }
        }
    }
    leaves
}

/// A help's options: the long flag, whether it takes a value, and its whole entry's text.
fn options(help: &str) -> Vec<(String, bool, String)> {
    let Some(section) = help.split("\nOptions:\n").nth(1) else {
        return Vec::new();
    };
    let mut entries: Vec<(String, bool, String)> = Vec::new();
    for line in section.lines() {
        let t = line.trim_start();
        let head = t.starts_with("--") || (t.starts_with('-') && t.get(2..4) == Some(", "));
        if head && line.len() - t.len() <= 6 {
            let spec = t.split("  ").next().unwrap_or(t);
            let long = spec
                .split([' ', ','])
                .find(|w| w.starts_with("--"))
                .unwrap_or(spec)
                .to_string();
            entries.push((long, spec.contains('<'), t.to_string()));
        } else if let Some(last) = entries.last_mut() {
            last.2.push(' ');
            last.2.push_str(t);
        }
    }
    entries
}

/// The flags a help's usage line lists outside brackets: the required ones.
fn required(help: &str) -> Vec<String> {
    let usage = help
        .lines()
        .find(|l| l.starts_with("Usage:"))
        .unwrap_or_default();
    let mut depth = 0;
    let outside: String = usage
        .chars()
        .filter(|&c| {
            match c {
                '[' => depth += 1,
                ']' => depth -= 1,
                _ => return depth == 0,
            }
            false
        })
        .collect();
    outside
        .split_whitespace()
        .filter(|w| w.starts_with("--"))
        .map(str::to_string)
        .collect()
}

#[test]
fn cli_conventions_top_level_help_lists_the_exit_codes() {
    let o = repose(&["--help"]);
    assert_eq!(o.status.code(), Some(0));
    let text = String::from_utf8_lossy(&o.stdout);
    for line in [
        "Exit codes:",
        "0  success",
        "1  a run failed",
        "2  usage or input error",
    ] {
        assert!(text.contains(line), "no `{line}` in:\n{text}");
    }
    assert!(text.contains("standard error"), "{text}");
}

#[test]
fn cli_conventions_every_flag_with_a_value_has_help_and_a_default_or_is_required() {
    let leaves = leaf_commands();
    assert!(leaves.len() >= 25, "{leaves:?}");
    let mut missing = Vec::new();
    for path in &leaves {
        let args: Vec<&str> = path.iter().map(String::as_str).collect();
        let text = help(&args);
        let required = required(&text);
        let options = options(&text);
        assert!(
            options.iter().any(|(flag, _, _)| flag == "--help"),
            "{path:?}: no options parsed from\n{text}"
        );
        for (flag, takes_value, entry) in options {
            if !takes_value {
                continue;
            }
            let words = entry.split_once('>').map_or("", |(_, rest)| rest).trim();
            let lower = words.to_lowercase();
            let ok = !words.is_empty() && (lower.contains("default") || lower.contains("required"))
                || required.contains(&flag);
            if !ok {
                missing.push(format!("repose {} {flag}: {entry}", path.join(" ")));
            }
        }
    }
    assert!(
        missing.is_empty(),
        "flags without a default or a required mark:\n{}",
        missing.join("\n")
    );
}

#[test]
fn cli_conventions_flags_say_their_units() {
    for (path, flag, unit) in [
        (&["impact"][..], "--speed", "[m/s]"),
        (&["impact"][..], "--density", "[kg/m^3]"),
        (&["impact"][..], "--restitution", "[-]"),
        (&["pendulum"][..], "--string-length-m", "[m]"),
        (&["pendulum"][..], "--calibrate-e", "[-]"),
        (&["simulate"][..], "--friction-deg", "[deg]"),
        (&["simulate"][..], "--lift-speed-m-s", "[m/s]"),
        (&["simulate"][..], "--fill-mass-fraction", "[-]"),
        (&["measure"][..], "--plate-diameter-mm", "[mm]"),
        (&["worker"][..], "--lease-s", "[s]"),
        (&["serve"][..], "--max-body-bytes", "[bytes]"),
        (&["stone"][..], "--length-mm", "[mm]"),
        (&["material", "population"][..], "--fill-mass-kg", "[kg]"),
    ] {
        let text = help(path);
        let entry = options(&text)
            .into_iter()
            .find(|(f, _, _)| f == flag)
            .unwrap_or_else(|| panic!("{path:?}: no {flag}"));
        assert!(entry.2.contains(unit), "{path:?} {flag}: {}", entry.2);
    }
}

/// `calibrate`'s optional flags leave their defaults to the service's request; the defaults
/// their help writes in words are the service's constants.
#[test]
fn cli_conventions_calibrate_help_states_the_service_s_defaults() {
    use repose::service::request::{
        DEFAULT_BUDGET_ANGLES, DEFAULT_DESIGN_POINTS, DEFAULT_REPLICATES, DEFAULT_STEP_POINTS,
        DEFAULT_TARGET_INTERVAL_DEG,
    };
    let text = help(&["calibrate"]);
    let described = |flag: &str| {
        options(&text)
            .into_iter()
            .find(|(f, _, _)| f == flag)
            .unwrap_or_else(|| panic!("calibrate: no {flag}"))
            .2
    };
    for (flag, default) in [
        ("--replicates", format!("default {DEFAULT_REPLICATES}")),
        (
            "--design-points",
            format!("default {DEFAULT_DESIGN_POINTS}"),
        ),
        ("--step-points", format!("default {DEFAULT_STEP_POINTS}")),
        (
            "--target-interval-deg",
            format!("default {DEFAULT_TARGET_INTERVAL_DEG}"),
        ),
        (
            "--max-runs",
            format!("default {DEFAULT_BUDGET_ANGLES} x replicates"),
        ),
    ] {
        let help = described(flag);
        assert!(help.contains(&default), "{flag}: {help} lacks {default}");
    }
}

#[test]
fn cli_conventions_a_bad_value_exits_2_naming_the_flag_on_stderr() {
    let m2 = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/materials/m2.json");
    // clap's own refusal of a value that does not parse.
    let o = repose(&["impact", "--radius-m", "wide"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--radius-m"), "{}", stderr(&o));
    // repose's range checks, before anything runs.
    for (args, line) in [
        (
            &["pendulum", "--material", m2, "--impacts", "0"][..],
            "error: --impacts: must be in 1..=",
        ),
        (
            &["pendulum", "--material", m2, "--calibrate-e", "0.9,0.5"][..],
            "error: --calibrate-e: the contact e must be ascending",
        ),
        (
            &["pendulum", "--material", m2, "--calibrate-e", "0.9"][..],
            "error: --calibrate-e: give 2 to 20 contact e, got 1",
        ),
        (
            &["pendulum", "--material", m2, "--calibrate-e", "0.5,1.5"][..],
            "error: --calibrate-e: each contact e must be in (0, 1], got 1.5",
        ),
        (
            &[
                "simulate",
                "--material",
                m2,
                "--friction-deg",
                "30",
                "--fill-mass-fraction",
                "2",
            ][..],
            "error: --fill-mass-fraction: ",
        ),
        (
            &["stone", "--flatness", "1.5", "--out", "/nonexistent/s.obj"][..],
            "error: --flatness: ",
        ),
        (
            &[
                "measure",
                "--spheres",
                "/nonexistent/spheres.csv",
                "--grain-diameter-m",
                "1",
            ][..],
            "error: --spheres: ",
        ),
    ] {
        let o = repose(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).starts_with(line), "{args:?}: {}", stderr(&o));
    }
    // A command whose result is JSON also prints the error as JSON on standard output.
    let o = repose(&["pendulum", "--material", m2, "--impacts", "0"]);
    let e: serde_json::Value = serde_json::from_slice(&o.stdout).expect("error JSON");
    assert_eq!(e["flag"], "--impacts");
    assert!(
        e["error"]
            .as_str()
            .is_some_and(|s| s.starts_with("--impacts: "))
    );
}

#[test]
fn cli_conventions_a_bad_material_file_exits_2_naming_the_field() {
    let dir = temp_dir("cli-conventions-material");
    let m2 = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/materials/m2.json");
    let mut material: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(m2).unwrap()).unwrap();
    material["density_kg_m3"] = serde_json::json!(-1.0);
    let bad = dir.join("bad.json");
    std::fs::write(&bad, material.to_string()).unwrap();
    let bad = bad.to_str().unwrap();
    let field = format!("error: {bad}: density_kg_m3: ");
    for args in [
        &["material", "check", bad][..],
        &["simulate", "--material", bad, "--friction-deg", "30"][..],
        &["pendulum", "--material", bad][..],
        &[
            "plot",
            "shapes",
            "--material",
            bad,
            "--out",
            "/nonexistent/x.svg",
        ][..],
    ] {
        let o = repose(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).starts_with(&field), "{args:?}: {}", stderr(&o));
    }
    // The check report stays the JSON of the commands that print JSON.
    let o = repose(&["simulate", "--material", bad, "--friction-deg", "30"]);
    let report: serde_json::Value = serde_json::from_slice(&o.stdout).expect("report JSON");
    assert_eq!(report["valid"], false);
    assert_eq!(report["errors"][0]["path"], "density_kg_m3");
    // A file that cannot be read names its flag.
    let missing = dir.join("missing.json");
    let o = repose(&["pendulum", "--material", missing.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).starts_with("error: --material: cannot read "),
        "{}",
        stderr(&o)
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn cli_conventions_a_failed_run_exits_1_with_its_reason_on_stderr() {
    // An output that cannot be written.
    let o = repose(&["stone", "--out", "/nonexistent/dir/stone.obj"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).starts_with("error: cannot write /nonexistent/dir/stone.obj: "),
        "{}",
        stderr(&o)
    );
    // A service that cannot be reached (nothing listens on port 1).
    let o = repose(&["health", "--addr", "127.0.0.1:1"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).starts_with("error: health: cannot reach"));
    assert!(
        o.stdout.is_empty(),
        "no JSON from a command that prints none"
    );
}
