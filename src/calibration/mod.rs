//! Friction calibration from simulated deposit angles (paper Eq. 1): per-friction box-plot
//! statistics, the objective, least-squares fits of alpha1(phi) and alpha2(phi), the search for
//! the best friction angle on the fits (argmin), whether the data identify it, its interval,
//! and the adaptive choice of the angles to simulate; synthetic responses check the interval's
//! coverage and the design's savings without a DEM run.
//!
//! Pure computation: what a job's runs measured goes in, numbers come out; the service and the
//! `calibrate` command store and schedule the runs.

mod analysis;
mod fit;
mod identify;
mod interval;
mod objective;
mod plan;
mod search;
mod summary;
mod synthetic;

pub use analysis::{
    Calibration, CalibrationError, CalibrationSettings, Curve, CurveReport, Estimate, Estimates,
    EvaluatedPoint, FitReport, LabReport, calibrate,
};
pub use fit::{LevellingCurve, Polynomial, ResponseFit, Shape};
pub use identify::{AngleCheck, Identification, MAX_MISFIT_SD, MIN_SLOPE_SE, REACH_SE};
pub use interval::{FORECAST_LAB_TESTS, IntervalForecast, IntervalMethod, IntervalReport};
pub use objective::{LabTarget, MIN_SCALE_DEG, Objective};
pub use plan::{
    DesignOutcome, DesignSettings, LAB_LIMITED_GAIN, NextStep, StopReason, design_points,
    next_step, next_step_with, round_friction, run_design, step_runs,
};
pub use search::minimise;
pub use summary::{FrictionSummary, RunAngles, summarise_by_friction};
pub use synthetic::{
    AdaptiveOutcome, CoverageOutcome, SMOKE_SEED_SHARE, Saturating, SeedLayout, SyntheticLab,
    SyntheticResponse, run_adaptive, run_coverage,
};
