//! The virtual cylinder-lift test: fill a cylinder standing on a plate, let the grains settle,
//! lift the cylinder, let the deposit come to rest, measure it.
//!
//! Scene: a disc (the plate) at z = 0 and a cylindrical shell of the test's inner diameter
//! standing on it; nothing else. The grains are deposited down the cylinder ([`fill_column`]) and
//! settle no faster than `FILL_SPEED_CAP_M_S`. Grains that can no longer touch the plate (wholly
//! below it, or below its top and beyond its rim by more than their reach) are removed and
//! counted as spilled. "At rest" means no grain over the plate moved (its centre, or the
//! material points where it touches others) farther than `rest_speed_m_s` times
//! `REST_DURATION_S` over a window of that length.

use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use nalgebra::{UnitQuaternion, Vector3};
use rand::Rng;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use super::fidelity::Fidelity;

use super::fill::{ColumnShape, column_shape, fill_column};
use super::measure::{
    DEFAULT_WINDOW_GRAINS, DirectionAngles, MeasureConfig, Profile, mean_angles, measure,
};
use super::phases::{
    FILL_SPEED_CAP_M_S, LIFT_CHECK_STEPS, PhaseTime, REST_DURATION_S, Settle, remove_spilled,
    settle, top_of_material,
};
use crate::dem::{
    ClumpTemplate, EngineError, Material as Solid, SleepConfig, TimeStepEstimate, Wall, WallShape,
    World, WorldConfig,
};
use crate::material::{Material, reduce_template};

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
    /// Contact friction angle, phi = atan(mu) \[deg\]: the parameter the test calibrates.
    pub friction_deg: f64,
    /// Normal coefficient of restitution of the contacts [-], in (0, 1].
    pub restitution: f64,
    /// Seed of the fill's random placement and orientation of the grains.
    pub seed: u64,
    /// Which shortcuts the test takes (fill fraction, stiffness, rest speed, ...).
    pub fidelity: Fidelity,
    /// Clumps, or volume-equivalent spheres.
    pub particles: ParticleModel,
    /// How the deposit's profiles and angles are measured.
    pub measure: MeasureConfig,
}

/// The result of one test.
#[derive(Debug, Clone, Serialize)]
pub struct TestResult {
    /// The inputs, with the plate radius the measurement used.
    pub inputs: TestInputs,
    /// alpha1 per direction \[deg\] (None where no flank could be measured).
    pub alpha1_deg: Vec<Option<f64>>,
    /// alpha2 per direction \[deg\] (None where no flank could be measured).
    pub alpha2_deg: Vec<Option<f64>>,
    /// Mean alpha1 over the directions \[deg\]; None when there is no deposit.
    pub alpha1_mean_deg: Option<f64>,
    /// Mean alpha2 over the directions \[deg\]; None when there is no deposit.
    pub alpha2_mean_deg: Option<f64>,
    /// Per direction (None where no flank could be measured): both angles, the height, the
    /// radius alpha2 uses, the silhouette's foot and which of the two the radius is (the
    /// plate's where the deposit covers it).
    pub directions: Vec<Option<DirectionAngles>>,
    /// Set when the material left almost no deposit (angles then mean nothing).
    pub no_deposit: bool,
    /// Mass of the grains filled in \[kg\].
    pub fill_mass_kg: f64,
    /// The column as the fill placed it, and after it settled (before the lift).
    pub column_placed: ColumnShape,
    /// The column after it settled (before the lift).
    pub column_settled: ColumnShape,
    /// Mass of the grains left on the plate at the end \[kg\].
    pub mass_on_plate_kg: f64,
    /// Mass removed because it could no longer touch the plate \[kg\].
    pub spilled_mass_kg: f64,
    /// Clumps (grains) left at the end.
    pub clumps: usize,
    /// Spheres of those clumps.
    pub spheres: usize,
    /// Contacts at the end, sphere-sphere and sphere-wall.
    pub contacts: usize,
    /// The time step used \[s\].
    pub time_step_s: f64,
    /// Rayleigh time of the smallest sphere \[s\].
    pub rayleigh_time_s: f64,
    /// Shortest undamped Hertz contact time \[s\].
    pub hertz_time_s: f64,
    /// The fill phase: grains deposited down the cylinder settle.
    pub fill: PhaseTime,
    /// The lift phase: the cylinder rises off the plate.
    pub lift: PhaseTime,
    /// The rest phase: the deposit comes to rest.
    pub rest: PhaseTime,
    #[serde(skip)]
    /// The measured profile of each direction.
    pub profiles: Vec<Profile>,
    /// The final state, for output files.
    #[serde(skip)]
    pub state: FinalState,
}

