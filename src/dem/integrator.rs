//! Rigid-body rotation: the NO_SQUISH symplectic splitting (Miller et al., J. Chem. Phys. 116,
//! 8649, 2002). The free rotation over a step is composed of exact rotations about the principal
//! axes, h/2 about axis 3, h/2 about 2, h about 1, h/2 about 2, h/2 about 3. Each sub-rotation
//! keeps the space-frame angular momentum and the body-frame |L| exactly, and the composition is
//! time-reversible and symplectic, so the energy of a free body oscillates without drift.

use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};

/// sin x by its Taylor series, exact to rounding for |x| < 0.01 (truncation below x^7/5040:
/// under 2e-16 relative).
#[inline(always)]
fn taylor_sin(x: f64) -> f64 {
    let x2 = x * x;
    x * (1.0 - x2 * (1.0 / 6.0) * (1.0 - x2 * (1.0 / 20.0)))
}

/// cos x by its Taylor series, exact to rounding for |x| < 0.01 (truncation below x^8/40320).
#[inline(always)]
fn taylor_cos(x: f64) -> f64 {
    let x2 = x * x;
    1.0 - x2 * 0.5 * (1.0 - x2 * (1.0 / 12.0) * (1.0 - x2 * (1.0 / 30.0)))
}

/// sin and cos of a half angle; the Taylor series avoids the library call for the small angles
/// of a DEM step.
#[inline]
fn half_angle_sin_cos(x: f64) -> (f64, f64) {
    if x.abs() < 1e-2 {
        (taylor_sin(x), taylor_cos(x))
    } else {
        x.sin_cos()
    }
}

/// One number per body of a batch.
type Lanes<const N: usize> = [f64; N];

/// Rotates each body of a batch about its principal axis K by phi = pi_K * `rate` (`rate` = h
/// / I_K): q <- q (x) (cos phi/2, sin phi/2 e_K), and the body-frame angular momentum `pi` by
/// -phi about the same axis. The bodies' operations are independent and the same, lane by lane,
/// so the compiler can run them side by side in vector registers; each lane's result is the
/// same to the bit as a batch of one.
#[inline(always)]
fn turn<const K: usize, const N: usize>(
    q: &mut [Lanes<N>; 4],
    pi: &mut [Lanes<N>; 3],
    rate: &Lanes<N>,
) {
    let x: Lanes<N> = std::array::from_fn(|n| 0.5 * pi[K][n] * rate[n]);
    let (s, c): (Lanes<N>, Lanes<N>) = if x.iter().all(|x| x.abs() < 1e-2) {
        (
            std::array::from_fn(|n| taylor_sin(x[n])),
            std::array::from_fn(|n| taylor_cos(x[n])),
        )
    } else {
        let sc: [(f64, f64); N] = std::array::from_fn(|n| half_angle_sin_cos(x[n]));
        (
            std::array::from_fn(|n| sc[n].0),
            std::array::from_fn(|n| sc[n].1),
        )
    };
    let [w, i, j, k] = *q;
    let cos: Lanes<N> = std::array::from_fn(|n| c[n] * c[n] - s[n] * s[n]);
    let sin: Lanes<N> = std::array::from_fn(|n| 2.0 * s[n] * c[n]);
    let (a, b) = match K {
        0 => (1, 2),
        1 => (0, 2),
        _ => (0, 1),
    };
    let (pa, pb) = (pi[a], pi[b]);
    for n in 0..N {
        let (w, x, y, z, s, c) = (w[n], i[n], j[n], k[n], s[n], c[n]);
        let turned = match K {
            0 => [w * c - x * s, w * s + c * x, c * y + z * s, c * z - y * s],
            1 => [w * c - y * s, c * x - z * s, w * s + c * y, c * z + x * s],
            _ => [w * c - z * s, c * x + y * s, c * y - x * s, w * s + c * z],
        };
        for (component, value) in q.iter_mut().zip(turned) {
            component[n] = value;
        }
        // About x and z the pair (a, b) turns by -phi; about y, (x, z) turns by +phi.
        let (ca, sa) = (cos[n], if K == 1 { -sin[n] } else { sin[n] });
        pi[a][n] = ca * pa[n] + sa * pb[n];
        pi[b][n] = -sa * pa[n] + ca * pb[n];
    }
}

/// Advances the orientation `q` (body to world) of a free rigid body over `dt` \[s\], given its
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
    let mut qs = [*q];
    let [out] = rotate_free_batch(&mut qs, &[*l], &[*inv_inertia], dt);
    *q = qs[0];
    out
}

/// [`rotate_free`] for a batch of `N` bodies at once, the same result for each to the bit.
#[inline]
pub fn rotate_free_batch<const N: usize>(
    q: &mut [UnitQuaternion<f64>; N],
    l: &[Vector3<f64>; N],
    inv_inertia: &[Vector3<f64>; N],
    dt: f64,
) -> [(Matrix3<f64>, Vector3<f64>, Vector3<f64>); N] {
    let body_l: [Vector3<f64>; N] = std::array::from_fn(|n| q[n].inverse_transform_vector(&l[n]));
    let mut pi: [Lanes<N>; 3] = std::array::from_fn(|a| std::array::from_fn(|n| body_l[n][a]));
    let mut raw: [Lanes<N>; 4] = [
        std::array::from_fn(|n| q[n].w),
        std::array::from_fn(|n| q[n].i),
        std::array::from_fn(|n| q[n].j),
        std::array::from_fn(|n| q[n].k),
    ];
    let h = 0.5 * dt;
    let rate = |axis: usize, step: f64| -> Lanes<N> {
        std::array::from_fn(|n| inv_inertia[n][axis] * step)
    };
    let (half_z, half_y, full_x) = (rate(2, h), rate(1, h), rate(0, dt));
    turn::<2, N>(&mut raw, &mut pi, &half_z);
    turn::<1, N>(&mut raw, &mut pi, &half_y);
    turn::<0, N>(&mut raw, &mut pi, &full_x);
    turn::<1, N>(&mut raw, &mut pi, &half_y);
    turn::<2, N>(&mut raw, &mut pi, &half_z);
    std::array::from_fn(|n| {
        let mut turned = Quaternion::new(raw[0][n], raw[1][n], raw[2][n], raw[3][n]);
        // Each turn keeps |q| to rounding; a first-order renormalisation stops the drift.
        turned *= 0.5 * (3.0 - turned.norm_squared());
        q[n] = UnitQuaternion::new_unchecked(turned);
        let r = q[n].to_rotation_matrix().into_inner();
        let p = Vector3::new(pi[0][n], pi[1][n], pi[2][n]);
        (r, r * p, r * p.component_mul(&inv_inertia[n]))
    })
}
