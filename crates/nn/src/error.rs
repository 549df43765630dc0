//! The one error type of this crate, and the length and finiteness checks its modules call.
//!
//! The crates above share `dynamics::ArgumentError`; this one depends on no sibling, so it keeps
//! its own [`NnError::SizeMismatch`] (same message) and [`NnError::NonFinite`] (which also
//! names the offending value).

use std::path::PathBuf;

/// Everything that can go wrong when building, loading, saving or updating a network.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum NnError {
    /// A weights file could not be read or written.
    #[error("cannot access weights file {path}: {source}")]
    Io {
        /// The file that was opened.
        path: PathBuf,
        /// The underlying I/O error.
        source: std::io::Error,
    },
    /// The file is not a readable safetensors file (bad header, bad offsets).
    #[error("corrupt safetensors data: {message}")]
    Corrupt {
        /// What the safetensors parser or our own header check found.
        message: String,
    },
    /// The file ends before the data of a tensor that its header declares.
    #[error(
        "truncated file: tensor `{tensor}` needs bytes up to {needed}, the data section has {available}"
    )]
    Truncated {
        /// The first tensor whose data lies past the end of the file.
        tensor: String,
        /// The end offset of that tensor within the data section, in bytes.
        needed: usize,
        /// The size of the data section actually present, in bytes.
        available: usize,
    },
    /// A tensor the bank needs is absent.
    #[error("missing tensor `{tensor}`")]
    MissingTensor {
        /// Its name.
        tensor: String,
    },
    /// The file holds a tensor that is not part of a bank (a naming mismatch, usually).
    #[error("unexpected tensor `{tensor}`")]
    UnexpectedTensor {
        /// Its name.
        tensor: String,
    },
    /// A tensor has another element type than the one required.
    #[error("tensor `{tensor}` has dtype {found}, expected {expected}")]
    WrongDtype {
        /// Its name.
        tensor: String,
        /// The dtype required (`"F32"`, `"F64"`).
        expected: &'static str,
        /// The dtype in the file.
        found: String,
    },
    /// A tensor has another shape than the one required.
    #[error("tensor `{tensor}` has shape {found:?}, expected {expected:?}")]
    WrongShape {
        /// Its name.
        tensor: String,
        /// The shape required.
        expected: Vec<usize>,
        /// The shape in the file.
        found: Vec<usize>,
    },
    /// A layer's input width differs from the previous layer's output width.
    #[error("tensor `{tensor}` takes {found} inputs but the previous layer has {expected} outputs")]
    InconsistentWidths {
        /// The weight tensor of the layer whose input is wrong.
        tensor: String,
        /// The previous layer's output width.
        expected: usize,
        /// This layer's input width.
        found: usize,
    },
    /// A tensor holds NaN or infinity, or a standard deviation that is not positive.
    #[error("tensor `{tensor}` holds an invalid value at index {index}: {value}")]
    InvalidValue {
        /// Its name.
        tensor: String,
        /// The flat index of the first bad element.
        index: usize,
        /// The value found there.
        value: f64,
    },
    /// Weights so large that the forward pass can overflow for standardised inputs in
    /// `[-1, 1]`: a layer's sum `Σ_j |W_ij| + |b_i|` past half f32's range, or a net's largest
    /// output times `output_std` past f64's.
    #[error(
        "tensor `{tensor}` lets the forward pass overflow: entry {index} reaches up to {bound:e}"
    )]
    Overflow {
        /// The weight tensor of the layer (or `output_std` for the torque).
        tensor: String,
        /// The row of that layer (or the net, for `output_std`).
        index: usize,
        /// The bound reached, `Σ_j |W_ij| + |b_i|` (or the torque bound).
        bound: f64,
    },
    /// The safetensors metadata map lacks a key or holds an unusable value.
    #[error("metadata `{key}`: {message}")]
    Metadata {
        /// The metadata key.
        key: String,
        /// What is wrong with it.
        message: String,
    },
    /// A configuration is unusable (no nets, a zero width, an unknown feature name).
    #[error("invalid configuration: {message}")]
    InvalidConfig {
        /// What is wrong.
        message: String,
    },
    /// A slice passed to the API has the wrong length.
    #[error("{what} has length {found}, expected {expected}")]
    SizeMismatch {
        /// Which argument.
        what: &'static str,
        /// The length required.
        expected: usize,
        /// The length given.
        found: usize,
    },
    /// An update was asked for on a window that holds no sample.
    #[error("the sample window is empty")]
    EmptyWindow,
    /// A value passed to the API is NaN or infinite; in a window sample it would poison every
    /// weight at the next step.
    #[error("{what}[{index}] is not finite: {value}")]
    NonFinite {
        /// Which argument.
        what: &'static str,
        /// Index of the first such value.
        index: usize,
        /// The value.
        value: f64,
    },
    /// A worker thread of a [`crate::ParallelBank`] could not be started or has stopped (it
    /// panicked); the bank's nets on that thread are lost.
    #[error("network worker thread {worker}: {reason}")]
    WorkerFailed {
        /// Which worker (1 is the first thread besides the caller's).
        worker: usize,
        /// What happened.
        reason: String,
    },
}

/// [`NnError::SizeMismatch`] unless `found == expected`.
pub(crate) fn check_len(what: &'static str, expected: usize, found: usize) -> Result<(), NnError> {
    if expected == found {
        Ok(())
    } else {
        Err(NnError::SizeMismatch {
            what,
            expected,
            found,
        })
    }
}

/// [`NnError::NonFinite`] for the first value of `values` that is NaN or infinite.
pub(crate) fn check_finite(what: &'static str, values: &[f64]) -> Result<(), NnError> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(NnError::NonFinite {
            what,
            index,
            value: values[index],
        }),
        None => Ok(()),
    }
}
