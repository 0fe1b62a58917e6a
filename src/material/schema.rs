//! The material definition a lab submits (JSON, versioned by `schema_version`).
//!
//! Units are in the field names: lengths of sieves and test geometry in mm (as a lab reports
//! them), angles in degrees, everything else SI. Clump templates are shapes only, in any
//! consistent unit: they are scaled to size when particles are made.

use serde::{Deserialize, Serialize};

/// The schema version this build reads.
pub const SCHEMA_VERSION: u32 = 1;

/// A material as submitted. Unknown fields are found, all at once, before deserialisation
/// (see `unknown_fields`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialDefinition {
    /// Version of the material format (see `schemas/material.schema.json`).
    pub schema_version: u32,
    /// The material's name.
    pub name: String,
    /// Free text, for example where the data come from.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
    /// Solid density of the grains [kg/m^3].
    pub density_kg_m3: f64,
    /// Young's modulus of the grains \[Pa\].
    pub youngs_pa: f64,
    /// Poisson's ratio of the grains [-].
    pub poisson: f64,
    /// Properties of the test's walls (cylinder and plate).
    #[serde(default)]
    pub wall: WallProperties,
    /// Grading curve: sieve apertures with cumulative percent passing by mass.
    pub grading: Vec<SievePoint>,
    /// Grain shapes: one or more clump templates.
    pub clumps: Vec<ClumpShape>,
    /// Deposit angles measured in the lab, one entry per test.
    #[serde(default)]
    pub deposit: Vec<DepositTest>,
    /// Restitution: pendulum records, or measured values.
    #[serde(default)]
    pub restitution: RestitutionData,
    /// Geometry of the cylinder-lift test and the friction range to search.
    #[serde(default)]
    pub test: TestGeometry,
}

/// Elastic and frictional properties of the walls.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallProperties {
    /// Young's modulus \[Pa\]; default 2.1e11 (steel).
    #[serde(default = "default_wall_youngs")]
    pub youngs_pa: f64,
    /// Poisson's ratio; default 0.3 (steel).
    #[serde(default = "default_wall_poisson")]
    pub poisson: f64,
    /// Grain-wall friction angle \[deg\]; default 20 (gravel on steel).
    #[serde(default = "default_wall_friction")]
    pub friction_deg: f64,
    /// Grain-plate friction angle \[deg\], the surface the deposit forms on, when it differs
    /// from the cylinder's (a roughened or glued-grain plate); default `friction_deg`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plate_friction_deg: Option<f64>,
}

impl WallProperties {
    /// The plate's friction angle \[deg\].
    pub fn plate_friction_deg(&self) -> f64 {
        self.plate_friction_deg.unwrap_or(self.friction_deg)
    }
}

fn default_wall_youngs() -> f64 {
    2.1e11
}
fn default_wall_poisson() -> f64 {
    0.3
}
fn default_wall_friction() -> f64 {
    20.0
}

impl Default for WallProperties {
    fn default() -> Self {
        Self {
            youngs_pa: default_wall_youngs(),
            poisson: default_wall_poisson(),
            friction_deg: default_wall_friction(),
            plate_friction_deg: None,
        }
    }
}

/// One sieve of the grading curve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SievePoint {
    /// Square aperture \[mm\].
    pub size_mm: f64,
    /// Cumulative percent passing by mass [%].
    pub passing_pct: f64,
}

/// A clump template: spheres `[x, y, z, r]` in any consistent unit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClumpShape {
    /// The shape's name.
    pub name: String,
    /// Its spheres as centre and radius `[x, y, z, r]`.
    pub spheres: Vec<[f64; 4]>,
    /// Share of grains of this shape (by number); default 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub weight: Option<f64>,
    /// Volume of the solid the clump was made from (a scanned or generated mesh), in the
    /// spheres' unit cubed; `repose material check` reports the clump's volume error against it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub source_volume: Option<f64>,
}

impl ClumpShape {
    /// The spheres as the engine takes them.
    pub fn engine_spheres(&self) -> Vec<crate::dem::Sphere> {
        self.spheres
            .iter()
            .map(|s| crate::dem::Sphere {
                centre: nalgebra::Vector3::new(s[0], s[1], s[2]),
                radius: s[3],
            })
            .collect()
    }
}

/// One lab deposit test: alpha1 and alpha2 from each observation direction \[deg\].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DepositTest {
    /// alpha1 seen from each direction \[deg\].
    pub alpha1_deg: Vec<f64>,
    /// alpha2 seen from each direction \[deg\].
    pub alpha2_deg: Vec<f64>,
}

/// Restitution data.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RestitutionData {
    /// Double-pendulum records (Hlosta et al. 2018).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub pendulum: Vec<PendulumRecord>,
    /// Coefficients measured by other means.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub values: Vec<f64>,
    /// The contact law's e the deposit tests simulate with, when it was calibrated to the
    /// pendulum (`repose pendulum --calibrate-e`, BENCHMARKS.md 11.1) [-], in (0, 1]. Without
    /// it they take the mean of the records and values, as the paper does
    /// ([`crate::material::Material::contact_restitution`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contact_e: Option<f64>,
}

