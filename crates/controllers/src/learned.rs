//! The learned inverse-dynamics controller of the paper (eqs. 7–13).
//!
//! Each control step:
//! 1. reference acceleration `qdd_ref = qdd_d + (Kp + Kd)·ė + (Kd·Kp + 1)·e`, exactly the
//!    bracket of backstepping's eq. 14 with the same gains ([`BacksteppingGains`]). Tracking
//!    accelerations alone lets position errors drift, so the paper's "feedback term on
//!    accelerations" gets this outer position/velocity loop. It is a reference for the
//!    acceleration, not a torque: there is no PID torque term;
//! 2. torque `tau = f(q, qd, qdd_ref; W) + w` (eq. 13, the net evaluated at the reference
//!    acceleration), `f` the network bank (one net per predicted joint; joints without a net,
//!    joint 6 in the paper's Table I bank, get `w` only). This is eq. 7,
//!    `τ_total = f^k_iderr + τ_fb`, with the offset as the feedback term.
//!    [`AccelerationSignal::Desired`] evaluates the net at `qdd_d` instead (eq. 13 as printed),
//!    see below;
//! 3. after the plant step, with the measured acceleration `qdd_a` (finite difference of `qd`):
//!    the offset `w ← w + η ⊙ (qdd_ref − qdd_a)` (eq. 12, the gradient step of eq. 11 on the
//!    inertia-weighted acceleration error of eq. 10), so the outer loop acts through `w`
//!    ([`LearnedConfig::offset_target`] `Desired` compares `qdd_d` instead, eq. 12 as printed;
//!    with `net_input` `Desired` too, eqs. 12–13 take their printed form); the
//!    sample `(q, qd, qdd_a) → tau_applied` enters a sliding window that drops its oldest sample
//!    (§III-C), and `W` takes [`LearnedConfig::sgd_steps`] SGD steps on eq. 8's squared torque
//!    error over a minibatch of the newest sample plus [`LearnedConfig::draws`] samples drawn
//!    (seeded) from the window, each net's rate held to its stochastic Polyak cap when
//!    [`LearnedConfig::polyak_c`] is set. The next step's prediction uses the weights after
//!    these steps, the paper's order. The paper prints no optimiser, batch or rate for these
//!    steps; two other readings are options: Adam in place of SGD
//!    ([`LearnedConfig::online_optimizer`], Table I's offline optimiser) and the whole window
//!    as the minibatch ([`LearnedConfig::online_batch`]).
//!
//! # Which acceleration the net reads
//! At `qdd_ref` the outer-loop terms act through the net's slope `∂f/∂qdd`, its learned
//! inertia, as well as through `w`. That slope is identified only if the training data vary the
//! acceleration independently of the state, which the paper's collection (the arm tracking each
//! quintic closely) does not; a model trained on such data should read `qdd_d`
//! ([`AccelerationSignal::Desired`]), so that the outer loop enters through the offset alone.
//! The shipped model's collection has an acceleration dither (`assets/weights/README.md`), so it
//! reads `qdd_ref`.
//!
//! # The offset rate `η`
//! Eq. 12 adds an acceleration error to a torque, so `η` carries inertia units: `η_i = c · M̂_ii`,
//! `M̂_ii` the nominal model's mass-matrix diagonal at one fixed reference pose
//! ([`LearnedConfig::offset_reference_q`]), evaluated once when the controller is built (at run
//! time the controller uses no analytic model). If `f` were exact, the acceleration error would
//! contract by `I − c·M⁻¹·diag(M̂)` per step, so `c` must keep `c·λ_max(M⁻¹·diag(M̂)) < 2` on the
//! poses the arm visits. The paper's one scalar `η` ([`OffsetScale::Scalar`], `η_i = c`) gives
//! every joint the same rate in torque per acceleration error, so the light wrists' errors
//! contract fastest and bound `c` by `2/λ_max(M⁻¹)`, while the heavy shoulder's contract slowest.
//!
//! The defaults were chosen on seed 1's trajectories, not on the benchmark's seed 0; the search
//! and its measurements are in `docs/record/tuning.md`, the rule in `docs/tuning.md`.
//!
//! # Threads
//! A control step is bound by one core's cache bandwidth and multiply-add units: it reads the
//! bank's weights three times (the sample's forward and backward passes, then the step fused
//! with the prediction's forward pass) and writes them once. [`LearnedConfig::net_threads`] spreads the nets
//! over more threads ([`nn::ParallelBank`]), each keeping its nets' weights in its own core's
//! cache; the nets are independent and each runs the same code on the same input, so every
//! number is bitwise the same. The benchmark runs its trajectories in parallel already and keeps one
//! thread per controller; more threads are for one arm's loop on free cores
//! (`idlearn run --net-threads 2`, bench `learned_step_net_threads2`).

