//! The time loop: one velocity-Verlet step is a drift (first half kick, drift, rotation,
//! sphere placement), a neighbour-list check, and the force passes with the second half kick:
//! three parallel regions, on one thread for a world below `parallel_min_spheres`.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use nalgebra::Vector3;

use super::World;
use crate::dem::drift::{DriftChunk, DriftInputs, drift};
use crate::dem::error::EngineError;
use crate::dem::forces::{self, BodyHot, ForceInputs, Kick, SphereHot};
use crate::dem::grid::{NeighborList, allowance};

impl World {
    /// A flag that, once set, makes the next step return [`EngineError::Cancelled`].
    pub fn set_cancel_flag(&mut self, flag: Arc<AtomicBool>) {
        self.cancel = Some(flag);
    }

    /// Advances `steps` steps. The loop runs on a worker of the current rayon pool, so the
    /// parallel loops inside each step do not each pay a cross-thread hand-off.
    pub fn run(&mut self, steps: u64) -> Result<(), EngineError> {
        let steps_all = |world: &mut Self| {
            rayon::scope(|_| {
                for _ in 0..steps {
                    world.step()?;
                }
                Ok(())
            })
        };
        if self.spheres.len() >= self.config.parallel_min_spheres
            || rayon::current_num_threads() == 1
        {
            return steps_all(self);
        }
        let pool = match &self.serial_pool {
            Some(pool) => Arc::clone(pool),
            None => {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(1)
                    .thread_name(|_| "repose-serial".to_string())
                    .build()
                    .map(Arc::new)
                    .map_err(|e| EngineError::InvalidInput(format!("thread pool: {e}")))?;
                self.serial_pool = Some(Arc::clone(&pool));
                pool
            }
        };
        pool.install(|| steps_all(self))
    }

    /// Advances one velocity-Verlet step (NO_SQUISH for rotations).
    pub fn step(&mut self) -> Result<(), EngineError> {
        if self.dt <= 0.0 {
            return Err(EngineError::InvalidInput(
                "time step: not set (call set_time_step or auto_time_step)".to_string(),
            ));
        }
        if let Some(flag) = &self.cancel
            && flag.load(Ordering::Relaxed)
        {
            return Err(EngineError::Cancelled { step: self.step });
        }
        if !self.forces_ready {
            // A drift over no time places the spheres and packs the kernels' records (of every
            // body: the scene changed, so sleeping bodies' records are stale too).
            self.kick_and_drift(0.0, false)?;
            let r_max = self.spheres.radius.iter().copied().fold(0.0, f64::max);
            let skin = self.config.skin_fraction * r_max;
            // A larger skin than needed stays correct, so only growth forces a new list.
            if skin > self.neighbors.skin {
                self.neighbors = NeighborList::new(skin);
            }
            self.refresh_neighbors();
            // At the positions of the last step: over no time.
            self.compute_forces(0.0, false)?;
            self.forces_ready = true;
        }
        if self.energy_reference.is_none() {
            self.energy_reference = Some(self.mechanical_energy());
            self.wall_work = 0.0;
            self.energy_scale_peak = 0.0;
        }

        let t0 = Instant::now();
        self.kick_and_drift(self.dt, true)?;
        for wall in &mut self.walls {
            wall.advance(self.dt);
        }
        self.time += self.dt;
        self.step += 1;
        let t1 = Instant::now();
        self.times.integration += t1 - t0;

        self.refresh_neighbors();
        self.compute_forces(self.dt, true)?;

        let t2 = Instant::now();
        self.update_sleep();
        self.times.integration += t2.elapsed();

        let interval = self.config.energy_check_interval;
        if interval > 0 && self.step.is_multiple_of(interval) {
            self.check_energy()?;
        }
        Ok(())
    }

    fn refresh_neighbors(&mut self) {
        let t = Instant::now();
        if self
            .neighbors
            .needs_rebuild(self.max_used2, self.spheres.len(), &self.walls)
        {
            let (skin, dt) = (self.neighbors.skin, self.dt);
            let r_max = self.spheres.radius.iter().copied().fold(0.0, f64::max);
            let b = &self.bodies;
            let allowances: Vec<f64> = self
                .spheres
                .body
                .iter()
                .map(|&body| {
                    let body = body as usize;
                    let speed =
                        b.velocity[body].norm() + b.angular_velocity[body].norm() * b.reach[body];
                    allowance(speed, dt, skin, r_max)
                })
                .collect();
            self.neighbors
                .rebuild(&self.spheres, &self.walls, self.bodies.len(), &allowances);
            self.max_used2 = 0.0;
            self.asleep_used2 = 0.0;
            self.outputs_reusable = false;
        }
        self.times.broad_phase += t.elapsed();
    }

