//! One run's log: the per-step record mapped onto the topics of the module docs, over an
//! [`McapFile`].

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::closed_loop::record::RunRecord;
use crate::closed_loop::supervisor::SupervisorStep;
use crate::mcap_log::channels::{Channels, StepWriter};
use crate::mcap_log::schemas::{self, StringMsg};
use crate::mcap_log::writer::McapFile;
use crate::mcap_log::{LogError, RUN_END_METADATA, RUN_METADATA, UrdfTree, topics};

/// Who and what a run is; written as the `idlearn.run` metadata record.
#[derive(Debug, Clone, Default)]
pub struct RunMetadata {
    /// Case name (e.g. `case2`).
    pub case: String,
    /// Controller name (e.g. `learned`).
    pub controller: String,
    /// Seed of the trajectory.
    pub seed: u64,
    /// SHA-256 of the weights file the controller loaded, if any.
    pub weights_sha256: Option<String>,
    /// Anything else worth keeping (trajectory index, dt, gains, ...).
    pub extra: BTreeMap<String, String>,
}

/// The robot a log describes.
#[derive(Debug, Clone, Copy)]
pub struct Robot<'a> {
    /// The URDF text, logged on `/robot_description` and parsed for `/tf`.
    pub urdf: &'a str,
    /// Joint names in the order of `q`.
    pub joint_names: &'a [&'a str],
    /// Effort limits (N·m) in the order of `q`, for `/controller/saturation`.
    pub effort_limits: &'a [f64],
}

/// The joint-space reference at one step.
#[derive(Debug, Clone, Copy)]
pub struct JointTarget<'a> {
    /// q_d (rad).
    pub q: &'a [f64],
    /// qd_d (rad/s).
    pub qd: &'a [f64],
    /// qdd_d (rad/s²).
    pub qdd: &'a [f64],
}

/// What the controller read after a step on a realistic arm ([`crate::realism::Realism`]): the sensors'
/// readings and the torque the drives reported. Vectors have one entry per joint.
#[derive(Debug, Clone, Copy)]
pub struct JointReading<'a> {
    /// Measured joint positions (rad).
    pub q: &'a [f64],
    /// Measured joint velocities (rad/s).
    pub qd: &'a [f64],
    /// The acceleration estimated from the measured velocities (rad/s²).
    pub qdd: &'a [f64],
    /// The torque the drives reported (N·m).
    pub tau: &'a [f64],
}

/// Everything logged for one control step. Vectors have one entry per joint.
#[derive(Debug, Clone, Copy)]
pub struct Step<'a> {
    /// Index of the step in the run.
    pub step: usize,
    /// Simulated time (s), strictly increasing from step to step.
    pub time: f64,
    /// Measured joint positions (rad).
    pub q: &'a [f64],
    /// Measured joint velocities (rad/s).
    pub qd: &'a [f64],
    /// Measured joint accelerations (rad/s²).
    pub qdd: &'a [f64],
    /// Torque applied to the plant, after saturation (N·m).
    pub tau: &'a [f64],
    /// Torque the controller asked for, before saturation (N·m).
    pub tau_commanded: &'a [f64],
    /// Whether the plant clamped each joint's command to its effort limit.
    pub saturated: &'a [bool],
    /// Joint-space reference, when the run has one.
    pub target: Option<JointTarget<'a>>,
    /// Desired tool position in the world frame (m).
    pub tool_desired: [f64; 3],
    /// Actual tool position in the world frame (m).
    pub tool_actual: [f64; 3],
    /// Offset `w` of the learned controller (N·m).
    pub offset: Option<&'a [f64]>,
    /// Network prediction of the learned controller (N·m).
    pub prediction: Option<&'a [f64]>,
    /// The adaptive controller's payload estimate: mass (kg), centre of mass in the tool
    /// frame (m).
    pub payload_estimate: Option<[f64; 4]>,
    /// Payload mass held at the tool during this step (kg).
    pub payload_mass: f64,
    /// What the controller read, where a realism profile's sensors or drives make it differ
    /// from the state above (`/joint_states/measured`).
    pub measured: Option<JointReading<'a>>,
    /// What the supervisor did this step, when the run had one (`/supervisor`).
    pub supervisor: Option<SupervisorStep>,
}

