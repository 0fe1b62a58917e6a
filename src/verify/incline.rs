//! A flat clump (n x n overlapping spheres, 3 x 3 by default) on an inclined plane: Coulomb's
//! law says it stays at rest below the friction angle atan(mu) and slides with acceleration
//! g (sin t - mu cos t) above it.

use nalgebra::{UnitQuaternion, Vector3};
use serde::Serialize;

use super::Check;
use crate::dem::{
    ClumpTemplate, EngineError, Material, Sphere, Wall, WallShape, World, WorldConfig,
};

const FRICTION: f64 = 0.5;
const G: f64 = 9.81;

/// What the block did on the incline.
#[derive(Debug, Clone, Serialize)]
pub struct InclineReport {
    /// The plane's angle from the horizontal \[deg\].
    pub incline_deg: f64,
    /// Friction coefficient of the block on the plane [-].
    pub friction: f64,
    /// Displacement down the slope between 0.1 s and 0.3 s \[m\].
    pub slide_m: f64,
    /// Mean acceleration down the slope between 0.1 s and 0.3 s [m/s^2].
    pub acceleration: f64,
    /// g (sin t - mu cos t), or 0 below the friction angle.
    pub theory_acceleration: f64,
}

impl InclineReport {
    /// Acceleration within 1% above the friction angle; below it, the slide over 0.2 s is
    /// under 0.1% of a frictionless slide's.
    pub fn checks(&self) -> Vec<Check> {
        let t = self.incline_deg.to_radians();
        if self.theory_acceleration > 0.0 {
            vec![Check::new(
                "block on incline, sliding",
                format!("acceleration [m/s^2] at {} deg", self.incline_deg),
                self.acceleration,
                self.theory_acceleration,
                0.01,
            )]
        } else {
            let free = 0.5 * G * t.sin() * 0.2 * 0.2;
            vec![Check::new(
                "block on incline, at rest",
                format!("slide / frictionless slide at {} deg", self.incline_deg),
                self.slide_m / free,
                0.0,
                1e-3,
            )]
        }
    }
}

/// Places the 3 x 3 block with mu = 0.5 on a plane inclined by `incline_deg` and follows it
/// for 0.3 s.
pub fn block_on_incline(incline_deg: f64) -> Result<InclineReport, EngineError> {
    block_on_incline_with(incline_deg, FRICTION, 3)
}

/// Places a block of `per_side` x `per_side` spheres (spacing 1.5 r) with friction coefficient
/// `friction` on a plane inclined by `incline_deg` and follows it for 0.3 s. The block tips
/// over instead of sliding unless its half width, 0.75 (per_side - 1) r, exceeds
/// mu r and tan(incline) r (its centre of mass is r above the plane).
pub fn block_on_incline_with(
    incline_deg: f64,
    friction: f64,
    per_side: usize,
) -> Result<InclineReport, EngineError> {
    let t = incline_deg.to_radians();
    let material = Material {
        density: 2650.0,
        youngs_pa: 1e8,
        poisson: 0.25,
    };
    let config = WorldConfig {
        gravity: Vector3::new(0.0, 0.0, -G),
        ..WorldConfig::default()
    };
    let mut world = World::new(material, friction, 0.5, config)?;
    let normal = Vector3::new(t.sin(), 0.0, t.cos());
    let downhill = Vector3::new(t.cos(), 0.0, -t.sin());
    world.add_wall(Wall::fixed(
        WallShape::Plane {
            point: Vector3::zeros(),
            normal,
        },
        material,
        friction,
    ))?;
    let r = 0.005;
    let spheres: Vec<Sphere> = (0..per_side * per_side)
        .map(|k| Sphere {
            centre: Vector3::new(
                (k % per_side) as f64 * 1.5 * r,
                (k / per_side) as f64 * 1.5 * r,
                0.0,
            ),
            radius: r,
        })
        .collect();
    let template = ClumpTemplate::new(&spheres)?;
    // The largest principal moment of a flat block is about its normal (body z).
    let orientation = UnitQuaternion::rotation_between(&Vector3::z(), &normal)
        .unwrap_or_else(UnitQuaternion::identity);
    world.add_body(
        &template,
        0,
        1.0,
        normal * (r + 1e-6),
        orientation,
        Vector3::zeros(),
        Vector3::zeros(),
    );
    world.auto_time_step(0.1, 0.1)?;
    let dt = world.time_step();
    let sample = |w: &World| {
        let b = w.bodies();
        (b.position[0].dot(&downhill), b.velocity[0].dot(&downhill))
    };
    world.run((0.1 / dt).round() as u64)?;
    let (x1, v1) = sample(&world);
    let t1 = world.time();
    world.run((0.2 / dt).round() as u64)?;
    let (x2, v2) = sample(&world);
    let t2 = world.time();
    let theory = G * (t.sin() - friction * t.cos());
    Ok(InclineReport {
        incline_deg,
        friction,
        slide_m: x2 - x1,
        acceleration: (v2 - v1) / (t2 - t1),
        theory_acceleration: theory.max(0.0),
    })
}
