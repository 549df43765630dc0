//! The benchmark's result: one row per run and the statistics per case and controller
//! (Table III), serialisable as the result files write them.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::bench::paper::{PaperRow, paper_row};
use crate::bench::statistics::{Wilcoxon, wilcoxon};
use crate::bench::summary::{Summary, improvement_percent};
use crate::closed_loop::record::{PayloadTracking, RunRecord};
use crate::closed_loop::supervisor::{Bound, Supervision, SupervisorSettings};
use crate::error::HarnessError;
use crate::output::{pretty_json, write_atomic};
use crate::recipe::controller_id::{ControllerId, ControllerKind};
use crate::recipe::params::ControllerParams;

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RunOutcome {
    /// Every step ran.
    Ok,
    /// The plant's state blew up, or the controller's torque became non-finite, before the end.
    Diverged,
    /// A custom controller failed (its error, or a torque that is not finite): the run says
    /// nothing of the controller's tracking.
    Failed,
    /// The arm made a protective stop (a joint beyond its rated speed or its following-error
    /// limit, [`crate::RunOptions::protective_stops`]) and the run ended there.
    ProtectiveStop,
}

impl RunOutcome {
    /// `ok`, `diverged`, `failed` or `protective_stop`, as the result files write it.
    pub fn name(self) -> &'static str {
        match self {
            RunOutcome::Ok => "ok",
            RunOutcome::Diverged => "diverged",
            RunOutcome::Failed => "failed",
            RunOutcome::ProtectiveStop => "protective_stop",
        }
    }
}

/// One row of `runs.csv` / `runs.json`: one trajectory under one controller.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRow {
    /// Case name.
    pub case: String,
    /// Case id the seeds derive from.
    pub case_id: u64,
    /// Controller.
    pub controller: ControllerId,
    /// Trajectory index within the case.
    pub trajectory: u64,
    /// Master seed.
    pub seed: u64,
    /// `ok`, `diverged`, `failed` or `protective_stop`; the metrics of a run that did not
    /// finish are NaN (`null` in JSON) and it is left out of the statistics, which count it
    /// separately.
    pub status: RunOutcome,
    /// What happened, for a run that did not finish.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// RMS over time of the tool position error (m): the Table III quantity.
    pub rms_tool_error: f64,
    /// Tool position error at the last step (m).
    pub final_tool_error: f64,
    /// Largest tool position error (m).
    pub max_tool_error: f64,
    /// RMS over time of the joint position error norm (rad).
    pub rms_joint_error: f64,
    /// RMS over time of each joint's position error (rad), in the joint order of
    /// [`ReportSummary::joint_names`]; empty for a diverged run.
    pub rms_joint_errors: Vec<f64>,
    /// Steps with at least one joint at its effort limit.
    pub saturated_steps: usize,
    /// Start configuration (rad); JSON only.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub start: Vec<f64>,
    /// Target configuration (rad); JSON only.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub target: Vec<f64>,
    /// An adaptive controller's payload estimate at the end and when it settled; JSON only.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub payload_estimate: Option<PayloadTracking>,
    /// What the supervisor did, when the benchmark had one (its trips, first trip step,
    /// fallback steps and bounds are also `runs.csv` columns).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub supervision: Option<Supervision>,
}

impl RunRow {
    /// The row of a finished run.
    pub fn of(record: &RunRecord) -> RunRow {
        RunRow {
            case: record.case.clone(),
            case_id: record.case_id,
            controller: record.controller.clone(),
            trajectory: record.trajectory,
            seed: record.seed,
            status: RunOutcome::Ok,
            error: None,
            rms_tool_error: record.metrics.rms_tool_error,
            final_tool_error: record.metrics.final_tool_error,
            max_tool_error: record.metrics.max_tool_error,
            rms_joint_error: record.metrics.rms_joint_error,
            rms_joint_errors: record.metrics.rms_joint_errors.clone(),
            saturated_steps: record.saturated_steps,
            start: record.start.clone(),
            target: record.target.clone(),
            payload_estimate: record.payload_estimate,
            supervision: record.supervision,
        }
    }

