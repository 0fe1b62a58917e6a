//! A pendulum job's work and what it leaves: the campaign (and the calibration of the contact
//! e when asked) run as `repose pendulum` runs them, stored as its one run's result (JSON), the
//! job's summary read off it (everything but the impacts), and its CSV files: `impacts.csv`
//! (one row per impact) and `summary.csv` (the campaign, each contact e calibrated at, the
//! lab).

use serde::Deserialize;
use serde_json::Value;

use super::db::RunRow;
use super::request::PendulumWork;
use super::results::{cell, into_string};
use crate::dem::EngineError;
use crate::material::Material;
use crate::pendulum::{PendulumRun, run_pendulum};

/// Runs the pendulum job `work` on the calling thread's rayon pool, as `repose pendulum` runs
/// it ([`run_pendulum`]).
pub fn run_pendulum_job(
    material: &Material,
    work: &PendulumWork,
) -> Result<PendulumRun, EngineError> {
    run_pendulum(
        material,
        &work.setup(),
        (work.impacts as usize, work.seed),
        &work.calibrate_e,
    )
}

/// The job's summary of a stored pendulum run (its result's JSON): everything but the
/// impacts, which are counted (`impacts`, `accepted_impacts`); their rows are `impacts.csv`.
pub fn pendulum_report(stored: &str) -> Result<Value, String> {
    let mut json: Value =
        serde_json::from_str(stored).map_err(|e| format!("the stored campaign: {e}"))?;
    let object = json
        .as_object_mut()
        .ok_or("the stored campaign is not an object")?;
    let impacts = object
        .remove("impacts")
        .and_then(|v| v.as_array().cloned())
        .unwrap_or_default();
    let accepted = impacts
        .iter()
        .filter(|i| i[2]["accepted"].as_bool() == Some(true))
        .count();
    object.insert("impacts".into(), impacts.len().into());
    object.insert("accepted_impacts".into(), accepted.into());
    Ok(json)
}

/// What the CSV files read from a stored run.
#[derive(Deserialize)]
struct Stored {
    setup: StoredSetup,
    impacts: Vec<(usize, usize, StoredImpact)>,
    simulated: Option<Stats>,
    lab: Option<Stats>,
    calibration: Option<StoredCalibration>,
}

#[derive(Deserialize)]
struct StoredSetup {
    restitution: f64,
}

#[derive(Deserialize)]
struct StoredImpact {
    m_a_kg: f64,
    m_b_kg: f64,
    v_a_before_m_s: [f64; 3],
    v_b_before_m_s: [f64; 3],
    v_a_after_m_s: [f64; 3],
    v_b_after_m_s: [f64; 3],
    contact_duration_s: f64,
    contacts: usize,
    out_of_plane_deg: f64,
    lever_arm_m: f64,
    translational_before_j: f64,
    rotational_after_j: f64,
    result: StoredResult,
    accepted: bool,
}

#[derive(Deserialize)]
struct StoredResult {
    e_energy: Option<f64>,
    e_velocity: f64,
}

/// A summary's statistics as stored ([`crate::material::Summary`]).
#[derive(Deserialize)]
struct Stats {
    n: usize,
    mean: f64,
    std: f64,
    median: f64,
    min: f64,
    max: f64,
}

#[derive(Deserialize)]
struct StoredCalibration {
    points: Vec<StoredPoint>,
    contact_e: f64,
    interval: Option<[f64; 2]>,
    identified: bool,
    reasons: Vec<String>,
}

#[derive(Deserialize)]
struct StoredPoint {
    contact_e: f64,
    impacts: usize,
    accepted: Option<Stats>,
}

/// The succeeded runs' stored campaigns (a pendulum job has one).
fn stored(runs: &[RunRow]) -> Result<Vec<Stored>, csv::Error> {
    runs.iter()
        .filter_map(|r| r.result.as_deref())
        .map(|json| {
            serde_json::from_str(json).map_err(|e| {
                csv::Error::from(std::io::Error::other(format!("the stored campaign: {e}")))
            })
        })
        .collect()
}