use dynamics::{Data, Model, check_vector};
use nn::{Adam, AdamConfig, Bank, BankData, Normalizer, ParallelBank, SampleWindow, StepSize};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::backstepping::BacksteppingGains;
use crate::controller::{Controller, Reference, Telemetry};
use crate::error::ControllerError;
use crate::outer_loop::checked_reference_acceleration;

/// Whether the network learns online.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OnlineMode {
    /// The paper's scheme: SGD on the sliding window every step.
    Online,
    /// The offline model frozen (an ablation): only the offset `w` adapts.
    Frozen,
}

/// Which acceleration a step of the learned controller reads: where eq. 13 evaluates the
/// network ([`LearnedConfig::net_input`]), and what eq. 12 compares the measured acceleration
/// with ([`LearnedConfig::offset_target`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum AccelerationSignal {
    /// `qdd_ref`: the reference acceleration with the outer loop.
    Reference,
    /// `qdd_d`: the desired acceleration, as eqs. 12–13 write it.
    Desired,
}

/// `name`, `from_name`, `Display` and `FromStr` of a unit enum by the lower-case names the
/// command line, the Python bindings and the results files use.
macro_rules! named {
    ($ty:ident { $($variant:ident => $name:literal),+ $(,)? }, $expected:literal) => {
        impl $ty {
            /// The lower-case name the command line, the Python bindings and the results
            /// files use.
            pub fn name(self) -> &'static str {
                match self {
                    $($ty::$variant => $name,)+
                }
            }

            /// The variant called `name` (see its `name`).
            pub fn from_name(name: &str) -> Option<$ty> {
                [$($ty::$variant),+].into_iter().find(|v| v.name() == name)
            }
        }

        impl std::fmt::Display for $ty {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.name())
            }
        }

        impl std::str::FromStr for $ty {
            type Err = String;

            fn from_str(name: &str) -> Result<$ty, String> {
                $ty::from_name(name).ok_or_else(|| format!(concat!("`{}` is ", $expected), name))
            }
        }
    };
}

named!(AccelerationSignal { Reference => "reference", Desired => "desired" }, "neither `desired` nor `reference`");

/// How eq. 12's rate `η` is set per joint ([`LearnedConfig::offset_scale`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum OffsetScale {
    /// `η_i = c · M̂_ii`, the nominal inertia at the reference pose: `c` is dimensionless.
    Inertia,
    /// `η_i = c` for every joint, the paper's one scalar `η` (N·m·s²/rad per step).
    Scalar,
}

named!(OffsetScale { Inertia => "inertia", Scalar => "scalar" }, "neither `inertia` nor `scalar`");

/// The optimiser of the online steps of paper eq. 8 ([`LearnedConfig::online_optimizer`]); the
/// paper names Adam for the offline training (Table I) and no optimiser for the online one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum OnlineOptimizer {
    /// Plain SGD at `learning_rate`, with the Polyak cap of `polyak_c` (the default).
    Sgd,
    /// Adam (Kingma & Ba 2015; PyTorch's rule, `betas = (0.9, 0.999)`, `eps = 1e-8`) at
    /// `learning_rate`, its moments kept over the run; Table I's offline optimiser online.
    Adam,
}

