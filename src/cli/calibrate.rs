//! `repose calibrate`: a calibration (or sweep) run locally through the service's worker.

use std::path::PathBuf;

use super::{CliError, FidelityArgs, LogFormat, default_workers, init_logging, read, runtime};
use crate::calibration::Objective;
use crate::material::{self, BundledMaterial};
use crate::service::{self, Database, Limits, RunThreads, request::JobRequest};

#[derive(Debug, clap::Args)]
pub struct CalibrateArgs {
    /// Material file (JSON); default the bundled M2 (embedded in the binary).
    #[arg(long)]
    pub material: Option<PathBuf>,
    /// Sweep these friction angles [deg] (comma-separated) instead of calibrating; default
    /// none: calibrate.
    #[arg(long, value_delimiter = ',')]
    pub friction_deg: Vec<f64>,
    /// Seeds 1..=N at every friction angle; default 3.
    #[arg(long)]
    pub replicates: Option<u32>,
    /// Calibration objective; default combined.
    #[arg(long, value_enum)]
    pub objective: Option<Objective>,
    /// Range searched, LO,HI [deg]; default the material's test.friction_range_deg.
    #[arg(long, value_delimiter = ',')]
    pub friction_range_deg: Vec<f64>,
    /// Evenly spaced angles of the first stage; default 5.
    #[arg(long)]
    pub design_points: Option<u32>,
    /// Angles added by each adaptive step; default 2.
    #[arg(long)]
    pub step_points: Option<u32>,
    /// Stop once the interval is narrower than this [deg]; default 2.
    #[arg(long)]
    pub target_interval_deg: Option<f64>,
    /// Runs the calibration may use in all; default 15 x replicates.
    #[arg(long)]
    pub max_runs: Option<u32>,
    #[command(flatten)]
    pub fidelity: FidelityArgs,
    /// Simulations run at once, and threads in all; default the machine's cores.
    #[arg(long)]
    pub workers: Option<usize>,
    /// How the simulations share the threads: one pool for all (shared), or one thread each
    /// while runs wait (auto).
    #[arg(long, value_enum, default_value_t = RunThreads::Shared)]
    pub run_threads: RunThreads,
    /// Folder for runs.csv, summary.csv, job.json, the figures (angles.svg, grading.svg,
    /// restitution.svg) and each run's deposit (deposits/<friction_deg>_<seed>.svg).
    #[arg(long, default_value = "out/calibration")]
    pub out: PathBuf,
    /// Log format on standard error: text lines, or JSON lines for a log collector.
    #[arg(long, value_enum, default_value_t = LogFormat::Text)]
    pub log_format: LogFormat,
}

/// The request `repose calibrate` submits, from its flags.
fn calibrate_request(args: &CalibrateArgs, material_id: String) -> Result<JobRequest, CliError> {
    let range = match args.friction_range_deg.as_slice() {
        [] => None,
        [lo, hi] => Some([*lo, *hi]),
        _ => {
            return Err(CliError::flag(
                "--friction-range-deg",
                "give two angles, LO,HI",
            ));
        }
    };
    let sweep = !args.friction_deg.is_empty();
    let fidelity = match serde_json::to_value(args.fidelity.fidelity()) {
        Ok(serde_json::Value::Object(m)) => m,
        _ => {
            return Err(CliError::failed(
                "the fidelity knobs cannot be written as JSON",
            ));
        }
    };
    Ok(JobRequest {
        material_id,
        kind: Some(if sweep {
            service::request::JobKind::Sweep
        } else {
            service::request::JobKind::Calibration
        }),
        friction_deg: sweep.then(|| service::request::FrictionDeg::List(args.friction_deg.clone())),
        replicates: args.replicates,
        objective: args.objective,
        friction_range_deg: range,
        design_points: args.design_points,
        step_points: args.step_points,
        target_interval_deg: args.target_interval_deg,
        max_runs: args.max_runs,
        fidelity: Some(fidelity),
        ..JobRequest::default()
    })
}

/// A refused request as the command line names it: the field `fidelity.fill_mass_fraction`
/// is the flag `--fill-mass-fraction` (the material's fields keep their path); the API's body,
/// with the flag added, is the error's JSON.
fn api_error(material: Option<&str>, e: &service::error::ApiError) -> CliError {
    let mut body = e.body();
    let message = body
        .get("error")
        .and_then(|m| m.as_str())
        .map_or_else(|| e.to_string(), str::to_string);
    let mut error = if e.status().is_server_error() {
        CliError::failed(message)
    } else {
        CliError::input(message)
    };
    if let Some(field) = body.get("field").and_then(|f| f.as_str()) {
        error.field = Some(match material {
            Some(file) => format!("{file}: {field}"),
            None => {
                let flag = format!(
                    "--{}",
                    field.trim_start_matches("fidelity.").replace('_', "-")
                );
                body["flag"] = serde_json::Value::String(flag.clone());
                flag
            }
        });
    }
    error.with_json(Some(body))
}

