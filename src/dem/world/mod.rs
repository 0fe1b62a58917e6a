//! The simulation: bodies, walls, neighbour lists, forces and the time loop.

use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

use nalgebra::{UnitQuaternion, Vector3};

use super::body::{Bodies, Spheres};
use super::clump::ClumpTemplate;
use super::error::EngineError;
use super::forces::{BodyHot, ContactBuffers, SphereHot};
use super::grid::NeighborList;
use super::material::{ContactPair, Material};
use super::tether::Tether;
use super::wall::Wall;

mod guard;
mod sleep;
mod step;
mod time_step;

pub use sleep::SleepConfig;
pub use time_step::TimeStepEstimate;

/// New indices of the kept entries (None for the removed ones), in order.
fn renumbering(keep: &[bool]) -> Vec<Option<u32>> {
    let mut next = 0u32;
    keep.iter()
        .map(|&k| {
            k.then(|| {
                next += 1;
                next - 1
            })
        })
        .collect()
}

/// Settings of a [`World`] that are not physical properties of the materials.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorldConfig {
    /// Gravitational acceleration [m/s^2].
    pub gravity: Vector3<f64>,
    /// Verlet skin as a fraction of the largest sphere radius [-].
    pub skin_fraction: f64,
    /// An overlap beyond this fraction of the smaller radius stops the run [-].
    pub max_overlap_fraction: f64,
    /// Steps between two checks of the energy balance (0: never).
    pub energy_check_interval: u64,
    /// The run stops when the mechanical energy exceeds its initial value plus the work of
    /// moving walls by more than this fraction of the energy scale (peak kinetic plus elastic
    /// energy plus m g r_max) [-].
    pub energy_tolerance: f64,
    /// Freezing of bodies at rest (None: every body is integrated every step).
    pub sleep: Option<SleepConfig>,
    /// A world with fewer spheres runs its steps on one thread, whatever the pool: its steps
    /// are too short for the parallel regions to repay waking another thread (BENCHMARKS 3.4).
    /// Results do not depend on it (they do not depend on the thread count).
    pub parallel_min_spheres: usize,
}

impl Default for WorldConfig {
    fn default() -> Self {
        Self {
            gravity: Vector3::new(0.0, 0.0, -9.81),
            skin_fraction: 0.25,
            max_overlap_fraction: 0.25,
            energy_check_interval: 500,
            energy_tolerance: 0.05,
            sleep: None,
            parallel_min_spheres: 2000,
        }
    }
}

/// Wall-clock time spent per phase of the step.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PhaseTimes {
    /// Neighbour-list checks and rebuilds.
    pub broad_phase: Duration,
    /// Sphere-sphere and sphere-wall contact forces, their accumulation and the second half
    /// kick (one pass over the bodies).
    pub contacts: Duration,
    /// The walls' total forces and work.
    pub walls: Duration,
    /// The first half kick, drift and sphere placement.
    pub integration: Duration,
}

/// A DEM world of rigid clumps of one particle material, and walls.
pub struct World {
    config: WorldConfig,
    material: Material,
    particle_pair: ContactPair,
    bodies: Bodies,
    spheres: Spheres,
    walls: Vec<Wall>,
    wall_pairs: Vec<ContactPair>,
    neighbors: NeighborList,
    dt: f64,
    time: f64,
    step: u64,
    buffers: ContactBuffers,
    sphere_hot: Vec<SphereHot>,
    body_hot: Vec<BodyHot>,
    wall_force: Vec<Vector3<f64>>,
    /// Each body's string ([`World::tether`]); empty until one is attached.
    tethers: Vec<Option<Tether>>,
    touching: (usize, usize),
    /// Largest (displacement since the last list build / allowance)^2 of any sphere [-].
    max_used2: f64,
    /// The same bound for the spheres of sleeping bodies (the drift does not visit them) [-].
    asleep_used2: f64,
    /// The contact outputs of the last step still belong to the current lists, so frozen
    /// contacts may reuse them.
    outputs_reusable: bool,
    wall_work: f64,
    energy_reference: Option<f64>,
    energy_scale_peak: f64,
    forces_ready: bool,
    times: PhaseTimes,
    cancel: Option<Arc<AtomicBool>>,
    /// The one-thread pool that runs a world below `parallel_min_spheres` (made on first use).
    serial_pool: Option<Arc<rayon::ThreadPool>>,
}

