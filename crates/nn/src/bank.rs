//! The bank of independent per-joint nets (paper §IV-C: "each joint a separate learning
//! problem", Table I), its prediction and its online update.

use std::collections::BTreeMap;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::error::{check_finite, check_len};
use crate::optim::{Optimizer, Sgd};
use crate::{BankConfig, Mlp, MlpData, NnError, Normalizer, SampleWindow, StepSize};

/// Metadata entries of a weights file other than the format keys.
pub(crate) type Provenance = BTreeMap<String, String>;

/// Independent MLPs, one per predicted joint, all reading the same standardised input;
/// net `k` outputs the standardised torque of joint `config.output_joints[k]`.
///
/// Parameters are f32: forward, backward and update are bandwidth-bound on the weights, so
/// f32 halves the time of f64, and it is PyTorch's training precision, so parity is exact up to
/// summation order. The normalisation runs in f64.
#[derive(Debug, Clone, PartialEq)]
pub struct Bank {
    config: BankConfig,
    nets: Vec<Mlp>,
    normalizer: Normalizer,
    /// Metadata entries other than the format keys (dataset hash, seed), saved with the weights.
    pub(crate) provenance: Provenance,
}

impl Bank {
    /// A bank from its nets; checks that every net has the widths `[inputs, hidden…, 1]`.
    pub fn new(
        config: BankConfig,
        nets: Vec<Mlp>,
        normalizer: Normalizer,
    ) -> Result<Self, NnError> {
        config.validate()?;
        check_len("nets", config.output_joints.len(), nets.len())?;
        let widths = Self::widths_of(&config);
        for (k, net) in nets.iter().enumerate() {
            if net.widths() != widths {
                return Err(NnError::InvalidConfig {
                    message: format!(
                        "net {k} has widths {:?}, the bank needs {widths:?}",
                        net.widths()
                    ),
                });
            }
        }
        if normalizer.n_inputs() != config.inputs.len() || normalizer.n_outputs() != nets.len() {
            return Err(NnError::InvalidConfig {
                message: format!(
                    "normaliser is {} → {}, the bank is {} → {}",
                    normalizer.n_inputs(),
                    normalizer.n_outputs(),
                    config.inputs.len(),
                    nets.len()
                ),
            });
        }
        Ok(Self {
            config,
            nets,
            normalizer,
            provenance: BTreeMap::new(),
        })
    }

    /// A bank with every net initialised like PyTorch's `nn.Linear`, from a seeded ChaCha8 RNG.
    pub fn new_random(
        config: &BankConfig,
        normalizer: Normalizer,
        seed: u64,
    ) -> Result<Self, NnError> {
        config.validate()?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let widths = Self::widths_of(config);
        let nets = config
            .output_joints
            .iter()
            .map(|_| Mlp::new_random(&widths, &mut rng))
            .collect();
        Self::new(config.clone(), nets, normalizer)
    }

    /// The model "online from scratch": the paper's f⁰(x; w⁰) = 0 (§III). Hidden layers are
    /// random as in [`Bank::new_random`], the last layer of each net is zero, so the bank
    /// predicts exactly `output_mean` (zero torque with an identity normaliser) while the
    /// gradient reaches the last layer at once and the hidden layers from the second step on.
    pub fn zero_output(
        config: &BankConfig,
        normalizer: Normalizer,
        seed: u64,
    ) -> Result<Self, NnError> {
        let mut bank = Self::new_random(config, normalizer, seed)?;
        bank.nets.iter_mut().for_each(Mlp::zero_output_layer);
        Ok(bank)
    }

    fn widths_of(config: &BankConfig) -> Vec<usize> {
        std::iter::once(config.inputs.len())
            .chain(config.hidden.iter().copied())
            .chain([1])
            .collect()
    }

    /// Its configuration, nets (moved, not copied), normaliser and provenance.
    pub(crate) fn into_parts(self) -> (BankConfig, Vec<Mlp>, Normalizer, Provenance) {
        (self.config, self.nets, self.normalizer, self.provenance)
    }

    /// Inputs, output joints and hidden widths.
    pub fn config(&self) -> &BankConfig {
        &self.config
    }

    /// The nets, net `k` predicting joint `config().output_joints[k]`.
    pub fn nets(&self) -> &[Mlp] {
        &self.nets
    }

    /// The nets, mutable (widths cannot change through this).
    pub fn nets_mut(&mut self) -> &mut [Mlp] {
        &mut self.nets
    }

    /// The input and output normalisation.
    pub fn normalizer(&self) -> &Normalizer {
        &self.normalizer
    }

