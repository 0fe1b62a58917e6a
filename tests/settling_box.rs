//! Analytic tier (static equilibrium). A box of 2000 spheres settles under gravity: no overlap
//! above 1% of the radius at rest, kinetic energy decays to rest, and the floor carries the
//! weight within 0.5% (frictionless side walls).

use repose::verify::{SETTLE_SPHERES, settle_box};

#[test]
fn box_settles_to_static_equilibrium() {
    let r = settle_box(SETTLE_SPHERES).unwrap();
    for c in r.checks() {
        assert!(c.pass, "{c:?}");
    }
}