named!(OnlineOptimizer { Sgd => "sgd", Adam => "adam" }, "neither `sgd` nor `adam`");

/// Which samples an online step's minibatch holds ([`LearnedConfig::online_batch`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum OnlineBatch {
    /// The newest sample and `draws` drawn from the window (the default).
    Draws,
    /// Every sample of the sliding window, each once (§III-C's window as one minibatch).
    Window,
}

named!(OnlineBatch { Draws => "draws", Window => "window" }, "neither `draws` nor `window`");

/// Parameters of the learned controller, with the documented defaults.
#[derive(Debug, Clone, PartialEq)]
pub struct LearnedConfig {
    /// Outer-loop gains of the reference acceleration; the backstepping gains.
    pub gains: BacksteppingGains,
    /// `c` in `η_i = c · M̂_ii(q_ref)` (dimensionless per step); default 0.15. With
    /// [`OffsetScale::Scalar`], `η_i = c` (N·m·s²/rad per step).
    pub offset_rate: f64,
    /// How `η` scales with the joint: by the nominal inertia (default) or not at all (the
    /// paper's one scalar).
    pub offset_scale: OffsetScale,
    /// Reference pose of the nominal mass-matrix diagonal that scales `η` (rad); default
    /// `[0, −π/2, π/2, −π/2, π/2, 0]` (upper arm up, forearm horizontal, away from singularities).
    pub offset_reference_q: Vec<f64>,
    /// Samples kept in the sliding window; default 200.
    pub window: usize,
    /// Samples drawn uniformly from the window, besides the newest, per SGD minibatch; default 0.
    /// The minibatch is the newest sample, then for each draw the window's sample (oldest
    /// first, the newest already in it) at `rng.random_range(0..window.len())`, with
    /// replacement, `rng` a `ChaCha8Rng::seed_from_u64(seed)` made with the controller.
    pub draws: usize,
    /// SGD steps per control step; default 1.
    pub sgd_steps: usize,
    /// SGD learning rate on the standardised torque loss; default 4e-3.
    pub learning_rate: f64,
    /// `c` of the stochastic Polyak cap on each net's online SGD rate,
    /// `min(learning_rate, L/(c‖∇L‖²))` ([`nn::StepSize`]), which keeps a step from overshooting
    /// its own sample; 0 for no cap (default 0.25).
    pub polyak_c: f64,
    /// The acceleration the network is evaluated at; default
    /// [`AccelerationSignal::Reference`].
    pub net_input: AccelerationSignal,
    /// The acceleration eq. 12 drives the measured one to; default
    /// [`AccelerationSignal::Reference`] (`qdd_ref`, so the outer loop acts through `w`);
    /// [`AccelerationSignal::Desired`] is eq. 12 as printed, `w ← w + η ⊙ (qdd_d − qdd_a)`.
    pub offset_target: AccelerationSignal,
    /// The optimiser of the online steps; default [`OnlineOptimizer::Sgd`].
    pub online_optimizer: OnlineOptimizer,
    /// Which samples each online step's minibatch holds; default [`OnlineBatch::Draws`].
    pub online_batch: OnlineBatch,
    /// Seed of the window draws (see [`LearnedConfig::draws`]).
    pub seed: u64,
    /// Threads the network bank runs on, the control loop's own included; default 1. The nets
    /// are independent, so more threads change no number ([`ParallelBank`]), but each extra
    /// thread keeps a core busy while it waits for the next step: use them for one arm's
    /// real-time loop on free cores, not when arms already run in parallel.
    pub net_threads: usize,
}

