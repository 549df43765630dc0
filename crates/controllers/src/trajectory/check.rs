//! What a trajectory sampler asks of a path: the interface of its rejection test.

use dynamics::Model;

use super::Quintic;
use crate::error::ControllerError;

/// A test a configuration and a whole path must pass to be sampled; a
/// [`crate::TrajectorySampler`] draws until one passes. [`crate::WorkspaceCheck`] is the UR5's
/// (the paper's workspace), [`crate::LimitsCheck`] any serial arm's.
pub trait PathCheck {
    /// The arm the paths are for.
    fn model(&self) -> &Model;
    /// Whether a start configuration can begin a path (a cheap test before the path's).
    fn configuration_ok(&mut self, q: &[f64]) -> Result<bool, ControllerError>;
    /// Whether the whole path passes.
    fn path_ok(&mut self, path: &Quintic) -> Result<bool, ControllerError>;
}
