//! A pendulum campaign on a material, as the lab runs one: a few grains of the material (the
//! lab used four), struck pair by pair in random orientations (the lab varied the surfaces that
//! meet), every record evaluated and summarised by the code that reads the lab's records.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::Serialize;

use super::{
    PendulumGrain, PendulumSetup, RestitutionCalibration, SimulatedImpact, calibrate_restitution,
    simulate_impact,
};
use crate::dem::{ClumpTemplate, EngineError, Material as Solid};
use crate::deposit::random_orientation;
use crate::material::{Material, RestitutionData, Summary, summarise};

/// Grains a campaign draws from the material, as the lab's four.
pub const PENDULUM_GRAINS: usize = 4;

/// Impacts of a campaign when none is asked for: about 3% of random impacts of M2's clumps
/// pass the central-impact condition (BENCHMARKS.md 11.1), so 400 give about a dozen accepted,
/// in under a minute on 2 cores.
pub const DEFAULT_IMPACTS: usize = 400;

/// Impacts one campaign may simulate at most.
pub const MAX_IMPACTS: usize = 10_000;

/// One of a campaign's grains: a template of the material at the grading's median size.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CampaignGrain {
    /// Index of its template in the material's templates.
    pub template: usize,
    /// Sieve size \[mm\].
    pub size_mm: f64,
    /// Mass \[kg\].
    pub mass_kg: f64,
}

/// What a campaign gave.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PendulumCampaign {
    /// The apparatus and the conditions on an impact.
    pub setup: PendulumSetup,
    /// The seed of the grains drawn and of their orientations.
    pub seed: u64,
    /// The grains drawn ([`PENDULUM_GRAINS`] of them).
    pub grains: Vec<CampaignGrain>,
    /// Each impact, with the pair of grains (indices into `grains`) that met.
    pub impacts: Vec<(usize, usize, SimulatedImpact)>,
    /// e of the impacts the lab's filters and the plane condition accept (from the energy
    /// balance, as the lab's summary), and the lab's own records' summary.
    pub simulated: Option<Summary>,
    /// The summary of the e of the lab's own accepted records.
    pub lab: Option<Summary>,
}

/// Runs `impacts` impacts of [`PENDULUM_GRAINS`] grains of the material ([`draw_grains`])
/// with `seed` ([`impacts_between`]).
pub fn run_campaign(
    material: &Material,
    setup: &PendulumSetup,
    impacts: usize,
    seed: u64,
) -> Result<PendulumCampaign, EngineError> {
    let grains = draw_grains(material, seed)?;
    let impacts = impacts_between(
        solid_of(material),
        setup,
        &grain_shapes(material, &grains),
        impacts,
        seed,
    )?;
    let accepted: Vec<_> = impacts
        .iter()
        .filter(|(_, _, i)| i.accepted)
        .map(|(_, _, i)| i.record)
        .collect();
    let simulated = summarise(&RestitutionData {
        pendulum: accepted,
        values: Vec::new(),
        contact_e: None,
    })
    .summary;
    Ok(PendulumCampaign {
        setup: *setup,
        seed,
        grains,
        impacts,
        simulated,
        lab: summarise(&material.definition.restitution).summary,
    })
}

/// A campaign, and the calibration of the contact e against the material's accepted records
/// when asked for: what `repose pendulum` prints and a pendulum job stores.
#[derive(Debug, Clone, Serialize)]
pub struct PendulumRun {
    /// The campaign at the setup's contact e.
    #[serde(flatten)]
    pub campaign: PendulumCampaign,
    /// The calibration of the contact e, when asked for.
    pub calibration: Option<RestitutionCalibration>,
}

impl PendulumRun {
    /// The campaign's accepted impacts.
    pub fn accepted(&self) -> usize {
        self.campaign
            .impacts
            .iter()
            .filter(|(_, _, i)| i.accepted)
            .count()
    }
}

