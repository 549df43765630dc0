//! Optimizers with PyTorch's exact update rules: [`Sgd`] (`torch.optim.SGD`) and [`Adam`]
//! (`torch.optim.Adam`, the single-tensor path that PyTorch uses on CPU), plus [`Gradients`],
//! which records the gradient instead of stepping.
//!
//! The backward pass hands each optimizer the gradient one parameter row at a time, right
//! after that row's gradient is complete, so that a step reads and writes every weight once.
//! `offset` is the row's index in the flat parameter order (net after net, layer after layer,
//! weight then bias: the order of PyTorch's `module.parameters()`).

use crate::NnError;
use crate::error::check_len;
use crate::kernels::flush;

/// A first-order optimizer driven by the backward pass.
pub trait Optimizer {
    /// Starts one step over `n_params` parameters (checks the state size, counts the step).
    fn begin_step(&mut self, n_params: usize) -> Result<(), NnError>;

    /// Updates `params` given their gradient `grads`; `params[0]` has flat index `offset`.
    fn update(&mut self, offset: usize, params: &mut [f32], grads: &[f32]);

    /// `Some(−lr)` when the update is `p ← p − lr · g` with no state and no weight decay
    /// (plain SGD), which lets the backward pass fuse it into its own loop.
    fn plain_rate(&self) -> Option<f32> {
        None
    }

    /// Updates `params` given the gradient `scale · x` (a weight row of one sample's
    /// `δ xᵀ`). The default forms it in `scratch` and calls [`Optimizer::update`];
    /// implementations fuse the product into their update loop.
    #[inline(always)]
    fn update_outer(
        &mut self,
        offset: usize,
        params: &mut [f32],
        scale: f32,
        x: &[f32],
        scratch: &mut [f32],
    ) {
        let scratch = &mut scratch[..x.len()];
        for (s, &xv) in scratch.iter_mut().zip(x) {
            *s = scale * xv;
        }
        self.update(offset, params, scratch);
    }
}

/// [`Optimizer::update`] and [`Optimizer::update_outer`] for an optimizer whose step is one loop
/// over the `(parameter, gradient)` elements of a row, its inherent
/// `apply(offset, params, grads: impl Iterator<Item = f32>)`: both entry points feed that loop,
/// the outer-product one without forming the gradient row. (A macro because the two methods
/// must stand in each `impl Optimizer` block.)
macro_rules! elementwise_updates {
    () => {
        #[inline(always)]
        fn update(&mut self, offset: usize, params: &mut [f32], grads: &[f32]) {
            self.apply(offset, params, grads.iter().copied());
        }

        #[inline(always)]
        fn update_outer(
            &mut self,
            offset: usize,
            params: &mut [f32],
            scale: f32,
            x: &[f32],
            _: &mut [f32],
        ) {
            self.apply(offset, params, x.iter().map(|&xv| scale * xv));
        }
    };
}

/// `torch.optim.SGD` hyperparameters (dampening 0, no Nesterov).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SgdConfig {
    /// Learning rate.
    pub lr: f64,
    /// Momentum factor (0: plain SGD, no state).
    pub momentum: f64,
    /// L2 penalty added to the gradient (`g + weight_decay · p`).
    pub weight_decay: f64,
}

/// Stochastic gradient descent, the update of `torch.optim.SGD`:
///
/// `g ← g + λ p`; with momentum μ, `b ← g` on the first step and `b ← μ b + g` after it, then
/// `g ← b`; finally `p ← p − lr · g`.
#[derive(Debug, Clone)]
pub struct Sgd {
    neg_lr: f32,
    momentum: f32,
    weight_decay: f32,
    steps: u64,
    momentum_buffer: Vec<f32>,
}

impl Sgd {
    /// Plain SGD with learning rate `lr`: no state, no allocation.
    pub fn plain(lr: f64) -> Self {
        Self::new(
            SgdConfig {
                lr,
                momentum: 0.0,
                weight_decay: 0.0,
            },
            0,
        )
    }

