//! Grading curves: characteristic diameters, uniformity and curvature coefficients, and the
//! USCS gradation (ASTM D2487).

use serde::Serialize;

use super::schema::SievePoint;

/// Derived grading quantities.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GradingSummary {
    /// Sieve size passed by 10% of the mass \[mm\].
    pub d10_mm: f64,
    /// Sieve size passed by 30% of the mass \[mm\].
    pub d30_mm: f64,
    /// Sieve size passed by 50% of the mass (the median size) \[mm\].
    pub d50_mm: f64,
    /// Sieve size passed by 60% of the mass \[mm\].
    pub d60_mm: f64,
    /// Uniformity coefficient Cu = d60 / d10.
    pub cu: f64,
    /// Coefficient of curvature Cc = d30^2 / (d10 d60).
    pub cc: f64,
    /// USCS group symbol of a clean soil (GW, GP, SW, SP).
    pub uscs: &'static str,
    /// The gradation in words.
    pub gradation: &'static str,
}

/// A validated grading curve: sizes strictly increasing, passing nondecreasing.
#[derive(Debug, Clone, PartialEq)]
pub struct Grading {
    points: Vec<SievePoint>,
}

impl Grading {
    /// Wraps sieve points already validated (see `validate`), sorted by size.
    pub fn new(mut points: Vec<SievePoint>) -> Self {
        points.sort_by(|a, b| a.size_mm.total_cmp(&b.size_mm));
        Self { points }
    }

    /// The sieves.
    pub fn points(&self) -> &[SievePoint] {
        &self.points
    }

    /// The size \[mm\] at which `percent` passes, by log-linear interpolation between the two
    /// sieves around it; None when the curve never reaches it.
    pub fn diameter_at(&self, percent: f64) -> Option<f64> {
        let p = &self.points;
        for w in p.windows(2) {
            let (a, b) = (w[0], w[1]);
            if a.passing_pct <= percent && percent <= b.passing_pct && b.passing_pct > a.passing_pct
            {
                let t = (percent - a.passing_pct) / (b.passing_pct - a.passing_pct);
                return Some((a.size_mm.ln() + t * (b.size_mm.ln() - a.size_mm.ln())).exp());
            }
        }
        None
    }

    /// Percent passing at `size_mm`, by log-linear interpolation (0 below the finest sieve's
    /// curve start and 100 above the coarsest reaching 100).
    pub fn passing_at(&self, size_mm: f64) -> f64 {
        let p = &self.points;
        if size_mm <= p[0].size_mm {
            return p[0].passing_pct;
        }
        for w in p.windows(2) {
            let (a, b) = (w[0], w[1]);
            if size_mm <= b.size_mm {
                let t = (size_mm.ln() - a.size_mm.ln()) / (b.size_mm.ln() - a.size_mm.ln());
                return a.passing_pct + t * (b.passing_pct - a.passing_pct);
            }
        }
        p[p.len() - 1].passing_pct
    }

    /// d10, d30, d50, d60, Cu, Cc and the USCS gradation; None when the curve does not reach
    /// 10% or 60%.
    pub fn summary(&self) -> Option<GradingSummary> {
        let d10 = self.diameter_at(10.0)?;
        let d30 = self.diameter_at(30.0)?;
        let d50 = self.diameter_at(50.0)?;
        let d60 = self.diameter_at(60.0)?;
        let cu = d60 / d10;
        let cc = d30 * d30 / (d10 * d60);
        let (uscs, gradation) = uscs(d50, cu, cc);
        Some(GradingSummary {
            d10_mm: d10,
            d30_mm: d30,
            d50_mm: d50,
            d60_mm: d60,
            cu,
            cc,
            uscs,
            gradation,
        })
    }
}

/// USCS group of a clean coarse soil (ASTM D2487): gravel when more than half is retained on
/// the 4.75 mm sieve (d50 > 4.75 mm), well graded when Cu >= 4 (gravel) or 6 (sand) and
/// 1 <= Cc <= 3.
pub fn uscs(d50_mm: f64, cu: f64, cc: f64) -> (&'static str, &'static str) {
    let gravel = d50_mm > 4.75;
    let well = cu >= if gravel { 4.0 } else { 6.0 } && (1.0..=3.0).contains(&cc);
    match (gravel, well) {
        (true, true) => ("GW", "well graded gravel"),
        (true, false) => ("GP", "poorly graded gravel"),
        (false, true) => ("SW", "well graded sand"),
        (false, false) => ("SP", "poorly graded sand"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn curve(points: &[(f64, f64)]) -> Grading {
        Grading::new(
            points
                .iter()
                .map(|&(size_mm, passing_pct)| SievePoint {
                    size_mm,
                    passing_pct,
                })
                .collect(),
        )
    }

    /// Hand-computed: between (10 mm, 0%) and (20 mm, 100%), d50 = sqrt(10 * 20) = 14.142 mm
    /// and d10 = 10 * 2^0.1 = 10.718 mm.
    #[test]
    fn log_linear_interpolation() {
        let g = curve(&[(10.0, 0.0), (20.0, 100.0)]);
        assert!((g.diameter_at(50.0).unwrap() - 200f64.sqrt()).abs() < 1e-12);
        assert!((g.diameter_at(10.0).unwrap() - 10.0 * 2f64.powf(0.1)).abs() < 1e-12);
        assert!((g.passing_at(200f64.sqrt()) - 50.0).abs() < 1e-9);
        assert!(g.diameter_at(101.0).is_none());
    }

    /// Hand-computed Cu and Cc of a curve through d10 = 1, d30 = 2, d60 = 4 mm.
    #[test]
    fn cu_cc_and_uscs() {
        let g = curve(&[
            (0.5, 0.0),
            (1.0, 10.0),
            (2.0, 30.0),
            (3.0, 50.0),
            (4.0, 60.0),
            (8.0, 100.0),
        ]);
        let s = g.summary().unwrap();
        assert!((s.cu - 4.0).abs() < 1e-12 && (s.cc - 1.0).abs() < 1e-12);
        // d50 = 3 mm: sand; Cu = 4 < 6, so poorly graded.
        assert_eq!(s.uscs, "SP");
        assert_eq!(uscs(10.0, 4.0, 1.0), ("GW", "well graded gravel"));
        assert_eq!(uscs(10.0, 4.0, 0.9), ("GP", "poorly graded gravel"));
        assert_eq!(uscs(10.0, 1.5, 1.0).0, "GP");
        assert_eq!(uscs(1.0, 7.0, 2.0).0, "SW");
    }

    #[test]
    fn curve_not_reaching_ten_percent_has_no_summary() {
        let g = curve(&[(10.0, 20.0), (20.0, 100.0)]);
        assert!(g.summary().is_none());
    }
}
