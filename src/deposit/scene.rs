//! The virtual cylinder-lift test: fill a cylinder standing on a plate, let the grains settle,
//! lift the cylinder, let the deposit come to rest, measure it.
//!
//! Scene: a disc (the plate) at z = 0 and a cylindrical shell of the test's inner diameter
//! standing on it; nothing else. Grains below the plate (z < -plate radius / 4) have fallen
//! past its rim and are removed and counted as spilled. "At rest" means the fastest grain moves
//! slower than `rest_speed_m_s` at every check over `REST_DURATION_S`.

use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use nalgebra::{UnitQuaternion, Vector3};
use rand::Rng;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::measure::{MeasureConfig, Profile, mean_angle, measure};
use crate::dem::{
    ClumpTemplate, EngineError, Material as Solid, Wall, WallShape, World, WorldConfig,
};
use crate::material::Material;

/// Fidelity knobs of the scene, recorded with every result.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fidelity {
    /// Factor on the grains' Young's modulus (softening) [-].
    pub stiffness_scale: f64,
    /// Time step as a fraction of min(Rayleigh time, Hertz time) [-].
    pub time_step_fraction: f64,
    /// Share of the test's fill mass simulated [-].
    pub fill_mass_fraction: f64,
    /// Lift speed of the cylinder [m/s].
    pub lift_speed_m_s: f64,
    /// Speed below which a grain counts as at rest [m/s].
    pub rest_speed_m_s: f64,
}

impl Default for Fidelity {
    /// Provisional defaults, to be set from the fidelity report (BENCHMARKS.md): E scaled to
    /// 1e-3 (5e7 Pa for gravel), dt = 0.2 of the critical step, the full fill, a lift at
    /// 0.05 m/s (slow against the grains' free-fall speed over a grain diameter,
    /// sqrt(2 g d50) ~ 0.5 m/s, so the cylinder does not drag the material) and rest below
    /// 0.01 m/s.
    fn default() -> Self {
        Self {
            stiffness_scale: 1e-3,
            time_step_fraction: 0.2,
            fill_mass_fraction: 1.0,
            lift_speed_m_s: 0.05,
            rest_speed_m_s: 0.01,
        }
    }
}

impl Fidelity {
    /// Every knob outside its range, as (knob name, rule); empty when all are usable. The
    /// engine's guard may still stop a run whose knobs pass (a too soft or too coarse scene).
    pub fn problems(&self) -> Vec<(&'static str, &'static str)> {
        let finite_positive = |v: f64| v.is_finite() && v > 0.0;
        [
            (
                finite_positive(self.stiffness_scale),
                "stiffness_scale",
                "must be positive",
            ),
            (
                self.time_step_fraction > 0.0 && self.time_step_fraction <= 1.0,
                "time_step_fraction",
                "must lie in (0, 1]",
            ),
            (
                self.fill_mass_fraction > 0.0 && self.fill_mass_fraction <= 1.0,
                "fill_mass_fraction",
                "must lie in (0, 1]",
            ),
            (
                finite_positive(self.lift_speed_m_s),
                "lift_speed_m_s",
                "must be positive",
            ),
            (
                finite_positive(self.rest_speed_m_s),
                "rest_speed_m_s",
                "must be positive",
            ),
        ]
        .into_iter()
        .filter(|(ok, _, _)| !ok)
        .map(|(_, knob, rule)| (knob, rule))
        .collect()
    }
}

/// How the grains are represented.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum ParticleModel {
    /// The material's clump templates.
    Clumps,
    /// Each clump replaced by its volume-equivalent sphere.
    Spheres,
}

/// Inputs of one test.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TestInputs {
    pub friction_deg: f64,
    pub restitution: f64,
    pub seed: u64,
    pub fidelity: Fidelity,
    pub particles: ParticleModel,
    pub measure: MeasureConfig,
}

/// Wall-clock and simulated time of one phase.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct PhaseTime {
    pub wall_s: f64,
    pub simulated_s: f64,
    pub steps: u64,
}

