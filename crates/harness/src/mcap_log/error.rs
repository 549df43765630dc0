//! Errors of the MCAP logger.

use std::path::PathBuf;

/// What can go wrong while writing a run's MCAP log.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LogError {
    /// The file could not be created, written, flushed or renamed.
    #[error("{action} {path}: {source}")]
    Io {
        /// What was being done (`"create"`, `"rename to final name"`, ...).
        action: &'static str,
        /// The file concerned.
        path: PathBuf,
        /// The operating-system error.
        source: std::io::Error,
    },
    /// The `mcap` writer refused a record.
    #[error("writing MCAP {path}: {source}")]
    Mcap {
        /// The log being written.
        path: PathBuf,
        /// The writer's error.
        source: mcap::McapError,
    },
    /// The URDF text could not be parsed or its kinematic tree is unusable for frame transforms.
    #[error("robot description: {0}")]
    Urdf(String),
    /// A per-step vector does not have one entry per joint.
    #[error("{what} has {got} entries, expected {expected} (one per joint)")]
    SizeMismatch {
        /// Which field of the step.
        what: &'static str,
        /// Number of joints.
        expected: usize,
        /// Length received.
        got: usize,
    },
    /// Steps must arrive in strictly increasing simulated time (the log time is derived from it).
    #[error("step time {time} s does not follow the previous step at {previous} s")]
    NonMonotonicTime {
        /// Time of the rejected step (s).
        time: f64,
        /// Time of the last logged step (s).
        previous: f64,
    },
    /// A value could not be serialised to JSON (non-finite numbers serialise as `null`, so this
    /// signals a bug rather than bad data).
    #[error("serialising {topic}: {source}")]
    Json {
        /// Topic of the message.
        topic: &'static str,
        /// The serialiser's error.
        source: serde_json::Error,
    },
    /// A run record without per-step signals (run it with logging on).
    #[error("the run record has no per-step signals (run it with `log = true`)")]
    NoSignals,
}
