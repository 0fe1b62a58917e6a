//! A dense column of clumps at rest stays at rest. Reference: static equilibrium; with no
//! driving force and only conservative or dissipative contact forces no energy can appear.
//! Over 1e5 steps after settling: no creep (the column's mean height changes by less than
//! 1e-3 r, no clump moves by more than 0.1 r) and no energy gain (the mechanical energy never
//! rises above its value at the start of the window, the kinetic energy stays below 1e-5 of
//! weight x radius; no sphere moves half the Verlet skin, 0.125 r, so the neighbour list is
//! never rebuilt). Hertz-Mindlin has no rolling resistance, so a clump resting on a curved
//! support can keep rocking without loss (rolling without slip dissipates nothing): the
//! bounds leave room for such rockers, not for a creep. A symmetric clump on a floor has no
//! reason to roll, and does not.

use nalgebra::{UnitQuaternion, Vector3};
use repose::dem::{ClumpTemplate, Material, Sphere, World, WorldConfig, open_box};
use repose::verify::REST_KINETIC_RATIO;

const SOFT: Material = Material {
    density: 2650.0,
    youngs_pa: 1e7,
    poisson: 0.25,
};
const R: f64 = 0.002;

/// A flat clump of three overlapping spheres (centres 0.6 r from its axis): it cannot roll
/// freely the way a sphere or a dimer rolls about its axis.
fn trimer() -> ClumpTemplate {
    let spheres: Vec<Sphere> = (0..3)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / 3.0;
            Sphere {
                centre: Vector3::new(a.cos(), a.sin(), 0.0) * (0.6 * R),
                radius: R,
            }
        })
        .collect();
    ClumpTemplate::new(&spheres).unwrap()
}

/// `side` x `side` x `layers` trimers lying nearly flat (yaw and tilt from fixed
/// low-discrepancy sequences) on a lattice 0.05 mm wider than they are, in a box that fits it,
/// with restitution `e` and a time step of `fraction` of the Rayleigh time.
fn column(side: usize, layers: usize, e: f64, fraction: f64) -> World {
    let mut w = World::new(SOFT, 0.5, e, WorldConfig::default()).unwrap();
    let pitch = 3.2 * R + 5e-5;
    let half = 0.5 * pitch * side as f64;
    for wall in open_box((-half, half), (-half, half), SOFT, 0.5, 0.5) {
        w.add_wall(wall).unwrap();
    }
    let t = trimer();
    let flat = t.body_to_input;
    for k in 0..side * side * layers {
        let (i, j, l) = (k % side, (k / side) % side, k / (side * side));
        let u = (k as f64 * 0.618_033_988_749_895).fract();
        let v = (k as f64 * 0.754_877_666_246_693).fract();
        let q = UnitQuaternion::from_euler_angles(0.2 * (v - 0.5), 0.2 * (u - 0.5), 6.3 * u) * flat;
        let p = Vector3::new(
            -half + pitch * (i as f64 + 0.5),
            -half + pitch * (j as f64 + 0.5),
            R + 5e-5 + (2.0 * R + 5e-5) * l as f64,
        );
        w.add_body(&t, 0, 1.0, p, q, Vector3::zeros(), Vector3::zeros());
    }
    w.auto_time_step(1.0, fraction).unwrap();
    w
}

fn mean_height(w: &World) -> f64 {
    let z = &w.bodies().position;
    z.iter().map(|p| p.z).sum::<f64>() / z.len() as f64
}

#[derive(Debug)]
struct RestWindow {
    settle_kinetic_ratio: f64,
    max_kinetic_over_weight_r: f64,
    max_energy_gain_over_weight_r: f64,
    mean_height_change_over_r: f64,
    max_displacement_over_r: f64,
    rebuilds: u64,
}

fn rest_window(
    (side, layers): (usize, usize),
    e: f64,
    fraction: f64,
    settle: u64,
    steps: u64,
) -> RestWindow {
    let mut w = column(side, layers, e, fraction);
    let mut peak: f64 = 0.0;
    for _ in 0..settle / 500 {
        w.run(500).unwrap();
        peak = peak.max(w.kinetic_energy());
    }
    let settle_kinetic_ratio = w.kinetic_energy() / peak;
    let weight_r = w.bodies().mass.iter().sum::<f64>() * 9.81 * R;
    let (x0, z0, e0, b0) = (
        w.bodies().position.clone(),
        mean_height(&w),
        w.mechanical_energy(),
        w.neighbor_builds(),
    );
    let (mut max_kinetic, mut max_gain) = (0.0_f64, f64::NEG_INFINITY);
    for _ in 0..steps / 1000 {
        w.run(1000).unwrap();
        max_kinetic = max_kinetic.max(w.kinetic_energy());
        max_gain = max_gain.max(w.mechanical_energy() - e0);
    }
    let max_displacement = w
        .bodies()
        .position
        .iter()
        .zip(&x0)
        .map(|(a, b)| (a - b).norm())
        .fold(0.0, f64::max);
    RestWindow {
        settle_kinetic_ratio,
        max_kinetic_over_weight_r: max_kinetic / weight_r,
        max_energy_gain_over_weight_r: max_gain / weight_r,
        mean_height_change_over_r: (mean_height(&w) - z0) / R,
        max_displacement_over_r: max_displacement / R,
        rebuilds: w.neighbor_builds() - b0,
    }
}

