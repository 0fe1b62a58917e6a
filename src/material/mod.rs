//! The material model: what a lab submits (grading, grain shapes, deposit angles, pendulum
//! restitution, test geometry), its validation, and the quantities every later step derives
//! from it. Pure computation: no I/O beyond what callers pass in.

mod bundled;
mod grading;
mod population;
mod reduce;
mod restitution;
mod schema;
mod shape;
mod stats;
mod validate;

pub use bundled::{
    BundleOptions, BundledMaterial, FRAGMENT_SHAPES, ShapeDistribution, bundled_material,
    bundled_material_with, stratified_shapes,
};
pub use grading::{Grading, GradingSummary, uscs};
pub use population::{
    Grain, Population, RelativeErrors, SieveComparison, TemplateSize, expected_counts, generate,
};
pub use reduce::reduce_template;
pub use restitution::{
    ESTIMATE_TOLERANCE, MOMENTUM_TOLERANCE, PendulumResult, RestitutionSummary, evaluate, summarise,
};
pub use schema::{
    ClumpShape, DepositTest, MaterialDefinition, PendulumRecord, RestitutionData, SCHEMA_VERSION,
    SievePoint, TestGeometry, WallProperties,
};
pub use shape::{
    is_connected, principal_dimensions, projection_sphericity, sieve_size, sieve_size_of_points,
};
pub use stats::{Summary, quantile};
pub use validate::{ValidationError, parse, validate};

use serde::{Deserialize, Serialize};

use crate::dem::{ClumpTemplate, EngineError};

/// A clump template with the size figures the material report shows.
#[derive(Debug, Clone, Serialize)]
pub struct TemplateReport {
    /// The template's name, as the material gives it.
    pub name: String,
    /// Spheres of the clump.
    pub spheres: usize,
    /// Volume / sieve size^3 [-]: how much solid a grain of unit sieve size holds.
    pub volume_per_sieve_size_cubed: f64,
    /// Volume-equivalent diameter / sieve size [-].
    pub equivalent_diameter_per_sieve_size: f64,
    /// Estimated relative error of the volume integration [-].
    pub volume_error_estimate: f64,
    /// I / L and S / I of the union of its spheres (Zingg's elongation and flatness) [-].
    pub elongation: f64,
    /// S / I, Zingg's flatness [-].
    pub flatness: f64,
    /// Sneed and Folk's maximum projection sphericity (S^2 / (L I))^(1/3) [-].
    pub sphericity: f64,
    /// The clump's volume against the solid it was made from, V_clump / V_source - 1 [-]
    /// (when the template gives `source_volume`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub volume_error: Option<f64>,
}

/// Deposit statistics over all observations \[deg\].
#[derive(Debug, Clone, Serialize)]
pub struct DepositSummary {
    /// alpha1 over every direction of every lab test.
    pub alpha1_deg: Option<Summary>,
    /// alpha2 over every direction of every lab test.
    pub alpha2_deg: Option<Summary>,
}

/// Everything `repose material check` reports.
#[derive(Debug, Clone, Serialize)]
pub struct CheckReport {
    /// The material passed validation (`errors` is empty).
    pub valid: bool,
    /// Every problem found, each with where it is.
    pub errors: Vec<ValidationError>,
    /// The material's name, when the file gives one.
    pub name: Option<String>,
    /// The lab's grading curve: d10, d30, d50, d60, Cu, Cc.
    pub grading: Option<GradingSummary>,
    /// The lab's pendulum records evaluated, and the statistics of the accepted e.
    pub restitution: Option<RestitutionSummary>,
    /// The contact law's e the simulations use, and its source.
    pub contact_restitution: Option<ContactRestitution>,
    /// The lab's deposit angles.
    pub deposit: Option<DepositSummary>,
    /// The clump templates with their size figures.
    pub templates: Vec<TemplateReport>,
}

/// The contact law's coefficient of restitution a material's simulations use, and where it
/// came from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ContactRestitution {
    /// [-]
    pub e: f64,
    /// Where `e` came from.
    pub source: RestitutionSource,
}

/// Where a [`ContactRestitution`] came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RestitutionSource {
    /// The material's `restitution.contact_e`, calibrated to the pendulum.
    Calibrated,
    /// The mean e of the accepted records and values, the paper's practice.
    LabMean,
    /// No accepted record: the paper's 0.9.
    Default,
}

/// The paper's e when a material has no accepted record [-].
pub const DEFAULT_RESTITUTION: f64 = 0.9;

/// A validated material with its templates built.
#[derive(Debug, Clone)]
pub struct Material {
    /// The material as submitted.
    pub definition: MaterialDefinition,
    /// The lab's grading curve, validated.
    pub grading: Grading,
    /// Templates in the units given (shape only).
    pub templates: Vec<ClumpTemplate>,
    /// Each template's volume, sieve size and weight, as the population draws them.
    pub sizes: Vec<TemplateSize>,
}

impl Material {
    /// Builds the templates of a validated definition.
    pub fn new(definition: MaterialDefinition) -> Result<Self, EngineError> {
        let mut templates = Vec::new();
        let mut sizes = Vec::new();
        for c in &definition.clumps {
            let t = ClumpTemplate::new(&c.engine_spheres())?;
            sizes.push(TemplateSize {
                volume: t.mass.volume,
                sieve_size: sieve_size(&t),
                weight: c.weight.unwrap_or(1.0),
            });
            templates.push(t);
        }
        Ok(Self {
            grading: Grading::new(definition.grading.clone()),
            definition,
            templates,
            sizes,
        })
    }

