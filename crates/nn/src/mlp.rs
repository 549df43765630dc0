//! The multilayer perceptron: a stack of [`Linear`] layers with tanh between them (the
//! last layer is linear), as in the paper's Table I, and its pre-allocated workspace.

use pulp::Simd;
use rand::Rng;

use crate::aligned::AlignedVec;
use crate::error::check_len;
use crate::kernels::{self, flush};
use crate::optim::Optimizer;
use crate::{Linear, NnError};

/// A tanh MLP `x → L_n(tanh(L_{n−1}(… tanh(L_1(x)))))`; the PyTorch twin is
/// `nn.Sequential(Linear, Tanh, …, Linear)`, whose linear layers have indices 0, 2, 4, ….
///
/// The model holds only parameters; every buffer a pass needs lives in [`MlpData`].
#[derive(Debug, Clone, PartialEq)]
pub struct Mlp {
    layers: Vec<Linear>,
}

impl Mlp {
    /// Stacks `layers`, checking that each layer takes as many inputs as the previous one gives.
    pub fn new(layers: Vec<Linear>) -> Result<Self, NnError> {
        if layers.is_empty() {
            return Err(NnError::InvalidConfig {
                message: "an MLP needs at least one layer".into(),
            });
        }
        for (l, pair) in layers.windows(2).enumerate() {
            if pair[1].in_features() != pair[0].out_features() {
                return Err(NnError::InconsistentWidths {
                    tensor: format!("layers.{}.weight", 2 * (l + 1)),
                    expected: pair[0].out_features(),
                    found: pair[1].in_features(),
                });
            }
        }
        Ok(Self { layers })
    }

    /// An MLP with widths `[in, hidden…, out]`, initialised like PyTorch's `nn.Linear`.
    pub(crate) fn new_random(widths: &[usize], rng: &mut impl Rng) -> Self {
        let layers = widths
            .windows(2)
            .map(|w| Linear::new_random(w[0], w[1], rng))
            .collect();
        Self { layers }
    }

    /// The layers, input first.
    pub fn layers(&self) -> &[Linear] {
        &self.layers
    }

    /// The layers, mutable.
    pub fn layers_mut(&mut self) -> &mut [Linear] {
        &mut self.layers
    }

    /// Number of inputs.
    pub fn n_inputs(&self) -> usize {
        self.layers.first().map_or(0, Linear::in_features)
    }

    /// Number of outputs.
    pub fn n_outputs(&self) -> usize {
        self.layers.last().map_or(0, Linear::out_features)
    }

    /// The widths `[in, hidden…, out]`.
    pub fn widths(&self) -> Vec<usize> {
        std::iter::once(self.n_inputs())
            .chain(self.layers.iter().map(Linear::out_features))
            .collect()
    }

    /// Whether the widths are `widths` (without allocating).
    fn has_widths(&self, widths: &[usize]) -> bool {
        widths.len() == self.layers.len() + 1
            && widths.first() == Some(&self.n_inputs())
            && self
                .layers
                .iter()
                .zip(&widths[1..])
                .all(|(l, &w)| l.out_features() == w)
    }

    /// Number of parameters of all layers.
    pub fn n_params(&self) -> usize {
        self.layers.iter().map(Linear::n_params).sum()
    }

    /// Sets the last layer to zero, so that the MLP outputs zero everywhere while the
    /// gradient still reaches the last layer (the paper's f⁰ = 0, §III).
    pub(crate) fn zero_output_layer(&mut self) {
        if let Some(last) = self.layers.last_mut() {
            last.zero();
        }
    }

