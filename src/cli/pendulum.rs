//! `repose pendulum`: the lab's double pendulum simulated with the material's clumps.

use std::path::PathBuf;

use super::{CliError, load_material};
use crate::material::summarise;
use crate::pendulum::{
    ContactEProblem, DEFAULT_IMPACTS, MAX_CONTACT_E, MAX_IMPACTS, PendulumSetup,
    contact_e_problems, run_pendulum,
};

#[derive(Debug, clap::Args)]
pub struct PendulumArgs {
    /// Material definition (JSON); its clumps, grading (grains at the median size), density and
    /// stiffness are used, and its pendulum records summarised beside the simulated ones.
    #[arg(long)]
    pub material: PathBuf,
    /// Impacts to simulate, 1 to 10000.
    #[arg(long, default_value_t = DEFAULT_IMPACTS)]
    pub impacts: usize,
    /// Seed of the grains drawn and of their orientations.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// The contact law's coefficient of restitution [-], in (0, 1].
    #[arg(long, default_value_t = PendulumSetup::default().restitution)]
    pub restitution: f64,
    /// Contact friction angle [deg].
    #[arg(long, default_value_t = PendulumSetup::default().friction_deg)]
    pub friction_deg: f64,
    /// String length, pivot to the grain's centre of mass [m].
    #[arg(long, default_value_t = PendulumSetup::default().string_length_m)]
    pub string_length_m: f64,
    /// A's string from the vertical at release [deg].
    #[arg(long, default_value_t = PendulumSetup::default().release_deg)]
    pub release_deg: f64,
    /// Where A's simulation starts on its swing [deg], at the speed the release gives there;
    /// the release's angle simulates the whole swing.
    #[arg(long, default_value_t = PendulumSetup::default().start_deg)]
    pub start_deg: f64,
    /// Time step as a fraction of the engine's stable limit [-].
    #[arg(long, default_value_t = PendulumSetup::default().time_step_fraction)]
    pub time_step_fraction: f64,
    /// The plane condition: the largest angle of a grain's velocity out of the swing plane
    /// after the impact for it to count [deg].
    #[arg(long, default_value_t = PendulumSetup::default().max_out_of_plane_deg)]
    pub max_out_of_plane_deg: f64,
    /// The central-impact condition: the largest share of the approach's kinetic energy
    /// carried away as rotation for an impact to count [-]; 1 keeps every impact.
    #[arg(long, default_value_t = PendulumSetup::default().max_spin_share)]
    pub max_spin_share: f64,
    /// Also calibrate the contact e [-] against the material's pendulum records: `--impacts`
    /// impacts at each of these contact e (2 to 20, ascending, in (0, 1], comma-separated),
    /// e.g. 0.5,0.7,0.9,1; default none: no calibration.
    #[arg(long, value_delimiter = ',')]
    pub calibrate_e: Vec<f64>,
}

/// Runs the campaign and prints it as JSON; bad input is an error naming the flag.
pub fn pendulum_command(args: &PendulumArgs) -> Result<(), CliError> {
    let (_, material) = load_material("--material", &args.material)?;
    if !(1..=MAX_IMPACTS).contains(&args.impacts) {
        return Err(CliError::flag(
            "--impacts",
            format!("must be in 1..={MAX_IMPACTS}"),
        ));
    }
    if !args.calibrate_e.is_empty() {
        let lab = summarise(&material.definition.restitution).summary;
        check_calibrate_e(&args.calibrate_e, lab.map_or(0, |s| s.n))?;
    }
    let setup = PendulumSetup {
        restitution: args.restitution,
        friction_deg: args.friction_deg,
        string_length_m: args.string_length_m,
        release_deg: args.release_deg,
        start_deg: args.start_deg,
        time_step_fraction: args.time_step_fraction,
        max_out_of_plane_deg: args.max_out_of_plane_deg,
        max_spin_share: args.max_spin_share,
        ..PendulumSetup::default()
    };
    if let Some(p) = setup.problems().first() {
        return Err(CliError::field_flag(p.field, p.rule));
    }
    let out = run_pendulum(
        &material,
        &setup,
        (args.impacts, args.seed),
        &args.calibrate_e,
    )
    .map_err(|e| CliError::engine(&e))?;
    println!("{}", serde_json::to_string_pretty(&out).unwrap_or_default());
    Ok(())
}

/// What the calibration of the contact e needs of `--calibrate-e`, checked before any impact
/// runs: 2 to [`MAX_CONTACT_E`] ascending values in (0, 1], and a lab of `lab_records`
/// accepted records, at least 2, to calibrate against.
fn check_calibrate_e(contact_e: &[f64], lab_records: usize) -> Result<(), CliError> {
    let why = match contact_e_problems(contact_e, lab_records).first() {
        None => return Ok(()),
        Some(ContactEProblem::Count(n)) => format!("give 2 to {MAX_CONTACT_E} contact e, got {n}"),
        Some(ContactEProblem::OutOfRange { e, .. }) => {
            format!("each contact e must be in (0, 1], got {e}")
        }
        Some(ContactEProblem::NotAscending { .. }) => "the contact e must be ascending".to_string(),
        Some(ContactEProblem::TooFewRecords(0)) => {
            "the material has no accepted pendulum record to calibrate against".to_string()
        }
        Some(ContactEProblem::TooFewRecords(_)) => {
            "the material has 1 accepted pendulum record; calibrating needs 2 or more".to_string()
        }
    };
    Err(CliError::flag("--calibrate-e", why))
}