    /// SGD for `n_params` parameters (the momentum buffer is allocated here if momentum ≠ 0).
    pub fn new(config: SgdConfig, n_params: usize) -> Self {
        let buffer_len = if config.momentum != 0.0 { n_params } else { 0 };
        Self {
            // PyTorch hands `alpha = -lr` and the other scalars to f32 kernels.
            neg_lr: (-config.lr) as f32,
            momentum: config.momentum as f32,
            weight_decay: config.weight_decay as f32,
            steps: 0,
            momentum_buffer: vec![0.0; buffer_len],
        }
    }

    /// Steps taken so far.
    pub fn steps(&self) -> u64 {
        self.steps
    }
}

impl Optimizer for Sgd {
    fn begin_step(&mut self, n_params: usize) -> Result<(), NnError> {
        if self.momentum != 0.0 {
            check_len("SGD momentum buffer", n_params, self.momentum_buffer.len())?;
        }
        self.steps += 1;
        Ok(())
    }

    elementwise_updates!();

    fn plain_rate(&self) -> Option<f32> {
        (self.momentum == 0.0 && self.weight_decay == 0.0).then_some(self.neg_lr)
    }
}

impl Sgd {
    /// The update of `params` from the gradient elements `grads`.
    #[inline(always)]
    fn apply(&mut self, offset: usize, params: &mut [f32], grads: impl Iterator<Item = f32>) {
        let (neg_lr, wd) = (self.neg_lr, self.weight_decay);
        if self.momentum == 0.0 {
            // Plain SGD keeps no state that could decay into subnormals: no flush needed.
            if wd == 0.0 {
                for (p, g) in params.iter_mut().zip(grads) {
                    *p += neg_lr * g;
                }
            } else {
                for (p, g) in params.iter_mut().zip(grads) {
                    *p += neg_lr * (g + wd * *p);
                }
            }
            return;
        }
        let mu = self.momentum;
        let first = self.steps == 1;
        let buffer = &mut self.momentum_buffer[offset..offset + params.len()];
        for ((p, g), b) in params.iter_mut().zip(grads).zip(buffer) {
            let g = flush(g) + wd * *p;
            *b = flush(if first { g } else { *b * mu + g });
            *p += neg_lr * *b;
        }
    }
}

/// `torch.optim.Adam` hyperparameters (PyTorch's defaults via [`Default`], lr 1e-3 as in Table I).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdamConfig {
    /// Learning rate.
    pub lr: f64,
    /// Decay of the first moment.
    pub beta1: f64,
    /// Decay of the second moment.
    pub beta2: f64,
    /// Added to the bias-corrected √v̂ in the denominator.
    pub eps: f64,
    /// L2 penalty added to the gradient (`g + weight_decay · p`, not decoupled).
    pub weight_decay: f64,
}

impl Default for AdamConfig {
    fn default() -> Self {
        Self {
            lr: 1e-3,
            beta1: 0.9,
            beta2: 0.999,
            eps: 1e-8,
            weight_decay: 0.0,
        }
    }
}

/// Adam (Kingma & Ba 2015, Algorithm 1) in the form of PyTorch's `_single_tensor_adam`:
///
/// `m ← lerp(m, g, 1−β1)`, `v ← β2 v + (1−β2) g²`, and with `t` the step count,
/// `p ← p − (lr / (1−β1ᵗ)) · m / (√v / √(1−β2ᵗ) + ε)`: ε is added after the square root of
/// the bias-corrected second moment. The bias corrections are computed in f64, as PyTorch
/// computes them in Python floats; element operations are f32 in PyTorch's order.
#[derive(Debug, Clone)]
pub struct Adam {
    config: AdamConfig,
    steps: u64,
    m: Vec<f32>,
    v: Vec<f32>,
    /// Per-step scalars, in the precision PyTorch hands to its kernels.
    scalars: AdamScalars,
}

#[derive(Debug, Clone, Copy)]
struct AdamScalars {
    lerp_weight: f32,
    beta2: f32,
    one_minus_beta2: f32,
    bias_correction2_sqrt: f32,
    neg_step_size: f32,
    eps: f32,
    weight_decay: f32,
}

