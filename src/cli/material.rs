//! The material commands: check a definition, generate a population, write the bundled
//! materials.

use std::path::PathBuf;

use clap::Subcommand;

use super::{CliError, invalid_material, load_material, read};
use crate::material::{self, BundleOptions, BundledMaterial};
use crate::tables;

#[derive(Debug, Subcommand)]
pub enum MaterialCommand {
    /// Validate a material file and print every derived quantity (JSON; exit 2 when invalid).
    Check {
        /// Material file (JSON).
        file: PathBuf,
        /// A human-readable table instead of JSON.
        #[arg(long)]
        table: bool,
    },
    /// Generate the particle population and compare its grading with the target.
    Population {
        /// Material file (JSON).
        file: PathBuf,
        /// Seed of the population's draw.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Fill mass [kg]; default the material's test fill mass.
        #[arg(long)]
        fill_mass_kg: Option<f64>,
        /// A human-readable table instead of JSON.
        #[arg(long)]
        table: bool,
    },
    /// A material whose clump templates are made from a folder of scanned grains' meshes (one
    /// template per .stl, .obj or .ply file, named by the file), everything else taken from a
    /// base material; each template's report (the mesh's properties, the clump's accuracy) is
    /// written beside it.
    FromMeshes {
        /// Folder of closed surface meshes.
        #[arg(long)]
        meshes: PathBuf,
        /// Material file whose other fields (grading, elasticity, tests) the new one keeps.
        #[arg(long)]
        base: PathBuf,
        /// The new material file.
        #[arg(long)]
        out: PathBuf,
        /// Folder for the reports, `<template>.json` each; default `<out>.reports`.
        #[arg(long)]
        reports: Option<PathBuf>,
        #[command(flatten)]
        options: super::clump::ClumpOptions,
    },
    /// Write the bundled example materials (M1, M2, M3) as JSON into a folder, generated
    /// afresh: with the defaults, bit for bit the committed files.
    Bundle {
        /// Folder the files (m1.json, m2.json, m3.json) are written to.
        #[arg(long, default_value = "examples/materials")]
        out: PathBuf,
        /// Only this material; default all three.
        #[arg(long, value_enum)]
        only: Option<BundledMaterial>,
        /// Clump templates per material.
        #[arg(long, default_value_t = BundleOptions::default().templates)]
        templates: usize,
        /// Spheres per clump (power crust).
        #[arg(long, default_value_t = BundleOptions::default().spheres)]
        spheres: usize,
        /// Smallest sphere radius as a fraction of a stone's long dimension L [-].
        #[arg(long, default_value_t = BundleOptions::default().min_radius)]
        min_radius: f64,
    },
    /// Simulate a material's lab deposit records: a twin lab of `--tests` cylinder-lift tests
    /// at a known friction angle (seeds 1000001 on, which no calibration uses), written as JSON;
    /// `repose material bundle` takes the bundled materials' records from
    /// examples/materials/twin/.
    Twin {
        /// Material file (JSON); this or --bundled is required.
        #[arg(long, conflicts_with = "bundled", required_unless_present = "bundled")]
        material: Option<PathBuf>,
        /// A bundled material (as embedded in the binary); this or --material is required.
        #[arg(long, value_enum)]
        bundled: Option<BundledMaterial>,
        /// Contact friction angle the tests run at [deg].
        #[arg(long, default_value_t = 30.0)]
        friction_deg: f64,
        /// Lab tests (each of eight directions), 1 to 32.
        #[arg(long, default_value_t = 2)]
        tests: usize,
        /// Seed of the first test, the next ones +1 each. Seeds from 1 up to a calibration's
        /// run budget are its runs' own: a twin's tests should not share them.
        #[arg(long, default_value_t = crate::deposit::TWIN_FIRST_SEED)]
        first_seed: u64,
        /// The records' file (JSON).
        #[arg(long)]
        out: PathBuf,
        /// Also write each test's final deposit into DIR/seed-S (as `repose simulate --out`
        /// does), to re-measure with `repose measure`; default none: the records alone.
        #[arg(long)]
        states: Option<PathBuf>,
        #[command(flatten)]
        fidelity: super::FidelityArgs,
    },
}

