//! `repose plot`: the paper's figures of a material, a job's runs and a deposit as SVG files
//! (the same drawings the service serves).

use std::path::{Path, PathBuf};

use clap::Subcommand;

use super::clump::{ClumpOptions, mesh_format};
use super::{CliError, load_material};
use crate::calibration::Objective;
use crate::deposit::{DEFAULT_WINDOW_GRAINS, MeasureConfig, ProfileMode, measure, read_spheres};
use crate::figures::{self, FigureError};
use crate::material::Material;
use crate::mesh::{MeshFormat, check_solid, clump_mesh, parse_mesh};
use crate::service::results::{AnglesPlan, angles_figure, run_angles_from_csv};

#[derive(Debug, Subcommand)]
pub enum PlotCommand {
    /// Figure 2: the lab's grading and a numerical population's.
    Grading {
        /// Material file (JSON).
        #[arg(long)]
        material: PathBuf,
        /// The population's seed.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Fill mass [kg]; default the material's test fill mass.
        #[arg(long)]
        fill_mass_kg: Option<f64>,
        /// The SVG file written.
        #[arg(long, default_value = "grading.svg")]
        out: PathBuf,
    },
    /// Figure 3: alpha1 and alpha2 per friction angle from a runs.csv (of `repose calibrate`
    /// or the service), the lab's angles from the material; with --objective (or a range) also
    /// the calibration's fit, estimate, interval and flags.
    Angles {
        /// Material file (JSON): its lab angles and default friction range.
        #[arg(long)]
        material: PathBuf,
        /// runs.csv as `repose calibrate` or `GET /v1/jobs/{id}/runs.csv` write it.
        #[arg(long)]
        runs: PathBuf,
        /// Draw as a calibration with this objective; default none: a sweep (unless a range
        /// is given, then combined).
        #[arg(long, value_enum)]
        objective: Option<Objective>,
        /// The calibration's range, LO,HI [deg] (default the material's
        /// test.friction_range_deg); implies a calibration.
        #[arg(long, value_delimiter = ',')]
        friction_range_deg: Vec<f64>,
        /// The SVG file written.
        #[arg(long, default_value = "angles.svg")]
        out: PathBuf,
    },
    /// A deposit from the side in the 8 directions, with the fitted alpha1 line and the alpha2
    /// triangle on each: from spheres.csv of `repose simulate --out`, measured as
    /// `repose measure` does.
    Deposit {
        /// CSV with header x,y,z,r [m], the plate centred at the origin, its face at z = 0.
        #[arg(long)]
        spheres: PathBuf,
        /// Grain diameter the window is expressed in (the material's d50) [m].
        #[arg(long)]
        grain_diameter_m: f64,
        /// alpha1 fitting window [grain diameters].
        #[arg(long, default_value_t = DEFAULT_WINDOW_GRAINS)]
        window_grains: f64,
        /// How each direction's profile is taken from the deposit.
        #[arg(long, value_enum, default_value_t = ProfileMode::Silhouette)]
        profile: ProfileMode,
        /// Diameter of the plate [mm] (the material's test.plate_diameter_mm); default none
        /// known.
        #[arg(long)]
        plate_diameter_mm: Option<f64>,
        /// The SVG file written.
        #[arg(long, default_value = "deposit.svg")]
        out: PathBuf,
    },
    /// The templates' shapes: a Zingg diagram (S/I against I/L) over Zingg's four classes.
    Shapes {
        /// Material file (JSON).
        #[arg(long)]
        material: PathBuf,
        /// The SVG file written.
        #[arg(long, default_value = "shapes.svg")]
        out: PathBuf,
    },
    /// Figure 1: a grain's closed surface mesh (STL, OBJ, PLY; `repose stone` makes one) and
    /// the clump `repose clump` makes of it, side by side, seen along its shortest axis.
    Clump {
        /// Closed surface mesh.
        #[arg(long)]
        mesh: PathBuf,
        /// The file's format; default from its extension.
        #[arg(long, value_enum)]
        format: Option<MeshFormat>,
        #[command(flatten)]
        options: ClumpOptions,
        /// The SVG file written.
        #[arg(long, default_value = "clump.svg")]
        out: PathBuf,
    },
    /// Figure 5: the accepted restitution coefficients, the rejected records listed.
    Restitution {
        /// Material file (JSON).
        #[arg(long)]
        material: PathBuf,
        /// The JSON of `repose pendulum`: its accepted impacts' e drawn beside the lab's;
        /// default none: the lab's alone.
        #[arg(long)]
        pendulum: Option<PathBuf>,
        /// The SVG file written.
        #[arg(long, default_value = "restitution.svg")]
        out: PathBuf,
    },
}

