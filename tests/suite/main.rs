//! The regression tests, one file per check (its header says what it checks against which
//! reference), in one test binary: a binary per file linked the library and its dependencies
//! 48 times over. `cargo test --release --test suite <file>` runs one file's tests (their
//! names begin with the file's). The service's tests are `tests/service/`; the allocation
//! count, which installs a counting allocator for its whole binary, is `tests/no_allocation_per_step.rs`.

#[path = "../common/mod.rs"]
mod common;

mod body_removal;
mod bundled_materials;
mod calibration_coverage;
mod calibration_identification;
mod calibration_lab_limited;
mod calibration_math;
mod calibration_saturating_fit;
mod cli_calibrate;
mod cli_clump;
mod cli_completions;
mod cli_conventions;
mod cli_impact;
mod cli_material;
mod cli_pendulum;
mod cli_simulate;
mod cli_worker;
mod clump_free_rotation;
mod clump_reduction;
mod deposit_alpha2_radius;
mod deposit_conservation;
mod deposit_fill;
mod deposit_measure_cone;
mod deposit_measure_window_edge;
mod deposit_spheres_roll_off;
mod docs_guide;
mod export_lammps;
mod fidelity_report;
mod figures;
mod hertz_rebound;
mod incline_block;
mod mass_properties;
mod material_schema_file;
mod material_validation;
mod mesh_clump;
mod mesh_polar;
mod mesh_properties;
mod mesh_read;
mod mesh_stone;
mod neighbor_skin_independence;
mod oblique_impact;
mod pendulum_calibration;
mod pendulum_clumps;
mod pendulum_spheres;
mod population_grading;
mod reevaluation_at_rest_positions;
mod request_bounds;
mod restitution_damping;
mod rotation_batch;
mod settling_box;
mod sleeping_bodies;
mod stability_clump_shapes;
mod stability_column_at_rest;
mod stability_contact_detection;
mod stability_fast_impact;
mod stability_friction;
mod stability_guard;
mod stability_initial_overlap;
mod stability_real_stiffness;
mod stability_restitution_extremes;
mod stability_wall_edges;
mod thread_independence;
mod time_step;
mod wall_contacts;