    /// The population for a fill of `fill_mass_kg` \[kg\] and `seed`.
    pub fn population(&self, fill_mass_kg: f64, seed: u64) -> Population {
        generate(
            &self.grading,
            &self.sizes,
            self.definition.density_kg_m3,
            fill_mass_kg,
            seed,
        )
    }

    /// Spheres of a grain of template `t` with at most `spheres_per_clump` spheres a grain.
    pub fn grain_spheres(&self, t: usize, spheres_per_clump: Option<u32>) -> usize {
        let n = self.templates[t].spheres.len();
        spheres_per_clump.map_or(n, |k| n.min(k as usize))
    }

    /// Expected grains and spheres of a population of `fill_mass_kg` \[kg\] with at most
    /// `spheres_per_clump` spheres a grain ([`expected_counts`]; no population is made).
    pub fn expected_counts(&self, fill_mass_kg: f64, spheres_per_clump: Option<u32>) -> (f64, f64) {
        let spheres: Vec<usize> = (0..self.templates.len())
            .map(|t| self.grain_spheres(t, spheres_per_clump))
            .collect();
        expected_counts(
            &self.grading,
            &self.sizes,
            &spheres,
            self.definition.density_kg_m3,
            fill_mass_kg,
        )
    }

    /// The contact law's e its simulations use: the calibrated `restitution.contact_e` when
    /// given, else the mean of the accepted records and values, else [`DEFAULT_RESTITUTION`].
    pub fn contact_restitution(&self) -> ContactRestitution {
        let r = &self.definition.restitution;
        match (r.contact_e, summarise(r).summary) {
            (Some(e), _) => ContactRestitution {
                e,
                source: RestitutionSource::Calibrated,
            },
            (None, Some(s)) => ContactRestitution {
                e: s.mean,
                source: RestitutionSource::LabMean,
            },
            (None, None) => ContactRestitution {
                e: DEFAULT_RESTITUTION,
                source: RestitutionSource::Default,
            },
        }
    }

    /// The derived quantities.
    pub fn report(&self) -> CheckReport {
        let d = &self.definition;
        let all = |f: fn(&DepositTest) -> &Vec<f64>| -> Vec<f64> {
            d.deposit
                .iter()
                .flat_map(|t| f(t).iter().copied())
                .collect()
        };
        CheckReport {
            valid: true,
            errors: Vec::new(),
            name: Some(d.name.clone()),
            grading: self.grading.summary(),
            restitution: Some(summarise(&d.restitution)),
            contact_restitution: Some(self.contact_restitution()),
            deposit: Some(DepositSummary {
                alpha1_deg: Summary::of(&all(|t| &t.alpha1_deg)),
                alpha2_deg: Summary::of(&all(|t| &t.alpha2_deg)),
            }),
            templates: d
                .clumps
                .iter()
                .zip(&self.templates)
                .zip(&self.sizes)
                .map(|((c, t), s)| {
                    let d = principal_dimensions(t);
                    TemplateReport {
                        name: c.name.clone(),
                        spheres: c.spheres.len(),
                        volume_per_sieve_size_cubed: s.volume / s.sieve_size.powi(3),
                        equivalent_diameter_per_sieve_size: 2.0 * t.equivalent_radius()
                            / s.sieve_size,
                        volume_error_estimate: t.mass.volume_error_estimate,
                        elongation: d[1] / d[0],
                        flatness: d[2] / d[1],
                        sphericity: projection_sphericity(d),
                        volume_error: c.source_volume.map(|v| t.mass.volume / v - 1.0),
                    }
                })
                .collect(),
        }
    }
}

/// Parses, validates and derives: the report of `repose material check`, and the material when
/// valid.
pub fn check(text: &str) -> (CheckReport, Option<Material>) {
    let invalid = |errors: Vec<ValidationError>| CheckReport {
        valid: false,
        errors,
        name: None,
        grading: None,
        restitution: None,
        contact_restitution: None,
        deposit: None,
        templates: Vec::new(),
    };
    match parse(text) {
        Err(errors) => (invalid(errors), None),
        Ok(def) => match Material::new(def) {
            Ok(m) => (m.report(), Some(m)),
            Err(e) => (
                invalid(vec![ValidationError {
                    path: "clumps".to_string(),
                    message: e.to_string(),
                }]),
                None,
            ),
        },
    }
}

/// A bundled material's file as committed in `examples/materials` and embedded in the binary
/// (a test checks it is [`generated_json`]'s output).
pub fn bundled_json(m: BundledMaterial) -> String {
    match m {
        BundledMaterial::M1 => include_str!("../../examples/materials/m1.json"),
        BundledMaterial::M2 => include_str!("../../examples/materials/m2.json"),
        BundledMaterial::M3 => include_str!("../../examples/materials/m3.json"),
    }
    .to_string()
}

/// The twin lab records a bundled material's deposit records are taken from
/// (`repose material twin --bundled m2 --out examples/materials/twin/m2.json`).
pub fn bundled_twin_json(m: BundledMaterial) -> &'static str {
    match m {
        BundledMaterial::M1 => include_str!("../../examples/materials/twin/m1.json"),
        BundledMaterial::M2 => include_str!("../../examples/materials/twin/m2.json"),
        BundledMaterial::M3 => include_str!("../../examples/materials/twin/m3.json"),
    }
}

/// A bundled material generated afresh with `options`, as the pretty-printed JSON the example
/// files hold (`repose material bundle`).
pub fn generated_json(m: BundledMaterial, options: &BundleOptions) -> Result<String, String> {
    bundled_material_with(m, options)
        .map(|d| serde_json::to_string_pretty(&d).unwrap_or_default() + "\n")
}