    /// Replaces the normalisation (same sizes).
    pub fn set_normalizer(&mut self, normalizer: Normalizer) -> Result<(), NnError> {
        if normalizer.n_inputs() != self.n_inputs() || normalizer.n_outputs() != self.n_nets() {
            return Err(NnError::SizeMismatch {
                what: "normaliser",
                expected: self.n_inputs(),
                found: normalizer.n_inputs(),
            });
        }
        self.normalizer = normalizer;
        Ok(())
    }

    /// Number of input features.
    pub fn n_inputs(&self) -> usize {
        self.config.inputs.len()
    }

    /// Number of nets (= outputs).
    pub fn n_nets(&self) -> usize {
        self.nets.len()
    }

    /// Number of parameters of all nets (the size of an optimizer's state).
    pub fn n_params(&self) -> usize {
        self.nets.iter().map(Mlp::n_params).sum()
    }

    /// Predicts the torques `tau` (one per net, N·m) at the features `input` (physical units,
    /// in `config().inputs` order). No allocation.
    pub fn predict(
        &self,
        data: &mut BankData,
        input: &[f64],
        tau: &mut [f64],
    ) -> Result<(), NnError> {
        data.check(self, 1)?;
        self.check_predict_sizes(input, tau)?;
        let x = &mut data.input[..self.n_inputs()];
        self.normalizer.normalize_input(input, x);
        data.arch.dispatch(PredictPass {
            bank: self,
            nets: &mut data.nets,
            x,
            tau,
        });
        Ok(())
    }

    /// One optimizer step on the whole window as one minibatch, oldest sample first.
    ///
    /// The loss of net k is paper eq. (8) on standardised torque, averaged over the batch
    /// like `torch.nn.MSELoss()`: `L_k = (1/B) Σ_b (f_k(x̃_b) − τ̃_bk)²`, so
    /// `∂L_k/∂f_k(x̃_b) = (2/B)(f_k(x̃_b) − τ̃_bk)`. The nets share no parameter, so one step on
    /// `Σ_k L_k` equals a separate step of each net on its own loss. The minibatch goes
    /// through each pass at once: the forward pass, the backward pass and the update each read
    /// a weight matrix once for all its samples. The losses before the step are left in
    /// [`BankData::losses`]. No allocation.
    pub fn step(
        &mut self,
        data: &mut BankData,
        window: &SampleWindow,
        opt: &mut impl Optimizer,
    ) -> Result<(), NnError> {
        self.step_impl(data, window, Update::Optimizer(opt), None)
    }

    /// `steps` plain-SGD steps of size `step` on `window` (each one [`Bank::sgd_step`]), then
    /// [`Bank::predict`] at `input` with the updated weights: the paper's order (§III-C,
    /// learn from the newest observation, then predict with the updated model). The steps of
    /// paper eq. 8 run in the bank's step pass, each net's in `Mlp::step`. The work goes
    /// net by net, so each net's weights are fetched from memory once for all of it and
    /// stay in cache for the rest, and the prediction passes each layer right after the last
    /// step has updated it. Same results as the separate calls, bitwise. No allocation.
    pub fn sgd_steps_then_predict(
        &mut self,
        data: &mut BankData,
        window: &SampleWindow,
        step: impl Into<StepSize>,
        steps: usize,
        input: &[f64],
        tau: &mut [f64],
    ) -> Result<(), NnError> {
        self.check_predict_sizes(input, tau)?;
        self.plain_sgd_impl(data, window, step.into(), steps, Some((input, tau)))
    }

    /// `steps` plain-SGD steps of size `step` (checked here), then the prediction if any.
    fn plain_sgd_impl(
        &mut self,
        data: &mut BankData,
        window: &SampleWindow,
        step: StepSize,
        steps: usize,
        predict: Option<(&[f64], &mut [f64])>,
    ) -> Result<(), NnError> {
        step.check()?;
        let update: Update<'_, Sgd> = Update::Sgd { step, steps };
        self.step_impl(data, window, update, predict)
    }

    fn check_predict_sizes(&self, input: &[f64], tau: &[f64]) -> Result<(), NnError> {
        check_predict_args(self.n_inputs(), self.n_nets(), input, tau)
    }