impl Default for LearnedConfig {
    fn default() -> LearnedConfig {
        use std::f64::consts::FRAC_PI_2;
        LearnedConfig {
            gains: BacksteppingGains::default(),
            offset_rate: 0.15,
            offset_scale: OffsetScale::Inertia,
            offset_reference_q: vec![0.0, -FRAC_PI_2, FRAC_PI_2, -FRAC_PI_2, FRAC_PI_2, 0.0],
            window: 200,
            draws: 0,
            sgd_steps: 1,
            learning_rate: 4e-3,
            polyak_c: 0.25,
            net_input: AccelerationSignal::Reference,
            offset_target: AccelerationSignal::Reference,
            online_optimizer: OnlineOptimizer::Sgd,
            online_batch: OnlineBatch::Draws,
            seed: 0,
            net_threads: 1,
        }
    }
}

impl LearnedConfig {
    /// Checks every parameter for a model of `nq` joints, as [`LearnedController::new`] does.
    pub fn validate(&self, nq: usize) -> Result<(), ControllerError> {
        self.gains.validate()?;
        let bounded = match self.offset_scale {
            OffsetScale::Inertia => self.offset_rate < 2.0,
            OffsetScale::Scalar => true,
        };
        if !(self.offset_rate.is_finite() && self.offset_rate >= 0.0 && bounded) {
            return Err(ControllerError::InvalidParameter {
                what: "offset_rate",
                value: self.offset_rate,
                reason: match self.offset_scale {
                    OffsetScale::Inertia => "0 <= c < 2 (the offset update diverges beyond)",
                    OffsetScale::Scalar => "finite and >= 0",
                },
            });
        }
        for (what, value, reason) in [
            ("learning_rate", self.learning_rate, "finite and >= 0"),
            ("polyak_c", self.polyak_c, "finite and >= 0 (0: no cap)"),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(ControllerError::InvalidParameter {
                    what,
                    value,
                    reason,
                });
            }
        }
        if self.net_threads == 0 {
            return Err(ControllerError::InvalidParameter {
                what: "net_threads",
                value: 0.0,
                reason: "at least 1 thread",
            });
        }
        if self.online_optimizer == OnlineOptimizer::Adam && self.polyak_c != 0.0 {
            return Err(ControllerError::InvalidParameter {
                what: "polyak_c",
                value: self.polyak_c,
                reason: "0 with online_optimizer = adam: the Polyak cap sizes SGD steps",
            });
        }
        if self.online_optimizer == OnlineOptimizer::Adam && self.net_threads != 1 {
            return Err(ControllerError::InvalidParameter {
                what: "net_threads",
                value: self.net_threads as f64,
                reason: "1 with online_optimizer = adam: Adam's moments are the whole bank's",
            });
        }
        if self.window == 0 {
            return Err(ControllerError::InvalidParameter {
                what: "window",
                value: 0.0,
                reason: "at least 1 sample",
            });
        }
        Ok(check_vector(
            "offset_reference_q",
            &self.offset_reference_q,
            nq,
        )?)
    }
}

/// The nets and their online optimiser: plain SGD on the bank's threads, or Adam on the bank
/// on this thread (its moments and bias correction are the whole bank's).
#[derive(Debug)]
enum Nets {
    Sgd(Box<ParallelBank>),
    Adam(Box<AdamNets>),
}

/// The bank under Adam: its weights, workspaces and moments.
#[derive(Debug)]
struct AdamNets {
    bank: Bank,
    data: BankData,
    adam: Adam,
}

impl Nets {
    fn config(&self) -> &nn::BankConfig {
        match self {
            Nets::Sgd(bank) => bank.config(),
            Nets::Adam(nets) => nets.bank.config(),
        }
    }
}

/// The network part: the bank with its workspaces and online optimiser, and the
/// online-learning state.
#[derive(Debug)]
struct Learner {
    bank: Nets,
    /// For each joint, the net predicting it.
    net_of_joint: Vec<Option<usize>>,
    input: Vec<f64>,
    target: Vec<f64>,
    output: Vec<f64>,
    window: SampleWindow,
    /// The minibatch of the newest sample (and its draws from the window).
    batch: SampleWindow,
}

