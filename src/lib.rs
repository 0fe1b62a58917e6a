//! repose: calibration of DEM contact parameters for natural gravels.
pub mod dem;