impl World {
    /// An empty world whose particles are of `material`, with particle-particle friction
    /// coefficient `friction` and restitution `restitution`.
    pub fn new(
        material: Material,
        friction: f64,
        restitution: f64,
        config: WorldConfig,
    ) -> Result<Self, EngineError> {
        material.validate("material")?;
        let particle_pair = ContactPair::new(&material, &material, friction, restitution)?;
        Ok(Self {
            config,
            material,
            particle_pair,
            bodies: Bodies::default(),
            spheres: Spheres::default(),
            walls: Vec::new(),
            wall_pairs: Vec::new(),
            neighbors: NeighborList::new(0.0),
            dt: 0.0,
            time: 0.0,
            step: 0,
            buffers: ContactBuffers::default(),
            sphere_hot: Vec::new(),
            body_hot: Vec::new(),
            tethers: Vec::new(),
            wall_force: Vec::new(),
            touching: (0, 0),
            max_used2: 0.0,
            asleep_used2: 0.0,
            outputs_reusable: false,
            wall_work: 0.0,
            energy_reference: None,
            energy_scale_peak: 0.0,
            forces_ready: false,
            times: PhaseTimes::default(),
            cancel: None,
            serial_pool: None,
        })
    }

    /// Adds a wall; particle-wall contacts use the wall's friction and the particles'
    /// restitution. Returns its index.
    pub fn add_wall(&mut self, wall: Wall) -> Result<usize, EngineError> {
        wall.material.validate("wall.material")?;
        let pair = ContactPair::new(
            &self.material,
            &wall.material,
            wall.friction,
            self.particle_pair.restitution,
        )?;
        self.walls.push(wall);
        self.wall_pairs.push(pair);
        self.wall_force.push(Vector3::zeros());
        self.scene_changed();
        Ok(self.walls.len() - 1)
    }

    /// Adds a rigid body made from `template` scaled by `scale`, with its centre of mass at
    /// `position` \[m\], orientation `orientation` (template principal frame to world), velocity
    /// [m/s] and angular velocity [rad/s]. `template_id` is kept for output. Returns its index.
    #[allow(clippy::too_many_arguments)]
    pub fn add_body(
        &mut self,
        template: &ClumpTemplate,
        template_id: u32,
        scale: f64,
        position: Vector3<f64>,
        orientation: UnitQuaternion<f64>,
        velocity: Vector3<f64>,
        angular_velocity: Vector3<f64>,
    ) -> usize {
        let density = self.material.density;
        let mass = density * template.mass.volume * scale.powi(3);
        let inertia = template.mass.principal_moments * density * scale.powi(5);
        let body_omega = orientation.inverse_transform_vector(&angular_velocity);
        let angular_momentum = orientation.transform_vector(&body_omega.component_mul(&inertia));
        let b = &mut self.bodies;
        let index = b.len();
        b.position.push(position);
        b.velocity.push(velocity);
        b.orientation.push(orientation);
        b.angular_momentum.push(angular_momentum);
        let inv_inertia = inertia.map(|i| 1.0 / i);
        let rotation = orientation.to_rotation_matrix().into_inner();
        b.angular_velocity.push(Bodies::omega_from(
            &rotation,
            &inv_inertia,
            &angular_momentum,
        ));
        b.rotation.push(rotation);
        b.mass.push(mass);
        b.inv_mass.push(1.0 / mass);
        b.inertia.push(inertia);
        b.inv_inertia.push(inv_inertia);
        b.force.push(Vector3::zeros());
        b.torque.push(Vector3::zeros());
        b.first_sphere.push(self.spheres.len() as u32);
        b.sphere_count.push(template.spheres.len() as u32);
        b.template.push(template_id);
        b.scale.push(scale);
        b.reach.push(template.bounding_radius() * scale);
        b.asleep.push(false);
        b.calm_time.push(0.0);
        for s in &template.spheres {
            let local = s.centre * scale;
            self.spheres.local.push(local);
            self.spheres.position.push(position + orientation * local);
            self.spheres.radius.push(s.radius * scale);
            self.spheres.body.push(index as u32);
        }
        self.scene_changed();
        index
    }

