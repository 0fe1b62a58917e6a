//! Binary normal impact: two identical spheres head-on, or a sphere on a fixed flat wall.
//! Theory: Hertz (Johnson 1985, section 11.4) for duration and peak overlap; restitution as
//! requested.

use nalgebra::{UnitQuaternion, Vector3};
use serde::Serialize;

use super::Check;
use crate::dem::{ClumpTemplate, EngineError, Material, Wall, WallShape, World, WorldConfig};

/// What the sphere hits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ImpactTarget {
    /// An identical free sphere at rest.
    Sphere,
    /// A fixed flat wall of the same material.
    Wall,
}

/// Parameters of a binary impact.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ImpactSetup {
    /// A free sphere or a fixed wall.
    pub target: ImpactTarget,
    /// Radius of the sphere(s) \[m\].
    pub radius_m: f64,
    /// Solid density [kg/m^3].
    pub density: f64,
    /// Young's modulus E \[Pa\].
    pub youngs_pa: f64,
    /// Poisson's ratio nu [-].
    pub poisson: f64,
    /// The contact law's normal coefficient of restitution [-].
    pub restitution: f64,
    /// Approach speed [m/s].
    pub speed_m_s: f64,
    /// Time step as a fraction of the undamped Hertz contact time.
    pub steps_per_contact: f64,
}

impl ImpactSetup {
    /// The default elastic benchmark: a 10 mm glass-like sphere at 1 m/s.
    pub fn elastic(target: ImpactTarget) -> Self {
        Self {
            target,
            radius_m: 0.01,
            density: 2650.0,
            youngs_pa: 5e7,
            poisson: 0.25,
            restitution: 1.0,
            speed_m_s: 1.0,
            steps_per_contact: 400.0,
        }
    }
}

/// What a binary impact measured, with the Hertz values.
#[derive(Debug, Clone, Serialize)]
pub struct ImpactReport {
    /// What was run.
    pub setup: ImpactSetup,
    /// Relative separation speed after / approach speed before.
    pub realised_restitution: f64,
    /// From first touch to separation, as simulated \[s\].
    pub contact_duration_s: f64,
    /// Deepest overlap, as simulated \[m\].
    pub peak_overlap_m: f64,
    /// Undamped Hertz contact duration \[s\].
    pub hertz_contact_duration_s: f64,
    /// Undamped Hertz peak overlap \[m\].
    pub hertz_peak_overlap_m: f64,
    /// The time step used \[s\].
    pub time_step_s: f64,
}

impl ImpactReport {
    /// Duration and peak overlap against Hertz and the rebound speed against the approach
    /// speed (elastic case).
    pub fn checks(&self) -> Vec<Check> {
        let name = match self.setup.target {
            ImpactTarget::Sphere => "normal elastic impact, sphere-sphere",
            ImpactTarget::Wall => "normal elastic impact, sphere-wall",
        };
        vec![
            Check::new(
                name,
                "contact duration [s]",
                self.contact_duration_s,
                self.hertz_contact_duration_s,
                0.01,
            ),
            Check::new(
                name,
                "peak overlap [m]",
                self.peak_overlap_m,
                self.hertz_peak_overlap_m,
                0.01,
            ),
            Check::new(
                name,
                "rebound speed / impact speed",
                self.realised_restitution,
                1.0,
                0.001,
            ),
        ]
    }

    /// Realised against requested restitution, within 0.5%.
    pub fn restitution_check(&self) -> Vec<Check> {
        vec![Check::new(
            "restitution from damping, sphere-sphere",
            format!("e realised for e = {}", self.setup.restitution),
            self.realised_restitution,
            self.setup.restitution,
            0.005,
        )]
    }
}