/// Paper eqs. 7–13: network prediction plus offset, learning online; see the module docs.
#[derive(Debug)]
pub struct LearnedController {
    config: LearnedConfig,
    mode: OnlineMode,
    learner: Option<Learner>,
    rng: ChaCha8Rng,
    /// `η` per joint (N·m per rad/s²).
    eta: Vec<f64>,
    /// The offset `w` (N·m).
    offset: Vec<f64>,
    /// `f(q, qd, qdd_ref)` of the last step, zero for joints without a net (N·m).
    prediction: Vec<f64>,
    qdd_ref: Vec<f64>,
    /// What eq. 12 compares the measured acceleration with: `qdd_ref` or `qdd_d`.
    qdd_target: Vec<f64>,
    /// The state the last command was computed at: the input of the next training sample.
    q_last: Vec<f64>,
    qd_last: Vec<f64>,
    /// Whether a command is waiting for its outcome.
    pending: bool,
}

impl LearnedController {
    /// A controller with network `bank` (`None`: the offset alone, `f = 0`), learning online or
    /// not per `mode`. `nominal` is used once, for the mass-matrix diagonal that scales `η`.
    pub fn new(
        bank: Option<Bank>,
        nominal: &Model,
        mode: OnlineMode,
        config: LearnedConfig,
    ) -> Result<LearnedController, ControllerError> {
        let nq = nominal.nq();
        config.validate(nq)?;
        let mut data = Data::new(nominal);
        let mass = dynamics::crba(nominal, &mut data, &config.offset_reference_q)?;
        let eta = (0..nq)
            .map(|i| match config.offset_scale {
                OffsetScale::Inertia => config.offset_rate * mass[(i, i)],
                OffsetScale::Scalar => config.offset_rate,
            })
            .collect();
        let learner = bank
            .map(|bank| Learner::new(bank, nq, &config))
            .transpose()?;
        Ok(LearnedController {
            rng: ChaCha8Rng::seed_from_u64(config.seed),
            config,
            mode,
            learner,
            eta,
            offset: vec![0.0; nq],
            prediction: vec![0.0; nq],
            qdd_ref: vec![0.0; nq],
            qdd_target: vec![0.0; nq],
            q_last: vec![0.0; nq],
            qd_last: vec![0.0; nq],
            pending: false,
        })
    }

    /// The ablation "online from scratch" (paper §III: `f⁰(x; w⁰) = 0`): a bank of `like`'s shape
    /// and input standardisation whose last layers are zero and whose output mean is zero, so it
    /// predicts exactly zero torque, learning online from the first step. Hidden layers are
    /// random (seeded by `config.seed`).
    pub fn from_scratch(
        like: &Bank,
        nominal: &Model,
        config: LearnedConfig,
    ) -> Result<LearnedController, ControllerError> {
        let n = like.normalizer();
        let normalizer = Normalizer::new(
            n.input_mean().to_vec(),
            n.input_std().to_vec(),
            vec![0.0; n.n_outputs()],
            n.output_std().to_vec(),
        )?;
        let bank = Bank::zero_output(like.config(), normalizer, config.seed)?;
        LearnedController::new(Some(bank), nominal, OnlineMode::Online, config)
    }

    /// Checks that `bank` fits a model of `nq` joints (it reads and predicts only joints the model
    /// has, each predicted by one net), as [`LearnedController::new`] does; lets a caller reject
    /// a weights file when it is loaded rather than when the first controller is built.
    pub fn check_bank(bank: &Bank, nq: usize) -> Result<(), ControllerError> {
        net_of_joint(bank, nq).map(|_| ())
    }

    /// `η` per joint (N·m per rad/s²).
    pub fn eta(&self) -> &[f64] {
        &self.eta
    }

    /// The offset `w` (N·m).
    pub fn offset(&self) -> &[f64] {
        &self.offset
    }

