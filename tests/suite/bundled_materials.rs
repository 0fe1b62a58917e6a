//! The bundled materials reproduce the paper's Table 1 from their own sieve curves, carry the
//! paper's test geometry, are this build's generator output bit for bit, their templates' shapes
//! follow the published distribution they are drawn from, and their populations match the
//! grading within 2 percentage points at the full fill mass (the paper's Figure 2).

use repose::material::{
    BundleOptions, BundledMaterial, FRAGMENT_SHAPES, bundled_json, check, generated_json,
    stratified_shapes,
};

const TABLE1: [(BundledMaterial, &str, f64, f64, f64, f64, f64); 3] = [
    (
        BundledMaterial::M1,
        "m1.json",
        19.7,
        1.015,
        0.99,
        264.0,
        12.0,
    ),
    (
        BundledMaterial::M2,
        "m2.json",
        12.4,
        1.536,
        0.90,
        206.0,
        8.0,
    ),
    (
        BundledMaterial::M3,
        "m3.json",
        12.6,
        1.478,
        0.89,
        206.0,
        8.0,
    ),
];

#[test]
fn table1_reproduced_and_files_match_the_generator() {
    for (m, file, d50, cu, cc, plate, fill) in TABLE1 {
        let path = format!("{}/examples/materials/{file}", env!("CARGO_MANIFEST_DIR"));
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(text, bundled_json(m), "{file} is the embedded default");
        assert_eq!(
            text,
            generated_json(m, &BundleOptions::default()).unwrap(),
            "{file} differs from `repose material bundle`"
        );
        let (report, material) = check(&text);
        assert!(report.valid, "{:?}", report.errors);
        let g = report.grading.unwrap();
        assert!((g.d50_mm - d50).abs() < 0.005, "{file} d50 {}", g.d50_mm);
        assert!((g.cu - cu).abs() < 0.0005, "{file} Cu {}", g.cu);
        assert!((g.cc - cc).abs() < 0.005, "{file} Cc {}", g.cc);
        assert_eq!(g.uscs, "GP");
        let def = material.unwrap().definition;
        assert_eq!(def.test.cylinder_diameter_mm, 144.0);
        assert_eq!(def.test.plate_diameter_mm, plate);
        assert_eq!(def.test.fill_mass_kg, fill);
        let e = report.restitution.unwrap().summary.unwrap();
        assert!((e.mean - 0.9).abs() < 0.02 && e.n >= 16);
        assert_eq!(report.deposit.unwrap().alpha1_deg.unwrap().n, 16);
    }
}

#[test]
fn full_fill_populations_match_the_grading() {
    for (m, file, ..) in TABLE1 {
        let (_, material) = check(&bundled_json(m));
        let material = material.unwrap();
        let fill = material.definition.test.fill_mass_kg;
        let p = material.population(fill, 7);
        assert!(p.max_deviation_pct < 2.0, "{file}: {}", p.max_deviation_pct);
        assert!((p.total_mass_kg - fill).abs() < 0.01 * fill);
        let e = p.relative_errors.unwrap();
        for r in [e.d10, e.d50, e.d60, e.cu, e.cc] {
            assert!(r.abs() < 0.01, "{file}: {e:?}");
        }
        assert_eq!(p, material.population(fill, 7), "deterministic for a seed");
    }
}

/// Cross-check of the shapes against their source (Michikami et al. 2016's fragment ratios):
/// the stones' drawn ratios have the distribution's mean and spread (a Latin hypercube of 8),
/// and the clumps made of them, which lose the stones' thin tips, stay within 0.06 of its
/// means, each template's ratios above 0.4, its volume 0-40% short of its stone's.
#[test]
fn template_shapes_follow_the_published_distribution() {
    let d = FRAGMENT_SHAPES;
    let n = BundleOptions::default().templates;
    let drawn = stratified_shapes(&d, n, 2);
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let sd = |v: &[f64]| {
        let m = mean(v);
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64).sqrt()
    };
    let (e, f): (Vec<f64>, Vec<f64>) = drawn.into_iter().unzip();
    assert!((mean(&e) - d.elongation_mean).abs() < 0.005, "{e:?}");
    assert!((mean(&f) - d.flatness_mean).abs() < 0.005, "{f:?}");
    assert!((sd(&e) - d.elongation_sd).abs() < 0.02 && (sd(&f) - d.flatness_sd).abs() < 0.02);
    for (m, file, ..) in TABLE1 {
        let report = check(&bundled_json(m)).0;
        let t = report.templates;
        assert_eq!(t.len(), n, "{file}");
        let e: Vec<f64> = t.iter().map(|t| t.elongation).collect();
        let f: Vec<f64> = t.iter().map(|t| t.flatness).collect();
        assert!(
            (mean(&e) - d.elongation_mean).abs() < 0.06,
            "{file}: I/L {e:?}"
        );
        assert!(
            (mean(&f) - d.flatness_mean).abs() < 0.06,
            "{file}: S/I {f:?}"
        );
        for t in &t {
            assert!(t.elongation > 0.4 && t.flatness > 0.4, "{file}: {t:?}");
            let v = t.volume_error.expect("a stone's volume");
            assert!(v < 0.0 && v > -0.4, "{file}: {} volume error {v}", t.name);
        }
    }
}

/// Cross-check of the twin experiment (issue 34, item 6): a bundled material's deposit
/// records are the committed twin's, which were simulated from this very material (the hash
/// of everything a test depends on matches) at phi_mu 30 deg and the default fidelity, 2 tests
/// of 8 directions on seeds no calibration uses.
#[test]
fn deposit_records_are_the_twin_simulated_from_this_material() {
    use repose::deposit::{Fidelity, TWIN_FIRST_SEED, TwinRecords, simulation_inputs_hash};
    use repose::material::{bundled_material, bundled_twin_json};
    for (m, file, ..) in TABLE1 {
        let twin: TwinRecords = serde_json::from_str(bundled_twin_json(m)).unwrap();
        let definition = bundled_material(m);
        assert_eq!(
            twin.material_inputs,
            simulation_inputs_hash(&definition),
            "twin/{file} was simulated from another {file}: run `repose material twin`"
        );
        assert_eq!(twin.friction_deg, 30.0);
        assert_eq!(twin.fidelity, Fidelity::default());
        assert_eq!(twin.tests.len(), 2);
        assert_eq!(definition.deposit.len(), 2);
        for (k, (test, record)) in twin.tests.iter().zip(&definition.deposit).enumerate() {
            assert_eq!(test.seed, TWIN_FIRST_SEED + k as u64);
            assert_eq!(test.alpha1_deg.len(), 8);
            assert_eq!(test.alpha2_deg.len(), 8);
            for (simulated, recorded) in test
                .alpha1_deg
                .iter()
                .chain(&test.alpha2_deg)
                .zip(record.alpha1_deg.iter().chain(&record.alpha2_deg))
            {
                assert!((simulated - recorded).abs() <= 5e-5, "{file}");
            }
        }
        let note = definition.note.unwrap();
        assert!(note.contains("twin experiment"), "{file}: {note}");
    }
}
