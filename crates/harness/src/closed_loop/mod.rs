//! The closed loop: a Rapier plant ([`sim::Plant`]) under one of the paper's controllers
//! ([`controllers`]) along a random quintic, with the case's payload schedule, friction and
//! damping.
//!
//! The loop's parts each have their file: the trajectory on the plant ([`episode`]), what a run
//! records ([`record`]) and scores ([`metrics`]), the controllers a user brings
//! ([`custom_controller`]) and the supervisor around any controller ([`supervisor`]).
//!
//! Every run is a pure function of `(case, controller, seed, trajectory index, options)`: the
//! trajectory's random stream is derived from `(seed, case id, trajectory index)` (the same
//! trajectory for every controller) and the learned controller's from
//! `(seed, case id, trajectory index, controller)`, so results are bit-identical whatever the
//! order or the thread runs execute in.

pub mod custom_controller;
pub mod episode;
pub mod metrics;
pub mod record;
pub mod supervisor;

use controllers::{
    Backstepping, ComputedTorquePid, Controller, LearnedConfig, LearnedController,
    MomentumObserver, OnlineMode, Quintic, SlotineLi, ToolPointSampler, TrajectorySampler,
};
use std::sync::Arc;

use dynamics::Model;
use rand_chacha::ChaCha8Rng;

use crate::closed_loop::custom_controller::{Checked, ControllerContext, CustomController};
use crate::closed_loop::episode::{Arm, Episode};
use crate::closed_loop::record::{PayloadTracking, RunRecord, StepLog};
use crate::closed_loop::supervisor::{Supervision, Supervisor, within};
use crate::error::HarnessError;
use crate::realism::{Realism, RealismSeeds};
use crate::recipe::case_spec::NamedCase;
use crate::recipe::controller_id::{ControllerId, ControllerKind};
use crate::recipe::params::ControllerParams;
use crate::recipe::path_check::AnyCheck;
use crate::recipe::robot::TrajectoryFamily;
use crate::recipe::run_options::RunOptions;
use crate::seed::{self, Stream};

/// What the loop hands a step visitor: the state a control step started from and its outcome.
pub(crate) struct StepView<'a> {
    /// The measured state at the start of the step (what the controller read).
    pub q_before: &'a [f64],
    pub qd_before: &'a [f64],
    /// The episode after the step: plant state, desired motion and tool positions at the new time.
    pub episode: &'a Episode,
    pub tau_command: &'a [f64],
    pub controller: &'a dyn Controller,
}

/// A run that an error stopped: the error and, where the run kept its signals and had started,
/// its record of the steps before the error (its metrics over those steps only).
#[derive(Debug, thiserror::Error)]
#[error("{error}")]
pub struct StoppedRun {
    /// What stopped the run.
    pub error: HarnessError,
    /// The steps before it, when the run kept its signals and took a step.
    pub partial: Option<Box<RunRecord>>,
    /// What the supervisor did before it, when the run had one.
    pub supervision: Option<Box<Supervision>>,
}

impl From<HarnessError> for StoppedRun {
    /// An error before the first step: nothing recorded.
    fn from(error: HarnessError) -> StoppedRun {
        StoppedRun {
            error,
            partial: None,
            supervision: None,
        }
    }
}

impl From<StoppedRun> for HarnessError {
    /// The error alone, for callers that keep nothing of a stopped run.
    fn from(stopped: StoppedRun) -> HarnessError {
        stopped.error
    }
}

/// Builds plants and controllers from one robot model and (optionally) a network bank, and
/// runs trajectories. Shared immutably between threads: every run builds its own plant and
/// controller.
#[derive(Debug, Clone)]
pub struct ClosedLoop {
    model: Model,
    /// The robot's URDF text, which another engine than Rapier loads.
    urdf: Option<Arc<str>>,
    bank: Option<nn::Bank>,
    options: RunOptions,
}