pub fn run_plot(which: &PlotCommand) -> Result<(), CliError> {
    match which {
        PlotCommand::Grading {
            material,
            seed,
            fill_mass_kg,
            out,
        } => drawn(material, out, |m| {
            Ok(grading(
                m,
                fill_mass_kg.unwrap_or(m.definition.test.fill_mass_kg),
                *seed,
            ))
        }),
        PlotCommand::Angles {
            material,
            runs,
            objective,
            friction_range_deg,
            out,
        } => drawn(material, out, |m| {
            angles(m, runs, *objective, friction_range_deg)
        }),
        PlotCommand::Restitution {
            material,
            pendulum,
            out,
        } => drawn(material, out, |m| restitution(m, pendulum.as_deref())),
        PlotCommand::Shapes { material, out } => drawn(material, out, |m| {
            Ok(figures::shapes_svg(
                &m.definition.name,
                &m.report().templates,
                &crate::material::FRAGMENT_SHAPES,
            ))
        }),
        PlotCommand::Clump {
            mesh,
            format,
            options,
            out,
        } => write(out, clump(mesh, *format, options)?),
        PlotCommand::Deposit {
            spheres,
            grain_diameter_m,
            window_grains,
            profile,
            plate_diameter_mm,
            out,
        } => write(
            out,
            deposit(
                spheres,
                *grain_diameter_m,
                *window_grains,
                *profile,
                *plate_diameter_mm,
            )?,
        ),
    }
}

/// A figure of the material in `file`, written to `out`.
fn drawn(
    file: &Path,
    out: &Path,
    draw: impl FnOnce(&Material) -> Result<Result<String, FigureError>, CliError>,
) -> Result<(), CliError> {
    let (_, m) = load_material("--material", file)?;
    write(out, draw(&m)?)
}

fn angles(
    material: &Material,
    runs: &Path,
    objective: Option<Objective>,
    range: &[f64],
) -> Result<Result<String, FigureError>, CliError> {
    let bad = |e: String| CliError::flag("--runs", format!("{}: {e}", runs.display()));
    let text = std::fs::read_to_string(runs).map_err(|e| bad(e.to_string()))?;
    let angles = run_angles_from_csv(&text).map_err(bad)?;
    let plan = match (objective, range) {
        (None, []) => AnglesPlan::Sweep { friction_deg: None },
        (objective, [] | [_, _]) => AnglesPlan::Calibration {
            objective: objective.unwrap_or_default(),
            friction_range_deg: match range {
                [lo, hi] => [*lo, *hi],
                _ => material.definition.test.friction_range_deg,
            },
        },
        _ => {
            return Err(CliError::flag(
                "--friction-range-deg",
                "give two angles, LO,HI",
            ));
        }
    };
    Ok(angles_figure(
        &material.definition.name,
        &angles,
        material,
        &plan,
    ))
}

fn clump(
    mesh: &Path,
    format: Option<MeshFormat>,
    options: &ClumpOptions,
) -> Result<Result<String, FigureError>, CliError> {
    let name = mesh.display().to_string();
    let refused = |e: String| CliError::flag("--mesh", e);
    let format = mesh_format(format, &name)?;
    let settings = options.settings(format)?;
    let bytes = std::fs::read(mesh).map_err(|e| refused(format!("cannot read {name}: {e}")))?;
    let answer = clump_mesh(&bytes, settings).map_err(|e| refused(e.to_string()))?;
    let mut surface =
        parse_mesh(&bytes, format, settings.max_triangles).map_err(|e| refused(e.to_string()))?;
    check_solid(&mut surface).map_err(|e| refused(e.to_string()))?;
    Ok(figures::clump_svg(
        &name,
        &surface,
        &answer.report.mesh,
        &answer.spheres,
        answer.report.accuracy.volume_error,
    ))
}

