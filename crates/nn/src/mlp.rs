//! The multilayer perceptron: a stack of [`Linear`] layers with tanh between them (the
//! last layer is linear), as in the paper's Table I, and its pre-allocated workspace.

use pulp::Simd;
use rand::Rng;

use crate::aligned::AlignedVec;
use crate::kernels::{self, flush};
use crate::optim::Optimizer;
use crate::{Linear, NnError, StepSize};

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

    /// Backward pass after [`Mlp::forward_batch`] with the same `input`, fused with an
    /// optimizer step: the last layer's `data.deltas` holds ∂L/∂y of the output,
    /// `[batch, n_outputs]`; every layer's ∂L/∂z is left in its own `data.deltas` buffer.
    ///
    /// Layer by layer from the output (chain rule, `z = W x + b`, `x_next = tanh(z)`):
    /// `∂L/∂W = Σ_b δ_b x_bᵀ`, `∂L/∂b = Σ_b δ_b`, `∂L/∂x_b = Wᵀ δ_b` with the weights before
    /// this step, then `δ_prev = ∂L/∂x ⊙ (1 − x²)` (tanh′ = 1 − tanh²). Each weight row is
    /// handed to `opt` as soon as its gradient is complete. `offset` is the flat index of this
    /// MLP's first parameter.
    #[inline(always)]
    pub(crate) fn backward_step<S: Simd>(
        &mut self,
        simd: S,
        data: &mut MlpData,
        input: &[f32],
        batch: usize,
        opt: &mut impl Optimizer,
        offset: usize,
    ) {
        let MlpData {
            activations,
            deltas,
            grad_input,
            row_grad,
            bias_grad,
            ..
        } = data;
        let n_layers = self.layers.len();
        let mut layer_offset = offset + self.n_params();
        for l in (0..n_layers).rev() {
            let layer = &mut self.layers[l];
            let (n_in, n_out) = (layer.in_features(), layer.out_features());
            layer_offset -= layer.n_params();
            let x = if l == 0 {
                input
            } else {
                &activations[l - 1][..batch * n_in]
            };
            let propagate = l > 0;
            if propagate {
                grad_input[..batch * n_in].fill(0.0);
            }
            let (lower_deltas, upper_deltas) = deltas.split_at_mut(l);
            let delta_l = &upper_deltas[0][..batch * n_out];
            let (weight, bias) = layer.params_mut();
            let row_grad = &mut row_grad[..n_in];
            // weight rows in blocks of four: ∂L/∂x from the old rows, then the rows' step
            let fused_rate = opt.plain_rate().filter(|_| batch == 1);
            let mut i = 0;
            while i < n_out {
                let rows = (n_out - i).min(4);
                if let (Some(rate), 4) = (fused_rate, rows) {
                    // one sample, plain SGD: propagation (past the first layer) and step in one
                    // pass over the rows
                    let w = &mut weight[i * n_in..(i + 4) * n_in];
                    let (r0, rest) = w.split_at_mut(n_in);
                    let (r1, rest) = rest.split_at_mut(n_in);
                    let (r2, r3) = rest.split_at_mut(n_in);
                    let d = [delta_l[i], delta_l[i + 1], delta_l[i + 2], delta_l[i + 3]];
                    let rows = [r0, r1, r2, r3];
                    if propagate {
                        let gx = &mut grad_input[..n_in];
                        kernels::axpy4_sgd::<S, true>(simd, d, rows, gx, x, rate);
                    } else {
                        kernels::axpy4_sgd::<S, false>(simd, d, rows, &mut [], x, rate);
                    }
                    i += 4;
                    continue;
                }
                if propagate {
                    for (b, gx) in grad_input.chunks_exact_mut(n_in).take(batch).enumerate() {
                        let d = &delta_l[b * n_out + i..b * n_out + i + rows];
                        let w = &weight[i * n_in..(i + rows) * n_in];
                        if rows == 4 {
                            let (r0, rest) = w.split_at(n_in);
                            let (r1, rest) = rest.split_at(n_in);
                            let (r2, r3) = rest.split_at(n_in);
                            kernels::axpy4([d[0], d[1], d[2], d[3]], [r0, r1, r2, r3], gx);
                        } else {
                            for (dr, wr) in d.iter().zip(w.chunks_exact(n_in)) {
                                kernels::axpy(*dr, wr, gx);
                            }
                        }
                    }
                }
                for r in i..i + rows {
                    let w_row = &mut weight[r * n_in..(r + 1) * n_in];
                    let row_offset = layer_offset + r * n_in;
                    if batch == 1 {
                        // one sample: the row's gradient is δ_r x, fused into the update
                        opt.update_outer(row_offset, w_row, delta_l[r], x, row_grad);
                    } else {
                        row_grad.fill(0.0);
                        for (b, xb) in x.chunks_exact(n_in).take(batch).enumerate() {
                            kernels::axpy(delta_l[b * n_out + r], xb, row_grad);
                        }
                        opt.update(row_offset, w_row, row_grad);
                    }
                }
                i += rows;
            }
            // bias: ∂L/∂b = Σ_b δ_b
            let bias_grad = &mut bias_grad[..n_out];
            bias_grad.fill(0.0);
            for db in delta_l.chunks_exact(n_out).take(batch) {
                for (g, d) in bias_grad.iter_mut().zip(db) {
                    *g += d;
                }
            }
            opt.update(layer_offset + n_in * n_out, bias, bias_grad);
            // δ of the previous layer through tanh′ = 1 − x²
            if let Some(delta_prev) = lower_deltas.last_mut() {
                for (d, (gx, xv)) in delta_prev
                    .iter_mut()
                    .zip(grad_input.iter().zip(x))
                    .take(batch * n_in)
                {
                    *d = flush(gx * (1.0 - xv * xv));
                }
            }
        }
    }

    /// Turns the plain-SGD step at `step.lr` that [`Mlp::backward_step`] just took on `input`
    /// (`batch` samples, minibatch loss `loss` before it) into one at `step`'s capped rate
    /// ([`StepSize::rate`]), by adding `(lr − r) · ∂L/∂θ` back; nothing changes (bitwise) when
    /// the cap is above `lr`. The step at `lr` was rounded to f32 first, so a parameter carries
    /// an error of about `ε · lr · |∂L/∂θ|` (ε = 2⁻²⁴), small while `lr` is within a few times
    /// the cap; correcting afterwards keeps the fused pass, which a cap known beforehand would
    /// need a second backward pass to find.
    pub(crate) fn cap_step(
        &mut self,
        data: &MlpData,
        input: &[f32],
        batch: usize,
        loss: f64,
        step: StepSize,
    ) {
        if step.polyak_c == 0.0 {
            return;
        }
        let rate = step.rate(loss, self.gradient_norm_sq(data, input, batch));
        if rate < step.lr {
            self.add_gradient(data, input, batch, (step.lr - rate) as f32);
        }
    }

    /// `‖∂L/∂θ‖²` over every weight and bias, from the `∂L/∂z` that [`Mlp::backward_step`] left
    /// in `data` and the layer inputs of the forward pass on `input` (`batch` samples): layer
    /// `l`'s weight gradient is `Σ_b δ_b x_bᵀ`, so `‖·‖²_F = Σ_{b,b′} (δ_b·δ_b′)(x_b·x_b′)`, and
    /// its bias gradient is `Σ_b δ_b`. Summed in f64.
    fn gradient_norm_sq(&self, data: &MlpData, input: &[f32], batch: usize) -> f64 {
        let dot = |a: &[f32], b: &[f32]| -> f64 {
            a.iter()
                .zip(b)
                .map(|(&u, &v)| f64::from(u) * f64::from(v))
                .sum()
        };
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

    /// `θ ← θ + alpha · ∂L/∂θ` for every weight and bias, the gradient of the last
    /// [`Mlp::backward_step`] on `input` (its `∂L/∂z` kept in `data`); `alpha = lr − r` turns
    /// that step at rate `lr` into one at rate `r`.
    fn add_gradient(&mut self, data: &MlpData, input: &[f32], batch: usize, alpha: f32) {
        for (l, layer) in self.layers.iter_mut().enumerate() {
            let rows = data.layer_rows(l, layer, input, batch);
            let n_in = layer.in_features();
            let (weight, bias) = layer.params_mut();
            for (xb, db) in rows {
                for (row, &d) in weight.chunks_exact_mut(n_in).zip(db) {
                    kernels::axpy(alpha * d, xb, row);
                }
                kernels::axpy(alpha, db, bias);
            }
        }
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
    /// ∂L/∂z of each layer, `[max_batch, width_l]`, kept after the backward pass for the
    /// gradient's norm and a correction of the step (a capped SGD step).
    deltas: Vec<AlignedVec>,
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
        if input.len() != batch * mlp.n_inputs() {
            return Err(NnError::SizeMismatch {
                what: "MLP input",
                expected: batch * mlp.n_inputs(),
                found: input.len(),
            });
        }
        Ok(())
    }
}