/// The columns of `impacts.csv`.
pub const IMPACTS_COLUMNS: [&str; 17] = [
    "impact",
    "grain_a",
    "grain_b",
    "m_a_kg",
    "m_b_kg",
    "v_a_before_x_m_s",
    "v_b_before_x_m_s",
    "v_a_after_x_m_s",
    "v_b_after_x_m_s",
    "e_energy",
    "e_velocity",
    "accepted",
    "out_of_plane_deg",
    "lever_arm_m",
    "rotational_share",
    "contacts",
    "contact_duration_s",
];

/// `impacts.csv`: one row per impact of the stored campaign (none while it runs).
pub fn impacts_csv(runs: &[RunRow]) -> Result<String, csv::Error> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(IMPACTS_COLUMNS)?;
    for campaign in stored(runs)? {
        for (k, (a, b, i)) in campaign.impacts.iter().enumerate() {
            let share = (i.translational_before_j > 0.0)
                .then(|| i.rotational_after_j / i.translational_before_j);
            w.write_record([
                k.to_string(),
                a.to_string(),
                b.to_string(),
                i.m_a_kg.to_string(),
                i.m_b_kg.to_string(),
                i.v_a_before_m_s[0].to_string(),
                i.v_b_before_m_s[0].to_string(),
                i.v_a_after_m_s[0].to_string(),
                i.v_b_after_m_s[0].to_string(),
                cell(i.result.e_energy),
                i.result.e_velocity.to_string(),
                i.accepted.to_string(),
                i.out_of_plane_deg.to_string(),
                i.lever_arm_m.to_string(),
                cell(share),
                i.contacts.to_string(),
                i.contact_duration_s.to_string(),
            ])?;
        }
    }
    into_string(w)
}

/// A pendulum job's `summary.csv`: one row for the campaign (`set` campaign, at its contact
/// e), one per contact e of the calibration (`calibration`), one for the material's records
/// (`lab`); the e of the accepted impacts (energy balance) as n, mean, std, median, min, max;
/// the calibration's answer repeated on every row (empty without one).
pub fn pendulum_summary_csv(runs: &[RunRow]) -> Result<String, csv::Error> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record([
        "set",
        "contact_e",
        "impacts",
        "accepted",
        "e_mean",
        "e_std",
        "e_median",
        "e_min",
        "e_max",
        "answer_contact_e",
        "answer_interval_low",
        "answer_interval_high",
        "identified",
        "not_identified_because",
    ])?;
    for campaign in stored(runs)? {
        let answer = campaign
            .calibration
            .as_ref()
            .map_or(vec![String::new(); 5], |c| {
                vec![
                    c.contact_e.to_string(),
                    cell(c.interval.map(|i| i[0])),
                    cell(c.interval.map(|i| i[1])),
                    c.identified.to_string(),
                    c.reasons.join("; "),
                ]
            });
        let accepted = campaign
            .impacts
            .iter()
            .filter(|(_, _, i)| i.accepted)
            .count();
        let mut rows = vec![(
            "campaign",
            Some(campaign.setup.restitution),
            Some(campaign.impacts.len()),
            accepted,
            campaign.simulated.as_ref(),
        )];
        for p in campaign.calibration.iter().flat_map(|c| &c.points) {
            let n = p.accepted.as_ref().map_or(0, |s| s.n);
            rows.push((
                "calibration",
                Some(p.contact_e),
                Some(p.impacts),
                n,
                p.accepted.as_ref(),
            ));
        }
        let lab = campaign.lab.as_ref();
        rows.push(("lab", None, None, lab.map_or(0, |s| s.n), lab));
        for (set, contact_e, impacts, accepted, stats) in rows {
            let mut row = vec![
                set.to_string(),
                cell(contact_e),
                impacts.map(|n| n.to_string()).unwrap_or_default(),
                accepted.to_string(),
            ];
            row.extend(stats.map_or(vec![String::new(); 5], |s| {
                [s.mean, s.std, s.median, s.min, s.max]
                    .map(|v| v.to_string())
                    .to_vec()
            }));
            row.extend(answer.iter().cloned());
            w.write_record(&row)?;
        }
    }
    into_string(w)
}