impl Step<'_> {
    /// Checks that every per-joint vector has `nq` entries.
    fn check_sizes(&self, nq: usize) -> Result<(), LogError> {
        check_len("q", self.q, nq)?;
        check_len("qd", self.qd, nq)?;
        check_len("qdd", self.qdd, nq)?;
        check_len("tau", self.tau, nq)?;
        check_len("tau_commanded", self.tau_commanded, nq)?;
        check_len("saturated", self.saturated, nq)?;
        if let Some(t) = &self.target {
            check_len("target.q", t.q, nq)?;
            check_len("target.qd", t.qd, nq)?;
            check_len("target.qdd", t.qdd, nq)?;
        }
        if let Some(w) = self.offset {
            check_len("offset", w, nq)?;
        }
        if let Some(f) = self.prediction {
            check_len("prediction", f, nq)?;
        }
        if let Some(m) = &self.measured {
            check_len("measured.q", m.q, nq)?;
            check_len("measured.qd", m.qd, nq)?;
            check_len("measured.qdd", m.qdd, nq)?;
            check_len("measured.tau", m.tau, nq)?;
        }
        Ok(())
    }
}

/// How a run ended, recorded in `idlearn.run_end`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RunStatus {
    /// Every step was logged.
    Complete,
    /// A signal stopped the run early.
    Interrupted,
    /// An error stopped the run; the message says which.
    Failed(String),
}

impl RunStatus {
    /// The status as `idlearn.run_end` records it: `complete`, `interrupted` or `failed`.
    pub fn name(&self) -> &'static str {
        match self {
            RunStatus::Complete => "complete",
            RunStatus::Interrupted => "interrupted",
            RunStatus::Failed(_) => "failed",
        }
    }
}

/// Writes one run's MCAP log; see the module docs for the layout and the finishing rule.
pub struct RunLogger {
    file: McapFile,
    channels: Channels,
    tree: UrdfTree,
    joint_names: Vec<String>,
    effort_limits: Vec<f64>,
    /// Log time and simulated time of the last step, for the monotonicity check.
    last_step: Option<(u64, f64)>,
    last_payload_mass: Option<f64>,
    steps_logged: usize,
}

impl std::fmt::Debug for RunLogger {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RunLogger")
            .field("path", &self.file.path())
            .field("steps_logged", &self.steps_logged)
            .finish_non_exhaustive()
    }
}

pub(crate) fn check_len<T>(what: &'static str, v: &[T], expected: usize) -> Result<(), LogError> {
    if v.len() == expected {
        Ok(())
    } else {
        Err(LogError::SizeMismatch {
            what,
            expected,
            got: v.len(),
        })
    }
}

impl RunLogger {
    /// Creates `<path>.part`, writes the header, schemas, channels, the `idlearn.run` metadata
    /// and the URDF on `/robot_description`.
    pub fn create(
        path: &Path,
        meta: &RunMetadata,
        robot: Robot<'_>,
    ) -> Result<RunLogger, LogError> {
        let nq = robot.joint_names.len();
        check_len("effort_limits", robot.effort_limits, nq)?;
        let tree = UrdfTree::from_urdf_str(robot.urdf, robot.joint_names)?;
        let mut file = McapFile::create(path)?;

        let mut record = BTreeMap::new();
        record.insert("case".to_owned(), meta.case.clone());
        record.insert("controller".to_owned(), meta.controller.clone());
        record.insert("seed".to_owned(), meta.seed.to_string());
        record.insert(
            "idlearn_version".to_owned(),
            env!("CARGO_PKG_VERSION").to_owned(),
        );
        record.insert(
            "weights_sha256".to_owned(),
            meta.weights_sha256
                .clone()
                .unwrap_or_else(|| "none".to_owned()),
        );
        record.insert("robot".to_owned(), tree.robot_name().to_owned());
        for (k, v) in &meta.extra {
            record.entry(k.clone()).or_insert_with(|| v.clone());
        }
        file.metadata(RUN_METADATA, record)?;

        let description = file.add_channel(topics::ROBOT_DESCRIPTION, schemas::string())?;
        file.put(
            description,
            topics::ROBOT_DESCRIPTION,
            0,
            0,
            &StringMsg { data: robot.urdf },
        )?;
        let channels = Channels::add_to(&mut file)?;
        Ok(RunLogger {
            file,
            channels,
            tree,
            joint_names: robot.joint_names.iter().map(|s| (*s).to_owned()).collect(),
            effort_limits: robot.effort_limits.to_vec(),
            last_step: None,
            last_payload_mass: None,
            steps_logged: 0,
        })
    }

