//! Parsing and validation of a material definition: every problem at once, each with the JSON
//! path of the field and a reason a lab technician understands.

use serde::Serialize;

use super::schema::{MaterialDefinition, SCHEMA_VERSION, unknown_fields};
use super::shape::is_connected;

/// One problem of a material definition.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct ValidationError {
    /// JSON path of the field, for example `grading[2].passing_pct`.
    pub path: String,
    /// What is wrong, in words.
    pub message: String,
}

fn error(path: impl Into<String>, message: impl Into<String>) -> ValidationError {
    ValidationError {
        path: path.into(),
        message: message.into(),
    }
}

/// Parses JSON text. Every unknown field, at any depth, is reported; a syntax or type error is
/// reported with its path (after the unknown fields), since the rest cannot be read reliably;
/// otherwise every semantic problem is reported too.
pub fn parse(text: &str) -> Result<MaterialDefinition, Vec<ValidationError>> {
    let mut value: serde_json::Value =
        serde_json::from_str(text).map_err(|e| vec![error("", e.to_string())])?;
    let mut errors: Vec<ValidationError> = unknown_fields(&mut value)
        .into_iter()
        .map(|path| error(path, "unknown field"))
        .collect();
    let material: MaterialDefinition = serde_path_to_error::deserialize(value).map_err(|e| {
        let path = e.path().to_string();
        let path = if path == "." { String::new() } else { path };
        let mut all = errors.clone();
        all.push(error(path, e.inner().to_string()));
        all
    })?;
    errors.extend(validate(&material));
    if errors.is_empty() {
        Ok(material)
    } else {
        Err(errors)
    }
}

/// Every problem of a parsed definition.
pub fn validate(m: &MaterialDefinition) -> Vec<ValidationError> {
    let mut e = Vec::new();
    if m.schema_version != SCHEMA_VERSION {
        e.push(error(
            "schema_version",
            format!(
                "this version of repose reads schema {SCHEMA_VERSION}, got {}",
                m.schema_version
            ),
        ));
    }
    if m.name.trim().is_empty() {
        e.push(error("name", "must not be empty"));
    }
    positive(
        &mut e,
        "density_kg_m3",
        m.density_kg_m3,
        "a density in kg/m^3",
    );
    positive(&mut e, "youngs_pa", m.youngs_pa, "a Young's modulus in Pa");
    poisson(&mut e, "poisson", m.poisson);
    positive(
        &mut e,
        "wall.youngs_pa",
        m.wall.youngs_pa,
        "a Young's modulus in Pa",
    );
    poisson(&mut e, "wall.poisson", m.wall.poisson);
    for (path, angle) in [
        ("wall.friction_deg", Some(m.wall.friction_deg)),
        ("wall.plate_friction_deg", m.wall.plate_friction_deg),
    ] {
        if let Some(a) = angle
            && !(a.is_finite() && (0.0..90.0).contains(&a))
        {
            e.push(error(path, "must be an angle in [0, 90) degrees"));
        }
    }
    grading(&mut e, m);
    clumps(&mut e, m);
    for (t, test) in m.deposit.iter().enumerate() {
        for (name, values) in [
            ("alpha1_deg", &test.alpha1_deg),
            ("alpha2_deg", &test.alpha2_deg),
        ] {
            if values.is_empty() {
                e.push(error(
                    format!("deposit[{t}].{name}"),
                    "needs at least one observation",
                ));
            }
            for (k, &a) in values.iter().enumerate() {
                if !(a.is_finite() && a > 0.0 && a < 90.0) {
                    e.push(error(
                        format!("deposit[{t}].{name}[{k}]"),
                        format!(
                            "an angle against the horizontal must lie in (0, 90) degrees, got {a}"
                        ),
                    ));
                }
            }
        }
    }
    restitution(&mut e, m);
    test_geometry(&mut e, m);
    e
}

fn positive(e: &mut Vec<ValidationError>, path: &str, v: f64, what: &str) {
    if !(v.is_finite() && v > 0.0) {
        e.push(error(
            path,
            format!("must be {what} greater than 0, got {v}"),
        ));
    }
}

fn poisson(e: &mut Vec<ValidationError>, path: &str, v: f64) {
    if !(v.is_finite() && v > -1.0 && v < 0.5) {
        e.push(error(
            path,
            format!("a Poisson's ratio must lie in (-1, 0.5), got {v}"),
        ));
    }
}