/// One clump of the final state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClumpState {
    /// Index of the clump's template in the material's templates.
    pub template: u32,
    /// Factor from template units to metres.
    pub scale: f64,
    /// Centre of mass \[m\].
    pub position: Vector3<f64>,
    /// Rotation from the template's frame to the world's.
    pub orientation: UnitQuaternion<f64>,
}

/// What is left on the plate at the end: clumps, and spheres (centre, radius) \[m\].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FinalState {
    /// The clumps left on the plate.
    pub clumps: Vec<ClumpState>,
    /// Their spheres, as (centre \[m\], radius \[m\]).
    pub spheres: Vec<(Vector3<f64>, f64)>,
}

/// A frozen grain wakes when its net force exceeds this fraction of its weight [-]: a tenth
/// of g is far above the residual imbalance of a grain in a static heap and far below what a
/// neighbour sliding onto it or a support moving away applies.
pub const WAKE_FORCE_FRACTION: f64 = 0.1;

/// Verlet skin of the scene, as a fraction of the largest sphere radius [-]. Most of the test's
/// steps are slow (settling heaps, a 0.05 m/s lift), so a thin skin, with fewer far pairs to
/// scan every step and more rebuilds, costs less than the engine's 0.25, which suits fast
/// falling columns: M2 at 8% of the fill took 79 s at 0.05 against 122 s at 0.25 (BENCHMARKS.md
/// 5.6). Without freezing the skin changes no result (tests/suite/neighbor_skin_independence.rs).
pub const SKIN_FRACTION: f64 = 0.05;

/// The rest phase after the lift ends after this much simulated time even if grains still move
/// \[s\].
pub const REST_MAX_TIME_S: f64 = 10.0;

/// Where a running test stands.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProgressUpdate<'a> {
    /// "fill", "lift" or "rest".
    pub phase: &'a str,
    /// Simulated time in this phase so far \[s\].
    pub simulated_s: f64,
    /// Wall time left in this phase \[s\], where it is known ahead: in the lift, from the rim's
    /// distance to the material's top at the lift speed and the phase's wall time per
    /// simulated second so far. Settling ends when the grains come to rest, which is not
    /// known ahead.
    pub eta_wall_s: Option<f64>,
    /// Wall time left at most \[s\]: until the phase's simulated-time limit at the rate so far.
    pub eta_bound_wall_s: Option<f64>,
}

/// Receives progress updates of a running test (every few milliseconds of simulated time).
pub type Progress<'a> = &'a mut dyn FnMut(&ProgressUpdate);

impl TestInputs {
    /// Every input outside its range, as (field name, rule), the fidelity knobs' last (named
    /// as in [`Fidelity::problems`]); empty when all are usable.
    pub fn problems(&self) -> Vec<(&'static str, &'static str)> {
        [
            (
                self.friction_deg > 0.0 && self.friction_deg < 90.0,
                "friction_deg",
                "must lie in (0, 90)",
            ),
            (
                self.restitution > 0.0 && self.restitution <= 1.0,
                "restitution",
                "must lie in (0, 1]",
            ),
            (
                self.measure.window_grains > 0.0,
                "window_grains",
                "must be positive",
            ),
        ]
        .into_iter()
        .filter(|(ok, _, _)| !ok)
        .map(|(_, field, rule)| (field, rule))
        .chain(self.fidelity.problems())
        .collect()
    }