/// Simulates one binary normal impact along x without gravity.
pub fn normal_impact(setup: &ImpactSetup) -> Result<ImpactReport, EngineError> {
    let material = Material {
        density: setup.density,
        youngs_pa: setup.youngs_pa,
        poisson: setup.poisson,
    };
    let config = WorldConfig {
        gravity: Vector3::zeros(),
        ..WorldConfig::default()
    };
    let mut world = World::new(material, 0.0, setup.restitution, config)?;
    let template = ClumpTemplate::sphere(setup.radius_m)?;
    let r = setup.radius_m;
    let v = setup.speed_m_s;
    if !(v.is_finite() && v > 0.0) {
        return Err(EngineError::InvalidInput(format!(
            "speed: must be a positive number [m/s], got {v}"
        )));
    }
    let gap = 0.01 * r;
    let still = Vector3::zeros();
    let id = UnitQuaternion::identity();
    let start_x = match setup.target {
        ImpactTarget::Sphere => -2.0 * r - gap,
        ImpactTarget::Wall => -r - gap,
    };
    let mover = world.add_body(
        &template,
        0,
        1.0,
        Vector3::new(start_x, 0.0, 0.0),
        id,
        Vector3::new(v, 0.0, 0.0),
        still,
    );
    let mass = world.bodies().mass[mover];
    let (r_star, m_star) = match setup.target {
        ImpactTarget::Sphere => {
            world.add_body(&template, 0, 1.0, Vector3::zeros(), id, still, still);
            (r / 2.0, mass / 2.0)
        }
        ImpactTarget::Wall => {
            world.add_wall(Wall::fixed(
                WallShape::Plane {
                    point: Vector3::zeros(),
                    normal: -Vector3::x(),
                },
                material,
                0.0,
            ))?;
            (r, mass)
        }
    };
    let pair = *world.particle_pair();
    let t_hertz = pair.hertz_contact_time(r_star, m_star, v);
    let delta_hertz = pair.hertz_peak_overlap(r_star, m_star, v);
    let dt = t_hertz / setup.steps_per_contact;
    world.set_time_step(dt)?;

    // Gap of the moving sphere's surface to the target, negative when overlapping [m].
    let gap_of = |w: &World| -> f64 {
        let b = w.bodies();
        match setup.target {
            ImpactTarget::Sphere => (b.position[1] - b.position[0]).x - 2.0 * r,
            ImpactTarget::Wall => -b.position[0].x - r,
        }
    };
    let speed_of = |w: &World| -> f64 {
        let b = w.bodies();
        match setup.target {
            ImpactTarget::Sphere => (b.velocity[0] - b.velocity[1]).x,
            ImpactTarget::Wall => b.velocity[0].x,
        }
    };
    let mut previous = gap_of(&world);
    let mut start = None;
    let mut end = None;
    let mut peak = 0.0_f64;
    // Generous cap: a strongly damped contact lasts several Hertz times.
    let max_steps = (gap / (v * dt)) as u64 + 40 * setup.steps_per_contact as u64;
    for _ in 0..max_steps {
        world.step()?;
        let g = gap_of(&world);
        let t = world.time();
        if start.is_none() && g < 0.0 {
            start = Some(t - dt * (-g) / (previous - g));
        }
        if start.is_some() {
            peak = peak.max(-g);
            if g >= 0.0 {
                end = Some(t - dt * g / (g - previous));
                break;
            }
        }
        previous = g;
    }
    let (Some(start), Some(end)) = (start, end) else {
        return Err(EngineError::InvalidInput(
            "impact: the spheres did not separate within 40 Hertz contact times".to_string(),
        ));
    };
    Ok(ImpactReport {
        setup: *setup,
        realised_restitution: -speed_of(&world) / v,
        contact_duration_s: end - start,
        peak_overlap_m: peak,
        hertz_contact_duration_s: t_hertz,
        hertz_peak_overlap_m: delta_hertz,
        time_step_s: dt,
    })
}

/// The Hertz duration factor ([`crate::dem::HERTZ_DURATION_FACTOR`]) cross-checked by quadrature of
/// 2 * int_0^1 (1 - x^(5/2))^(-1/2) dx (substituting x = 1 - u^2 removes the singularity).
pub fn hertz_duration_factor_by_quadrature() -> f64 {
    let n = 200_000;
    let h = 1.0 / n as f64;
    let mut sum = 0.0;
    for k in 0..n {
        let u = (k as f64 + 0.5) * h;
        let x: f64 = 1.0 - u * u;
        sum += 2.0 * u / (1.0 - x.powf(2.5)).sqrt() * h;
    }
    2.0 * sum
}