impl ClosedLoop {
    /// A harness on `model` (the URDF model without payload) without a network bank; checks
    /// the options.
    pub fn new(model: Model, options: RunOptions) -> Result<ClosedLoop, HarnessError> {
        Self::sampler(&model, &options)?;
        for params in std::iter::once(&options.params).chain(options.controller_params.values()) {
            params.validate(model.nq(), options.dt())?;
            LearnedConfig {
                net_threads: options.net_threads,
                offset_reference_q: options.offset_reference_q.clone(),
                ..params.learned_config()
            }
            .validate(model.nq())?;
        }
        options.realism.validate(model.name(), model.nq())?;
        if let Some(settings) = &options.supervisor {
            settings.validate()?;
        }
        if let Some(limit) = options.following_error_limit
            && (limit.is_nan() || limit <= 0.0)
        {
            return Err(HarnessError::InvalidParameter {
                name: "following_error_limit".to_owned(),
                message: format!("{limit} must be > 0"),
            });
        }
        options.check_period()?;
        Ok(ClosedLoop {
            model,
            urdf: None,
            bank: None,
            options,
        })
    }

    /// Gives the plant the robot's URDF text `urdf` (that of `model`), which a custom plant's
    /// engine loads ([`crate::PlantContext::urdf`]).
    pub fn with_urdf(mut self, urdf: &str) -> ClosedLoop {
        self.urdf = Some(Arc::from(urdf));
        self
    }

