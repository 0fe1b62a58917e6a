//! What a job's stored runs add up to: the per-friction summary, the CSV files.

use serde::{Deserialize, Serialize};

use super::db::RunRow;
use super::request::{JobKind, JobSpec, Plan};
use crate::calibration::{
    Calibration, CalibrationSettings, DesignSettings, FrictionSummary, LabTarget, Objective,
    RunAngles, StopReason, calibrate, step_runs, summarise_by_friction,
};
use crate::deposit::{DirectionAngles, Profile, ProfileMode, TestResult};
use crate::figures::{FigureError, deposit_svg};
use crate::material::{ContactRestitution, Material, Summary};

/// Observation directions of a deposit (the lab's eight).
pub const DIRECTIONS: usize = 8;

/// The job's summary, stored when it succeeds.
#[derive(Debug, Clone, Serialize)]
pub struct JobSummary {
    /// The job's kind.
    pub kind: JobKind,
    /// Runs stored, succeeded or failed.
    pub runs: usize,
    /// Runs that left no deposit (or failed): no angles.
    pub no_deposit_runs: usize,
    /// Per friction angle, ascending: box-plot statistics of alpha1 and alpha2 (paper Figure 3).
    pub frictions: Vec<FrictionSummary>,
    /// Calibrations only: the chosen friction angle with its interval, whether it is
    /// identified, and the estimate of each objective.
    pub calibration: Option<Calibration>,
    /// Calibrations only: the angles run and why the design stopped.
    pub design: Option<DesignReport>,
    /// The engine fingerprint that computed every run (set by the worker).
    pub engine: Option<String>,
    /// The contact law's e every run of a sweep or calibration used and where it came from
    /// (set by the worker; the material's calibrated `restitution.contact_e`, or its records'
    /// mean); None for a pendulum job, whose setup gives its contact e.
    pub restitution: Option<ContactRestitution>,
    /// Runs of another engine found when the job started, moved to `superseded_runs` and
    /// recomputed.
    pub superseded_runs: u64,
    /// Pendulum jobs only: the campaign without its impacts (counted; `impacts.csv` has
    /// them), and the calibration of the contact e when asked ([`crate::service::impacts`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pendulum: Option<serde_json::Value>,
}

/// How a calibration's adaptive design went.
#[derive(Debug, Clone, Serialize)]
pub struct DesignReport {
    /// The design's settings (budget, points, target width, ...).
    pub settings: DesignSettings,
    /// Runs the design used.
    pub runs_used: usize,
    /// The first design, then each step, in the order they ran.
    pub steps: Vec<DesignStep>,
    /// Why the design stopped.
    pub stop: StopReason,
    /// That, in words, with the numbers.
    pub stop_text: String,
}

/// One batch of a design: its friction angles \[deg\] and its seeds `seeds[0]..=seeds[1]`. A
/// calibration's step gives each angle `replicates` seeds of its own, in order (angle i from
/// `seeds[0] + i replicates`, [`step_runs`]); a sweep's (and a calibration's stored before
/// steps had `replicates`) runs every seed at every angle.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct DesignStep {
    /// The batch's friction angles \[deg\].
    pub friction_deg: Vec<f64>,
    /// First and last seed of the batch.
    pub seeds: [u64; 2],
    #[serde(default, skip_serializing_if = "Option::is_none")]
    /// Seeds per angle (a calibration's step); None: every seed at every angle.
    pub replicates: Option<u64>,
}

impl DesignStep {
    /// Every angle with all of `seeds`, as a sweep runs them.
    pub fn shared(friction_deg: Vec<f64>, seeds: std::ops::RangeInclusive<u64>) -> Self {
        Self {
            friction_deg,
            seeds: [*seeds.start(), *seeds.end()],
            replicates: None,
        }
    }

    /// A calibration's step: each angle with `replicates` seeds of its own from `first_seed`.
    pub fn per_run(friction_deg: Vec<f64>, first_seed: u64, replicates: usize) -> Self {
        let runs = step_runs(&friction_deg, first_seed, replicates);
        let last = runs.last().map_or(first_seed, |r| r.1);
        Self {
            friction_deg,
            seeds: [first_seed, last],
            replicates: Some(replicates as u64),
        }
    }

