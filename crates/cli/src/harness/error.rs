//! The one error type of the harness.

use std::path::PathBuf;

/// Everything that can go wrong when closing the loop, collecting data or loading assets.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum HarnessError {
    /// The nominal or plant model could not be built.
    #[error("dynamics: {0}")]
    Dynamics(#[from] dynamics::DynamicsError),
    /// The plant refused a command or diverged.
    #[error("plant: {0}")]
    Sim(#[from] sim::SimError),
    /// A controller, trajectory or case failed.
    #[error("controller: {0}")]
    Controller(#[from] controllers::ControllerError),
    /// The network bank could not be loaded.
    #[error("neural network: {0}")]
    Nn(#[from] nn::NnError),
    /// A file could not be read or written.
    #[error("cannot access {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying I/O error.
        source: std::io::Error,
    },
    /// A dataset file is not the safetensors layout [`crate::harness::Dataset`] writes.
    #[error("dataset {path}: {message}")]
    Dataset {
        /// The file (or `"<memory>"`).
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A learned controller was asked for, but no network bank was loaded.
    #[error("controller `{controller}` needs a network bank; load one with Harness::with_bank")]
    NoBank {
        /// The controller asked for.
        controller: &'static str,
    },
    /// An unknown controller name.
    #[error("unknown controller `{name}` (expected one of: {expected})")]
    UnknownController {
        /// The name given.
        name: String,
        /// The valid names.
        expected: String,
    },
}
