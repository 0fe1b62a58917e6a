//! Volume-equivalent spheres roll off the plate: the "spheres matching the grading" baseline of
//! the paper (section 3.1 of PAPER.md) leaves almost no deposit under Hertz-Mindlin without
//! rolling resistance, and the result says so with `no_deposit` and no mean angle, while the
//! clumps of the same grains, scene and seed heap. Empirical tier (BENCHMARKS.md 8.3: at 15% of
//! the fill 99.3% of M2's spheres rolled off); reduced scene: M2 at 8% of the fill with the
//! quick plan's cheap knobs, on which every seed tried heaps with clumps.

use repose::bench::QUICK_BASE;
use repose::deposit::{MeasureConfig, ParticleModel, TestInputs, run_test};
use repose::material::{BundledMaterial, bundled_json, check};

#[test]
fn spheres_roll_off_where_clumps_heap() {
    let (_, material) = check(&bundled_json(BundledMaterial::M2));
    let material = material.unwrap();
    let run = |particles| {
        let inputs = TestInputs {
            friction_deg: 30.0,
            restitution: 0.9,
            seed: 1,
            // Its rest threshold is the default's: at 0.05 m/s the spheres' rest phase ends
            // while 28% of their mass still rolls slowly across the plate.
            fidelity: QUICK_BASE,
            particles,
            measure: MeasureConfig::new(0.0124),
        };
        run_test(&material, &inputs, &mut |_| {}, None).unwrap()
    };

    let clumps = run(ParticleModel::Clumps);
    assert!(!clumps.no_deposit);
    assert!(
        clumps.alpha1_mean_deg.unwrap() > 15.0,
        "{:?}",
        clumps.alpha1_mean_deg
    );
    assert!(clumps.mass_on_plate_kg > 0.7 * clumps.fill_mass_kg);

    let spheres = run(ParticleModel::Spheres);
    assert_eq!(spheres.fill_mass_kg, clumps.fill_mass_kg);
    assert!(spheres.no_deposit);
    assert!(spheres.alpha1_mean_deg.is_none() && spheres.alpha2_mean_deg.is_none());
    assert!(
        spheres.mass_on_plate_kg < 0.1 * spheres.fill_mass_kg,
        "{} of {} kg on the plate",
        spheres.mass_on_plate_kg,
        spheres.fill_mass_kg
    );
}