fn assert_at_rest(r: &RestWindow) {
    assert!(
        r.settle_kinetic_ratio < REST_KINETIC_RATIO,
        "not settled: {r:?}"
    );
    assert!(r.max_kinetic_over_weight_r < 1e-5, "{r:?}");
    assert!(r.max_energy_gain_over_weight_r < 1e-9, "{r:?}");
    assert!(r.mean_height_change_over_r.abs() < 1e-3, "{r:?}");
    assert!(r.max_displacement_over_r < 0.1, "{r:?}");
    assert_eq!(r.rebuilds, 0, "a sphere moved half the skin: {r:?}");
}

/// Empirical tier. 784 trimers (7 x 7 x 16) of 2 mm spheres, E = 10 MPa, e = 0.3, at 0.25
/// of the Rayleigh time (0.3 settles as well; at 0.4 an overlap with the floor passes the
/// guard's 25% while the column compacts, at step 17,755 today): 15,000 steps to settle from
/// the lattice, then 1e5 at rest. About 27 s on one core.
#[test]
fn dense_column_stays_at_rest_for_1e5_steps() {
    assert_at_rest(&rest_window((7, 16), 0.3, 0.25, 15_000, 100_000));
}

/// Empirical tier: the same column with the deposit test's restitution (e = 0.9, the paper's)
/// holds at the deposit's default time step, 0.4 of the Rayleigh time. What fails at 0.4 with
/// e = 0.3 is the damping: a viscous damper of ratio zeta lowers velocity Verlet's stable step
/// (omega dt < 2 (sqrt(1 + zeta^2) - zeta): 0.70 of the undamped limit at e = 0.3, 0.97 at
/// e = 0.9). Measured on this column (BENCHMARKS.md 6.1): e = 0.5 holds at 0.4, e = 0.9 at 0.4, 0.5
/// and 0.6. About 27 s on one core.
#[test]
fn dense_column_at_the_deposit_restitution_holds_at_its_time_step() {
    assert_at_rest(&rest_window((7, 16), 0.9, 0.4, 15_000, 100_000));
}

/// Empirical tier, the full size of the issue: 3,456 trimers (12 x 12 x 24), 40,000 steps to
/// settle, then 1e5 at rest: 3.4 min on one core. (After 20,000 steps this taller column
/// still held a clump that slipped by 0.13 r during the window, losing energy: a late
/// settling, not a creep.) `cargo test --release --test suite stability_column_at_rest --
/// --ignored`.
#[test]
#[ignore]
fn several_thousand_clumps_stay_at_rest_for_1e5_steps() {
    assert_at_rest(&rest_window((12, 24), 0.3, 0.25, 40_000, 100_000));
}

/// Analytic tier (symmetry). A dimer of two 2 mm spheres 2 mm apart, lying on the floor at
/// rest, stays at rest for 1 s: its centre of mass lies on its axis (the mass integration
/// grid is centred on the clump), so its weight exerts no torque about the axis. (With the
/// grid anchored at a corner of the bounding box the centre of mass sat 3.1e-7 m off the
/// axis and the dimer rolled off at 2 mm/s after 2 s.)
#[test]
fn symmetric_dimer_on_the_floor_does_not_roll() {
    let dimer = ClumpTemplate::new(&[
        Sphere {
            centre: Vector3::new(-0.5 * R, 0.0, 0.0),
            radius: R,
        },
        Sphere {
            centre: Vector3::new(0.5 * R, 0.0, 0.0),
            radius: R,
        },
    ])
    .unwrap();
    for s in &dimer.spheres {
        assert!(s.centre.yz().norm() < 1e-12 * R, "{:?}", s.centre);
    }
    let mut w = World::new(SOFT, 0.5, 0.5, WorldConfig::default()).unwrap();
    let floor = open_box((-1.0, 1.0), (-1.0, 1.0), SOFT, 0.5, 0.5)[0];
    w.add_wall(floor).unwrap();
    let along_y = UnitQuaternion::from_euler_angles(0.0, 0.0, std::f64::consts::FRAC_PI_2);
    let at = Vector3::new(0.0, 0.0, R);
    w.add_body(
        &dimer,
        0,
        1.0,
        at,
        along_y,
        Vector3::zeros(),
        Vector3::zeros(),
    );
    w.auto_time_step(1.0, 0.2).unwrap();
    w.run((1.0 / w.time_step()) as u64).unwrap();
    let b = w.bodies();
    assert!(
        b.angular_velocity[0].norm() < 1e-9,
        "{:?}",
        b.angular_velocity[0]
    );
    assert!(b.position[0].xy().norm() < 1e-12, "{:?}", b.position[0]);
}
