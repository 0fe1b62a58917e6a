//! The phases of the cylinder-lift test: settling (the fill, and the rest after the lift), and
//! what each phase reports; grains that can no longer touch the plate are removed on the way.

use std::time::Instant;

use nalgebra::{UnitQuaternion, Vector3};
use serde::Serialize;

use super::scene::{Progress, ProgressUpdate};
use crate::dem::{EngineError, World};

/// The window over which a settling grain must move less than the rest speed times the
/// window (and stay below the sleep speed to freeze) \[s\].
pub const REST_DURATION_S: f64 = 0.05;

/// Simulated time between the checks of a settle phase (removal of spilled grains, the speed
/// cap, the rest windows' ends) \[s\].
pub const SETTLE_CHECK_S: f64 = 0.005;

/// Steps between the checks of the lift (removal of spilled grains, the rim against the
/// highest sphere).
pub const LIFT_CHECK_STEPS: u64 = 200;

/// Wall-clock and simulated time of one phase.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct PhaseTime {
    /// Wall-clock time of the phase \[s\].
    pub wall_s: f64,
    /// Time simulated in the phase \[s\].
    pub simulated_s: f64,
    /// Engine steps of the phase.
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
    /// Rebuilds per 1,000 steps.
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
    /// Simulated time after which the phase ends anyway \[s\].
    pub max_time: f64,
    /// Speed cap [m/s].
    pub speed_cap: Option<f64>,
}

/// Runs until every grain still over the plate (within its radius, above its level) has moved
/// less than the rest speed times `REST_DURATION_S` over the last window of that length: the
/// displacement of its centre and of the points where it touches others, from the window's
/// start to its end ([`fastest_contact_travel`]), so a grain rolling or sliding counts and one
/// vibrating in place, or turning about its contacts, does not. Ends anyway at the phase's maximum time. Grains that can no
/// longer touch the plate are removed every check (5 ms) and added to `spilled`; the speed cap,
/// if any, is applied at every check too.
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
    let check = ((SETTLE_CHECK_S / world.time_step()).ceil() as u64).max(1);
    let mut max_overlap: f64 = 0.0;
    let mut ended_by_limit = true;
    let mut window = (world.time(), poses(world));
    while world.time() - t0 < limits.max_time {
        world.run(check)?;
        max_overlap = max_overlap.max(world.max_overlap_fraction());
        let gone = spilled_grains(world, plate_r);
        if gone.iter().any(|&g| g) {
            *spilled += world.remove_bodies(|b, _| gone[b]);
            let mut g = gone.iter();
            window.1.retain(|_| !g.next().copied().unwrap_or(false));
        }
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
        // Rounding of the time: a window of 10 checks of 5 ms is one of 50 ms.
        if t - window.0 >= REST_DURATION_S - 0.5 * world.time_step() {
            let travel = fastest_contact_travel(world, &window.1, plate_r);
            if travel < limits.rest_speed * (t - window.0) {
                ended_by_limit = false;
                break;
            }
            window = (t, poses(world));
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

/// Every body's centre and orientation.
fn poses(world: &World) -> Vec<(Vector3<f64>, UnitQuaternion<f64>)> {
    let b = world.bodies();
    b.position
        .iter()
        .copied()
        .zip(b.orientation.iter().copied())
        .collect()
}

/// How far any grain over the plate (inside its radius, above its level) has moved since
/// `before` \[m\], counting only what can move another grain: its centre's displacement, and for
/// a grain touching another the travel of the material points at its contacts (with grains and
/// walls) now. A grain touching only the plate counts its centre alone: its turning in place (a
/// clump spinning or rolling round on one or two contacts, which the Hertz-Mindlin law, with no
/// rolling or twisting resistance, barely damps) moves no other grain. So does a grain caged in
/// the heap that rocks or spins about an axis through its contacts: on a full-size M2 fill one
/// grain inside the settled column turned by up to 0.6 rad per 50 ms window for 2 s simulated
/// with its centre in place (BENCHMARKS A.11), which the rotation times the reach of 8.5 took for
/// up to 3 mm of travel. Net over a window, not the speed at an instant: grains held in the heap
/// vibrate in place on their contacts (on a 15% M2 fill: a grain of the bottom layer whose centre
/// moved 2.5e-5 m and turned 5e-3 rad back and forth in every 5 ms for a second, its place
/// unchanged), which a criterion on the speed at an instant, or over 5 ms, took for motion until
/// the phase's time limit.
fn fastest_contact_travel(
    world: &World,
    before: &[(Vector3<f64>, UnitQuaternion<f64>)],
    plate_r: f64,
) -> f64 {
    let b = world.bodies();
    let over_plate: Vec<bool> = b
        .position
        .iter()
        .map(|p| p.z > 0.0 && p.x * p.x + p.y * p.y < plate_r * plate_r)
        .collect();
    let mut travel: Vec<f64> = (0..b.len())
        .map(|i| {
            if over_plate[i] {
                (b.position[i] - before[i].0).norm()
            } else {
                0.0
            }
        })
        .collect();
    let in_heap = world.in_contact_with_bodies();
    for (i, c) in world.contact_points() {
        if over_plate[i] && in_heap[i] {
            let (x0, q0) = before[i];
            let was = x0 + q0 * (b.orientation[i].inverse() * (c - b.position[i]));
            travel[i] = travel[i].max((c - was).norm());
        }
    }
    travel.into_iter().fold(0.0, f64::max)
}

/// The grains that can no longer touch the plate (a disc of radius `plate_r` \[m\] at z = 0):
/// wholly below it, or with their centre below its top face and farther from its axis than its
/// radius plus their reach (fallen past the rim).
fn spilled_grains(world: &World, plate_r: f64) -> Vec<bool> {
    let b = world.bodies();
    (0..b.len())
        .map(|i| {
            let (p, reach) = (b.position[i], b.reach[i]);
            p.z < -reach || (p.z < 0.0 && p.xy().norm() > plate_r + reach)
        })
        .collect()
}

/// Removes the grains that can no longer touch the plate ([`spilled_grains`]). Returns the mass
/// removed \[kg\].
pub(super) fn remove_spilled(world: &mut World, plate_r: f64) -> f64 {
    let gone = spilled_grains(world, plate_r);
    world.remove_bodies(|b, _| gone[b])
}

pub(super) fn top_of_material(world: &World) -> f64 {
    let s = world.spheres();
    s.position
        .iter()
        .zip(&s.radius)
        .map(|(p, r)| p.z + r)
        .fold(0.0, f64::max)
}
