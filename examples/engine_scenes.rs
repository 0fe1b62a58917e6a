//! Sphere-steps per second of the engine on the two lattice scenes of `repose bench engine`
//! and on a dense column of 5,000 tetrahedral 4-sphere clumps (the clumps of the LAMMPS
//! reference deck on `lattice_pile`'s jittered lattice), written only against the API the
//! engine has had since its first version, so that `benches/before_after.sh` can build it
//! against an old commit and this one and time both in one run. Usage: `engine_scenes
//! spheres|clumps|column WARMUP STEPS` (threads from RAYON_NUM_THREADS); prints one CSV line:
//! scene, threads, spheres, steps, wall [s], sphere-steps/s, mean touching contacts per step.

use std::time::Instant;

use nalgebra::Vector3;
use repose::bench::{lattice_pile, ten_sphere_clump};
use repose::dem::{ClumpTemplate, Sphere};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let usage = "usage: engine_scenes spheres|clumps|column WARMUP STEPS";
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
        "column" => {
            // The first engine has no `bench::tetrahedral_clump`: 2 mm spheres at alternate
            // corners of a cube of half-edge 0.002 / (2 sqrt 2) m.
            let s = 0.002 / (2.0 * 2f64.sqrt());
            let spheres: Vec<Sphere> = [(1.0, 1.0, 1.0), (1.0, -1.0, -1.0), (-1.0, 1.0, -1.0)]
                .into_iter()
                .chain([(-1.0, -1.0, 1.0)])
                .map(|(x, y, z)| Sphere {
                    centre: Vector3::new(x, y, z) * s,
                    radius: 0.002,
                })
                .collect();
            lattice_pile(&ClumpTemplate::new(&spheres)?, 25, 20, 10, 0.007)?
        }
        _ => return Err(usage.into()),
    };
    // The same timing loop as `bench::engine`'s, whose timing helper the first engine keeps
    // private.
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