fn deposit(
    spheres: &Path,
    grain_diameter_m: f64,
    window_grains: f64,
    profile: ProfileMode,
    plate_diameter_mm: Option<f64>,
) -> Result<Result<String, FigureError>, CliError> {
    let positive = |v: f64| v.is_finite() && v > 0.0;
    if !positive(grain_diameter_m) {
        return Err(CliError::flag("--grain-diameter-m", "must be positive"));
    }
    if !plate_diameter_mm.is_none_or(positive) {
        return Err(CliError::flag("--plate-diameter-mm", "must be positive"));
    }
    let balls = read_spheres(spheres)
        .map_err(|e| CliError::flag("--spheres", format!("{}: {e}", spheres.display())))?;
    let config = MeasureConfig {
        window_grains,
        mode: profile,
        plate_radius_m: plate_diameter_mm.map(|d| 0.5e-3 * d),
        ..MeasureConfig::new(grain_diameter_m)
    };
    let (profiles, directions): (Vec<_>, Vec<_>) = measure(&balls, (0.0, 0.0), 0.0, &config)
        .into_iter()
        .unzip();
    let title = spheres.display().to_string();
    Ok(figures::deposit_svg(
        &title,
        &profiles,
        &directions,
        config.plate_radius_m,
        profile,
    ))
}

fn grading(material: &Material, fill_mass_kg: f64, seed: u64) -> Result<String, FigureError> {
    let population = figures::grading_sample(material, fill_mass_kg, seed);
    figures::grading_svg(
        &material.definition.name,
        &material.grading,
        Some(&population),
    )
}

/// The restitution figure; a material without restitution data cannot be drawn (a
/// [`FigureError::NoData`]), an unreadable `--pendulum` file is an input error.
fn restitution(
    material: &Material,
    pendulum: Option<&Path>,
) -> Result<Result<String, FigureError>, CliError> {
    let Some(report) = material.report().restitution else {
        return Ok(Err(FigureError::NoData(
            "the material has no restitution data".into(),
        )));
    };
    let simulated = pendulum.map(simulated_restitution).transpose()?;
    Ok(figures::restitution_svg(
        &material.definition.name,
        &report,
        simulated.as_deref(),
    ))
}

/// The e (energy balance, as the lab's) of the accepted impacts in `repose pendulum`'s JSON.
fn simulated_restitution(file: &Path) -> Result<Vec<f64>, CliError> {
    let no_data = |e: String| CliError::flag("--pendulum", format!("{}: {e}", file.display()));
    let text = std::fs::read_to_string(file).map_err(|e| no_data(e.to_string()))?;
    let campaign: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| no_data(e.to_string()))?;
    let impacts = campaign["impacts"]
        .as_array()
        .ok_or_else(|| no_data("no impacts".into()))?;
    Ok(impacts
        .iter()
        .map(|i| &i[2])
        .filter(|i| i["accepted"].as_bool() == Some(true))
        .filter_map(|i| i["result"]["e_energy"].as_f64())
        .collect())
}

/// Writes `svg` to `path` and names it on stderr. A figure with nothing to draw is an input
/// error (exit 2: the data lacks it); one that fails to draw or cannot be written, a failed
/// run (exit 1).
pub(super) fn write(path: &Path, svg: Result<String, FigureError>) -> Result<(), CliError> {
    let svg = svg.map_err(|e| match e {
        FigureError::NoData(_) => CliError::input(format!("{}: {e}", path.display())),
        FigureError::Draw(_) => CliError::failed(format!("{}: {e}", path.display())),
    })?;
    std::fs::write(path, svg).map_err(|e| CliError::write(path, e))?;
    eprintln!("wrote {}", path.display());
    Ok(())
}

/// [`write`] for a figure beside a command's main output: a failure is named on stderr
/// (`warning: ...`) and the command goes on.
pub(super) fn write_or_warn(path: &Path, svg: Result<String, FigureError>) {
    if let Err(e) = write(path, svg) {
        eprintln!("warning: {e}");
    }
}

/// The material's figures (grading of seed 1, restitution) into `dir`, beside a calibration's
/// CSV files; a figure that cannot be drawn is named on stderr and skipped.
pub(super) fn material_figures(material: &Material, dir: &Path) {
    write_or_warn(
        &dir.join("grading.svg"),
        grading(material, material.definition.test.fill_mass_kg, 1),
    );
    let figure =
        restitution(material, None).unwrap_or_else(|e| Err(FigureError::NoData(e.to_string())));
    write_or_warn(&dir.join("restitution.svg"), figure);
}
