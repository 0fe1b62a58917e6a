//! Friction calibration from simulated deposit angles (paper Eq. 1): per-friction box-plot
//! statistics, the objective, least-squares fits of alpha1(phi) and alpha2(phi), the search for
//! the best friction angle on the fits (argmin), and its bootstrap interval.
//!
//! Pure computation: what a job's runs measured goes in, numbers come out; the service and the
//! `calibrate` command store and schedule the runs.

mod analysis;
mod fit;
mod objective;
mod plan;
mod search;
mod summary;

pub use analysis::{
    BootstrapReport, Calibration, CalibrationError, CalibrationSettings, Estimate, Estimates,
    EvaluatedPoint, FitReport, best_friction, calibrate,
};
pub use fit::Polynomial;
pub use objective::{LabTarget, MIN_SCALE_DEG, Objective};
pub use plan::{design_points, refine_points, round_friction};
pub use search::minimise;
pub use summary::{FrictionSummary, RunAngles, summarise_by_friction};