    /// Marks the forces and the energy reference stale after bodies or walls were added (the
    /// lists see the new size and are rebuilt).
    fn scene_changed(&mut self) {
        self.state_changed();
        self.energy_reference = None;
    }

    /// Marks the forces stale after velocities were set or bodies removed, with the positions
    /// unchanged: the next step re-evaluates them over no time (nothing is integrated, no
    /// contact history advances) before it moves anything.
    fn state_changed(&mut self) {
        self.forces_ready = false;
        self.outputs_reusable = false;
    }

    /// Removes the bodies for which `remove` is true (for example material that fell off the
    /// plate), keeping the contact history of the others. Returns the mass removed \[kg\].
    pub fn remove_bodies(&mut self, remove: impl Fn(usize, &Bodies) -> bool) -> f64 {
        let n = self.bodies.len();
        let keep: Vec<bool> = (0..n).map(|b| !remove(b, &self.bodies)).collect();
        if keep.iter().all(|&k| k) {
            return 0.0;
        }
        let removed_mass: f64 = (0..n)
            .filter(|&b| !keep[b])
            .map(|b| self.bodies.mass[b])
            .sum();
        let body_map = renumbering(&keep);
        let sphere_keep: Vec<bool> = self
            .spheres
            .body
            .iter()
            .map(|&b| keep[b as usize])
            .collect();
        let sphere_map = renumbering(&sphere_keep);
        let before = self.energy_reference.map(|_| self.mechanical_energy());
        self.bodies.retain(&keep);
        let mut kept = keep.iter();
        self.tethers
            .retain(|_| kept.next().copied().unwrap_or(true));
        self.spheres.retain(&sphere_keep, &body_map);
        self.neighbors.remap(
            &sphere_map,
            &body_map,
            &self.spheres.body,
            self.bodies.len(),
        );
        if let Some(before) = before {
            self.shift_energy_reference(self.mechanical_energy() - before);
        }
        self.state_changed();
        removed_mass
    }

    /// Hangs body `body` on `tether` (replacing any string it had).
    pub fn tether(&mut self, body: usize, tether: Tether) -> Result<(), EngineError> {
        if body >= self.bodies.len() {
            return Err(EngineError::InvalidInput(format!(
                "tether: no body {body} (there are {})",
                self.bodies.len()
            )));
        }
        self.tethers.resize(self.bodies.len(), None);
        self.tethers[body] = Some(tether);
        self.state_changed();
        Ok(())
    }

    /// Each body's string, if any (shorter than the bodies when the last have none).
    pub fn tethers(&self) -> &[Option<Tether>] {
        &self.tethers
    }

    /// Bodies (read-only).
    pub fn bodies(&self) -> &Bodies {
        &self.bodies
    }

    /// Spheres (read-only).
    pub fn spheres(&self) -> &Spheres {
        &self.spheres
    }

    /// Walls (read-only).
    pub fn walls(&self) -> &[Wall] {
        &self.walls
    }

    /// Sets the prescribed velocity of wall `w` [m/s].
    pub fn set_wall_velocity(&mut self, w: usize, velocity: Vector3<f64>) {
        self.walls[w].velocity = velocity;
    }

    /// Force exerted by the particles on wall `w` in the last step \[N\].
    pub fn wall_force(&self, w: usize) -> Vector3<f64> {
        self.wall_force[w]
    }