fn grading(e: &mut Vec<ValidationError>, m: &MaterialDefinition) {
    let g = &m.grading;
    if g.len() < 2 {
        e.push(error("grading", "needs at least two sieves"));
        return;
    }
    let mut ok = true;
    for (k, p) in g.iter().enumerate() {
        let (lo, hi) = SIEVE_RANGE_MM;
        if !(lo..=hi).contains(&p.size_mm) {
            e.push(error(
                format!("grading[{k}].size_mm"),
                format!(
                    "a sieve aperture must lie in [{lo}, {hi}] mm, got {}",
                    p.size_mm
                ),
            ));
            ok = false;
        }
        if !(p.passing_pct.is_finite() && (0.0..=100.0).contains(&p.passing_pct)) {
            e.push(error(
                format!("grading[{k}].passing_pct"),
                "percent passing must lie in [0, 100]",
            ));
            ok = false;
        }
        if k > 0 && ok {
            let q = &g[k - 1];
            if p.size_mm <= q.size_mm {
                e.push(error(
                    format!("grading[{k}].size_mm"),
                    format!(
                        "sieves must be listed from fine to coarse: {} mm follows {} mm",
                        p.size_mm, q.size_mm
                    ),
                ));
                ok = false;
            } else if p.passing_pct < q.passing_pct {
                e.push(error(
                    format!("grading[{k}].passing_pct"),
                    format!(
                        "percent passing cannot fall on a coarser sieve: {}% at {} mm after {}% at {} mm",
                        p.passing_pct, p.size_mm, q.passing_pct, q.size_mm
                    ),
                ));
                ok = false;
            }
        }
    }
    if ok {
        let (lo, hi) = (g[0].passing_pct, g[g.len() - 1].passing_pct);
        if lo > 10.0 {
            e.push(error(
                "grading",
                format!(
                    "the curve never reaches 10% passing (finest sieve: {lo}%), so d10 is undefined"
                ),
            ));
        }
        if hi < 60.0 {
            e.push(error("grading", format!("the curve never reaches 60% passing (coarsest sieve: {hi}%), so d60 is undefined")));
        }
    }
}

/// Most clump templates a material may have, and most spheres per template: the check's
/// connectivity test is quadratic in a template's spheres, and the paper's clumps have tens.
pub const MAX_TEMPLATES: usize = 1000;
pub const MAX_SPHERES_PER_TEMPLATE: usize = 256;

/// Largest fill mass \[kg\] (the paper's tests hold about 8 kg) and the range of sieve apertures
/// \[mm\] (gravels and sands: 0.01 mm to 1 m).
pub const MAX_FILL_MASS_KG: f64 = 1000.0;
pub const SIEVE_RANGE_MM: (f64, f64) = (0.01, 1000.0);

fn clumps(e: &mut Vec<ValidationError>, m: &MaterialDefinition) {
    if m.clumps.is_empty() {
        e.push(error("clumps", "needs at least one clump template"));
    }
    if m.clumps.len() > MAX_TEMPLATES {
        e.push(error(
            "clumps",
            format!(
                "at most {MAX_TEMPLATES} clump templates, got {}",
                m.clumps.len()
            ),
        ));
        return;
    }
    for (c, clump) in m.clumps.iter().enumerate() {
        if clump.spheres.is_empty() {
            e.push(error(
                format!("clumps[{c}].spheres"),
                "a template needs at least one sphere",
            ));
            continue;
        }
        if clump.spheres.len() > MAX_SPHERES_PER_TEMPLATE {
            e.push(error(
                format!("clumps[{c}].spheres"),
                format!(
                    "at most {MAX_SPHERES_PER_TEMPLATE} spheres per template, got {}",
                    clump.spheres.len()
                ),
            ));
            continue;
        }
        let mut ok = true;
        for (k, s) in clump.spheres.iter().enumerate() {
            if !s.iter().all(|v| v.is_finite()) {
                e.push(error(
                    format!("clumps[{c}].spheres[{k}]"),
                    "coordinates and radius must be numbers",
                ));
                ok = false;
            } else if s[3] <= 0.0 {
                e.push(error(
                    format!("clumps[{c}].spheres[{k}]"),
                    format!("radius (4th value) must be positive, got {}", s[3]),
                ));
                ok = false;
            }
        }
        if ok && !is_connected(&clump.engine_spheres()) {
            e.push(error(
                format!("clumps[{c}].spheres"),
                "the spheres do not form one body: some do not touch or overlap the rest",
            ));
        }
        if let Some(w) = clump.weight
            && !(w.is_finite() && w > 0.0)
        {
            e.push(error(
                format!("clumps[{c}].weight"),
                "a share of grains must be positive",
            ));
        }
        if let Some(v) = clump.source_volume
            && !(v.is_finite() && v > 0.0)
        {
            e.push(error(
                format!("clumps[{c}].source_volume"),
                "a solid's volume must be positive (in the spheres' unit cubed)",
            ));
        }
    }
}

