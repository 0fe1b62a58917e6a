//! The contact e calibrated to a lab's pendulum (`pendulum::calibrate_restitution`). Analytic
//! tier: for spheres the pendulum reads the contact law's e (BENCHMARKS.md 11.3), so the
//! calibrated contact e is the lab's mean within 0.5% and its interval holds it; a lab's mean
//! above what the searched contact e can read is not identified and has no interval.

use nalgebra::Vector3;
use repose::dem::{ClumpTemplate, Material, Sphere};
use repose::material::Summary;
use repose::pendulum::{PendulumSetup, calibrate_restitution};

const SOLID: Material = Material {
    density: 2650.0,
    youngs_pa: 1e8,
    poisson: 0.25,
};

#[test]
fn spheres_calibrate_to_the_lab_s_mean() {
    let sphere = ClumpTemplate::new(&[Sphere {
        centre: Vector3::zeros(),
        radius: 1.0,
    }])
    .expect("a sphere");
    let grains = [(&sphere, 0.005), (&sphere, 0.005)];
    let setup = PendulumSetup::default();
    let lab = Summary::of(&[0.83, 0.84, 0.85, 0.86, 0.87]).expect("records");
    let design = ([0.6, 0.8, 0.95].as_slice(), 3, 1);
    let c = calibrate_restitution(SOLID, &setup, &grains, design, &lab).expect("calibrated");
    assert!(c.identified, "{c:?}");
    assert!((c.contact_e - 0.85).abs() < 0.005 * 0.85, "{c:?}");
    let [lo, hi] = c.interval.expect("an interval");
    assert!(lo < 0.85 && 0.85 < hi && hi - lo < 0.05, "{c:?}");

    let high = Summary::of(&[0.96, 0.97, 0.98]).expect("records");
    let design = ([0.5, 0.7, 0.9].as_slice(), 3, 1);
    let c = calibrate_restitution(SOLID, &setup, &grains, design, &high).expect("calibrated");
    assert!(!c.identified && c.interval.is_none(), "{c:?}");
    assert!(c.reasons[0].contains("no contact e in the range"), "{c:?}");
    assert!(
        (c.contact_e - 0.9).abs() < 1e-3 && c.reachable[1] < 0.91,
        "{c:?}"
    );
}
