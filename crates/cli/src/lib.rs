//! The library half of the idlearn command-line tool: the closed-loop [`harness`] that runs the
//! paper's controllers on the simulated UR5 and collects training data. The `idlearn` binary
//! and the Python bindings both call it; it is the one place that sees both the plant
//! (`sim`) and the controllers.

pub mod harness;
pub mod mcap_log;
