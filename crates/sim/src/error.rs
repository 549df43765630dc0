//! The one error type of this crate.

/// Everything that can go wrong when building or stepping a [`crate::Plant`].
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// A joint-space argument (`q`, `qd`, `tau`, `friction`, `damping`, `stribeck`) has the
    /// wrong length, or an input is NaN or infinite.
    #[error(transparent)]
    Argument(#[from] dynamics::ArgumentError),
    /// A configuration value is out of range (`dt`, `substeps`, `max_speed`).
    #[error("plant configuration: {what} = {value} is out of range")]
    InvalidConfig {
        /// The field.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// A per-joint parameter is out of range (negative or non-finite friction or damping, or a
    /// bad Stribeck entry).
    #[error("joint `{joint}`: {what} = {value} is out of range")]
    InvalidJointParameter {
        /// The joint.
        joint: String,
        /// `"friction"`, `"damping"`, `"stribeck static_excess"` or `"stribeck velocity"`.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// The dynamics model rejected a value (e.g. an invalid payload).
    #[error(transparent)]
    Dynamics(#[from] dynamics::DynamicsError),
    /// Rapier did not build the multibody the model describes (a joint was refused, or its
    /// degrees of freedom do not follow the model's joint order).
    #[error("cannot build the multibody at joint `{joint}`: {reason}")]
    Build {
        /// The joint being inserted or checked.
        joint: String,
        /// What went wrong.
        reason: &'static str,
    },
    /// The state became non-finite or a joint speed exceeded the configured bound on this step.
    #[error("diverged at step {step}: joint `{joint}` has {quantity} = {value}, beyond {limit}")]
    Diverged {
        /// The step index at which the state went bad.
        step: u64,
        /// The first offending joint.
        joint: String,
        /// `"q"` or `"qd"`.
        quantity: &'static str,
        /// The offending value.
        value: f64,
        /// What it exceeded: `a finite value`, or the speed guard and where it comes from.
        limit: String,
    },
    /// Another simulator's engine ([`crate::Engine`]) failed a step, refused a reset or a
    /// payload, or returned a state that is not finite: the engine's failure, not the arm's.
    #[error("engine `{engine}` failed{}: {reason}", step.map(|s| format!(" at step {s}")).unwrap_or_default())]
    EngineFailed {
        /// The engine's name.
        engine: String,
        /// The control step (0-based) it failed at; `None` for a reset or a payload.
        step: Option<u64>,
        /// What went wrong, in the engine's words.
        reason: String,
    },
    /// The plant diverged earlier; it must be [`crate::Plant::reset`] before it steps again.
    #[error("the plant diverged at step {step}; reset it before stepping")]
    ResetRequired {
        /// The step at which it diverged.
        step: u64,
    },
}
