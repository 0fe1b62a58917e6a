//! The fidelity report: the cylinder-lift test at a reference fidelity and at cheaper settings
//! (one knob at a time, and in combinations), every setting on the same seeds; the wall time and
//! steps of each against the change of the mean deposit angles, with the seed-to-seed spread at
//! the reference as the noise floor (a change smaller than the spread cannot be told from
//! noise with these seeds).

use std::fs::OpenOptions;
use std::path::Path;
use std::sync::Mutex;

use plotters::prelude::*;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::deposit::{Fidelity, TestInputs, dense_mean_angles, run_test};
use crate::material::{Material, Summary};

/// The largest change of a mean angle the report accepts for a default [deg].
pub const ACCEPTED_ERROR_DEG: f64 = 0.5;

/// Every test is also measured along this many sets of the 8 directions (32 directions): on a
/// 15% deposit of M2 a test's 8-direction mean alpha1 differs from its 32-direction mean by sd
/// 0.6 deg (up to 1.4 on a bad deposit), reading noise the 32 directions mostly remove
/// (BENCHMARKS.md 4.4).
pub const DENSE_DIRECTION_SETS: usize = 4;

/// How much the report runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FidelityMode {
    /// A reduced scene (8% of the fill: 6% is too little to heap on every seed) at the cheap
    /// knobs of [`QUICK_BASE`] as the reference, and one knob at a time moved to its default
    /// (stiffer, slower lift), to a finer step (0.2, the default before BENCHMARKS.md 5.10) or
    /// further (fewer spheres, higher rest threshold, freezing): minutes, to rerun after every
    /// engine change.
    Quick,
    /// The real stiffness (stiffness scale 1) at time step 0.2 as the reference, everything
    /// else at the defaults; against it the defaults, and the defaults with one knob changed
    /// (stiffness, time step, spheres per clump, fill, lift, rest threshold, freezing) or three
    /// at once, on a larger fill: every row's change is what that setting would cost a
    /// calibration against the real material stiffness. Only the reference pays the real
    /// stiffness's steps (3.2x those of 1e-1 per simulated second); a reference strict in every
    /// knob would make every row pay them.
    Full,
    /// The default stiffness against a 10x stiffer reference, everything else at the defaults,
    /// on the full plan's fill: the stiffness check of the scene's defaults, which needs many
    /// seeds (run it with `--resume` across sessions).
    Stiffness,
    /// The full plan's reference (the real stiffness) against the defaults alone, on its fill:
    /// the seeds the real stiffness's error needs, without the full plan's other rows; its
    /// tests are the full plan's, shared through `--resume` in one folder.
    RealStiffness,
    /// The defaults as the reference against the shortcuts that could replace them (freezing,
    /// a faster lift, a higher rest threshold), on the full plan's fill,
    /// for many seeds; its reference tests are the stiffness plan's "the defaults", shared
    /// through `--resume` in one folder.
    Candidates,
}

/// The quick plan's reference: the cheapest combination of the first quick report (a tenth of
/// the default stiffness, the default time step, four times the lift speed: 87% fewer steps
/// than the defaults of then, whose time step was half as long, BENCHMARKS.md 5.4).
pub const QUICK_BASE: Fidelity = Fidelity {
    stiffness_scale: 1e-3,
    time_step_fraction: 0.4,
    fill_mass_fraction: 0.08,
    lift_speed_m_s: 0.2,
    rest_speed_m_s: 0.01,
    spheres_per_clump: None,
    sleep_speed_m_s: None,
};

/// The default time step fraction before BENCHMARKS.md 5.10, half today's: the full plan's
/// reference keeps it (finer than the defaults, and its tests of then are reused), and the
/// quick plan moves its step to it.
const FINER_TIME_STEP_FRACTION: f64 = 0.2;

/// `fidelity` at the material's own stiffness and [`FINER_TIME_STEP_FRACTION`] (the reference
/// of the full plan).
fn real_stiffness(fidelity: Fidelity) -> Fidelity {
    Fidelity {
        stiffness_scale: 1.0,
        time_step_fraction: FINER_TIME_STEP_FRACTION,
        ..fidelity
    }
}

/// One setting of the report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Setting {
    /// What differs from the reference.
    pub label: String,
    pub fidelity: Fidelity,
}

