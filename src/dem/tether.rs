//! A string from a fixed pivot to a body's centre of mass: the pendulum's constraint
//! (Hlosta et al. 2018; paper section 3.2). It pulls the centre back onto the sphere of its
//! length about the pivot when stretched, and never pushes, so it goes slack when a contact
//! drives the grain towards the pivot. Acting at the centre of mass it exerts no torque: the
//! grain turns freely on it.

use super::error::EngineError;
use nalgebra::Vector3;

/// Steps per period of a tether's axial vibration with the body it holds, at least: its
/// stiffness is the largest the time step integrates well (velocity Verlet is stable to 2 /
/// omega; 40 steps a period keeps its stretch an accurate spring).
pub const TETHER_STEPS_PER_PERIOD: f64 = 40.0;

/// The axial damping of a tether as a fraction of critical [-]: enough to quiet the string's
/// own vibration within a few of its periods, little enough that a grain pushed against its
/// string by a contact bounces off it nearly elastically, as off a real fibre (a critically
/// damped string took 1.6% of an elastic impact's energy).
pub const TETHER_DAMPING_RATIO: f64 = 0.1;

/// An ideal string, as a stiff, lightly damped axial spring that only pulls.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tether {
    /// The fixed point the string hangs from \[m\].
    pub pivot: Vector3<f64>,
    /// Its length from the pivot to the body's centre of mass \[m\].
    pub length_m: f64,
    /// Axial stiffness [N/m] and damping [N s/m].
    pub stiffness_n_m: f64,
    /// Axial damping [N s/m].
    pub damping_n_s_m: f64,
}

impl Tether {
    /// The string of `length_m` from `pivot` to a body of `mass_kg` at time step `dt_s`: the
    /// stiffest whose axial period spans [`TETHER_STEPS_PER_PERIOD`] steps, damped at
    /// [`TETHER_DAMPING_RATIO`].
    /// A 2.3 g grain at 9 us steps gets 7.0e5 N/m and stretches 0.03 um under its weight.
    pub fn for_body(
        pivot: Vector3<f64>,
        length_m: f64,
        mass_kg: f64,
        dt_s: f64,
    ) -> Result<Self, EngineError> {
        if !(length_m.is_finite() && length_m > 0.0) {
            return Err(EngineError::InvalidInput(format!(
                "tether length {length_m} m: must be positive"
            )));
        }
        if !(mass_kg > 0.0 && dt_s > 0.0 && pivot.iter().all(|c| c.is_finite())) {
            return Err(EngineError::InvalidInput(
                "tether: the body's mass and the time step must be positive, the pivot finite"
                    .to_string(),
            ));
        }
        let omega = 2.0 * std::f64::consts::PI / (TETHER_STEPS_PER_PERIOD * dt_s);
        let stiffness = mass_kg * omega * omega;
        Ok(Self {
            pivot,
            length_m,
            stiffness_n_m: stiffness,
            damping_n_s_m: TETHER_DAMPING_RATIO * 2.0 * (stiffness * mass_kg).sqrt(),
        })
    }

    /// The string's pull on a centre of mass at `position` moving at `velocity` \[N\]: along the
    /// string towards the pivot when stretched, zero when slack; the damping never pushes.
    pub fn force(&self, position: Vector3<f64>, velocity: Vector3<f64>) -> Vector3<f64> {
        let arm = position - self.pivot;
        let distance = arm.norm();
        let stretch = distance - self.length_m;
        if stretch <= 0.0 || distance == 0.0 {
            return Vector3::zeros();
        }
        let outward = arm / distance;
        let pull = self.stiffness_n_m * stretch + self.damping_n_s_m * velocity.dot(&outward);
        -pull.max(0.0) * outward
    }

    /// Elastic energy of its stretch at `position` \[J\].
    pub fn energy(&self, position: Vector3<f64>) -> f64 {
        let stretch = ((position - self.pivot).norm() - self.length_m).max(0.0);
        0.5 * self.stiffness_n_m * stretch * stretch
    }
}
