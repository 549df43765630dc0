//! Input and output normalisation stored with the weights: the nets see standardised
//! inputs and learn standardised torques.

use crate::NnError;
use crate::error::check_len;
use crate::kernels::flush;

/// Per-feature standardisation `x̃ = (x − mean) / std` of the inputs and its inverse
/// `τ = τ̃ · std + mean` for the outputs, computed in f64 and rounded to f32 once (the trainer
/// standardises its float64 dataset the same way before casting to float32).
#[derive(Debug, Clone, PartialEq)]
pub struct Normalizer {
    input_mean: Vec<f64>,
    input_std: Vec<f64>,
    output_mean: Vec<f64>,
    output_std: Vec<f64>,
}

impl Normalizer {
    /// A normaliser from means and standard deviations (all finite, every std > 0).
    pub fn new(
        input_mean: Vec<f64>,
        input_std: Vec<f64>,
        output_mean: Vec<f64>,
        output_std: Vec<f64>,
    ) -> Result<Self, NnError> {
        check_len("input_std", input_mean.len(), input_std.len())?;
        check_len("output_std", output_mean.len(), output_std.len())?;
        check_values("input_mean", &input_mean, false)?;
        check_values("input_std", &input_std, true)?;
        check_values("output_mean", &output_mean, false)?;
        check_values("output_std", &output_std, true)?;
        Ok(Self {
            input_mean,
            input_std,
            output_mean,
            output_std,
        })
    }

    /// The identity map (mean 0, std 1) for `n_inputs` inputs and `n_outputs` outputs.
    pub fn identity(n_inputs: usize, n_outputs: usize) -> Self {
        Self {
            input_mean: vec![0.0; n_inputs],
            input_std: vec![1.0; n_inputs],
            output_mean: vec![0.0; n_outputs],
            output_std: vec![1.0; n_outputs],
        }
    }

    /// Number of inputs.
    pub fn n_inputs(&self) -> usize {
        self.input_mean.len()
    }

    /// Number of outputs.
    pub fn n_outputs(&self) -> usize {
        self.output_mean.len()
    }

    /// Input means (physical units).
    pub fn input_mean(&self) -> &[f64] {
        &self.input_mean
    }

    /// Input standard deviations (physical units).
    pub fn input_std(&self) -> &[f64] {
        &self.input_std
    }

    /// Output means (physical units).
    pub fn output_mean(&self) -> &[f64] {
        &self.output_mean
    }

    /// Output standard deviations (physical units).
    pub fn output_std(&self) -> &[f64] {
        &self.output_std
    }

    /// The same input standardisation with only the outputs `range` (a bank's subset of nets).
    pub(crate) fn select_outputs(&self, range: std::ops::Range<usize>) -> Normalizer {
        Normalizer {
            input_mean: self.input_mean.clone(),
            input_std: self.input_std.clone(),
            output_mean: self.output_mean[range.clone()].to_vec(),
            output_std: self.output_std[range].to_vec(),
        }
    }

    /// `x̃_i = (x_i − mean_i) / std_i` rounded to f32; sizes are checked by the caller.
    #[inline]
    pub(crate) fn normalize_input(&self, x: &[f64], out: &mut [f32]) {
        for ((o, &xi), (m, s)) in out
            .iter_mut()
            .zip(x)
            .zip(self.input_mean.iter().zip(&self.input_std))
        {
            *o = flush(((xi - m) / s) as f32);
        }
    }

    /// `τ̃ = (τ − mean_k) / std_k` of output `k`, rounded to f32.
    #[inline]
    pub(crate) fn normalize_output(&self, k: usize, tau: f64) -> f32 {
        ((tau - self.output_mean[k]) / self.output_std[k]) as f32
    }

    /// `τ = τ̃ · std_k + mean_k` of output `k`.
    #[inline]
    pub(crate) fn denormalize_output(&self, k: usize, y: f32) -> f64 {
        f64::from(y) * self.output_std[k] + self.output_mean[k]
    }
}

/// Checks that `values` are finite and, for standard deviations, positive.
pub(crate) fn check_values(tensor: &str, values: &[f64], positive: bool) -> Result<(), NnError> {
    match values
        .iter()
        .position(|v| !v.is_finite() || (positive && *v <= 0.0))
    {
        Some(index) => Err(NnError::InvalidValue {
            tensor: tensor.to_string(),
            index,
            value: values[index],
        }),
        None => Ok(()),
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    #[test]
    fn output_denormalisation_inverts_normalisation() {
        let n = Normalizer::new(vec![1.0], vec![2.0], vec![10.0, -3.0], vec![4.0, 0.5]).unwrap();
        let mut x = [0.0f32];
        n.normalize_input(&[5.0], &mut x);
        assert_eq!(x[0], 2.0);
        for (k, tau) in [(0, 13.0), (1, -2.25)] {
            assert!((n.denormalize_output(k, n.normalize_output(k, tau)) - tau).abs() < 1e-5);
        }
        assert_eq!(n.normalize_output(0, 14.0), 1.0);
    }

    #[test]
    fn rejects_zero_std_and_nan() {
        let err =
            Normalizer::new(vec![0.0, 0.0], vec![1.0, 0.0], vec![0.0], vec![1.0]).unwrap_err();
        assert!(
            matches!(err, NnError::InvalidValue { ref tensor, index: 1, .. } if tensor == "input_std")
        );
        assert!(Normalizer::new(vec![f64::NAN], vec![1.0], vec![0.0], vec![1.0]).is_err());
        assert!(Normalizer::new(vec![0.0], vec![1.0, 1.0], vec![0.0], vec![1.0]).is_err());
    }
}
