//! The Hertz-Mindlin no-slip contact law with restitution-matched viscous damping.
//!
//! Normal: F_n = 4/3 E* sqrt(R*) delta^(3/2) + gamma_n d(delta)/dt, kept >= 0 (no adhesion),
//! gamma_n = 2 sqrt(5/6) B sqrt(S_n m*), S_n = 2 E* sqrt(R* delta) (Johnson 1985; Tsuji 1992;
//! the LIGGGHTS / LAMMPS `hertz/material` form).
//! Tangential (Mindlin no-slip): F_t = -k_t xi - gamma_t v_t, k_t = S_t = 8 G* sqrt(R* delta),
//! gamma_t = 2 sqrt(5/6) B sqrt(S_t m*); xi is the accumulated tangential displacement, rotated
//! each step onto the current tangent plane with its length kept, and capped by Coulomb:
//! |F_t| <= mu F_n, in which case xi is reset to the spring length that gives the capped force.

use nalgebra::Vector3;

use super::material::ContactPair;

/// Geometry and kinematics of one sphere-sphere or sphere-wall contact, as the law needs them.
#[derive(Debug, Clone, Copy)]
pub struct ContactState {
    /// Overlap delta > 0 \[m\].
    pub overlap: f64,
    /// Unit normal, from the first solid towards the second.
    pub normal: Vector3<f64>,
    /// Velocity of the second solid relative to the first at the contact point [m/s].
    pub relative_velocity: Vector3<f64>,
    /// Effective radius R* \[m\].
    pub r_star: f64,
    /// Effective mass m* \[kg\] (from the clumps' masses).
    pub m_star: f64,
}

/// Force on the second solid \[N\] (the first receives its opposite) from `state`, updating the
/// tangential history `xi` \[m\] over `dt`.
#[inline(always)]
pub fn hertz_mindlin(
    pair: &ContactPair,
    state: &ContactState,
    xi: &mut Vector3<f64>,
    dt: f64,
) -> Vector3<f64> {
    let n = state.normal;
    let delta = state.overlap;
    let root = (state.r_star * delta).sqrt();
    let v_n = state.relative_velocity.dot(&n);
    let v_t = state.relative_velocity - n * v_n;

    let s_n = 2.0 * pair.e_star * root;
    let elastic_n = 2.0 / 3.0 * s_n * delta;
    // gamma = 2 sqrt(5/6) B sqrt(S m*): sqrt(root m*) is shared by both directions.
    let damping_root = (root * state.m_star).sqrt();
    let gamma_n = damping_root * pair.damping_normal;
    // v_n < 0 while approaching: the damping then adds to the repulsion.
    let f_n = (elastic_n - gamma_n * v_n).max(0.0);

    // Rotate the history onto the current tangent plane, keeping its length.
    let old_len2 = xi.norm_squared();
    if old_len2 > 0.0 {
        *xi -= n * xi.dot(&n);
        let new_len2 = xi.norm_squared();
        if new_len2 > 0.0 {
            *xi *= (old_len2 / new_len2).sqrt();
        }
    }
    *xi += v_t * dt;

    let k_t = 8.0 * pair.g_star * root;
    let gamma_t = damping_root * pair.damping_tangential;
    let mut f_t = -(*xi * k_t) - v_t * gamma_t;
    let f_t_max = pair.friction * f_n;
    let f_t_len2 = f_t.norm_squared();
    if f_t_len2 > f_t_max * f_t_max {
        f_t *= f_t_max / f_t_len2.sqrt();
        *xi = -(f_t + v_t * gamma_t) / k_t;
    }
    n * f_n + f_t
}

/// Elastic energy stored in a contact \[J\]: the Hertz potential 8/15 E* sqrt(R*) delta^(5/2)
/// plus the tangential spring's F_s^2 / (2 k_t), where F_s = k_t |xi| is the spring force,
/// at most mu times the elastic normal force. A sliding contact's history is reset to
/// -(F_t + gamma_t v_t) / k_t, which carries the damping force too: uncapped, its
/// 1/2 k_t |xi|^2 would grow with the sliding speed without any work done (even at mu = 0).
pub fn stored_energy(pair: &ContactPair, r_star: f64, overlap: f64, xi: &Vector3<f64>) -> f64 {
    let root = (r_star * overlap).sqrt();
    let k_t = 8.0 * pair.g_star * root;
    let elastic_n = 4.0 / 3.0 * pair.e_star * root * overlap;
    let spring = (k_t * xi.norm()).min(pair.friction * elastic_n);
    let tangential = if k_t > 0.0 {
        0.5 * spring * spring / k_t
    } else {
        0.0
    };
    0.4 * elastic_n * overlap + tangential
}
