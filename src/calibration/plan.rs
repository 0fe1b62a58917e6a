//! Which friction angles a calibration simulates. Deterministic: given the same stored results
//! a restarted job derives the same angles and finds its runs instead of recomputing them.

/// Friction angles are rounded to a thousandth of a degree, so that a run's key
/// (friction, seed) is the same number however it was derived.
pub fn round_friction(phi_deg: f64) -> f64 {
    (phi_deg * 1000.0).round() / 1000.0
}

/// `n` (>= 2) angles evenly spaced over `range` [deg], both ends included.
pub fn design_points(range: [f64; 2], n: usize) -> Vec<f64> {
    let n = n.max(2);
    (0..n)
        .map(|i| round_friction(range[0] + (range[1] - range[0]) * i as f64 / (n - 1) as f64))
        .collect()
}

/// `n` more angles around `best` [deg], spread over half the design's `spacing` [deg] centred
/// on it (for two: best -/+ a quarter spacing), inside `range`, skipping any within 1e-3 deg of
/// an angle already simulated (`existing`).
pub fn refine_points(
    range: [f64; 2],
    spacing: f64,
    existing: &[f64],
    best: f64,
    n: usize,
) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::new();
    for i in 0..n {
        let offset = if n == 1 {
            0.0
        } else {
            spacing * (-0.25 + 0.5 * i as f64 / (n - 1) as f64)
        };
        let phi = round_friction((best + offset).clamp(range[0], range[1]));
        if existing.iter().chain(&out).all(|e| (e - phi).abs() > 1e-3) {
            out.push(phi);
        }
    }
    out
}