    /// Its runs as (friction \[deg\], seed), friction by friction.
    pub fn runs(&self) -> Vec<(f64, u64)> {
        let [first, last] = self.seeds;
        match self.replicates {
            Some(r) => step_runs(&self.friction_deg, first, r as usize),
            None => self
                .friction_deg
                .iter()
                .flat_map(|&phi| (first..=last).map(move |s| (phi, s)))
                .collect(),
        }
    }

    /// The seed after its last.
    pub fn next_seed(&self) -> u64 {
        self.seeds[1].saturating_add(1)
    }
}

/// A calibration's answer and the design that led to it.
#[derive(Debug, Clone)]
pub struct CalibrationOutcome {
    /// The analysis of the job's runs.
    pub calibration: Calibration,
    /// How the adaptive design went.
    pub design: DesignReport,
}

impl JobSummary {
    /// A job's summary from its stored runs (and a calibration's outcome, if any).
    pub fn new(kind: JobKind, runs: &[RunRow], outcome: Option<CalibrationOutcome>) -> Self {
        let angles = angles(runs);
        let (calibration, design) =
            outcome.map_or((None, None), |o| (Some(o.calibration), Some(o.design)));
        Self {
            kind,
            runs: runs.len(),
            no_deposit_runs: angles.iter().filter(|a| a.means().is_none()).count(),
            frictions: summarise_by_friction(&angles),
            calibration,
            design,
            engine: None,
            restitution: None,
            superseded_runs: 0,
            pendulum: None,
        }
    }
}

/// The answer of a finished calibration, as `summary.csv` repeats it on every row.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct Answer {
    /// The chosen friction angle \[deg\].
    pub friction_deg: f64,
    /// Identified: the 95% interval; not: the angles consistent with the lab (None: none).
    pub interval_deg: Option<[f64; 2]>,
    /// The data pin the estimate ([`Calibration::identified`]).
    pub identified: bool,
    /// Why they do not, in words (empty when identified).
    pub reasons: Vec<String>,
    /// What the interval is made of (absent in jobs stored before it was reported).
    #[serde(default)]
    pub interval: Option<AnswerShares>,
}

/// The split of the answer interval's variance.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
pub struct AnswerShares {
    /// The lab mean's share at the estimate [-]; the rest is the simulations'.
    pub lab_variance_share: Option<f64>,
}

impl Answer {
    /// The lab mean's share of the interval's variance [-], if known.
    pub fn lab_variance_share(&self) -> Option<f64> {
        self.interval.and_then(|i| i.lab_variance_share)
    }
}

/// The answer in words: the friction angle and interval, and whether they can be trusted. A
/// NOT-identified answer gives the angles consistent with the lab instead of an interval.
pub fn answer_text(a: &Answer) -> String {
    let range = |[lo, hi]: [f64; 2]| format!("{lo:.2}-{hi:.2} deg");
    match (a.identified, a.interval_deg) {
        (true, Some(i)) => format!(
            "friction angle {:.2} deg, 95% interval {}{}: identified",
            a.friction_deg,
            range(i),
            a.lab_variance_share()
                .map_or(String::new(), |share| format!(
                    " (its variance {:.0}% the lab's, {:.0}% the simulations')",
                    100.0 * share,
                    100.0 * (1.0 - share)
                ))
        ),
        _ => format!(
            "friction angle NOT identified (the closest fit, {:.2} deg, is not an answer); \
             angles consistent with the lab: {}; because {}",
            a.friction_deg,
            a.interval_deg.map_or("none".to_string(), range),
            a.reasons.join("; ")
        ),
    }
}

/// The answer inside a stored job summary (JSON), if it holds a calibration.
pub fn answer_of(summary_json: &str) -> Option<Answer> {
    #[derive(Deserialize)]
    struct Stored {
        calibration: Option<Answer>,
    }
    serde_json::from_str::<Stored>(summary_json)
        .ok()?
        .calibration
}

/// A succeeded run's result as stored: the `TestResult`'s JSON with the 8 profiles the angles
/// were read off added (`profiles`), so that its deposit can be drawn later.
pub fn stored_result(result: &TestResult) -> Option<String> {
    let mut json = serde_json::to_value(result).ok()?;
    json.as_object_mut()?.insert(
        "profiles".into(),
        serde_json::to_value(&result.profiles).ok()?,
    );
    serde_json::to_string(&json).ok()
}