    /// The row of a run that diverged: `message` says where.
    pub fn diverged(
        case: &str,
        case_id: u64,
        controller: ControllerId,
        trajectory: u64,
        seed: u64,
        message: String,
    ) -> RunRow {
        RunRow::stopped(
            RunOutcome::Diverged,
            case,
            case_id,
            controller,
            trajectory,
            seed,
            message,
        )
    }

    /// The row of a run whose custom controller failed: `message` says at which step and why.
    pub fn failed(
        case: &str,
        case_id: u64,
        controller: ControllerId,
        trajectory: u64,
        seed: u64,
        message: String,
    ) -> RunRow {
        RunRow::stopped(
            RunOutcome::Failed,
            case,
            case_id,
            controller,
            trajectory,
            seed,
            message,
        )
    }

    /// The row of a run that `status` (not `ok`) ended before its end: `message` says where.
    pub fn stopped(
        status: RunOutcome,
        case: &str,
        case_id: u64,
        controller: ControllerId,
        trajectory: u64,
        seed: u64,
        message: String,
    ) -> RunRow {
        RunRow {
            case: case.to_owned(),
            case_id,
            controller,
            trajectory,
            seed,
            status,
            error: Some(message),
            rms_tool_error: f64::NAN,
            final_tool_error: f64::NAN,
            max_tool_error: f64::NAN,
            rms_joint_error: f64::NAN,
            rms_joint_errors: Vec::new(),
            saturated_steps: 0,
            start: Vec::new(),
            target: Vec::new(),
            payload_estimate: None,
            supervision: None,
        }
    }

    fn ok(&self) -> bool {
        self.status == RunOutcome::Ok
    }
}

/// Statistics of one controller on one case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ControllerReport {
    /// Controller.
    pub controller: ControllerId,
    /// Runs completed, diverged and failed ones included.
    pub runs: usize,
    /// Runs that diverged (left out of the statistics).
    pub diverged: usize,
    /// Runs whose custom controller failed (left out of the statistics).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub failed: usize,
    /// Runs that ended in a protective stop (left out of the statistics).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub protective_stops: usize,
    /// The Table III statistic: RMS tool position error (m) over the trajectories.
    pub rms_tool_error: Option<Summary>,
    /// Final tool position error (m).
    pub final_tool_error: Option<Summary>,
    /// Joint-space RMS error (rad).
    pub rms_joint_error: Option<Summary>,
    /// Each joint's RMS error (rad), in the joint order of [`ReportSummary::joint_names`].
    pub rms_joint_errors: Vec<Summary>,
    /// Runs with at least one saturated step.
    pub runs_with_saturation: usize,
    /// `(1 − this/backstepping)·100` on the mean RMS tool error, when backstepping ran too.
    pub improvement_percent: Option<f64>,
    /// This controller against backstepping on the same trajectories, when backstepping ran
    /// too.
    pub against_backstepping: Option<Paired>,
    /// How an adaptive controller's payload mass estimate ended, over its finished runs.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub payload_estimate: Option<PayloadSummary>,
    /// What the supervisor did over the runs, when the benchmark had one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub supervision: Option<SupervisionSummary>,
}

/// The supervisor's interventions over the runs of one controller on one case (every run,
/// those that did not finish included).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct SupervisionSummary {
    /// Runs in which a bound tripped.
    pub runs_tripped: usize,
    /// Trips over every run.
    pub trips: usize,
    /// Steps whose command was not the controller's own, over every run.
    pub fallback_steps: usize,
    /// Steps supervised over every run (the share in fallback is `fallback_steps / steps`).
    pub steps: usize,
    /// Runs in which the slew limit tripped.
    pub slew: usize,
    /// Runs in which the model bound tripped.
    pub model: usize,
    /// Runs in which the tracking bound tripped.
    pub tracking: usize,
}

