//! The phases of the cylinder-lift test: settling (the fill, and the rest after the lift), and
//! what each phase reports; grains that can no longer touch the plate are removed on the way.

use std::time::Instant;

use nalgebra::{UnitQuaternion, Vector3};
use serde::Serialize;

use super::scene::{Progress, ProgressUpdate};
use crate::dem::{EngineError, World};

/// How long grains must stay below the rest speed [s] (and below the sleep speed to freeze).
pub const REST_DURATION_S: f64 = 0.05;

/// Wall-clock and simulated time of one phase.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct PhaseTime {
    pub wall_s: f64,
    pub simulated_s: f64,
    pub steps: u64,
    /// Deepest overlap seen at the phase's checks, as a fraction of the smaller radius [-]
    /// (softened contacts must stay well inside Hertz's small-strain regime).
    pub max_overlap_fraction: f64,
    /// The phase stopped at its simulated-time limit, not at its criterion (rest reached, or
    /// the cylinder clear of the material): the state it leaves may still be moving.
    pub ended_by_limit: bool,
    /// Grains frozen at the phase's end (`fidelity.sleep_speed_m_s`).
    pub sleeping: usize,
    /// Neighbour-list rebuilds in the phase, and per 1,000 of its steps.
    pub rebuilds: u64,
    pub rebuilds_per_1000_steps: f64,
}

impl PhaseTime {
    /// The phase from `start` [s of wall time] and the world's time, steps and rebuilds at its
    /// start to now.
    pub(super) fn since(world: &World, start: Instant, t0: f64, s0: u64, b0: u64) -> Self {
        let steps = world.steps() - s0;
        let rebuilds = world.neighbor_builds() - b0;
        Self {
            wall_s: start.elapsed().as_secs_f64(),
            simulated_s: world.time() - t0,
            steps,
            rebuilds,
            rebuilds_per_1000_steps: if steps > 0 {
                1000.0 * rebuilds as f64 / steps as f64
            } else {
                0.0
            },
            sleeping: world.sleeping_count(),
            ..Self::default()
        }
    }
}

/// Grains of the fill fall no faster than this [m/s], as if poured gently: free-falling into
/// the loose column's voids (up to 1.3 m/s for M3), the angular grains' small tip spheres
/// overlapped beyond the guard at softened stiffness. The cap is applied every settle check
/// (5 ms), so speeds exceed it by at most g * 5 ms = 0.05 m/s; it acts only during the fill.
pub const FILL_SPEED_CAP_M_S: f64 = 0.25;

/// When a settle phase ends, and whether grains are slowed to a cap while it runs.
pub(super) struct Settle {
    /// Rest speed [m/s].
    pub rest_speed: f64,
    /// Simulated time after which the phase ends anyway [s].
    pub max_time: f64,
    /// Speed cap [m/s].
    pub speed_cap: Option<f64>,
}

/// Runs until every grain still over the plate (within its radius, above its level) is slower
/// than the rest speed for `REST_DURATION_S` (after at least that long), or the phase's
/// maximum time; a grain's speed is the mean speed of its fastest point over each check
/// ([`fastest_point_speed`]), so a grain spinning or rolling in place is not at rest. Grains
/// that can no longer touch the plate are removed on the way and added to `spilled`.
pub(super) fn settle(
    world: &mut World,
    limits: Settle,
    plate_r: f64,
    spilled: &mut f64,
    phase: &str,
    progress: Progress,
) -> Result<PhaseTime, EngineError> {
    let start = Instant::now();
    let (t0, s0, b0) = (world.time(), world.steps(), world.neighbor_builds());
    let check = ((0.005 / world.time_step()).ceil() as u64).max(1);
    let mut calm_since: Option<f64> = None;
    let mut max_overlap: f64 = 0.0;
    let mut ended_by_limit = true;
    while world.time() - t0 < limits.max_time {
        let before: Vec<(Vector3<f64>, UnitQuaternion<f64>)> = {
            let b = world.bodies();
            b.position
                .iter()
                .copied()
                .zip(b.orientation.iter().copied())
                .collect()
        };
        let interval = check as f64 * world.time_step();
        world.run(check)?;
        let fastest = fastest_point_speed(world, &before, interval, plate_r);
        max_overlap = max_overlap.max(world.max_overlap_fraction());
        *spilled += remove_spilled(world, plate_r);
        if let Some(cap) = limits.speed_cap {
            for b in 0..world.bodies().len() {
                let (v, w) = (
                    world.bodies().velocity[b],
                    world.bodies().angular_velocity[b],
                );
                if v.norm() > cap {
                    world.set_body_velocity(b, v * (cap / v.norm()), w);
                }
            }
        }
        let t = world.time();
        if fastest < limits.rest_speed {
            let since = *calm_since.get_or_insert(t);
            if t - since >= REST_DURATION_S && t - t0 >= REST_DURATION_S {
                ended_by_limit = false;
                break;
            }
        } else {
            calm_since = None;
        }
        let elapsed = t - t0;
        progress(&ProgressUpdate {
            phase,
            simulated_s: elapsed,
            eta_wall_s: None,
            eta_bound_wall_s: (elapsed > 0.0).then(|| {
                (limits.max_time - elapsed).max(0.0) * start.elapsed().as_secs_f64() / elapsed
            }),
        });
    }
    Ok(PhaseTime {
        max_overlap_fraction: max_overlap,
        ended_by_limit,
        ..PhaseTime::since(world, start, t0, s0, b0)
    })
}

/// The mean speed over the last `interval` [s] of the fastest point of any grain over the plate
/// (inside its radius, above its level) [m/s]: its centre's displacement plus its rotation
/// angle times its reach, from the bodies' centres and orientations `before` it. A mean over
/// the interval, not the speed at its end: grains held in the heap vibrate in place on their
/// contacts (on a 15% M2 fill at 0.01 m/s: a bottom grain at 0.003-0.005 m/s and 0.5 rad/s,
/// whose centre moved 1e-5 m in 75 ms), which an instantaneous criterion counting rotation
/// took for motion until the phase's time limit.
fn fastest_point_speed(
    world: &World,
    before: &[(Vector3<f64>, UnitQuaternion<f64>)],
    interval: f64,
    plate_r: f64,
) -> f64 {
    let b = world.bodies();
    (0..b.len())
        .filter(|&i| {
            let p = b.position[i];
            p.z > 0.0 && p.x * p.x + p.y * p.y < plate_r * plate_r
        })
        .map(|i| {
            let (x0, q0) = before[i];
            let turn = (b.orientation[i] * q0.inverse()).angle();
            ((b.position[i] - x0).norm() + turn * b.reach[i]) / interval
        })
        .fold(0.0, f64::max)
}

/// Removes the grains that can no longer touch the plate (a disc of radius `plate_r` [m] at
/// z = 0): wholly below it, or with their centre below its top face and farther from its axis
/// than its radius plus their reach (fallen past the rim). Returns the mass removed [kg].
pub(super) fn remove_spilled(world: &mut World, plate_r: f64) -> f64 {
    world.remove_bodies(|b, bodies| {
        let (p, reach) = (bodies.position[b], bodies.reach[b]);
        p.z < -reach || (p.z < 0.0 && p.xy().norm() > plate_r + reach)
    })
}

pub(super) fn top_of_material(world: &World) -> f64 {
    let s = world.spheres();
    s.position
        .iter()
        .zip(&s.radius)
        .map(|(p, r)| p.z + r)
        .fold(0.0, f64::max)
}