/// What the deposit figure reads from a stored result.
#[derive(Deserialize)]
struct StoredDeposit {
    inputs: StoredInputs,
    directions: Vec<Option<DirectionAngles>>,
    /// Absent in runs stored before the profiles were kept.
    profiles: Option<Vec<Profile>>,
}

#[derive(Deserialize)]
struct StoredInputs {
    measure: StoredMeasure,
}

#[derive(Deserialize)]
struct StoredMeasure {
    mode: ProfileMode,
    plate_radius_m: Option<f64>,
}

/// The deposit figure of a stored run: its 8 profiles with the fitted lines and triangles.
/// Nothing to draw (a failed run, no deposit, a run stored before the profiles were kept) is
/// [`FigureError::NoData`] with why.
pub fn deposit_figure(title: &str, run: &RunRow) -> Result<String, FigureError> {
    let no_data = |why: &str| Err(FigureError::NoData(why.to_string()));
    let Some(json) = run.result.as_deref() else {
        return no_data("the run failed: no deposit to draw");
    };
    if run.no_deposit == Some(true) {
        return no_data("the run left no deposit");
    }
    let stored: StoredDeposit = serde_json::from_str(json)
        .map_err(|e| FigureError::Draw(format!("the stored result is unreadable: {e}")))?;
    let Some(profiles) = stored.profiles else {
        return no_data("the run was stored by a build that did not keep its profiles");
    };
    deposit_svg(
        title,
        &profiles,
        &stored.directions,
        stored.inputs.measure.plate_radius_m,
        stored.inputs.measure.mode,
    )
}

/// The per-direction angles inside a stored result.
#[derive(Deserialize)]
struct StoredAngles {
    alpha1_deg: Vec<Option<f64>>,
    alpha2_deg: Vec<Option<f64>>,
}

/// The angles of the succeeded runs.
pub fn angles(runs: &[RunRow]) -> Vec<RunAngles> {
    runs.iter()
        .filter_map(|r| {
            let stored: StoredAngles = serde_json::from_str(r.result.as_deref()?).ok()?;
            Some(RunAngles {
                friction_deg: r.friction_deg,
                seed: r.seed,
                alpha1_deg: stored.alpha1_deg,
                alpha2_deg: stored.alpha2_deg,
                alpha1_mean_deg: r.alpha1_mean_deg,
                alpha2_mean_deg: r.alpha2_mean_deg,
            })
        })
        .collect()
}

pub(super) fn cell(v: Option<f64>) -> String {
    v.map(|x| x.to_string()).unwrap_or_default()
}

/// `runs.csv`: one row per simulation; angles \[deg\], masses \[kg\], wall time \[s\], the engine
/// fingerprint and repose version that computed it; empty cells
/// where there is no value (a direction without a flank, a run without a deposit or that
/// failed).
pub fn runs_csv(runs: &[RunRow]) -> Result<String, csv::Error> {
    let angles = angles(runs);
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header = vec!["friction_deg".to_string(), "seed".into(), "status".into()];
    for angle in ["alpha1", "alpha2"] {
        header.extend((1..=DIRECTIONS).map(|d| format!("{angle}_{d}_deg")));
    }
    header.extend(
        [
            "alpha1_mean_deg",
            "alpha2_mean_deg",
            "no_deposit",
            "mass_on_plate_kg",
            "spilled_mass_kg",
            "wall_s",
            "finished_at",
            "error",
            "engine",
            "repose_version",
            "worker",
        ]
        .map(String::from),
    );
    w.write_record(&header)?;
    for r in runs {
        let a = angles
            .iter()
            .find(|a| a.friction_deg == r.friction_deg && a.seed == r.seed);
        let mut row = vec![
            r.friction_deg.to_string(),
            r.seed.to_string(),
            r.status.clone(),
        ];
        for directions in [a.map(|a| &a.alpha1_deg), a.map(|a| &a.alpha2_deg)] {
            row.extend(
                (0..DIRECTIONS).map(|d| cell(directions.and_then(|v| v.get(d).copied().flatten()))),
            );
        }
        row.extend([
            cell(r.alpha1_mean_deg),
            cell(r.alpha2_mean_deg),
            r.no_deposit.map(|b| b.to_string()).unwrap_or_default(),
            cell(r.mass_on_plate_kg),
            cell(r.spilled_mass_kg),
            r.wall_s.to_string(),
            r.finished_at.clone(),
            r.error.clone().unwrap_or_default(),
            r.engine.clone().unwrap_or_default(),
            r.repose_version.clone().unwrap_or_default(),
            r.worker.clone().unwrap_or_default(),
        ]);
        w.write_record(&row)?;
    }
    into_string(w)
}