impl Adam {
    /// Adam with zero moments for `n_params` parameters.
    pub fn new(config: AdamConfig, n_params: usize) -> Self {
        let scalars = AdamScalars {
            lerp_weight: (1.0 - config.beta1) as f32,
            beta2: config.beta2 as f32,
            one_minus_beta2: (1.0 - config.beta2) as f32,
            bias_correction2_sqrt: 1.0,
            neg_step_size: 0.0,
            eps: config.eps as f32,
            weight_decay: config.weight_decay as f32,
        };
        Self {
            config,
            steps: 0,
            m: vec![0.0; n_params],
            v: vec![0.0; n_params],
            scalars,
        }
    }

    /// The hyperparameters.
    pub fn config(&self) -> &AdamConfig {
        &self.config
    }

    /// Steps taken so far (PyTorch's `state["step"]`).
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The first moments, in flat parameter order.
    pub fn first_moment(&self) -> &[f32] {
        &self.m
    }

    /// The second moments, in flat parameter order.
    pub fn second_moment(&self) -> &[f32] {
        &self.v
    }
}

/// PyTorch's `lerp` for a scalar weight: `a + w (b − a)` for w < 0.5, else `b − (b − a)(1 − w)`.
#[inline(always)]
fn lerp(a: f32, b: f32, w: f32) -> f32 {
    if w < 0.5 {
        a + w * (b - a)
    } else {
        b - (b - a) * (1.0 - w)
    }
}

impl Optimizer for Adam {
    fn begin_step(&mut self, n_params: usize) -> Result<(), NnError> {
        check_len("Adam state", n_params, self.m.len())?;
        self.steps += 1;
        let c = &self.config;
        let t = self.steps as f64;
        let bias_correction1 = 1.0 - c.beta1.powf(t);
        let bias_correction2 = 1.0 - c.beta2.powf(t);
        self.scalars.neg_step_size = (-(c.lr / bias_correction1)) as f32;
        self.scalars.bias_correction2_sqrt = bias_correction2.sqrt() as f32;
        Ok(())
    }

    elementwise_updates!();
}

impl Adam {
    /// The update of `params` from the gradient elements `grads`.
    #[inline(always)]
    fn apply(&mut self, offset: usize, params: &mut [f32], grads: impl Iterator<Item = f32>) {
        let s = self.scalars;
        let range = offset..offset + params.len();
        let (m, v) = (&mut self.m[range.clone()], &mut self.v[range]);
        for (((p, g), m), v) in params.iter_mut().zip(grads).zip(m).zip(v) {
            let g = flush(g) + s.weight_decay * *p;
            *m = flush(lerp(*m, g, s.lerp_weight));
            *v = flush(*v * s.beta2 + s.one_minus_beta2 * g * g);
            let denom = v.sqrt() / s.bias_correction2_sqrt + s.eps;
            *p += s.neg_step_size * *m / denom;
        }
    }
}

/// Records the gradient of one backward pass instead of stepping (for checks and tools).
#[derive(Debug, Clone)]
pub struct Gradients {
    grads: Vec<f32>,
}

impl Gradients {
    /// A zeroed gradient buffer for `n_params` parameters.
    pub fn new(n_params: usize) -> Self {
        Self {
            grads: vec![0.0; n_params],
        }
    }

    /// The gradient of the last pass, in flat parameter order.
    pub fn as_slice(&self) -> &[f32] {
        &self.grads
    }
}

impl Optimizer for Gradients {
    fn begin_step(&mut self, n_params: usize) -> Result<(), NnError> {
        check_len("gradient buffer", n_params, self.grads.len())?;
        Ok(())
    }

