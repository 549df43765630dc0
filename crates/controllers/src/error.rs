//! The one error type of this crate.

/// Everything that can go wrong when sampling a trajectory, or running a controller.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ControllerError {
    /// A rigid-body algorithm of the nominal model failed (size or finiteness check).
    #[error("dynamics: {0}")]
    Dynamics(#[from] dynamics::DynamicsError),
    /// The neural-network bank failed (shape check, load, update).
    #[error("neural network: {0}")]
    Nn(#[from] nn::NnError),
    /// A joint-space argument has the wrong length, or a number is NaN or infinite.
    #[error(transparent)]
    Argument(#[from] dynamics::ArgumentError),
    /// A parameter is out of its documented range.
    #[error("{what} = {value} is out of range ({reason})")]
    InvalidParameter {
        /// The parameter.
        what: &'static str,
        /// Its value.
        value: f64,
        /// The range it must lie in.
        reason: &'static str,
    },
    /// The model is not the six-joint UR5 chain the workspace checks are written for.
    #[error("workspace checks need a 6-joint serial arm, the model has {nq} joints")]
    NotASixJointArm {
        /// The model's `nq`.
        nq: usize,
    },
    /// Rejection sampling found no trajectory that respects the margins.
    #[error("no valid trajectory after {attempts} candidates; loosen the margins or the joint box")]
    NoValidTrajectory {
        /// Candidates tried.
        attempts: usize,
    },
    /// The network bank does not match what the learned controller needs.
    #[error("network bank: {reason}")]
    BankMismatch {
        /// What does not match.
        reason: String,
    },
    /// A controller outside this crate (a user's, through the harness) failed.
    #[error("{message}")]
    External {
        /// What it reported.
        message: String,
    },
}
