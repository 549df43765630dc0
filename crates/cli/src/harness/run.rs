//! One closed-loop trajectory: plant, controller, payload schedule and metrics.

use std::fmt;
use std::path::Path;
use std::str::FromStr;

use controllers::seed::{self, Stream};
use controllers::{
    Backstepping, BacksteppingGains, Case, Controller, JointBox, LearnedConfig, LearnedController,
    OnlineMode, Quintic, Reference, TrackingAccumulator, TrackingMetrics, TrajectorySampler,
    WorkspaceCheck, WorkspaceMargins,
};
use dynamics::{Data, Model};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use sim::{Plant, PlantConfig};

use super::HarnessError;

/// Which controller (or ablation) drives a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ControllerKind {
    /// Paper eq. 14 on the nominal model.
    Backstepping,
    /// Paper eqs. 7–13: the shipped offline model, updated online, plus the offset `w`.
    Learned,
    /// Ablation: the shipped offline model frozen (no online update), offset `w` still on.
    Frozen,
    /// Ablation: online learning from scratch, `f⁰ = 0` (paper §III), plus the offset.
    Scratch,
    /// Ablation: no network at all, the offset `w` alone (paper eqs. 12–13 with `f = 0`).
    OffsetOnly,
}

impl ControllerKind {
    /// Every kind, in table order.
    pub const ALL: [ControllerKind; 5] = [
        ControllerKind::Backstepping,
        ControllerKind::Learned,
        ControllerKind::Frozen,
        ControllerKind::Scratch,
        ControllerKind::OffsetOnly,
    ];

    /// The name used on the command line and in result files.
    pub fn name(self) -> &'static str {
        match self {
            ControllerKind::Backstepping => "backstepping",
            ControllerKind::Learned => "learned",
            ControllerKind::Frozen => "frozen",
            ControllerKind::Scratch => "scratch",
            ControllerKind::OffsetOnly => "offset-only",
        }
    }

    /// Whether this kind needs the shipped network bank.
    pub fn needs_bank(self) -> bool {
        matches!(
            self,
            ControllerKind::Learned | ControllerKind::Frozen | ControllerKind::Scratch
        )
    }

    fn index(self) -> u64 {
        match self {
            ControllerKind::Backstepping => 0,
            ControllerKind::Learned => 1,
            ControllerKind::Frozen => 2,
            ControllerKind::Scratch => 3,
            ControllerKind::OffsetOnly => 4,
        }
    }
}

impl fmt::Display for ControllerKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for ControllerKind {
    type Err = HarnessError;

    fn from_str(s: &str) -> Result<ControllerKind, HarnessError> {
        ControllerKind::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| HarnessError::UnknownController {
                name: s.to_owned(),
                expected: ControllerKind::ALL.map(ControllerKind::name).join(", "),
            })
    }
}

/// Settings shared by every run of a benchmark.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Trajectory duration (s); the paper's 5 s by default.
    pub duration: f64,
    /// Control steps per trajectory; the paper's 1540 by default.
    pub steps: usize,
    /// Plant substeps per control step (see [`sim::PlantConfig::substeps`]).
    pub substeps: usize,
    /// Backstepping gains, also the learned controller's outer loop.
    pub gains: BacksteppingGains,
    /// Learned-controller parameters (its outer-loop gains are replaced by [`RunOptions::gains`]).
    pub learned: LearnedConfig,
    /// Joint box start and target points are drawn from.
    pub joint_box: JointBox,
    /// Singularity and workspace margins of the trajectories.
    pub margins: WorkspaceMargins,
}

impl Default for RunOptions {
    fn default() -> RunOptions {
        RunOptions {
            duration: controllers::trajectory::PAPER_DURATION,
            steps: controllers::trajectory::PAPER_STEPS,
            substeps: PlantConfig::default().substeps,
            gains: BacksteppingGains::default(),
            learned: LearnedConfig::default(),
            joint_box: JointBox::default(),
            margins: WorkspaceMargins::default(),
        }
    }
}

