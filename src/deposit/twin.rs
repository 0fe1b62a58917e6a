//! Twin lab records: cylinder-lift tests simulated by repose at a known contact friction and
//! written down as a lab writes its own (per test, alpha1 and alpha2 in each of the eight
//! directions), so that a calibration against them has a known answer. The bundled
//! materials' deposit records are made this way (`repose material twin`).

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::fidelity::Fidelity;
use super::fingerprint::{engine_fingerprint, short_hash};
use super::scene::{TestInputs, TestResult, run_test};
use crate::dem::EngineError;
use crate::material::{Material, MaterialDefinition};

/// The first seed of a twin's tests. A calibration's runs take seeds 1, 2, ... up to its run
/// budget (`calibration::step_runs`), and a sweep 1..=replicates, so a twin's tests from
/// here on share no grain population with any run that is calibrated against them.
pub const TWIN_FIRST_SEED: u64 = 1_000_001;

/// A twin lab: what was simulated and what the lab would have written down.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TwinRecords {
    /// The contact friction angle the tests ran at: the answer a calibration should find \[deg\].
    pub friction_deg: f64,
    /// The fidelity the tests ran at.
    pub fidelity: Fidelity,
    /// [`simulation_inputs_hash`] of the material simulated: the records belong to it.
    pub material_inputs: String,
    /// [`engine_fingerprint`] of the build that simulated them.
    pub engine: String,
    /// One per lab test, seeds the first (by default [`TWIN_FIRST_SEED`]), +1, ...
    pub tests: Vec<TwinTest>,
}

/// One simulated lab test.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TwinTest {
    /// The seed of the test's fill.
    pub seed: u64,
    /// Per direction, as the lab's deposit record holds them \[deg\].
    pub alpha1_deg: Vec<f64>,
    /// alpha2 per direction \[deg\].
    pub alpha2_deg: Vec<f64>,
    /// Mass left on the plate \[kg\].
    pub mass_on_plate_kg: f64,
}

/// Why a twin could not be made.
#[derive(Debug, thiserror::Error)]
pub enum TwinError {
    #[error("{field}: {rule}")]
    /// An input is out of its range.
    Input {
        /// Which input.
        field: &'static str,
        /// The rule it breaks.
        rule: &'static str,
    },
    #[error("the test with seed {seed} failed: {source}")]
    /// A test failed in the engine.
    Engine {
        /// The test's seed.
        seed: u64,
        /// The engine's error.
        source: EngineError,
    },
    #[error(
        "the test with seed {seed} left no measurable flank in direction {direction}: a lab \
         record needs every direction"
    )]
    /// A test left a direction without a measurable flank.
    Unmeasured {
        /// The test's seed.
        seed: u64,
        /// Index of the direction.
        direction: usize,
    },
}

/// A hash of everything in `definition` a test's outcome depends on: all but its deposit
/// records and its note, which a twin writes.
pub fn simulation_inputs_hash(definition: &MaterialDefinition) -> String {
    let inputs = MaterialDefinition {
        note: None,
        deposit: Vec::new(),
        ..definition.clone()
    };
    short_hash(&serde_json::to_vec(&inputs).unwrap_or_default())
}

/// Simulates `tests` lab tests of `material` at `friction_deg` with `fidelity` (seeds
/// `first_seed` on, [`TWIN_FIRST_SEED`] for the bundled twins; run side by side on the rayon
/// pool), calling `done` as each ends. Deterministic: the same inputs give the same records
/// whatever the thread count. Twins from different first seeds are independent labs.
pub fn twin_records(
    material: &Material,
    (friction_deg, tests, first_seed): (f64, usize, u64),
    fidelity: Fidelity,
    done: &(dyn Fn(&TestResult) + Sync),
) -> Result<TwinRecords, TwinError> {
    let inputs = |seed| TestInputs::for_material(material, friction_deg, seed, fidelity);
    if let Some(&(field, rule)) = inputs(first_seed).problems().first() {
        return Err(TwinError::Input { field, rule });
    }
    if first_seed.checked_add(tests as u64).is_none() {
        return Err(TwinError::Input {
            field: "first_seed",
            rule: "the seeds first_seed + k of the tests must fit in 64 bits",
        });
    }
    let seeds: Vec<u64> = (0..tests as u64).map(|k| first_seed + k).collect();
    let tests = seeds
        .par_iter()
        .map(|&seed| {
            let result = run_test(material, &inputs(seed), &mut |_| {}, None)
                .map_err(|source| TwinError::Engine { seed, source })?;
            done(&result);
            let angle = |k: usize, pick: fn(&super::DirectionAngles) -> f64| {
                result.directions[k]
                    .as_ref()
                    .map(pick)
                    .ok_or(TwinError::Unmeasured { seed, direction: k })
            };
            let n = result.directions.len();
            Ok(TwinTest {
                seed,
                alpha1_deg: (0..n)
                    .map(|k| angle(k, |d| d.alpha1_deg))
                    .collect::<Result<_, _>>()?,
                alpha2_deg: (0..n)
                    .map(|k| angle(k, |d| d.alpha2_deg))
                    .collect::<Result<_, _>>()?,
                mass_on_plate_kg: result.mass_on_plate_kg,
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(TwinRecords {
        friction_deg,
        fidelity,
        material_inputs: simulation_inputs_hash(&material.definition),
        engine: engine_fingerprint(material),
        tests,
    })
}