pub fn run_material(which: MaterialCommand) -> Result<(), CliError> {
    match which {
        MaterialCommand::Check { file, table } => {
            let text = read("FILE", &file)?;
            let (report, _) = material::check(&text);
            if table {
                print!("{}", tables::check(&report));
            } else {
                println!(
                    "{}",
                    serde_json::to_string_pretty(&report).unwrap_or_default()
                );
            }
            if report.valid {
                Ok(())
            } else {
                // The report, printed above, is the command's output either way.
                Err(invalid_material(&file.display().to_string(), &report).with_json(None))
            }
        }
        MaterialCommand::Population {
            file,
            seed,
            fill_mass_kg,
            table,
        } => {
            let (_, material) = load_material("FILE", &file)?;
            let fill = fill_mass_kg.unwrap_or(material.definition.test.fill_mass_kg);
            if !(fill.is_finite() && fill > 0.0) {
                return Err(CliError::flag(
                    "--fill-mass-kg",
                    format!("must be a positive mass in kg, got {fill}"),
                ));
            }
            let population = material.population(fill, seed);
            if table {
                print!("{}", tables::population(&population));
            } else {
                let out = serde_json::json!({
                    "seed": population.seed,
                    "grains": population.grains.len(),
                    "total_mass_kg": population.total_mass_kg,
                    "curve": population.curve,
                    "max_deviation_pct": population.max_deviation_pct,
                    "numerical": population.numerical,
                    "relative_errors": population.relative_errors,
                });
                println!("{}", serde_json::to_string_pretty(&out).unwrap_or_default());
            }
            Ok(())
        }
        MaterialCommand::FromMeshes {
            meshes,
            base,
            out,
            reports,
            options,
        } => from_meshes(&meshes, &base, &out, reports, &options),
        MaterialCommand::Twin {
            material,
            bundled,
            friction_deg,
            tests,
            first_seed,
            out,
            states,
            fidelity,
        } => twin(
            material.as_deref(),
            bundled,
            (friction_deg, tests, first_seed, fidelity.fidelity()),
            &out,
            states.as_deref(),
        ),
        MaterialCommand::Bundle {
            out,
            only,
            templates,
            spheres,
            min_radius,
        } => {
            let options = BundleOptions {
                templates,
                spheres,
                min_radius,
            };
            if let Some(problem) = options.problem() {
                // The library words its bundle problems as `--flag: why`.
                return Err(CliError::input(problem));
            }
            std::fs::create_dir_all(&out).map_err(|e| CliError::write(&out, e))?;
            for (m, name) in [
                (BundledMaterial::M1, "m1.json"),
                (BundledMaterial::M2, "m2.json"),
                (BundledMaterial::M3, "m3.json"),
            ] {
                if only.is_some_and(|o| o != m) {
                    continue;
                }
                let path = out.join(name);
                let json = material::generated_json(m, &options).map_err(CliError::input)?;
                std::fs::write(&path, json).map_err(|e| CliError::write(&path, e))?;
                println!("wrote {}", path.display());
            }
            Ok(())
        }
    }
}

/// Most tests a twin lab may simulate (a lab runs a few).
const MAX_TWIN_TESTS: usize = 32;