    /// The steps of `update` on `window`, net by net, then the prediction at the extra input
    /// if any.
    fn step_impl<O: Optimizer>(
        &mut self,
        data: &mut BankData,
        window: &SampleWindow,
        mut update: Update<'_, O>,
        predict: Option<(&[f64], &mut [f64])>,
    ) -> Result<(), NnError> {
        let batch = window.len();
        if batch == 0 {
            return Err(NnError::EmptyWindow);
        }
        data.check(self, batch)?;
        if window.n_inputs() != self.n_inputs() || window.n_outputs() != self.n_nets() {
            return Err(NnError::SizeMismatch {
                what: "window features",
                expected: self.n_inputs(),
                found: window.n_inputs(),
            });
        }
        let n_in = self.n_inputs();
        // standardise the window into the batch buffers, the prediction's input after it
        for (b, (x, t)) in window.iter().enumerate() {
            self.normalizer
                .normalize_input(x, &mut data.input[b * n_in..(b + 1) * n_in]);
            for (k, &tau) in t.iter().enumerate() {
                data.target[k * data.max_batch + b] = self.normalizer.normalize_output(k, tau);
            }
        }
        let (predict_tau, forward_batch) = match predict {
            Some((x, tau)) => {
                self.normalizer
                    .normalize_input(x, &mut data.input[batch * n_in..(batch + 1) * n_in]);
                (Some(tau), batch + 1)
            }
            None => (None, batch),
        };
        if let Update::Optimizer(opt) = &mut update {
            opt.begin_step(self.n_params())?;
        }
        data.arch.dispatch(StepPass {
            nets: &mut self.nets,
            normalizer: &self.normalizer,
            data: &mut data.nets,
            input: &data.input[..forward_batch * n_in],
            batch,
            targets: &data.target,
            max_batch: data.max_batch,
            losses: &mut data.losses,
            predict_tau,
            update,
        });
        Ok(())
    }

    /// One plain SGD step on the window (`torch.optim.SGD(lr=lr)` when `step` has no Polyak
    /// cap, as a bare `lr` converts to); see [`Bank::step`] and [`StepSize`].
    pub fn sgd_step(
        &mut self,
        data: &mut BankData,
        window: &SampleWindow,
        step: impl Into<StepSize>,
    ) -> Result<(), NnError> {
        self.plain_sgd_impl(data, window, step.into(), 1, None)
    }
}

/// Checks a prediction's `input` (`n_inputs`, finite) and `tau` (`n_nets`).
pub(crate) fn check_predict_args(
    n_inputs: usize,
    n_nets: usize,
    input: &[f64],
    tau: &[f64],
) -> Result<(), NnError> {
    check_len("input", n_inputs, input.len())?;
    check_len("tau", n_nets, tau.len())?;
    check_finite("input", input)
}

/// The forward passes of [`Bank::predict`], compiled for the SIMD level `pulp` dispatches to
/// (everything below `with_simd` is `#[inline(always)]` so that it gets that level).
struct PredictPass<'a> {
    bank: &'a Bank,
    nets: &'a mut [MlpData],
    x: &'a [f32],
    tau: &'a mut [f64],
}

impl pulp::WithSimd for PredictPass<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) {
        let Self { bank, nets, x, tau } = self;
        for (k, (net, (net_data, t))) in bank
            .nets
            .iter()
            .zip(nets.iter_mut().zip(tau.iter_mut()))
            .enumerate()
        {
            net.forward_batch(simd, net_data, x, 1);
            *t = bank
                .normalizer
                .denormalize_output(k, net.output(net_data, 1)[0]);
        }
    }
}

/// The forward, loss, backward and step passes of [`Bank::step`] and [`Bank::sgd_step`] (and
/// the prediction of [`Bank::sgd_steps_then_predict`], fused into the last step), compiled like
/// [`PredictPass`]. Each net's gradient is complete before its step, so that the step's size
/// can depend on the gradient's norm (the Polyak cap) without a second pass over the weights.
/// The pass sets up paper eq. 8's loss and its gradient; [`Mlp::step`] takes the step.
struct StepPass<'a, O> {
    nets: &'a mut [Mlp],
    normalizer: &'a Normalizer,
    data: &'a mut [MlpData],
    /// The window's standardised samples, `[batch, n_inputs]`, then the prediction's input
    /// when `predict_tau` is set.
    input: &'a [f32],
    /// Samples in the window.
    batch: usize,
    /// Standardised targets, `[n_nets, max_batch]`.
    targets: &'a [f32],
    max_batch: usize,
    losses: &'a mut [f32],
    /// Where the prediction at the extra input, with the updated weights, goes, if any.
    predict_tau: Option<&'a mut [f64]>,
    update: Update<'a, O>,
}

/// How a [`StepPass`] steps: an optimizer's one whole-bank step, or `steps` plain-SGD steps
/// whose size ([`StepSize`]) each net finds from its own loss and gradient. Only plain SGD
/// takes several: the pass goes net by net, each net all of its steps before the next, which a
/// stateful optimizer counting whole-bank steps (Adam's bias correction) cannot follow.
enum Update<'a, O> {
    Optimizer(&'a mut O),
    Sgd { step: StepSize, steps: usize },
}

impl<O> Update<'_, O> {
    /// Steps on the window, each net all of its steps before the next net.
    fn steps(&self) -> usize {
        match self {
            Update::Optimizer(_) => 1,
            Update::Sgd { steps, .. } => *steps,
        }
    }
}