    /// Forward pass of one sample: `input` (`n_inputs`) to the returned output (`n_outputs`).
    pub fn forward<'d>(&self, data: &'d mut MlpData, input: &[f32]) -> Result<&'d [f32], NnError> {
        data.check(self, input, 1)?;
        pulp::Arch::new().dispatch(ForwardPass {
            mlp: self,
            data: &mut *data,
            input,
        });
        Ok(self.output(data, 1))
    }

    /// Forward pass of `batch` samples stored row after row in `input`; the output of
    /// layer `l` goes to `data.activations[l]`, tanh applied except after the last layer.
    #[inline(always)]
    pub(crate) fn forward_batch<S: Simd>(
        &self,
        simd: S,
        data: &mut MlpData,
        input: &[f32],
        batch: usize,
    ) {
        let mut x = input;
        for (l, (layer, act)) in self
            .layers
            .iter()
            .zip(data.activations.iter_mut())
            .enumerate()
        {
            let y = &mut act[..batch * layer.out_features()];
            layer.forward_batch(simd, x, y, batch);
            if l + 1 < self.layers.len() {
                kernels::tanh_in_place(y);
            }
            x = y;
        }
    }

    /// The outputs of the last forward pass, `[batch, n_outputs]`.
    pub(crate) fn output<'d>(&self, data: &'d MlpData, batch: usize) -> &'d [f32] {
        data.activations
            .last()
            .map_or(&[], |a| &a[..batch * self.n_outputs()])
    }

    /// The prediction of the last [`Mlp::step`] given an input to predict at, `[n_outputs]`.
    pub(crate) fn prediction<'d>(&self, data: &'d MlpData) -> &'d [f32] {
        data.prediction
            .last()
            .map_or(&[], |p| &p[..self.n_outputs()])
    }

    /// Back-propagation after [`Mlp::forward_batch`] of `batch` samples: the last layer's
    /// `data.deltas` holds ∂L/∂y of the output, `[batch, n_outputs]`; every layer's ∂L/∂z is
    /// left in its own `data.deltas` buffer, for the gradient's norm and [`Mlp::step`]. The
    /// weights are not changed.
    ///
    /// Layer by layer from the output (chain rule, `z = W x + b`, `x_next = tanh(z)`):
    /// `∂L/∂x_b = Wᵀ δ_b`, then `δ_prev = ∂L/∂x ⊙ (1 − x²)` (tanh′ = 1 − tanh²); the first
    /// layer's input needs no gradient.
    #[inline(always)]
    pub(crate) fn backward<S: Simd>(&self, simd: S, data: &mut MlpData, batch: usize) {
        let MlpData {
            activations,
            deltas,
            grad_input,
            ..
        } = data;
        for l in (1..self.layers.len()).rev() {
            let layer = &self.layers[l];
            let (n_in, n_out) = (layer.in_features(), layer.out_features());
            let (lower_deltas, upper_deltas) = deltas.split_at_mut(l);
            let grad_input = &mut grad_input[..batch * n_in];
            grad_input.fill(0.0);
            let delta = &upper_deltas[0][..batch * n_out];
            // rows in blocks of eight, then one of four, then one at a time, each block one
            // pass over every sample's ∂L/∂x: the block is read from memory once for the
            // batch, and each sample's sums are the ones it would get alone
            let w = layer.weight();
            let (eights, fours) = (n_out / 8 * 8, n_out / 4 * 4);
            let blocks = w[..eights * n_in].chunks_exact(8 * n_in);
            for (i, wb) in (0..).step_by(8).zip(blocks) {
                let rows = kernels::block_rows::<8>(wb, n_in);
                kernels::add_scaled_rows_batch(simd, &delta[i..], n_out, rows, grad_input);
            }
            if fours > eights {
                let rows = kernels::block_rows::<4>(&w[eights * n_in..fours * n_in], n_in);
                kernels::add_scaled_rows_batch(simd, &delta[eights..], n_out, rows, grad_input);
            }
            for (r, row) in (fours..).zip(w[fours * n_in..].chunks_exact(n_in)) {
                for (gx, d) in grad_input
                    .chunks_exact_mut(n_in)
                    .zip(delta.chunks_exact(n_out))
                {
                    kernels::axpy(d[r], row, gx);
                }
            }
            let x = &activations[l - 1][..batch * n_in];
            for (d, (gx, xv)) in lower_deltas[l - 1].iter_mut().zip(grad_input.iter().zip(x)) {
                *d = flush(gx * (1.0 - xv * xv));
            }
        }
    }

    /// The optimizer step from the gradient of the last [`Mlp::backward`] on `input`
    /// (`batch` samples): layer `l`'s `∂L/∂W = Σ_b δ_b x_bᵀ` and `∂L/∂b = Σ_b δ_b`, each weight
    /// row handed to `opt`. Plain SGD fuses the update into the gradient's loop, four rows at a
    /// time, each weight read and written once for a minibatch of up to four samples: one
    /// sample's rank-one step `w += (−lr δ) x` by fused multiply-adds (`kernels::axpy4_rows`),
    /// two to four samples' `w += −lr Σ_b δ_b x_b` in the order of operations of the row's
    /// gradient handed to [`crate::Sgd`] (`kernels::sgd4_rows`, so bitwise the unfused update).
    /// `offset` is the flat index of this MLP's first parameter.
    ///
    /// Online, this is paper eq. 8's step: `L` is the indirect loss
    /// `Σ‖τ_total − f(q, qd, qdd_a; w)‖²` over the sliding window's minibatch (standardised,
    /// averaged, set up by the bank's step pass) and `opt` plain SGD, `w ← w − lr·∂L/∂w`.
    ///
    /// With `predict` (one input), the forward pass of it through the updated MLP, each layer
    /// right after its own step, while its weights are still in cache; [`Mlp::prediction`]
    /// reads the output. The rows' dot products are [`Mlp::forward`]'s, bitwise.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(crate) fn step<S: Simd>(
        &mut self,
        simd: S,
        data: &mut MlpData,
        input: &[f32],
        batch: usize,
        opt: &mut impl Optimizer,
        offset: usize,
        predict: Option<&[f32]>,
    ) {
        let MlpData {
            activations,
            deltas,
            prediction,
            row_grad,
            bias_grad,
            ..
        } = data;
        let n_layers = self.layers.len();
        let plain_rate = opt.plain_rate();
        let mut layer_offset = offset;
        for (l, layer) in self.layers.iter_mut().enumerate() {
            let (n_in, n_out, n_params) =
                (layer.in_features(), layer.out_features(), layer.n_params());
            let x = if l == 0 {
                input
            } else {
                &activations[l - 1][..batch * n_in]
            };
            let delta_l = &deltas[l][..batch * n_out];
            let (lower_prediction, upper_prediction) = prediction.split_at_mut(l);
            let mut predict = predict.map(|p| {
                let layer_input = lower_prediction.last().map_or(p, |x| &x[..n_in]);
                (layer_input, &mut upper_prediction[0][..n_out])
            });
            let (weight, bias) = layer.params_mut();
            // the bias first, so that the prediction's rows below add the stepped bias
            let bias_grad = &mut bias_grad[..n_out];
            bias_grad.fill(0.0);
            for db in delta_l.chunks_exact(n_out) {
                for (g, d) in bias_grad.iter_mut().zip(db) {
                    *g += d;
                }
            }
            opt.update(layer_offset + n_in * n_out, bias, bias_grad);
            let row_grad = &mut row_grad[..n_in];
            for (i, rows) in (0..n_out).step_by(4).zip(weight.chunks_mut(4 * n_in)) {
                let n_rows = rows.len() / n_in;
                match plain_rate.filter(|_| n_rows == 4 && batch <= FUSED_BATCH) {
                    Some(rate) => {
                        let (r0, rest) = rows.split_at_mut(n_in);
                        let (r1, rest) = rest.split_at_mut(n_in);
                        let (r2, r3) = rest.split_at_mut(n_in);
                        let rows = [r0, r1, r2, r3];
                        let x_next = predict.as_ref().map_or(&[][..], |(x_next, _)| x_next);
                        let samples = Samples {
                            delta: &delta_l[i..],
                            n_out,
                            x,
                            n_in,
                        };
                        // the batch's size as a constant, so that its coefficients stay in
                        // registers
                        let d = match (batch, predict.is_some()) {
                            (1, dot) => {
                                let c = [0, 1, 2, 3].map(|r| rate * delta_l[i + r]);
                                if dot {
                                    kernels::axpy4_rows::<S, true>(simd, c, x, x_next, rows)
                                } else {
                                    kernels::axpy4_rows::<S, false>(simd, c, x, x_next, rows)
                                }
                            }
                            (2, false) => samples.sgd4::<S, 2, false>(simd, rate, x_next, rows),
                            (2, true) => samples.sgd4::<S, 2, true>(simd, rate, x_next, rows),
                            (3, false) => samples.sgd4::<S, 3, false>(simd, rate, x_next, rows),
                            (3, true) => samples.sgd4::<S, 3, true>(simd, rate, x_next, rows),
                            (_, false) => samples.sgd4::<S, 4, false>(simd, rate, x_next, rows),
                            (_, true) => samples.sgd4::<S, 4, true>(simd, rate, x_next, rows),
                        };
                        if let Some((_, y)) = &mut predict {
                            for r in 0..4 {
                                y[i + r] = bias[i + r] + d[r];
                            }
                        }
                    }
                    None => {
                        for (r, w_row) in (i..).zip(rows.chunks_exact_mut(n_in)) {
                            let row_offset = layer_offset + r * n_in;
                            if batch == 1 {
                                opt.update_outer(row_offset, w_row, delta_l[r], x, row_grad);
                            } else {
                                row_grad.fill(0.0);
                                let samples = x.chunks_exact(n_in).zip(delta_l.chunks_exact(n_out));
                                for (xb, db) in samples {
                                    kernels::axpy(db[r], xb, row_grad);
                                }
                                opt.update(row_offset, w_row, row_grad);
                            }
                        }
                        if let Some((x_next, y)) = &mut predict {
                            let (b, y) = (&bias[i..i + n_rows], &mut y[i..i + n_rows]);
                            kernels::affine(simd, rows, b, n_in, x_next, y);
                        }
                    }
                }
            }
            if let Some((_, yp)) = predict
                && l + 1 < n_layers
            {
                kernels::tanh_in_place(yp);
            }
            layer_offset += n_params;
        }
    }

    /// `‖∂L/∂θ‖²` over every weight and bias, from the `∂L/∂z` that [`Mlp::backward`] left
    /// in `data` and the layer inputs of the forward pass on `input` (`batch` samples): layer
    /// `l`'s weight gradient is `Σ_b δ_b x_bᵀ`, so `‖·‖²_F = Σ_{b,b′} (δ_b·δ_b′)(x_b·x_b′)`, and
    /// its bias gradient is `Σ_b δ_b`. The dot products in f32 (a step size needs no more),
    /// their sum in f64.
    #[inline(always)]
    pub(crate) fn gradient_norm_sq<S: Simd>(
        &self,
        simd: S,
        data: &MlpData,
        input: &[f32],
        batch: usize,
    ) -> f64 {
        let dot = |a: &[f32], b: &[f32]| f64::from(kernels::dot(simd, a, b));
        let mut norm_sq = 0.0;
        for (l, layer) in self.layers.iter().enumerate() {
            let rows = data.layer_rows(l, layer, input, batch);
            for (xb, db) in rows.clone() {
                for (xc, dc) in rows.clone() {
                    // weight: (δ_b·δ_c)(x_b·x_c); bias: δ_b·δ_c
                    norm_sq += dot(db, dc) * (dot(xb, xc) + 1.0);
                }
            }
        }
        norm_sq
    }
}