/// `summary.csv`: one row per friction angle, the box-plot statistics of alpha1 and alpha2
/// over every direction of every run with a deposit \[deg\]; a finished calibration's answer
/// (friction, interval, `identified` and why not) is repeated on every row, so a reader of the
/// file alone cannot miss it.
pub fn summary_csv(
    frictions: &[FrictionSummary],
    answer: Option<&Answer>,
) -> Result<String, csv::Error> {
    let stats = ["n", "min", "q1", "median", "q3", "max", "mean", "std"];
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header = vec![
        "friction_deg".to_string(),
        "runs".into(),
        "deposit_runs".into(),
    ];
    for angle in ["alpha1", "alpha2"] {
        header.extend(stats.iter().map(|&s| {
            if s == "n" {
                format!("{angle}_n")
            } else {
                format!("{angle}_{s}_deg")
            }
        }));
    }
    header.extend(
        [
            "answer_friction_deg",
            "answer_interval_low_deg",
            "answer_interval_high_deg",
            "answer_lab_variance_share",
            "identified",
            "not_identified_because",
        ]
        .map(String::from),
    );
    let answer_cells = answer.map_or(vec![String::new(); 6], |a| {
        vec![
            a.friction_deg.to_string(),
            a.interval_deg.map_or(String::new(), |i| i[0].to_string()),
            a.interval_deg.map_or(String::new(), |i| i[1].to_string()),
            a.lab_variance_share()
                .map_or(String::new(), |share| share.to_string()),
            a.identified.to_string(),
            a.reasons.join("; "),
        ]
    });
    w.write_record(&header)?;
    for f in frictions {
        let mut row = vec![
            f.friction_deg.to_string(),
            f.runs.to_string(),
            f.deposit_runs.to_string(),
        ];
        for s in [&f.alpha1_deg, &f.alpha2_deg] {
            let values = |s: &Summary| {
                vec![
                    s.n.to_string(),
                    s.min.to_string(),
                    s.q1.to_string(),
                    s.median.to_string(),
                    s.q3.to_string(),
                    s.max.to_string(),
                    s.mean.to_string(),
                    s.std.to_string(),
                ]
            };
            row.extend(s.as_ref().map_or(vec![String::new(); stats.len()], values));
        }
        row.extend(answer_cells.iter().cloned());
        w.write_record(&row)?;
    }
    into_string(w)
}

pub(super) fn into_string(w: csv::Writer<Vec<u8>>) -> Result<String, csv::Error> {
    let bytes = w
        .into_inner()
        .map_err(|e| csv::Error::from(e.into_error()))?;
    String::from_utf8(bytes).map_err(|e| csv::Error::from(std::io::Error::other(e)))
}

/// How a job's angles are drawn: a calibration's objective and range (its fit, estimate and
/// flags are drawn), or a sweep's friction angles (None: the runs').
#[derive(Debug, Clone, PartialEq)]
pub enum AnglesPlan {
    /// A calibration: its fit and estimate are drawn.
    Calibration {
        /// The objective whose estimate is drawn.
        objective: Objective,
        /// The range searched \[deg\].
        friction_range_deg: [f64; 2],
    },
    /// A sweep.
    Sweep {
        /// The friction angles planned \[deg\] (None: the runs').
        friction_deg: Option<Vec<f64>>,
    },
}

