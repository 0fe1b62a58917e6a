//! A box of spheres settling under gravity: it must come to rest with no overlap deeper than
//! its static loads explain, and the floor must carry the weight (static equilibrium).

use nalgebra::{UnitQuaternion, Vector3};
use serde::Serialize;

use super::Check;
use crate::dem::{ClumpTemplate, EngineError, Material, World, WorldConfig, open_box};

/// The pile is at rest when its kinetic energy is below this fraction of its peak. It does not
/// decay to zero: Hertz-Mindlin has no rolling or twisting resistance, so a few caged spheres
/// of the bottom layer ("rattlers") keep rolling and spinning about the floor normal (measured:
/// the plateau is 1.3e-5 of the peak from 0.7 s to 3 s, carried by two spheres spinning at
/// 30 rad/s about the vertical).
pub const REST_KINETIC_RATIO: f64 = 1e-4;

/// Contact forces in a static packing have an exponential tail, P(f > x <f>) ~ exp(-1.5 x)
/// (Radjai et al. 1996; Mueth, Jaeger & Nagel 1998): among a few thousand contacts none is
/// expected above this many times the mean floor contact force (the largest mean of any
/// layer: the floor carries the whole weight) [-].
pub const FORCE_CHAIN_FACTOR: f64 = 10.0;

/// What the settling run measured.
#[derive(Debug, Clone, Serialize)]
pub struct SettleReport {
    /// Spheres settled.
    pub spheres: usize,
    /// Engine steps run.
    pub steps: u64,
    /// Largest sphere-sphere or sphere-wall overlap at rest / radius [-].
    pub max_overlap_fraction: f64,
    /// The Hertz overlap of two of the smallest spheres under `FORCE_CHAIN_FACTOR` times the
    /// mean floor contact force (weight / floor contacts), over their radius [-]: the deepest
    /// overlap static loads explain.
    pub overlap_bound_fraction: f64,
    /// Kinetic energy at the end / kinetic energy at its peak [-].
    pub final_to_peak_kinetic: f64,
    /// Vertical force on the floor / total weight [-].
    pub floor_force_to_weight: f64,
}

impl SettleReport {
    /// Overlap under the static bound, kinetic energy decayed by [`REST_KINETIC_RATIO`], floor
    /// force within 0.5%.
    pub fn checks(&self) -> Vec<Check> {
        let name = "box of spheres settling";
        let n = self.spheres;
        vec![
            Check::new(
                name,
                format!(
                    "max overlap / radius at rest ({n} spheres; bound: Hertz under {FORCE_CHAIN_FACTOR}x the mean floor force)"
                ),
                self.max_overlap_fraction,
                0.0,
                self.overlap_bound_fraction,
            ),
            Check::new(
                name,
                "final / peak kinetic energy",
                self.final_to_peak_kinetic,
                0.0,
                REST_KINETIC_RATIO,
            ),
            Check::new(
                name,
                "floor force / weight",
                self.floor_force_to_weight,
                1.0,
                0.005,
            ),
        ]
    }
}

/// Settles `n` spheres (radii 4-6 mm, deterministic) dropped from a loose lattice (11 x 11
/// per layer) into a square box until the kinetic energy has decayed (see
/// [`REST_KINETIC_RATIO`]). The side walls
/// are frictionless so that the floor carries the whole weight (with friction they would carry
/// part of it, the Janssen effect).
pub fn settle_box(n: usize) -> Result<SettleReport, EngineError> {
    let material = Material {
        density: 2650.0,
        youngs_pa: 1e8,
        poisson: 0.25,
    };
    let mut world = World::new(material, 0.3, 0.2, WorldConfig::default())?;
    let pitch = 0.0124;
    let per_side = 11;
    let half = 0.5 * pitch * per_side as f64;
    for wall in open_box((-half, half), (-half, half), material, 0.3, 0.0) {
        world.add_wall(wall)?;
    }
    let id = UnitQuaternion::identity();
    for k in 0..n {
        let (i, j, l) = (
            k % per_side,
            (k / per_side) % per_side,
            k / (per_side * per_side),
        );
        // A fixed low-discrepancy sequence of radii in [4, 6] mm and small jitters.
        let u = (k as f64 * 0.618_033_988_749_895).fract();
        let radius = 0.004 + 0.002 * u;
        let jitter = 0.0002 * ((k as f64 * 0.754_877_666).fract() - 0.5);
        let position = Vector3::new(
            -half + pitch * (i as f64 + 0.5) + jitter,
            -half + pitch * (j as f64 + 0.5) - jitter,
            pitch * (l as f64 + 0.5),
        );
        let template = ClumpTemplate::sphere(radius)?;
        world.add_body(
            &template,
            0,
            1.0,
            position,
            id,
            Vector3::zeros(),
            Vector3::zeros(),
        );
    }
    world.auto_time_step(1.0, 0.2)?;
    let dt = world.time_step();
    let mut peak = 0.0_f64;
    let mut kinetic = 0.0;
    let max_steps = (3.0 / dt) as u64;
    while world.steps() < max_steps {
        world.run(100)?;
        kinetic = world.kinetic_energy();
        peak = peak.max(kinetic);
        if world.time() > 0.3 && kinetic < REST_KINETIC_RATIO * peak {
            break;
        }
    }
    let weight: f64 = world.bodies().mass.iter().sum::<f64>() * 9.81;
    let spheres = world.spheres();
    let mut max_overlap = 0.0_f64;
    let mut floor_contacts = 0usize;
    for a in 0..spheres.len() {
        for (w, wall) in world.walls().iter().enumerate() {
            let d = spheres.radius[a] - wall.probe(&spheres.position[a]).distance;
            max_overlap = max_overlap.max(d / spheres.radius[a]);
            floor_contacts += usize::from(w == 0 && d > 0.0);
        }
        for b in a + 1..spheres.len() {
            let d = spheres.radius[a] + spheres.radius[b]
                - (spheres.position[a] - spheres.position[b]).norm();
            max_overlap = max_overlap.max(d / spheres.radius[a].min(spheres.radius[b]));
        }
    }
    let r_min = spheres.radius.iter().copied().fold(f64::INFINITY, f64::min);
    let chain_force = FORCE_CHAIN_FACTOR * weight / floor_contacts.max(1) as f64;
    let bound_overlap =
        (chain_force / world.particle_pair().hertz_factor(0.5 * r_min)).powf(2.0 / 3.0);
    Ok(SettleReport {
        spheres: n,
        steps: world.steps(),
        max_overlap_fraction: max_overlap,
        overlap_bound_fraction: bound_overlap / r_min,
        final_to_peak_kinetic: kinetic / peak,
        floor_force_to_weight: -world.wall_force(0).z / weight,
    })
}
