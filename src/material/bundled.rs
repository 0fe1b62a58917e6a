//! The bundled example materials M1, M2 and M3 (paper Table 1), generated, not hand-typed:
//! `repose material bundle --out examples/materials` writes them, and a test checks that the
//! committed files are this generator's output, bit for bit.
//!
//! - Grading: sieves placed at d10, d30, d50 and d60 of Table 1 (d30 and d60 from Cu and Cc
//!   for a chosen d10), plus coarser and finer sieves, so the log-linear curve reproduces d50,
//!   Cu and Cc exactly.
//! - Shapes, as the paper's Figure 1 makes them: a generated stone per template
//!   ([`generate_stone`]; rounded edges for M1 and M2, sharp for M3, as Table 1 says), its
//!   Zingg ratios drawn from [`FRAGMENT_SHAPES`], clumped by repose's power crust
//!   ([`generate_clump_above`]) with [`BundleOptions`]' spheres and radius floor.
//! - Deposit records: the material's twin experiment (`examples/materials/twin/`, made by
//!   `repose material twin`: 2 tests x 8 directions simulated at phi_mu = 30 deg, the paper's
//!   answer for all three).
//! - Pendulum records are illustrative (plausible values, not the lab's): 20 impacts around
//!   e = 0.9 with 2% velocity noise, plus two faulty records that the checks reject.

use rand::Rng;
use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use statrs::distribution::{ContinuousCDF, Normal};

use super::schema::{
    ClumpShape, DepositTest, MaterialDefinition, PendulumRecord, RestitutionData, SCHEMA_VERSION,
    SievePoint, TestGeometry, WallProperties,
};
use crate::mesh::{
    ClumpTarget, DEFAULT_RESOLUTION, Selection, StoneShape, generate_clump_above, generate_stone,
    mesh_properties, sphere_rows,
};

/// A distribution of Zingg ratios: I/L and S/I each normal with this mean and standard
/// deviation, cut to `[lowest, 1]`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ShapeDistribution {
    /// Mean of I/L, the elongation [-].
    pub elongation_mean: f64,
    /// Standard deviation of I/L [-].
    pub elongation_sd: f64,
    /// Mean of S/I, the flatness [-].
    pub flatness_mean: f64,
    /// Standard deviation of S/I [-].
    pub flatness_sd: f64,
    /// Smallest ratio drawn [-].
    pub lowest: f64,
    /// Where the numbers come from.
    pub source: &'static str,
}

/// The Zingg ratios of natural rock fragments the bundled stones are drawn from. Michikami et
/// al. (2016, Icarus 264, 316-330), measuring over 12,700 basalt fragments of laboratory
/// impacts, find the axial ratios distributed around b/a ~ 0.7 and c/a ~ 0.5 (a:b:c =
/// 2:sqrt 2:1, Fujiwara et al. 1978): I/L = S/I = 0.71. Abrasion first rounds a fragment's
/// edges at unchanged axis ratios (phase I of Domokos et al. 2014, PLoS ONE 9, e88657), so the
/// rounded M1 and M2 share the ratios of the sharp-edged M3. The spreads (0.1 on each ratio)
/// are repose's choice: the source states its means.
pub const FRAGMENT_SHAPES: ShapeDistribution = ShapeDistribution {
    elongation_mean: 0.71,
    elongation_sd: 0.10,
    flatness_mean: 0.71,
    flatness_sd: 0.10,
    lowest: 0.4,
    source: "Michikami et al. 2016, Icarus 264:316-330 (a:b:c = 2:sqrt2:1 after Fujiwara et \
             al. 1978); spreads repose's choice",
};

/// How the bundled templates are made from stones.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BundleOptions {
    /// Templates per material.
    pub templates: usize,
    /// Spheres per clump.
    pub spheres: usize,
    /// Smallest sphere radius, as a fraction of the stone's long dimension L [-].
    pub min_radius: f64,
}

