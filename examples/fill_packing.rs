//! The fill's column as placed, by the number of candidate places per grain (BENCHMARKS.md
//! 8.1): `cargo run --release --example fill_packing -- [SEED]` prints, for the bundled M2 and
//! M3 at 15% and at the full fill, the mean height of the column's top surface and its packing
//! fraction for 8 (the fill before issue 18), 32, 64 (the default), 128 and 256 candidates,
//! and the time the placement took.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use repose::deposit::{column_shape, fill_column, placed_spheres};
use repose::material::{BundledMaterial, bundled_json, check};

fn main() {
    let seed: u64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    println!("| material | fill | candidates | height [m] | packing fraction | placement [s] |");
    println!("|---|---|---|---|---|---|");
    for which in [BundledMaterial::M2, BundledMaterial::M3] {
        let material = check(&bundled_json(which))
            .1
            .expect("a valid bundled material");
        let test = &material.definition.test;
        let cyl_r = 0.5e-3 * test.cylinder_diameter_mm;
        let d50 = material.report().grading.map_or(0.01, |g| g.d50_mm * 1e-3);
        for fill in [0.15, 1.0] {
            let population = material.population(test.fill_mass_kg * fill, seed);
            let solid = population.total_mass_kg / material.definition.density_kg_m3;
            for candidates in [8, 32, 64, 128, 256] {
                let mut rng = ChaCha8Rng::seed_from_u64(seed);
                let start = std::time::Instant::now();
                let placed = fill_column(
                    &population.grains,
                    &material.templates,
                    cyl_r,
                    &mut rng,
                    candidates,
                )
                .expect("the grains fit the cylinder");
                let seconds = start.elapsed().as_secs_f64();
                let spheres = placed_spheres(&population.grains, &material.templates, &placed);
                let shape = column_shape(&spheres, solid, cyl_r, d50);
                println!(
                    "| {which:?} | {fill} | {candidates} | {:.4} | {:.3} | {seconds:.2} |",
                    shape.height_m, shape.packing_fraction
                );
            }
        }
    }
}
