//! The Table III benchmark: a plan (cases × controllers × trajectories under one seed), run in
//! parallel over the trajectories, and its [`Report`]. `idlearn bench` and `idlearn.bench()`
//! both call [`Bench::run`], so they give the same report, byte for byte.

mod paper;
mod part;
mod render;
mod report;
pub mod statistics;
pub mod summary;

use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

use rayon::prelude::*;

use crate::closed_loop::StoppedRun;
use crate::closed_loop::custom_controller::{ControllerFactory, CustomController};
use crate::closed_loop::record::RunRecord;
use crate::error::HarnessError;
use crate::recipe::case_spec::NamedCase;
use crate::recipe::controller_id::{ControllerId, ControllerKind};
use crate::recipe::request::RunRequest;
use crate::recipe::testbed::{Testbed, in_run};

pub use paper::{PaperRow, paper_row};
pub use part::Part;
pub use report::{
    BenchStatus, CaseReport, ControllerReport, Report, ReportSummary, RunOutcome, RunRow,
    STATISTIC, SupervisionSummary,
};

/// What to run on a request's testbed: every case of the request × controller × trajectory
/// `0..trajectories` under `seed`.
#[derive(Debug, Clone, PartialEq)]
pub struct BenchPlan {
    /// The built-in controllers, in table order (the custom ones of
    /// [`Bench::with_controller`] follow them).
    pub controllers: Vec<ControllerKind>,
    /// Trajectories per case.
    pub trajectories: u64,
    /// Master seed; every trajectory's and every learner's random stream derives from it.
    pub seed: u64,
}

impl Default for BenchPlan {
    /// The paper's: backstepping and learned, 50 trajectories, seed 0 (on the request's cases,
    /// Table II's five unless it names others).
    fn default() -> BenchPlan {
        BenchPlan {
            controllers: vec![ControllerKind::Backstepping, ControllerKind::Learned],
            trajectories: 50,
            seed: 0,
        }
    }
}

/// How to run a plan: threads, logs, and the hooks a front end watches it by.
pub struct Execution<'a> {
    /// Worker threads; 0 is one per core.
    pub threads: usize,
    /// A folder for a full MCAP log of every run, `<case>-<controller>-<trajectory>.mcap`.
    pub mcap_dir: Option<&'a Path>,
    /// Polled between runs and between logged steps; `true` stops the benchmark early (the
    /// runs in flight finish, open logs are finished) and the report is `interrupted`.
    pub stop: &'a (dyn Fn() -> bool + Sync),
    /// Called once per finished run.
    pub progress: &'a (dyn Fn() + Sync),
    /// Run only this part of the plan ([`Part`]; [`Report::merge`] joins the parts' reports),
    /// or the whole plan.
    pub part: Option<Part>,
}

impl Default for Execution<'_> {
    fn default() -> Self {
        Execution {
            threads: 0,
            mcap_dir: None,
            stop: &|| false,
            progress: &|| {},
            part: None,
        }
    }
}

/// A plan ready to run: its cases resolved, the robot and (if needed) the weights loaded, and
/// the custom controllers added to it.
#[derive(Debug, Clone)]
pub struct Bench {
    testbed: Testbed,
    plan: BenchPlan,
    custom: Vec<CustomController>,
}

/// One run of the plan: indices into the case and controller lists, and the trajectory.
#[derive(Debug, Clone, Copy)]
struct Task {
    case: usize,
    controller: usize,
    trajectory: u64,
}

impl Bench {
    /// The plan on the testbed `request` resolves ([`RunRequest::resolve`]: its cases, a case
    /// named twice once, and the weights when a learned controller is planned). The plan may
    /// name no controller when [`Bench::with_controller`] adds one before the run.
    pub fn new(request: &RunRequest, plan: BenchPlan) -> Result<Bench, HarnessError> {
        if request.cases.as_ref().is_some_and(Vec::is_empty) {
            return Err(HarnessError::EmptyPlan { what: "case" });
        }
        let plan = Bench::checked(plan)?;
        let testbed = request.resolve(&plan.controllers)?;
        Bench::on(testbed, plan)
    }

    /// The plan on `testbed` (its cases; the weights loaded if a learned controller is planned).
    pub fn on(testbed: Testbed, plan: BenchPlan) -> Result<Bench, HarnessError> {
        if testbed.cases().is_empty() {
            return Err(HarnessError::EmptyPlan { what: "case" });
        }
        Ok(Bench {
            testbed,
            plan: Bench::checked(plan)?,
            custom: Vec::new(),
        })
    }