    /// The inputs of a test on `material` at `friction_deg` with `seed`: restitution the mean of
    /// the material's pendulum results (0.9, the paper's value, when it has none), measurement
    /// window in units of its d50: the lab's `test.alpha1_window_mm` when it gives one, else
    /// the default.
    pub fn for_material(
        material: &Material,
        friction_deg: f64,
        seed: u64,
        fidelity: Fidelity,
    ) -> Self {
        let report = material.report();
        let restitution = material.contact_restitution().e;
        let d50 = report.grading.map_or(0.01, |g| g.d50_mm * 1e-3);
        Self {
            friction_deg,
            restitution,
            seed,
            fidelity,
            particles: ParticleModel::Clumps,
            measure: MeasureConfig {
                window_grains: material
                    .definition
                    .test
                    .alpha1_window_mm
                    .map_or(DEFAULT_WINDOW_GRAINS, |w| 1e-3 * w / d50),
                ..MeasureConfig::new(d50)
            },
        }
    }
}

/// The column at the end of the fill phase, just before the lift: the world (grains at rest in
/// the cylinder, the plate and the shell as its walls), the scene's geometry and what the fill
/// reports. [`run_test`] continues from it; [`LammpsDeck`](super::LammpsDeck) exports it.
pub struct FilledColumn {
    /// The world: bodies at rest in the cylinder; its walls are the plate and the shell.
    pub world: World,
    /// Index of the plate (a disc of radius `plate_radius_m` at z = 0) among the world's walls.
    pub plate: usize,
    /// Index of the cylindrical shell among the world's walls.
    pub shell: usize,
    /// Radius of the plate \[m\].
    pub plate_radius_m: f64,
    /// Inner radius of the shell \[m\].
    pub cylinder_radius_m: f64,
    /// Height of the shell, standing on the plate: the column as placed plus its largest grain
    /// \[m\]. The lift fails when the shell's bottom rim passes this height with grains still
    /// above it.
    pub shell_height_m: f64,
    /// How the time step was chosen (and the step, `dt_s`).
    pub time_step: TimeStepEstimate,
    /// Mass of the population filled in \[kg\].
    pub fill_mass_kg: f64,
    /// Mass removed so far because it could no longer touch the plate \[kg\].
    pub spilled_mass_kg: f64,
    /// The column as the fill placed it, and after it settled.
    pub column_placed: ColumnShape,
    /// The column after it settled (before the lift).
    pub column_settled: ColumnShape,
    /// The fill phase (placement excluded): its times, steps and deepest overlap.
    pub fill: PhaseTime,
}