/// Per-step signals of one run, row-major `steps × nq` (or `steps × 3`) arrays.
///
/// Row `k` is control step `k` and its outcome: the state *after* the step (`time = (k+1)·dt`,
/// `q`, `qd`, `p_actual`) next to the desired motion at that same time (`q_desired`, ...,
/// `p_desired`); the acceleration measured over the step; the command of step `k`, what the
/// plant applied and whether it saturated; and the controller's internals of step `k`, which it
/// computed from the state and desired motion of row `k − 1` (the initial state for `k = 0`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StepLog {
    /// Joints per row.
    pub nq: usize,
    /// Joint names, in column order.
    pub joint_names: Vec<String>,
    /// Time after the step (s).
    pub time: Vec<f64>,
    /// Joint positions after the step (rad).
    pub q: Vec<f64>,
    /// Joint velocities after the step (rad/s).
    pub qd: Vec<f64>,
    /// Acceleration measured over the step, finite difference of `qd` (rad/s²).
    pub qdd: Vec<f64>,
    /// Desired positions at `time` (rad).
    pub q_desired: Vec<f64>,
    /// Desired velocities at `time` (rad/s).
    pub qd_desired: Vec<f64>,
    /// Desired accelerations at `time` (rad/s²).
    pub qdd_desired: Vec<f64>,
    /// The controller's reference acceleration of step `k` (rad/s²).
    pub qdd_reference: Vec<f64>,
    /// Torque command of step `k` (N·m).
    pub tau_command: Vec<f64>,
    /// Torque the plant applied, the command clamped to the effort limits (N·m).
    pub tau_applied: Vec<f64>,
    /// Whether each joint's command was clamped.
    pub saturated: Vec<bool>,
    /// The learned controller's offset `w` (N·m); zeros for backstepping.
    pub offset: Vec<f64>,
    /// The network's prediction `f(q, qd, qdd_ref)` (N·m); zeros where there is none.
    pub prediction: Vec<f64>,
    /// `FK(q_desired)`, tool origin in the world (m), `steps × 3`.
    pub p_desired: Vec<f64>,
    /// The plant's tool origin in the world (m), `steps × 3`.
    pub p_actual: Vec<f64>,
    /// `(step, payload mass in kg)` for each payload change the plant received.
    pub payload_events: Vec<(usize, f64)>,
}

impl StepLog {
    fn with_capacity(nq: usize, steps: usize, joint_names: Vec<String>) -> StepLog {
        let joint = || Vec::with_capacity(steps * nq);
        let point = || Vec::with_capacity(steps * 3);
        StepLog {
            nq,
            joint_names,
            time: Vec::with_capacity(steps),
            q: joint(),
            qd: joint(),
            qdd: joint(),
            q_desired: joint(),
            qd_desired: joint(),
            qdd_desired: joint(),
            qdd_reference: joint(),
            tau_command: joint(),
            tau_applied: joint(),
            saturated: Vec::with_capacity(steps * nq),
            offset: joint(),
            prediction: joint(),
            p_desired: point(),
            p_actual: point(),
            payload_events: Vec::new(),
        }
    }

    /// Number of rows.
    pub fn steps(&self) -> usize {
        self.time.len()
    }
}

/// The result of one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// The case's name.
    pub case: String,
    /// The case id the seeds were derived with.
    pub case_id: u64,
    /// The controller.
    pub controller: ControllerKind,
    /// The master seed.
    pub seed: u64,
    /// Trajectory index within the case.
    pub trajectory: u64,
    /// Start configuration (rad).
    pub start: Vec<f64>,
    /// Target configuration (rad).
    pub target: Vec<f64>,
    /// Table III metrics.
    pub metrics: TrackingMetrics,
    /// Steps on which at least one joint saturated.
    pub saturated_steps: usize,
    /// Per-step signals, when asked for.
    pub log: Option<StepLog>,
}

/// What the loop hands a step visitor: the state a control step started from and its outcome.
pub(crate) struct StepView<'a> {
    /// State at the start of the step.
    pub q_before: &'a [f64],
    pub qd_before: &'a [f64],
    /// Plant state after the step.
    pub state: &'a sim::State,
    pub reference_after: &'a Reference<'a>,
    pub p_desired: &'a [f64; 3],
    pub p_actual: &'a [f64; 3],
    pub tau_command: &'a [f64],
    pub controller: &'a dyn Controller,
}

/// Builds plants and controllers from one UR5 model and (optionally) the shipped network bank,
/// and runs trajectories. Shared immutably between threads: every run builds its own plant and
/// controller.
#[derive(Debug, Clone)]
pub struct Harness {
    model: Model,
    bank: Option<nn::Bank>,
    options: RunOptions,
}

impl Harness {
    /// A harness on `model` (the URDF model without payload) without a network bank.
    pub fn new(model: Model, options: RunOptions) -> Result<Harness, HarnessError> {
        // validate the trajectory settings once
        WorkspaceCheck::new(&model, options.margins.clone())?;
        Quintic::new(&[0.0], &[0.0], options.duration, options.steps)?;
        options.gains.validate()?;
        options.learned.validate(model.nq())?;
        Ok(Harness {
            model,
            bank: None,
            options,
        })
    }