    /// A copy of the network bank with its current weights, if the controller has one.
    pub fn bank(&self) -> Result<Option<Bank>, ControllerError> {
        let bank = self
            .learner
            .as_ref()
            .map(|l| match &l.bank {
                Nets::Sgd(bank) => bank.to_bank(),
                Nets::Adam(nets) => Ok(nets.bank.clone()),
            })
            .transpose()?;
        Ok(bank)
    }

    /// The configuration.
    pub fn config(&self) -> &LearnedConfig {
        &self.config
    }
}

/// Which net predicts each of the `nq` joints, checking that the bank reads and predicts only
/// joints of the model and predicts each joint at most once.
fn net_of_joint(bank: &Bank, nq: usize) -> Result<Vec<Option<usize>>, ControllerError> {
    let bank_config = bank.config();
    if bank_config.n_joints() > nq {
        return Err(ControllerError::BankMismatch {
            reason: format!(
                "the bank refers to joint {} of a {nq}-joint model",
                bank_config.n_joints() - 1
            ),
        });
    }
    let mut net_of_joint = vec![None; nq];
    for (k, &j) in bank_config.output_joints.iter().enumerate() {
        if net_of_joint[j].replace(k).is_some() {
            return Err(ControllerError::BankMismatch {
                reason: format!("two nets predict joint {j}"),
            });
        }
    }
    Ok(net_of_joint)
}

impl Learner {
    fn new(bank: Bank, nq: usize, config: &LearnedConfig) -> Result<Learner, ControllerError> {
        let net_of_joint = net_of_joint(&bank, nq)?;
        let (n_in, n_out) = (bank.n_inputs(), bank.n_nets());
        let batch = 1 + config.draws;
        let max_batch = match config.online_batch {
            OnlineBatch::Draws => batch,
            OnlineBatch::Window => config.window,
        };
        let nets = match config.online_optimizer {
            OnlineOptimizer::Sgd => Nets::Sgd(Box::new(ParallelBank::new(
                bank,
                max_batch,
                config.net_threads,
            )?)),
            OnlineOptimizer::Adam => Nets::Adam(Box::new(AdamNets {
                data: BankData::new(&bank, max_batch),
                adam: Adam::new(
                    AdamConfig {
                        lr: config.learning_rate,
                        ..AdamConfig::default()
                    },
                    bank.n_params(),
                ),
                bank,
            })),
        };
        Ok(Learner {
            bank: nets,
            net_of_joint,
            input: vec![0.0; n_in],
            target: vec![0.0; n_out],
            output: vec![0.0; n_out],
            window: SampleWindow::new(n_in, n_out, config.window),
            batch: SampleWindow::new(n_in, n_out, batch),
        })
    }

    /// `f(q, qd, qdd)` into `prediction` (zero where no net predicts the joint).
    fn predict(
        &mut self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        prediction: &mut [f64],
    ) -> Result<(), ControllerError> {
        self.bank
            .config()
            .assemble_input(q, qd, qdd, &mut self.input)?;
        match &mut self.bank {
            Nets::Sgd(bank) => bank.predict(&self.input, &mut self.output)?,
            Nets::Adam(nets) => {
                let AdamNets { bank, data, .. } = nets.as_mut();
                bank.predict(data, &self.input, &mut self.output)?
            }
        }
        for (p, net) in prediction.iter_mut().zip(&self.net_of_joint) {
            *p = net.map_or(0.0, |k| self.output[k]);
        }
        Ok(())
    }

