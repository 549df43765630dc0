//! The procedures that make the experiment's inputs: the paper's data collection for offline
//! training ([`collect`], [`dataset`]) and the calibration that fixes its unstated gains and
//! friction ([`calibrate`]).

pub mod calibrate;
pub mod collect;
pub mod dataset;