fn restitution(e: &mut Vec<ValidationError>, m: &MaterialDefinition) {
    let r = &m.restitution;
    if r.pendulum.is_empty() && r.values.is_empty() {
        e.push(error(
            "restitution",
            "give pendulum records or measured values",
        ));
    }
    for (k, p) in r.pendulum.iter().enumerate() {
        for (name, v) in [("m_a_kg", p.m_a_kg), ("m_b_kg", p.m_b_kg)] {
            if !(v.is_finite() && v > 0.0) {
                e.push(error(
                    format!("restitution.pendulum[{k}].{name}"),
                    "a mass must be positive",
                ));
            }
        }
        for (name, v) in [
            ("v_a_before_m_s", p.v_a_before_m_s),
            ("v_b_before_m_s", p.v_b_before_m_s),
            ("v_a_after_m_s", p.v_a_after_m_s),
            ("v_b_after_m_s", p.v_b_after_m_s),
        ] {
            if !v.is_finite() {
                e.push(error(
                    format!("restitution.pendulum[{k}].{name}"),
                    "must be a number",
                ));
            }
        }
        if p.v_a_before_m_s.is_finite() && p.v_a_before_m_s == p.v_b_before_m_s {
            e.push(error(
                format!("restitution.pendulum[{k}]"),
                "the grains do not approach each other (equal velocities before)",
            ));
        }
    }
    for (k, &v) in r.values.iter().enumerate() {
        if !(v.is_finite() && (0.0..=1.0).contains(&v)) {
            e.push(error(
                format!("restitution.values[{k}]"),
                format!("a restitution coefficient must lie in [0, 1], got {v}"),
            ));
        }
    }
    if let Some(v) = r.contact_e
        && !(v.is_finite() && v > 0.0 && v <= 1.0)
    {
        e.push(error(
            "restitution.contact_e",
            format!("the contact law's e must lie in (0, 1], got {v}"),
        ));
    }
}

fn test_geometry(e: &mut Vec<ValidationError>, m: &MaterialDefinition) {
    let t = &m.test;
    positive(
        e,
        "test.cylinder_diameter_mm",
        t.cylinder_diameter_mm,
        "a diameter in mm",
    );
    positive(
        e,
        "test.plate_diameter_mm",
        t.plate_diameter_mm,
        "a diameter in mm",
    );
    positive(e, "test.fill_mass_kg", t.fill_mass_kg, "a mass in kg");
    if t.fill_mass_kg > MAX_FILL_MASS_KG {
        e.push(error(
            "test.fill_mass_kg",
            format!(
                "at most {MAX_FILL_MASS_KG} kg (the paper's tests hold about 8 kg), got {}",
                t.fill_mass_kg
            ),
        ));
    }
    if t.plate_diameter_mm.is_finite() && t.plate_diameter_mm <= t.cylinder_diameter_mm {
        e.push(error(
            "test.plate_diameter_mm",
            "the base plate must be wider than the cylinder",
        ));
    }
    if let Some(w) = t.alpha1_window_mm {
        let flank = 0.5 * t.plate_diameter_mm;
        if !(w.is_finite() && w > 0.0 && w <= flank) {
            e.push(error(
                "test.alpha1_window_mm",
                format!(
                    "a length of flank in mm, positive and at most the plate's radius \
                     ({flank} mm), got {w}"
                ),
            ));
        }
    }
    let [lo, hi] = t.friction_range_deg;
    if !(lo.is_finite() && hi.is_finite() && 0.0 < lo && lo < hi && hi < 90.0) {
        e.push(error(
            "test.friction_range_deg",
            format!("needs 0 < low < high < 90 degrees, got [{lo}, {hi}]"),
        ));
    }
}
