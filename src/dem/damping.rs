//! Viscous damping that realises a requested coefficient of restitution for Hertz contacts.
//!
//! The damping force is gamma * d(delta)/dt with gamma = 2 sqrt(5/6) B sqrt(S_n m*) and
//! S_n = 2 E* sqrt(R* delta) (the Tsuji / LIGGGHTS form). Scaling delta by the undamped peak and
//! time by delta/v turns the binary impact into
//!
//!   s'' = -s^(3/2) - sqrt(5) B s^(1/4) s',   s(0) = 0, s'(0) = 1,
//!
//! with the total normal force kept non-negative (no attraction). The restitution e = -s'(end)
//! therefore depends on B alone, not on speed, mass, radius or stiffness. The usual closed form
//! B = -ln e / sqrt(ln^2 e + pi^2) is exact only for a linear spring; here e(B) is integrated
//! numerically and inverted by bisection, once per material pair.

/// Restitution realised by dimensionless damping `b` >= 0 in a binary Hertz impact.
pub fn restitution_for_damping_ratio(b: f64) -> f64 {
    let c = 5f64.sqrt() * b;
    // Acceleration of the scaled overlap; the total force is clamped at zero (no adhesion).
    let accel = |s: f64, v: f64| -> f64 {
        let sp = s.max(0.0);
        let force = sp * sp.sqrt() + c * sp.sqrt().sqrt() * v;
        -force.max(0.0)
    };
    // The undamped contact lasts about 3.2 scaled time units; damping lengthens it.
    let h = 2.0e-4;
    let (mut s, mut v) = (0.0_f64, 1.0_f64);
    for _ in 0..20_000_000 {
        let (k1s, k1v) = (v, accel(s, v));
        let (k2s, k2v) = (
            v + 0.5 * h * k1v,
            accel(s + 0.5 * h * k1s, v + 0.5 * h * k1v),
        );
        let (k3s, k3v) = (
            v + 0.5 * h * k2v,
            accel(s + 0.5 * h * k2s, v + 0.5 * h * k2v),
        );
        let (k4s, k4v) = (v + h * k3v, accel(s + h * k3s, v + h * k3v));
        let s_next = s + h / 6.0 * (k1s + 2.0 * k2s + 2.0 * k3s + k4s);
        let v_next = v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        if v_next < 0.0 && (s_next <= 0.0 || accel(s_next, v_next) == 0.0) {
            // Once the force has vanished on the way out, the velocity no longer changes.
            return -v_next;
        }
        if v_next >= 0.0 && s_next <= 0.0 {
            // Fully damped: the bodies stay together (only as b -> infinity).
            return 0.0;
        }
        s = s_next;
        v = v_next;
    }
    0.0
}

/// Dimensionless damping B that realises restitution `e` in (0, 1] (bisection on the monotone
/// relation [`restitution_for_damping_ratio`], to 1e-10 in B).
pub fn damping_ratio_for_restitution(e: f64) -> f64 {
    if e >= 1.0 {
        return 0.0;
    }
    let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
    while restitution_for_damping_ratio(hi) > e {
        hi *= 2.0;
        if hi > 1e3 {
            return hi;
        }
    }
    while hi - lo > 1e-10 {
        let mid = 0.5 * (lo + hi);
        if restitution_for_damping_ratio(mid) > e {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The closed-form approximation B = -ln e / sqrt(ln^2 e + pi^2) (exact for a linear spring),
/// kept for comparison only.
pub fn closed_form_damping_ratio(e: f64) -> f64 {
    let l = e.ln();
    -l / (l * l + std::f64::consts::PI.powi(2)).sqrt()
}