/// An adaptive controller's payload mass estimates over the trajectories of a case.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PayloadSummary {
    /// Runs that ended within [`PayloadTracking::TOLERANCE`] of the carried mass.
    pub matched: usize,
    /// Finished runs with an estimate.
    pub runs: usize,
    /// The final estimates (kg).
    pub final_mass: Summary,
    /// When the matched runs settled for good (s).
    pub settled_after: Option<Summary>,
}

/// A paired comparison of one controller's RMS tool errors with backstepping's, trajectory by
/// trajectory (the runs where neither diverged).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Paired {
    /// Trajectories both finished.
    pub n: usize,
    /// Of those, the ones where this controller's error is lower.
    pub wins: usize,
    /// The two-sided Wilcoxon signed-rank test of the differences; `None` when all are zero.
    pub wilcoxon: Option<Wilcoxon>,
}

/// One case of the table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CaseReport {
    /// Case name.
    pub case: String,
    /// Its one-line description.
    pub description: String,
    /// How its friction acts (`coulomb` or `paper`).
    pub friction_model: String,
    /// One entry per controller, in the plan's order.
    pub controllers: Vec<ControllerReport>,
    /// The paper's figures, for cases 1 to 5.
    pub paper: Option<PaperRow>,
}

/// Whether every planned run finished.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BenchStatus {
    /// Every run finished.
    Complete,
    /// The benchmark was stopped early (the statistics cover the runs that finished).
    Interrupted,
}

/// The statistics and settings of a benchmark: `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReportSummary {
    /// `complete` or `interrupted`.
    pub status: BenchStatus,
    /// Runs the benchmark set out to do.
    pub runs_planned: usize,
    /// Runs that finished.
    pub runs_completed: usize,
    /// Master seed.
    pub seed: u64,
    /// Trajectories per case.
    pub trajectories: u64,
    /// idlearn version.
    pub idlearn_version: String,
    /// The robot's name (its robot file's `name`).
    pub robot: String,
    /// Joint names, the order of every per-joint figure.
    pub joint_names: Vec<String>,
    /// Joints the trajectories hold at their start angle.
    pub hold_joints: Vec<usize>,
    /// SHA-256 of the weights the learned controllers started from.
    pub weights_sha256: Option<String>,
    /// The controller parameters of the runs (`offset_scale` written only when it is not the
    /// default, [`ControllerParams::summary_table`]).
    #[serde(serialize_with = "summary_parameters")]
    pub parameters: ControllerParams,
    /// The parameters of each controller with its own (a profile's `[params.observer]`), in
    /// `parameters`' form; absent when none has.
    #[serde(
        default,
        skip_serializing_if = "BTreeMap::is_empty",
        serialize_with = "summary_controller_parameters"
    )]
    pub controller_parameters: BTreeMap<ControllerKind, ControllerParams>,
    /// The realism profile the runs met, absent for the ideal arm (the plant is the model,
    /// exact sensors and drives).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub realism: Option<crate::realism::Realism>,
    /// The plant's engine when it is not Rapier's (`pybullet`); absent for the Rapier plant.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plant: Option<String>,
    /// Whether the runs ended where the arm would make a protective stop; absent when not.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub protective_stops: bool,
    /// The arm's following-error limit (rad), when the protective stops had one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub following_error_limit: Option<f64>,
    /// The supervisor's settings, when the runs had one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub supervisor: Option<SupervisorSettings>,
    /// What the statistics are.
    pub statistic: String,
    /// The part of a split plan these runs are ([`super::Part`]), absent for a whole plan.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub part: Option<super::Part>,
    /// One entry per case, in the plan's order.
    pub cases: Vec<CaseReport>,
}