/// One double-pendulum impact: masses \[kg\] and velocities along the line of impact [m/s],
/// before (`_before`) and after (`_after`); grain A strikes grain B.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PendulumRecord {
    /// Mass of grain A, the striker \[kg\].
    pub m_a_kg: f64,
    /// Mass of grain B, the struck grain \[kg\].
    pub m_b_kg: f64,
    /// A's velocity before the impact [m/s].
    pub v_a_before_m_s: f64,
    /// B's velocity before the impact [m/s].
    pub v_b_before_m_s: f64,
    /// A's velocity after the impact [m/s].
    pub v_a_after_m_s: f64,
    /// B's velocity after the impact [m/s].
    pub v_b_after_m_s: f64,
}

/// The cylinder-lift test (paper section 3.1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TestGeometry {
    /// Inner diameter of the cylinder \[mm\]; default 144.
    #[serde(default = "default_cylinder")]
    pub cylinder_diameter_mm: f64,
    /// Diameter of the base plate \[mm\]; default 206.
    #[serde(default = "default_plate")]
    pub plate_diameter_mm: f64,
    /// Mass of material filled in \[kg\]; default 8.
    #[serde(default = "default_fill")]
    pub fill_mass_kg: f64,
    /// Range of contact friction angles to search \[deg\]; default [10, 45].
    #[serde(default = "default_friction_range")]
    pub friction_range_deg: [f64; 2],
    /// The lab's protocol for alpha1: the length of flank \[mm\], measured along the plate, over
    /// which the steepest line is fitted, applied alike to every simulated deposit; default
    /// none, 4 d50 (`deposit::DEFAULT_WINDOW_GRAINS`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha1_window_mm: Option<f64>,
}

fn default_cylinder() -> f64 {
    144.0
}
fn default_plate() -> f64 {
    206.0
}
fn default_fill() -> f64 {
    8.0
}
fn default_friction_range() -> [f64; 2] {
    [10.0, 45.0]
}

impl Default for TestGeometry {
    fn default() -> Self {
        Self {
            cylinder_diameter_mm: default_cylinder(),
            plate_diameter_mm: default_plate(),
            fill_mass_kg: default_fill(),
            friction_range_deg: default_friction_range(),
            alpha1_window_mm: None,
        }
    }
}

const TOP: &[&str] = &[
    "schema_version",
    "name",
    "note",
    "density_kg_m3",
    "youngs_pa",
    "poisson",
    "wall",
    "grading",
    "clumps",
    "deposit",
    "restitution",
    "test",
];
const WALL: &[&str] = &["youngs_pa", "poisson", "friction_deg", "plate_friction_deg"];
const SIEVE: &[&str] = &["size_mm", "passing_pct"];
const CLUMP: &[&str] = &["name", "spheres", "weight", "source_volume"];
const DEPOSIT: &[&str] = &["alpha1_deg", "alpha2_deg"];
const RESTITUTION: &[&str] = &["pendulum", "values", "contact_e"];
const PENDULUM: &[&str] = &[
    "m_a_kg",
    "m_b_kg",
    "v_a_before_m_s",
    "v_b_before_m_s",
    "v_a_after_m_s",
    "v_b_after_m_s",
];
const TEST: &[&str] = &[
    "cylinder_diameter_mm",
    "plate_diameter_mm",
    "fill_mass_kg",
    "friction_range_deg",
    "alpha1_window_mm",
];

/// Removes from `v` every field the schema does not know, at any depth, and returns their
/// JSON paths, so that all of them are reported at once.
pub fn unknown_fields(v: &mut serde_json::Value) -> Vec<String> {
    fn strip(v: &mut serde_json::Value, known: &[&str], path: &str, out: &mut Vec<String>) {
        if let Some(map) = v.as_object_mut() {
            let unknown: Vec<String> = map
                .keys()
                .filter(|k| !known.contains(&k.as_str()))
                .cloned()
                .collect();
            for k in unknown {
                map.remove(&k);
                out.push(if path.is_empty() {
                    k
                } else {
                    format!("{path}.{k}")
                });
            }
        }
    }
    fn each(v: &mut serde_json::Value, known: &[&str], path: &str, out: &mut Vec<String>) {
        if let Some(items) = v.as_array_mut() {
            for (i, item) in items.iter_mut().enumerate() {
                strip(item, known, &format!("{path}[{i}]"), out);
            }
        }
    }
    let mut out = Vec::new();
    strip(v, TOP, "", &mut out);
    if let Some(map) = v.as_object_mut() {
        for (key, child) in map.iter_mut() {
            match key.as_str() {
                "wall" => strip(child, WALL, "wall", &mut out),
                "grading" => each(child, SIEVE, "grading", &mut out),
                "clumps" => each(child, CLUMP, "clumps", &mut out),
                "deposit" => each(child, DEPOSIT, "deposit", &mut out),
                "test" => strip(child, TEST, "test", &mut out),
                "restitution" => {
                    strip(child, RESTITUTION, "restitution", &mut out);
                    if let Some(p) = child.get_mut("pendulum") {
                        each(p, PENDULUM, "restitution.pendulum", &mut out);
                    }
                }
                _ => {}
            }
        }
    }
    out
}