/// The largest minibatch whose plain SGD step goes through the fused kernels
/// (`kernels::axpy4_rows`, `kernels::sgd4_rows`); a larger one forms each weight row's gradient
/// in a buffer and hands it to the optimizer, with the same result.
const FUSED_BATCH: usize = 4;

/// The samples of a minibatch for four rows of a layer's step: their `δ` of the four rows
/// (sample `b`'s at `delta[b · n_out..]`) and their inputs (`x`, `[batch, n_in]`).
struct Samples<'a> {
    delta: &'a [f32],
    n_out: usize,
    x: &'a [f32],
    n_in: usize,
}

impl Samples<'_> {
    /// `kernels::sgd4_rows` on the first `B` samples.
    #[inline(always)]
    fn sgd4<S: Simd, const B: usize, const DOT: bool>(
        &self,
        simd: S,
        rate: f32,
        x_next: &[f32],
        rows: [&mut [f32]; 4],
    ) -> [f32; 4] {
        let mut delta = [[0.0; 4]; B];
        let mut x: [&[f32]; B] = [&[]; B];
        for b in 0..B {
            delta[b].copy_from_slice(&self.delta[b * self.n_out..b * self.n_out + 4]);
            x[b] = &self.x[b * self.n_in..(b + 1) * self.n_in];
        }
        kernels::sgd4_rows::<S, B, DOT>(simd, rate, delta, x, x_next, rows)
    }
}