/// The result of one test.
#[derive(Debug, Clone, Serialize)]
pub struct TestResult {
    pub inputs: TestInputs,
    /// alpha1 and alpha2 per direction [deg] (None where no flank could be measured).
    pub alpha1_deg: Vec<Option<f64>>,
    pub alpha2_deg: Vec<Option<f64>>,
    pub alpha1_mean_deg: Option<f64>,
    pub alpha2_mean_deg: Option<f64>,
    /// Set when the material left almost no deposit (angles then mean nothing).
    pub no_deposit: bool,
    pub fill_mass_kg: f64,
    pub mass_on_plate_kg: f64,
    pub spilled_mass_kg: f64,
    pub clumps: usize,
    pub spheres: usize,
    pub contacts: usize,
    pub time_step_s: f64,
    pub rayleigh_time_s: f64,
    pub hertz_time_s: f64,
    pub fill: PhaseTime,
    pub lift: PhaseTime,
    pub rest: PhaseTime,
    #[serde(skip)]
    pub profiles: Vec<Profile>,
    /// The final state, for output files.
    #[serde(skip)]
    pub state: FinalState,
}

/// One clump of the final state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClumpState {
    pub template: u32,
    /// Factor from template units to metres.
    pub scale: f64,
    pub position: Vector3<f64>,
    pub orientation: UnitQuaternion<f64>,
}

/// What is left on the plate at the end: clumps, and spheres (centre, radius) [m].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FinalState {
    pub clumps: Vec<ClumpState>,
    pub spheres: Vec<(Vector3<f64>, f64)>,
}

/// How long grains must stay below the rest speed [s].
pub const REST_DURATION_S: f64 = 0.05;

/// Progress of a running test: phase name, simulated time in the phase [s].
pub type Progress<'a> = &'a mut dyn FnMut(&str, f64);

impl TestInputs {
    /// The inputs of a test on `material` at `friction_deg` with `seed`: restitution the mean of
    /// the material's pendulum results (0.9, the paper's value, when it has none), measurement
    /// window in units of its d50.
    pub fn for_material(
        material: &Material,
        friction_deg: f64,
        seed: u64,
        fidelity: Fidelity,
    ) -> Self {
        let report = material.report();
        let restitution = report
            .restitution
            .as_ref()
            .and_then(|r| r.summary)
            .map_or(0.9, |s| s.mean);
        let d50 = report.grading.map_or(0.01, |g| g.d50_mm * 1e-3);
        Self {
            friction_deg,
            restitution,
            seed,
            fidelity,
            particles: ParticleModel::Clumps,
            measure: MeasureConfig::new(d50),
        }
    }
}

