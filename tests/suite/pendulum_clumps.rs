//! The double pendulum of clumps (`repose::pendulum`, paper section 3.2). Cross-check: with
//! an elastic, frictionless contact law (e = 1, friction 0) every impact of two dimers keeps
//! the engine's mechanical energy within 1% (the strings' light damping takes the rest: a
//! contact that drives a grain along its string jerks it) and conserves x momentum, and the
//! kinetic energy read off the velocities never grows; with the default law no impact creates
//! energy and x momentum is conserved. Empirical: the e that Eqs. 2-4 read off clumps spreads below the
//! contact law's, and the spread falls as the clumps become rounder (dimers of two spheres
//! whose centres lie 0.2, 0.6 and 1.2 radii apart).

use nalgebra::Vector3;
use repose::dem::{ClumpTemplate, Material, Sphere};
use repose::pendulum::{PendulumSetup, SimulatedImpact, impacts_between};

const SOLID: Material = Material {
    density: 2650.0,
    youngs_pa: 1e8,
    poisson: 0.25,
};

/// Two unit spheres whose centres lie `gap` radii apart.
fn dimer(gap: f64) -> ClumpTemplate {
    let sphere = |x: f64| Sphere {
        centre: Vector3::new(x, 0.0, 0.0),
        radius: 1.0,
    };
    ClumpTemplate::new(&[sphere(-0.5 * gap), sphere(0.5 * gap)]).expect("a dimer")
}

fn impacts(gap: f64, setup: &PendulumSetup, n: usize) -> Vec<SimulatedImpact> {
    let t = dimer(gap);
    let grains = [(&t, 0.005), (&t, 0.005)];
    impacts_between(SOLID, setup, &grains, n, 7)
        .expect("impacts")
        .into_iter()
        .map(|(_, _, i)| i)
        .collect()
}

#[test]
fn elastic_frictionless_impacts_of_dimers_keep_their_energy() {
    let setup = PendulumSetup {
        restitution: 1.0,
        friction_deg: 0.0,
        ..PendulumSetup::default()
    };
    for i in impacts(1.0, &setup, 12) {
        let before = i.translational_before_j;
        let after = i.translational_after_j + i.rotational_after_j;
        assert!(
            after <= before * 1.001,
            "{before} J before, {after} J after: {i:?}"
        );
        assert!(i.dissipated_j.abs() <= 0.01 * before, "{i:?}");
        assert!(i.result.momentum_imbalance < 0.01, "{i:?}");
    }
}

#[test]
fn the_pendulum_s_e_spreads_less_for_rounder_clumps() {
    let setup = PendulumSetup::default();
    let mut spreads = Vec::new();
    for gap in [0.2, 0.6, 1.2] {
        let all = impacts(gap, &setup, 40);
        for i in &all {
            assert!(i.dissipated_j >= -1e-3 * i.translational_before_j, "{i:?}");
            assert!(i.result.momentum_imbalance < 0.01, "{i:?}");
            // A clump's e is the contact law's at most: rotation takes the rest.
            assert!(i.result.e_velocity <= setup.restitution + 0.005, "{i:?}");
        }
        let e: Vec<f64> = all.iter().map(|i| i.result.e_velocity).collect();
        let mean = e.iter().sum::<f64>() / e.len() as f64;
        let sd = (e.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (e.len() - 1) as f64).sqrt();
        spreads.push((gap, mean, sd));
    }
    for w in spreads.windows(2) {
        assert!(w[0].2 < w[1].2 && w[0].1 > w[1].1, "{spreads:?}");
    }
}

/// Empirical: the central-impact condition (`max_spin_share`, 2% of the approach's energy
/// left as rotation) keeps the impacts whose normal passes near both centres, and those read
/// nearly the contact law's e (BENCHMARKS.md 11.1), where all impacts of the same dimers read
/// far less; with the condition off (1) more impacts count, and lower ones.
#[test]
fn the_central_impact_condition_keeps_impacts_that_read_the_contact_e() {
    let setup = PendulumSetup::default();
    let all = impacts(0.6, &setup, 80);
    let accepted: Vec<&SimulatedImpact> = all.iter().filter(|i| i.accepted).collect();
    assert!(!accepted.is_empty());
    for i in &accepted {
        assert!(
            i.rotational_after_j <= setup.max_spin_share * i.translational_before_j,
            "{i:?}"
        );
    }
    let mean = |v: &[&SimulatedImpact]| {
        v.iter().filter_map(|i| i.result.e_energy).sum::<f64>() / v.len() as f64
    };
    let everything: Vec<&SimulatedImpact> = all.iter().collect();
    let (central, overall) = (mean(&accepted), mean(&everything));
    assert!(
        (central - setup.restitution).abs() < 0.03 && overall < setup.restitution - 0.05,
        "accepted {central} of {}, all {overall}",
        accepted.len()
    );
    let lenient = PendulumSetup {
        max_spin_share: 1.0,
        ..setup
    };
    let more: Vec<SimulatedImpact> = impacts(0.6, &lenient, 80)
        .into_iter()
        .filter(|i| i.accepted)
        .collect();
    let more: Vec<&SimulatedImpact> = more.iter().collect();
    assert!(
        more.len() > accepted.len() && mean(&more) < central,
        "{}",
        mean(&more)
    );
}
