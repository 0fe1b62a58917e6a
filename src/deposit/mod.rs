//! The virtual cylinder-lift deposit test (paper section 3.1): measurement of the deposit
//! angles alpha1 and alpha2.

mod export_lammps;
mod fidelity;
mod fill;
mod fingerprint;
mod measure;
mod output;
mod phases;
mod scene;
mod twin;

pub use export_lammps::{
    LAMMPS_BODIES_FILE, LAMMPS_BODIES_OUT, LAMMPS_DATA_FILE, LAMMPS_INPUT_FILE, LAMMPS_README_FILE,
    LAMMPS_SPHERES_OUT, LammpsContact, LammpsDeck,
};
pub use fidelity::{FILL_CANDIDATES, Fidelity, MAX_FILL_CANDIDATES};
pub(crate) use fill::random_orientation;
pub use fill::{ColumnShape, Placement, column_shape, fill_column, placed_spheres};
pub use fingerprint::engine_fingerprint;
pub(crate) use fingerprint::short_hash;
pub use measure::{
    DEFAULT_WINDOW_GRAINS, DirectionAngles, FitLine, MeasureConfig, Profile, ProfileMode,
    RIM_TOLERANCE_GRAINS, RadiusSource, dense_mean_angles, mean_angle, mean_angles, measure,
};
pub use output::{read_spheres, write_state};
pub use phases::{
    FILL_SPEED_CAP_M_S, LIFT_CHECK_STEPS, PhaseTime, REST_DURATION_S, SETTLE_CHECK_S,
};
pub use scene::{
    ClumpState, FilledColumn, FinalState, ParticleModel, Progress, ProgressUpdate, REST_MAX_TIME_S,
    SKIN_FRACTION, TestInputs, TestResult, fill_test, run_test,
};
pub use twin::{
    TWIN_FIRST_SEED, TwinError, TwinRecords, TwinTest, simulation_inputs_hash, twin_records,
};
