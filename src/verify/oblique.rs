//! Oblique elastic impact of a sphere on a flat wall (Chung & Ooi 2011, test 6; Thornton,
//! Cummins & Cleary 2013). In Maw's normalisation, psi = 2(1-nu)/((2-nu) mu) * V_t/V_n with
//! V_t the tangential velocity of the contact point, and chi = (1 + m R^2/I)(1-nu)/(2-nu).
//! In gross sliding (psi1 >= 4 chi for e = 1) rigid-body Coulomb theory is exact:
//! psi2 = psi1 - 4 chi, omega = 5 mu (1+e) V_n / (2R), V_x' = V_x - mu (1+e) V_n.
//! Below it the contact sticks for part of the impact and the rebound depends on the
//! Mindlin spring: there the engine is cross-checked against an independent integration of the
//! reduced two-degree-of-freedom model (Hertz normal, Mindlin tangential with Coulomb cap).

use nalgebra::{UnitQuaternion, Vector3};
use serde::Serialize;

use super::Check;
use crate::dem::{ClumpTemplate, EngineError, Material, Wall, WallShape, World, WorldConfig};

// Chung & Ooi (2011) test 6: an alumina sphere at 3.9 m/s. The wall is of the same material;
// the ratio of tangential to normal stiffness, and so chi, is the same as for a rigid wall.
const RADIUS: f64 = 0.0025;
const SPEED: f64 = 3.9;
const FRICTION: f64 = 0.092;
const MATERIAL: Material = Material {
    density: 4000.0,
    youngs_pa: 3.8e11,
    poisson: 0.23,
};

/// What an oblique impact measured.
#[derive(Debug, Clone, Serialize)]
pub struct ObliqueReport {
    /// Normalised incidence psi1.
    pub psi1: f64,
    /// Normalised rebound psi2 measured.
    pub psi2: f64,
    /// Rebound angular velocity omega_y [rad/s]: positive is forward rolling.
    pub omega: f64,
    /// Tangential velocity of the centre after impact [m/s].
    pub vx_after: f64,
    /// Rebound angle of the centre's velocity from the normal \[deg\].
    pub rebound_angle_deg: f64,
    /// chi = (1 + m R^2/I)(1-nu)/(2-nu) = 3.5 (1-nu)/(2-nu) for a solid sphere.
    pub chi: f64,
    /// The reduced-model values for the same impact: (psi2, omega, vx_after).
    pub reduced: (f64, f64, f64),
}

fn psi_factor() -> f64 {
    2.0 * (1.0 - MATERIAL.poisson) / ((2.0 - MATERIAL.poisson) * FRICTION)
}

impl ObliqueReport {
    /// In gross sliding: psi2, omega and the rebound angle against rigid-body theory (1%);
    /// otherwise psi2 (error relative to psi1) and omega (relative to its gross-sliding value)
    /// against the reduced model (1%).
    pub fn checks(&self) -> Vec<Check> {
        let vn = SPEED / (1.0 + (self.psi1 / psi_factor()).powi(2)).sqrt();
        let vx_in = vn * self.psi1 / psi_factor();
        let sliding = self.psi1 >= 4.0 * self.chi;
        let label = |what: &str| format!("{what} at psi1 = {}", self.psi1);
        if sliding {
            let name = "oblique impact, gross sliding (rigid-body Coulomb theory)";
            let omega = 5.0 * FRICTION * 2.0 * vn / (2.0 * RADIUS);
            let vx = vx_in - FRICTION * 2.0 * vn;
            vec![
                Check::new(
                    name,
                    label("psi2"),
                    self.psi2,
                    self.psi1 - 4.0 * self.chi,
                    0.01,
                ),
                Check::new(
                    name,
                    label("omega R / V_n"),
                    self.omega * RADIUS / vn,
                    omega * RADIUS / vn,
                    0.01,
                ),
                Check::new(
                    name,
                    label("rebound angle [deg]"),
                    self.rebound_angle_deg,
                    (vx / vn).atan().to_degrees(),
                    0.01,
                ),
            ]
        } else {
            let name = "oblique impact, partial slip (reduced Hertz-Mindlin model)";
            let omega_sliding = 5.0 * FRICTION * 2.0 * vn / (2.0 * RADIUS);
            vec![
                Check::scaled(
                    name,
                    label("psi2"),
                    self.psi2,
                    self.reduced.0,
                    self.psi1,
                    0.01,
                ),
                Check::scaled(
                    name,
                    label("omega R / V_n"),
                    self.omega * RADIUS / vn,
                    self.reduced.1 * RADIUS / vn,
                    omega_sliding * RADIUS / vn,
                    0.01,
                ),
            ]
        }
    }
}

