//! Accuracy of clumps made from meshes against the sphere count, for both selection rules
//! (BENCHMARKS.md 7.5-7.6): `cargo run --release --example clump_accuracy -- [MAX_SPHERES] > FILE.csv`
//! writes one row per shape, rule and count (1..=MAX_SPHERES, default 40): volume error,
//! principal-moment errors, surface deviation (mean, max, over d_eq), Dice, and the wall time
//! of generating the largest clump (greedy: the first n of its spheres are the clump of n). The shapes are those of the tests (tests/common/meshes.rs).

#[path = "../tests/common/meshes.rs"]
mod meshes;

use std::time::Instant;

use repose::mesh::{
    ClumpTarget, DEFAULT_RESOLUTION, Selection, check_solid, clump_accuracy, generate_clump,
    mesh_properties,
};

fn main() {
    let max: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(40);
    println!(
        "shape,selection,spheres,volume_error,moment_error_1,moment_error_2,moment_error_3,\
         surface_mean,surface_max,dice,wall_s"
    );
    for (name, mut mesh) in meshes::clump_bench_shapes() {
        check_solid(&mut mesh).expect("a solid");
        let exact = mesh_properties(&mesh);
        for selection in [Selection::MostVolume, Selection::LargestFirst] {
            // Greedy: the first n spheres of the largest clump are the clump of n.
            let start = Instant::now();
            let all = generate_clump(
                &mesh,
                ClumpTarget::Spheres(max),
                selection,
                DEFAULT_RESOLUTION,
            );
            let wall = start.elapsed().as_secs_f64();
            for n in 1..=all.len() {
                let a = clump_accuracy(&mesh, &exact, &all[..n], DEFAULT_RESOLUTION);
                let [m1, m2, m3] = a.principal_moment_errors;
                println!(
                    "{name},{selection:?},{},{},{m1},{m2},{m3},{},{},{},{wall}",
                    a.spheres,
                    a.volume_error,
                    a.surface_deviation_mean,
                    a.surface_deviation_max,
                    a.dice
                );
            }
        }
    }
}
