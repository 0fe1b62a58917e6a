//! The engine's behaviour fingerprint: what identifies the build that computed a result, so
//! results of two builds are never mixed (the fidelity report's keys, the service's runs).

use sha2::{Digest, Sha256};

use super::fidelity::Fidelity;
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

/// A fingerprint of what the engine and the scene compute: a hash of the outcome (angles,
/// masses, steps and the final position of every grain, bit for bit) of two tiny tests of
/// `material` (1% of the fill, cheap knobs, seed 0; the second with freezing and clumps
/// reduced to 4 spheres, so those code paths count too; a few seconds). Any change of the
/// code that changes their results changes it, so results of another build are not mixed in.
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
    short_hash(serde_json::json!([a, b]).to_string().as_bytes())
}