    /// The harness on the repository's UR5 URDF, with the shipped weights if they exist.
    pub fn from_assets(options: RunOptions) -> Result<Harness, HarnessError> {
        let harness = Harness::new(super::load_model(super::default_urdf_path())?, options)?;
        let weights = super::default_weights_path();
        if weights.exists() {
            harness.with_bank_file(weights)
        } else {
            Ok(harness)
        }
    }

    /// Adds the network bank the learned controllers start from.
    pub fn with_bank(mut self, bank: nn::Bank) -> Harness {
        self.bank = Some(bank);
        self
    }

    /// Adds the network bank stored in a safetensors file, checking that it fits the model.
    pub fn with_bank_file(self, path: impl AsRef<Path>) -> Result<Harness, HarnessError> {
        let bank = nn::Bank::load(path.as_ref())?;
        LearnedController::check_bank(&bank, self.model.nq())?;
        Ok(self.with_bank(bank))
    }

    /// The plant's model (no payload).
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The network bank, if loaded.
    pub fn bank(&self) -> Option<&nn::Bank> {
        self.bank.as_ref()
    }

    /// The options.
    pub fn options(&self) -> &RunOptions {
        &self.options
    }

    /// The quintic of trajectory `index` of case `case_id` under `seed` (the same for every
    /// controller).
    pub fn trajectory(&self, case_id: u64, seed: u64, index: u64) -> Result<Quintic, HarnessError> {
        self.sample_trajectory(seed::rng(seed, Stream::Trajectory, &[case_id, index]))
    }

    /// A quintic drawn with the harness's box and margins from `rng`.
    pub(crate) fn sample_trajectory(&self, mut rng: ChaCha8Rng) -> Result<Quintic, HarnessError> {
        let mut sampler = TrajectorySampler::new(
            WorkspaceCheck::new(&self.model, self.options.margins.clone())?,
            self.options.joint_box.clone(),
            self.options.duration,
            self.options.steps,
        )?;
        Ok(sampler.sample(&mut rng)?)
    }

    /// The controller `kind` for `case`, with its random stream for `(seed, case_id, index)`.
    pub fn controller(
        &self,
        case: &Case,
        kind: ControllerKind,
        case_id: u64,
        seed: u64,
        index: u64,
    ) -> Result<Box<dyn Controller>, HarnessError> {
        let mut nominal = self.model.clone();
        nominal.set_payload(case.controller_payload())?;
        if kind == ControllerKind::Backstepping {
            return Ok(Box::new(Backstepping::new(nominal, self.options.gains)?));
        }
        let config = LearnedConfig {
            gains: self.options.gains,
            seed: seed::derive_seed(
                seed,
                Stream::OnlineLearning,
                &[case_id, index, kind.index()],
            ),
            ..self.options.learned.clone()
        };
        let bank = || {
            self.bank.clone().ok_or(HarnessError::NoBank {
                controller: kind.name(),
            })
        };
        let controller = match kind {
            ControllerKind::Learned => {
                LearnedController::new(Some(bank()?), &nominal, OnlineMode::Online, config)?
            }
            ControllerKind::Frozen => {
                LearnedController::new(Some(bank()?), &nominal, OnlineMode::Frozen, config)?
            }
            ControllerKind::Scratch => LearnedController::from_scratch(&bank()?, &nominal, config)?,
            ControllerKind::OffsetOnly | ControllerKind::Backstepping => {
                LearnedController::new(None, &nominal, OnlineMode::Frozen, config)?
            }
        };
        Ok(Box::new(controller))
    }

    /// Runs trajectory `index` of `case` (seeds derived with `case_id`) under controller `kind`,
    /// keeping the per-step signals if `log` is set.
    pub fn run_trajectory(
        &self,
        case: &Case,
        case_id: u64,
        kind: ControllerKind,
        seed: u64,
        index: u64,
        log: bool,
    ) -> Result<RunRecord, HarnessError> {
        let trajectory = self.trajectory(case_id, seed, index)?;
        let mut controller = self.controller(case, kind, case_id, seed, index)?;
        let nq = self.model.nq();
        let mut step_log = log.then(|| {
            StepLog::with_capacity(
                nq,
                trajectory.steps(),
                self.model.joint_names().map(str::to_owned).collect(),
            )
        });
        let mut saturated_steps = 0;
        let metrics = self.simulate(case, &trajectory, controller.as_mut(), |view| {
            if view.state.any_saturated() {
                saturated_steps += 1;
            }
            if let Some(l) = step_log.as_mut() {
                record(l, view);
            }
        })?;
        if let Some(l) = step_log.as_mut() {
            l.payload_events = case
                .events
                .iter()
                .filter(|e| e.step < trajectory.steps())
                .map(|e| (e.step, e.payload.mass))
                .collect();
        }
        Ok(RunRecord {
            case: case.name.clone(),
            case_id,
            controller: kind,
            seed,
            trajectory: index,
            start: trajectory.start().to_vec(),
            target: trajectory.target().to_vec(),
            metrics,
            saturated_steps,
            log: step_log,
        })
    }

