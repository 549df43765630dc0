//! The sliding window of online training samples (paper §III-C: a new observation enters the
//! window and the oldest one drops out).

use crate::NnError;
use crate::error::{check_finite, check_len};

/// A ring buffer of the last `capacity` samples `(x, τ)` in physical units: input features
/// (`n_inputs`) and one target torque per net (`n_outputs`). Pushing into a full window drops
/// the oldest sample. Storage is allocated once, at construction.
#[derive(Debug, Clone)]
pub struct SampleWindow {
    n_inputs: usize,
    n_outputs: usize,
    capacity: usize,
    /// Index of the oldest sample.
    start: usize,
    len: usize,
    inputs: Vec<f64>,
    targets: Vec<f64>,
}

impl SampleWindow {
    /// An empty window of `capacity` samples (at least one).
    pub fn new(n_inputs: usize, n_outputs: usize, capacity: usize) -> Self {
        let capacity = capacity.max(1);
        Self {
            n_inputs,
            n_outputs,
            capacity,
            start: 0,
            len: 0,
            inputs: vec![0.0; capacity * n_inputs],
            targets: vec![0.0; capacity * n_outputs],
        }
    }

    /// A window without storage (no allocation), a placeholder while another is borrowed.
    pub(crate) fn empty() -> Self {
        Self {
            n_inputs: 0,
            n_outputs: 0,
            capacity: 0,
            start: 0,
            len: 0,
            inputs: Vec::new(),
            targets: Vec::new(),
        }
    }

    /// Appends a sample, dropping the oldest one when the window is full.
    pub fn push(&mut self, input: &[f64], target: &[f64]) -> Result<(), NnError> {
        check_len("window input", self.n_inputs, input.len())?;
        check_len("window target", self.n_outputs, target.len())?;
        check_finite("window input", input)?;
        check_finite("window target", target)?;
        let slot = (self.start + self.len) % self.capacity;
        if self.len == self.capacity {
            self.start = (self.start + 1) % self.capacity;
        } else {
            self.len += 1;
        }
        self.inputs[slot * self.n_inputs..(slot + 1) * self.n_inputs].copy_from_slice(input);
        self.targets[slot * self.n_outputs..(slot + 1) * self.n_outputs].copy_from_slice(target);
        Ok(())
    }

    /// Removes every sample.
    pub fn clear(&mut self) {
        self.start = 0;
        self.len = 0;
    }

    /// Number of samples held.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether the window holds no sample.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The most samples the window holds.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// Features per sample.
    pub fn n_inputs(&self) -> usize {
        self.n_inputs
    }

    /// Targets per sample.
    pub fn n_outputs(&self) -> usize {
        self.n_outputs
    }

    /// The samples `(input, target)`, oldest first.
    pub fn iter(&self) -> impl Iterator<Item = (&[f64], &[f64])> + '_ {
        (0..self.len).map(move |i| {
            let slot = (self.start + i) % self.capacity;
            (
                &self.inputs[slot * self.n_inputs..(slot + 1) * self.n_inputs],
                &self.targets[slot * self.n_outputs..(slot + 1) * self.n_outputs],
            )
        })
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    #[test]
    fn a_non_finite_sample_is_refused_and_the_window_keeps_its_samples() {
        let mut w = SampleWindow::new(2, 1, 3);
        w.push(&[1.0, 2.0], &[3.0]).unwrap();
        let bad: [(&[f64], &[f64], &str); 3] = [
            (&[f64::NAN, 0.0], &[0.0], "window input[0]"),
            (&[0.0, 0.0], &[f64::INFINITY], "window target[0]"),
            (&[0.0, f64::NEG_INFINITY], &[0.0], "window input[1]"),
        ];
        for (input, target, named) in bad {
            let e = w.push(input, target).unwrap_err();
            assert!(matches!(e, NnError::NonFinite { .. }), "{e:?}");
            assert!(e.to_string().contains(named), "{e}");
        }
        let samples: Vec<(Vec<f64>, Vec<f64>)> =
            w.iter().map(|(x, t)| (x.to_vec(), t.to_vec())).collect();
        assert_eq!(samples, vec![(vec![1.0, 2.0], vec![3.0])]);
    }

    #[test]
    fn full_window_drops_the_oldest_sample() {
        let mut w = SampleWindow::new(2, 1, 3);
        for k in 0..5 {
            let k = f64::from(k);
            w.push(&[k, -k], &[10.0 * k]).unwrap();
        }
        assert_eq!(w.len(), 3);
        let targets: Vec<f64> = w.iter().map(|(_, t)| t[0]).collect();
        assert_eq!(targets, vec![20.0, 30.0, 40.0]);
        let inputs: Vec<f64> = w.iter().map(|(x, _)| x[1]).collect();
        assert_eq!(inputs, vec![-2.0, -3.0, -4.0]);
        w.clear();
        assert!(w.is_empty());
    }

    #[test]
    fn window_of_one_keeps_only_the_newest() {
        let mut w = SampleWindow::new(1, 1, 1);
        w.push(&[1.0], &[1.0]).unwrap();
        w.push(&[2.0], &[2.0]).unwrap();
        assert_eq!(w.iter().map(|(x, _)| x[0]).collect::<Vec<_>>(), vec![2.0]);
        assert!(w.push(&[1.0, 2.0], &[1.0]).is_err());
        assert!(w.push(&[1.0], &[]).is_err());
    }
}
