//! Does the order of the bodies in memory matter? The LAMMPS reference column (5,000
//! tetrahedral clumps) falls and packs for 4,000 steps; then two copies of that state are
//! stepped, one with the bodies in their lattice order (layer by layer, so neighbours sit
//! close in memory) and one in a random order (as a deposit's grains would be after much
//! mixing), alternately, 2,000 steps each, three rounds. Prints sphere-steps/s and the median
//! ratio. `RAYON_NUM_THREADS=1 cargo run --release --example body_order`.

use std::time::Instant;

use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use repose::bench::{BENCH_MATERIAL, lammps_column, tetrahedral_clump};
use repose::dem::{EngineError, World, WorldConfig};

/// A copy of `source`'s walls and bodies (state, not contact history), the bodies in `order`.
fn reordered(source: &World, order: &[usize]) -> Result<World, EngineError> {
    let clump = tetrahedral_clump()?;
    let pair = source.particle_pair();
    let mut world = World::new(
        BENCH_MATERIAL,
        pair.friction,
        pair.restitution,
        WorldConfig::default(),
    )?;
    for wall in source.walls() {
        world.add_wall(*wall)?;
    }
    let b = source.bodies();
    for &k in order {
        world.add_body(
            &clump,
            0,
            1.0,
            b.position[k],
            b.orientation[k],
            b.velocity[k],
            b.angular_velocity[k],
        );
    }
    world.set_time_step(source.time_step())?;
    Ok(world)
}

fn main() -> Result<(), EngineError> {
    let mut column = lammps_column()?;
    column.run(4000)?;
    let n = column.bodies().len();
    let lattice: Vec<usize> = (0..n).collect();
    let mut random = lattice.clone();
    random.shuffle(&mut ChaCha8Rng::seed_from_u64(1));
    let mut worlds = [reordered(&column, &lattice)?, reordered(&column, &random)?];
    let spheres = column.spheres().len() as f64;
    let mut ratios = Vec::new();
    for round in 1..=3 {
        let mut rate = [0.0; 2];
        for (i, world) in worlds.iter_mut().enumerate() {
            let start = Instant::now();
            world.run(2000)?;
            rate[i] = spheres * 2000.0 / start.elapsed().as_secs_f64();
        }
        let (s, w) = worlds[0].contact_count();
        println!(
            "round {round}: lattice order {:.3e}, random order {:.3e} sphere-steps/s ({} contacts)",
            rate[0],
            rate[1],
            s + w
        );
        ratios.push(rate[0] / rate[1]);
    }
    ratios.sort_by(f64::total_cmp);
    println!("median lattice / random: {:.2}", ratios[1]);
    Ok(())
}
