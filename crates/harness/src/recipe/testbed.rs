//! What a run request resolves to ([`Testbed`]: the robot, its closed loop, the weights and
//! the cases), and a single run with its optional MCAP log.

use std::path::Path;

use crate::closed_loop::record::RunRecord;
use crate::closed_loop::{ClosedLoop, StoppedRun};
use crate::error::HarnessError;
use crate::mcap_log::{self, RunMetadata, RunStatus};
use crate::recipe::assets::Assets;
use crate::recipe::case_spec::{CaseSpec, NamedCase};
use crate::recipe::controller_id::ControllerKind;
use crate::recipe::preset::Preset;
use crate::recipe::robot::Robot;
use crate::recipe::run_options::RunOptions;

/// The assets, the robot, the [`ClosedLoop`] with its options and, when a learned controller
/// is to run, the network bank; the cases and the preset of the request it was resolved from
/// ([`crate::RunRequest::resolve`]).
#[derive(Debug, Clone)]
pub struct Testbed {
    assets: Assets,
    robot: Robot,
    harness: ClosedLoop,
    weights_sha256: Option<String>,
    cases: Vec<NamedCase>,
    preset: Option<Preset>,
}

/// Where a run's MCAP log goes, and what stops writing it early.
#[derive(Clone, Copy)]
pub struct LogTo<'a> {
    /// The log file (written as `<path>.part`, renamed once finished).
    pub path: &'a Path,
    /// Polled between logged steps; `true` finishes the log as `interrupted`.
    pub stop: &'a (dyn Fn() -> bool + Sync),
}

/// One run, and how its MCAP log ended when one was written.
#[derive(Debug, Clone)]
pub struct LoggedRun {
    /// The run.
    pub record: RunRecord,
    /// How the log ended, when one was asked for.
    pub log_status: Option<RunStatus>,
}

impl Testbed {
    /// `robot` (loaded from `assets`, which also give the cases) under `options` (usually
    /// [`Robot::run_options`]); the network bank (`weights`, or the robot's shipped model) is
    /// loaded when one of `kinds` needs it.
    pub fn new(
        assets: Assets,
        robot: Robot,
        options: RunOptions,
        kinds: &[ControllerKind],
        weights: Option<&Path>,
    ) -> Result<Testbed, HarnessError> {
        let harness = ClosedLoop::new(robot.model.clone(), options)?.with_urdf(&robot.urdf);
        let (harness, weights_sha256) = if kinds.iter().any(|k| k.needs_bank()) {
            let file = robot.weights(weights)?;
            let in_file = |source: HarnessError| HarnessError::Weights {
                origin: file.origin.clone(),
                source: Box::new(source),
            };
            let bank = nn::Bank::from_safetensors(&file.bytes).map_err(|e| in_file(e.into()))?;
            (
                harness.with_bank(bank).map_err(in_file)?,
                Some(file.sha256()),
            )
        } else {
            (harness, None)
        };
        Ok(Testbed {
            assets,
            robot,
            harness,
            weights_sha256,
            cases: Vec::new(),
            preset: None,
        })
    }

    /// This testbed with the cases `specs` name, resolved in its assets and fitted to its
    /// robot; a case named twice (by name) is kept once.
    pub fn with_cases(mut self, specs: &[CaseSpec]) -> Result<Testbed, HarnessError> {
        let mut cases: Vec<NamedCase> = Vec::with_capacity(specs.len());
        for spec in specs {
            let case = self.case(spec)?;
            if !cases.iter().any(|c| c.case.name == case.case.name) {
                cases.push(case);
            }
        }
        self.cases = cases;
        Ok(self)
    }

    /// This testbed, resolved under `preset`.
    pub(crate) fn with_preset(mut self, preset: Option<Preset>) -> Testbed {
        self.preset = preset;
        self
    }

    /// The cases of the request it was resolved from, in its order.
    pub fn cases(&self) -> &[NamedCase] {
        &self.cases
    }

    /// The preset of the request, if it named one.
    pub fn preset(&self) -> Option<&Preset> {
        self.preset.as_ref()
    }

    /// Where the robot, cases and weights came from.
    pub fn assets(&self) -> &Assets {
        &self.assets
    }

    /// The robot model and its URDF.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// The closed loop.
    pub fn closed_loop(&self) -> &ClosedLoop {
        &self.harness
    }

    /// SHA-256 of the weights the learned controllers start from, when loaded.
    pub fn weights_sha256(&self) -> Option<&str> {
        self.weights_sha256.as_deref()
    }

    /// The case `spec` names, from the assets, fitted to the robot ([`Robot::fit_case`]) and
    /// its events to the control period ([`crate::Case::on_steps`]).
    pub fn case(&self, spec: &CaseSpec) -> Result<NamedCase, HarnessError> {
        let mut case = self.assets.case_on(spec, &self.robot)?;
        case.case = case.case.on_steps(self.harness.options().steps)?;
        Ok(case)
    }