/// A benchmark's result: every run's row, in plan order, and the statistics.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Report {
    /// One row per run that finished (diverged ones included), in plan order.
    pub runs: Vec<RunRow>,
    /// The statistics and settings.
    pub summary: ReportSummary,
}

/// What the statistics are, as `summary.json` states it.
pub const STATISTIC: &str = "per trajectory: RMS over time of |p_desired - p_actual| at the tool (m); per case: mean, sample std and variance (n - 1)";

fn summary_parameters<S: serde::Serializer>(
    params: &ControllerParams,
    serializer: S,
) -> Result<S::Ok, S::Error> {
    params.summary_table().serialize(serializer)
}

fn summary_controller_parameters<S: serde::Serializer>(
    params: &BTreeMap<ControllerKind, ControllerParams>,
    serializer: S,
) -> Result<S::Ok, S::Error> {
    serializer.collect_map(params.iter().map(|(k, p)| (k, p.summary_table())))
}

fn is_zero(n: &usize) -> bool {
    *n == 0
}

/// Summaries of `rows` (any order) for each of `kinds` on the case `name` (described by
/// `description`, its friction acting as `friction_model`), with `nq` joints.
pub(crate) fn case_report(
    name: &str,
    description: &str,
    friction_model: &str,
    kinds: &[ControllerId],
    rows: &[RunRow],
    nq: usize,
) -> CaseReport {
    let stats = |kind: &ControllerId| {
        let all: Vec<&RunRow> = rows
            .iter()
            .filter(|r| r.case == name && r.controller == *kind)
            .collect();
        let mine: Vec<&RunRow> = all.iter().copied().filter(|r| r.ok()).collect();
        let of =
            |f: fn(&RunRow) -> f64| Summary::of(&mine.iter().map(|r| f(r)).collect::<Vec<_>>());
        let rms_joint_errors = (0..nq)
            .filter_map(|j| {
                Summary::of(
                    &mine
                        .iter()
                        .map(|r| r.rms_joint_errors[j])
                        .collect::<Vec<_>>(),
                )
            })
            .collect();
        let count = |status: RunOutcome| all.iter().filter(|r| r.status == status).count();
        let (failed, protective_stops) =
            (count(RunOutcome::Failed), count(RunOutcome::ProtectiveStop));
        ControllerReport {
            controller: kind.clone(),
            runs: all.len(),
            diverged: count(RunOutcome::Diverged),
            failed,
            protective_stops,
            rms_tool_error: of(|r| r.rms_tool_error),
            final_tool_error: of(|r| r.final_tool_error),
            rms_joint_error: of(|r| r.rms_joint_error),
            rms_joint_errors,
            runs_with_saturation: mine.iter().filter(|r| r.saturated_steps > 0).count(),
            improvement_percent: None,
            against_backstepping: None,
            payload_estimate: payload_summary(&mine),
            supervision: supervision_summary(&all),
        }
    };
    let mut controllers: Vec<ControllerReport> = kinds.iter().map(stats).collect();
    let baseline = controllers
        .iter()
        .find(|c| c.controller == ControllerKind::Backstepping)
        .and_then(|c| c.rms_tool_error)
        .map(|s| s.mean);
    if let Some(b) = baseline {
        for c in controllers
            .iter_mut()
            .filter(|c| c.controller != ControllerKind::Backstepping)
        {
            c.improvement_percent = c.rms_tool_error.map(|s| improvement_percent(b, s.mean));
            c.against_backstepping = Some(paired(rows, name, &c.controller));
        }
    }
    CaseReport {
        case: name.to_owned(),
        description: description.to_owned(),
        friction_model: friction_model.to_owned(),
        controllers,
        paper: paper_row(name),
    }
}

