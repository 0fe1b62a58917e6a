//! The deposit-angle figure (the paper's Figure 3) drawn from real runs: a three-angle sweep of
//! the heaping scene (8% of M2's fill, softened), calibrated against M2's lab angles. Checked
//! for its content: two panels with their axes, one box per friction angle and angle, the lab's
//! means, the fits, the estimate and the identification flags the calibration reports.

use rayon::prelude::*;
use repose::calibration::{
    CalibrationSettings, LabTarget, Objective, RunAngles, calibrate, summarise_by_friction,
};
use repose::deposit::{Fidelity, TestInputs, run_test};
use repose::figures::angles_svg;
use repose::material::{BundledMaterial, bundled_json, check};

const FRICTIONS: [f64; 3] = [20.0, 30.0, 40.0];

/// How often `text` is written on the figure (as SVG escapes it).
fn count(svg: &str, text: &str) -> usize {
    let escaped = text.replace('&', "&amp;").replace('\'', "&apos;");
    svg.matches(&escaped).count()
}

#[test]
fn angle_figure_of_a_small_calibration() {
    let material = check(&bundled_json(BundledMaterial::M2)).1.expect("M2");
    let fidelity = Fidelity {
        fill_mass_fraction: 0.08,
        stiffness_scale: 3e-4,
        lift_speed_m_s: 0.2,
        rest_speed_m_s: 0.1,
        ..Fidelity::default()
    };
    let runs: Vec<RunAngles> = FRICTIONS
        .par_iter()
        .map(|&phi| {
            let inputs = TestInputs::for_material(&material, phi, 1, fidelity);
            let r = run_test(&material, &inputs, &mut |_| {}, None).expect("the run");
            RunAngles {
                friction_deg: phi,
                seed: 1,
                alpha1_deg: r.alpha1_deg,
                alpha2_deg: r.alpha2_deg,
                alpha1_mean_deg: r.alpha1_mean_deg,
                alpha2_mean_deg: r.alpha2_mean_deg,
            }
        })
        .collect();
    let frictions = summarise_by_friction(&runs);
    let deposits = frictions.iter().filter(|f| f.alpha1_deg.is_some()).count();
    assert!(deposits >= 2, "the heaping scene left {deposits} deposits");
    let lab = LabTarget::from_tests(&material.definition.deposit).expect("M2's lab angles");
    let range = [FRICTIONS[0], FRICTIONS[2]];
    let calibration = calibrate(
        &runs,
        &lab,
        &CalibrationSettings::new(Objective::Combined, range),
    )
    .expect("calibrated");
    let report = material.report();
    let svg = angles_svg(
        "M2",
        &frictions,
        report.deposit.as_ref(),
        Some(&calibration),
        range,
    )
    .expect("drawn");
    if let Ok(dir) = std::env::var("REPOSE_FIGURES_DIR") {
        std::fs::write(std::path::Path::new(&dir).join("angles.svg"), &svg).expect("write");
    }

    assert_eq!(count(&svg, "contact friction angle phi_mu [deg]"), 2);
    for text in [
        "alpha1 [deg]",
        "alpha2 [deg]",
        &format!("{deposits} of 3 runs with a deposit"),
    ] {
        assert!(svg.contains(text), "no {text:?}");
    }
    // A box outline per friction angle with a deposit in each panel, and one in each legend.
    assert_eq!(
        count(
            &svg,
            "fill=\"none\" stroke=\"#1E5AAA\" stroke-width=\"2\"/>"
        ),
        2 * deposits + 2
    );
    let deposit = report.deposit.clone().expect("M2's lab statistics");
    for lab in [deposit.alpha1_deg, deposit.alpha2_deg] {
        let lab = lab.expect("both angles");
        let label = format!(
            "lab: mean {:.1} deg (dashed) +/- sd {:.1}",
            lab.mean, lab.std
        );
        assert_eq!(count(&svg, &label), 1, "{label}");
    }
    let degree = calibration.fit.alpha1.polynomial.coefficients.len() - 1;
    assert_eq!(
        count(&svg, &format!("fit of the runs' means, degree {degree}")),
        2
    );
    let [a, b] = calibration.interval_deg;
    let estimate = format!(
        "estimate {:.1} deg (line), interval [{a:.1}, {b:.1}] (band)",
        calibration.friction_deg
    );
    assert_eq!(count(&svg, &estimate), 2, "{estimate}");
    let verdict = if calibration.identified {
        "identified"
    } else {
        "NOT IDENTIFIED:"
    };
    assert!(svg.contains(verdict));
    assert_eq!(
        calibration.chosen().at_bound,
        svg.contains("AT BOUND"),
        "the bound flag as the calibration says"
    );
    // Each reason once, as a bullet (wrapped to the figure's width after its start).
    for reason in &calibration.reasons {
        let start: String = reason.chars().take(60).collect();
        assert_eq!(count(&svg, &format!("- {start}")), 1, "reason {reason:?}");
    }

    // A sweep: the boxes and the lab, no fit and no estimate.
    let sweep = angles_svg("M2", &frictions, report.deposit.as_ref(), None, range).expect("drawn");
    assert!(!sweep.contains("fit of the runs") && !sweep.contains("estimate "));
    assert_eq!(
        count(
            &sweep,
            "fill=\"none\" stroke=\"#1E5AAA\" stroke-width=\"2\"/>"
        ),
        2 * deposits + 2
    );
}