/// One-sample [`Mlp::forward`], compiled for the SIMD level `pulp` dispatches to.
struct ForwardPass<'a> {
    mlp: &'a Mlp,
    data: &'a mut MlpData,
    input: &'a [f32],
}

impl pulp::WithSimd for ForwardPass<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) {
        self.mlp.forward_batch(simd, self.data, self.input, 1);
    }
}

/// The pre-allocated buffers of the passes of one [`Mlp`] for batches of up to `max_batch`.
#[derive(Debug, Clone)]
pub struct MlpData {
    max_batch: usize,
    /// `[in, hidden…, out]` of the MLP these buffers were made for.
    widths: Vec<usize>,
    /// Output of each layer, `[max_batch, width_l]` (after tanh for hidden layers); like the
    /// two buffers below on a cache line, as the weights are.
    activations: Vec<AlignedVec>,
    /// ∂L/∂z of each layer, `[max_batch, width_l]`, from the backward pass to the step.
    deltas: Vec<AlignedVec>,
    /// Output of each layer for the input a step predicts at, `[width_l]`: the step's layer
    /// inputs are still needed while the prediction passes through the layers.
    prediction: Vec<AlignedVec>,
    /// ∂L/∂x of that layer's input, `[max_batch, max width]`.
    grad_input: AlignedVec,
    /// Gradient of one weight row, `[max width]`.
    row_grad: Vec<f32>,
    /// Gradient of one bias, `[max width]`.
    bias_grad: Vec<f32>,
}