/// The settings of `mode`, the reference first; `fill` replaces the mode's fill mass fraction
/// (quick 0.08, full 0.15) in every setting that does not vary it.
pub fn fidelity_plan(mode: FidelityMode, fill: Option<f64>) -> Vec<Setting> {
    let defaults = Fidelity::default();
    // The defaults at the many-seed plans' fill, which their settings share.
    let d = Fidelity {
        fill_mass_fraction: fill.unwrap_or(0.15),
        ..defaults
    };
    let mut settings = Vec::new();
    let mut add = |label: String, fidelity: Fidelity| settings.push(Setting { label, fidelity });
    match mode {
        FidelityMode::Stiffness => {
            add(
                format!("reference: stiffness_scale {:e}", 10.0 * d.stiffness_scale),
                Fidelity {
                    stiffness_scale: 10.0 * d.stiffness_scale,
                    ..d
                },
            );
            add("the defaults".into(), d);
        }
        FidelityMode::RealStiffness => {
            add("reference: stiffness_scale 1".into(), real_stiffness(d));
            add("the defaults".into(), d);
        }
        FidelityMode::Candidates => {
            add("reference: the defaults".into(), d);
            add(
                "sleep_speed_m_s 0.005".into(),
                Fidelity {
                    sleep_speed_m_s: Some(0.005),
                    ..d
                },
            );
            add(
                "lift_speed_m_s 0.2".into(),
                Fidelity {
                    lift_speed_m_s: 0.2,
                    ..d
                },
            );
            add(
                "rest_speed_m_s 0.02".into(),
                Fidelity {
                    rest_speed_m_s: 0.02,
                    ..d
                },
            );
        }
        FidelityMode::Quick => {
            let r = Fidelity {
                fill_mass_fraction: fill.unwrap_or(0.08),
                ..QUICK_BASE
            };
            add("reference".into(), r);
            add(
                format!("stiffness_scale {:e}", defaults.stiffness_scale),
                Fidelity {
                    stiffness_scale: defaults.stiffness_scale,
                    ..r
                },
            );
            add(
                format!("time_step_fraction {FINER_TIME_STEP_FRACTION}"),
                Fidelity {
                    time_step_fraction: FINER_TIME_STEP_FRACTION,
                    ..r
                },
            );
            for n in [4, 1] {
                add(
                    format!("spheres_per_clump {n}"),
                    Fidelity {
                        spheres_per_clump: Some(n),
                        ..r
                    },
                );
            }
            add(
                format!("lift_speed_m_s {}", defaults.lift_speed_m_s),
                Fidelity {
                    lift_speed_m_s: defaults.lift_speed_m_s,
                    ..r
                },
            );
            add(
                "rest_speed_m_s 0.02".into(),
                Fidelity {
                    rest_speed_m_s: 0.02,
                    ..r
                },
            );
            add(
                "sleep_speed_m_s 0.005".into(),
                Fidelity {
                    sleep_speed_m_s: Some(0.005),
                    ..r
                },
            );
        }
        FidelityMode::Full => {
            add("reference".into(), real_stiffness(d));
            add("the defaults".into(), d);
            let mut knob = |label: String, fidelity: Fidelity| {
                add(format!("the defaults + {label}"), fidelity)
            };
            for k in [1e-1, 1e-3] {
                knob(
                    format!("stiffness_scale {k:e}"),
                    Fidelity {
                        stiffness_scale: k,
                        ..d
                    },
                );
            }
            for dt in [0.05, 0.1, FINER_TIME_STEP_FRACTION] {
                knob(
                    format!("time_step_fraction {dt}"),
                    Fidelity {
                        time_step_fraction: dt,
                        ..d
                    },
                );
            }
            for n in [4, 2, 1] {
                knob(
                    format!("spheres_per_clump {n}"),
                    Fidelity {
                        spheres_per_clump: Some(n),
                        ..d
                    },
                );
            }
            let half = 0.5 * d.fill_mass_fraction;
            knob(
                format!("fill_mass_fraction {half}"),
                Fidelity {
                    fill_mass_fraction: half,
                    ..d
                },
            );
            for v in [0.1, 0.2] {
                knob(
                    format!("lift_speed_m_s {v}"),
                    Fidelity {
                        lift_speed_m_s: v,
                        ..d
                    },
                );
            }
            for v in [0.005, 0.02] {
                knob(
                    format!("rest_speed_m_s {v}"),
                    Fidelity {
                        rest_speed_m_s: v,
                        ..d
                    },
                );
            }
            knob(
                "sleep_speed_m_s 0.005".into(),
                Fidelity {
                    sleep_speed_m_s: Some(0.005),
                    ..d
                },
            );
            knob(
                "stiffness 1e-3 + lift 0.2 + 4 spheres".into(),
                Fidelity {
                    stiffness_scale: 1e-3,
                    lift_speed_m_s: 0.2,
                    spheres_per_clump: Some(4),
                    ..d
                },
            );
        }
    }
    settings
}

/// One test of the report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// What was run, as a hash of the material, friction, knobs, seed and engine fingerprint
    /// ([`run_key`]): a resumed report reuses a test only if its key matches, whatever the
    /// setting's label (the same knobs in two plans are the same test).
    pub key: String,
    pub setting: String,
    pub seed: u64,
    /// "ok", or "failed" with the engine's reason in `error`.
    pub status: String,
    pub error: String,
    pub alpha1_mean_deg: Option<f64>,
    pub alpha2_mean_deg: Option<f64>,
    /// The means over [`DENSE_DIRECTION_SETS`] x 8 directions ([`dense_mean_angles`]; absent
    /// in records of older builds).
    #[serde(default)]
    pub alpha1_dense_mean_deg: Option<f64>,
    #[serde(default)]
    pub alpha2_dense_mean_deg: Option<f64>,
    pub no_deposit: bool,
    pub spheres: usize,
    pub steps: u64,
    pub simulated_s: f64,
    pub wall_s: f64,
}

