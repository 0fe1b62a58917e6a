//! A free asymmetric clump without gravity: the rigid-body invariants (energy, space-frame
//! angular momentum) must be conserved, and a spin about the intermediate principal axis must
//! flip periodically (the Dzhanibekov effect), at the time Euler's equations give.

use nalgebra::{UnitQuaternion, Vector3};
use serde::Serialize;

use super::Check;
use crate::dem::{ClumpTemplate, EngineError, Material, Sphere, World, WorldConfig};

/// What the free-rotation runs measured.
#[derive(Debug, Clone, Serialize)]
pub struct FreeRotationReport {
    /// Engine steps run.
    pub steps: u64,
    /// Largest |E(t) - E(0)| / E(0) seen [-].
    pub energy_drift: f64,
    /// Largest |L(t) - L(0)| / |L(0)| seen [-].
    pub momentum_drift: f64,
    /// Times of the first two flips of the intermediate-axis spin \[s\], engine and Euler's
    /// equations (RK4).
    pub flip_times_engine: FlipTimes,
    /// The same from Euler's equations (RK4) \[s\].
    pub flip_times_euler: FlipTimes,
}

impl FreeRotationReport {
    /// Drifts below 1e-6; flip times within 1% of Euler's equations.
    pub fn checks(&self) -> Vec<Check> {
        let name = "free asymmetric clump";
        let steps = self.steps;
        vec![
            Check::new(
                name,
                format!("energy drift over {steps} steps"),
                self.energy_drift,
                0.0,
                1e-6,
            ),
            Check::new(
                name,
                format!("angular momentum drift over {steps} steps"),
                self.momentum_drift,
                0.0,
                1e-6,
            ),
            Check::new(
                "Dzhanibekov flip",
                "first flip time [s]",
                self.flip_times_engine.0,
                self.flip_times_euler.0,
                0.01,
            ),
            Check::new(
                "Dzhanibekov flip",
                "second flip time [s]",
                self.flip_times_engine.1,
                self.flip_times_euler.1,
                0.01,
            ),
        ]
    }
}

/// An asymmetric 4-sphere clump (three distinct principal moments).
pub fn asymmetric_clump() -> Result<ClumpTemplate, EngineError> {
    let s = |x: f64, y: f64, z: f64, r: f64| Sphere {
        centre: Vector3::new(x, y, z) * 0.01,
        radius: r * 0.01,
    };
    ClumpTemplate::new(&[
        s(0.0, 0.0, 0.0, 1.0),
        s(1.2, 0.0, 0.0, 0.8),
        s(0.0, 0.8, 0.0, 0.6),
        s(-0.5, -0.3, 0.7, 0.5),
    ])
}

fn free_world(
    template: &ClumpTemplate,
    body_omega: Vector3<f64>,
    dt: f64,
) -> Result<World, EngineError> {
    let material = Material {
        density: 2650.0,
        youngs_pa: 1e8,
        poisson: 0.25,
    };
    let config = WorldConfig {
        gravity: Vector3::zeros(),
        ..WorldConfig::default()
    };
    let mut world = World::new(material, 0.5, 0.9, config)?;
    let q = UnitQuaternion::from_euler_angles(0.3, -0.2, 0.9);
    world.add_body(
        template,
        0,
        1.0,
        Vector3::zeros(),
        q,
        Vector3::zeros(),
        q * body_omega,
    );
    world.set_time_step(dt)?;
    Ok(world)
}

/// Runs the invariants check for `steps` steps and the Dzhanibekov flip.
pub fn free_rotation(steps: u64) -> Result<FreeRotationReport, EngineError> {
    let template = asymmetric_clump()?;
    let omega = Vector3::new(3.0, -5.0, 7.0);
    let dt = 5e-4 / omega.norm();
    let mut world = free_world(&template, omega, dt)?;
    let e0 = world.kinetic_energy();
    let l0 = world.bodies().angular_momentum[0];
    let (mut energy_drift, mut momentum_drift) = (0.0_f64, 0.0_f64);
    for _ in 0..steps {
        world.step()?;
        let e = world.kinetic_energy();
        let l = world.bodies().angular_momentum[0];
        energy_drift = energy_drift.max(((e - e0) / e0).abs());
        momentum_drift = momentum_drift.max((l - l0).norm() / l0.norm());
    }
    let (engine, euler) = dzhanibekov_flip_times(&template)?;
    Ok(FreeRotationReport {
        steps,
        energy_drift,
        momentum_drift,
        flip_times_engine: engine,
        flip_times_euler: euler,
    })
}

/// Times of the first two flips \[s\].
pub type FlipTimes = (f64, f64);

/// Times of the first two sign changes of the body-frame spin about the intermediate axis,
/// for a spin of 10 rad/s about it perturbed by 0.01 rad/s about the others: from the engine,
/// and from Euler's equations integrated by RK4 at a 100x smaller step.
pub fn dzhanibekov_flip_times(
    template: &ClumpTemplate,
) -> Result<(FlipTimes, FlipTimes), EngineError> {
    let omega = Vector3::new(0.01, 10.0, 0.01);
    let dt = 1e-4;
    let mut world = free_world(template, omega, dt)?;
    let inertia = world.bodies().inertia[0];
    let mut flips = Vec::new();
    let mut previous = omega.y;
    while flips.len() < 2 && world.time() < 100.0 {
        world.step()?;
        let b = world.bodies();
        let pi = b.orientation[0].inverse_transform_vector(&b.angular_momentum[0]);
        let w = pi.y / inertia.y;
        if w.signum() != previous.signum() {
            let t = world.time();
            flips.push(t - dt * w / (w - previous));
        }
        previous = w;
    }
    // Euler's equations in the principal frame.
    let deriv = |w: &Vector3<f64>| {
        Vector3::new(
            (inertia.y - inertia.z) * w.y * w.z / inertia.x,
            (inertia.z - inertia.x) * w.z * w.x / inertia.y,
            (inertia.x - inertia.y) * w.x * w.y / inertia.z,
        )
    };
    let h = dt / 100.0;
    let (mut w, mut t) = (omega, 0.0);
    let mut euler = Vec::new();
    while euler.len() < 2 && t < 100.0 {
        let k1 = deriv(&w);
        let k2 = deriv(&(w + k1 * (0.5 * h)));
        let k3 = deriv(&(w + k2 * (0.5 * h)));
        let k4 = deriv(&(w + k3 * h));
        let next = w + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
        t += h;
        if next.y.signum() != w.y.signum() {
            euler.push(t - h * next.y / (next.y - w.y));
        }
        w = next;
    }
    let pick = |v: &[f64]| {
        (
            v.first().copied().unwrap_or(f64::NAN),
            v.get(1).copied().unwrap_or(f64::NAN),
        )
    };
    Ok((pick(&flips), pick(&euler)))
}