    /// Contact pair properties of particle-particle contacts.
    pub fn particle_pair(&self) -> &ContactPair {
        &self.particle_pair
    }

    /// Contact pair properties of contacts with wall `w`.
    pub fn wall_pair(&self, w: usize) -> &ContactPair {
        &self.wall_pairs[w]
    }

    /// Number of touching sphere-sphere and sphere-wall contacts in the last step.
    pub fn contact_count(&self) -> (usize, usize) {
        self.touching
    }

    /// For each body, whether one of its spheres touched a sphere of another body at the last
    /// force evaluation (walls aside).
    pub fn in_contact_with_bodies(&self) -> Vec<bool> {
        let mut touching = vec![false; self.bodies.len()];
        let n = &self.neighbors;
        for (p, _) in n.pairs.iter().zip(&n.pair_touching).filter(|(_, t)| **t) {
            touching[p.body_a as usize] = true;
            touching[p.body_b as usize] = true;
        }
        touching
    }

    /// The contact points of the last force evaluation \[m\], each with the body it belongs to:
    /// for two touching spheres, the middle of their overlap on the line of centres (once for
    /// each of the two bodies); for a sphere touching a wall, the wall's closest point.
    pub fn contact_points(&self) -> Vec<(usize, Vector3<f64>)> {
        let (n, s) = (&self.neighbors, &self.spheres);
        let mut points = Vec::new();
        for (p, _) in n.pairs.iter().zip(&n.pair_touching).filter(|(_, t)| **t) {
            let (a, b) = (p.a as usize, p.b as usize);
            let d = s.position[b] - s.position[a];
            let gap = d.norm();
            let overlap = s.radius[a] + s.radius[b] - gap;
            let c = s.position[a] + d * ((s.radius[a] - 0.5 * overlap) / gap.max(1e-300));
            points.push((p.body_a as usize, c));
            points.push((p.body_b as usize, c));
        }
        for (p, _) in n
            .wall_pairs
            .iter()
            .zip(&n.wall_touching)
            .filter(|(_, t)| **t)
        {
            let sphere = p.sphere as usize;
            let c = self.walls[p.wall as usize].probe(&s.position[sphere]).point;
            points.push((s.body[sphere] as usize, c));
        }
        points
    }

    /// Simulated time \[s\].
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Steps done.
    pub fn steps(&self) -> u64 {
        self.step
    }

    /// Time step \[s\].
    pub fn time_step(&self) -> f64 {
        self.dt
    }

    /// Wall-clock time spent per phase so far.
    pub fn phase_times(&self) -> PhaseTimes {
        self.times
    }

    /// Entries of the sphere-sphere and sphere-wall neighbour lists.
    pub fn neighbor_list_len(&self) -> (usize, usize) {
        (self.neighbors.pairs.len(), self.neighbors.wall_pairs.len())
    }

    /// Neighbour-list rebuilds so far.
    pub fn neighbor_builds(&self) -> u64 {
        self.neighbors.builds
    }

    /// Sets the state of body `b`: velocity [m/s] and angular velocity [rad/s].
    pub fn set_body_velocity(
        &mut self,
        b: usize,
        velocity: Vector3<f64>,
        angular_velocity: Vector3<f64>,
    ) {
        let before = self.bodies.kinetic_energy(b);
        let bodies = &mut self.bodies;
        bodies.velocity[b] = velocity;
        let q = bodies.orientation[b];
        let body_omega = q.inverse_transform_vector(&angular_velocity);
        bodies.angular_momentum[b] =
            q.transform_vector(&body_omega.component_mul(&bodies.inertia[b]));
        bodies.angular_velocity[b] = angular_velocity;
        bodies.asleep[b] = false;
        bodies.calm_time[b] = 0.0;
        self.shift_energy_reference(self.bodies.kinetic_energy(b) - before);
        self.state_changed();
    }
}