    /// Adds the network bank the learned controllers start from, checking that it fits the
    /// model.
    pub fn with_bank(mut self, bank: nn::Bank) -> Result<ClosedLoop, HarnessError> {
        LearnedController::check_bank(&bank, self.model.nq())?;
        self.bank = Some(bank);
        Ok(self)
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

    /// A quintic of the options' family drawn from `rng`.
    pub(crate) fn sample_trajectory(&self, mut rng: ChaCha8Rng) -> Result<Quintic, HarnessError> {
        Ok(Self::sampler(&self.model, &self.options)?.sample(&mut rng)?)
    }

    /// The sampler of `options`' trajectories on `model`.
    fn sampler(model: &Model, options: &RunOptions) -> Result<Sampler, HarnessError> {
        let check = options.path_test.check(model)?;
        Ok(match options.trajectory_family {
            TrajectoryFamily::JointBox => Sampler::JointBox(Box::new(
                TrajectorySampler::new(
                    check,
                    options.joint_box.clone(),
                    options.duration,
                    options.steps,
                )?
                .holding(&options.hold_joints)?,
            )),
            TrajectoryFamily::ToolPoints => Sampler::ToolPoints(Box::new(
                ToolPointSampler::new(
                    check,
                    options.joint_box.clone(),
                    options.tool_points.clone(),
                    options.duration,
                    options.steps,
                )?
                .holding(&options.hold_joints)?,
            )),
        })
    }

    /// The episode of trajectory `index` of `case` under `seed`: the plant at rest on its start.
    pub fn episode(
        &self,
        case: &NamedCase,
        seed: u64,
        index: u64,
    ) -> Result<Episode, HarnessError> {
        let trajectory = self.trajectory(case.id, seed, index)?;
        self.episode_on(case, seed, index, trajectory)
    }

    /// The episode of `trajectory` (trajectory `index` of `case` under `seed`) on the arm of
    /// the options' realism profile, drawn from the trajectory's streams.
    fn episode_on(
        &self,
        case: &NamedCase,
        seed: u64,
        index: u64,
        trajectory: Quintic,
    ) -> Result<Episode, HarnessError> {
        let steps = 0..trajectory.steps();
        let seeds = RealismSeeds {
            seed,
            case_id: case.id,
            trajectory: index,
        };
        self.episode_under(&self.options.realism, case, trajectory, steps, seeds)
    }

    /// The episode of a data collection's trajectory `index` of `case`: `trajectory` over
    /// `steps`, on the options' plant (Rapier's, or another engine's) with exact sensors and
    /// drives, as the paper collects in its simulator.
    pub(crate) fn collection_episode(
        &self,
        case: &NamedCase,
        trajectory: Quintic,
        steps: std::ops::Range<usize>,
        index: u64,
    ) -> Result<Episode, HarnessError> {
        let draws = RealismSeeds {
            seed: 0,
            case_id: case.id,
            trajectory: index,
        };
        self.episode_under(&Realism::ideal(), case, trajectory, steps, draws)
    }

    /// The episode of `trajectory` over `steps` on the options' plant under `realism`, its
    /// effects drawn from `seeds`' streams.
    fn episode_under(
        &self,
        realism: &Realism,
        case: &NamedCase,
        trajectory: Quintic,
        steps: std::ops::Range<usize>,
        seeds: RealismSeeds,
    ) -> Result<Episode, HarnessError> {
        let arm = Arm {
            realism,
            plant: &self.options.plant,
            urdf: self.urdf.as_deref(),
        };
        Episode::on_arm(
            &self.model,
            case,
            trajectory,
            self.options.substeps,
            steps,
            arm,
            seeds,
        )
    }

    /// The controllers' nominal model for `case`: the model carrying the case's controller
    /// payload.
    fn nominal(&self, case: &NamedCase) -> Result<Model, HarnessError> {
        let mut nominal = self.model.clone();
        nominal.set_payload(case.case.controller_payload())?;
        Ok(nominal)
    }

    /// The model-based controllers' model for `case`: the nominal model with the realism
    /// profile's nominal rotor inertia on its mass matrix diagonal, unless `params` leave it
    /// out (`model_armature = false`) or the profile gives none.
    fn engineered(
        &self,
        case: &NamedCase,
        params: &ControllerParams,
    ) -> Result<Model, HarnessError> {
        let mut model = self.nominal(case)?;
        let realism = &self.options.realism;
        if params.model_armature
            && let Some(armature) =
                realism
                    .model
                    .armature(self.model.name(), &realism.name, self.model.nq())?
        {
            model.set_armature(&armature)?;
        }
        Ok(model)
    }

    /// The controller `kind` for `case`, with its random stream for `(seed, case id, index)`.
    pub fn controller(
        &self,
        case: &NamedCase,
        kind: ControllerKind,
        seed: u64,
        index: u64,
    ) -> Result<Box<dyn Controller>, HarnessError> {
        // the learned controllers' nets learn what the URDF lacks; the others get the
        // engineer's model
        let params = self.options.params_of(kind);
        let nominal = if kind.needs_bank() || kind.has_offset() {
            self.nominal(case)?
        } else {
            self.engineered(case, params)?
        };
        let dt = self.options.duration / self.options.steps as f64;
        let bank = || {
            self.bank.clone().ok_or(HarnessError::NoBank {
                controller: kind.name(),
            })
        };
        let learned = || LearnedConfig {
            seed: seed::derive_seed(
                seed,
                Stream::OnlineLearning,
                &[case.id, index, kind.stream_index()],
            ),
            net_threads: self.options.net_threads,
            offset_reference_q: self.options.offset_reference_q.clone(),
            ..params.learned_config()
        };
        Ok(match kind {
            ControllerKind::Backstepping => Box::new(Backstepping::new(nominal, params.gains())?),
            ControllerKind::Pid => Box::new(ComputedTorquePid::new(
                nominal,
                params.gains(),
                params.ki,
                dt,
            )?),
            ControllerKind::Observer => Box::new(MomentumObserver::new(
                nominal,
                params.gains(),
                params.observer_gain,
                dt,
            )?),
            ControllerKind::Adaptive => {
                // every joint but the last (the UR5's wrist 3, which Table I gives no net
                // either): see `controllers::adaptive` for why the lightest joint cannot adapt
                let joints: Vec<usize> = (0..nominal.nq().saturating_sub(1)).collect();
                Box::new(
                    SlotineLi::new(nominal, params.gains(), params.adaptation_gains(), dt)?
                        .adapting_joints(&joints)?,
                )
            }
            ControllerKind::Learned => Box::new(LearnedController::new(
                Some(bank()?),
                &nominal,
                OnlineMode::Online,
                learned(),
            )?),
            ControllerKind::Frozen => Box::new(LearnedController::new(
                Some(bank()?),
                &nominal,
                OnlineMode::Frozen,
                learned(),
            )?),
            ControllerKind::Scratch => Box::new(LearnedController::from_scratch(
                &bank()?,
                &nominal,
                learned(),
            )?),
            ControllerKind::OffsetOnly => Box::new(LearnedController::new(
                None,
                &nominal,
                OnlineMode::Frozen,
                learned(),
            )?),
        })
    }

    /// Runs trajectory `index` of `case` under controller `kind`, keeping the per-step signals
    /// if `log` is set. A run that an error stops after it started (a divergence, a non-finite
    /// torque) keeps its record of the steps it completed in the [`StoppedRun`].
    pub fn run_trajectory(
        &self,
        case: &NamedCase,
        kind: ControllerKind,
        seed: u64,
        index: u64,
        log: bool,
    ) -> Result<RunRecord, StoppedRun> {
        self.run_with(case, &kind.into(), false, seed, index, log, || {
            self.controller(case, kind, seed, index)
        })
    }

    /// Runs trajectory `index` of `case` under the custom controller `custom` (on the robot
    /// named `robot`), as [`ClosedLoop::run_trajectory`] runs a built-in: its factory gets the
    /// run's [`ControllerContext`], and a failure of the controller (its factory's or a step's
    /// error, a torque that is not finite) stops the run with
    /// [`HarnessError::ControllerFailed`].
    pub fn run_custom(
        &self,
        case: &NamedCase,
        custom: &CustomController,
        robot: &str,
        seed: u64,
        index: u64,
        log: bool,
    ) -> Result<RunRecord, StoppedRun> {
        self.run_with(case, &custom.id, true, seed, index, log, || {
            let nominal = self.engineered(case, &self.options.params)?;
            custom.build(&ControllerContext {
                model: &nominal,
                case,
                robot,
                seed,
                trajectory: index,
                dt: self.options.dt(),
                params: &self.options.params,
            })
        })
    }

    /// One run of `id` (its steps watched by [`Checked`] if `checked`), the controller from
    /// `build` once the trajectory is drawn, under the options' supervisor if they have one.
    #[expect(
        clippy::too_many_arguments,
        reason = "the run's coordinates, passed through from the two public entries"
    )]
    fn run_with(
        &self,
        case: &NamedCase,
        id: &ControllerId,
        checked: bool,
        seed: u64,
        index: u64,
        log: bool,
        build: impl FnOnce() -> Result<Box<dyn Controller>, HarnessError>,
    ) -> Result<RunRecord, StoppedRun> {
        let trajectory = self.trajectory(case.id, seed, index)?;
        let (start, target) = (trajectory.start().to_vec(), trajectory.target().to_vec());
        let mut controller = build()?;
        let fallback = match &self.options.supervisor {
            Some(settings) => Some((
                settings,
                self.controller(case, settings.fallback, seed, index)?,
            )),
            None => None,
        };
        let steps = trajectory.steps();
        let nq = self.model.nq();
        let mut step_log = log.then(|| {
            let realism = &self.options.realism;
            StepLog::with_capacity(
                nq,
                trajectory.steps(),
                self.model.joint_names().map(str::to_owned).collect(),
                !(realism.sensors.is_exact() && realism.actuators.is_exact()),
            )
        });
        let mut saturated_steps = 0;
        let mut payload = PayloadWatch::default();
        let mut episode = self.episode_on(case, seed, index, trajectory)?;
        let mut visit = |view: &StepView<'_>| {
            if view.episode.state().any_saturated() {
                saturated_steps += 1;
            }
            payload.push(view);
            if let Some(l) = step_log.as_mut() {
                record(l, view);
            }
        };
        let (outcome, supervision) = match fallback {
            Some((settings, fallback)) => {
                // the model bound is backstepping's command at the supervised controller's
                // gains (a custom controller's: the shared ones)
                let bound = self.options.params_for(id);
                let mut supervisor = Supervisor::new(
                    controller.as_mut(),
                    fallback,
                    self.engineered(case, bound)?,
                    bound.gains(),
                    self.options.dt(),
                    settings,
                    log.then_some(steps),
                );
                let outcome = self.drive(&mut episode, &mut supervisor, checked, id, &mut visit);
                if let (Some(l), Some(mut steps)) = (step_log.as_mut(), supervisor.take_log()) {
                    // a step the plant refused has no row
                    steps.truncate(l.time.len());
                    l.supervisor = Some(steps);
                }
                (outcome, Some(supervisor.supervision()))
            }
            None => (
                self.drive(&mut episode, controller.as_mut(), checked, id, &mut visit),
                None,
            ),
        };
        if let Some(l) = step_log.as_mut() {
            l.payload_events = case
                .case
                .events
                .iter()
                .filter(|e| e.step < l.time.len())
                .map(|e| (e.step, e.payload.mass))
                .collect();
        }
        let record = RunRecord {
            case: case.case.name.clone(),
            case_id: case.id,
            controller: id.clone(),
            seed,
            trajectory: index,
            start,
            target,
            metrics: episode.metrics(),
            saturated_steps,
            payload_estimate: payload.finish(),
            supervision,
            log: step_log,
        };
        match outcome {
            Ok(()) => Ok(record),
            Err(error) => Err(StoppedRun {
                error,
                partial: record.log.is_some().then(|| Box::new(record)),
                supervision: supervision.map(Box::new),
            }),
        }
    }

    /// [`ClosedLoop::simulate`] of `controller`, watched by [`Checked`] as controller `id` if
    /// `checked`.
    fn drive(
        &self,
        episode: &mut Episode,
        controller: &mut dyn Controller,
        checked: bool,
        id: &ControllerId,
        visit: &mut impl FnMut(&StepView<'_>),
    ) -> Result<(), HarnessError> {
        if checked {
            let mut watched = Checked::new(controller);
            self.simulate(episode, &mut watched, visit)
                .map_err(|e| watched.error(id, e))
        } else {
            self.simulate(episode, controller, visit)
        }
    }

    /// The loop itself: for each control step of the episode, asks the controller for a
    /// torque, steps the episode, reports the outcome to the controller and to `visit`, and,
    /// when the options turn the arm's own stops on, stops the run where the arm would make a
    /// protective stop ([`HarnessError::ProtectiveStop`]).
    pub(crate) fn simulate(
        &self,
        episode: &mut Episode,
        controller: &mut dyn Controller,
        mut visit: impl FnMut(&StepView<'_>),
    ) -> Result<(), HarnessError> {
        let nq = self.model.nq();
        let (mut q, mut qd, mut tau) = (vec![0.0; nq], vec![0.0; nq], vec![0.0; nq]);
        while !episode.is_finished() {
            let measured = episode.measured();
            q.copy_from_slice(measured.q);
            qd.copy_from_slice(measured.qd);
            controller.torque(&q, &qd, &episode.reference(), &mut tau)?;
            episode.step(&tau)?;
            let measured = episode.measured();
            controller.observe(measured.qdd, measured.tau_applied)?;
            visit(&StepView {
                q_before: &q,
                qd_before: &qd,
                episode,
                tau_command: &tau,
                controller: &*controller,
            });
            if self.options.protective_stops {
                self.check_protective_stop(episode)?;
            }
        }
        Ok(())
    }

    /// The protective stop the arm makes after the last step of `episode`, if any: a joint
    /// faster than its rated speed (the URDF's velocity limit), then a joint position error
    /// `|q − q_d|` beyond the robot file's following-error limit, each on the plant's true
    /// state (what the arm's own safety system reads), the first joint first.
    fn check_protective_stop(&self, episode: &Episode) -> Result<(), HarnessError> {
        let state = episode.state();
        let step = episode.steps_taken() - 1;
        let names = || self.model.joint_names();
        for ((qd, body), joint) in state.qd.iter().zip(self.model.bodies()).zip(names()) {
            if !within(qd.abs(), body.limits.velocity) {
                return Err(HarnessError::ProtectiveStop {
                    step,
                    joint: joint.to_owned(),
                    reason: format!(
                        "speed {:.4} beyond its rated {}",
                        qd.abs(),
                        body.limits.velocity
                    ),
                });
            }
        }
        if let Some(limit) = self.options.following_error_limit {
            let desired = episode.reference().q;
            for ((q, q_d), joint) in state.q.iter().zip(desired).zip(names()) {
                let error = (q_d - q).abs();
                if !within(error, limit) {
                    return Err(HarnessError::ProtectiveStop {
                        step,
                        joint: joint.to_owned(),
                        reason: format!("following error {error:.4} beyond its limit {limit}"),
                    });
                }
            }
        }
        Ok(())
    }
}

/// The sampler of a run's family.
enum Sampler {
    JointBox(Box<TrajectorySampler<AnyCheck>>),
    ToolPoints(Box<ToolPointSampler<AnyCheck>>),
}

impl Sampler {
    fn sample(&mut self, rng: &mut ChaCha8Rng) -> Result<Quintic, controllers::ControllerError> {
        match self {
            Sampler::JointBox(s) => s.sample(rng),
            Sampler::ToolPoints(s) => s.sample(rng),
        }
    }
}

fn record(l: &mut StepLog, v: &StepView<'_>) {
    let nq = l.nq;
    let s = v.episode.state();
    let telemetry = v.controller.telemetry();
    let reference = v.episode.reference();
    l.time.push(s.time);
    l.q.extend_from_slice(s.q.as_slice());
    l.qd.extend_from_slice(s.qd.as_slice());
    l.qdd.extend_from_slice(s.qdd.as_slice());
    l.q_desired.extend_from_slice(reference.q);
    l.qd_desired.extend_from_slice(reference.qd);
    l.qdd_desired.extend_from_slice(reference.qdd);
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
    if let Some(estimate) = telemetry.payload_estimate {
        l.payload_estimate.extend_from_slice(estimate);
    }
    l.p_desired.extend_from_slice(v.episode.p_desired());
    l.p_actual.extend_from_slice(&v.episode.p_actual());
    l.payload_mass.push(v.episode.payload_mass());
    if let Some(m) = l.measured.as_mut() {
        let read = v.episode.measured();
        m.q.extend_from_slice(read.q);
        m.qd.extend_from_slice(read.qd);
        m.qdd.extend_from_slice(read.qdd);
        m.tau_applied.extend_from_slice(read.tau_applied);
    }
    debug_assert_eq!(l.q.len(), l.time.len() * nq);
}

/// Follows an adaptive controller's payload mass estimate against the mass the plant carries.
#[derive(Default)]
struct PayloadWatch {
    /// The last estimate and carried mass.
    last: Option<(f64, f64)>,
    /// The time after the last step whose estimate was off by more than the tolerance.
    settled_from: f64,
}

impl PayloadWatch {
    fn push(&mut self, view: &StepView<'_>) {
        let Some(estimate) = view.controller.telemetry().payload_estimate else {
            return;
        };
        let carried = view.episode.payload_mass();
        self.last = Some((estimate[0], carried));
        if !PayloadTracking::within_tolerance(estimate[0], carried) {
            self.settled_from = view.episode.state().time;
        }
    }

    fn finish(self) -> Option<PayloadTracking> {
        let (final_mass, carried_mass) = self.last?;
        let settled_after = PayloadTracking::within_tolerance(final_mass, carried_mass)
            .then_some(self.settled_from);
        Some(PayloadTracking {
            final_mass,
            carried_mass,
            settled_after,
        })
    }
}