pub fn run_calibrate(args: &CalibrateArgs) -> Result<(), CliError> {
    init_logging(args.log_format);
    let text = match &args.material {
        Some(file) => read("--material", file)?,
        None => material::bundled_json(BundledMaterial::M2),
    };
    let rt = runtime()?;
    rt.block_on(calibrate_locally(args, &text))
}

/// Each run's deposit figure as `<friction_deg>_<seed>.svg` (the service's run key) in `dir`;
/// runs without a deposit are skipped, named on stderr.
fn write_deposit_figures(name: &str, runs: &[service::db::RunRow], dir: &std::path::Path) {
    if let Err(e) = std::fs::create_dir_all(dir) {
        eprintln!("cannot create {}: {e}", dir.display());
        return;
    }
    for run in runs {
        let title = format!("{name}, phi_mu {} deg, seed {}", run.friction_deg, run.seed);
        super::plot::write_or_warn(
            &dir.join(format!("{}_{}.svg", run.friction_deg, run.seed)),
            service::results::deposit_figure(&title, run),
        );
    }
}

/// Submits the job to an in-memory store and executes it with the service's worker; writes
/// the files; a job that did not succeed is a failed run.
async fn calibrate_locally(args: &CalibrateArgs, text: &str) -> Result<(), CliError> {
    let fail = |message: String| CliError::failed(format!("calibrate: {message}"));
    let store = service::Store::open(&Database::Memory)
        .await
        .map_err(|e| fail(e.to_string()))?;
    let worker = service::Worker::new(
        store.clone(),
        args.workers.unwrap_or_else(default_workers),
        args.run_threads,
        service::DEFAULT_LEASE,
    )
    .map_err(|e| fail(e.to_string()))?;
    // Local runs protect no shared host: only the queue of one job is bounded.
    let state = service::AppState::new(
        store.clone(),
        Limits {
            max_body_bytes: usize::MAX,
            max_runs_per_job: usize::MAX,
            max_spheres_per_run: usize::MAX,
            max_queued_jobs: 1,
            ..Limits::default()
        },
        Some(worker.clone()),
        None,
    );
    let material_name = args
        .material
        .as_ref()
        .map_or_else(|| "the bundled M2".to_string(), |f| f.display().to_string());
    let (material, _) = service::app::submit_material(&state, text)
        .await
        .map_err(|e| api_error(Some(&material_name), &e))?;
    let request = calibrate_request(args, material.id)?;
    let job = service::app::submit_job(&state, &request)
        .await
        .map_err(|e| api_error(None, &e))?;
    worker.run_until_over(&job.id).await.map_err(fail)?;
    let job = store
        .job(&job.id)
        .await
        .map_err(|e| fail(e.to_string()))?
        .ok_or_else(|| fail("the job vanished".to_string()))?;
    let runs = store.runs(&job.id).await.map_err(|e| fail(e.to_string()))?;
    let kind = if request.friction_deg.is_some() {
        service::request::JobKind::Sweep
    } else {
        service::request::JobKind::Calibration
    };
    let summary = service::results::JobSummary::new(kind, &runs, None);
    let answer = job.summary.as_deref().and_then(service::results::answer_of);
    if let Some(a) = &answer {
        eprintln!("{}", service::results::answer_text(a));
    }
    let status = job.status.clone();
    let job_request = job.request.clone();
    let view = service::app::job_view(&state, job)
        .await
        .map_err(|e| fail(e.to_string()))?;
    let json = serde_json::to_string_pretty(&view).unwrap_or_default();
    let files = [
        ("runs.csv", service::results::runs_csv(&runs)),
        (
            "summary.csv",
            service::results::summary_csv(&summary.frictions, answer.as_ref()),
        ),
        ("job.json", Ok(json.clone())),
    ];
    std::fs::create_dir_all(&args.out)
        .map_err(|e| fail(format!("cannot create {}: {e}", args.out.display())))?;
    for (name, content) in files {
        let content = content.map_err(|e| fail(format!("cannot write {name}: {e}")))?;
        let path = args.out.join(name);
        std::fs::write(&path, content)
            .map_err(|e| fail(format!("cannot write {}: {e}", path.display())))?;
    }
    let spec: Option<service::request::JobSpec> = serde_json::from_str(&job_request).ok();
    // Checked once here (the check integrates every template's mass), for every figure.
    let checked = material::check(text).1;
    if let (Some(spec), Some(material)) = (spec, &checked) {
        super::plot::write_or_warn(
            &args.out.join("angles.svg"),
            service::results::angles_figure(
                &material.definition.name,
                &service::results::angles(&runs),
                material,
                &service::results::AnglesPlan::of(&spec),
            ),
        );
        super::plot::material_figures(material, &args.out);
    }
    let name = checked.map_or_else(|| "material".into(), |m| m.definition.name);
    write_deposit_figures(&name, &runs, &args.out.join("deposits"));
    println!("{json}");
    if status == "succeeded" {
        Ok(())
    } else {
        // job.json on standard output holds the details.
        Err(fail(format!("the job ended {status}")).with_json(None))
    }
}
