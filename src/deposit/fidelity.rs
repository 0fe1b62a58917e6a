//! The fidelity knobs of the cylinder-lift test: the shortcuts a run may take (softened
//! stiffness, time-step fraction, less fill, fewer spheres per clump, freezing), their
//! defaults and their ranges. BENCHMARKS.md 4 and 5 measure each against its error.

use serde::{Deserialize, Serialize};

/// Fidelity knobs of the scene, recorded with every result.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fidelity {
    /// Factor on the grains' Young's modulus (softening) [-].
    pub stiffness_scale: f64,
    /// Time step as a fraction of min(Rayleigh time, Hertz time) [-].
    pub time_step_fraction: f64,
    /// Share of the test's fill mass simulated [-].
    pub fill_mass_fraction: f64,
    /// Lift speed of the cylinder [m/s].
    pub lift_speed_m_s: f64,
    /// Speed below which a grain counts as at rest: the net travel of its fastest point over a
    /// window of `REST_DURATION_S`, divided by it [m/s].
    pub rest_speed_m_s: f64,
    /// At most this many spheres per clump (templates with more are reduced, keeping their
    /// volume; `None`: the material's templates as they are).
    #[serde(default)]
    pub spheres_per_clump: Option<u32>,
    /// Grains calm below this speed for `REST_DURATION_S` are frozen until a force imbalance
    /// wakes them (`dem::SleepConfig`; at most `rest_speed_m_s`) [m/s]; `None`: no freezing.
    #[serde(default)]
    pub sleep_speed_m_s: Option<f64>,
    /// Candidate places tried per grain by the fill, the lowest kept (`fill_column`): more give
    /// a denser column that settles sooner (BENCHMARKS.md 8.6) [-].
    #[serde(default = "default_fill_candidates")]
    pub fill_candidates: u32,
}

fn default_fill_candidates() -> u32 {
    FILL_CANDIDATES
}

/// The fill's candidates per grain by default: 64 place M2's full fill at a packing fraction of
/// 0.42 (8, the fill before: 0.33; 256: 0.46 at 4x the cost), BENCHMARKS.md 8.6.
pub const FILL_CANDIDATES: u32 = 64;

/// Most candidates per grain a fill may try (the fill's cost grows in proportion) [-].
pub const MAX_FILL_CANDIDATES: u32 = 4096;

impl Default for Fidelity {
    /// Defaults (BENCHMARKS.md 5.6): E scaled to 1e-2 (5e8 Pa for gravel): at 1e-3 the
    /// angular M3 grains' tip spheres overlap beyond the guard's 25% in 2 of 4 tests, while M2's
    /// angles do not move beyond the seed-to-seed spread from 1e-3 to 1e-1; dt = 0.4 of the
    /// critical step (BENCHMARKS.md 5.5: against 0.2, 2.1x fewer steps and the angles within 0.5
    /// deg, resolved on 50 tests against 97); the full fill; a lift at 0.05 m/s (slow against
    /// the grains' free-fall speed over a grain diameter, sqrt(2 g d50) ~ 0.5 m/s, so the
    /// cylinder does not drag the material); rest below 0.01 m/s.
    fn default() -> Self {
        Self {
            stiffness_scale: 1e-2,
            time_step_fraction: 0.4,
            fill_mass_fraction: 1.0,
            lift_speed_m_s: 0.05,
            rest_speed_m_s: 0.01,
            spheres_per_clump: None,
            sleep_speed_m_s: None,
            fill_candidates: FILL_CANDIDATES,
        }
    }
}

impl Fidelity {
    /// Every knob outside its range, as (knob name, rule); empty when all are usable. The
    /// ranges keep a run finite and physical: no stiffer than the material itself (a stiffer
    /// scene only shortens the step) and no softer than 1e-6 of it; a time step of at least 0.01
    /// of the critical one (the fidelity report's finest is 0.05); a lift of 0.005-2 m/s (a
    /// tenth of the default to 40x it); a rest speed of 1e-4 to 1 m/s. The engine's guard may
    /// still stop a run whose knobs pass (a too soft or too coarse scene), and the step budget
    /// (`MAX_STEPS_PER_PHASE`) one whose phases could not end in it.
    pub fn problems(&self) -> Vec<(&'static str, &'static str)> {
        let within = |v: f64, lo: f64, hi: f64| v >= lo && v <= hi;
        [
            (
                within(self.stiffness_scale, 1e-6, 1.0),
                "stiffness_scale",
                "must lie in [1e-6, 1]",
            ),
            (
                within(self.time_step_fraction, 0.01, 1.0),
                "time_step_fraction",
                "must lie in [0.01, 1]",
            ),
            (
                self.fill_mass_fraction > 0.0 && self.fill_mass_fraction <= 1.0,
                "fill_mass_fraction",
                "must lie in (0, 1]",
            ),
            (
                within(self.lift_speed_m_s, 0.005, 2.0),
                "lift_speed_m_s",
                "must lie in [0.005, 2] m/s",
            ),
            (
                within(self.rest_speed_m_s, 1e-4, 1.0),
                "rest_speed_m_s",
                "must lie in [1e-4, 1] m/s",
            ),
            (
                self.spheres_per_clump != Some(0),
                "spheres_per_clump",
                "must be at least 1 (or null for the templates as they are)",
            ),
            (
                self.sleep_speed_m_s
                    .is_none_or(|v| v > 0.0 && v <= self.rest_speed_m_s),
                "sleep_speed_m_s",
                "must be positive and at most rest_speed_m_s (or null for no freezing)",
            ),
            (
                (1..=MAX_FILL_CANDIDATES).contains(&self.fill_candidates),
                "fill_candidates",
                "must lie in 1..=4096",
            ),
        ]
        .into_iter()
        .filter(|(ok, _, _)| !ok)
        .map(|(_, knob, rule)| (knob, rule))
        .collect()
    }
}
