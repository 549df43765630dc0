//! The plant a run meets: how a realism profile's plant differs from the controllers' model
//! ([`plant_error`]).

pub mod plant_error;

pub use plant_error::PlantError;