impl BundleOptions {
    /// The flag at fault and why, if any.
    pub fn problem(&self) -> Option<String> {
        if !(1..=64).contains(&self.templates) {
            return Some("--templates: between 1 and 64 templates per material".into());
        }
        if !(1..=crate::mesh::MAX_SPHERES).contains(&self.spheres) {
            return Some(format!(
                "--spheres: between 1 and {} spheres per clump",
                crate::mesh::MAX_SPHERES
            ));
        }
        if !(0.0..0.3).contains(&self.min_radius) {
            return Some("--min-radius: a fraction of L in [0, 0.3)".into());
        }
        None
    }
}

impl Default for BundleOptions {
    fn default() -> Self {
        Self {
            templates: 8,
            spheres: 10,
            min_radius: 0.0,
        }
    }
}

/// Edge roundness of the bundled stones ([`StoneShape::roundness`]): Table 1's rounded M1 and
/// M2, sharp-edged M3.
const ROUNDED: f64 = 0.8;
const SHARP: f64 = 0.0;

/// Surface irregularity of every bundled stone ([`StoneShape::irregularity`]).
const IRREGULARITY: f64 = 0.1;

/// The three materials of the paper.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum BundledMaterial {
    /// The paper's M1: a coarse gravel with rounded edges, d50 19.7 mm (Table 1).
    M1,
    /// The paper's M2: a medium gravel with rounded edges, d50 12.4 mm (Table 1).
    M2,
    /// The paper's M3: a medium gravel with sharp edges, d50 12.6 mm (Table 1).
    M3,
}

struct Spec {
    name: &'static str,
    /// The example file's stem (`m2`).
    file: &'static str,
    edges: &'static str,
    d10: f64,
    d50: f64,
    cu: f64,
    cc: f64,
    roundness: f64,
    plate_mm: f64,
    fill_kg: f64,
    seed: u64,
}

fn spec(m: BundledMaterial) -> Spec {
    match m {
        BundledMaterial::M1 => Spec {
            file: "m1",
            name: "M1 coarse gravel",
            edges: "rounded",
            d10: 19.5,
            d50: 19.7,
            cu: 1.015,
            cc: 0.99,
            roundness: ROUNDED,
            plate_mm: 264.0,
            fill_kg: 12.0,
            seed: 1,
        },
        BundledMaterial::M2 => Spec {
            file: "m2",
            name: "M2 medium gravel",
            edges: "rounded",
            d10: 8.8,
            d50: 12.4,
            cu: 1.536,
            cc: 0.90,
            roundness: ROUNDED,
            plate_mm: 206.0,
            fill_kg: 8.0,
            seed: 2,
        },
        BundledMaterial::M3 => Spec {
            file: "m3",
            name: "M3 medium gravel",
            edges: "sharp",
            d10: 9.0,
            d50: 12.6,
            cu: 1.478,
            cc: 0.89,
            roundness: SHARP,
            plate_mm: 206.0,
            fill_kg: 8.0,
            seed: 3,
        },
    }
}

/// Rounds to `places` decimals (4 for what a lab writes, 6 for template lengths in units of
/// the stone's L).
fn rounded(x: f64, places: i32) -> f64 {
    let scale = 10f64.powi(places);
    (x * scale).round() / scale
}

/// What the bundle takes from a twin's records file (`deposit::TwinRecords`, read here by
/// the fields it needs: the material model does not depend on the test that made them).
#[derive(serde::Deserialize)]
struct TwinFile {
    friction_deg: f64,
    tests: Vec<TwinFileTest>,
}

#[derive(serde::Deserialize)]
struct TwinFileTest {
    seed: u64,
    alpha1_deg: Vec<f64>,
    alpha2_deg: Vec<f64>,
}

