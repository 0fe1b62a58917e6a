//! The engine's behaviour fingerprint: what identifies the build that computed a result, so
//! results of two builds are never mixed (the fidelity report's keys, the service's runs).

use sha2::{Digest, Sha256};

use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::fidelity::Fidelity;
use super::measure::{MeasureConfig, ProfileMode, measure};
use super::scene::{TestInputs, run_test};
use crate::material::Material;

/// The first 8 bytes of the SHA-256 of `bytes`, in hex.
pub(crate) fn short_hash(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .take(8)
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// Every angle, bit for bit, that the measurement reads off a rough pile (2,000 spheres of 2
/// mm about a 35 deg cone of 0.1 m, heights scattered by up to 3 mm, seeded) in both profile
/// modes, over windows of 2, 4 and 6 grains of d50 = 12.4 * 1e-3 m: the tiny tests' deposits
/// are too small for most of alpha1's windows, so a change of the window's rules would not
/// show in them (BENCHMARKS.md 10.3).
fn measurement_probe() -> Vec<[u64; 2]> {
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let (r, base) = (0.002, 0.1);
    let pile: Vec<(Vector3<f64>, f64)> = (0..2000)
        .map(|_| {
            let rho = base * rng.random::<f64>().sqrt();
            let phi: f64 = rng.random_range(0.0..std::f64::consts::TAU);
            let z = (base - rho) * 35f64.to_radians().tan() + rng.random_range(0.0..0.003);
            (Vector3::new(rho * phi.cos(), rho * phi.sin(), z), r)
        })
        .collect();
    let mut angles = Vec::new();
    for mode in [ProfileMode::Silhouette, ProfileMode::Sector] {
        for window_grains in [2.0, 4.0, 6.0] {
            let config = MeasureConfig {
                window_grains,
                mode,
                plate_radius_m: Some(base),
                ..MeasureConfig::new(12.4 * 1e-3)
            };
            angles.extend(
                measure(&pile, (0.0, 0.0), 0.0, &config)
                    .iter()
                    .map(|(_, a)| {
                        a.map_or([0, 0], |a| [a.alpha1_deg.to_bits(), a.alpha2_deg.to_bits()])
                    }),
            );
        }
    }
    angles
}

/// A fingerprint of what the engine and the scene compute: a hash of the outcome (angles,
/// masses, steps and the final position of every grain, bit for bit) of two tiny tests of
/// `material` (1% of the fill, cheap knobs, seed 0; the second with freezing and clumps
/// reduced to 4 spheres, so those code paths count too; a few seconds), and of the
/// measurement of a rough pile (`measurement_probe`). Any change of the code that changes
/// their results changes it, so results of another build are not mixed in.
pub fn engine_fingerprint(material: &Material) -> String {
    let plain = Fidelity {
        fill_mass_fraction: 0.01,
        time_step_fraction: 0.4,
        lift_speed_m_s: 0.2,
        ..Fidelity::default()
    };
    let reduced = Fidelity {
        sleep_speed_m_s: Some(0.005),
        spheres_per_clump: Some(4),
        ..plain
    };
    let outcome = |fidelity: Fidelity| {
        let inputs = TestInputs::for_material(material, 30.0, 0, fidelity);
        match run_test(material, &inputs, &mut |_| {}, None) {
            Ok(r) => {
                // The fields measured before the drawn fit line was reported: a new output
                // field is not another engine.
                let directions: Vec<_> = r
                    .directions
                    .iter()
                    .map(|d| {
                        d.map(|d| {
                            serde_json::json!({
                                "direction_deg": d.direction_deg,
                                "alpha1_deg": d.alpha1_deg,
                                "alpha2_deg": d.alpha2_deg,
                                "height_m": d.height_m,
                                "radius_m": d.radius_m,
                                "silhouette_radius_m": d.silhouette_radius_m,
                                "radius_source": d.radius_source,
                            })
                        })
                    })
                    .collect();
                let positions: Vec<[u64; 3]> = r
                    .state
                    .clumps
                    .iter()
                    .map(|c| c.position.map(f64::to_bits).into())
                    .collect();
                serde_json::json!({
                    "alpha1": r.alpha1_deg,
                    "alpha2": r.alpha2_deg,
                    // Heights and radii with their source: the tiny scenes do not reach the
                    // plate's rim, so alpha2 alone would not tell how the radius is taken.
                    "directions": directions,
                    "on_plate_kg": r.mass_on_plate_kg,
                    "steps": [r.fill.steps, r.lift.steps, r.rest.steps],
                    "sleeping": [r.fill.sleeping, r.lift.sleeping, r.rest.sleeping],
                    "contacts": r.contacts,
                    "positions": positions,
                })
            }
            Err(e) => serde_json::json!({ "error": e.to_string() }),
        }
    };
    let (a, b) = rayon::join(|| outcome(plain), || outcome(reduced));
    short_hash(
        serde_json::json!([a, b, measurement_probe()])
            .to_string()
            .as_bytes(),
    )
}