/// Runs one cylinder-lift test. Setting `cancel` stops it within one engine step
/// (`EngineError::Cancelled`).
pub fn run_test(
    material: &Material,
    inputs: &TestInputs,
    progress: Progress,
    cancel: Option<Arc<AtomicBool>>,
) -> Result<TestResult, EngineError> {
    let def = &material.definition;
    let f = &inputs.fidelity;
    let solid = Solid {
        density: def.density_kg_m3,
        youngs_pa: def.youngs_pa * f.stiffness_scale,
        poisson: def.poisson,
    };
    let wall_solid = Solid {
        density: def.density_kg_m3,
        youngs_pa: def.wall.youngs_pa * f.stiffness_scale,
        poisson: def.wall.poisson,
    };
    let mu = inputs.friction_deg.to_radians().tan();
    let mut world = World::new(solid, mu, inputs.restitution, WorldConfig::default())?;
    if let Some(flag) = cancel {
        world.set_cancel_flag(flag);
    }
    let wall_mu = def.wall.friction_deg.to_radians().tan();
    let plate_r = 0.5e-3 * def.test.plate_diameter_mm;
    let cyl_r = 0.5e-3 * def.test.cylinder_diameter_mm;
    world.add_wall(Wall::fixed(
        WallShape::Disc {
            centre: Vector3::zeros(),
            radius: plate_r,
        },
        wall_solid,
        wall_mu,
    ))?;

    // Grains, in a seeded random order so that sizes do not segregate in the column.
    let fill_mass = def.test.fill_mass_kg * f.fill_mass_fraction;
    let population = material.population(fill_mass, inputs.seed);
    let mut rng = ChaCha8Rng::seed_from_u64(inputs.seed ^ 0x5eed);
    let mut grains = population.grains.clone();
    for i in (1..grains.len()).rev() {
        grains.swap(i, rng.random_range(0..=i));
    }
    let templates: Vec<ClumpTemplate> = match inputs.particles {
        ParticleModel::Clumps => material.templates.clone(),
        ParticleModel::Spheres => material
            .templates
            .iter()
            .map(|t| ClumpTemplate::sphere(t.equivalent_radius()))
            .collect::<Result<_, _>>()?,
    };
    let pitch = grains
        .iter()
        .map(|g| 2.0 * templates[g.template].bounding_radius() * g.scale_m)
        .fold(0.0, f64::max)
        * 1.05;
    // Loose lattice of columns inside the cylinder, layer after layer.
    let mut sites = Vec::new();
    let reach = cyl_r - 0.5 * pitch;
    let n = (reach / pitch).floor() as i64;
    for i in -n..=n {
        for j in -n..=n {
            let (x, y) = (i as f64 * pitch, j as f64 * pitch);
            if (x * x + y * y).sqrt() <= reach {
                sites.push((x, y));
            }
        }
    }
    if sites.is_empty() {
        return Err(EngineError::InvalidInput(
            "test.cylinder_diameter_mm: the cylinder is narrower than the largest grain"
                .to_string(),
        ));
    }
    let per_layer = sites.len();
    for (k, g) in grains.iter().enumerate() {
        let (x, y) = sites[k % per_layer];
        let z = pitch * (0.5 + (k / per_layer) as f64);
        let jitter = 0.02 * pitch;
        let position = Vector3::new(
            x + rng.random_range(-jitter..jitter),
            y + rng.random_range(-jitter..jitter),
            z,
        );
        let q = UnitQuaternion::from_euler_angles(
            rng.random_range(0.0..std::f64::consts::TAU),
            rng.random_range(0.0..std::f64::consts::TAU),
            rng.random_range(0.0..std::f64::consts::TAU),
        );
        world.add_body(
            &templates[g.template],
            g.template as u32,
            g.scale_m,
            position,
            q,
            Vector3::zeros(),
            Vector3::zeros(),
        );
    }
    let column_top = pitch * (1.0 + (grains.len() / per_layer) as f64);
    let shell = world.add_wall(Wall::fixed(
        WallShape::CylinderShell {
            base: Vector3::zeros(),
            radius: cyl_r,
            height: column_top + pitch,
        },
        wall_solid,
        wall_mu,
    ))?;
    let impact_speed = (2.0 * 9.81 * column_top).sqrt();
    let estimate = world.auto_time_step(impact_speed, f.time_step_fraction)?;

    let mut spilled = 0.0;
    let fill = settle(
        &mut world,
        f.rest_speed_m_s,
        5.0,
        plate_r,
        &mut spilled,
        "fill",
        progress,
    )?;

    // Lift until the cylinder's bottom rim clears the highest grain.
    let start = Instant::now();
    let t0 = world.time();
    let s0 = world.steps();
    world.set_wall_velocity(shell, Vector3::new(0.0, 0.0, f.lift_speed_m_s));
    loop {
        world.run(200)?;
        spilled += remove_spilled(&mut world, plate_r);
        let top = top_of_material(&world);
        let rim = world.walls()[shell].offset.z;
        progress("lift", world.time() - t0);
        if rim > top {
            break;
        }
    }
    let lift = PhaseTime {
        wall_s: start.elapsed().as_secs_f64(),
        simulated_s: world.time() - t0,
        steps: world.steps() - s0,
    };
    let rest_phase = settle(
        &mut world,
        f.rest_speed_m_s,
        10.0,
        plate_r,
        &mut spilled,
        "rest",
        progress,
    )?;

    let spheres: Vec<(Vector3<f64>, f64)> = world
        .spheres()
        .position
        .iter()
        .zip(&world.spheres().radius)
        .map(|(p, r)| (*p, *r))
        .collect();
    let measured = measure(&spheres, (0.0, 0.0), 0.0, &inputs.measure);
    let alpha1: Vec<Option<f64>> = measured
        .iter()
        .map(|(_, a)| a.map(|a| a.alpha1_deg))
        .collect();
    let alpha2: Vec<Option<f64>> = measured
        .iter()
        .map(|(_, a)| a.map(|a| a.alpha2_deg))
        .collect();
    let heights: Vec<f64> = measured
        .iter()
        .filter_map(|(_, a)| a.map(|a| a.height_m))
        .collect();
    let mass_on_plate: f64 = world.bodies().mass.iter().sum();
    // No deposit: under 2 grain diameters high, or a direction without a flank.
    let grain = inputs.measure.grain_diameter_m;
    let no_deposit =
        heights.len() < 8 || heights.iter().fold(f64::MAX, |a, &b| a.min(b)) < 2.0 * grain;
    let (sphere_contacts, wall_contacts) = world.contact_count();
    Ok(TestResult {
        inputs: *inputs,
        alpha1_mean_deg: if no_deposit {
            None
        } else {
            mean_angle(&alpha1)
        },
        alpha2_mean_deg: if no_deposit {
            None
        } else {
            mean_angle(&alpha2)
        },
        alpha1_deg: alpha1,
        alpha2_deg: alpha2,
        no_deposit,
        fill_mass_kg: population.total_mass_kg,
        mass_on_plate_kg: mass_on_plate,
        spilled_mass_kg: spilled,
        clumps: world.bodies().len(),
        spheres: world.spheres().len(),
        contacts: sphere_contacts + wall_contacts,
        time_step_s: estimate.dt_s,
        rayleigh_time_s: estimate.rayleigh_s,
        hertz_time_s: estimate.hertz_s,
        fill,
        lift,
        rest: rest_phase,
        profiles: measured.into_iter().map(|(p, _)| p).collect(),
        state: FinalState {
            clumps: (0..world.bodies().len())
                .map(|b| {
                    let bodies = world.bodies();
                    ClumpState {
                        template: bodies.template[b],
                        scale: bodies.scale[b],
                        position: bodies.position[b],
                        orientation: bodies.orientation[b],
                    }
                })
                .collect(),
            spheres,
        },
    })
}