/// Elastic (e = 1) impact at normalised incidence `psi1` > 0, speed 3.9 m/s, no initial spin.
pub fn oblique_impact(psi1: f64) -> Result<ObliqueReport, EngineError> {
    let tan_theta = psi1 / psi_factor();
    let vn = SPEED / (1.0 + tan_theta * tan_theta).sqrt();
    let vx = vn * tan_theta;
    let config = WorldConfig {
        gravity: Vector3::zeros(),
        ..WorldConfig::default()
    };
    let mut world = World::new(MATERIAL, FRICTION, 1.0, config)?;
    world.add_wall(Wall::fixed(
        WallShape::Plane {
            point: Vector3::zeros(),
            normal: Vector3::z(),
        },
        MATERIAL,
        FRICTION,
    ))?;
    let template = ClumpTemplate::sphere(RADIUS)?;
    let gap = 1e-4 * RADIUS;
    world.add_body(
        &template,
        0,
        1.0,
        Vector3::new(0.0, 0.0, RADIUS + gap),
        UnitQuaternion::identity(),
        Vector3::new(vx, 0.0, -vn),
        Vector3::zeros(),
    );
    let mass = world.bodies().mass[0];
    let pair = *world.wall_pair(0);
    let t_c = pair.hertz_contact_time(RADIUS, mass, vn);
    let dt = t_c / 400.0;
    world.set_time_step(dt)?;
    let mut touched = false;
    for _ in 0..((gap / (vn * dt)) as u64 + (5.0 * t_c / dt) as u64) {
        world.step()?;
        let z = world.bodies().position[0].z;
        if z < RADIUS {
            touched = true;
        } else if touched {
            break;
        }
    }
    let b = world.bodies();
    let (v, w) = (b.velocity[0], b.angular_velocity[0]);
    let vt = v.x - RADIUS * w.y;
    let inertia_ratio = mass * RADIUS * RADIUS / b.inertia[0].x;
    let chi = (1.0 + inertia_ratio) * (1.0 - MATERIAL.poisson) / (2.0 - MATERIAL.poisson);
    Ok(ObliqueReport {
        psi1,
        psi2: psi_factor() * vt / vn,
        omega: w.y,
        vx_after: v.x,
        rebound_angle_deg: (v.x / v.z).atan().to_degrees(),
        chi,
        reduced: reduced_oblique_model(psi1),
    })
}

/// The reduced model of the same impact, integrated independently with 20,000 steps per
/// contact: normal overlap delta with m delta'' = -4/3 E* sqrt(R) delta^1.5; tangential spring
/// xi' = V_t, F_t = -8 G* sqrt(R delta) xi capped at mu F_n (spring reset to the cap);
/// V_t = V_x - a omega_y, V_x' = F_t/m, omega_y' = -a F_t / I with the lever arm
/// a = R - delta/2. Returns (psi2, omega, V_x after).
pub fn reduced_oblique_model(psi1: f64) -> (f64, f64, f64) {
    let nu = MATERIAL.poisson;
    let e_star = 1.0 / (2.0 * (1.0 - nu * nu) / MATERIAL.youngs_pa);
    let g_star = 1.0 / (4.0 * (2.0 - nu) * (1.0 + nu) / MATERIAL.youngs_pa);
    let mass = MATERIAL.density * 4.0 / 3.0 * std::f64::consts::PI * RADIUS.powi(3);
    let inertia = 0.4 * mass * RADIUS * RADIUS;
    let k = 4.0 / 3.0 * e_star * RADIUS.sqrt();
    let tan_theta = psi1 / psi_factor();
    let vn0 = SPEED / (1.0 + tan_theta * tan_theta).sqrt();
    let delta_max = (15.0 * mass * vn0 * vn0 / (16.0 * e_star * RADIUS.sqrt())).powf(0.4);
    let h = 2.943 * delta_max / vn0 / 20_000.0;
    let (mut delta, mut ddot) = (0.0_f64, vn0);
    let (mut vx, mut omega, mut xi) = (vn0 * tan_theta, 0.0_f64, 0.0_f64);
    let force = |delta: f64, xi: &mut f64| -> (f64, f64) {
        let d = delta.max(0.0);
        let f_n = k * d.powf(1.5);
        let kt = 8.0 * g_star * (RADIUS * d).sqrt();
        let mut f_t = -kt * *xi;
        if f_t.abs() > FRICTION * f_n {
            f_t = FRICTION * f_n * f_t.signum();
            *xi = if kt > 0.0 { -f_t / kt } else { 0.0 };
        }
        (f_n, f_t)
    };
    // The contact point sits at R - delta/2 from the centre, as in the engine and LAMMPS.
    let arm = |delta: f64| RADIUS - 0.5 * delta.max(0.0);
    let (mut f_n, mut f_t) = (0.0, 0.0);
    loop {
        // Velocity Verlet in (delta, xi) with the tangential velocity of the contact point.
        ddot -= 0.5 * h * f_n / mass;
        vx += 0.5 * h * f_t / mass;
        omega -= 0.5 * h * arm(delta) * f_t / inertia;
        delta += h * ddot;
        xi += h * (vx - arm(delta) * omega);
        if delta <= 0.0 && ddot < 0.0 {
            break;
        }
        (f_n, f_t) = force(delta, &mut xi);
        ddot -= 0.5 * h * f_n / mass;
        vx += 0.5 * h * f_t / mass;
        omega -= 0.5 * h * arm(delta) * f_t / inertia;
    }
    let vt = vx - RADIUS * omega;
    (psi_factor() * vt / vn0, omega, vx)
}