/// The Zingg ratios of `n` stones from `d`: a Latin hypercube (stone k takes quantile
/// (k + 1/2) / n of each ratio, the two paired by a shuffle), so that a few templates follow
/// the distribution's mean and spread rather than a draw's.
pub fn stratified_shapes(d: &ShapeDistribution, n: usize, seed: u64) -> Vec<(f64, f64)> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let quantiles = |mean: f64, sd: f64, rng: &mut ChaCha8Rng| {
        let normal = Normal::new(mean, sd).expect("a positive spread");
        let mut q: Vec<f64> = (0..n)
            .map(|k| {
                normal
                    .inverse_cdf((k as f64 + 0.5) / n as f64)
                    .clamp(d.lowest, 1.0)
            })
            .collect();
        q.shuffle(rng);
        q
    };
    let elongation = quantiles(d.elongation_mean, d.elongation_sd, &mut rng);
    let flatness = quantiles(d.flatness_mean, d.flatness_sd, &mut rng);
    elongation.into_iter().zip(flatness).collect()
}

/// The clump templates of a material: stone k of `shapes` with `roundness`, seed `seed + k`,
/// clumped (in units of its long dimension L), each named `{edges}-{k}`; or why a stone has no
/// clump (a radius floor above what fits in it).
fn stone_templates(
    shapes: &[(f64, f64)],
    roundness: f64,
    edges: &str,
    seed: u64,
    options: &BundleOptions,
) -> Result<Vec<ClumpShape>, String> {
    shapes
        .par_iter()
        .enumerate()
        .map(|(k, &(elongation, flatness))| {
            let stone = generate_stone(
                &StoneShape {
                    elongation,
                    flatness,
                    roundness,
                    irregularity: IRREGULARITY,
                },
                seed + k as u64,
            );
            let spheres = generate_clump_above(
                &stone,
                ClumpTarget::Spheres(options.spheres),
                Selection::PowerCrust,
                DEFAULT_RESOLUTION,
                options.min_radius,
            );
            if spheres.is_empty() {
                return Err(format!(
                    "--min-radius: stone {edges}-{} (I/L {elongation:.2}, S/I {flatness:.2}) holds \
                     no ball of radius {} L; a lower floor",
                    k + 1,
                    options.min_radius
                ));
            }
            Ok(ClumpShape {
                name: format!("{edges}-{}", k + 1),
                spheres: sphere_rows(&spheres)
                    .into_iter()
                    .map(|sp| sp.map(|x| rounded(x, 6)))
                    .collect(),
                weight: None,
                source_volume: Some(rounded(mesh_properties(&stone).volume, 6)),
            })
        })
        // In order, so that the first stone at fault is the one named whatever the threads.
        .collect::<Vec<_>>()
        .into_iter()
        .collect()
}

/// The definition of a bundled material as committed and embedded ([`super::bundled_json`]):
/// [`bundled_material_with`]'s output for the default [`BundleOptions`], read without the
/// seconds its power crusts take.
pub fn bundled_material(m: BundledMaterial) -> MaterialDefinition {
    serde_json::from_str(&super::bundled_json(m))
        .expect("the embedded bundled materials parse (tests/suite/bundled_materials.rs)")
}

