//! The fill of the cylinder-lift test (geometric tier): every clump of a full M3 population
//! (spiky, 17-sphere grains) and of M2 is placed inside the cylinder, above the floor, touching
//! no other clump, and the deposited column stays compact against the height the fill mass
//! would have at a bulk solid fraction of 0.55: measured 2.16x for M2 and 3.68x for M3 (each
//! grain sticks where it first touches); depositing bounding spheres instead gave M3 9x, and
//! the bounds (2.5x, 4x) catch a return to that.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use repose::deposit::fill_column;
use repose::material::{BundledMaterial, bundled_json, check};

fn check_fill(which: BundledMaterial, fill_fraction: f64, max_ratio: f64) {
    let (_, material) = check(&bundled_json(which));
    let material = material.unwrap();
    let test = &material.definition.test;
    let cyl_r = 0.5e-3 * test.cylinder_diameter_mm;
    let population = material.population(test.fill_mass_kg * fill_fraction, 7);
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let placed = fill_column(&population.grains, &material.templates, cyl_r, &mut rng).unwrap();
    assert_eq!(placed.len(), population.grains.len());
    let mut spheres = Vec::new();
    for (k, (g, (p, q))) in population.grains.iter().zip(&placed).enumerate() {
        for s in &material.templates[g.template].spheres {
            spheres.push((k, p + q * (s.centre * g.scale_m), s.radius * g.scale_m));
        }
    }
    let mut top: f64 = 0.0;
    for &(_, c, r) in &spheres {
        assert!(c.z - r >= 0.0, "below the floor");
        assert!(
            c.xy().norm() + r <= cyl_r * (1.0 + 1e-12),
            "outside the cylinder"
        );
        top = top.max(c.z + r);
    }
    for (i, &(a, ca, ra)) in spheres.iter().enumerate() {
        for &(b, cb, rb) in &spheres[i + 1..] {
            if a != b {
                assert!((ca - cb).norm() >= ra + rb, "clumps {a} and {b} overlap");
            }
        }
    }
    let solid_volume = population.total_mass_kg / material.definition.density_kg_m3;
    let settled = solid_volume / 0.55 / (std::f64::consts::PI * cyl_r * cyl_r);
    assert!(
        top < max_ratio * settled,
        "column {top:.3} m for a settled height of {settled:.3} m"
    );
}

#[test]
fn m3_fill_is_inside_disjoint_and_compact() {
    check_fill(BundledMaterial::M3, 0.15, 4.0);
}

#[test]
fn m2_fill_is_inside_disjoint_and_compact() {
    check_fill(BundledMaterial::M2, 0.15, 2.5);
}