    /// Path the finished log will have.
    pub fn path(&self) -> &Path {
        self.file.path()
    }

    /// Number of steps logged so far.
    pub fn steps_logged(&self) -> usize {
        self.steps_logged
    }

    /// Logs one control step on every per-step channel, and a payload event if the payload
    /// changed since the previous step.
    pub fn log_step(&mut self, s: &Step<'_>) -> Result<(), LogError> {
        s.check_sizes(self.joint_names.len())?;
        if self.file.is_finished() {
            return Err(LogError::Io {
                action: "write after finish",
                path: self.file.path().to_owned(),
                source: std::io::Error::other("log already finished"),
            });
        }
        let log_time = self.log_time(s.time)?;
        let c = &mut self.channels;
        let mut w = StepWriter {
            file: &mut self.file,
            names: &self.joint_names,
            // a run never has 2^32 steps
            seq: u32::try_from(s.step).unwrap_or(u32::MAX),
            log_time,
        };
        w.payload_event(c.payload, &mut self.last_payload_mass, s)?;
        w.joint_state(c.joint_states, s)?;
        if let Some(m) = &s.measured {
            w.measured_joint_state(&mut c.joint_states_measured, m)?;
        }
        if let Some(t) = &s.target {
            w.joint_target(&mut c.joint_targets, t)?;
        }
        w.tool(c.tool, s)?;
        w.saturation(c.saturation, s, &self.effort_limits)?;
        if let Some(offset) = s.offset {
            w.joint_vector(&mut c.offset, topics::OFFSET, offset)?;
        }
        if let Some(prediction) = s.prediction {
            w.joint_vector(&mut c.prediction, topics::PREDICTION, prediction)?;
        }
        if let Some(estimate) = s.payload_estimate {
            w.payload_estimate(&mut c.payload_estimate, estimate)?;
        }
        if let Some(step) = &s.supervisor {
            w.supervisor(&mut c.supervisor, step)?;
        }
        w.transforms(c.tf, &self.tree, s.q)?;
        self.steps_logged += 1;
        Ok(())
    }

    /// Nanoseconds since the run's start for simulated time `time`, checked to increase.
    fn log_time(&mut self, time: f64) -> Result<u64, LogError> {
        let previous = self.last_step.map_or(f64::NEG_INFINITY, |(_, t)| t);
        let ns = (time * 1e9).round();
        // u64 holds 584 years of nanoseconds; the bound keeps the cast exact
        let valid = time.is_finite() && (0.0..1.8e19).contains(&ns);
        let log_time = ns as u64;
        if !valid || self.last_step.is_some_and(|(last, _)| log_time <= last) {
            return Err(LogError::NonMonotonicTime { time, previous });
        }
        self.last_step = Some((log_time, time));
        Ok(log_time)
    }

    /// Writes `idlearn.run_end`, the summary section and the footer, flushes, and renames
    /// `<name>.part` to `<name>`. Returns the final path.
    pub fn finish(mut self, status: RunStatus) -> Result<PathBuf, LogError> {
        self.finish_in_place(&status)
    }

    fn finish_in_place(&mut self, status: &RunStatus) -> Result<PathBuf, LogError> {
        if self.file.is_finished() {
            return Ok(self.file.path().to_owned());
        }
        let mut end = BTreeMap::new();
        end.insert("status".to_owned(), status.name().to_owned());
        end.insert("steps_logged".to_owned(), self.steps_logged.to_string());
        if let RunStatus::Failed(message) = status {
            end.insert("message".to_owned(), message.clone());
        }
        self.file.metadata(RUN_END_METADATA, end)?;
        self.file.finish()
    }
}

impl Drop for RunLogger {
    /// A logger dropped without `finish` (an early return on error, a panic) still leaves a
    /// finished file, marked `failed`.
    fn drop(&mut self) {
        let _ = self.finish_in_place(&RunStatus::Failed(
            "logger dropped before finish".to_owned(),
        ));
    }
}

/// Row `k` of a row-major `steps × width` array (sizes checked by the caller).
fn row<T>(v: &[T], width: usize, k: usize) -> &[T] {
    &v[k * width..(k + 1) * width]
}

/// Row `k` of a row-major `steps × 3` array (sizes checked by the caller).
fn point(v: &[f64], k: usize) -> [f64; 3] {
    [v[3 * k], v[3 * k + 1], v[3 * k + 2]]
}

