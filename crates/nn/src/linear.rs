//! The dense layer `y = W x + b`.

use pulp::Simd;
use rand::Rng;

use crate::NnError;
use crate::aligned::AlignedVec;
use crate::error::check_len;
use crate::kernels;

/// A dense affine layer, `y = W x + b`, in PyTorch's `nn.Linear` layout.
///
/// `weight` is row-major `[out_features, in_features]` (row `i` holds the weights of output
/// `i`), `bias` is `[out_features]`; a batch is `(batch, in_features) → (batch, out_features)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Linear {
    in_features: usize,
    out_features: usize,
    /// On a cache line, so that row accesses do not straddle lines ([`AlignedVec`]).
    weight: AlignedVec,
    bias: Vec<f32>,
}

impl Linear {
    /// Builds a layer from its weight `[out_features, in_features]` and bias `[out_features]`.
    pub fn new(
        in_features: usize,
        out_features: usize,
        weight: Vec<f32>,
        bias: Vec<f32>,
    ) -> Result<Self, NnError> {
        if in_features == 0 || out_features == 0 {
            return Err(NnError::InvalidConfig {
                message: format!(
                    "a linear layer needs nonzero widths, got {in_features} → {out_features}"
                ),
            });
        }
        check_len("weight", in_features * out_features, weight.len())?;
        check_len("bias", out_features, bias.len())?;
        Ok(Self {
            in_features,
            out_features,
            weight: AlignedVec::from_slice(&weight),
            bias,
        })
    }

    /// A layer initialised like PyTorch's `nn.Linear.reset_parameters`: weight and bias drawn
    /// from U(−1/√in, 1/√in) (Kaiming-uniform with a = √5 reduces to this bound).
    pub(crate) fn new_random(in_features: usize, out_features: usize, rng: &mut impl Rng) -> Self {
        let bound = 1.0 / (in_features as f32).sqrt();
        let mut draw = |n: usize| {
            (0..n)
                .map(|_| rng.random_range(-bound..bound))
                .collect::<Vec<f32>>()
        };
        let weight = AlignedVec::from_slice(&draw(in_features * out_features));
        let bias = draw(out_features);
        Self {
            in_features,
            out_features,
            weight,
            bias,
        }
    }

    /// Sets weight and bias to zero, so that the layer outputs zero for every input.
    pub(crate) fn zero(&mut self) {
        self.weight.fill(0.0);
        self.bias.fill(0.0);
    }

    /// Number of inputs.
    pub fn in_features(&self) -> usize {
        self.in_features
    }

    /// Number of outputs.
    pub fn out_features(&self) -> usize {
        self.out_features
    }

    /// Number of parameters (weight and bias).
    pub fn n_params(&self) -> usize {
        self.weight.len() + self.bias.len()
    }

    /// The weight, row-major `[out_features, in_features]`.
    pub fn weight(&self) -> &[f32] {
        &self.weight
    }

    /// The weight, mutable.
    pub fn weight_mut(&mut self) -> &mut [f32] {
        &mut self.weight
    }

    /// The bias `[out_features]`.
    pub fn bias(&self) -> &[f32] {
        &self.bias
    }

    /// The bias, mutable.
    pub fn bias_mut(&mut self) -> &mut [f32] {
        &mut self.bias
    }

    /// Weight and bias together, mutable (for an optimizer that updates both).
    pub(crate) fn params_mut(&mut self) -> (&mut [f32], &mut [f32]) {
        (&mut self.weight, &mut self.bias)
    }

    /// `y = W x + b` for one sample (portable scalar kernel; an [`crate::Mlp`] or
    /// [`crate::Bank`] pass runs the SIMD one).
    pub fn forward(&self, x: &[f32], y: &mut [f32]) -> Result<(), NnError> {
        check_len("layer input", self.in_features, x.len())?;
        check_len("layer output", self.out_features, y.len())?;
        kernels::affine(
            pulp::Scalar::new(),
            &self.weight,
            &self.bias,
            self.in_features,
            x,
            y,
        );
        Ok(())
    }

    /// `y_b = W x_b + b` for `batch` samples stored row after row; sizes are checked by the caller.
    #[inline(always)]
    pub(crate) fn forward_batch<S: Simd>(&self, simd: S, x: &[f32], y: &mut [f32], batch: usize) {
        let (n_in, n_out) = (self.in_features, self.out_features);
        kernels::affine(
            simd,
            &self.weight,
            &self.bias,
            n_in,
            &x[..batch * n_in],
            &mut y[..batch * n_out],
        );
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    #[test]
    fn forward_is_w_times_x_plus_b_in_row_major_out_in_layout() {
        // W = [[1, 2, 3], [4, 5, 6]], b = [0.5, -1]: y = [1 + 4 + 9 + 0.5, 4 + 10 + 18 - 1].
        let layer = Linear::new(3, 2, vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0], vec![0.5, -1.0]).unwrap();
        let mut y = [0.0; 2];
        layer.forward(&[1.0, 2.0, 3.0], &mut y).unwrap();
        assert_eq!(y, [14.5, 31.0]);
    }

    #[test]
    fn new_and_forward_reject_wrong_sizes() {
        assert!(matches!(
            Linear::new(3, 2, vec![0.0; 5], vec![0.0; 2]),
            Err(NnError::SizeMismatch {
                what: "weight",
                expected: 6,
                found: 5
            })
        ));
        assert!(matches!(
            Linear::new(3, 2, vec![0.0; 6], vec![0.0; 3]),
            Err(NnError::SizeMismatch { .. })
        ));
        let layer = Linear::new(3, 2, vec![0.0; 6], vec![0.0; 2]).unwrap();
        assert!(layer.forward(&[0.0; 2], &mut [0.0; 2]).is_err());
        assert!(layer.forward(&[0.0; 3], &mut [0.0; 3]).is_err());
    }
}