/// The definition of a bundled material, its templates made with `options`, or why they
/// cannot be (the flag at fault named).
pub fn bundled_material_with(
    m: BundledMaterial,
    options: &BundleOptions,
) -> Result<MaterialDefinition, String> {
    let s = spec(m);
    let mut rng = ChaCha8Rng::seed_from_u64(s.seed);
    let d60 = s.cu * s.d10;
    let d30 = (s.cc * s.cu).sqrt() * s.d10;
    let grading = [
        (0.8 * s.d10, 0.0),
        (s.d10, 10.0),
        (d30, 30.0),
        (s.d50, 50.0),
        (d60, 60.0),
        (1.1 * d60, 90.0),
        (1.25 * d60, 100.0),
    ]
    .iter()
    .map(|&(size, passing)| SievePoint {
        size_mm: rounded(size, 4),
        passing_pct: passing,
    })
    .collect();
    let shapes = stratified_shapes(&FRAGMENT_SHAPES, options.templates, s.seed);
    let clumps = stone_templates(&shapes, s.roundness, s.edges, 1000 * s.seed, options)?;
    // The illustrative deposit angles these materials once carried are still drawn, so that
    // the pendulum records after them, and with them the contact e each twin was simulated
    // with, stay bit for bit.
    for _ in 0..2 {
        for _ in 0..8 {
            rng.random_range(-2.5..2.5);
        }
        for _ in 0..8 {
            rng.random_range(-1.5..1.5);
        }
    }
    let twin: TwinFile = serde_json::from_str(super::bundled_twin_json(m))
        .expect("the committed twin records parse (tests/suite/bundled_materials.rs)");
    let deposit = twin
        .tests
        .iter()
        .map(|test| DepositTest {
            alpha1_deg: test.alpha1_deg.iter().map(|&a| rounded(a, 4)).collect(),
            alpha2_deg: test.alpha2_deg.iter().map(|&a| rounded(a, 4)).collect(),
        })
        .collect();
    let deposit_note = format!(
        "The deposit records are a twin experiment: {} tests simulated by repose at \
         phi_mu = {} deg (seeds {}; fidelity and engine in \
         examples/materials/twin/{}.json), so a calibration against them should find \
         {} deg; the pendulum records are illustrative, not the lab's measurements.",
        twin.tests.len(),
        twin.friction_deg,
        twin.tests
            .iter()
            .map(|test| test.seed.to_string())
            .collect::<Vec<_>>()
            .join(", "),
        s.file,
        twin.friction_deg
    );
    let mut pendulum: Vec<PendulumRecord> = (0..20)
        .map(|_| {
            let ma = rng.random_range(0.02..0.06);
            let mb = rng.random_range(0.02..0.06);
            let va = rng.random_range(0.4..1.0);
            let e: f64 = (0.9 + rng.random_range(-0.04..0.04f64)).min(1.0);
            let va2 = (ma - e * mb) * va / (ma + mb);
            let vb2 = ma * (1.0 + e) * va / (ma + mb);
            let noise = |v: f64, rng: &mut ChaCha8Rng| v * (1.0 + rng.random_range(-0.004..0.004));
            PendulumRecord {
                m_a_kg: rounded(ma, 4),
                m_b_kg: rounded(mb, 4),
                v_a_before_m_s: rounded(va, 4),
                v_b_before_m_s: 0.0,
                v_a_after_m_s: rounded(noise(va2, &mut rng), 4),
                v_b_after_m_s: rounded(noise(vb2, &mut rng), 4),
            }
        })
        .collect();
    // Two records of impacts that left the pendulum plane: momentum is not conserved.
    pendulum.push(PendulumRecord {
        m_a_kg: 0.041,
        m_b_kg: 0.038,
        v_a_before_m_s: 0.8,
        v_b_before_m_s: 0.0,
        v_a_after_m_s: 0.02,
        v_b_after_m_s: 0.55,
    });
    pendulum.push(PendulumRecord {
        m_a_kg: 0.035,
        m_b_kg: 0.05,
        v_a_before_m_s: 0.6,
        v_b_before_m_s: 0.0,
        v_a_after_m_s: -0.2,
        v_b_after_m_s: 0.6,
    });
    Ok(MaterialDefinition {
        schema_version: SCHEMA_VERSION,
        name: s.name.to_string(),
        note: Some(format!(
            "Bundled example after Zarattini & Gabrieli, Table 1 ({} edges): d50 {} mm, Cu {}, \
             Cc {}. Generated by `repose material bundle`: {} stones ({} edges, Zingg ratios \
             from {}) clumped by the power crust into {} spheres each. {deposit_note}",
            s.edges,
            s.d50,
            s.cu,
            s.cc,
            options.templates,
            s.edges,
            FRAGMENT_SHAPES.source,
            options.spheres
        )),
        density_kg_m3: 2650.0,
        youngs_pa: 5.0e10,
        poisson: 0.25,
        wall: WallProperties::default(),
        grading,
        clumps,
        deposit,
        restitution: RestitutionData {
            pendulum,
            values: Vec::new(),
            contact_e: None,
        },
        test: TestGeometry {
            cylinder_diameter_mm: 144.0,
            plate_diameter_mm: s.plate_mm,
            fill_mass_kg: s.fill_kg,
            friction_range_deg: [10.0, 45.0],
            alpha1_window_mm: None,
        },
    })
}
