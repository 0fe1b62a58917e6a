//! `repose pendulum`: the lab's double pendulum simulated with the material's clumps.

use std::path::PathBuf;
use std::process::ExitCode;

use super::load_material;
use crate::material::summarise;
use crate::pendulum::{DEFAULT_IMPACTS, MAX_IMPACTS, PendulumSetup, run_pendulum};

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
    /// The contact law's coefficient of restitution, in (0, 1].
    #[arg(long, default_value_t = PendulumSetup::default().restitution)]
    pub restitution: f64,
    /// Contact friction angle \[deg\].
    #[arg(long, default_value_t = PendulumSetup::default().friction_deg)]
    pub friction_deg: f64,
    /// String length, pivot to the grain's centre of mass \[m\].
    #[arg(long, default_value_t = PendulumSetup::default().string_length_m)]
    pub string_length_m: f64,
    /// A's string from the vertical at release \[deg\].
    #[arg(long, default_value_t = PendulumSetup::default().release_deg)]
    pub release_deg: f64,
    /// Where A's simulation starts on its swing \[deg\], at the speed the release gives there;
    /// the release's angle simulates the whole swing.
    #[arg(long, default_value_t = PendulumSetup::default().start_deg)]
    pub start_deg: f64,
    /// Time step as a fraction of the engine's stable limit.
    #[arg(long, default_value_t = PendulumSetup::default().time_step_fraction)]
    pub time_step_fraction: f64,
    /// The plane condition: the largest angle of a grain's velocity out of the swing plane
    /// after the impact for it to count \[deg\].
    #[arg(long, default_value_t = PendulumSetup::default().max_out_of_plane_deg)]
    pub max_out_of_plane_deg: f64,
    /// The central-impact condition: the largest share of the approach's kinetic energy
    /// carried away as rotation for an impact to count [-]; 1 keeps every impact.
    #[arg(long, default_value_t = PendulumSetup::default().max_spin_share)]
    pub max_spin_share: f64,
    /// Also calibrate the contact e against the material's pendulum records: `--impacts`
    /// impacts at each of these contact e (ascending, comma-separated), e.g. 0.5,0.7,0.9,1.
    #[arg(long, value_delimiter = ',')]
    pub calibrate_e: Vec<f64>,
}

/// Runs the campaign and prints it as JSON; bad input exits 2 with a JSON error naming the
/// flag.
pub fn pendulum_command(args: &PendulumArgs) -> ExitCode {
    let (_, material) = match load_material(&args.material) {
        Ok(m) => m,
        Err(code) => return code,
    };
    if !(1..=MAX_IMPACTS).contains(&args.impacts) {
        return bad("--impacts", &format!("must be in 1..={MAX_IMPACTS}"));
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
    if !args.calibrate_e.is_empty()
        && summarise(&material.definition.restitution)
            .summary
            .is_none()
    {
        return bad(
            "--calibrate-e",
            "the material has no accepted pendulum record to calibrate against",
        );
    }
    let calibrate_e = &args.calibrate_e;
    let out = match run_pendulum(&material, &setup, (args.impacts, args.seed), calibrate_e) {
        Ok(out) => out,
        // The calibration's own refusals (too few contact e, too few accepted impacts).
        Err(e)
            if e.to_string().contains("pendulum calibration")
                || e.to_string().contains("contact e") =>
        {
            return bad("--calibrate-e", &e.to_string());
        }
        Err(e) => return bad("pendulum", &e.to_string()),
    };
    println!("{}", serde_json::to_string_pretty(&out).unwrap_or_default());
    ExitCode::SUCCESS
}

fn bad(flag: &str, why: &str) -> ExitCode {
    println!("{}", serde_json::json!({ "flag": flag, "error": why }));
    ExitCode::from(2)
}