/// Builds the scene of one cylinder-lift test and runs its fill: the grains deposited down the
/// cylinder settle until at rest (or the phase's 5 s). Setting `cancel` stops it within one
/// engine step (`EngineError::Cancelled`).
pub fn fill_test(
    material: &Material,
    inputs: &TestInputs,
    progress: Progress,
    cancel: Option<Arc<AtomicBool>>,
) -> Result<FilledColumn, EngineError> {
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
    let config = WorldConfig {
        sleep: f.sleep_speed_m_s.map(|speed_m_s| SleepConfig {
            speed_m_s,
            time_s: REST_DURATION_S,
            wake_force_fraction: WAKE_FORCE_FRACTION,
        }),
        skin_fraction: SKIN_FRACTION,
        ..WorldConfig::default()
    };
    let mut world = World::new(solid, mu, inputs.restitution, config)?;
    if let Some(flag) = cancel {
        world.set_cancel_flag(flag);
    }
    let wall_mu = def.wall.friction_deg.to_radians().tan();
    let plate_mu = def.wall.plate_friction_deg().to_radians().tan();
    let plate_r = 0.5e-3 * def.test.plate_diameter_mm;
    let cyl_r = 0.5e-3 * def.test.cylinder_diameter_mm;
    let plate = world.add_wall(Wall::fixed(
        WallShape::Disc {
            centre: Vector3::zeros(),
            radius: plate_r,
        },
        wall_solid,
        plate_mu,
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
        ParticleModel::Clumps => match f.spheres_per_clump {
            None => material.templates.clone(),
            Some(k) => material
                .templates
                .iter()
                .map(|t| reduce_template(t, k as usize))
                .collect::<Result<_, _>>()?,
        },
        ParticleModel::Spheres => material
            .templates
            .iter()
            .map(|t| ClumpTemplate::sphere(t.equivalent_radius()))
            .collect::<Result<_, _>>()?,
    };
    let placed = fill_column(
        &grains,
        &templates,
        cyl_r,
        &mut rng,
        f.fill_candidates as usize,
    )?;
    let (mut column_top, mut largest): (f64, f64) = (0.0, 0.0);
    for (g, &(position, q)) in grains.iter().zip(&placed) {
        let r = templates[g.template].bounding_radius() * g.scale_m;
        column_top = column_top.max(position.z + r);
        largest = largest.max(2.0 * r);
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
    let solid_volume = population.total_mass_kg / def.density_kg_m3;
    let grain = inputs.measure.grain_diameter_m;
    let column = |world: &World| {
        let s = world.spheres();
        let spheres: Vec<(Vector3<f64>, f64)> = s
            .position
            .iter()
            .copied()
            .zip(s.radius.iter().copied())
            .collect();
        column_shape(&spheres, solid_volume, cyl_r, grain)
    };
    let column_placed = column(&world);
    let shell_height = column_top + largest;
    let shell = world.add_wall(Wall::fixed(
        WallShape::CylinderShell {
            base: Vector3::zeros(),
            radius: cyl_r,
            height: shell_height,
        },
        wall_solid,
        wall_mu,
    ))?;
    let impact_speed = (2.0 * 9.81 * column_top).sqrt();
    let estimate = world.auto_time_step(impact_speed, f.time_step_fraction)?;
    check_step_budget(estimate.dt_s, shell_height / f.lift_speed_m_s)?;

    let mut spilled = 0.0;
    let fill = settle(
        &mut world,
        Settle {
            rest_speed: f.rest_speed_m_s,
            max_time: FILL_MAX_TIME_S,
            speed_cap: Some(FILL_SPEED_CAP_M_S),
        },
        plate_r,
        &mut spilled,
        "fill",
        progress,
    )?;
    let column_settled = column(&world);
    Ok(FilledColumn {
        world,
        plate,
        shell,
        plate_radius_m: plate_r,
        cylinder_radius_m: cyl_r,
        shell_height_m: shell_height,
        time_step: estimate,
        fill_mass_kg: population.total_mass_kg,
        spilled_mass_kg: spilled,
        column_placed,
        column_settled,
        fill,
    })
}

/// Simulated time after which the fill ends anyway \[s\].
const FILL_MAX_TIME_S: f64 = 5.0;

/// Most steps a phase of a test may take [-]: a run whose phase could need more to reach its
/// simulated-time limit (fill 5 s, lift to the cylinder's height, rest 10 s) at its time step
/// fails before it starts. The full-size M2 test at the defaults could need at most 9.4e5 per
/// phase and takes about 1.6e5; the real stiffness at 0.2 of the critical step, 1.9e7.
pub const MAX_STEPS_PER_PHASE: f64 = 5e7;

/// Refuses a run whose fill, lift (`lift_s` at most \[s\]) or rest could need more than
/// [`MAX_STEPS_PER_PHASE`] steps of `dt` \[s\] to reach its simulated-time limit.
fn check_step_budget(dt: f64, lift_s: f64) -> Result<(), EngineError> {
    for (phase, limit_s) in [
        ("fill", FILL_MAX_TIME_S),
        ("lift", lift_s),
        ("rest", REST_MAX_TIME_S),
    ] {
        let steps = limit_s / dt;
        if steps.is_nan() || steps > MAX_STEPS_PER_PHASE {
            return Err(EngineError::InvalidInput(format!(
                "step budget: the {phase} could take {steps:.2e} steps ({limit_s:.2} s simulated \
                 at a time step of {dt:.2e} s), more than the {MAX_STEPS_PER_PHASE:.0e} a phase \
                 may take: a larger time_step_fraction or a smaller stiffness_scale (or, for the \
                 lift, a faster lift_speed_m_s)"
            )));
        }
    }
    Ok(())
}

/// Runs one cylinder-lift test: the fill ([`fill_test`]), the lift, the rest, the measurement.
/// Setting `cancel` stops it within one engine step (`EngineError::Cancelled`). The deposit is
/// measured against the plate: `inputs.measure`'s plate radius is set to the plate's.
pub fn run_test(
    material: &Material,
    inputs: &TestInputs,
    progress: Progress,
    cancel: Option<Arc<AtomicBool>>,
) -> Result<TestResult, EngineError> {
    let FilledColumn {
        mut world,
        shell,
        plate_radius_m: plate_r,
        shell_height_m,
        time_step: estimate,
        fill_mass_kg,
        spilled_mass_kg: mut spilled,
        column_placed,
        column_settled,
        fill,
        ..
    } = fill_test(material, inputs, &mut *progress, cancel)?;
    let f = &inputs.fidelity;
    let grain = inputs.measure.grain_diameter_m;

    // Lift until the cylinder's bottom rim clears the highest grain. Grains wedged against the
    // shell that ride up with it past its own height fail the run.
    let lift_limit = shell_height_m;
    let start = Instant::now();
    let (t0, s0, b0) = (world.time(), world.steps(), world.neighbor_builds());
    world.set_wall_velocity(shell, Vector3::new(0.0, 0.0, f.lift_speed_m_s));
    let mut lift_overlap: f64 = 0.0;
    loop {
        world.run(LIFT_CHECK_STEPS)?;
        lift_overlap = lift_overlap.max(world.max_overlap_fraction());
        spilled += remove_spilled(&mut world, plate_r);
        let top = top_of_material(&world);
        let rim = world.walls()[shell].offset.z;
        let elapsed = world.time() - t0;
        progress(&ProgressUpdate {
            phase: "lift",
            simulated_s: elapsed,
            eta_wall_s: (elapsed > 0.0).then(|| {
                (top - rim).max(0.0) / f.lift_speed_m_s * start.elapsed().as_secs_f64() / elapsed
            }),
            eta_bound_wall_s: (elapsed > 0.0).then(|| {
                (lift_limit - rim).max(0.0) / f.lift_speed_m_s * start.elapsed().as_secs_f64()
                    / elapsed
            }),
        });
        if rim > top {
            break;
        }
        if rim > lift_limit {
            return Err(EngineError::TimeLimit(format!(
                "lift: after {elapsed:.2} s simulated the cylinder's rim is {rim:.3} m up, past \
                 the column's height plus a grain ({lift_limit:.3} m), and grains still reach \
                 {top:.3} m: they ride up with the shell (wedged against it); a larger cylinder \
                 or a lower wall friction lets them go"
            )));
        }
    }
    let lift = PhaseTime {
        max_overlap_fraction: lift_overlap,
        ..PhaseTime::since(&world, start, t0, s0, b0)
    };
    let rest_phase = settle(
        &mut world,
        Settle {
            rest_speed: f.rest_speed_m_s,
            max_time: REST_MAX_TIME_S,
            speed_cap: None,
        },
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
    // alpha2's radius is the plate's where the deposit covers it; the result's inputs record
    // the plate measured against.
    let inputs = TestInputs {
        measure: MeasureConfig {
            plate_radius_m: Some(plate_r),
            ..inputs.measure
        },
        ..*inputs
    };
    let (profiles, directions): (Vec<Profile>, Vec<Option<DirectionAngles>>) =
        measure(&spheres, (0.0, 0.0), 0.0, &inputs.measure)
            .into_iter()
            .unzip();
    let (alpha1_mean, alpha2_mean) = mean_angles(&directions);
    let heights: Vec<f64> = directions.iter().flatten().map(|a| a.height_m).collect();
    let mass_on_plate: f64 = world.bodies().mass.iter().sum();
    // No deposit: under 2 grain diameters high, or a direction without a flank.
    let no_deposit =
        heights.len() < 8 || heights.iter().fold(f64::MAX, |a, &b| a.min(b)) < 2.0 * grain;
    let (sphere_contacts, wall_contacts) = world.contact_count();
    Ok(TestResult {
        inputs,
        alpha1_mean_deg: alpha1_mean.filter(|_| !no_deposit),
        alpha2_mean_deg: alpha2_mean.filter(|_| !no_deposit),
        alpha1_deg: directions.iter().map(|a| a.map(|a| a.alpha1_deg)).collect(),
        alpha2_deg: directions.iter().map(|a| a.map(|a| a.alpha2_deg)).collect(),
        directions,
        no_deposit,
        fill_mass_kg,
        column_placed,
        column_settled,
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
        profiles,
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