impl<O: Optimizer> pulp::WithSimd for StepPass<'_, O> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) {
        let Self {
            nets,
            normalizer,
            data,
            input,
            batch,
            targets,
            max_batch,
            losses,
            mut predict_tau,
            mut update,
        } = self;
        // MSELoss(mean) backward: ∂L/∂y = (y − t) · (2 / numel), the factor rounded to f32
        let scale = (2.0 / batch as f64) as f32;
        let steps = update.steps();
        let n_in = net_inputs(nets);
        let (window_input, predict_input) = input.split_at(batch * n_in);
        let mut offset = 0;
        for (k, ((net, net_data), loss)) in nets
            .iter_mut()
            .zip(data.iter_mut())
            .zip(losses.iter_mut())
            .enumerate()
        {
            let t = &targets[k * max_batch..k * max_batch + batch];
            for s in 0..steps {
                net.forward_batch(simd, net_data, window_input, batch);
                let (y, delta) = net_data.output_and_delta(batch * net.n_outputs());
                let mut sum_sq = 0.0f64;
                for ((d, &yb), &tb) in delta.iter_mut().zip(y).zip(t) {
                    let e = yb - tb;
                    sum_sq += f64::from(e) * f64::from(e);
                    *d = e * scale;
                }
                *loss = (sum_sq / batch as f64) as f32;
                net.backward(simd, net_data, batch);
                // the prediction rides on the last step
                let predict = (s + 1 == steps && predict_tau.is_some()).then_some(predict_input);
                match update {
                    Update::Optimizer(ref mut opt) => {
                        net.step(simd, net_data, window_input, batch, *opt, offset, predict);
                    }
                    Update::Sgd { step, .. } => {
                        let rate = step.rate(sum_sq / batch as f64, || {
                            net.gradient_norm_sq(simd, net_data, window_input, batch)
                        });
                        let opt = &mut Sgd::plain(rate);
                        net.step(simd, net_data, window_input, batch, opt, offset, predict);
                    }
                }
            }
            if let Some(tau) = predict_tau.as_deref_mut() {
                let y = if steps > 0 {
                    net.prediction(net_data)
                } else {
                    net.forward_batch(simd, net_data, predict_input, 1);
                    net.output(net_data, 1)
                };
                tau[k] = normalizer.denormalize_output(k, y[0]);
            }
            offset += net.n_params();
        }
    }
}

/// The input width of the nets (all equal).
fn net_inputs(nets: &[Mlp]) -> usize {
    nets.first().map_or(1, Mlp::n_inputs).max(1)
}

/// The pre-allocated buffers of a [`Bank`] for windows of up to `max_batch` samples.
#[derive(Debug, Clone)]
pub struct BankData {
    /// The SIMD level detected at construction (AVX2 + FMA where the CPU has it); levels
    /// differ only in rounding (lane count, fused multiply-add).
    arch: pulp::Arch,
    max_batch: usize,
    /// Standardised inputs, `[max_batch + 1, n_inputs]`.
    input: Vec<f32>,
    /// Standardised targets, net-major: `[n_nets, max_batch]`.
    target: Vec<f32>,
    nets: Vec<MlpData>,
    losses: Vec<f32>,
}

impl BankData {
    /// Buffers for `bank` and windows of up to `max_batch` samples (at least one).
    pub fn new(bank: &Bank, max_batch: usize) -> Self {
        let max_batch = max_batch.max(1);
        Self {
            arch: pulp::Arch::new(),
            max_batch,
            target: vec![0.0; max_batch * bank.n_nets()],
            // one row more than the window for the prediction of `sgd_steps_then_predict`
            input: vec![0.0; (max_batch + 1) * bank.n_inputs()],
            nets: bank
                .nets
                .iter()
                .map(|net| MlpData::new(net, max_batch + 1))
                .collect(),
            losses: vec![0.0; bank.n_nets()],
        }
    }

    /// The largest window these buffers take.
    pub fn max_batch(&self) -> usize {
        self.max_batch
    }

    /// The loss of each net (mean squared error of standardised torque) at the last step,
    /// before its update.
    pub fn losses(&self) -> &[f32] {
        &self.losses
    }

    fn check(&self, bank: &Bank, batch: usize) -> Result<(), NnError> {
        if self.nets.len() != bank.n_nets()
            || self.input.len() != (self.max_batch + 1) * bank.n_inputs()
        {
            return Err(NnError::SizeMismatch {
                what: "bank workspace nets",
                expected: bank.n_nets(),
                found: self.nets.len(),
            });
        }
        if batch > self.max_batch {
            return Err(NnError::SizeMismatch {
                what: "window length",
                expected: self.max_batch,
                found: batch,
            });
        }
        for (net, data) in bank.nets.iter().zip(&self.nets) {
            data.check(net, &self.input[..(batch + 1) * bank.n_inputs()], batch + 1)?;
        }
        Ok(())
    }
}
