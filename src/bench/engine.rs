//! Engine speed: sphere-steps and contacts per second on a dense pile of spheres and a pile of
//! 10-sphere clumps, on 1 and 2 threads, with a per-phase breakdown.

use std::time::Instant;

use nalgebra::{UnitQuaternion, Vector3};
use serde::Serialize;

use crate::dem::{ClumpTemplate, EngineError, Material, Sphere, World, WorldConfig, open_box};

/// Timing of one scene on one thread count.
#[derive(Debug, Clone, Serialize)]
pub struct EngineTiming {
    /// The scene's name.
    pub scene: String,
    /// Threads of the rayon pool it ran on.
    pub threads: usize,
    /// Clumps in the scene.
    pub bodies: usize,
    /// Spheres in the scene.
    pub spheres: usize,
    /// Steps timed (after the warm-up).
    pub steps: u64,
    /// Wall time of those steps \[s\].
    pub wall_s: f64,
    /// Spheres times steps per second of wall time.
    pub sphere_steps_per_s: f64,
    /// Touching contacts (sphere-sphere plus sphere-wall) evaluated per second.
    pub contacts_per_s: f64,
    /// Mean touching contacts per step.
    pub mean_contacts: f64,
    /// Neighbour-list rebuilds during the timed steps.
    pub neighbor_builds: u64,
    /// Shares of the wall time [-]: broad phase, sphere contacts, wall contacts, integration.
    pub share_broad_phase: f64,
    /// Share spent on sphere-sphere contacts [-].
    pub share_contacts: f64,
    /// Share spent on sphere-wall contacts [-].
    pub share_walls: f64,
    /// Share spent on integration [-].
    pub share_integration: f64,
}

/// The material of the benchmark scenes (softened gravel, as in a calibration run).
pub const BENCH_MATERIAL: Material = Material {
    density: 2650.0,
    youngs_pa: 1e7,
    poisson: 0.25,
};

/// A box of `nx * ny * layers` copies of `template` (scaled by 1) on a jittered lattice of
/// pitch `pitch` \[m\], with floor and four side walls, time step 0.2 of the critical one.
pub fn lattice_pile(
    template: &ClumpTemplate,
    nx: usize,
    ny: usize,
    layers: usize,
    pitch: f64,
) -> Result<World, EngineError> {
    let mut world = World::new(BENCH_MATERIAL, 0.5, 0.9, WorldConfig::default())?;
    let (hx, hy) = (0.5 * nx as f64 * pitch, 0.5 * ny as f64 * pitch);
    for wall in open_box((-hx, hx), (-hy, hy), BENCH_MATERIAL, 0.5, 0.5) {
        world.add_wall(wall)?;
    }
    for k in 0..nx * ny * layers {
        let (i, j, l) = (k % nx, (k / nx) % ny, k / (nx * ny));
        let jitter = 0.05 * pitch * ((k as f64 * 0.618_033_988_749_895).fract() - 0.5);
        let position = Vector3::new(
            -hx + pitch * (i as f64 + 0.5) + jitter,
            -hy + pitch * (j as f64 + 0.5) - jitter,
            pitch * (l as f64 + 0.5),
        );
        let q = UnitQuaternion::from_euler_angles(k as f64, 0.7 * k as f64, 1.3 * k as f64);
        world.add_body(
            template,
            0,
            1.0,
            position,
            q,
            Vector3::zeros(),
            Vector3::zeros(),
        );
    }
    world.auto_time_step(1.0, 0.2)?;
    Ok(world)
}

/// A 10-sphere clump: a bent chain of overlapping spheres of 2 mm radius.
pub fn ten_sphere_clump() -> Result<ClumpTemplate, EngineError> {
    let r = 0.002;
    let spheres: Vec<Sphere> = (0..10)
        .map(|k| {
            let t = k as f64;
            Sphere {
                centre: Vector3::new(0.8 * r * t, 0.6 * r * (0.5 * t).sin(), 0.4 * r * (t % 3.0)),
                radius: r * (1.0 - 0.03 * t),
            }
        })
        .collect();
    ClumpTemplate::new(&spheres)
}

fn time_scene(
    name: &str,
    world: &mut World,
    threads: usize,
    warmup: u64,
    steps: u64,
) -> Result<EngineTiming, EngineError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| EngineError::InvalidInput(format!("thread pool: {e}")))?;
    pool.install(|| {
        world.run(warmup)?;
        let before = world.phase_times();
        let builds = world.neighbor_builds();
        let mut contacts = 0usize;
        let start = Instant::now();
        for _ in 0..steps {
            world.step()?;
            let (s, w) = world.contact_count();
            contacts += s + w;
        }
        let wall_s = start.elapsed().as_secs_f64();
        let after = world.phase_times();
        let share = |a: std::time::Duration, b: std::time::Duration| (a - b).as_secs_f64() / wall_s;
        let spheres = world.spheres().len();
        Ok(EngineTiming {
            scene: name.to_string(),
            threads,
            bodies: world.bodies().len(),
            spheres,
            steps,
            wall_s,
            sphere_steps_per_s: spheres as f64 * steps as f64 / wall_s,
            contacts_per_s: contacts as f64 / wall_s,
            mean_contacts: contacts as f64 / steps as f64,
            neighbor_builds: world.neighbor_builds() - builds,
            share_broad_phase: share(after.broad_phase, before.broad_phase),
            share_contacts: share(after.contacts, before.contacts),
            share_walls: share(after.walls, before.walls),
            share_integration: share(after.integration, before.integration),
        })
    })
}

