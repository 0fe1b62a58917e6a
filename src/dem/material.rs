//! Elastic and frictional properties of particles and walls, and the effective
//! (pair) properties the Hertz-Mindlin law uses.

use super::damping::damping_ratio_for_restitution;
use super::error::EngineError;

/// Elastic and frictional properties of one solid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Material {
    /// Solid density [kg/m^3] (unused for walls).
    pub density: f64,
    /// Young's modulus E \[Pa\].
    pub youngs_pa: f64,
    /// Poisson's ratio nu [-], in (-1, 0.5).
    pub poisson: f64,
}

impl Material {
    /// Shear modulus G = E / (2 (1 + nu)) \[Pa\].
    pub fn shear_modulus(&self) -> f64 {
        self.youngs_pa / (2.0 * (1.0 + self.poisson))
    }

    /// Rejects non-finite or unphysical values; `what` names the material in the message.
    pub fn validate(&self, what: &str) -> Result<(), EngineError> {
        let bad = |field: &str, why: &str| {
            Err(EngineError::InvalidInput(format!("{what}.{field}: {why}")))
        };
        if !(self.density.is_finite() && self.density > 0.0) {
            return bad("density", "must be a positive number [kg/m^3]");
        }
        if !(self.youngs_pa.is_finite() && self.youngs_pa > 0.0) {
            return bad("youngs_pa", "must be a positive number [Pa]");
        }
        if !(self.poisson.is_finite() && self.poisson > -1.0 && self.poisson < 0.5) {
            return bad("poisson", "must lie in (-1, 0.5)");
        }
        Ok(())
    }
}

/// Effective properties of a pair of solids in contact (Johnson 1985; the mixing rules of
/// LIGGGHTS / LAMMPS `hertz/material` + `mindlin`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactPair {
    /// Effective Young's modulus, 1/E* = (1-nu_a^2)/E_a + (1-nu_b^2)/E_b \[Pa\].
    pub e_star: f64,
    /// Effective shear modulus, 1/G* = 2(2-nu_a)(1+nu_a)/E_a + 2(2-nu_b)(1+nu_b)/E_b \[Pa\].
    pub g_star: f64,
    /// Coulomb friction coefficient mu = tan(phi_mu) [-].
    pub friction: f64,
    /// Requested coefficient of normal restitution e [-].
    pub restitution: f64,
    /// Dimensionless damping B that realises `restitution` exactly for a binary Hertz impact:
    /// gamma = 2 sqrt(5/6) B sqrt(S m*), with S = 2 E* sqrt(R* delta) (normal) or
    /// 8 G* sqrt(R* delta) (tangential). See [`damping_ratio_for_restitution`].
    pub damping: f64,
    /// 2 sqrt(5/6) B sqrt(2 E*) and 2 sqrt(5/6) B sqrt(8 G*): the damping coefficients divided
    /// by sqrt(m* sqrt(R* delta)), precomputed for the time loop.
    pub damping_normal: f64,
    /// 2 sqrt(5/6) B sqrt(8 G*), the tangential one.
    pub damping_tangential: f64,
}

/// 2 sqrt(5/6), the factor of the Tsuji damping coefficient.
const TSUJI: f64 = 1.825_741_858_350_553_8;

impl ContactPair {
    /// Pair properties for solids `a` and `b` with friction coefficient `friction` and
    /// restitution `restitution` (in (0, 1]).
    pub fn new(
        a: &Material,
        b: &Material,
        friction: f64,
        restitution: f64,
    ) -> Result<Self, EngineError> {
        if !(friction.is_finite() && friction >= 0.0) {
            return Err(EngineError::InvalidInput(format!(
                "friction: must be a finite number >= 0, got {friction}"
            )));
        }
        if !(restitution.is_finite() && restitution > 0.0 && restitution <= 1.0) {
            return Err(EngineError::InvalidInput(format!(
                "restitution: must lie in (0, 1], got {restitution}"
            )));
        }
        let inv_e = |m: &Material| (1.0 - m.poisson * m.poisson) / m.youngs_pa;
        let inv_g = |m: &Material| 2.0 * (2.0 - m.poisson) * (1.0 + m.poisson) / m.youngs_pa;
        let e_star = 1.0 / (inv_e(a) + inv_e(b));
        let g_star = 1.0 / (inv_g(a) + inv_g(b));
        let damping = damping_ratio_for_restitution(restitution);
        Ok(Self {
            e_star,
            g_star,
            friction,
            restitution,
            damping,
            damping_normal: TSUJI * damping * (2.0 * e_star).sqrt(),
            damping_tangential: TSUJI * damping * (8.0 * g_star).sqrt(),
        })
    }

    /// Hertz normal stiffness factor K such that F = K delta^1.5, K = 4/3 E* sqrt(R*) [N/m^1.5].
    pub fn hertz_factor(&self, r_star: f64) -> f64 {
        4.0 / 3.0 * self.e_star * r_star.sqrt()
    }

    /// Contact duration of an undamped Hertz impact \[s\] at approach speed `speed` [m/s]:
    /// t_c = 2.943275 delta_max / v (Johnson 1985, section 11.4).
    pub fn hertz_contact_time(&self, r_star: f64, m_star: f64, speed: f64) -> f64 {
        HERTZ_DURATION_FACTOR * self.hertz_peak_overlap(r_star, m_star, speed) / speed
    }

    /// Peak overlap of an undamped Hertz impact \[m\]:
    /// delta_max = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5).
    pub fn hertz_peak_overlap(&self, r_star: f64, m_star: f64, speed: f64) -> f64 {
        (15.0 * m_star * speed * speed / (16.0 * self.e_star * r_star.sqrt())).powf(0.4)
    }
}

/// 2 * integral_0^1 (1 - x^(5/2))^(-1/2) dx = 0.8 B(2/5, 1/2) = 0.8 Gamma(2/5) Gamma(1/2) / Gamma(9/10): the Hertz contact duration in
/// units of delta_max / v.
pub const HERTZ_DURATION_FACTOR: f64 = 2.943_275_184;

/// Rayleigh time of a sphere of radius `radius` \[m\]: the period of the Rayleigh surface wave
/// crossing it, T_R = pi r sqrt(rho/G) / (0.1631 nu + 0.8766) (Li et al. 2005; the usual DEM
/// critical step).
pub fn rayleigh_time(material: &Material, radius: f64) -> f64 {
    std::f64::consts::PI * radius * (material.density / material.shear_modulus()).sqrt()
        / (0.1631 * material.poisson + 0.8766)
}