    /// The loop itself: builds the plant for `case`, starts it at rest on the trajectory, and
    /// for each control step applies the case's payload event, asks the controller for a
    /// torque, steps the plant, reports the outcome to the controller and to `visit`.
    pub(crate) fn simulate(
        &self,
        case: &Case,
        trajectory: &Quintic,
        controller: &mut dyn Controller,
        mut visit: impl FnMut(&StepView<'_>),
    ) -> Result<TrackingMetrics, HarnessError> {
        let nq = self.model.nq();
        case.check_nq(nq)?;
        let mut plant = Plant::new(
            &self.model,
            PlantConfig {
                dt: trajectory.dt(),
                substeps: self.options.substeps,
                friction: Some(case.friction.clone()),
                damping: Some(case.damping.clone()),
                ..PlantConfig::default()
            },
        )?;
        plant.set_payload(&case.payload_at(0).to_payload())?;
        let zeros = vec![0.0; nq];
        plant.reset(trajectory.start(), &zeros)?;

        let mut fk = Data::new(&self.model);
        let (mut q_d, mut qd_d, mut qdd_d) = (vec![0.0; nq], vec![0.0; nq], vec![0.0; nq]);
        let (mut q, mut qd, mut tau) = (vec![0.0; nq], vec![0.0; nq], vec![0.0; nq]);
        let mut metrics = TrackingAccumulator::new();
        trajectory.sample(0.0, &mut q_d, &mut qd_d, &mut qdd_d)?;
        for k in 0..trajectory.steps() {
            if k > 0
                && let Some(event) = case.event_at(k)
            {
                plant.set_payload(&event.payload.to_payload())?;
            }
            q.copy_from_slice(plant.state().q.as_slice());
            qd.copy_from_slice(plant.state().qd.as_slice());
            let reference = Reference {
                q: &q_d,
                qd: &qd_d,
                qdd: &qdd_d,
            };
            controller.torque(&q, &qd, &reference, &mut tau)?;
            let state = plant.step(&tau)?;
            controller.observe(state.qdd.as_slice(), state.tau_applied.as_slice())?;

            trajectory.sample(
                trajectory.time_of_step(k + 1),
                &mut q_d,
                &mut qd_d,
                &mut qdd_d,
            )?;
            dynamics::forward_kinematics(&self.model, &mut fk, &q_d)?;
            let p_desired: [f64; 3] = fk.world_from_tool.translation.vector.into();
            let p_actual: [f64; 3] = state.world_from_tool.translation.vector.into();
            metrics.push(&p_desired, &p_actual, &q_d, state.q.as_slice());
            visit(&StepView {
                q_before: &q,
                qd_before: &qd,
                state,
                reference_after: &Reference {
                    q: &q_d,
                    qd: &qd_d,
                    qdd: &qdd_d,
                },
                p_desired: &p_desired,
                p_actual: &p_actual,
                tau_command: &tau,
                controller: &*controller,
            });
        }
        Ok(metrics.finish())
    }
}

fn record(l: &mut StepLog, v: &StepView<'_>) {
    let nq = l.nq;
    let s = v.state;
    let telemetry = v.controller.telemetry();
    l.time.push(s.time);
    l.q.extend_from_slice(s.q.as_slice());
    l.qd.extend_from_slice(s.qd.as_slice());
    l.qdd.extend_from_slice(s.qdd.as_slice());
    l.q_desired.extend_from_slice(v.reference_after.q);
    l.qd_desired.extend_from_slice(v.reference_after.qd);
    l.qdd_desired.extend_from_slice(v.reference_after.qdd);
    l.qdd_reference.extend_from_slice(telemetry.qdd_reference);
    l.tau_command.extend_from_slice(v.tau_command);
    l.tau_applied.extend_from_slice(s.tau_applied.as_slice());
    l.saturated.extend_from_slice(&s.saturated);
    match telemetry.offset {
        Some(w) => l.offset.extend_from_slice(w),
        None => l.offset.extend(std::iter::repeat_n(0.0, nq)),
    }
    match telemetry.prediction {
        Some(f) => l.prediction.extend_from_slice(f),
        None => l.prediction.extend(std::iter::repeat_n(0.0, nq)),
    }
    l.p_desired.extend_from_slice(v.p_desired);
    l.p_actual.extend_from_slice(v.p_actual);
    debug_assert_eq!(l.q.len(), l.time.len() * nq);
}