/// The supervisor's interventions over `rows` (every run of one controller on one case), if
/// they were supervised.
fn supervision_summary(rows: &[&RunRow]) -> Option<SupervisionSummary> {
    let supervised: Vec<&Supervision> =
        rows.iter().filter_map(|r| r.supervision.as_ref()).collect();
    if supervised.is_empty() {
        return None;
    }
    let tripped = |bound: Bound| {
        supervised
            .iter()
            .filter(|s| s.bounds.contains(bound))
            .count()
    };
    Some(SupervisionSummary {
        runs_tripped: supervised.iter().filter(|s| s.trips > 0).count(),
        trips: supervised.iter().map(|s| s.trips).sum(),
        fallback_steps: supervised.iter().map(|s| s.fallback_steps).sum(),
        steps: supervised.iter().map(|s| s.steps).sum(),
        slew: tripped(Bound::Slew),
        model: tripped(Bound::Model),
        tracking: tripped(Bound::Tracking),
    })
}

/// The payload estimates of `rows` (finished runs of one controller), if it estimates one.
fn payload_summary(rows: &[&RunRow]) -> Option<PayloadSummary> {
    let tracked: Vec<PayloadTracking> = rows.iter().filter_map(|r| r.payload_estimate).collect();
    let final_mass = Summary::of(&tracked.iter().map(|t| t.final_mass).collect::<Vec<_>>())?;
    let settled: Vec<f64> = tracked.iter().filter_map(|t| t.settled_after).collect();
    Some(PayloadSummary {
        matched: settled.len(),
        runs: tracked.len(),
        final_mass,
        settled_after: Summary::of(&settled),
    })
}

/// `kind` against backstepping on the trajectories of `case` where both finished.
fn paired(rows: &[RunRow], case: &str, kind: &ControllerId) -> Paired {
    let backstepping = ControllerId::from(ControllerKind::Backstepping);
    let ok = |k: &ControllerId, trajectory: u64| {
        rows.iter()
            .find(|r| r.case == case && r.controller == *k && r.trajectory == trajectory)
            .filter(|r| r.ok())
            .map(|r| r.rms_tool_error)
    };
    let (mine, theirs): (Vec<f64>, Vec<f64>) = rows
        .iter()
        .filter(|r| r.case == case && r.controller == *kind)
        .filter_map(|r| Some((ok(kind, r.trajectory)?, ok(&backstepping, r.trajectory)?)))
        .unzip();
    Paired {
        n: mine.len(),
        wins: mine.iter().zip(&theirs).filter(|(m, t)| m < t).count(),
        wilcoxon: wilcoxon(&mine, &theirs),
    }
}

impl Report {
    /// The runs that diverged.
    pub fn diverged(&self) -> impl Iterator<Item = &RunRow> {
        self.runs
            .iter()
            .filter(|r| r.status == RunOutcome::Diverged)
    }

    /// The runs whose custom controller failed.
    pub fn failed(&self) -> impl Iterator<Item = &RunRow> {
        self.runs.iter().filter(|r| r.status == RunOutcome::Failed)
    }

    /// The runs that ended in a protective stop.
    pub fn protective_stops(&self) -> impl Iterator<Item = &RunRow> {
        self.runs
            .iter()
            .filter(|r| r.status == RunOutcome::ProtectiveStop)
    }

    /// The whole report as pretty JSON (`{"runs": [...], "summary": {...}}`).
    pub fn to_json(&self) -> Result<Vec<u8>, HarnessError> {
        pretty_json(self, "the report")
    }

    /// Writes `runs.csv`, `runs.json`, `summary.json` and `table3.md` into `dir` (which must
    /// exist), each atomically.
    pub fn write(&self, dir: &Path) -> Result<(), HarnessError> {
        write_atomic(&dir.join("runs.csv"), self.runs_csv().as_bytes())?;
        write_atomic(&dir.join("runs.json"), &pretty_json(&self.runs, "runs")?)?;
        write_atomic(
            &dir.join("summary.json"),
            &pretty_json(&self.summary, "the summary")?,
        )?;
        write_atomic(&dir.join("table3.md"), self.markdown().as_bytes())
    }
}
