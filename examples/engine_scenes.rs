//! Sphere-steps per second of the engine on the two lattice scenes of `repose bench engine`,
//! written only against the API the engine has had since its first version, so that
//! `benches/before_after.sh` can build it against an old commit and this one and time both
//! in one run. Usage: `engine_scenes spheres|clumps WARMUP STEPS` (threads from
//! RAYON_NUM_THREADS); prints one CSV line: scene, threads, spheres, steps, wall [s],
//! sphere-steps/s, mean touching contacts per step.

use std::time::Instant;

use repose::bench::{lattice_pile, ten_sphere_clump};
use repose::dem::ClumpTemplate;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let usage = "usage: engine_scenes spheres|clumps WARMUP STEPS";
    let (scene, warmup, steps) = match args.as_slice() {
        [_, scene, warmup, steps] => (scene.as_str(), warmup.parse()?, steps.parse()?),
        _ => return Err(usage.into()),
    };
    let mut world = match scene {
        "spheres" => lattice_pile(&ClumpTemplate::sphere(0.002)?, 50, 50, 8, 0.0042)?,
        "clumps" => {
            let clump = ten_sphere_clump()?;
            let pitch = 2.05 * clump.bounding_radius();
            lattice_pile(&clump, 20, 20, 5, pitch)?
        }
        _ => return Err(usage.into()),
    };
    world.run(warmup)?;
    let mut contacts = 0usize;
    let start = Instant::now();
    for _ in 0..steps {
        world.step()?;
        let (s, w) = world.contact_count();
        contacts += s + w;
    }
    let wall = start.elapsed().as_secs_f64();
    let spheres = world.spheres().len();
    println!(
        "{scene},{},{spheres},{steps},{wall:.3},{:.4e},{:.0}",
        rayon::current_num_threads(),
        (spheres as u64 * steps) as f64 / wall,
        contacts as f64 / steps as f64
    );
    Ok(())
}