impl AnglesPlan {
    /// How a job of `spec` is drawn.
    pub fn of(spec: &JobSpec) -> Self {
        match &spec.plan {
            Plan::Calibration {
                objective,
                friction_range_deg,
                ..
            } => Self::Calibration {
                objective: *objective,
                friction_range_deg: *friction_range_deg,
            },
            Plan::Sweep { friction_deg } => Self::Sweep {
                friction_deg: Some(friction_deg.clone()),
            },
            // No deposit: nothing is drawn (the route refuses the kind first).
            Plan::Pendulum(p) => Self::Sweep {
                friction_deg: Some(vec![p.friction_deg]),
            },
        }
    }
}

/// The deposit-angle figure of a job from the runs so far (so it grows while the job runs):
/// the boxes per friction angle, the material's lab angles, and for a calibration the fit,
/// estimate and flags of the runs so far (none while fewer than two angles have a deposit).
/// The x axis spans the calibration's range or the sweep's angles.
pub fn angles_figure(
    title: &str,
    angles: &[RunAngles],
    material: &Material,
    plan: &AnglesPlan,
) -> Result<String, FigureError> {
    let frictions = summarise_by_friction(angles);
    let lab = material.report().deposit;
    let (calibration, range) = match plan {
        AnglesPlan::Calibration {
            objective,
            friction_range_deg,
        } => {
            let calibration = LabTarget::from_tests(&material.definition.deposit).and_then(|t| {
                calibrate(
                    angles,
                    &t,
                    &CalibrationSettings::new(*objective, *friction_range_deg),
                )
                .ok()
            });
            (calibration, *friction_range_deg)
        }
        AnglesPlan::Sweep { friction_deg } => {
            let run: Vec<f64> = angles.iter().map(|a| a.friction_deg).collect();
            let (lo, hi) = friction_deg
                .as_deref()
                .unwrap_or(&run)
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| {
                    (lo.min(x), hi.max(x))
                });
            (None, [lo, hi])
        }
    };
    crate::figures::angles_svg(title, &frictions, lab.as_ref(), calibration.as_ref(), range)
}

/// The runs of a `runs.csv` (as [`runs_csv`] writes it) as the calibration reads them: the
/// per-direction and mean angles of every succeeded run. A missing column or an unreadable
/// cell is an error naming its row and column.
pub fn run_angles_from_csv(text: &str) -> Result<Vec<RunAngles>, String> {
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let header = reader.headers().map_err(|e| e.to_string())?.clone();
    let column = |name: &str| {
        header
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| format!("no column `{name}`"))
    };
    let direction_columns = |angle: &str| -> Result<Vec<usize>, String> {
        (1..=DIRECTIONS)
            .map(|d| column(&format!("{angle}_{d}_deg")))
            .collect()
    };
    let (friction, seed, status) = (column("friction_deg")?, column("seed")?, column("status")?);
    let (alpha1, alpha2) = (direction_columns("alpha1")?, direction_columns("alpha2")?);
    let (mean1, mean2) = (column("alpha1_mean_deg")?, column("alpha2_mean_deg")?);
    let mut runs = Vec::new();
    for (k, record) in reader.records().enumerate() {
        let row = k + 2;
        let record = record.map_err(|e| format!("row {row}: {e}"))?;
        let cell = |c: usize| -> Result<Option<f64>, String> {
            let v = record.get(c).unwrap_or("").trim();
            if v.is_empty() {
                return Ok(None);
            }
            v.parse::<f64>()
                .map(Some)
                .map_err(|_| format!("row {row}, column `{}`: not a number: `{v}`", &header[c]))
        };
        if record.get(status) != Some("succeeded") {
            continue;
        }
        let directions = |cols: &[usize]| cols.iter().map(|&c| cell(c)).collect::<Result<_, _>>();
        runs.push(RunAngles {
            friction_deg: cell(friction)?.ok_or_else(|| format!("row {row}: no friction_deg"))?,
            seed: record
                .get(seed)
                .and_then(|v| v.trim().parse().ok())
                .ok_or_else(|| format!("row {row}, column `seed`: not an integer"))?,
            alpha1_deg: directions(&alpha1)?,
            alpha2_deg: directions(&alpha2)?,
            alpha1_mean_deg: cell(mean1)?,
            alpha2_mean_deg: cell(mean2)?,
        });
    }
    Ok(runs)
}
