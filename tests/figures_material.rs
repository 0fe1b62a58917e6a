//! The material figures drawn from bundled M2 (the paper's Figures 2 and 5), checked for their
//! content: axes with their units, a legend entry for every mark and line, one point per lab
//! sieve, one box, the rejected records listed. Cross-check tier for the numbers written on
//! them: the d10, d30 and d60 labels against the material report's.

use repose::figures::{grading_svg, restitution_svg};
use repose::material::{BundledMaterial, bundled_json, check};

fn m2() -> repose::material::Material {
    check(&bundled_json(BundledMaterial::M2)).1.expect("M2 is valid")
}

fn count(svg: &str, needle: &str) -> usize {
    svg.matches(needle).count()
}

/// Writes the figure under `REPOSE_FIGURES_DIR` when set, to look at.
fn keep(name: &str, svg: &str) {
    if let Ok(dir) = std::env::var("REPOSE_FIGURES_DIR") {
        std::fs::write(std::path::Path::new(&dir).join(name), svg).expect("write the figure");
    }
}

#[test]
fn grading_figure_has_both_curves_the_sieves_and_the_marks() {
    let m = m2();
    let population = m.population(m.definition.test.fill_mass_kg, 1);
    let svg = grading_svg("M2", &m.grading, Some(&population)).expect("drawn");
    keep("grading.svg", &svg);
    for text in [
        "sieve size [mm]",
        "passing by mass [%]",
        &format!("lab, {} sieves", m.grading.points().len()),
        &format!("numerical, seed 1 ({} grains", population.grains.len()),
        "lab d10, d30, d60",
    ] {
        assert!(svg.contains(text), "no {text:?} on the figure");
    }
    let summary = m.grading.summary().expect("M2 reaches 60%");
    for (pct, d) in [(10, summary.d10_mm), (30, summary.d30_mm), (60, summary.d60_mm)] {
        let label = format!("d{pct} = {d:.1} mm");
        assert_eq!(count(&svg, &label), 1, "{label} once");
    }
    // One filled marker per lab sieve; the legend's entries are lines.
    assert_eq!(count(&svg, "<circle"), m.grading.points().len());
    // Tick labels on the log axis: the sizes of a gravel's range written.
    for tick in ["8", "10", "15", "20"] {
        assert!(svg.contains(&format!("\n{tick}\n")), "no size tick {tick}");
    }
}

#[test]
fn restitution_figure_has_one_box_every_value_and_the_rejected_records() {
    let m = m2();
    let report = m.report().restitution.expect("M2 has pendulum records");
    let svg = restitution_svg("M2", &report).expect("drawn");
    keep("restitution.svg", &svg);
    let summary = report.summary.expect("accepted values");
    let rejected = report.records.iter().filter(|r| !r.accepted).count();
    assert!(rejected > 0, "M2's bundled records include rejected ones");
    for text in [
        "e [-]",
        &format!("accepted, n = {}", summary.n),
        "each accepted coefficient",
        "box: quartiles, thick line: median, whiskers: min and max",
        "dot and bar: mean +/- standard error",
        &format!("rejected records ({rejected}):"),
        "momentum not conserved",
    ] {
        assert!(svg.contains(text), "no {text:?} on the figure");
    }
    for k in report
        .records
        .iter()
        .enumerate()
        .filter(|(_, r)| !r.accepted)
        .map(|(i, _)| i + 1)
    {
        assert!(svg.contains(&format!("record {k}:")), "rejected record {k} listed");
    }
    // Every accepted value as a point, the mean's dot, and the two legend markers.
    assert_eq!(count(&svg, "<circle"), summary.n + 3);
}