/// The tetrahedral 4-sphere clump of the LAMMPS reference deck: radius 2 mm, centres at
/// (+-s, +-s, +-s) with an even number of minus signs, s = 0.002 / (2 sqrt 2) m.
pub fn tetrahedral_clump() -> Result<ClumpTemplate, EngineError> {
    let s = 0.002 / (2.0 * 2f64.sqrt());
    let corners = [
        (1.0, 1.0, 1.0),
        (1.0, -1.0, -1.0),
        (-1.0, 1.0, -1.0),
        (-1.0, -1.0, 1.0),
    ];
    let spheres: Vec<Sphere> = corners
        .iter()
        .map(|&(x, y, z)| Sphere {
            centre: Vector3::new(x, y, z) * s,
            radius: 0.002,
        })
        .collect();
    ClumpTemplate::new(&spheres)
}

/// The scene of the LAMMPS reference (`benches/lammps/settle_clumps.in`): 25 x 20 x 10
/// tetrahedral clumps on a 7 mm lattice in a box with floor and side walls, E = 1e7 Pa,
/// nu = 0.25, e = 0.9, mu = 0.5, dt = 0.2 Rayleigh times, settling under gravity.
pub fn lammps_column() -> Result<World, EngineError> {
    let clump = tetrahedral_clump()?;
    let mut world = World::new(BENCH_MATERIAL, 0.5, 0.9, WorldConfig::default())?;
    let a = 0.007;
    for wall in open_box((0.0, 25.0 * a), (0.0, 20.0 * a), BENCH_MATERIAL, 0.5, 0.5) {
        world.add_wall(wall)?;
    }
    for k in 0..5000 {
        let (i, j, l) = (k % 25, (k / 25) % 20, k / 500);
        let position = Vector3::new(
            a * (i as f64 + 0.5),
            a * (j as f64 + 0.5),
            a * (l as f64 + 0.5),
        );
        let q = UnitQuaternion::from_euler_angles(k as f64, 0.7 * k as f64, 1.3 * k as f64);
        world.add_body(
            &clump,
            0,
            1.0,
            position,
            q,
            Vector3::zeros(),
            Vector3::zeros(),
        );
    }
    let estimate = world.auto_time_step(1.0, 0.2)?;
    world.set_time_step(0.2 * estimate.rayleigh_s)?;
    Ok(world)
}

/// The benchmark scenes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum BenchScene {
    /// The LAMMPS reference column: 5,000 tetrahedral 4-sphere clumps.
    Lammps,
    /// A pile of 20,000 spheres (50 x 50 x 8 lattice, dense once settled).
    Spheres,
    /// 2,000 clumps of 10 spheres (20 x 20 x 5 lattice, a loose layer once settled).
    Clumps,
}

impl BenchScene {
    fn name(self) -> &'static str {
        match self {
            Self::Lammps => "LAMMPS column, 5,000 x 4-sphere clumps",
            Self::Spheres => "20,000 spheres",
            Self::Clumps => "2,000 clumps x 10 spheres",
        }
    }

    fn build(self) -> Result<World, EngineError> {
        match self {
            Self::Lammps => lammps_column(),
            Self::Spheres => lattice_pile(&ClumpTemplate::sphere(0.002)?, 50, 50, 8, 0.0042),
            Self::Clumps => {
                let clump = ten_sphere_clump()?;
                let pitch = 2.05 * clump.bounding_radius();
                lattice_pile(&clump, 20, 20, 5, pitch)
            }
        }
    }
}

/// Times each of `scenes` on each of `threads` thread counts: `warmup` untimed steps from the
/// initial lattice (the piles fall and settle), then `steps` timed ones.
pub fn engine(
    scenes: &[BenchScene],
    threads: &[usize],
    warmup: u64,
    steps: u64,
) -> Result<Vec<EngineTiming>, EngineError> {
    let mut out = Vec::new();
    for &scene in scenes {
        for &t in threads {
            let mut world = scene.build()?;
            out.push(time_scene(scene.name(), &mut world, t, warmup, steps)?);
        }
    }
    Ok(out)
}

/// The timings as a Markdown table.
pub fn engine_markdown(timings: &[EngineTiming]) -> String {
    let mut s = String::from(
        "| scene | threads | spheres | steps | sphere-steps/s | contacts/s | contacts/step | rebuilds | broad | contacts | walls | integration |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for t in timings {
        s += &format!(
            "| {} | {} | {} | {} | {:.3e} | {:.3e} | {:.0} | {} | {:.0}% | {:.0}% | {:.0}% | {:.0}% |\n",
            t.scene,
            t.threads,
            t.spheres,
            t.steps,
            t.sphere_steps_per_s,
            t.contacts_per_s,
            t.mean_contacts,
            t.neighbor_builds,
            100.0 * t.share_broad_phase,
            100.0 * t.share_contacts,
            100.0 * t.share_walls,
            100.0 * t.share_integration
        );
    }
    s
}