/// Writes the per-step signals of a run (`record.log`, which must be present) to `path`,
/// polling `stop` between steps, and ends the log with `end` once every step is written
/// ([`RunStatus::Complete`] for a finished run, [`RunStatus::Failed`] for one an error stopped
/// early); returns how the log ended ([`RunStatus::Interrupted`] if `stop` fired). The offset
/// `w` is logged for every learned variant, the network prediction for those that have a
/// network.
pub fn write_run_log(
    path: &Path,
    meta: &RunMetadata,
    robot: Robot<'_>,
    record: &RunRecord,
    stop: &dyn Fn() -> bool,
    end: RunStatus,
) -> Result<RunStatus, LogError> {
    let log = record.log.as_ref().ok_or(LogError::NoSignals)?;
    let nq = log.nq;
    let steps = log.steps();
    for (what, v, width) in [
        ("log.q", &log.q, nq),
        ("log.qd", &log.qd, nq),
        ("log.qdd", &log.qdd, nq),
        ("log.q_desired", &log.q_desired, nq),
        ("log.qd_desired", &log.qd_desired, nq),
        ("log.qdd_desired", &log.qdd_desired, nq),
        ("log.tau_command", &log.tau_command, nq),
        ("log.tau_applied", &log.tau_applied, nq),
        ("log.offset", &log.offset, nq),
        ("log.prediction", &log.prediction, nq),
        ("log.p_desired", &log.p_desired, 3),
        ("log.p_actual", &log.p_actual, 3),
        ("log.payload_mass", &log.payload_mass, 1),
    ] {
        check_len(what, v, steps * width)?;
    }
    check_len("log.saturated", &log.saturated, steps * nq)?;
    if let Some(m) = &log.measured {
        for (what, v) in [
            ("log.measured.q", &m.q),
            ("log.measured.qd", &m.qd),
            ("log.measured.qdd", &m.qdd),
            ("log.measured.tau_applied", &m.tau_applied),
        ] {
            check_len(what, v, steps * nq)?;
        }
    }
    // a custom controller's channels are those of the telemetry it gave
    let custom = record.controller.kind().is_none();
    let gave = |v: &[f64]| custom && v.iter().any(|x| *x != 0.0);
    let estimates = record.controller.estimates_payload()
        || (custom && log.payload_estimate.len() == steps * 4);
    if estimates {
        check_len("log.payload_estimate", &log.payload_estimate, steps * 4)?;
    }
    if let Some(supervisor) = &log.supervisor {
        check_len("log.supervisor", supervisor, steps)?;
    }
    let mut logger = RunLogger::create(path, meta, robot)?;
    let has_offset = record.controller.has_offset() || gave(&log.offset);
    let has_network = record.controller.needs_bank() || gave(&log.prediction);
    for k in 0..steps {
        if stop() {
            logger.finish(RunStatus::Interrupted)?;
            return Ok(RunStatus::Interrupted);
        }
        logger.log_step(&Step {
            step: k,
            time: log.time[k],
            q: row(&log.q, nq, k),
            qd: row(&log.qd, nq, k),
            qdd: row(&log.qdd, nq, k),
            tau: row(&log.tau_applied, nq, k),
            tau_commanded: row(&log.tau_command, nq, k),
            saturated: row(&log.saturated, nq, k),
            target: Some(JointTarget {
                q: row(&log.q_desired, nq, k),
                qd: row(&log.qd_desired, nq, k),
                qdd: row(&log.qdd_desired, nq, k),
            }),
            tool_desired: point(&log.p_desired, k),
            tool_actual: point(&log.p_actual, k),
            offset: has_offset.then(|| row(&log.offset, nq, k)),
            prediction: has_network.then(|| row(&log.prediction, nq, k)),
            payload_estimate: estimates.then(|| {
                let e = row(&log.payload_estimate, 4, k);
                [e[0], e[1], e[2], e[3]]
            }),
            payload_mass: log.payload_mass[k],
            measured: log.measured.as_ref().map(|m| JointReading {
                q: row(&m.q, nq, k),
                qd: row(&m.qd, nq, k),
                qdd: row(&m.qdd, nq, k),
                tau: row(&m.tau_applied, nq, k),
            }),
            supervisor: log.supervisor.as_ref().map(|s| s[k]),
        })?;
    }
    logger.finish(end.clone())?;
    Ok(end)
}