/// One setting's line of the report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SettingRow {
    pub setting: String,
    pub stiffness_scale: f64,
    pub time_step_fraction: f64,
    pub fill_mass_fraction: f64,
    pub lift_speed_m_s: f64,
    pub rest_speed_m_s: f64,
    pub spheres_per_clump: Option<u32>,
    /// Tests run / with a measured deposit.
    pub runs: usize,
    pub measured: usize,
    /// Median wall time of one test [s] and mean steps.
    pub wall_s: f64,
    pub steps: f64,
    pub alpha1_mean_deg: Option<f64>,
    pub alpha2_mean_deg: Option<f64>,
    /// Seed-to-seed standard deviation of the tests' mean angles [deg].
    pub alpha1_sd_deg: Option<f64>,
    pub alpha2_sd_deg: Option<f64>,
    /// Change of the mean angles against the reference [deg].
    pub d_alpha1_deg: Option<f64>,
    pub d_alpha2_deg: Option<f64>,
    /// The same over 32 directions, from the tests measured so ([`DENSE_DIRECTION_SETS`]):
    /// how many, their means and sds, and the changes against the reference's [deg].
    pub dense_measured: usize,
    pub alpha1_dense_mean_deg: Option<f64>,
    pub alpha2_dense_mean_deg: Option<f64>,
    pub alpha1_dense_sd_deg: Option<f64>,
    pub alpha2_dense_sd_deg: Option<f64>,
    pub d_alpha1_dense_deg: Option<f64>,
    pub d_alpha2_dense_deg: Option<f64>,
    /// The directions (8 or 32) of the comparison the verdict uses: the one with the smaller
    /// standard error (both estimate the same change).
    pub compared_directions: usize,
    /// The larger of the two changes of that comparison, in magnitude [deg].
    pub error_deg: Option<f64>,
    /// Standard error of its changes (the larger of the two angles'),
    /// sqrt(sd^2 / n + sd_ref^2 / n_ref) [deg]: a change is resolved when twice this is under
    /// `ACCEPTED_ERROR_DEG`.
    pub error_se_deg: Option<f64>,
    /// Accepted (under 0.5 deg and under the reference's spread) and resolved.
    pub accepted: bool,
    pub pareto: bool,
    pub verdict: String,
}

/// The report: the reference's spread and one row per setting (the reference first).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FidelityReport {
    pub material: String,
    pub friction_deg: f64,
    pub seeds: Vec<u64>,
    /// The engine fingerprint the runs were keyed with.
    pub fingerprint: String,
    pub rows: Vec<SettingRow>,
    pub runs: Vec<RunRecord>,
    /// The cheapest setting whose changes stay under `ACCEPTED_ERROR_DEG` and under the
    /// reference's spread, if any.
    pub choice: Option<String>,
}

/// What a report runs: every setting of `settings` on every seed.
pub struct FidelityJob<'a> {
    pub material: &'a Material,
    pub settings: &'a [Setting],
    pub friction_deg: f64,
    pub seeds: &'a [u64],
    /// The engine's behaviour fingerprint ([`engine_fingerprint`]), part of every run's key.
    pub fingerprint: &'a str,
    /// Run the tests not found among the recorded ones; false: report on the recorded ones
    /// only (an interim report of a long run).
    pub run_missing: bool,
}

