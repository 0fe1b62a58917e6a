//! Particle populations: the list of grains (template, scale) whose grading by mass matches
//! the lab's curve (the paper's Figure 2).
//!
//! Each size class between two consecutive sieves is filled with grains until its share of the
//! fill mass is reached (the last grain is kept only if it brings the class closer to its
//! target). A grain's template is drawn by the templates' weights, its sieve size
//! log-uniformly within the class, and the template is scaled so that its sieve size (see
//! `shape::sieve_size`) equals it. Deterministic for a seed.

use rand::Rng;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use super::grading::{Grading, GradingSummary};
use super::schema::SievePoint;

/// A template as the population needs it: unit-length volume and sieve size, and its weight.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TemplateSize {
    /// Volume of the template as given [unit^3].
    pub volume: f64,
    /// Sieve size of the template as given [unit].
    pub sieve_size: f64,
    /// Share of grains (by number).
    pub weight: f64,
}

/// One grain of a population.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Grain {
    /// Index of its template in the material's templates.
    pub template: usize,
    /// Factor from template units to metres.
    pub scale_m: f64,
    /// Its sieve size, drawn log-uniformly within its size class \[mm\].
    pub sieve_size_mm: f64,
    /// Its mass, the template's volume scaled times the density \[kg\].
    pub mass_kg: f64,
}

/// The target and numerical percent passing at one lab sieve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SieveComparison {
    /// Sieve aperture \[mm\].
    pub size_mm: f64,
    /// The lab's percent passing by mass [%].
    pub target_pct: f64,
    /// The population's percent passing by mass (grains of smaller sieve size) [%].
    pub numerical_pct: f64,
}

/// A population and how well it matches the target grading.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Population {
    /// The seed it was drawn with.
    pub seed: u64,
    /// The grains, class by class.
    pub grains: Vec<Grain>,
    /// Total mass of the grains \[kg\].
    pub total_mass_kg: f64,
    /// Target against numerical percent passing at each lab sieve.
    pub curve: Vec<SieveComparison>,
    /// Largest |numerical - target| over the lab's sieves [percentage points].
    pub max_deviation_pct: f64,
    /// Grading of the numerical curve (at the lab's sieves), and relative errors of d10, d50,
    /// d60, Cu and Cc against the target's.
    pub numerical: Option<GradingSummary>,
    /// Relative errors of d10, d50, d60, Cu and Cc against the target's.
    pub relative_errors: Option<RelativeErrors>,
}

/// Relative errors of the numerical grading against the target [-].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RelativeErrors {
    /// Of d10 [-].
    pub d10: f64,
    /// Of d50 [-].
    pub d50: f64,
    /// Of d60 [-].
    pub d60: f64,
    /// Of the coefficient of uniformity Cu = d60 / d10 [-].
    pub cu: f64,
    /// Of the coefficient of curvature Cc = d30^2 / (d10 d60) [-].
    pub cc: f64,
}

/// Expected number of grains and of their spheres in a population of [`generate`], without
/// making one: per sieve interval, its target mass over the mean grain mass (templates drawn by
/// weight, sizes log-uniform between the sieves: E[d^3] = (hi^3 - lo^3) / (3 ln(hi / lo))),
/// each grain counted with its template's `spheres` (weighted the same way). O(sieves x
/// templates), for bounding the work of a request before any.
pub fn expected_counts(
    grading: &Grading,
    templates: &[TemplateSize],
    spheres: &[usize],
    density: f64,
    fill_mass_kg: f64,
) -> (f64, f64) {
    let total_weight: f64 = templates.iter().map(|t| t.weight).sum();
    let shape: f64 = templates
        .iter()
        .map(|t| t.weight / total_weight * t.volume / t.sieve_size.powi(3))
        .sum();
    let per_grain: f64 = templates
        .iter()
        .zip(spheres)
        .map(|(t, &n)| t.weight / total_weight * n as f64)
        .sum();
    let mut grains = 0.0;
    for w in grading.points().windows(2) {
        let (lo, hi) = (w[0].size_mm * 1e-3, w[1].size_mm * 1e-3);
        let target = fill_mass_kg * (w[1].passing_pct - w[0].passing_pct) / 100.0;
        if target <= 0.0 {
            continue;
        }
        let mean_cube = if hi > lo {
            (hi.powi(3) - lo.powi(3)) / (3.0 * (hi / lo).ln())
        } else {
            lo.powi(3)
        };
        grains += target / (density * shape * mean_cube);
    }
    (grains, grains * per_grain)
}

/// Generates grains of total mass about `fill_mass_kg` \[kg\] of solid density `density`
/// [kg/m^3] matching `grading`, from `templates`.
pub fn generate(
    grading: &Grading,
    templates: &[TemplateSize],
    density: f64,
    fill_mass_kg: f64,
    seed: u64,
) -> Population {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let total_weight: f64 = templates.iter().map(|t| t.weight).sum();
    let points = grading.points();
    let mut grains = Vec::new();
    for w in points.windows(2) {
        let (lo, hi) = (w[0], w[1]);
        let target = fill_mass_kg * (hi.passing_pct - lo.passing_pct) / 100.0;
        let mut mass = 0.0;
        if target <= 0.0 {
            continue;
        }
        loop {
            let mut pick = rng.random_range(0.0..total_weight);
            let template = templates
                .iter()
                .position(|t| {
                    pick -= t.weight;
                    pick < 0.0
                })
                .unwrap_or(templates.len() - 1);
            let t = &templates[template];
            let u: f64 = rng.random_range(0.0..1.0);
            let size_mm = (lo.size_mm.ln() + u * (hi.size_mm.ln() - lo.size_mm.ln())).exp();
            let scale_m = size_mm * 1e-3 / t.sieve_size;
            let m = density * t.volume * scale_m.powi(3);
            if (mass + m - target).abs() >= (mass - target).abs() {
                break;
            }
            mass += m;
            grains.push(Grain {
                template,
                scale_m,
                sieve_size_mm: size_mm,
                mass_kg: m,
            });
        }
    }
    let total_mass_kg: f64 = grains.iter().map(|g| g.mass_kg).sum();
    let curve: Vec<SieveComparison> = points
        .iter()
        .map(|p| SieveComparison {
            size_mm: p.size_mm,
            target_pct: p.passing_pct,
            numerical_pct: 100.0
                * grains
                    .iter()
                    .filter(|g| g.sieve_size_mm < p.size_mm)
                    .map(|g| g.mass_kg)
                    .sum::<f64>()
                / total_mass_kg.max(f64::MIN_POSITIVE),
        })
        .collect();
    let max_deviation_pct = curve
        .iter()
        .map(|c| (c.numerical_pct - c.target_pct).abs())
        .fold(0.0, f64::max);
    let numerical = Grading::new(
        curve
            .iter()
            .map(|c| SievePoint {
                size_mm: c.size_mm,
                passing_pct: c.numerical_pct,
            })
            .collect(),
    )
    .summary();
    let relative_errors = match (numerical, grading.summary()) {
        (Some(n), Some(t)) => {
            let rel = |a: f64, b: f64| (a - b) / b;
            Some(RelativeErrors {
                d10: rel(n.d10_mm, t.d10_mm),
                d50: rel(n.d50_mm, t.d50_mm),
                d60: rel(n.d60_mm, t.d60_mm),
                cu: rel(n.cu, t.cu),
                cc: rel(n.cc, t.cc),
            })
        }
        _ => None,
    };
    Population {
        seed,
        grains,
        total_mass_kg,
        curve,
        max_deviation_pct,
        numerical,
        relative_errors,
    }
}