/// Runs until every grain still over the plate (within its radius, above its level) is slower
/// than `rest_speed` for `REST_DURATION_S` (after at least that long), or `max_time` simulated
/// seconds; grains that fell past the rim are removed on the way and added to `spilled`.
#[allow(clippy::too_many_arguments)]
fn settle(
    world: &mut World,
    rest_speed: f64,
    max_time: f64,
    plate_r: f64,
    spilled: &mut f64,
    phase: &str,
    progress: Progress,
) -> Result<PhaseTime, EngineError> {
    let start = Instant::now();
    let (t0, s0) = (world.time(), world.steps());
    let check = ((0.005 / world.time_step()).ceil() as u64).max(1);
    let mut calm_since: Option<f64> = None;
    while world.time() - t0 < max_time {
        world.run(check)?;
        *spilled += remove_spilled(world, plate_r);
        let b = world.bodies();
        let fastest = (0..b.len())
            .filter(|&i| {
                let p = b.position[i];
                p.z > 0.0 && p.x * p.x + p.y * p.y < plate_r * plate_r
            })
            .map(|i| b.velocity[i].norm())
            .fold(0.0, f64::max);
        let t = world.time();
        if fastest < rest_speed {
            let since = *calm_since.get_or_insert(t);
            if t - since >= REST_DURATION_S && t - t0 >= REST_DURATION_S {
                break;
            }
        } else {
            calm_since = None;
        }
        progress(phase, t - t0);
    }
    Ok(PhaseTime {
        wall_s: start.elapsed().as_secs_f64(),
        simulated_s: world.time() - t0,
        steps: world.steps() - s0,
    })
}

fn remove_spilled(world: &mut World, plate_r: f64) -> f64 {
    world.remove_bodies(|b, bodies| bodies.position[b].z < -0.25 * plate_r)
}

fn top_of_material(world: &World) -> f64 {
    let s = world.spheres();
    s.position
        .iter()
        .zip(&s.radius)
        .map(|(p, r)| p.z + r)
        .fold(0.0, f64::max)
}
