//! The training dataset the paper's data collection produces and `python -m idlearn.training`
//! reads: one safetensors file with four float64 tensors `q`, `qd`, `qdd`, `tau`, each `[N, nq]`
//! (row `i` is one sample `(q, qd, qdd_a) → tau_applied`), and a string metadata map.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use safetensors::tensor::{Dtype, SafeTensors};

use crate::error::HarnessError;

/// Names of the tensors, in file order.
pub const TENSORS: [&str; 4] = ["q", "qd", "qdd", "tau"];

/// Samples of `(q, qd, qdd_a, tau_applied)`, each row-major `len × nq`.
#[derive(Debug, Clone, PartialEq)]
pub struct Dataset {
    /// Joints per sample.
    pub nq: usize,
    /// Joint positions at the start of each step (rad).
    pub q: Vec<f64>,
    /// Joint velocities at the start of each step (rad/s).
    pub qd: Vec<f64>,
    /// Acceleration measured over the step (rad/s²).
    pub qdd: Vec<f64>,
    /// Torque applied over the step (N·m).
    pub tau: Vec<f64>,
    /// How the data were made (seed, case, controller, ...), written as the file's metadata.
    pub metadata: BTreeMap<String, String>,
}

impl Dataset {
    /// An empty dataset with room for `capacity` samples.
    pub fn with_capacity(nq: usize, capacity: usize) -> Dataset {
        Dataset {
            nq,
            q: Vec::with_capacity(capacity * nq),
            qd: Vec::with_capacity(capacity * nq),
            qdd: Vec::with_capacity(capacity * nq),
            tau: Vec::with_capacity(capacity * nq),
            metadata: BTreeMap::new(),
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.q.len().checked_div(self.nq).unwrap_or(0)
    }

    /// Whether there is no sample.
    pub fn is_empty(&self) -> bool {
        self.q.is_empty()
    }

    /// Appends one sample (each slice of length `nq`; checked by the caller).
    pub fn push(&mut self, q: &[f64], qd: &[f64], qdd: &[f64], tau: &[f64]) {
        debug_assert!(
            [q.len(), qd.len(), qdd.len(), tau.len()]
                .iter()
                .all(|&n| n == self.nq)
        );
        self.q.extend_from_slice(q);
        self.qd.extend_from_slice(qd);
        self.qdd.extend_from_slice(qdd);
        self.tau.extend_from_slice(tau);
    }

    /// Appends every sample of `other` (same `nq`).
    pub fn append(&mut self, other: &Dataset) {
        debug_assert_eq!(self.nq, other.nq);
        self.q.extend_from_slice(&other.q);
        self.qd.extend_from_slice(&other.qd);
        self.qdd.extend_from_slice(&other.qdd);
        self.tau.extend_from_slice(&other.tau);
    }

    /// The file contents: little-endian float64 tensors and the metadata, the same bytes for
    /// the same data (the header's keys sorted; the `safetensors` crate's writer orders the
    /// metadata by a randomly seeded hash map).
    pub fn to_safetensors(&self) -> Result<Vec<u8>, HarnessError> {
        let shape = [self.len(), self.nq];
        let mut header = BTreeMap::new();
        header.insert("__metadata__".to_owned(), serde_json::json!(self.metadata));
        let mut offset = 0;
        for (name, values) in TENSORS
            .iter()
            .zip([&self.q, &self.qd, &self.qdd, &self.tau])
        {
            let end = offset + 8 * values.len();
            header.insert(
                (*name).to_owned(),
                serde_json::json!({"dtype": "F64", "shape": shape, "data_offsets": [offset, end]}),
            );
            offset = end;
        }
        let mut text = serde_json::to_string(&header).map_err(|e| memory_error(e.to_string()))?;
        // the data start 8-byte aligned, the header padded with spaces as the format allows
        while text.len() % 8 != 0 {
            text.push(' ');
        }
        let mut bytes = Vec::with_capacity(8 + text.len() + offset);
        bytes.extend_from_slice(&(text.len() as u64).to_le_bytes());
        bytes.extend_from_slice(text.as_bytes());
        for values in [&self.q, &self.qd, &self.qdd, &self.tau] {
            bytes.extend(values.iter().flat_map(|x| x.to_le_bytes()));
        }
        Ok(bytes)
    }

    /// Parses a file written by [`Dataset::to_safetensors`] (or any file with the same layout).
    pub fn from_safetensors(bytes: &[u8], origin: &Path) -> Result<Dataset, HarnessError> {
        let bad = |message: String| HarnessError::Dataset {
            path: origin.to_owned(),
            message,
        };
        let (_, header) = SafeTensors::read_metadata(bytes).map_err(|e| bad(e.to_string()))?;
        let tensors = SafeTensors::deserialize(bytes).map_err(|e| bad(e.to_string()))?;
        let mut columns: Vec<Vec<f64>> = Vec::with_capacity(TENSORS.len());
        let mut shape: Option<Vec<usize>> = None;
        for name in TENSORS {
            let view = tensors
                .tensor(name)
                .map_err(|e| bad(format!("tensor `{name}`: {e}")))?;
            if view.dtype() != Dtype::F64 {
                return Err(bad(format!(
                    "tensor `{name}` has dtype {:?}, expected F64",
                    view.dtype()
                )));
            }
            if view.shape().len() != 2 || shape.as_ref().is_some_and(|s| s != view.shape()) {
                return Err(bad(format!(
                    "tensor `{name}` has shape {:?}, expected [N, nq] like the others",
                    view.shape()
                )));
            }
            shape = Some(view.shape().to_vec());
            columns.push(
                view.data()
                    .chunks_exact(8)
                    .map(|c| f64::from_le_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]]))
                    .collect(),
            );
        }
        let nq = shape.map_or(0, |s| s[1]);
        let metadata = header
            .metadata()
            .clone()
            .unwrap_or_default()
            .into_iter()
            .collect();
        let mut it = columns.into_iter();
        let mut next = || it.next().unwrap_or_default();
        Ok(Dataset {
            nq,
            q: next(),
            qd: next(),
            qdd: next(),
            tau: next(),
            metadata,
        })
    }

    /// Writes the dataset to `path`.
    pub fn write(&self, path: impl AsRef<Path>) -> Result<(), HarnessError> {
        let path = path.as_ref();
        let bytes = self.to_safetensors()?;
        std::fs::write(path, bytes).map_err(|source| HarnessError::Io {
            path: path.to_owned(),
            source,
        })
    }

    /// Reads a dataset from `path`.
    pub fn read(path: impl AsRef<Path>) -> Result<Dataset, HarnessError> {
        let path = path.as_ref();
        let bytes = std::fs::read(path).map_err(|source| HarnessError::Io {
            path: path.to_owned(),
            source,
        })?;
        Dataset::from_safetensors(&bytes, path)
    }
}

fn memory_error(message: String) -> HarnessError {
    HarnessError::Dataset {
        path: PathBuf::from("<memory>"),
        message,
    }
}
