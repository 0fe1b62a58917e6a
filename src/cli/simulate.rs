//! The deposit commands: run one cylinder-lift test, re-measure a saved deposit.

use std::path::PathBuf;

use super::{CliError, FidelityArgs, load_material};
use crate::deposit::{
    self, DEFAULT_WINDOW_GRAINS, MeasureConfig, ParticleModel, ProfileMode, ProgressUpdate,
    TestInputs,
};
use crate::material::Material;

/// What names one test: the material, the contact friction, restitution, seed, particle model
/// and fidelity (shared by `simulate` and `export lammps`).
#[derive(Debug, clap::Args)]
pub struct TestArgs {
    /// Material file (JSON).
    #[arg(long)]
    pub material: PathBuf,
    /// Contact friction angle phi_mu [deg].
    #[arg(long)]
    pub friction_deg: f64,
    /// The contact law's restitution coefficient [-]; default the material's contact e (its
    /// calibrated restitution.contact_e, else the mean of its accepted lab records, else 0.9).
    #[arg(long)]
    pub restitution: Option<f64>,
    /// Seed of the test's grains (drawn, oriented and placed).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Clumps, or their volume-equivalent spheres.
    #[arg(long, value_enum, default_value_t = ParticleModel::Clumps)]
    pub particles: ParticleModel,
    #[command(flatten)]
    pub fidelity: FidelityArgs,
}

impl TestArgs {
    /// The material and the test's inputs, not yet checked ([`check_inputs`]); an unreadable
    /// or invalid material is an input error.
    pub fn load(&self) -> Result<(Material, TestInputs), CliError> {
        let (_, material) = load_material("--material", &self.material)?;
        let mut inputs = TestInputs::for_material(
            &material,
            self.friction_deg,
            self.seed,
            self.fidelity.fidelity(),
        );
        if let Some(e) = self.restitution {
            inputs.restitution = e;
        }
        inputs.particles = self.particles;
        Ok((material, inputs))
    }
}

/// Refuses out-of-range inputs: the first one, named as on the command line.
pub fn check_inputs(inputs: &TestInputs) -> Result<(), CliError> {
    match inputs.problems().first() {
        Some((field, rule)) => Err(CliError::field_flag(field, *rule)),
        None => Ok(()),
    }
}

/// A progress line on stderr at most every 2 s of wall time (none when `quiet`): the phase,
/// its simulated time, the wall time and the ETA.
pub fn progress_line(quiet: bool) -> impl FnMut(&ProgressUpdate) {
    let started = std::time::Instant::now();
    let mut last = 0.0;
    move |u: &ProgressUpdate| {
        let wall = started.elapsed().as_secs_f64();
        if !quiet && wall - last > 2.0 {
            last = wall;
            let eta = match (u.eta_wall_s, u.eta_bound_wall_s) {
                (Some(s), _) => format!("ETA {s:.0} s"),
                (None, Some(b)) => format!("ETA: when at rest, at most {b:.0} s"),
                (None, None) => "ETA: when at rest".to_string(),
            };
            eprintln!(
                "{}: simulated {:.3} s in this phase, wall {wall:.0} s, {eta}",
                u.phase, u.simulated_s
            );
        }
    }
}

#[derive(Debug, clap::Args)]
pub struct SimulateArgs {
    #[command(flatten)]
    pub test: TestArgs,
    /// Folder for the final state (clumps.csv, spheres.csv, spheres.vtk, profiles.csv) and
    /// its figure (deposit.svg); default none: the JSON alone.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// alpha1 fitting window [grain diameters d50].
    #[arg(long, default_value_t = DEFAULT_WINDOW_GRAINS)]
    pub window_grains: f64,
    /// How each direction's profile is taken from the deposit.
    #[arg(long, value_enum, default_value_t = ProfileMode::Silhouette)]
    pub profile: ProfileMode,
    /// No progress line on stderr.
    #[arg(long)]
    pub quiet: bool,
}