/// Hex SHA-256 of `bytes`, the first 16 digits.
fn short_hash(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .take(8)
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// The key of one test: a hash of everything that decides its result.
pub fn run_key(job: &FidelityJob, fidelity: &Fidelity, seed: u64) -> String {
    let what = serde_json::json!({
        "material": job.material.definition,
        "friction_deg": job.friction_deg,
        "fidelity": fidelity,
        "seed": seed,
        "engine": job.fingerprint,
    });
    short_hash(what.to_string().as_bytes())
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
                let positions: Vec<[u64; 3]> = r
                    .state
                    .clumps
                    .iter()
                    .map(|c| c.position.map(f64::to_bits).into())
                    .collect();
                serde_json::json!({
                    "alpha1": r.alpha1_deg,
                    "alpha2": r.alpha2_deg,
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

/// The finished tests recorded in `files` (CSV of [`RunRecord`]; missing files are skipped).
pub fn read_runs(files: &[&Path]) -> Result<Vec<RunRecord>, csv::Error> {
    let mut runs = Vec::new();
    for f in files.iter().filter(|f| f.exists()) {
        for record in csv::Reader::from_path(f)?.deserialize() {
            runs.push(record?);
        }
    }
    Ok(runs)
}

/// Writes `runs` as CSV to `path`, the first record of each key only, through a temporary file
/// renamed into place: a crash while writing leaves the old file whole.
pub fn write_runs<'a>(
    path: &Path,
    runs: impl IntoIterator<Item = &'a RunRecord>,
) -> Result<(), csv::Error> {
    let temporary = path.with_extension("csv.tmp");
    let mut w = csv::Writer::from_path(&temporary)?;
    let mut written = std::collections::HashSet::new();
    for r in runs {
        if written.insert(r.key.as_str()) {
            w.serialize(r)?;
        }
    }
    w.flush()?;
    drop(w);
    std::fs::rename(&temporary, path)?;
    Ok(())
}

/// Runs every setting on every seed (all tests in parallel on the current rayon pool; each
/// result is appended to `partial` as it finishes, so a crash keeps the finished tests), and
/// compares each setting with the first. Tests found in `previous` with the same key are
/// reused, not rerun.
pub fn run_fidelity(
    job: &FidelityJob,
    previous: &[RunRecord],
    partial: Option<&Path>,
    report_progress: &(dyn Fn(&RunRecord, usize, usize) + Sync),
) -> std::io::Result<FidelityReport> {
    let writer = partial
        .map(|p| -> std::io::Result<_> {
            let fresh = std::fs::metadata(p).map_or(true, |m| m.len() == 0);
            let file = OpenOptions::new().create(true).append(true).open(p)?;
            Ok(Mutex::new(
                csv::WriterBuilder::new()
                    .has_headers(fresh)
                    .from_writer(file),
            ))
        })
        .transpose()?;
    let jobs: Vec<(&Setting, u64, String)> = job
        .settings
        .iter()
        .flat_map(|s| {
            job.seeds
                .iter()
                .map(move |&seed| (s, seed, run_key(job, &s.fidelity, seed)))
        })
        .collect();
    let reused: Vec<Option<&RunRecord>> = jobs
        .iter()
        .map(|(_, _, key)| previous.iter().find(|r| &r.key == key))
        .collect();
    let to_run = if job.run_missing {
        reused.iter().filter(|r| r.is_none()).count()
    } else {
        0
    };
    let done = std::sync::atomic::AtomicUsize::new(0);
    let runs: Vec<RunRecord> = jobs
        .par_iter()
        .zip(reused.par_iter())
        .with_max_len(1)
        .filter_map(|((setting, seed, key), reused)| {
            if let Some(r) = reused {
                return Some(RunRecord {
                    setting: setting.label.clone(),
                    ..(*r).clone()
                });
            }
            if !job.run_missing {
                return None;
            }
            let record = run_one(job, setting, *seed, key);
            if let Some(w) = &writer
                && let Ok(mut w) = w.lock()
            {
                // A lost line of the crash file only costs a rerun of that test.
                let _ = w.serialize(&record).and_then(|()| Ok(w.flush()?));
            }
            let n = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            report_progress(&record, n, to_run);
            Some(record)
        })
        .collect();
    let rows = compare(job.settings, &runs);
    let choice = cheapest_accepted(&rows);
    Ok(FidelityReport {
        material: job.material.definition.name.clone(),
        friction_deg: job.friction_deg,
        seeds: job.seeds.to_vec(),
        fingerprint: job.fingerprint.to_string(),
        rows,
        runs,
        choice,
    })
}

fn run_one(job: &FidelityJob, setting: &Setting, seed: u64, key: &str) -> RunRecord {
    let material = job.material;
    let inputs = TestInputs::for_material(material, job.friction_deg, seed, setting.fidelity);
    let mut record = RunRecord {
        key: key.to_string(),
        setting: setting.label.clone(),
        seed,
        status: "ok".to_string(),
        error: String::new(),
        alpha1_mean_deg: None,
        alpha2_mean_deg: None,
        alpha1_dense_mean_deg: None,
        alpha2_dense_mean_deg: None,
        no_deposit: false,
        spheres: 0,
        steps: 0,
        simulated_s: 0.0,
        wall_s: 0.0,
    };
    match run_test(material, &inputs, &mut |_| {}, None) {
        Ok(r) => {
            let phases = [r.fill, r.lift, r.rest];
            record.alpha1_mean_deg = r.alpha1_mean_deg;
            record.alpha2_mean_deg = r.alpha2_mean_deg;
            if !r.no_deposit {
                (record.alpha1_dense_mean_deg, record.alpha2_dense_mean_deg) = dense_mean_angles(
                    &r.state.spheres,
                    (0.0, 0.0),
                    0.0,
                    &r.inputs.measure,
                    DENSE_DIRECTION_SETS,
                );
            }
            record.no_deposit = r.no_deposit;
            record.spheres = r.spheres;
            record.steps = phases.iter().map(|p| p.steps).sum();
            record.simulated_s = phases.iter().map(|p| p.simulated_s).sum();
            record.wall_s = phases.iter().map(|p| p.wall_s).sum();
        }
        Err(e) => {
            record.status = "failed".to_string();
            record.error = e.to_string();
        }
    }
    record
}

/// Mean and (with two or more values) sample standard deviation.
fn mean_sd(values: &[f64]) -> (Option<f64>, Option<f64>) {
    let summary = Summary::of(values);
    (
        summary.map(|s| s.mean),
        summary.filter(|s| s.n > 1).map(|s| s.std),
    )
}

/// The rows of the report from the runs (in plan order): statistics, changes against the first
/// setting, Pareto front of (wall time, error) and verdicts.
fn compare(settings: &[Setting], runs: &[RunRecord]) -> Vec<SettingRow> {
    // Per row, the statistics over 8 and over 32 directions.
    let (mut rows, stats): (Vec<SettingRow>, Vec<[AngleStats; 2]>) = settings
        .iter()
        .map(|s| {
            let mine: Vec<&RunRecord> = runs.iter().filter(|r| r.setting == s.label).collect();
            let measured: Vec<&RunRecord> = mine
                .iter()
                .copied()
                .filter(|r| r.status == "ok" && !r.no_deposit && r.alpha1_mean_deg.is_some())
                .collect();
            let eight = AngleStats::of(&measured, |r| (r.alpha1_mean_deg, r.alpha2_mean_deg));
            let dense = AngleStats::of(&measured, |r| {
                (r.alpha1_dense_mean_deg, r.alpha2_dense_mean_deg)
            });
            let walls: Vec<f64> = mine
                .iter()
                .filter(|r| r.status == "ok")
                .map(|r| r.wall_s)
                .collect();
            let f = &s.fidelity;
            let row = SettingRow {
                setting: s.label.clone(),
                stiffness_scale: f.stiffness_scale,
                time_step_fraction: f.time_step_fraction,
                fill_mass_fraction: f.fill_mass_fraction,
                lift_speed_m_s: f.lift_speed_m_s,
                rest_speed_m_s: f.rest_speed_m_s,
                spheres_per_clump: f.spheres_per_clump,
                runs: mine.len(),
                measured: measured.len(),
                wall_s: Summary::of(&walls).map_or(f64::NAN, |s| s.median),
                steps: mine.iter().map(|r| r.steps as f64).sum::<f64>() / mine.len().max(1) as f64,
                alpha1_mean_deg: eight.alpha1.0,
                alpha2_mean_deg: eight.alpha2.0,
                alpha1_sd_deg: eight.alpha1.1,
                alpha2_sd_deg: eight.alpha2.1,
                d_alpha1_deg: None,
                d_alpha2_deg: None,
                dense_measured: dense.n,
                alpha1_dense_mean_deg: dense.alpha1.0,
                alpha2_dense_mean_deg: dense.alpha2.0,
                alpha1_dense_sd_deg: dense.alpha1.1,
                alpha2_dense_sd_deg: dense.alpha2.1,
                d_alpha1_dense_deg: None,
                d_alpha2_dense_deg: None,
                compared_directions: 8,
                error_deg: None,
                error_se_deg: None,
                accepted: false,
                pareto: false,
                verdict: String::new(),
            };
            (row, [eight, dense])
        })
        .unzip();
    let (Some(reference), Some([eight_ref, dense_ref])) = (rows.first().cloned(), stats.first())
    else {
        return rows;
    };
    for (i, row) in rows.iter_mut().enumerate() {
        let failed: Vec<&RunRecord> = runs
            .iter()
            .filter(|r| r.setting == row.setting && r.status == "failed")
            .collect();
        let [eight, dense] = &stats[i];
        let eight = Comparison::between(8, eight, eight_ref);
        let dense = Comparison::between(8 * DENSE_DIRECTION_SETS, dense, dense_ref);
        (row.d_alpha1_deg, row.d_alpha2_deg) = (
            eight.as_ref().map(|c| c.d_alpha1),
            eight.as_ref().map(|c| c.d_alpha2),
        );
        (row.d_alpha1_dense_deg, row.d_alpha2_dense_deg) = (
            dense.as_ref().map(|c| c.d_alpha1),
            dense.as_ref().map(|c| c.d_alpha2),
        );
        let chosen = match (eight, dense) {
            (Some(e), Some(d)) if d.se < e.se => Some(d),
            (None, d) => d,
            (e, _) => e,
        };
        if let Some(c) = &chosen {
            row.compared_directions = c.directions;
            row.error_deg = Some(c.d_alpha1.abs().max(c.d_alpha2.abs()));
            row.error_se_deg = (i > 0).then_some(c.se).flatten();
        }
        row.verdict = if let Some(first) = failed.first() {
            format!(
                "failed in {} of {} tests: {}",
                failed.len(),
                row.runs,
                first.error
            )
        } else if row.measured < row.runs {
            format!(
                "no deposit in {} of {} tests",
                row.runs - row.measured,
                row.runs
            )
        } else if i == 0 {
            "reference".to_string()
        } else {
            verdict(row, &reference, chosen.as_ref())
        };
    }
    let points: Vec<(usize, f64, f64)> = rows
        .iter()
        .enumerate()
        .filter(|(_, r)| r.wall_s.is_finite() && !r.verdict.starts_with("failed"))
        .filter_map(|(i, r)| r.error_deg.map(|e| (i, r.wall_s, e)))
        .collect();
    for &(i, wall, error) in &points {
        let dominated = points
            .iter()
            .any(|&(j, w, e)| j != i && w <= wall && e <= error && (w < wall || e < error));
        rows[i].pareto = !dominated;
    }
    rows
}

/// The cheapest setting after the reference that is accepted and resolved, and cheaper than
/// the reference (a dearer one is no shortcut).
fn cheapest_accepted(rows: &[SettingRow]) -> Option<String> {
    let reference_wall = rows.first().map_or(f64::INFINITY, |r| r.wall_s);
    rows.iter()
        .skip(1)
        .filter(|r| r.accepted && r.wall_s < reference_wall)
        .min_by(|a, b| a.wall_s.total_cmp(&b.wall_s))
        .map(|r| r.setting.clone())
}

/// Standard error of a difference of two means from their sds and counts [deg].
fn difference_se(a: (Option<f64>, usize), b: (Option<f64>, usize)) -> Option<f64> {
    let ((Some(sa), na), (Some(sb), nb)) = (a, b) else {
        return None;
    };
    Some((sa * sa / na as f64 + sb * sb / nb as f64).sqrt())
}

/// Mean and sample sd of alpha1 and alpha2 over the tests that have both of one measurement.
struct AngleStats {
    n: usize,
    alpha1: (Option<f64>, Option<f64>),
    alpha2: (Option<f64>, Option<f64>),
}

impl AngleStats {
    fn of(runs: &[&RunRecord], pick: fn(&RunRecord) -> (Option<f64>, Option<f64>)) -> Self {
        let (a1, a2): (Vec<f64>, Vec<f64>) = runs
            .iter()
            .filter_map(|r| match pick(r) {
                (Some(a), Some(b)) => Some((a, b)),
                _ => None,
            })
            .unzip();
        Self {
            n: a1.len(),
            alpha1: mean_sd(&a1),
            alpha2: mean_sd(&a2),
        }
    }
}

/// The change of a setting's mean angles against the reference's, over 8 or 32 directions.
struct Comparison {
    directions: usize,
    d_alpha1: f64,
    d_alpha2: f64,
    /// The larger of the two angles' standard errors, with two or more tests on each side.
    se: Option<f64>,
}

impl Comparison {
    /// `row`'s change against `reference`, None unless both have mean angles.
    fn between(directions: usize, row: &AngleStats, reference: &AngleStats) -> Option<Self> {
        let change = |a: (Option<f64>, _), b: (Option<f64>, _)| a.0.zip(b.0).map(|(a, b)| a - b);
        let se = |a: (_, Option<f64>), b: (_, Option<f64>)| {
            difference_se((a.1, row.n), (b.1, reference.n))
        };
        Some(Self {
            directions,
            d_alpha1: change(row.alpha1, reference.alpha1)?,
            d_alpha2: change(row.alpha2, reference.alpha2)?,
            se: se(row.alpha1, reference.alpha1)
                .zip(se(row.alpha2, reference.alpha2))
                .map(|(a, b)| a.max(b)),
        })
    }
}

/// The verdict on a setting from the chosen comparison of its changes; the spread is the
/// reference's seed-to-seed sd of the 8 directions' means (what one test reports). A change
/// over 0.5 deg and over the spread is "shifted" only when it is also beyond twice its
/// standard error: with a few seeds the reference's sd can fall far below the true spread
/// (M2 alpha2: 0.21 deg on 3 seeds, 1.0 on 97), so beating it alone proves nothing.
fn verdict(row: &mut SettingRow, reference: &SettingRow, chosen: Option<&Comparison>) -> String {
    let Some(&Comparison {
        d_alpha1: d1,
        d_alpha2: d2,
        se,
        ..
    }) = chosen
    else {
        return "no comparison".to_string();
    };
    let (Some(sd1), Some(sd2)) = (reference.alpha1_sd_deg, reference.alpha2_sd_deg) else {
        return "no spread at the reference (one seed)".to_string();
    };
    let small = d1.abs() < ACCEPTED_ERROR_DEG && d2.abs() < ACCEPTED_ERROR_DEG;
    let noise = d1.abs() < sd1 && d2.abs() < sd2;
    let resolved = se.is_some_and(|se| 2.0 * se < ACCEPTED_ERROR_DEG);
    let beyond_se = se.is_some_and(|se| d1.abs().max(d2.abs()) > 2.0 * se);
    match (small, noise) {
        (true, true) if resolved => {
            row.accepted = true;
            "accepted: under 0.5 deg and under the spread".to_string()
        }
        (true, true) => format!(
            "under 0.5 deg and under the spread, but not resolved ({}): more seeds",
            two_se(se)
        ),
        (true, false) => "under 0.5 deg but above the spread".to_string(),
        (false, true) => "above 0.5 deg but under the spread: noise, more seeds needed".to_string(),
        (false, false) if beyond_se => {
            "shifted: above 0.5 deg, above the spread and beyond 2 SE".to_string()
        }
        (false, false) => format!(
            "above 0.5 deg and above the spread, but within 2 SE ({}): more seeds",
            two_se(se)
        ),
    }
}

/// Twice the standard error for a verdict's text; with one test on a side there is none.
fn two_se(se: Option<f64>) -> String {
    se.map_or_else(
        || "no SE with one test on a side".to_string(),
        |se| format!("2 SE = {:.2} deg", 2.0 * se),
    )
}

fn cell(v: Option<f64>) -> String {
    v.map_or_else(|| "-".to_string(), |v| format!("{v:.2}"))
}

/// The report as Markdown: the command, the reference's spread, the table and the choice.
pub fn fidelity_markdown(report: &FidelityReport, command: &str) -> String {
    let mut s = format!(
        "Fidelity report: {}, phi_mu = {} deg, seeds {:?}, engine fingerprint {}.\n\n`{command}`\n\n",
        report.material, report.friction_deg, report.seeds, report.fingerprint
    );
    s += "| setting | K | dt | fill | lift [m/s] | rest [m/s] | spheres | tests (measured) | median wall [s] | steps | alpha1 mean (sd) | alpha2 mean (sd) | d alpha1 | d alpha2 | tests on 32 directions | alpha1, alpha2 sd on 32 | d alpha1, d alpha2 on 32 | compared on | SE | Pareto | verdict |\n";
    s += "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for r in &report.rows {
        s += &format!(
            "| {} | {:e} | {} | {} | {} | {} | {} | {} ({}) | {:.1} | {:.3e} | {} ({}) | {} ({}) | {} | {} | {} | {}, {} | {}, {} | {} | {} | {} | {} |\n",
            r.setting,
            r.stiffness_scale,
            r.time_step_fraction,
            r.fill_mass_fraction,
            r.lift_speed_m_s,
            r.rest_speed_m_s,
            r.spheres_per_clump
                .map_or_else(|| "all".to_string(), |n| n.to_string()),
            r.runs,
            r.measured,
            r.wall_s,
            r.steps,
            cell(r.alpha1_mean_deg),
            cell(r.alpha1_sd_deg),
            cell(r.alpha2_mean_deg),
            cell(r.alpha2_sd_deg),
            cell(r.d_alpha1_deg),
            cell(r.d_alpha2_deg),
            r.dense_measured,
            cell(r.alpha1_dense_sd_deg),
            cell(r.alpha2_dense_sd_deg),
            cell(r.d_alpha1_dense_deg),
            cell(r.d_alpha2_dense_deg),
            r.compared_directions,
            cell(r.error_se_deg),
            if r.pareto { "yes" } else { "" },
            r.verdict
        );
    }
    s += &match &report.choice {
        Some(c) => format!(
            "\nCheapest setting under {ACCEPTED_ERROR_DEG} deg and under the reference's spread, resolved: **{c}**.\n"
        ),
        None => format!(
            "\nNo cheaper setting is shown to stay under {ACCEPTED_ERROR_DEG} deg and under the reference's spread (twice the standard error of its change under {ACCEPTED_ERROR_DEG} deg): keep the reference's knobs, or rerun with more seeds.\n"
        ),
    };
    s
}

/// Writes `fidelity.csv`, `runs.csv`, `fidelity.md` and `fidelity.svg` into `dir`; `runs.csv`
/// also keeps the tests of `previous` this report did not use (another plan's, for a later
/// `--resume`).
pub fn write_fidelity_report(
    report: &FidelityReport,
    previous: &[RunRecord],
    dir: &Path,
    command: &str,
) -> Result<(), Box<dyn std::error::Error>> {
    std::fs::create_dir_all(dir)?;
    let mut w = csv::Writer::from_path(dir.join("fidelity.csv"))?;
    for r in &report.rows {
        w.serialize(r)?;
    }
    w.flush()?;
    write_runs(&dir.join("runs.csv"), report.runs.iter().chain(previous))?;
    std::fs::write(dir.join("fidelity.md"), fidelity_markdown(report, command))?;
    plot(report, &dir.join("fidelity.svg"))?;
    Ok(())
}

/// Wall time against error, the Pareto front joined, the 0.5 deg line and the reference's
/// spread (the smaller of the two angles' sd) dashed.
fn plot(report: &FidelityReport, path: &Path) -> Result<(), Box<dyn std::error::Error>> {
    let points: Vec<(&SettingRow, f64, f64)> = report
        .rows
        .iter()
        .filter(|r| r.wall_s.is_finite() && r.wall_s > 0.0)
        .filter_map(|r| r.error_deg.map(|e| (r, r.wall_s, e)))
        .collect();
    let root = SVGBackend::new(path, (900, 560)).into_drawing_area();
    root.fill(&WHITE)?;
    let (w_lo, w_hi) = points.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), p| {
        (lo.min(p.1), hi.max(p.1))
    });
    let (w_lo, w_hi) = if points.is_empty() {
        (1.0, 10.0)
    } else {
        (0.7 * w_lo, 1.4 * w_hi)
    };
    let spread = report
        .rows
        .first()
        .and_then(|r| r.alpha1_sd_deg.zip(r.alpha2_sd_deg))
        .map(|(a, b)| a.min(b));
    let e_hi = points
        .iter()
        .map(|p| p.2)
        .chain(spread)
        .fold(ACCEPTED_ERROR_DEG, f64::max)
        * 1.15;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!(
                "{}: wall time per test against the change of the mean angles",
                report.material
            ),
            ("sans-serif", 18),
        )
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d((w_lo..w_hi).log_scale(), 0.0..e_hi)?;
    chart
        .configure_mesh()
        .x_desc("median wall time of one test [s]")
        .y_desc("max |change| of mean alpha1, alpha2 [deg]")
        .draw()?;
    let mut front: Vec<(f64, f64)> = points
        .iter()
        .filter(|p| p.0.pareto)
        .map(|p| (p.1, p.2))
        .collect();
    front.sort_by(|a, b| a.0.total_cmp(&b.0));
    chart.draw_series(LineSeries::new(front, RED.stroke_width(2)))?;
    chart.draw_series(LineSeries::new(
        [(w_lo, ACCEPTED_ERROR_DEG), (w_hi, ACCEPTED_ERROR_DEG)],
        BLACK.mix(0.5),
    ))?;
    if let Some(sd) = spread {
        chart.draw_series(DashedLineSeries::new(
            [(w_lo, sd), (w_hi, sd)],
            6,
            4,
            BLUE.mix(0.6).into(),
        ))?;
    }
    chart.draw_series(points.iter().map(|p| {
        let colour = if p.0.pareto { RED } else { BLUE };
        Circle::new((p.1, p.2), 5, colour.filled())
    }))?;
    chart.draw_series(
        points
            .iter()
            .map(|p| Text::new(p.0.setting.clone(), (p.1, p.2), ("sans-serif", 12))),
    )?;
    root.present()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn setting(label: &str, dt: f64) -> Setting {
        Setting {
            label: label.to_string(),
            fidelity: Fidelity {
                time_step_fraction: dt,
                ..Fidelity::default()
            },
        }
    }

    fn run(setting: &str, seed: u64, a1: f64, a2: f64, wall_s: f64) -> RunRecord {
        RunRecord {
            key: format!("{setting} {seed}"),
            setting: setting.to_string(),
            seed,
            status: "ok".to_string(),
            error: String::new(),
            alpha1_mean_deg: Some(a1),
            alpha2_mean_deg: Some(a2),
            alpha1_dense_mean_deg: None,
            alpha2_dense_mean_deg: None,
            no_deposit: false,
            spheres: 100,
            steps: 1000,
            simulated_s: 1.0,
            wall_s,
        }
    }

    /// Cross-check of the comparison on made-up runs whose statistics are known by hand:
    /// reference alpha1 26 +- 1.41 (sd), alpha2 22 +- 1.41; "close" moves alpha1 by +0.3
    /// (under 0.5 deg and the spread, but two seeds cannot resolve it: 2 SE = 2.8 deg), "far"
    /// by +4.0 (shifted: beyond the spread and 2 SE = 2.8), "unsure" by +2.0 (beyond the
    /// spread, within 2 SE), "noisy" by 0.8 (above 0.5 deg, under the spread); "single" by
    /// +0.1 on one test, which has no SE and so is not resolved; the failed setting is named;
    /// the front is the cheapest good setting and the reference; nothing is chosen. With a
    /// precise reference (sd 0.07) a change of 0.025 deg is resolved and chosen.
    #[test]
    fn comparison_statistics_verdicts_and_front() {
        let settings = [
            setting("reference", 0.1),
            setting("close", 0.2),
            setting("far", 0.4),
            setting("noisy", 0.3),
            setting("broken", 0.5),
            setting("unsure", 0.6),
            setting("single", 0.7),
        ];
        let mut runs = vec![
            run("reference", 1, 25.0, 21.0, 100.0),
            run("reference", 2, 27.0, 23.0, 100.0),
            run("close", 1, 25.3, 21.0, 50.0),
            run("close", 2, 27.3, 23.0, 50.0),
            run("far", 1, 29.0, 22.0, 20.0),
            run("far", 2, 31.0, 22.0, 20.0),
            run("noisy", 1, 25.8, 21.0, 60.0),
            run("noisy", 2, 27.8, 23.0, 60.0),
        ];
        let mut broken = run("broken", 1, 0.0, 0.0, 0.0);
        broken.status = "failed".to_string();
        broken.error = "overlap beyond the limit".to_string();
        runs.push(broken);
        runs.push(run("unsure", 1, 27.0, 22.0, 200.0));
        runs.push(run("unsure", 2, 29.0, 22.0, 200.0));
        runs.push(run("single", 1, 26.1, 22.0, 300.0));
        let rows = compare(&settings, &runs);
        let sd = 2f64.sqrt();
        assert!((rows[0].alpha1_sd_deg.unwrap() - sd).abs() < 1e-12);
        assert_eq!(rows[0].verdict, "reference");
        assert!((rows[1].d_alpha1_deg.unwrap() - 0.3).abs() < 1e-9);
        assert!(
            rows[1].verdict.contains("not resolved"),
            "{}",
            rows[1].verdict
        );
        assert!((rows[1].error_se_deg.unwrap() - sd).abs() < 1e-9);
        assert!(
            rows[2].verdict.starts_with("shifted"),
            "{}",
            rows[2].verdict
        );
        assert!(rows[3].verdict.contains("noise"), "{}", rows[3].verdict);
        assert!(
            rows[5].verdict.contains("within 2 SE (2 SE = 2.83 deg)"),
            "{}",
            rows[5].verdict
        );
        assert!(
            rows[6]
                .verdict
                .contains("not resolved (no SE with one test on a side)"),
            "{}",
            rows[6].verdict
        );
        assert!(rows[4].verdict.contains("overlap beyond the limit"));
        let front: Vec<&str> = rows
            .iter()
            .filter(|r| r.pareto)
            .map(|r| r.setting.as_str())
            .collect();
        assert_eq!(front, ["reference", "close", "far"]);
        assert_eq!(cheapest_accepted(&rows), None);

        let settings = [setting("reference", 0.1), setting("precise", 0.2)];
        let runs = [
            run("reference", 1, 26.0, 22.0, 100.0),
            run("reference", 2, 26.1, 22.1, 100.0),
            run("precise", 1, 26.05, 22.0, 50.0),
            run("precise", 2, 26.1, 22.1, 50.0),
        ];
        let rows = compare(&settings, &runs);
        assert!(
            rows[1].verdict.starts_with("accepted"),
            "{}",
            rows[1].verdict
        );
        assert_eq!(cheapest_accepted(&rows).as_deref(), Some("precise"));
    }

    /// Cross-check of the choice between the two comparisons on made-up runs: the 8-direction
    /// means are noisy (sd 2 and 2.8, 2 SE = 4.6 deg: not resolved), the 32-direction means of the
    /// same tests precise (sd 0.07, SE 0.07): the verdict uses the 32 directions, whose change (+0.05)
    /// is resolved and accepted; records without 32-direction means (older builds) count for
    /// the 8-direction comparison only.
    #[test]
    fn the_more_precise_comparison_decides() {
        let settings = [setting("reference", 0.1), setting("cheap", 0.2)];
        let dense = |mut r: RunRecord, a1: f64, a2: f64| {
            r.alpha1_dense_mean_deg = Some(a1);
            r.alpha2_dense_mean_deg = Some(a2);
            r
        };
        let runs = [
            dense(run("reference", 1, 24.0, 22.0, 100.0), 26.0, 22.0),
            dense(run("reference", 2, 28.0, 22.1, 100.0), 26.1, 22.1),
            run("reference", 3, 26.0, 22.0, 100.0),
            dense(run("cheap", 1, 28.0, 22.0, 50.0), 26.05, 22.05),
            dense(run("cheap", 2, 24.0, 22.1, 50.0), 26.15, 22.15),
        ];
        let rows = compare(&settings, &runs);
        assert_eq!((rows[0].measured, rows[0].dense_measured), (3, 2));
        assert_eq!(rows[1].compared_directions, 32);
        assert!((rows[1].d_alpha1_dense_deg.unwrap() - 0.05).abs() < 1e-9);
        assert!((rows[1].error_se_deg.unwrap() - 0.005f64.sqrt()).abs() < 1e-9);
        assert!(
            rows[1].verdict.starts_with("accepted"),
            "{}",
            rows[1].verdict
        );

        let eight_only: Vec<RunRecord> = runs
            .iter()
            .map(|r| RunRecord {
                alpha1_dense_mean_deg: None,
                alpha2_dense_mean_deg: None,
                ..r.clone()
            })
            .collect();
        let rows = compare(&settings, &eight_only);
        assert_eq!(rows[1].compared_directions, 8);
        assert!(
            rows[1].verdict.contains("not resolved"),
            "{}",
            rows[1].verdict
        );
    }
}
