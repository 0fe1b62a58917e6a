//! The fidelity report end to end on a small soft scene (190 M2 grains, about 4 s a test):
//! every setting runs on every seed, the files are written, the CSV agrees with the runs, and
//! the same seeds give the same report (empirical tier for the machinery, not for the physics:
//! BENCHMARKS.md section 5 has the measured report).

mod common;

use common::{heap_fidelity, temp_dir};
use repose::bench::{FidelityMode, Setting, fidelity_plan, run_fidelity, write_fidelity_report};
use repose::deposit::Fidelity;
use repose::material::{BundledMaterial, Material, bundled_material};
use repose::service::request::fidelity_from;

fn heap() -> Fidelity {
    fidelity_from(heap_fidelity().as_object().expect("an object")).expect("valid knobs")
}

#[test]
fn report_runs_every_setting_and_writes_its_files() {
    let material = Material::new(bundled_material(BundledMaterial::M2)).expect("M2");
    let settings = [
        Setting {
            label: "reference".into(),
            fidelity: heap(),
        },
        Setting {
            label: "time_step_fraction 0.4".into(),
            fidelity: Fidelity {
                time_step_fraction: 0.4,
                ..heap()
            },
        },
    ];
    let dir = temp_dir("fidelity-report");
    let partial = dir.join("runs.partial.csv");
    let report = run_fidelity(
        &material,
        &settings,
        30.0,
        &[1, 2],
        Some(&partial),
        &|_, _, _| {},
    )
    .expect("report");
    assert_eq!(report.runs.len(), 4);
    assert!(
        report.runs.iter().all(|r| r.status == "ok"),
        "{:?}",
        report.runs
    );
    let reference = &report.rows[0];
    assert_eq!(reference.measured, 2);
    assert_eq!(reference.d_alpha1_deg, Some(0.0));
    assert!(reference.alpha1_sd_deg.is_some());
    let cheap = &report.rows[1];
    assert!(
        cheap.steps < 0.7 * reference.steps,
        "{} vs {}",
        cheap.steps,
        reference.steps
    );
    // Every finished test reached the crash file.
    let partial_rows = csv::Reader::from_path(&partial)
        .expect("partial")
        .records()
        .count();
    assert_eq!(partial_rows, 4);

    write_fidelity_report(&report, &dir, "repose bench fidelity (test)").expect("write");
    for f in ["fidelity.csv", "runs.csv", "fidelity.md", "fidelity.svg"] {
        assert!(dir.join(f).exists(), "{f}");
    }
    let mut rows = csv::Reader::from_path(dir.join("fidelity.csv")).expect("csv");
    let header = rows.headers().expect("header").clone();
    let col = |name: &str| header.iter().position(|h| h == name).expect(name);
    let first = rows.records().next().expect("a row").expect("row");
    let mean: f64 = first[col("alpha1_mean_deg")].parse().expect("number");
    assert_eq!(Some(mean), reference.alpha1_mean_deg);
    let svg = std::fs::read_to_string(dir.join("fidelity.svg")).expect("svg");
    assert!(svg.contains("<svg") && svg.contains("reference"));

    let again =
        run_fidelity(&material, &settings, 30.0, &[1, 2], None, &|_, _, _| {}).expect("report");
    for (a, b) in report.runs.iter().zip(&again.runs) {
        assert_eq!(a.alpha1_mean_deg, b.alpha1_mean_deg);
        assert_eq!(a.steps, b.steps);
    }
}

/// The plans put the reference first and vary the knobs the issue names.
#[test]
fn plans_start_with_the_reference_and_keep_valid_knobs() {
    for mode in [FidelityMode::Quick, FidelityMode::Full] {
        let plan = fidelity_plan(mode, None);
        assert_eq!(plan[0].label, "reference");
        assert!(plan.iter().all(|s| s.fidelity.problems().is_empty()));
        let labels: Vec<&str> = plan.iter().map(|s| s.label.as_str()).collect();
        for knob in [
            "stiffness_scale",
            "time_step_fraction",
            "spheres_per_clump",
            "lift_speed_m_s",
            "rest_speed_m_s",
            "sleep_speed_m_s",
        ] {
            assert!(
                labels.iter().any(|l| l.starts_with(knob)),
                "{mode:?}: {knob}"
            );
        }
    }
    let full = fidelity_plan(FidelityMode::Full, Some(0.2));
    assert_eq!(full[0].fidelity.stiffness_scale, 1.0);
    assert_eq!(full[0].fidelity.fill_mass_fraction, 0.2);
    assert!(
        full.iter()
            .any(|s| s.label.starts_with("fill_mass_fraction"))
    );
}