#[derive(Debug, clap::Args)]
pub struct MeasureArgs {
    /// CSV with header x,y,z,r [m], the plate centred at the origin, its face at z = 0.
    #[arg(long)]
    pub spheres: PathBuf,
    /// Grain diameter the window is expressed in (the material's d50) [m].
    #[arg(long)]
    pub grain_diameter_m: f64,
    /// alpha1 fitting windows to report [grain diameters] (comma-separated).
    #[arg(long, value_delimiter = ',', default_values_t = [DEFAULT_WINDOW_GRAINS])]
    pub window_grains: Vec<f64>,
    /// How each direction's profile is taken from the deposit.
    #[arg(long, value_enum, default_value_t = ProfileMode::Silhouette)]
    pub profile: ProfileMode,
    /// Azimuths of the first of the 8 directions to report [deg] (0: the directions of
    /// `simulate`; others show how much the choice of directions alone moves the means).
    #[arg(long, value_delimiter = ',', default_values_t = [0.0])]
    pub direction_offset_deg: Vec<f64>,
    /// Diameter of the plate the deposit stands on [mm] (the material's
    /// test.plate_diameter_mm): alpha2's radius is then the plate's where the deposit covers
    /// it; default none known (every radius is the silhouette's foot).
    #[arg(long)]
    pub plate_diameter_mm: Option<f64>,
}

pub fn run_simulate(args: &SimulateArgs) -> Result<(), CliError> {
    let (material, mut inputs) = args.test.load()?;
    inputs.measure.window_grains = args.window_grains;
    inputs.measure.mode = args.profile;
    check_inputs(&inputs)?;
    let mut progress = progress_line(args.quiet);
    let result = deposit::run_test(&material, &inputs, &mut progress, None)
        .map_err(|e| CliError::engine(&e))?;
    if let Some(dir) = &args.out {
        deposit::write_state(&result, dir).map_err(|e| CliError::write(dir, e))?;
        let title = format!(
            "{}, phi_mu {} deg, seed {}",
            material.definition.name, inputs.friction_deg, inputs.seed
        );
        super::plot::write_or_warn(
            &dir.join("deposit.svg"),
            crate::figures::deposit_svg(
                &title,
                &result.profiles,
                &result.directions,
                result.inputs.measure.plate_radius_m,
                inputs.measure.mode,
            ),
        );
    }
    println!(
        "{}",
        serde_json::to_string_pretty(&result).unwrap_or_default()
    );
    Ok(())
}

pub fn run_measure(args: &MeasureArgs) -> Result<(), CliError> {
    let spheres = deposit::read_spheres(&args.spheres)
        .map_err(|e| CliError::flag("--spheres", format!("{}: {e}", args.spheres.display())))?;
    let positive = |v: f64| v.is_finite() && v > 0.0;
    if !positive(args.grain_diameter_m) {
        return Err(CliError::flag("--grain-diameter-m", "must be positive"));
    }
    if !args.plate_diameter_mm.is_none_or(positive) {
        return Err(CliError::flag("--plate-diameter-mm", "must be positive"));
    }
    let configs = args.window_grains.iter().flat_map(|&w| {
        args.direction_offset_deg
            .iter()
            .map(move |&offset| (w, offset))
    });
    let results: Vec<serde_json::Value> = configs
        .map(|(w, offset)| {
            let config = MeasureConfig {
                window_grains: w,
                mode: args.profile,
                direction_offset_deg: offset,
                plate_radius_m: args.plate_diameter_mm.map(|d| 0.5e-3 * d),
                ..MeasureConfig::new(args.grain_diameter_m)
            };
            let angles: Vec<_> = deposit::measure(&spheres, (0.0, 0.0), 0.0, &config)
                .into_iter()
                .map(|(_, a)| a)
                .collect();
            let (alpha1_mean, alpha2_mean) = deposit::mean_angles(&angles);
            serde_json::json!({
                "window_grains": w,
                "direction_offset_deg": offset,
                "alpha1_mean_deg": alpha1_mean,
                "alpha2_mean_deg": alpha2_mean,
                "directions": angles,
            })
        })
        .collect();
    println!(
        "{}",
        serde_json::to_string_pretty(&results).unwrap_or_default()
    );
    Ok(())
}
