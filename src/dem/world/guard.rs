//! The stability guards' measures: overlaps beyond the limit, and the energy balance.

use super::World;
use crate::dem::contact::stored_energy;
use crate::dem::error::EngineError;

impl World {
    /// Moves the energy guard's reference by `change` \[J\], energy taken out of (or put into) the
    /// scene by a caller rather than by the dynamics, so that the guard goes on watching.
    pub(super) fn shift_energy_reference(&mut self, change: f64) {
        if let Some(reference) = &mut self.energy_reference {
            *reference += change;
        }
    }

    /// The deepest overlap of any listed contact, as a fraction of the smaller radius (of the
    /// sphere's radius for walls) [-]: how far softened contacts are from the small-strain
    /// regime Hertz assumes.
    pub fn max_overlap_fraction(&self) -> f64 {
        let s = &self.spheres;
        let spheres = self.neighbors.pairs.iter().map(|p| {
            let (a, b) = (p.a as usize, p.b as usize);
            let overlap = s.radius[a] + s.radius[b] - (s.position[b] - s.position[a]).norm();
            overlap / s.radius[a].min(s.radius[b])
        });
        let walls = self.neighbors.wall_pairs.iter().map(|p| {
            let sp = p.sphere as usize;
            let r = s.radius[sp];
            (r - self.walls[p.wall as usize].probe(&s.position[sp]).distance) / r
        });
        spheres.chain(walls).fold(0.0, f64::max)
    }

    /// The first (in list order) contact whose overlap exceeds the limit, as an error.
    pub(super) fn deepest_overlap_error(&self) -> EngineError {
        let limit = self.config.max_overlap_fraction;
        let s = &self.spheres;
        for p in &self.neighbors.pairs {
            let (a, b) = (p.a as usize, p.b as usize);
            let overlap = s.radius[a] + s.radius[b] - (s.position[b] - s.position[a]).norm();
            let r = s.radius[a].min(s.radius[b]);
            if overlap > limit * r {
                return self.unstable(
                    s.body[a] as usize,
                    format!(
                        "overlap {:.3e} m with body {} is {:.1}% of the radius (limit {:.1}%)",
                        overlap,
                        s.body[b],
                        100.0 * overlap / r,
                        100.0 * limit
                    ),
                );
            }
        }
        for p in &self.neighbors.wall_pairs {
            let sp = p.sphere as usize;
            let r = s.radius[sp];
            let overlap = r - self.walls[p.wall as usize].probe(&s.position[sp]).distance;
            if overlap > limit * r {
                return self.unstable(
                    s.body[sp] as usize,
                    format!(
                        "overlap {:.3e} m with wall {} is {:.1}% of the radius (limit {:.1}%)",
                        overlap,
                        p.wall,
                        100.0 * overlap / r,
                        100.0 * limit
                    ),
                );
            }
        }
        self.unstable(0, "overlap beyond the limit".to_string())
    }

    pub(super) fn check_energy(&mut self) -> Result<(), EngineError> {
        let Some(reference) = self.energy_reference else {
            return Ok(());
        };
        let kinetic = self.kinetic_energy();
        let g = self.config.gravity.norm();
        let r_max = self.spheres.radius.iter().copied().fold(0.0, f64::max);
        let total_mass: f64 = self.bodies.mass.iter().sum();
        self.energy_scale_peak = self
            .energy_scale_peak
            .max(kinetic + self.contact_energy() + total_mass * g * r_max);
        let excess = self.mechanical_energy() - reference - self.wall_work;
        if excess > self.config.energy_tolerance * self.energy_scale_peak {
            let fastest = (0..self.bodies.len())
                .max_by(|&a, &b| {
                    self.bodies
                        .kinetic_energy(a)
                        .total_cmp(&self.bodies.kinetic_energy(b))
                })
                .unwrap_or(0);
            return Err(self.unstable(
                fastest,
                format!(
                    "energy grew by {excess:.3e} J without work done (scale {:.3e} J); \
                     the time step is probably too large",
                    self.energy_scale_peak
                ),
            ));
        }
        Ok(())
    }

    /// Kinetic energy of all bodies \[J\].
    pub fn kinetic_energy(&self) -> f64 {
        (0..self.bodies.len())
            .map(|b| self.bodies.kinetic_energy(b))
            .sum()
    }

    /// Kinetic plus gravitational plus elastic contact and string energy \[J\] (gravity zero at
    /// the origin).
    pub fn mechanical_energy(&self) -> f64 {
        let g = self.config.gravity;
        let potential: f64 = (0..self.bodies.len())
            .map(|b| -self.bodies.mass[b] * g.dot(&self.bodies.position[b]))
            .sum();
        let strings: f64 = self
            .tethers
            .iter()
            .zip(&self.bodies.position)
            .filter_map(|(t, &x)| t.as_ref().map(|t| t.energy(x)))
            .sum();
        self.kinetic_energy() + potential + self.contact_energy() + strings
    }

    /// Elastic energy stored in all contacts \[J\].
    pub fn contact_energy(&self) -> f64 {
        let s = &self.spheres;
        let spheres: f64 = self
            .neighbors
            .pairs
            .iter()
            .zip(&self.neighbors.pair_history)
            .zip(&self.neighbors.pair_touching)
            .filter(|&(_, &t)| t)
            .map(|((p, xi), _)| {
                let (a, b) = (p.a as usize, p.b as usize);
                let reach = s.radius[a] + s.radius[b];
                let overlap = reach - (s.position[b] - s.position[a]).norm();
                let r_star = s.radius[a] * s.radius[b] / reach;
                stored_energy(&self.particle_pair, r_star, overlap.max(0.0), xi)
            })
            .sum();
        let walls: f64 = self
            .neighbors
            .wall_pairs
            .iter()
            .zip(&self.neighbors.wall_history)
            .zip(&self.neighbors.wall_touching)
            .filter(|&(_, &t)| t)
            .map(|((p, xi), _)| {
                let sp = p.sphere as usize;
                let w = p.wall as usize;
                let r = s.radius[sp];
                let overlap = r - self.walls[w].probe(&s.position[sp]).distance;
                stored_energy(&self.wall_pairs[w], r, overlap.max(0.0), xi)
            })
            .sum();
        spheres + walls
    }
}
