//! The virtual cylinder-lift deposit test (paper section 3.1): measurement of the deposit
//! angles alpha1 and alpha2.

mod measure;

pub use measure::{
    DEFAULT_WINDOW_GRAINS, DirectionAngles, MeasureConfig, Profile, ProfileMode, measure,
};