impl MlpData {
    /// Buffers for `mlp` and batches of up to `max_batch` samples (at least one).
    pub fn new(mlp: &Mlp, max_batch: usize) -> Self {
        let max_batch = max_batch.max(1);
        let widths = mlp.widths();
        let max_width = widths.iter().copied().max().unwrap_or(0);
        Self {
            max_batch,
            widths,
            activations: mlp
                .layers
                .iter()
                .map(|l| AlignedVec::zeros(max_batch * l.out_features()))
                .collect(),
            deltas: mlp
                .layers
                .iter()
                .map(|l| AlignedVec::zeros(max_batch * l.out_features()))
                .collect(),
            prediction: mlp
                .layers
                .iter()
                .map(|l| AlignedVec::zeros(l.out_features()))
                .collect(),
            grad_input: AlignedVec::zeros(max_batch * max_width),
            row_grad: vec![0.0; max_width],
            bias_grad: vec![0.0; max_width],
        }
    }

    /// The output of the last forward pass and the buffer for ∂L/∂output, both `[len]`.
    pub(crate) fn output_and_delta(&mut self, len: usize) -> (&[f32], &mut [f32]) {
        let output = self.activations.last().map_or(&[][..], |a| &a[..len]);
        let delta = self
            .deltas
            .last_mut()
            .map_or(&mut [][..], |d| &mut d[..len]);
        (output, delta)
    }