    /// Paper eq. 8 online (§III-C): adds the sample `(q, qd, qdd_a) → tau_applied` to the
    /// window and queues the SGD steps on the minibatch of it and its draws from the window;
    /// the steps run in the next prediction ([`ParallelBank::predict`], down to `Mlp::step`),
    /// which so reads the updated weights, the paper's order.
    fn learn(
        &mut self,
        q: &[f64],
        qd: &[f64],
        qdd_measured: &[f64],
        tau_applied: &[f64],
        config: &LearnedConfig,
        rng: &mut ChaCha8Rng,
    ) -> Result<(), ControllerError> {
        let bank_config = self.bank.config();
        bank_config.assemble_input(q, qd, qdd_measured, &mut self.input)?;
        bank_config.assemble_target(tau_applied, &mut self.target)?;
        self.window.push(&self.input, &self.target)?;
        let minibatch = match config.online_batch {
            OnlineBatch::Window => &self.window,
            OnlineBatch::Draws => {
                self.batch.clear();
                self.batch.push(&self.input, &self.target)?;
                for _ in 0..config.draws {
                    let i = rng.random_range(0..self.window.len());
                    if let Some((x, y)) = self.window.iter().nth(i) {
                        self.batch.push(x, y)?;
                    }
                }
                &self.batch
            }
        };
        match &mut self.bank {
            Nets::Sgd(bank) => {
                let step = StepSize {
                    lr: config.learning_rate,
                    polyak_c: config.polyak_c,
                };
                bank.queue_step(minibatch, step, config.sgd_steps)?;
            }
            // the steps before the next prediction, as the queued SGD steps run
            Nets::Adam(nets) => {
                let AdamNets { bank, data, adam } = nets.as_mut();
                for _ in 0..config.sgd_steps {
                    bank.step(data, minibatch, adam)?;
                }
            }
        }
        Ok(())
    }
}

impl Controller for LearnedController {
    fn nq(&self) -> usize {
        self.offset.len()
    }

    fn torque(
        &mut self,
        q: &[f64],
        qd: &[f64],
        reference: &Reference<'_>,
        tau: &mut [f64],
    ) -> Result<(), ControllerError> {
        let gains = &self.config.gains;
        checked_reference_acceleration(gains, q, qd, reference, tau, &mut self.qdd_ref)?;
        match self.learner.as_mut() {
            Some(learner) => {
                let qdd = match self.config.net_input {
                    AccelerationSignal::Reference => &self.qdd_ref,
                    AccelerationSignal::Desired => reference.qdd,
                };
                learner.predict(q, qd, qdd, &mut self.prediction)?
            }
            None => self.prediction.fill(0.0),
        }
        // paper eq. 7, tau_total = f^k_iderr + tau_fb, in the form of eq. 13: the net's
        // prediction is the command, tau = f(q, qd, qdd_ref) + w
        for ((t, f), w) in tau.iter_mut().zip(&self.prediction).zip(&self.offset) {
            *t = f + w;
        }
        self.qdd_target
            .copy_from_slice(match self.config.offset_target {
                AccelerationSignal::Reference => &self.qdd_ref,
                AccelerationSignal::Desired => reference.qdd,
            });
        self.q_last.copy_from_slice(q);
        self.qd_last.copy_from_slice(qd);
        self.pending = true;
        Ok(())
    }

    fn observe(
        &mut self,
        qdd_measured: &[f64],
        tau_applied: &[f64],
    ) -> Result<(), ControllerError> {
        check_vector("qdd_measured", qdd_measured, self.nq())?;
        check_vector("tau_applied", tau_applied, self.nq())?;
        if !std::mem::replace(&mut self.pending, false) {
            return Ok(());
        }
        // paper eq. 12: w ← w + η (qdd_target − qdd_a), qdd_target = qdd_ref or qdd_d
        for (((w, eta), r), a) in self
            .offset
            .iter_mut()
            .zip(&self.eta)
            .zip(&self.qdd_target)
            .zip(qdd_measured)
        {
            *w += eta * (r - a);
        }
        if self.mode == OnlineMode::Online
            && let Some(learner) = self.learner.as_mut()
        {
            learner.learn(
                &self.q_last,
                &self.qd_last,
                qdd_measured,
                tau_applied,
                &self.config,
                &mut self.rng,
            )?;
        }
        Ok(())
    }

    fn telemetry(&self) -> Telemetry<'_> {
        Telemetry {
            qdd_reference: &self.qdd_ref,
            offset: Some(&self.offset),
            prediction: self.learner.as_ref().map(|_| self.prediction.as_slice()),
            payload_estimate: None,
        }
    }
}
