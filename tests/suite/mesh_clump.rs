//! Clumps generated from closed meshes (`repose::mesh::generate_clump`): deterministic, one
//! body, every sphere inside the solid up to one grid cube (analytic tier: the box's and the ellipsoid's
//! closed forms), errors that shrink as spheres are added and a volume-error target met (by the
//! maximal balls and the power crust; tests/suite/mesh_polar.rs has the power crust's own), and the
//! maximal-ball rule at least as accurate as the largest-first rule per sphere (empirical tier:
//! the measurement of BENCHMARKS.md 7.5 that chose it).

use crate::common::meshes;

use meshes::*;
use nalgebra::Vector3;
use repose::mesh::{
    ClumpTarget, Selection, TriMesh, check_solid, clump_accuracy, generate_clump, mesh_properties,
};

const CELLS: usize = 40;

fn solid(mut m: TriMesh) -> TriMesh {
    check_solid(&mut m).expect("a solid");
    m
}

/// Points on the sphere's surface: 6 poles and 8 corner directions.
fn surface(c: Vector3<f64>, r: f64) -> Vec<Vector3<f64>> {
    let mut dirs: Vec<Vector3<f64>> = (0..3)
        .flat_map(|k| [1.0, -1.0].map(|s| Vector3::ith(k, s)))
        .collect();
    for m in 0..8 {
        let s = |b: usize| if m >> b & 1 == 1 { 1.0 } else { -1.0 };
        dirs.push(Vector3::new(s(0), s(1), s(2)).normalize());
    }
    dirs.into_iter().map(|d| c + r * d).collect()
}

#[test]
fn spheres_lie_inside_and_generation_is_deterministic() {
    let (a, b, c) = (0.03, 0.02, 0.01);
    let cube = solid(cuboid(a, b, c));
    let h = a / CELLS as f64;
    let spheres = generate_clump(
        &cube,
        ClumpTarget::Spheres(20),
        Selection::MostVolume,
        CELLS,
    );
    assert_eq!(spheres.len(), 20);
    for s in &spheres {
        for p in surface(s.centre, s.radius) {
            for (k, side) in [a, b, c].into_iter().enumerate() {
                assert!(p[k] > -h && p[k] < side + h, "sphere {s:?} leaves the box");
            }
        }
    }
    let (ea, eb, ec) = (0.015, 0.010, 0.005);
    let egg = solid(ellipsoid(ea, eb, ec, 4));
    let h = 2.0 * ea / CELLS as f64;
    for selection in [Selection::MostVolume, Selection::LargestFirst] {
        let spheres = generate_clump(&egg, ClumpTarget::Spheres(15), selection, CELLS);
        for s in &spheres {
            for p in surface(s.centre, s.radius) {
                // Inside the ellipsoid grown by h along every axis.
                let f =
                    (p.x / (ea + h)).powi(2) + (p.y / (eb + h)).powi(2) + (p.z / (ec + h)).powi(2);
                assert!(f <= 1.0, "{selection:?}: {s:?} leaves the ellipsoid ({f})");
            }
        }
        let again = generate_clump(&egg, ClumpTarget::Spheres(15), selection, CELLS);
        assert_eq!(spheres, again, "{selection:?}: the same spheres twice");
    }
}

#[test]
fn errors_shrink_as_spheres_are_added_and_targets_are_met() {
    for selection in [Selection::MostVolume, Selection::PowerCrust] {
        // Volume-error targets, loose and tight: a stone's first ball alone misses by 0.2-0.3.
        for (name, mesh, (loose_target, tight_target)) in [
            (
                "ellipsoid",
                solid(ellipsoid(0.015, 0.010, 0.005, 3)),
                (0.4, 0.25),
            ),
            ("L-prism", solid(l_prism(0.01, 0.006)), (0.4, 0.25)),
            ("gravel", solid(gravel(0.01, 1)), (0.2, 0.12)),
        ] {
            let exact = mesh_properties(&mesh);
            let all = generate_clump(&mesh, ClumpTarget::Spheres(24), selection, CELLS);
            let at = |n: usize| clump_accuracy(&mesh, &exact, &all[..n], CELLS);
            let (one, six, all_of) = (at(1), at(6), at(all.len()));
            for (x, y) in [(&one, &six), (&six, &all_of)] {
                assert!(
                    y.volume_error.abs() < x.volume_error.abs(),
                    "{selection:?}, {name}: volume {x:?} {y:?}"
                );
                assert!(y.dice > x.dice, "{selection:?}, {name}: Dice");
                assert!(
                    y.surface_deviation_mean < x.surface_deviation_mean,
                    "{selection:?}, {name}: surface"
                );
                let worst = |a: &repose::mesh::ClumpAccuracy| {
                    a.principal_moment_errors
                        .iter()
                        .fold(0.0f64, |m, e| m.max(e.abs()))
                };
                assert!(worst(y) < worst(x), "{selection:?}, {name}: moments");
            }
            // Balls poke out of the solid by under a cube: little overshoot.
            assert!(
                all_of.volume_error < 0.02,
                "{selection:?}, {name}: {}",
                all_of.volume_error
            );

            // A target: the first clump within it on the grid, and a tighter one needs more.
            let (loose, tight) = (
                generate_clump(
                    &mesh,
                    ClumpTarget::VolumeError(loose_target),
                    selection,
                    CELLS,
                ),
                generate_clump(
                    &mesh,
                    ClumpTarget::VolumeError(tight_target),
                    selection,
                    CELLS,
                ),
            );
            assert!(
                loose.len() < tight.len(),
                "{selection:?}, {name}: {} {}",
                loose.len(),
                tight.len()
            );
            let reached = clump_accuracy(&mesh, &exact, &tight, CELLS).volume_error;
            assert!(
                reached.abs() < tight_target + 0.05,
                "{selection:?}, {name}: {reached}"
            );
            assert_eq!(
                tight[..loose.len()],
                loose[..],
                "{selection:?}, {name}: the greedy prefix"
            );
        }
    }
}

#[test]
fn maximal_balls_cover_at_least_as_much_as_largest_first() {
    for (name, mesh) in [
        ("box", solid(cuboid(0.03, 0.02, 0.01))),
        ("L-prism", solid(l_prism(0.01, 0.006))),
        ("gravel", solid(gravel(0.01, 2))),
    ] {
        let exact = mesh_properties(&mesh);
        let error = |selection| {
            let s = generate_clump(&mesh, ClumpTarget::Spheres(10), selection, CELLS);
            clump_accuracy(&mesh, &exact, &s, CELLS).volume_error.abs()
        };
        let (most, largest) = (error(Selection::MostVolume), error(Selection::LargestFirst));
        assert!(most <= largest, "{name}: {most} against {largest}");
    }
}
