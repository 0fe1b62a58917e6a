//! Human-readable tables (`--table`) of the material reports.

use std::fmt::Write;

use crate::material::{CheckReport, Population, Summary};

fn summary_row(out: &mut String, name: &str, s: &Option<Summary>) {
    match s {
        Some(s) => {
            let _ = writeln!(
                out,
                "  {name:<12} n {:>3}  mean {:>7.3}  std {:>6.3}  min {:>7.3}  q1 {:>7.3}  median {:>7.3}  q3 {:>7.3}  max {:>7.3}",
                s.n, s.mean, s.std, s.min, s.q1, s.median, s.q3, s.max
            );
        }
        None => {
            let _ = writeln!(out, "  {name:<12} no data");
        }
    }
}

/// The check report as a table.
pub fn check(r: &CheckReport) -> String {
    let mut out = String::new();
    if !r.valid {
        let _ = writeln!(out, "INVALID: {} problem(s)", r.errors.len());
        for e in &r.errors {
            let _ = writeln!(out, "  {:<40} {}", e.path, e.message);
        }
        return out;
    }
    let _ = writeln!(out, "material: {}", r.name.as_deref().unwrap_or(""));
    if let Some(g) = &r.grading {
        let _ = writeln!(
            out,
            "grading: d10 {:.3} mm  d30 {:.3} mm  d50 {:.3} mm  d60 {:.3} mm  Cu {:.3}  Cc {:.3}  {} ({})",
            g.d10_mm, g.d30_mm, g.d50_mm, g.d60_mm, g.cu, g.cc, g.uscs, g.gradation
        );
    }
    if let Some(rs) = &r.restitution {
        let accepted = rs.records.iter().filter(|x| x.accepted).count();
        let _ = writeln!(
            out,
            "restitution: {} pendulum records, {} accepted",
            rs.records.len(),
            accepted
        );
        for (k, rec) in rs.records.iter().enumerate().filter(|(_, x)| !x.accepted) {
            let _ = writeln!(out, "  record {k} rejected: {}", rec.flags.join("; "));
        }
        summary_row(&mut out, "e", &rs.summary);
    }
    if let Some(d) = &r.deposit {
        let _ = writeln!(out, "deposit angles [deg]:");
        summary_row(&mut out, "alpha1", &d.alpha1_deg);
        summary_row(&mut out, "alpha2", &d.alpha2_deg);
    }
    let _ = writeln!(out, "templates:");
    for t in &r.templates {
        let against_mesh = t
            .volume_error
            .map_or(String::new(), |v| format!("  vs mesh {:+.1}%", 100.0 * v));
        let _ = writeln!(
            out,
            "  {:<12} {:>3} spheres  V/size^3 {:.4}  d_eq/size {:.4}  integration {:.1e}  \
             I/L {:.2}  S/I {:.2}  sphericity {:.2}{against_mesh}",
            t.name,
            t.spheres,
            t.volume_per_sieve_size_cubed,
            t.equivalent_diameter_per_sieve_size,
            t.volume_error_estimate,
            t.elongation,
            t.flatness,
            t.sphericity
        );
    }
    out
}

/// The population's grading against the target, as a table (the paper's Figure 2).
pub fn population(p: &Population) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "seed {}: {} grains, {:.3} kg",
        p.seed,
        p.grains.len(),
        p.total_mass_kg
    );
    let _ = writeln!(
        out,
        "{:>10} {:>10} {:>10} {:>8}",
        "sieve mm", "target %", "numeric %", "diff"
    );
    for c in &p.curve {
        let _ = writeln!(
            out,
            "{:>10.3} {:>10.2} {:>10.2} {:>8.2}",
            c.size_mm,
            c.target_pct,
            c.numerical_pct,
            c.numerical_pct - c.target_pct
        );
    }
    let _ = writeln!(
        out,
        "max deviation {:.2} percentage points",
        p.max_deviation_pct
    );
    if let Some(e) = &p.relative_errors {
        let _ = writeln!(
            out,
            "relative errors: d10 {:+.2e}  d50 {:+.2e}  d60 {:+.2e}  Cu {:+.2e}  Cc {:+.2e}",
            e.d10, e.d50, e.d60, e.cu, e.cc
        );
    }
    out
}