    fn update(&mut self, offset: usize, params: &mut [f32], grads: &[f32]) {
        self.grads[offset..offset + params.len()].copy_from_slice(grads);
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    /// Applies one step of `opt` to the single parameter `p` with gradient `g`.
    fn step(opt: &mut impl Optimizer, p: &mut f32, g: f32) {
        opt.begin_step(1).unwrap();
        opt.update(0, std::slice::from_mut(p), &[g]);
    }

    fn close(a: f32, b: f64) -> bool {
        (f64::from(a) - b).abs() <= 1e-6 * b.abs().max(1e-3)
    }

    #[test]
    fn plain_sgd_moves_against_the_gradient_by_lr() {
        let mut opt = Sgd::plain(0.1);
        let mut p = 2.0f32;
        step(&mut opt, &mut p, 3.0);
        assert!(close(p, 2.0 - 0.1 * 3.0), "{p}");
    }

    #[test]
    fn sgd_momentum_and_weight_decay_follow_the_torch_recursion() {
        // Hand derivation, lr 0.1, μ 0.9, λ 0.01: g1' = g1 + λ p0, b1 = g1', p1 = p0 − lr b1;
        // g2' = g2 + λ p1, b2 = μ b1 + g2', p2 = p1 − lr b2.
        let config = SgdConfig {
            lr: 0.1,
            momentum: 0.9,
            weight_decay: 0.01,
        };
        let mut opt = Sgd::new(config, 1);
        let mut p = 1.0f32;
        step(&mut opt, &mut p, 0.5);
        let b1 = 0.5 + 0.01 * 1.0;
        let p1 = 1.0 - 0.1 * b1;
        assert!(close(p, p1));
        step(&mut opt, &mut p, -0.2);
        let b2 = 0.9 * b1 + (-0.2 + 0.01 * p1);
        assert!(close(p, p1 - 0.1 * b2), "{p} vs {}", p1 - 0.1 * b2);
    }

    #[test]
    fn adam_matches_the_bias_corrected_formulas_over_three_steps() {
        let c = AdamConfig::default();
        let mut opt = Adam::new(c, 1);
        let mut p = 0.5f32;
        let (mut m, mut v, mut p_ref) = (0.0f64, 0.0f64, 0.5f64);
        for (t, g) in [(1, 0.3f64), (2, -0.05), (3, 2.0)] {
            step(&mut opt, &mut p, g as f32);
            m = c.beta1 * m + (1.0 - c.beta1) * g;
            v = c.beta2 * v + (1.0 - c.beta2) * g * g;
            let m_hat = m / (1.0 - c.beta1.powi(t));
            let v_hat = v / (1.0 - c.beta2.powi(t));
            p_ref -= c.lr * m_hat / (v_hat.sqrt() + c.eps);
            assert!(close(p, p_ref), "step {t}: {p} vs {p_ref}");
        }
        // The first step of Adam moves by lr·g/(|g| + ε) ≈ lr regardless of the gradient's scale.
        let mut opt = Adam::new(c, 1);
        let mut q = 0.0f32;
        step(&mut opt, &mut q, 1e-4);
        assert!(close(q, -1e-3 * 1e-4 / (1e-4 + 1e-8)));
    }

    #[test]
    fn adam_flushes_decaying_moments_instead_of_going_subnormal() {
        let mut opt = Adam::new(AdamConfig::default(), 1);
        let mut p = 0.0f32;
        step(&mut opt, &mut p, 1e-3);
        for _ in 0..2000 {
            step(&mut opt, &mut p, 0.0);
        }
        // 0.9^2000 · 1e-4 is far below f32's normal range: m must be exactly zero, not subnormal.
        assert_eq!(opt.first_moment()[0], 0.0);
        let v = opt.second_moment()[0];
        assert!(v == 0.0 || v.is_normal(), "{v}");
    }

    #[test]
    fn optimizers_reject_state_of_the_wrong_size() {
        assert!(Adam::new(AdamConfig::default(), 3).begin_step(4).is_err());
        let config = SgdConfig {
            lr: 0.1,
            momentum: 0.5,
            weight_decay: 0.0,
        };
        assert!(Sgd::new(config, 3).begin_step(4).is_err());
        assert!(Sgd::plain(0.1).begin_step(4).is_ok());
        assert!(Gradients::new(2).begin_step(3).is_err());
    }
}
