//! Freezing bodies at rest, and waking them.

use nalgebra::Vector3;
use rayon::prelude::*;

use super::World;

/// When bodies at rest are frozen, and when they thaw. A body whose every point moves slower
/// than `speed_m_s` while its net force and torque stay under half the wake threshold, for
/// `time_s`, falls asleep: its velocity is zeroed, it is not integrated, and its contacts with
/// other sleeping bodies (and with walls at rest) keep their last force instead of being
/// re-evaluated. It wakes when its net force exceeds `wake_force_fraction` of its weight (or
/// its net torque that fraction of its weight times its reach), as when a moving neighbour
/// pushes it or its support goes. This is an approximation (speeds under `speed_m_s` are
/// dropped); the fidelity report measures what it moves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SleepConfig {
    /// Speed of a body's fastest point below which it is calm [m/s].
    pub speed_m_s: f64,
    /// Calm time after which it falls asleep \[s\].
    pub time_s: f64,
    /// Net force, as a fraction of the body's weight, that wakes it [-].
    pub wake_force_fraction: f64,
}

impl World {
    /// Puts calm bodies to sleep and wakes sleeping ones whose forces no longer balance
    /// ([`SleepConfig`]).
    pub(super) fn update_sleep(&mut self) {
        let Some(sleep) = self.config.sleep else {
            return;
        };
        let g = self.config.gravity.norm();
        let dt = self.dt;
        let b = &mut self.bodies;
        let fell_asleep = b
            .asleep
            .par_iter_mut()
            .zip(b.calm_time.par_iter_mut())
            .zip(b.velocity.par_iter_mut())
            .zip(b.angular_momentum.par_iter_mut())
            .zip(b.angular_velocity.par_iter_mut())
            .zip(self.body_hot.par_iter_mut())
            .zip(
                b.force
                    .par_iter()
                    .zip(b.torque.par_iter())
                    .zip(b.mass.par_iter())
                    .zip(b.reach.par_iter()),
            )
            .with_min_len(512)
            .map(
                |((((((asleep, calm), v), l), w), hot), (((f, t), &m), &reach))| {
                    let wake_force = sleep.wake_force_fraction * m * g;
                    let (force, torque) = (f.norm(), t.norm());
                    if *asleep {
                        if force > wake_force || torque > wake_force * reach {
                            *asleep = false;
                            *calm = 0.0;
                        }
                        return false;
                    }
                    let calm_now = v.norm() + w.norm() * reach < sleep.speed_m_s
                        && force < 0.5 * wake_force
                        && torque < 0.5 * wake_force * reach;
                    *calm = if calm_now { *calm + dt } else { 0.0 };
                    if *calm >= sleep.time_s {
                        *asleep = true;
                        *v = Vector3::zeros();
                        *l = Vector3::zeros();
                        *w = Vector3::zeros();
                        // The kernels read the velocities of the packed records.
                        hot.velocity = Vector3::zeros();
                        hot.angular_velocity = Vector3::zeros();
                        return true;
                    }
                    false
                },
            )
            .reduce(|| false, |a, b| a || b);
        if fell_asleep {
            // Their spheres moved at most as far as any sphere this step.
            self.asleep_used2 = self.asleep_used2.max(self.max_used2);
        }
    }

    /// Switches freezing of bodies at rest on (or off, waking every body).
    pub fn set_sleep(&mut self, sleep: Option<SleepConfig>) {
        if sleep.is_none() {
            self.bodies.asleep.fill(false);
            self.bodies.calm_time.fill(0.0);
        }
        self.config.sleep = sleep;
    }

    /// Bodies asleep now.
    pub fn sleeping_count(&self) -> usize {
        self.bodies.asleep.iter().filter(|&&a| a).count()
    }
}
