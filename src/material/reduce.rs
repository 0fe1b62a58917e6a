//! Fewer spheres per clump: a cheaper model of a grain shape, whose error the fidelity report
//! measures.
//!
//! A clump of n spheres is reduced to k < n by greedy volume coverage: keep, one at a time, the
//! sphere that covers most of the clump's volume not yet covered (volume sampled at the centres
//! of a grid of cells), then inflate the kept spheres' radii by one common factor until their
//! union has the clump's volume again (bisection), so every grain keeps its mass. One sphere is
//! the volume-equivalent sphere, the same as the `spheres` particle model.

use nalgebra::Vector3;

use crate::dem::{ClumpTemplate, DEFAULT_MASS_RESOLUTION, EngineError, MassProperties, Sphere};

/// Sampling cells along the longest edge of the clump's bounding box [-]: 40^3 cells put about
/// 1e4 samples inside a gravel-like clump, enough to rank spheres whose contributions differ by
/// a percent of the volume.
const COVERAGE_RESOLUTION: usize = 40;

/// Bisection steps on the inflation factor (bracket at most r_eq / r_max wide, so 40 halvings
/// leave it below 1e-12 relative).
const INFLATION_STEPS: usize = 40;

/// `template` with at most `max_spheres` spheres and the same volume (mass) [-]. Templates that
/// already have at most `max_spheres` spheres are returned unchanged.
pub fn reduce_template(
    template: &ClumpTemplate,
    max_spheres: usize,
) -> Result<ClumpTemplate, EngineError> {
    if max_spheres == 0 {
        return Err(EngineError::InvalidInput(
            "spheres_per_clump: must be at least 1".to_string(),
        ));
    }
    let spheres = &template.spheres;
    if spheres.len() <= max_spheres {
        return Ok(template.clone());
    }
    if max_spheres == 1 {
        return ClumpTemplate::sphere(template.equivalent_radius());
    }
    let kept = greedy_cover(spheres, max_spheres);
    let target = template.mass.volume;
    let largest = kept.iter().map(|s| s.radius).fold(0.0, f64::max);
    // The kept union lies inside the clump (factor 1 gives at most the volume), and the largest
    // kept sphere alone reaches it at r_eq / r_max: the factor lies in between.
    let (mut lo, mut hi) = (1.0, template.equivalent_radius() / largest);
    let inflated = |factor: f64| -> Vec<Sphere> {
        kept.iter()
            .map(|s| Sphere {
                centre: s.centre,
                radius: s.radius * factor,
            })
            .collect()
    };
    for _ in 0..INFLATION_STEPS {
        let mid = 0.5 * (lo + hi);
        let volume = MassProperties::of_union(&inflated(mid), DEFAULT_MASS_RESOLUTION)?.volume;
        if volume < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    ClumpTemplate::new(&inflated(0.5 * (lo + hi)))
}

/// The `k` spheres of `spheres` chosen by greedy coverage of the union's sampled volume (ties
/// to the lower index, so the choice is deterministic), in the order chosen.
fn greedy_cover(spheres: &[Sphere], k: usize) -> Vec<Sphere> {
    let samples = interior_samples(spheres);
    let mut covered = vec![false; samples.len()];
    let mut used = vec![false; spheres.len()];
    let mut kept = Vec::with_capacity(k);
    for _ in 0..k {
        let gain = |i: usize| {
            let s = &spheres[i];
            samples
                .iter()
                .zip(&covered)
                .filter(|&(p, &c)| !c && (p - s.centre).norm_squared() <= s.radius * s.radius)
                .count()
        };
        let Some(best) = (0..spheres.len())
            .filter(|&i| !used[i])
            .map(|i| (gain(i), i))
            .max_by(|a, b| a.0.cmp(&b.0).then(b.1.cmp(&a.1)))
            .map(|(_, i)| i)
        else {
            break;
        };
        used[best] = true;
        let s = spheres[best];
        for (p, c) in samples.iter().zip(covered.iter_mut()) {
            *c |= (p - s.centre).norm_squared() <= s.radius * s.radius;
        }
        kept.push(s);
    }
    kept
}

/// Centres of the cubic cells (`COVERAGE_RESOLUTION` along the bounding box's longest edge)
/// that lie inside the union of `spheres` \[m\].
fn interior_samples(spheres: &[Sphere]) -> Vec<Vector3<f64>> {
    let lo = spheres
        .iter()
        .map(|s| s.centre.add_scalar(-s.radius))
        .fold(Vector3::repeat(f64::INFINITY), |a, b| a.inf(&b));
    let hi = spheres
        .iter()
        .map(|s| s.centre.add_scalar(s.radius))
        .fold(Vector3::repeat(f64::NEG_INFINITY), |a, b| a.sup(&b));
    let cell = (hi - lo).max() / COVERAGE_RESOLUTION as f64;
    let counts = (hi - lo).map(|e| (e / cell).ceil().max(1.0) as usize);
    let mut samples = Vec::new();
    for i in 0..counts.x {
        for j in 0..counts.y {
            for l in 0..counts.z {
                let p = lo
                    + nalgebra::Vector3::new(i as f64 + 0.5, j as f64 + 0.5, l as f64 + 0.5) * cell;
                if spheres
                    .iter()
                    .any(|s| (p - s.centre).norm_squared() <= s.radius * s.radius)
                {
                    samples.push(p);
                }
            }
        }
    }
    samples
}
