//! The fidelity report: the cylinder-lift test at a reference fidelity and at cheaper settings
//! (one knob at a time, and in combinations), every setting on the same seeds; the wall time and
//! steps of each against the change of the mean deposit angles, with the seed-to-seed spread at
//! the reference as the noise floor (a change smaller than the spread cannot be told from
//! noise with these seeds).
//!
//! `plan` holds the settings each plan compares, `runs` the tests (their keys, running or
//! reusing them, their CSV), `compare` the statistics, verdicts and Pareto front, and `report`
//! the report that ties them together and its files.

mod compare;
mod plan;
mod report;
mod runs;

pub use compare::{ACCEPTED_ERROR_DEG, SettingRow};
pub use plan::{FidelityMode, QUICK_BASE, Setting, fidelity_plan};
pub use report::{FidelityReport, fidelity_markdown, run_fidelity, write_fidelity_report};
pub use runs::{
    DENSE_DIRECTION_SETS, FidelityJob, RunRecord, engine_fingerprint, read_runs, run_key,
    write_runs,
};