/// [`run_campaign`], then, when `calibrate_e` lists contact e, [`calibrate_restitution`] at
/// them with as many impacts each against the material's accepted records (an error when it
/// has none). Deterministic: the same inputs give the same run whatever the thread count.
pub fn run_pendulum(
    material: &Material,
    setup: &PendulumSetup,
    (impacts, seed): (usize, u64),
    calibrate_e: &[f64],
) -> Result<PendulumRun, EngineError> {
    let campaign = run_campaign(material, setup, impacts, seed)?;
    let calibration = if calibrate_e.is_empty() {
        None
    } else {
        let lab = campaign.lab.ok_or_else(|| {
            EngineError::InvalidInput(
                "pendulum calibration: the material has no accepted pendulum record".to_string(),
            )
        })?;
        let grains = draw_grains(material, seed)?;
        Some(calibrate_restitution(
            solid_of(material),
            setup,
            &grain_shapes(material, &grains),
            (calibrate_e, impacts, seed),
            &lab,
        )?)
    };
    Ok(PendulumRun {
        campaign,
        calibration,
    })
}

/// The material's solid at full stiffness.
pub fn solid_of(material: &Material) -> Solid {
    let def = &material.definition;
    Solid {
        density: def.density_kg_m3,
        youngs_pa: def.youngs_pa,
        poisson: def.poisson,
    }
}

/// [`PENDULUM_GRAINS`] grains of the material drawn by the templates' weights with `seed`,
/// at the grading's median sieve size.
pub fn draw_grains(material: &Material, seed: u64) -> Result<Vec<CampaignGrain>, EngineError> {
    let def = &material.definition;
    let size_mm = material.grading.diameter_at(50.0).ok_or_else(|| {
        EngineError::InvalidInput("pendulum: the grading has no median size".to_string())
    })?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let weights: Vec<f64> = material.sizes.iter().map(|s| s.weight).collect();
    let total: f64 = weights.iter().sum();
    Ok((0..PENDULUM_GRAINS)
        .map(|_| {
            let mut pick = rng.random::<f64>() * total;
            let template = weights
                .iter()
                .position(|&w| {
                    pick -= w;
                    pick < 0.0
                })
                .unwrap_or(weights.len() - 1);
            let size = &material.sizes[template];
            let scale = size_mm * 1e-3 / size.sieve_size;
            CampaignGrain {
                template,
                size_mm,
                mass_kg: def.density_kg_m3 * size.volume * scale.powi(3),
            }
        })
        .collect())
}

/// The grains as (template, scale \[m\]) for [`impacts_between`].
pub fn grain_shapes<'a>(
    material: &'a Material,
    grains: &[CampaignGrain],
) -> Vec<(&'a ClumpTemplate, f64)> {
    grains
        .iter()
        .map(|g| {
            (
                &material.templates[g.template],
                g.size_mm * 1e-3 / material.sizes[g.template].sieve_size,
            )
        })
        .collect()
}

/// `impacts` impacts between distinct grains of `grains` (template, scale \[m\]), each pair and
/// both orientations drawn at random; the same inputs give the same impacts whatever the
/// thread count (each impact draws from its own generator). Returns (A, B, impact), A and B
/// indices into `grains`.
pub fn impacts_between(
    solid: Solid,
    setup: &PendulumSetup,
    grains: &[(&ClumpTemplate, f64)],
    impacts: usize,
    seed: u64,
) -> Result<Vec<(usize, usize, SimulatedImpact)>, EngineError> {
    if grains.len() < 2 || impacts == 0 || impacts > MAX_IMPACTS {
        return Err(EngineError::InvalidInput(format!(
            "pendulum: {impacts} impacts of {} grains; needs 2 grains or more and 1..={MAX_IMPACTS} impacts",
            grains.len()
        )));
    }
    let n = grains.len();
    (0..impacts as u64)
        .into_par_iter()
        .map(|k| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed.wrapping_mul(0x9E37_79B9).wrapping_add(k));
            let a = rng.random_range(0..n);
            let b = (a + rng.random_range(1..n)) % n;
            let mut grain = |g: usize| PendulumGrain {
                template: grains[g].0,
                scale_m: grains[g].1,
                orientation: random_orientation(&mut rng),
            };
            let (ga, gb) = (grain(a), grain(b));
            simulate_impact(solid, setup, ga, gb).map(|i| (a, b, i))
        })
        .collect()
}
