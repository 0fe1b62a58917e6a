//! The tests of a report: their records and keys, the engine fingerprint that keys them,
//! running the missing ones or reusing recorded ones, and their CSV.

use std::fs::OpenOptions;
use std::path::Path;
use std::sync::Mutex;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::plan::Setting;
use crate::deposit::{Fidelity, TestInputs, dense_mean_angles, run_test, short_hash};
use crate::material::Material;

/// Every test is also measured along this many sets of the 8 directions (32 directions): on a
/// 15% deposit of M2 a test's 8-direction mean alpha1 differs from its 32-direction mean by sd
/// 0.6 deg (up to 1.4 on a bad deposit), reading noise the 32 directions mostly remove
/// (BENCHMARKS.md 8.5).
pub const DENSE_DIRECTION_SETS: usize = 4;

/// One test of the report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// What was run, as a hash of the material, friction, knobs, seed and engine fingerprint
    /// ([`run_key`]): a resumed report reuses a test only if its key matches, whatever the
    /// setting's label (the same knobs in two plans are the same test).
    pub key: String,
    /// The setting's label in the plan.
    pub setting: String,
    /// The seed of the test's fill.
    pub seed: u64,
    /// "ok", or "failed" with the engine's reason in `error`.
    pub status: String,
    /// The engine's reason when it failed (empty when ok).
    pub error: String,
    /// Mean alpha1 over the lab's 8 directions \[deg\]; None without a deposit.
    pub alpha1_mean_deg: Option<f64>,
    /// Mean alpha2 over the lab's 8 directions \[deg\]; None without a deposit.
    pub alpha2_mean_deg: Option<f64>,
    /// The means over [`DENSE_DIRECTION_SETS`] x 8 directions ([`dense_mean_angles`]; absent
    /// in records of older builds).
    #[serde(default)]
    pub alpha1_dense_mean_deg: Option<f64>,
    #[serde(default)]
    /// The same for alpha2 \[deg\].
    pub alpha2_dense_mean_deg: Option<f64>,
    /// The test left no deposit to measure.
    pub no_deposit: bool,
    /// Spheres simulated.
    pub spheres: usize,
    /// Engine steps over the fill, lift and rest.
    pub steps: u64,
    /// Time simulated over the three phases \[s\].
    pub simulated_s: f64,
    /// Wall time of the three phases \[s\].
    pub wall_s: f64,
}

/// What a report runs: every setting of `settings` on every seed.
pub struct FidelityJob<'a> {
    /// The material tested.
    pub material: &'a Material,
    /// The fidelity settings compared, the reference first.
    pub settings: &'a [Setting],
    /// The contact friction angle of every test \[deg\].
    pub friction_deg: f64,
    /// The seeds each setting runs.
    pub seeds: &'a [u64],
    /// The engine's behaviour fingerprint ([`engine_fingerprint`](crate::deposit::engine_fingerprint)), part of every run's key.
    pub fingerprint: &'a str,
    /// Run the tests not found among the recorded ones; false: report on the recorded ones
    /// only (an interim report of a long run).
    pub run_missing: bool,
    /// Looks the campaign plans at its data, this report one of them: its verdicts test at
    /// [`super::tost_z`] of them (1: a single look at a sample fixed in advance).
    pub planned_looks: usize,
}

/// Hex SHA-256 of `bytes`, the first 16 digits.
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

/// Every setting of `job` on every seed: the tests found in `previous` under the same key
/// (relabelled with this plan's setting), and, with `job.run_missing`, the others run (all in
/// parallel on the current rayon pool; each appended to `partial` as it finishes, so a crash
/// keeps the finished tests).
pub(super) fn collect_runs(
    job: &FidelityJob,
    previous: &[RunRecord],
    partial: Option<&Path>,
    report_progress: &(dyn Fn(&RunRecord, usize, usize) + Sync),
) -> std::io::Result<Vec<RunRecord>> {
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
    Ok(jobs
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
        .collect())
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