fn twin(
    file: Option<&std::path::Path>,
    bundled: Option<BundledMaterial>,
    (friction_deg, tests, first_seed, fidelity): (f64, usize, u64, crate::deposit::Fidelity),
    out: &std::path::Path,
    states: Option<&std::path::Path>,
) -> Result<(), CliError> {
    if !(1..=MAX_TWIN_TESTS).contains(&tests) {
        return Err(CliError::flag(
            "--tests",
            format!("between 1 and {MAX_TWIN_TESTS} lab tests"),
        ));
    }
    let material = match (file, bundled) {
        (Some(file), _) => load_material("--material", file)?.1,
        (None, Some(m)) => material::Material::new(material::bundled_material(m))
            .map_err(|e| CliError::flag("--bundled", e.to_string()))?,
        (None, None) => return Err(CliError::flag("--material or --bundled", "which material")),
    };
    let done = |r: &crate::deposit::TestResult| {
        let phases = [&r.fill, &r.lift, &r.rest];
        eprintln!(
            "seed {}: alpha1 {:.2} deg, alpha2 {:.2} deg, {:.3} kg on the plate, {} spheres, \
             dt {:.3e} s; fill, lift, rest: steps {:?}, wall {:?} s",
            r.inputs.seed,
            r.alpha1_mean_deg.unwrap_or(f64::NAN),
            r.alpha2_mean_deg.unwrap_or(f64::NAN),
            r.mass_on_plate_kg,
            r.spheres,
            r.time_step_s,
            phases.map(|p| p.steps),
            phases.map(|p| p.wall_s.round()),
        );
        if let Some(dir) = states {
            let dir = dir.join(format!("seed-{}", r.inputs.seed));
            if let Err(e) = crate::deposit::write_state(r, &dir) {
                eprintln!("cannot write the deposit into {}: {e}", dir.display());
            }
        }
    };
    let records = crate::deposit::twin_records(
        &material,
        (friction_deg, tests, first_seed),
        fidelity,
        &done,
    )
    .map_err(|e| match e {
        crate::deposit::TwinError::Input { field, rule } => CliError::field_flag(field, rule),
        e => CliError::failed(e.to_string()),
    })?;
    let json = serde_json::to_string_pretty(&records).unwrap_or_default() + "\n";
    std::fs::write(out, json).map_err(|e| CliError::write(out, e))?;
    eprintln!("wrote {}", out.display());
    Ok(())
}

fn from_meshes(
    dir: &std::path::Path,
    base: &std::path::Path,
    out: &std::path::Path,
    reports: Option<PathBuf>,
    options: &super::clump::ClumpOptions,
) -> Result<(), CliError> {
    use crate::mesh::{MeshFormat, clump_mesh};
    let (_, base_material) = load_material("--base", base)?;
    let mut files: Vec<(PathBuf, MeshFormat)> = std::fs::read_dir(dir)
        .map_err(|e| CliError::flag("--meshes", format!("cannot read {}: {e}", dir.display())))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter_map(|p| MeshFormat::from_name(&p.display().to_string()).map(|f| (p, f)))
        .collect();
    files.sort_by(|a, b| a.0.cmp(&b.0));
    if files.is_empty() {
        return Err(CliError::flag(
            "--meshes",
            format!("no .stl, .obj or .ply file in {}", dir.display()),
        ));
    }
    let reports = reports.unwrap_or_else(|| PathBuf::from(format!("{}.reports", out.display())));
    std::fs::create_dir_all(&reports).map_err(|e| CliError::write(&reports, e))?;
    let mut definition = base_material.definition.clone();
    definition.clumps.clear();
    for (path, format) in files {
        let name = path
            .file_stem()
            .map_or_else(|| "grain".into(), |s| s.to_string_lossy().into_owned());
        let settings = options.settings(format)?;
        let answer = std::fs::read(&path)
            .map_err(|e| e.to_string())
            .and_then(|b| clump_mesh(&b, settings).map_err(|e| e.to_string()))
            .map_err(|e| CliError::flag("--meshes", format!("{}: {e}", path.display())))?;
        let report = reports.join(format!("{name}.json"));
        let json = serde_json::to_string_pretty(&answer.report).unwrap_or_default();
        std::fs::write(&report, json + "\n").map_err(|e| CliError::write(&report, e))?;
        eprintln!(
            "{name}: {} spheres, volume error {:+.3}, Dice {:.3}",
            answer.spheres.len(),
            answer.report.accuracy.volume_error,
            answer.report.accuracy.dice
        );
        definition.clumps.push(material::ClumpShape {
            name,
            spheres: answer.spheres,
            weight: None,
            source_volume: Some(answer.report.mesh.volume),
        });
    }
    let text = serde_json::to_string_pretty(&definition).unwrap_or_default();
    let (report, valid) = material::check(&text);
    if valid.is_none() {
        return Err(invalid_material(
            &format!("the material made of {}", dir.display()),
            &report,
        ));
    }
    std::fs::write(out, text + "\n").map_err(|e| CliError::write(out, e))?;
    eprintln!("wrote {} and {}", out.display(), reports.display());
    println!(
        "{}",
        serde_json::to_string_pretty(&report).unwrap_or_default()
    );
    Ok(())
}
