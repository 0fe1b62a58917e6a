//! Rigid-body rotation: the NO_SQUISH symplectic splitting (Miller et al., J. Chem. Phys. 116,
//! 8649, 2002). The free rotation over a step is composed of exact rotations about the principal
//! axes, h/2 about axis 3, h/2 about 2, h about 1, h/2 about 2, h/2 about 3. Each sub-rotation
//! keeps the space-frame angular momentum and the body-frame |L| exactly, and the composition is
//! time-reversible and symplectic, so the energy of a free body oscillates without drift.

use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};

/// sin and cos of a half angle; a Taylor series (exact to rounding below 0.01 rad) avoids the
/// library call for the small angles of a DEM step.
#[inline]
fn half_angle_sin_cos(x: f64) -> (f64, f64) {
    if x.abs() < 1e-2 {
        let x2 = x * x;
        // Truncation below x^7/5040 and x^8/40320: under 2e-16 relative for |x| < 0.01.
        let s = x * (1.0 - x2 * (1.0 / 6.0) * (1.0 - x2 * (1.0 / 20.0)));
        let c = 1.0 - x2 * 0.5 * (1.0 - x2 * (1.0 / 12.0) * (1.0 - x2 * (1.0 / 30.0)));
        (s, c)
    } else {
        x.sin_cos()
    }
}

/// Rotates the body about its principal axis K by phi = pi_K * `rate` (`rate` = h / I_K):
/// q <- q (x) (cos phi/2, sin phi/2 e_K), and the body-frame angular momentum `pi` by -phi about
/// the same axis.
#[inline(always)]
fn turn<const K: usize>(q: &mut Quaternion<f64>, pi: &mut Vector3<f64>, rate: f64) {
    let (s, c) = half_angle_sin_cos(0.5 * pi[K] * rate);
    let (w, x, y, z) = (q.w, q.i, q.j, q.k);
    let (cos, sin) = (c * c - s * s, 2.0 * s * c);
    match K {
        0 => {
            *q = Quaternion::new(w * c - x * s, w * s + c * x, c * y + z * s, c * z - y * s);
            let (py, pz) = (pi.y, pi.z);
            pi.y = cos * py + sin * pz;
            pi.z = -sin * py + cos * pz;
        }
        1 => {
            *q = Quaternion::new(w * c - y * s, c * x - z * s, w * s + c * y, c * z + x * s);
            let (px, pz) = (pi.x, pi.z);
            pi.x = cos * px - sin * pz;
            pi.z = sin * px + cos * pz;
        }
        _ => {
            *q = Quaternion::new(w * c - z * s, c * x + y * s, c * y - x * s, w * s + c * z);
            let (px, py) = (pi.x, pi.y);
            pi.x = cos * px + sin * py;
            pi.y = -sin * px + cos * py;
        }
    }
}

/// Advances the orientation `q` (body to world) of a free rigid body over `dt` [s], given its
/// world-frame angular momentum `l` [kg m^2/s] and inverse principal moments `inv_inertia`
/// [1/(kg m^2)].
/// Returns the rotation matrix of the new orientation, the world-frame angular momentum (equal
/// to `l` up to rounding) and the angular velocity [rad/s].
#[inline]
pub fn rotate_free(
    q: &mut UnitQuaternion<f64>,
    l: &Vector3<f64>,
    inv_inertia: &Vector3<f64>,
    dt: f64,
) -> (Matrix3<f64>, Vector3<f64>, Vector3<f64>) {
    let mut pi = q.inverse_transform_vector(l);
    let mut raw = q.into_inner();
    let h = 0.5 * dt;
    turn::<2>(&mut raw, &mut pi, inv_inertia.z * h);
    turn::<1>(&mut raw, &mut pi, inv_inertia.y * h);
    turn::<0>(&mut raw, &mut pi, inv_inertia.x * dt);
    turn::<1>(&mut raw, &mut pi, inv_inertia.y * h);
    turn::<2>(&mut raw, &mut pi, inv_inertia.z * h);
    // Each turn keeps |q| to rounding; a first-order renormalisation stops the drift.
    raw *= 0.5 * (3.0 - raw.norm_squared());
    *q = UnitQuaternion::new_unchecked(raw);
    let r = q.to_rotation_matrix().into_inner();
    (r, r * pi, r * pi.component_mul(inv_inertia))
}
