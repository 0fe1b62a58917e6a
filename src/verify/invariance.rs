//! Bit-identity checks: the same scene must give bit-identical positions on 1 and 2 threads
//! (forces are summed in the fixed order of the sorted neighbour lists) and with any Verlet
//! skin (the skin only decides which far pairs are listed and when the lists are rebuilt; each
//! contact's state, tangential history and touching flag, is carried across rebuilds).

use nalgebra::{UnitQuaternion, Vector3};

use super::Check;
use crate::dem::{
    ClumpTemplate, EngineError, Material, Sphere, Wall, WallShape, World, WorldConfig,
};

/// A pile of 3-sphere clumps falling into a box for 2000 steps, on `threads` threads with a
/// Verlet skin of `skin_fraction` of the largest radius, stepped on one thread below
/// `parallel_min_spheres` (its 1,800 spheres are below the default, so the thread checks pass
/// 0 to make two threads split the steps); returns every sphere position.
pub fn falling_clumps(
    threads: usize,
    skin_fraction: f64,
    parallel_min_spheres: usize,
) -> Result<Vec<Vector3<f64>>, EngineError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| EngineError::InvalidInput(format!("thread pool: {e}")))?;
    pool.install(|| {
        let material = Material {
            density: 2650.0,
            youngs_pa: 1e7,
            poisson: 0.25,
        };
        let config = WorldConfig {
            skin_fraction,
            parallel_min_spheres,
            ..WorldConfig::default()
        };
        let mut world = World::new(material, 0.5, 0.5, config)?;
        world.add_wall(Wall::fixed(
            WallShape::Plane {
                point: Vector3::zeros(),
                normal: Vector3::z(),
            },
            material,
            0.4,
        ))?;
        world.add_wall(Wall::fixed(
            WallShape::CylinderShell {
                base: Vector3::zeros(),
                radius: 0.06,
                height: 0.3,
            },
            material,
            0.4,
        ))?;
        let r = 0.003;
        let template = ClumpTemplate::new(&[
            Sphere {
                centre: Vector3::zeros(),
                radius: r,
            },
            Sphere {
                centre: Vector3::new(r, 0.0, 0.0),
                radius: 0.8 * r,
            },
            Sphere {
                centre: Vector3::new(0.0, r, 0.3 * r),
                radius: 0.7 * r,
            },
        ])?;
        for k in 0..600 {
            let (i, j, l) = (k % 8, (k / 8) % 8, k / 64);
            let pos = Vector3::new(
                -0.035 + 0.01 * i as f64,
                -0.035 + 0.01 * j as f64,
                0.006 + 0.01 * l as f64,
            );
            let q = UnitQuaternion::from_euler_angles(k as f64, 2.0 * k as f64, 0.5 * k as f64);
            world.add_body(
                &template,
                0,
                1.0,
                pos,
                q,
                Vector3::zeros(),
                Vector3::zeros(),
            );
        }
        world.auto_time_step(1.0, 0.2)?;
        world.run(2000)?;
        Ok(world.spheres().position.clone())
    })
}

/// Sphere coordinates that differ in any bit between two runs.
fn differing_coordinates(a: &[Vector3<f64>], b: &[Vector3<f64>]) -> usize {
    a.iter()
        .zip(b)
        .map(|(p, q)| (0..3).filter(|&k| p[k].to_bits() != q[k].to_bits()).count())
        .sum()
}

/// 1 thread against 2: the number of sphere coordinates that differ in any bit (theory 0).
pub fn thread_independence() -> Result<Check, EngineError> {
    let default_skin = WorldConfig::default().skin_fraction;
    let one = falling_clumps(1, default_skin, 0)?;
    let two = falling_clumps(2, default_skin, 0)?;
    Ok(Check::new(
        "thread independence",
        "sphere coordinates differing between 1 and 2 threads",
        differing_coordinates(&one, &two) as f64,
        0.0,
        0.0,
    ))
}

/// A skin of 0.1 against 0.5 of the largest radius: the number of sphere coordinates that
/// differ in any bit (theory 0; contacts that end right after a rebuild would keep a stale
/// tangential history if the lists lost their touching flags).
pub fn skin_independence() -> Result<Check, EngineError> {
    let thin = falling_clumps(1, 0.1, 0)?;
    let thick = falling_clumps(1, 0.5, 0)?;
    Ok(Check::new(
        "skin independence",
        "sphere coordinates differing between skins of 0.1 and 0.5 r_max",
        differing_coordinates(&thin, &thick) as f64,
        0.0,
        0.0,
    ))
}
