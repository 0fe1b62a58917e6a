//! Clumps from the power crust's inner polar balls (`Selection::PowerCrust`, the default;
//! `repose::mesh::polar_balls`). Analytic tier, against the box's and the ellipsoid's closed
//! forms: every kept polar ball lies inside the solid grown by the stated tolerance, one grid
//! cube h. Determinism: the same spheres twice, and on one thread as on many (errors shrinking
//! with the count and targets: tests/suite/mesh_clump.rs). Degenerate samples (a cube's symmetric corners and faces, a tetrahedron,
//! a flat sheet) give a clump or no poles, never a panic. Empirical tier: on the stones the
//! power crust beats the grid's maximal balls at 10 spheres, by the margin BENCHMARKS.md 7.5
//! measured at 80 cubes (-0.109 / -0.112 against -0.148 / -0.154): by at least 0.02, about
//! half that gap, here at 40 cubes.

use crate::common::meshes;

use meshes::*;
use nalgebra::Vector3;
use repose::mesh::{
    ClumpTarget, DEFAULT_SAMPLES, Selection, TriMesh, check_solid, clump_accuracy, generate_clump,
    inner_poles, mesh_properties, polar_balls,
};

const CELLS: usize = 40;

fn solid(mut m: TriMesh) -> TriMesh {
    check_solid(&mut m).expect("a solid");
    m
}

/// 64 directions spread over the sphere (a Fibonacci lattice).
fn directions() -> Vec<Vector3<f64>> {
    let golden = std::f64::consts::PI * (3.0 - 5.0f64.sqrt());
    (0..64)
        .map(|i| {
            let z = 1.0 - (i as f64 + 0.5) / 32.0;
            let s = (1.0 - z * z).sqrt();
            let phi = golden * i as f64;
            Vector3::new(s * phi.cos(), s * phi.sin(), z)
        })
        .collect()
}

#[test]
fn polar_balls_lie_inside_the_box_and_the_ellipsoid_within_one_cube() {
    let (a, b, c) = (0.03, 0.02, 0.01);
    let cube = solid(cuboid(a, b, c));
    let h = a / CELLS as f64;
    let balls = polar_balls(&cube, DEFAULT_SAMPLES, h);
    assert!(balls.len() > 1000, "{} balls", balls.len());
    for s in &balls {
        for (k, side) in [a, b, c].into_iter().enumerate() {
            let (lo, hi) = (s.centre[k] - s.radius, s.centre[k] + s.radius);
            assert!(
                lo > -h && hi < side + h,
                "{s:?} leaves the box by more than h"
            );
        }
    }
    let clump = generate_clump(
        &cube,
        ClumpTarget::Spheres(20),
        Selection::PowerCrust,
        CELLS,
    );
    assert_eq!(clump.len(), 20);
    assert!(clump.iter().all(|s| balls.contains(s)), "the clump's balls");

    // The ellipsoid is convex: a ball lies within h of it when the ball shrunk by h lies in it.
    let (ea, eb, ec) = (0.015, 0.010, 0.005);
    let egg = solid(ellipsoid(ea, eb, ec, 4));
    let h = 2.0 * ea / CELLS as f64;
    let balls = polar_balls(&egg, DEFAULT_SAMPLES, h);
    assert!(balls.len() > 1000, "{} balls", balls.len());
    for s in &balls {
        for d in directions() {
            let p = s.centre + (s.radius - h).max(0.0) * d;
            let f = (p.x / ea).powi(2) + (p.y / eb).powi(2) + (p.z / ec).powi(2);
            assert!(
                f <= 1.0 + 1e-9,
                "{s:?} leaves the ellipsoid by more than h ({f})"
            );
        }
    }
}

#[test]
fn the_power_crust_is_deterministic_whatever_the_thread_count() {
    let stone = solid(gravel(0.01, 3));
    let make = || {
        generate_clump(
            &stone,
            ClumpTarget::Spheres(12),
            Selection::PowerCrust,
            CELLS,
        )
    };
    let first = make();
    assert_eq!(first.len(), 12);
    assert_eq!(make(), first, "the same spheres twice");
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a pool");
    assert_eq!(one.install(make), first, "the same spheres on one thread");
}

#[test]
fn on_stones_the_power_crust_beats_the_maximal_balls_at_ten_spheres() {
    for seed in [1, 2] {
        let stone = solid(gravel(0.01, seed));
        let exact = mesh_properties(&stone);
        let error = |selection| {
            let s = generate_clump(&stone, ClumpTarget::Spheres(10), selection, CELLS);
            clump_accuracy(&stone, &exact, &s, CELLS).volume_error.abs()
        };
        let (polar, maximal) = (error(Selection::PowerCrust), error(Selection::MostVolume));
        eprintln!("seed {seed}: |volume error| power crust {polar:.3}, maximal balls {maximal:.3}");
        assert!(
            polar < maximal - 0.02,
            "seed {seed}: power crust {polar} against maximal balls {maximal}"
        );
    }
}

#[test]
fn degenerate_samples_give_a_clump_or_no_poles_without_panicking() {
    let cube = solid(cuboid(1.0, 1.0, 1.0));
    let tet = solid(tetrahedron([
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
    ]));
    for (name, mesh) in [("cube", &cube), ("tetrahedron", &tet)] {
        // The corners alone (co-spherical for the cube), and with points on the faces.
        for extra in [0, 50] {
            let poles = inner_poles(mesh, extra);
            assert!(
                poles.iter().all(|p| p.ball.radius.is_finite()),
                "{name}, {extra}"
            );
        }
        let clump = generate_clump(mesh, ClumpTarget::Spheres(5), Selection::PowerCrust, CELLS);
        assert_eq!(clump.len(), 5, "{name}");
    }
    // A flat sheet has no tetrahedra and so no poles.
    let sheet = TriMesh {
        vertices: [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ]
        .map(Vector3::from)
        .to_vec(),
        triangles: vec![[0, 1, 2], [0, 2, 3]],
    };
    assert!(inner_poles(&sheet, 100).is_empty());
}