    /// `plan` with its controllers deduplicated (the first of each kept, in order); a plan of
    /// no trajectory is refused.
    fn checked(mut plan: BenchPlan) -> Result<BenchPlan, HarnessError> {
        if plan.trajectories == 0 {
            return Err(HarnessError::EmptyPlan { what: "trajectory" });
        }
        let mut controllers = Vec::with_capacity(plan.controllers.len());
        for kind in plan.controllers {
            if !controllers.contains(&kind) {
                controllers.push(kind);
            }
        }
        plan.controllers = controllers;
        Ok(plan)
    }

    /// Adds the custom controller `name` to the plan, after the built-ins and the custom ones
    /// added before: every case × trajectory runs it too, each run on a controller that
    /// `factory` builds from the run's [`crate::closed_loop::custom_controller::ControllerContext`]. Its runs, statistics
    /// (paired with backstepping's when backstepping is planned) and logs are a built-in's,
    /// under `name`, which must be a valid custom name ([`ControllerId::custom`]) not added
    /// before.
    pub fn with_controller(
        mut self,
        name: &str,
        factory: ControllerFactory,
    ) -> Result<Bench, HarnessError> {
        let custom = CustomController::new(name, factory)?;
        if self.custom.iter().any(|c| c.id == custom.id) {
            return Err(HarnessError::InvalidControllerName {
                name: name.to_owned(),
                reason: "another custom controller of the benchmark has it",
            });
        }
        self.custom.push(custom);
        Ok(self)
    }

    /// The plan (controllers deduplicated); the custom controllers are [`Bench::controllers`]'.
    pub fn plan(&self) -> &BenchPlan {
        &self.plan
    }

    /// Every controller of the benchmark in table order: the plan's built-ins, then the custom
    /// ones in the order they were added.
    pub fn controllers(&self) -> Vec<ControllerId> {
        self.plan
            .controllers
            .iter()
            .map(|&k| ControllerId::from(k))
            .chain(self.custom.iter().map(|c| c.id.clone()))
            .collect()
    }

    /// The resolved cases (deduplicated by name).
    pub fn cases(&self) -> &[NamedCase] {
        self.testbed.cases()
    }

    /// The robot, closed loop and weights.
    pub fn testbed(&self) -> &Testbed {
        &self.testbed
    }

    /// Number of runs.
    pub fn runs(&self) -> usize {
        self.tasks().len()
    }

    fn tasks(&self) -> Vec<Task> {
        let (controllers, trajectories) = (self.controllers().len(), self.plan.trajectories);
        (0..self.cases().len())
            .flat_map(|case| {
                (0..controllers).flat_map(move |controller| {
                    (0..trajectories).map(move |trajectory| Task {
                        case,
                        controller,
                        trajectory,
                    })
                })
            })
            .collect()
    }

