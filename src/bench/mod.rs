//! Benchmarks: the engine's speed, and the fidelity report (speed against error of the
//! cylinder-lift test's shortcuts).

mod engine;
mod fidelity;

pub use engine::{
    BENCH_MATERIAL, BenchScene, EngineTiming, engine, engine_markdown, lammps_column, lattice_pile,
    ten_sphere_clump, tetrahedral_clump,
};
pub use fidelity::{
    ACCEPTED_ERROR_DEG, DENSE_DIRECTION_SETS, FidelityJob, FidelityMode, FidelityReport,
    QUICK_BASE, RunRecord, Setting, SettingRow, TOST_Z, engine_fingerprint, fidelity_markdown,
    fidelity_plan, read_runs, run_fidelity, run_key, tost_z, write_fidelity_report, write_runs,
};
