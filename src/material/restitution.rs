//! Restitution from double-pendulum records (paper Eqs. 2-4; Hlosta et al. 2018).
//!
//! For each impact: e from the energy balance, E_diss = KE_before - KE_after and
//! E_diss = 1/2 m_A m_B / (m_A + m_B) v_rel^2 (1 - e^2), and e from the velocities,
//! e = (v_B+ - v_A+) / (v_A- - v_B-). A record is rejected when momentum is not conserved
//! (Eq. 2) within 5%, when the two estimates differ by more than 0.05, or when e is outside
//! [0, 1].

use serde::Serialize;

use super::schema::{PendulumRecord, RestitutionData};
use super::stats::Summary;

/// Relative momentum imbalance above which a record is rejected.
pub const MOMENTUM_TOLERANCE: f64 = 0.05;
/// Largest accepted difference between the energy and velocity estimates of e.
pub const ESTIMATE_TOLERANCE: f64 = 0.05;

/// What one pendulum record gives.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PendulumResult {
    /// e from the energy balance (Eqs. 3-4); NaN-free: None when energy was gained.
    pub e_energy: Option<f64>,
    /// e from the velocities.
    pub e_velocity: f64,
    /// |p_before - p_after| / |p_before|.
    pub momentum_imbalance: f64,
    /// No filter flagged the record (`flags` is empty): its e counts.
    pub accepted: bool,
    /// Why a record was rejected.
    pub flags: Vec<String>,
}

/// Evaluates one record.
pub fn evaluate(r: &PendulumRecord) -> PendulumResult {
    let (ma, mb) = (r.m_a_kg, r.m_b_kg);
    let p_before = ma * r.v_a_before_m_s + mb * r.v_b_before_m_s;
    let p_after = ma * r.v_a_after_m_s + mb * r.v_b_after_m_s;
    let momentum_imbalance = ((p_before - p_after) / p_before).abs();
    let ke = |va: f64, vb: f64| 0.5 * ma * va * va + 0.5 * mb * vb * vb;
    let dissipated = ke(r.v_a_before_m_s, r.v_b_before_m_s) - ke(r.v_a_after_m_s, r.v_b_after_m_s);
    let v_rel = r.v_a_before_m_s - r.v_b_before_m_s;
    let reduced = ma * mb / (ma + mb);
    let ratio = 1.0 - dissipated / (0.5 * reduced * v_rel * v_rel);
    let e_energy = (ratio >= 0.0).then(|| ratio.sqrt());
    let e_velocity = (r.v_b_after_m_s - r.v_a_after_m_s) / v_rel;
    let mut flags = Vec::new();
    if momentum_imbalance.is_nan() || momentum_imbalance > MOMENTUM_TOLERANCE {
        flags.push(format!(
            "momentum not conserved: imbalance {:.1}% (limit {:.0}%)",
            100.0 * momentum_imbalance,
            100.0 * MOMENTUM_TOLERANCE
        ));
    }
    match e_energy {
        None => flags.push("kinetic energy grew in the impact".to_string()),
        Some(e) => {
            if !(0.0..=1.0).contains(&e) {
                flags.push(format!(
                    "e = {e:.3} from the energy balance is outside [0, 1]"
                ));
            }
            if (e - e_velocity).abs() > ESTIMATE_TOLERANCE {
                flags.push(format!(
                    "estimates disagree: e = {e:.3} (energy) against {e_velocity:.3} (velocities)"
                ));
            }
        }
    }
    if !(0.0..=1.0).contains(&e_velocity) {
        flags.push(format!(
            "e = {e_velocity:.3} from the velocities is outside [0, 1]"
        ));
    }
    PendulumResult {
        e_energy,
        e_velocity,
        momentum_imbalance,
        accepted: flags.is_empty(),
        flags,
    }
}

/// All records evaluated, and the statistics of the accepted coefficients (from the energy
/// balance for pendulum records; as given for measured values).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RestitutionSummary {
    /// Every record, evaluated.
    pub records: Vec<PendulumResult>,
    /// Statistics of the accepted e; None when none was accepted.
    pub summary: Option<Summary>,
}

/// Evaluates the restitution data.
pub fn summarise(data: &RestitutionData) -> RestitutionSummary {
    let records: Vec<PendulumResult> = data.pendulum.iter().map(evaluate).collect();
    let mut accepted: Vec<f64> = records
        .iter()
        .filter(|r| r.accepted)
        .filter_map(|r| r.e_energy)
        .collect();
    accepted.extend(data.values.iter().copied());
    RestitutionSummary {
        summary: Summary::of(&accepted),
        records,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record(ma: f64, mb: f64, va: f64, vb: f64, va2: f64, vb2: f64) -> PendulumRecord {
        PendulumRecord {
            m_a_kg: ma,
            m_b_kg: mb,
            v_a_before_m_s: va,
            v_b_before_m_s: vb,
            v_a_after_m_s: va2,
            v_b_after_m_s: vb2,
        }
    }

    /// Equal masses, perfectly elastic: A stops, B leaves at A's speed; e = 1 both ways.
    #[test]
    fn perfectly_elastic() {
        let r = evaluate(&record(0.1, 0.1, 1.0, 0.0, 0.0, 1.0));
        assert!(r.accepted, "{r:?}");
        assert!((r.e_energy.unwrap() - 1.0).abs() < 1e-12 && (r.e_velocity - 1.0).abs() < 1e-12);
    }

    /// Perfectly plastic: both leave at the common speed m_A v / (m_A + m_B); e = 0.
    #[test]
    fn perfectly_plastic() {
        let v = 0.2 * 1.5 / 0.5;
        let r = evaluate(&record(0.2, 0.3, 1.5, 0.0, v, v));
        assert!(r.accepted, "{r:?}");
        assert!(r.e_energy.unwrap().abs() < 1e-6 && r.e_velocity.abs() < 1e-12);
    }

    /// Hand-computed: m_A = 0.2, m_B = 0.1, v_A = 1, e = 0.9: v_A+ = (0.2 - 0.09) / 0.3,
    /// v_B+ = 0.2 * 1.9 / 0.3.
    #[test]
    fn hand_computed_e_09() {
        let va2 = (0.2 - 0.9 * 0.1) / 0.3;
        let vb2 = 0.2 * 1.9 / 0.3;
        let r = evaluate(&record(0.2, 0.1, 1.0, 0.0, va2, vb2));
        assert!((r.e_energy.unwrap() - 0.9).abs() < 1e-9 && (r.e_velocity - 0.9).abs() < 1e-12);
        assert!(r.momentum_imbalance < 1e-12);
    }

    #[test]
    fn bad_records_are_flagged() {
        // Momentum not conserved (B leaves too fast).
        let r = evaluate(&record(0.1, 0.1, 1.0, 0.0, 0.0, 1.3));
        assert!(!r.accepted && r.flags.iter().any(|f| f.contains("momentum")));
        // e > 1 from the velocities.
        let r = evaluate(&record(0.1, 0.1, 1.0, 0.0, -0.1, 1.1));
        assert!(!r.accepted && r.flags.iter().any(|f| f.contains("outside")));
        // Energy gained.
        let r = evaluate(&record(0.1, 0.1, 1.0, 0.0, -0.2, 1.2));
        assert!(!r.accepted);
        let s = summarise(&RestitutionData {
            pendulum: vec![
                record(0.1, 0.1, 1.0, 0.0, 0.05, 0.95),
                record(0.1, 0.1, 1.0, 0.0, 0.0, 1.3),
            ],
            values: vec![0.9],
            contact_e: None,
        });
        assert_eq!(s.summary.unwrap().n, 2);
    }
}