    /// Layer `l`'s input and `∂L/∂z`, one pair of rows per sample of the last passes on
    /// `input` (`batch` samples).
    fn layer_rows<'a>(
        &'a self,
        l: usize,
        layer: &Linear,
        input: &'a [f32],
        batch: usize,
    ) -> impl Iterator<Item = (&'a [f32], &'a [f32])> + Clone + 'a {
        let x = if l == 0 {
            input
        } else {
            &self.activations[l - 1][..]
        };
        x.chunks_exact(layer.in_features())
            .zip(self.deltas[l].chunks_exact(layer.out_features()))
            .take(batch)
    }

    /// The largest batch these buffers hold.
    pub fn max_batch(&self) -> usize {
        self.max_batch
    }

    /// Checks that these buffers fit `mlp` and a batch of `batch` samples in `input`.
    pub(crate) fn check(&self, mlp: &Mlp, input: &[f32], batch: usize) -> Result<(), NnError> {
        if !mlp.has_widths(&self.widths) {
            return Err(NnError::InvalidConfig {
                message: format!(
                    "workspace made for widths {:?}, MLP has {:?}",
                    self.widths,
                    mlp.widths()
                ),
            });
        }
        if batch > self.max_batch {
            return Err(NnError::SizeMismatch {
                what: "batch",
                expected: self.max_batch,
                found: batch,
            });
        }
        check_len("MLP input", batch * mlp.n_inputs(), input.len())?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    /// Forward and backward passes of `batch` samples at one SIMD level: every layer's ∂L/∂z.
    struct ForwardBackward<'a> {
        mlp: &'a Mlp,
        input: &'a [f32],
        batch: usize,
        /// ∂L/∂y of the output, `[batch, n_outputs]`.
        output_grad: &'a [f32],
    }

    impl pulp::WithSimd for ForwardBackward<'_> {
        type Output = Vec<Vec<f32>>;

        #[inline(always)]
        fn with_simd<S: Simd>(self, simd: S) -> Vec<Vec<f32>> {
            let Self {
                mlp,
                input,
                batch,
                output_grad,
            } = self;
            let mut data = MlpData::new(mlp, batch);
            mlp.forward_batch(simd, &mut data, input, batch);
            let n = batch * mlp.n_outputs();
            data.output_and_delta(n).1.copy_from_slice(output_grad);
            mlp.backward(simd, &mut data, batch);
            data.deltas
                .iter()
                .zip(mlp.layers())
                .map(|(d, layer)| d[..batch * layer.out_features()].to_vec())
                .collect()
        }
    }

    /// The backward pass in f64 by the chain rule: each layer's ∂L/∂z, sample-major.
    fn chain_rule(mlp: &Mlp, input: &[f32], batch: usize, output_grad: &[f32]) -> Vec<Vec<f64>> {
        let layers = mlp.layers();
        let mut deltas: Vec<Vec<f64>> = layers.iter().map(|_| Vec::new()).collect();
        for b in 0..batch {
            // forward: each layer's input, tanh after all but the last
            let n0 = mlp.n_inputs();
            let mut xs = vec![
                input[b * n0..(b + 1) * n0]
                    .iter()
                    .map(|&v| f64::from(v))
                    .collect::<Vec<_>>(),
            ];
            for (l, layer) in layers.iter().enumerate() {
                let (w, bias, n_in) = (layer.weight(), layer.bias(), layer.in_features());
                let x = &xs[l];
                let z: Vec<f64> = (0..layer.out_features())
                    .map(|i| {
                        let row = &w[i * n_in..(i + 1) * n_in];
                        f64::from(bias[i])
                            + row
                                .iter()
                                .zip(x)
                                .map(|(&wi, xi)| f64::from(wi) * xi)
                                .sum::<f64>()
                    })
                    .collect();
                xs.push(if l + 1 < layers.len() {
                    z.iter().map(|v| v.tanh()).collect()
                } else {
                    z
                });
            }
            // backward: ∂L/∂x = Wᵀ δ, then δ_prev = ∂L/∂x ⊙ (1 − x²)
            let n_out = mlp.n_outputs();
            let mut delta: Vec<f64> = output_grad[b * n_out..(b + 1) * n_out]
                .iter()
                .map(|&v| f64::from(v))
                .collect();
            for l in (0..layers.len()).rev() {
                deltas[l].extend_from_slice(&delta);
                if l == 0 {
                    break;
                }
                let (w, n_in) = (layers[l].weight(), layers[l].in_features());
                delta = (0..n_in)
                    .map(|j| {
                        let gx: f64 = delta
                            .iter()
                            .enumerate()
                            .map(|(i, d)| d * f64::from(w[i * n_in + j]))
                            .sum();
                        gx * (1.0 - xs[l][j] * xs[l][j])
                    })
                    .collect();
            }
        }
        deltas
    }

    #[test]
    fn the_scalar_backward_pass_is_the_simd_one_and_the_chain_rule() {
        // widths 19 and 13: blocks of eight rows, one of four and leftover rows; rows of a
        // whole SIMD chunk and a tail at every level
        let mlp = Mlp::new_random(
            &[7, 19, 13, 2],
            &mut rand_chacha::ChaCha8Rng::seed_from_u64(9),
        );
        let batch = 3;
        let input: Vec<f32> = (0..batch * 7)
            .map(|k| ((k * 13 % 7) as f32 - 3.0) * 0.3)
            .collect();
        let output_grad: Vec<f32> = (0..batch * 2).map(|k| k as f32 * 0.4 - 1.0).collect();
        let pass = || ForwardBackward {
            mlp: &mlp,
            input: &input,
            batch,
            output_grad: &output_grad,
        };
        let scalar = pulp::WithSimd::with_simd(pass(), pulp::Scalar::new());
        let simd = pulp::Arch::new().dispatch(pass());
        let reference = chain_rule(&mlp, &input, batch, &output_grad);
        for (l, ((s, v), r)) in scalar.iter().zip(&simd).zip(&reference).enumerate() {
            assert_eq!(s.len(), r.len(), "layer {l}");
            for (i, ((&s, &v), &r)) in s.iter().zip(v).zip(r).enumerate() {
                assert!(
                    (s - v).abs() < 1e-5,
                    "layer {l}, entry {i}: scalar {s} vs SIMD {v}"
                );
                assert!(
                    (f64::from(s) - r).abs() < 1e-5,
                    "layer {l}, entry {i}: {s} vs {r}"
                );
            }
        }
    }
}