    /// Runs every task in parallel and gathers the report. A run that diverges, or whose
    /// custom controller fails, is a row with its error; any other error stops the benchmark
    /// and is returned (the first in plan order, so the message does not depend on
    /// scheduling).
    pub fn run(&self, execution: &Execution<'_>) -> Result<Report, HarnessError> {
        let controllers = self.controllers();
        if controllers.is_empty() {
            return Err(HarnessError::EmptyPlan { what: "controller" });
        }
        if let Some(dir) = execution.mcap_dir {
            crate::output::prepare_dir(dir)?;
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(execution.threads)
            .build()?;
        let tasks: Vec<Task> = self
            .tasks()
            .into_iter()
            .enumerate()
            .filter(|(n, _)| execution.part.is_none_or(|part| part.holds(*n)))
            .map(|(_, task)| task)
            .collect();
        let failed = AtomicBool::new(false);
        let outcomes: Vec<Option<Result<RunRow, HarnessError>>> = pool.install(|| {
            tasks
                .par_iter()
                .map(|task| {
                    if (execution.stop)() || failed.load(Ordering::Relaxed) {
                        return None;
                    }
                    let result = self.run_task(*task, &controllers, execution);
                    if result.is_err() {
                        failed.store(true, Ordering::Relaxed);
                    }
                    (execution.progress)();
                    Some(result)
                })
                .collect()
        });
        let mut runs = Vec::with_capacity(outcomes.len());
        for outcome in outcomes.into_iter().flatten() {
            runs.push(outcome?);
        }
        let options = self.testbed.closed_loop().options();
        let summary = ReportSummary {
            status: if runs.len() == tasks.len() {
                BenchStatus::Complete
            } else {
                BenchStatus::Interrupted
            },
            runs_planned: tasks.len(),
            runs_completed: runs.len(),
            seed: self.plan.seed,
            trajectories: self.plan.trajectories,
            idlearn_version: env!("CARGO_PKG_VERSION").to_owned(),
            robot: self.testbed.robot().name().to_owned(),
            joint_names: self
                .testbed
                .robot()
                .model
                .joint_names()
                .map(str::to_owned)
                .collect(),
            hold_joints: options.hold_joints.clone(),
            weights_sha256: self.testbed.weights_sha256().map(str::to_owned),
            parameters: options.params.clone(),
            // those of the plan's controllers
            controller_parameters: options
                .controller_params
                .iter()
                .filter(|(kind, _)| controllers.contains(&ControllerId::BuiltIn(**kind)))
                .map(|(kind, params)| (*kind, params.clone()))
                .collect(),
            realism: Some(options.realism.clone()).filter(|r| !r.is_ideal()),
            statistic: STATISTIC.to_owned(),
            part: execution.part,
            plant: Some(options.plant.name().to_owned()).filter(|_| !options.plant.is_rapier()),
            protective_stops: options.protective_stops,
            following_error_limit: options
                .following_error_limit
                .filter(|_| options.protective_stops),
            supervisor: options.supervisor.clone(),
            cases: self
                .cases()
                .iter()
                .map(|c| {
                    report::case_report(
                        &c.case.name,
                        &c.case.description,
                        c.case.friction_model.name(),
                        &controllers,
                        &runs,
                        self.testbed.robot().model.nq(),
                    )
                })
                .collect(),
        };
        Ok(Report { runs, summary })
    }

    fn run_task(
        &self,
        task: Task,
        controllers: &[ControllerId],
        execution: &Execution<'_>,
    ) -> Result<RunRow, HarnessError> {
        let case = &self.cases()[task.case];
        let name = &case.case.name;
        let seed = self.plan.seed;
        let id = &controllers[task.controller];
        let in_task = |e| in_run(case, id, task.trajectory, e);
        let write_log =
            |record: &RunRecord, failure: Option<&HarnessError>| match execution.mcap_dir {
                Some(dir) => {
                    let path = dir.join(format!("{name}-{id}-{:03}.mcap", task.trajectory));
                    self.testbed
                        .write_log(&path, case, record, execution.stop, failure)
                        .map(drop)
                        .map_err(in_task)
                }
                None => Ok(()),
            };
        let harness = self.testbed.closed_loop();
        let log = execution.mcap_dir.is_some();
        let outcome = match id {
            ControllerId::BuiltIn(kind) => {
                harness.run_trajectory(case, *kind, seed, task.trajectory, log)
            }
            ControllerId::Custom(_) => {
                let custom = &self.custom[task.controller - self.plan.controllers.len()];
                let robot = self.testbed.robot().name();
                harness.run_custom(case, custom, robot, seed, task.trajectory, log)
            }
        };
        match outcome {
            Ok(record) => {
                write_log(&record, None)?;
                Ok(RunRow::of(&record))
            }
            // a controller that loses the arm, or an arm that stops, is a result of the
            // benchmark, not a failure of it, and so is a custom controller or another engine
            // that fails its own run (the others go on); the log holds the steps before the end
            Err(StoppedRun {
                error,
                partial,
                supervision,
            }) => {
                let status = if error.is_divergence() {
                    RunOutcome::Diverged
                } else if error.is_protective_stop() {
                    RunOutcome::ProtectiveStop
                } else if error.is_run_failure() {
                    RunOutcome::Failed
                } else {
                    return Err(in_task(error));
                };
                if let Some(partial) = partial {
                    write_log(&partial, Some(&error))?;
                }
                let row = RunRow::stopped(
                    status,
                    name,
                    case.id,
                    id.clone(),
                    task.trajectory,
                    seed,
                    error.to_string(),
                );
                Ok(RunRow {
                    supervision: supervision.map(|s| *s),
                    ..row
                })
            }
        }
    }
}