    /// First half kick, drift and rotation of every body (of every awake body with
    /// `skip_asleep`), then placement of its spheres.
    fn kick_and_drift(&mut self, dt: f64, skip_asleep: bool) -> Result<(), EngineError> {
        let b = &mut self.bodies;
        self.body_hot.resize(b.len(), BodyHot::default());
        self.sphere_hot
            .resize(self.spheres.len(), SphereHot::default());
        let inputs = DriftInputs {
            dt,
            mass: &b.mass,
            inv_mass: &b.inv_mass,
            inv_inertia: &b.inv_inertia,
            force: &b.force,
            torque: &b.torque,
            first_sphere: &b.first_sphere,
            sphere_count: &b.sphere_count,
            local: &self.spheres.local,
            radius: &self.spheres.radius,
            reference: self.neighbors.reference(),
            inverse_allowance2: self.neighbors.inverse_allowance2(),
            asleep: (skip_asleep && self.config.sleep.is_some()).then_some(b.asleep.as_slice()),
        };
        let chunk = DriftChunk {
            first_body: 0,
            position: &mut b.position,
            velocity: &mut b.velocity,
            orientation: &mut b.orientation,
            rotation: &mut b.rotation,
            angular_momentum: &mut b.angular_momentum,
            angular_velocity: &mut b.angular_velocity,
            body_hot: &mut self.body_hot,
            first_sphere: 0,
            sphere_position: &mut self.spheres.position,
            sphere_hot: &mut self.sphere_hot,
        };
        let report = drift(&inputs, chunk);
        if let Some(bad) = report.not_finite {
            return Err(self.unstable(bad, "position or velocity is not finite".to_string()));
        }
        if let Some((bad, moved, radius)) = report.too_fast {
            return Err(self.unstable(
                bad,
                format!(
                    "a sphere of radius {radius:.3e} m moved {moved:.3e} m in one step, more \
                     than its radius: it could pass through others unseen; the time step is \
                     too large for its speed"
                ),
            ));
        }
        self.max_used2 = report.max_used2.max(self.asleep_used2);
        Ok(())
    }

    pub(super) fn unstable(&self, body: usize, cause: String) -> EngineError {
        EngineError::Unstable {
            step: self.step,
            time_s: self.time,
            body,
            cause,
        }
    }

    /// Gravity and all contact forces and torques of the current configuration, the contacts'
    /// histories advanced over `dt` \[s\] (0: a re-evaluation at the positions of the last one);
    /// with `kick`, each body's second half kick as soon as its force is complete.
    fn compute_forces(&mut self, dt: f64, kick: bool) -> Result<(), EngineError> {
        let t0 = Instant::now();
        let b = &mut self.bodies;
        let inputs = ForceInputs {
            spheres: &self.sphere_hot,
            sphere_body: &self.spheres.body,
            bodies: &self.body_hot,
            particle_pair: &self.particle_pair,
            walls: &self.walls,
            wall_pairs: &self.wall_pairs,
            gravity: self.config.gravity,
            tethers: &self.tethers,
            dt,
            overlap_limit: self.config.max_overlap_fraction,
            asleep: (self.config.sleep.is_some() && self.outputs_reusable)
                .then_some(b.asleep.as_slice()),
        };
        let report = forces::first_pass(
            &inputs,
            &mut self.neighbors,
            &mut self.buffers,
            &mut b.force,
            &mut b.torque,
        );
        let kick = kick.then(|| Kick {
            half: 0.5 * self.dt,
            inv_mass: &b.inv_mass,
            inv_inertia: &b.inv_inertia,
            rotation: &b.rotation,
            sphere_count: &b.sphere_count,
            asleep: &b.asleep,
            velocity: &mut b.velocity,
            angular_momentum: &mut b.angular_momentum,
            angular_velocity: &mut b.angular_velocity,
        });
        forces::second_pass(
            &inputs,
            &self.neighbors,
            &self.buffers,
            &mut b.force,
            &mut b.torque,
            kick,
        );
        let t2 = Instant::now();

        for f in &mut self.wall_force {
            *f = Vector3::zeros();
        }
        let mut wall_power = 0.0;
        for ((p, out), &touching) in self
            .neighbors
            .wall_pairs
            .iter()
            .zip(&self.buffers.wall_out)
            .zip(&self.neighbors.wall_touching)
        {
            if touching {
                let w = p.wall as usize;
                self.wall_force[w] -= out.force;
                wall_power += out.force.dot(&self.walls[w].velocity);
            }
        }
        self.wall_work += wall_power * dt;
        self.touching = (report.touching_pairs, report.touching_wall_pairs);
        let t3 = Instant::now();
        self.times.contacts += t2 - t0;
        self.times.walls += t3 - t2;

        self.outputs_reusable = true;
        if report.too_deep {
            return Err(self.deepest_overlap_error());
        }
        Ok(())
    }
}
