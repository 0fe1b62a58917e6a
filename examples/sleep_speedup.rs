//! What freezing grains at rest saves: a pile of 5,400 spheres (30 x 30 x 6 lattice, the
//! engine benchmark's material) settles for 0.8 s with freezing, then 3,000 steps are timed
//! with freezing on (nearly every grain asleep) and off (every grain awake), alternately, three
//! rounds. Prints each round and the median ratio. Run on one thread for a stable ratio:
//! `RAYON_NUM_THREADS=1 cargo run --release --example sleep_speedup`.

use std::time::Instant;

use repose::bench::lattice_pile;
use repose::dem::{ClumpTemplate, SleepConfig};

const SLEEP: SleepConfig = SleepConfig {
    speed_m_s: 0.005,
    time_s: 0.02,
    wake_force_fraction: 0.1,
};

fn main() -> Result<(), repose::dem::EngineError> {
    let mut world = lattice_pile(&ClumpTemplate::sphere(0.002)?, 30, 30, 6, 0.0042)?;
    world.set_sleep(Some(SLEEP));
    let dt = world.time_step();
    world.run((0.8 / dt) as u64)?;
    println!(
        "{} spheres, {} asleep after 0.8 s",
        world.bodies().len(),
        world.sleeping_count()
    );
    let mut ratios = Vec::new();
    for round in 1..=3 {
        let mut wall = [0.0; 2];
        for (i, on) in [true, false].into_iter().enumerate() {
            world.set_sleep(on.then_some(SLEEP));
            // Untimed: long enough for calm grains to fall asleep again.
            world.run((0.03 / dt) as u64)?;
            let asleep = world.sleeping_count();
            let start = Instant::now();
            world.run(3000)?;
            wall[i] = start.elapsed().as_secs_f64();
            println!(
                "round {round}, freezing {on}: {asleep} asleep, {:.3} s for 3,000 steps",
                wall[i]
            );
        }
        ratios.push(wall[1] / wall[0]);
    }
    ratios.sort_by(f64::total_cmp);
    println!("median speed-up from freezing: {:.2}x", ratios[1]);
    Ok(())
}
