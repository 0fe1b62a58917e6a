//! The in-process DEM engine: rigid clumps of spheres with Hertz-Mindlin contacts.
//!
//! Pure computation: no I/O, no HTTP, SQL or async runtime. SI units throughout.

mod body;
mod clump;
mod contact;
mod damping;
mod drift;
mod error;
mod forces;
mod grid;
mod integrator;
mod material;
mod tether;
mod wall;
mod world;

pub use body::{Bodies, Spheres};
pub use clump::{ClumpTemplate, DEFAULT_MASS_RESOLUTION, MassProperties, Sphere};
pub use contact::{ContactState, hertz_mindlin, stored_energy};
pub use damping::{
    closed_form_damping_ratio, damping_ratio_for_restitution, restitution_for_damping_ratio,
};
pub use error::EngineError;
pub use integrator::{rotate_free, rotate_free_batch};
pub use material::{ContactPair, HERTZ_DURATION_FACTOR, Material, rayleigh_time};
pub use tether::{TETHER_DAMPING_RATIO, TETHER_STEPS_PER_PERIOD, Tether};
pub use wall::{Wall, WallProbe, WallShape, open_box};
pub use world::{PhaseTimes, SleepConfig, TimeStepEstimate, World, WorldConfig};
