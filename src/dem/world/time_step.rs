//! Choosing the time step: the Rayleigh time of the smallest sphere and the Hertz contact
//! times of the scene's bodies.

use super::World;
use crate::dem::error::EngineError;
use crate::dem::material::rayleigh_time;

/// How the time step was chosen: dt = fraction * min(Rayleigh time, Hertz contact time).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct TimeStepEstimate {
    /// Rayleigh time of the smallest sphere \[s\].
    pub rayleigh_s: f64,
    /// Shortest undamped Hertz contact time at `impact_speed_m_s`, over sphere-sphere (with
    /// clump masses) and sphere-wall contacts \[s\].
    pub hertz_s: f64,
    /// Impact speed the Hertz time was computed for [m/s].
    pub impact_speed_m_s: f64,
    /// Safety fraction [-].
    pub fraction: f64,
    /// The time step \[s\].
    pub dt_s: f64,
}

impl World {
    /// Sets the time step \[s\].
    pub fn set_time_step(&mut self, dt: f64) -> Result<(), EngineError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(EngineError::InvalidInput(format!(
                "time step: must be a positive number of seconds, got {dt}"
            )));
        }
        self.dt = dt;
        Ok(())
    }

    /// Chooses and sets the time step: `fraction` times the smaller of the Rayleigh time of the
    /// smallest sphere and the shortest Hertz contact time at `impact_speed` [m/s] (identical
    /// bodies colliding, and bodies hitting each wall, with the bodies' clump masses).
    pub fn auto_time_step(
        &mut self,
        impact_speed: f64,
        fraction: f64,
    ) -> Result<TimeStepEstimate, EngineError> {
        if self.bodies.is_empty() {
            return Err(EngineError::InvalidInput(
                "time step: the world has no body yet".to_string(),
            ));
        }
        if !(impact_speed.is_finite() && impact_speed > 0.0) {
            return Err(EngineError::InvalidInput(format!(
                "impact speed: must be positive, got {impact_speed}"
            )));
        }
        if !(fraction.is_finite() && fraction > 0.0 && fraction <= 1.0) {
            return Err(EngineError::InvalidInput(format!(
                "time step fraction: must lie in (0, 1], got {fraction}"
            )));
        }
        let r_min = self
            .spheres
            .radius
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        let rayleigh = rayleigh_time(&self.material, r_min);
        let mut hertz = f64::INFINITY;
        for b in 0..self.bodies.len() {
            let first = self.bodies.first_sphere[b] as usize;
            let count = self.bodies.sphere_count[b] as usize;
            let r = self.spheres.radius[first..first + count]
                .iter()
                .copied()
                .fold(f64::INFINITY, f64::min);
            let m = self.bodies.mass[b];
            hertz = hertz.min(self.particle_pair.hertz_contact_time(
                r / 2.0,
                m / 2.0,
                impact_speed,
            ));
            for pair in &self.wall_pairs {
                hertz = hertz.min(pair.hertz_contact_time(r, m, impact_speed));
            }
        }
        let dt = fraction * rayleigh.min(hertz);
        self.set_time_step(dt)?;
        Ok(TimeStepEstimate {
            rayleigh_s: rayleigh,
            hertz_s: hertz,
            impact_speed_m_s: impact_speed,
            fraction,
            dt_s: dt,
        })
    }
}