    /// The data collection of `options` on the robot ([`ClosedLoop::collect`]); the dataset's
    /// metadata also names the robot and its net joints, which `python -m idlearn.training`
    /// builds the nets from.
    pub fn collect(
        &self,
        options: &crate::procedures::collect::CollectOptions,
    ) -> Result<crate::procedures::dataset::Dataset, HarnessError> {
        let mut dataset = self.harness.collect(options)?;
        let joints = |j: &[usize]| j.iter().map(usize::to_string).collect::<Vec<_>>().join(",");
        for (key, value) in [
            ("robot", self.robot.name().to_owned()),
            ("net_joints", joints(&self.robot.file.net_joints)),
        ] {
            dataset.metadata.insert(key.to_owned(), value);
        }
        Ok(dataset)
    }

    /// Runs trajectory `trajectory` of `case` under `kind`, keeping the per-step signals if
    /// `signals` is set, and writes its MCAP log if `log` asks for one (the path is checked
    /// before the run). A run that an error stops after it started still leaves its log, of
    /// the steps before the error and marked failed with the error's message; the error then
    /// names the log. The same call backs `idlearn run` and `idlearn.run_case`.
    pub fn run(
        &self,
        case: &NamedCase,
        kind: ControllerKind,
        seed: u64,
        trajectory: u64,
        signals: bool,
        log: Option<LogTo<'_>>,
    ) -> Result<LoggedRun, HarnessError> {
        if let Some(log) = &log {
            crate::output::prepare_file(log.path)?;
        }
        let outcome =
            self.harness
                .run_trajectory(case, kind, seed, trajectory, signals || log.is_some());
        let record = match outcome {
            Ok(record) => record,
            Err(StoppedRun { error, partial, .. }) => {
                let error = in_run(case, kind, trajectory, error);
                return match (partial, log) {
                    (Some(partial), Some(log)) => {
                        let ended =
                            self.write_log(log.path, case, &partial, log.stop, Some(&error))?;
                        Err(HarnessError::Logged {
                            log: log.path.to_owned(),
                            ended,
                            source: Box::new(error),
                        })
                    }
                    _ => Err(error),
                };
            }
        };
        let log_status = match log {
            Some(log) => Some(self.write_log(log.path, case, &record, log.stop, None)?),
            None => None,
        };
        Ok(LoggedRun { record, log_status })
    }

    /// Writes the MCAP log of `record` (a run of `case` kept with its signals) to `path`; a
    /// run that `failure` stopped early gets a log marked failed with its message, without the
    /// finished run's tracking error.
    pub fn write_log(
        &self,
        path: &Path,
        case: &NamedCase,
        record: &RunRecord,
        stop: &dyn Fn() -> bool,
        failure: Option<&HarnessError>,
    ) -> Result<RunStatus, HarnessError> {
        let model = &self.robot.model;
        let names: Vec<&str> = model.joint_names().collect();
        let limits: Vec<f64> = model.bodies().iter().map(|b| b.limits.effort).collect();
        let robot = mcap_log::Robot {
            urdf: &self.robot.urdf,
            joint_names: &names,
            effort_limits: &limits,
        };
        let metadata = self.run_metadata(case, record, failure.is_none());
        let end = failure.map_or(RunStatus::Complete, |e| RunStatus::Failed(e.to_string()));
        Ok(mcap_log::write_run_log(
            path, &metadata, robot, record, stop, end,
        )?)
    }

    /// The `idlearn.run` metadata record of a run, with its RMS tool error if it `finished`.
    fn run_metadata(&self, case: &NamedCase, record: &RunRecord, finished: bool) -> RunMetadata {
        let options = self.harness.options();
        let rms = finished.then(|| {
            (
                "rms_tool_error_m",
                record.metrics.rms_tool_error.to_string(),
            )
        });
        let mut extra: std::collections::BTreeMap<String, String> = [
            ("case_description", case.case.description.clone()),
            ("case_file", case.origin.clone()),
            ("case_id", record.case_id.to_string()),
            ("trajectory", record.trajectory.to_string()),
            ("steps", options.steps.to_string()),
            ("duration_s", options.duration.to_string()),
            ("dt_s", options.dt().to_string()),
            ("friction_model", case.case.friction_model.name().to_owned()),
            ("robot", self.robot.name().to_owned()),
            ("robot_file", self.robot.file_origin.clone()),
            ("hold_joints", format!("{:?}", options.hold_joints)),
        ]
        .into_iter()
        .chain(rms)
        .chain((!options.realism.is_ideal()).then(|| ("realism", options.realism.name.clone())))
        .map(|(k, v)| (k.to_owned(), v))
        .collect();
        extra.extend(options.params_for(&record.controller).to_strings());
        RunMetadata {
            case: record.case.clone(),
            controller: record.controller.name().to_owned(),
            seed: record.seed,
            weights_sha256: self.weights_sha256.clone(),
            extra,
        }
    }
}

/// `error` with the run it happened in.
pub(crate) fn in_run(
    case: &NamedCase,
    kind: impl std::fmt::Display,
    trajectory: u64,
    error: HarnessError,
) -> HarnessError {
    HarnessError::InRun {
        run: format!(
            "case `{}` ({}), controller {kind}, trajectory {trajectory}",
            case.case.name, case.origin
        ),
        source: Box::new(error),
    }
}
