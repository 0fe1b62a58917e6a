//! Rigid-body rotation: the NO_SQUISH symplectic splitting (Miller et al., J. Chem. Phys. 116,
//! 8649, 2002). The free rotation over a step is composed of exact rotations about the principal
//! axes, h/2 about axis 3, h/2 about 2, h about 1, h/2 about 2, h/2 about 3. Each sub-rotation
//! keeps the space-frame angular momentum and the body-frame |L| exactly, and the composition is
//! time-reversible and symplectic, so the energy of a free body oscillates without drift.

use nalgebra::{Unit, UnitQuaternion, Vector3};

/// Advances the orientation `q` (body to world) of a free rigid body over `dt` [s], given its
/// world-frame angular momentum `l` [kg m^2/s] and principal moments `inertia` [kg m^2].
/// Returns the new world-frame angular momentum (equal to `l` up to rounding).
pub fn rotate_free(
    q: &mut UnitQuaternion<f64>,
    l: &Vector3<f64>,
    inertia: &Vector3<f64>,
    dt: f64,
) -> Vector3<f64> {
    let mut pi = q.inverse_transform_vector(l);
    let mut turn = |k: usize, h: f64| {
        let phi = pi[k] / inertia[k] * h;
        if phi != 0.0 {
            let axis = Unit::new_unchecked(Vector3::ith(k, 1.0));
            let r = UnitQuaternion::from_axis_angle(&axis, phi);
            *q *= r;
            pi = r.inverse_transform_vector(&pi);
        }
    };
    let h = 0.5 * dt;
    turn(2, h);
    turn(1, h);
    turn(0, dt);
    turn(1, h);
    turn(2, h);
    q.renormalize_fast();
    q.transform_vector(&pi)
}
