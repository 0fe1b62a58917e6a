//! repose: calibration of DEM contact parameters for natural gravels.
//!
//! A gravel's grains are represented as rigid clumps of spheres with Hertz-Mindlin contacts, so
//! that the only contact parameters are physical: Young's modulus E, Poisson's ratio nu, the
//! coefficient of restitution e and the contact friction angle phi_mu (Zarattini & Gabrieli).
//! repose simulates the lab's cylinder-lift deposit test in its own engine, measures the
//! deposit's angles alpha1 (the flank's steepest slope) and alpha2 (height over radius) as the
//! lab reads them off photographs, and calibrates phi_mu: the angle whose simulated deposits
//! match the lab's, with an interval and whether the data identify it. The restitution is
//! checked, and calibrated if asked, on a simulated double pendulum. SI units throughout
//! (angles in degrees where a name ends in `_deg`).
//!
//! # Modules
//!
//! - [`dem`]: the engine (pure computation): clumps, walls, Hertz-Mindlin contacts with
//!   damping for a requested e, the integrator, neighbour grid and time-step estimate.
//! - [`material`]: what a lab submits (grading, grain shapes, deposit angles, pendulum
//!   records), its validation, the grain populations matching the grading, and the three
//!   bundled materials of the paper (M1, M2, M3).
//! - [`mesh`]: scanned grains: reading STL, OBJ and PLY, exact mass properties, clumps of
//!   spheres made from a mesh and their accuracy; generated stones.
//! - [`deposit`]: the virtual cylinder-lift test (fill, lift, rest, measurement), its
//!   fidelity shortcuts, twin labs and the export to LAMMPS.
//! - [`calibration`]: fits of alpha1(phi) and alpha2(phi), the best friction angle of each
//!   objective, its identification and interval, the adaptive design of the runs, and
//!   synthetic responses to check all that without a DEM run.
//! - [`pendulum`]: the lab's double pendulum in the engine, and the calibration of the
//!   contact e against the lab's records.
//! - [`verify`]: the analytic benchmarks of the engine (Hertz impacts, incline, rotation,
//!   settling, mass properties).
//! - [`bench`](mod@bench): the engine's speed, and the fidelity report (speed against error).
//! - [`figures`]: the paper's figures as SVG.
//! - [`tables`]: text tables of the material reports.
//! - [`service`]: the REST service: a job queue in SQLite or PostgreSQL and its workers.
//! - [`cli`]: the command line.
//!
//! # A virtual cylinder-lift test
//!
//! One test of the bundled M2 gravel at phi_mu = 30 deg, at a reduced fidelity (8% of the
//! lab's fill, softened grains, a fast lift) that runs in a few seconds in the release
//! profile; the defaults ([`deposit::Fidelity::default`]) are what a calibration uses.
//!
//! ```
//! use repose::deposit::{Fidelity, TestInputs, run_test};
//! use repose::material::{BundledMaterial, bundled_json, check};
//!
//! let (report, material) = check(&bundled_json(BundledMaterial::M2));
//! assert!(report.valid);
//! let material = material.expect("M2 is a valid material");
//! let fidelity = Fidelity {
//!     fill_mass_fraction: 0.08,
//!     stiffness_scale: 3e-4,
//!     lift_speed_m_s: 0.2,
//!     rest_speed_m_s: 0.1,
//!     ..Fidelity::default()
//! };
//! let inputs = TestInputs::for_material(&material, 30.0, 1, fidelity);
//! let result = run_test(&material, &inputs, &mut |_| {}, None).expect("the test runs");
//!
//! // Nothing is lost: what is on the plate and what fell off make up the fill [kg].
//! let mass = result.mass_on_plate_kg + result.spilled_mass_kg;
//! assert!((mass - result.fill_mass_kg).abs() < 1e-9 * result.fill_mass_kg);
//! // The column slumped into a heap, measured in each of the lab's eight directions.
//! assert!(!result.no_deposit);
//! assert!(result.directions.len() == 8 && result.directions.iter().all(Option::is_some));
//! let alpha1 = result.alpha1_mean_deg.expect("a measured deposit");
//! let alpha2 = result.alpha2_mean_deg.expect("a measured deposit");
//! for angle in [alpha1, alpha2] {
//!     assert!(angle.is_finite() && angle > 0.0 && angle < 90.0, "{angle} deg");
//! }
//! // The deposit's highest point is lower than the column's top as the fill placed it [m].
//! let height = result.directions.iter().flatten().map(|d| d.height_m).fold(0.0, f64::max);
//! assert!(height < result.column_placed.height_m);
//! // alpha2 = atan(H / R) in every direction, and the heap spread beyond the cylinder [m].
//! let cylinder_radius_m = 0.5e-3 * material.definition.test.cylinder_diameter_mm;
//! for d in result.directions.iter().flatten() {
//!     assert!((d.alpha2_deg.to_radians().tan() - d.height_m / d.radius_m).abs() < 1e-9);
//!     assert!(d.radius_m > cylinder_radius_m);
//! }
//! ```
//!
//! # A calibration
//!
//! The friction angle from simulated runs and a lab's tests. Here the runs come from a
//! synthetic response shaped like M2's ([`calibration::SyntheticResponse::m2_like`]) with a
//! known answer, 20 deg, instead of DEM runs, so it takes milliseconds; a job feeds
//! [`calibration::calibrate`] the mean angles of its [`deposit::run_test`] results the same
//! way.
//!
//! ```
//! use repose::calibration::{
//!     CalibrationSettings, Objective, RunAngles, SyntheticLab, SyntheticResponse, calibrate,
//!     design_points,
//! };
//!
//! let response = SyntheticResponse::m2_like();
//! let truth_deg = 20.0;
//! // The lab: two tests of eight directions whose means are the response at the truth.
//! let lab = response.lab(SyntheticLab::Exact, truth_deg, 0);
//! // Seven friction angles over 10-45 deg, three seeds each, scattered about the response
//! // by a seed's deviation (deterministic here, +-1 deg).
//! let mut runs = Vec::new();
//! for phi in design_points([10.0, 45.0], 7) {
//!     for (seed, offset) in [(1, -1.0), (2, 0.0), (3, 1.0)] {
//!         let (a1, a2) = response.mean(phi);
//!         let (a1, a2) = (a1 + offset, a2 + 0.5 * offset);
//!         runs.push(RunAngles {
//!             friction_deg: phi,
//!             seed,
//!             alpha1_deg: vec![Some(a1); 8],
//!             alpha2_deg: vec![Some(a2); 8],
//!             alpha1_mean_deg: Some(a1),
//!             alpha2_mean_deg: Some(a2),
//!         });
//!     }
//! }
//! let settings = CalibrationSettings::new(Objective::Combined, [10.0, 45.0]);
//! let calibration = calibrate(&runs, &lab, &settings).expect("a calibration");
//!
//! let estimate = calibration.chosen();
//! let [lo, hi] = estimate.interval_deg.expect("an interval");
//! assert!(estimate.covers(truth_deg), "{lo}..{hi} deg");
//! assert!((estimate.friction_deg - truth_deg).abs() < 2.0);
//! assert!(lo < estimate.friction_deg && estimate.friction_deg < hi);
//! ```
#![deny(missing_docs)]

pub mod bench;
pub mod calibration;
pub mod cli;
pub mod dem;
pub mod deposit;
pub mod figures;
pub mod material;
pub mod mesh;
pub mod pendulum;
pub mod service;
pub mod tables;
pub mod verify;

/// This build's version, as every stored run and `GET /health` report it.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
