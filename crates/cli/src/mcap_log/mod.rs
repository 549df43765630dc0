//! MCAP logs of closed-loop runs, readable by Foxglove and by any MCAP reader.
//!
//! One file per run: chunked, zstd-compressed, every channel JSON-encoded with a JSON Schema.
//!
//! | topic | schema | messages |
//! |---|---|---|
//! | `/robot_description` | `std_msgs/String` | one, at the start (the URDF text) |
//! | `/joint_states` | `idlearn.JointState` | one per step: names, q, qd, measured qdd, applied tau |
//! | `/joint_targets` | `idlearn.JointTarget` | one per step, when the run has a joint reference |
//! | `/tool/position` | `idlearn.ToolTracking` | one per step: desired, actual, error, its norm |
//! | `/controller/saturation` | `idlearn.TorqueSaturation` | one per step |
//! | `/controller/offset` | `idlearn.JointVector` | one per step, learned controllers only (`w`) |
//! | `/controller/prediction` | `idlearn.JointVector` | one per step, learned controllers only (`f`) |
//! | `/payload` | `idlearn.PayloadEvent` | one at the start, one per pick / release |
//! | `/tf` | `foxglove.FrameTransforms` | one per step: every URDF joint's parent-from-child pose |
//!
//! Two metadata records: `idlearn.run` (case, controller, seed, idlearn version, weights
//! sha256, ...) at the start and `idlearn.run_end` (`status` = `complete` / `interrupted` /
//! `failed`, `steps_logged`) just before the summary.
//!
//! **Time.** Log and publish times are simulated time in nanoseconds since the start of the run
//! (epoch 0, not wall-clock time), so two runs of the same seed give identical files; each
//! per-step channel carries the same time stamp inside the message.
//!
//! **Finishing.** The log is written to `<name>.part` and renamed to `<name>` only after
//! `finish()` has written the summary section and footer. This happens on every exit path that
//! runs code: a normal end, an error (`Drop` finishes with status `failed`), and an interrupt
//! (the caller stops stepping and finishes with status `interrupted`). So a file without
//! `.part` is always a complete, indexed MCAP, and its `idlearn.run_end` record says whether
//! the run itself completed; a `.part` left behind means the process was killed outright.

mod error;
mod frames;
mod schemas;

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use mcap::records::{MessageHeader, Metadata};
use serde::Serialize;

use crate::harness::{ControllerKind, RunRecord};

pub use error::LogError;
pub use frames::UrdfTree;
use schemas::{
    FrameTransformMsg, FrameTransformsMsg, JointStateMsg, JointTargetMsg, JointVectorMsg,
    PayloadEventMsg, Quat, SaturationMsg, StringMsg, Time, ToolTrackingMsg, Vec3,
};

/// Topic names, for readers and tests.
pub mod topics {
    /// The URDF text.
    pub const ROBOT_DESCRIPTION: &str = "/robot_description";
    /// Measured joint state and applied torque.
    pub const JOINT_STATES: &str = "/joint_states";
    /// Joint-space reference.
    pub const JOINT_TARGETS: &str = "/joint_targets";
    /// Desired vs actual tool position.
    pub const TOOL_POSITION: &str = "/tool/position";
    /// Torque saturation.
    pub const SATURATION: &str = "/controller/saturation";
    /// The learned controller's offset `w`.
    pub const OFFSET: &str = "/controller/offset";
    /// The learned controller's network prediction `f(q, qd, qdd_ref; W)`.
    pub const PREDICTION: &str = "/controller/prediction";
    /// Payload pick / release events.
    pub const PAYLOAD: &str = "/payload";
    /// Link poses for Foxglove's 3D panel.
    pub const TF: &str = "/tf";
}

/// Name of the metadata record written at the start.
pub const RUN_METADATA: &str = "idlearn.run";
/// Name of the metadata record written at the end.
pub const RUN_END_METADATA: &str = "idlearn.run_end";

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
    /// Payload mass held at the tool during this step (kg).
    pub payload_mass: f64,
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

/// The channel ids of a log; optional channels are added on first use.
#[derive(Debug)]
struct Channels {
    joint_states: u16,
    tool: u16,
    saturation: u16,
    payload: u16,
    tf: u16,
    joint_targets: Option<u16>,
    offset: Option<u16>,
    prediction: Option<u16>,
}

/// The MCAP writer plus a reusable serialisation buffer.
struct Sink {
    writer: mcap::Writer<BufWriter<File>>,
    buf: Vec<u8>,
    part_path: PathBuf,
}

impl Sink {
    fn mcap_err(&self, source: mcap::McapError) -> LogError {
        LogError::Mcap {
            path: self.part_path.clone(),
            source,
        }
    }

    fn add_channel(
        &mut self,
        topic: &str,
        (name, schema): (&str, serde_json::Value),
    ) -> Result<u16, LogError> {
        let schema_bytes = serde_json::to_vec(&schema).map_err(|source| LogError::Json {
            topic: "schema",
            source,
        })?;
        let schema_id = self
            .writer
            .add_schema(name, "jsonschema", &schema_bytes)
            .map_err(|e| self.mcap_err(e))?;
        self.writer
            .add_channel(schema_id, topic, "json", &BTreeMap::new())
            .map_err(|e| self.mcap_err(e))
    }

    fn put<T: Serialize>(
        &mut self,
        channel_id: u16,
        topic: &'static str,
        sequence: u32,
        log_time: u64,
        msg: &T,
    ) -> Result<(), LogError> {
        self.buf.clear();
        serde_json::to_writer(&mut self.buf, msg)
            .map_err(|source| LogError::Json { topic, source })?;
        let header = MessageHeader {
            channel_id,
            sequence,
            log_time,
            publish_time: log_time,
        };
        self.writer
            .write_to_known_channel(&header, &self.buf)
            .map_err(|source| LogError::Mcap {
                path: self.part_path.clone(),
                source,
            })
    }
}

/// Writes one run's MCAP log; see the module docs for the layout and the finishing rule.
pub struct RunLogger {
    /// `None` once finished.
    sink: Option<Sink>,
    final_path: PathBuf,
    channels: Channels,
    tree: UrdfTree,
    joint_names: Vec<String>,
    effort_limits: Vec<f64>,
    saturated: Vec<bool>,
    /// Log time and simulated time of the last step, for the monotonicity check.
    last_step: Option<(u64, f64)>,
    last_payload_mass: Option<f64>,
    steps_logged: usize,
}

impl std::fmt::Debug for RunLogger {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RunLogger")
            .field("final_path", &self.final_path)
            .field("steps_logged", &self.steps_logged)
            .finish_non_exhaustive()
    }
}

/// `<path>.part`: where a log lives until it is finished.
pub fn part_path(path: &Path) -> PathBuf {
    let mut name = path.as_os_str().to_owned();
    name.push(".part");
    PathBuf::from(name)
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
        let part_path = part_path(path);
        let file = File::create(&part_path).map_err(|source| LogError::Io {
            action: "create",
            path: part_path.clone(),
            source,
        })?;
        let options = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .library(concat!("idlearn ", env!("CARGO_PKG_VERSION")));
        let writer = options
            .create(BufWriter::new(file))
            .map_err(|source| LogError::Mcap {
                path: part_path.clone(),
                source,
            })?;
        let mut sink = Sink {
            writer,
            buf: Vec::with_capacity(4096),
            part_path,
        };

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
        sink.writer
            .write_metadata(&Metadata {
                name: RUN_METADATA.to_owned(),
                metadata: record,
            })
            .map_err(|e| sink.mcap_err(e))?;

        let description = sink.add_channel(topics::ROBOT_DESCRIPTION, schemas::string())?;
        sink.put(
            description,
            topics::ROBOT_DESCRIPTION,
            0,
            0,
            &StringMsg { data: robot.urdf },
        )?;
        let channels = Channels {
            joint_states: sink.add_channel(topics::JOINT_STATES, schemas::joint_state())?,
            tool: sink.add_channel(topics::TOOL_POSITION, schemas::tool_tracking())?,
            saturation: sink.add_channel(topics::SATURATION, schemas::saturation())?,
            payload: sink.add_channel(topics::PAYLOAD, schemas::payload_event())?,
            tf: sink.add_channel(topics::TF, schemas::frame_transforms())?,
            joint_targets: None,
            offset: None,
            prediction: None,
        };
        Ok(RunLogger {
            sink: Some(sink),
            final_path: path.to_owned(),
            channels,
            tree,
            joint_names: robot.joint_names.iter().map(|s| (*s).to_owned()).collect(),
            effort_limits: robot.effort_limits.to_vec(),
            saturated: vec![false; nq],
            last_step: None,
            last_payload_mass: None,
            steps_logged: 0,
        })
    }

    /// Path the finished log will have.
    pub fn path(&self) -> &Path {
        &self.final_path
    }

    /// Number of steps logged so far.
    pub fn steps_logged(&self) -> usize {
        self.steps_logged
    }

    /// Logs one control step on every per-step channel, and a payload event if the payload
    /// changed since the previous step.
    pub fn log_step(&mut self, s: &Step<'_>) -> Result<(), LogError> {
        let nq = self.joint_names.len();
        check_len("q", s.q, nq)?;
        check_len("qd", s.qd, nq)?;
        check_len("qdd", s.qdd, nq)?;
        check_len("tau", s.tau, nq)?;
        check_len("tau_commanded", s.tau_commanded, nq)?;
        if let Some(t) = &s.target {
            check_len("target.q", t.q, nq)?;
            check_len("target.qd", t.qd, nq)?;
            check_len("target.qdd", t.qdd, nq)?;
        }
        if let Some(w) = s.offset {
            check_len("offset", w, nq)?;
        }
        if let Some(f) = s.prediction {
            check_len("prediction", f, nq)?;
        }
        let log_time = self.log_time(s.time)?;
        let Some(sink) = self.sink.as_mut() else {
            return Err(LogError::Io {
                action: "write after finish",
                path: self.final_path.clone(),
                source: std::io::Error::other("log already finished"),
            });
        };
        let timestamp = Time::from_nanos(log_time);
        // sequence numbers count steps; a run never has 2^32 steps
        let seq = u32::try_from(s.step).unwrap_or(u32::MAX);
        let names = self.joint_names.as_slice();

        if self.last_payload_mass != Some(s.payload_mass) {
            let previous_mass = self.last_payload_mass.unwrap_or(0.0);
            let event = match self.last_payload_mass {
                None => "initial",
                Some(_) if s.payload_mass > previous_mass => "pick",
                Some(_) if s.payload_mass < previous_mass => "release",
                Some(_) => "change",
            };
            let msg = PayloadEventMsg {
                timestamp,
                step: s.step,
                event,
                mass: s.payload_mass,
                previous_mass,
            };
            sink.put(self.channels.payload, topics::PAYLOAD, seq, log_time, &msg)?;
            self.last_payload_mass = Some(s.payload_mass);
        }

        let joint_state = JointStateMsg {
            timestamp,
            name: names,
            position: s.q,
            velocity: s.qd,
            acceleration: s.qdd,
            effort: s.tau,
        };
        sink.put(
            self.channels.joint_states,
            topics::JOINT_STATES,
            seq,
            log_time,
            &joint_state,
        )?;

        if let Some(t) = &s.target {
            let id = match self.channels.joint_targets {
                Some(id) => id,
                None => *self
                    .channels
                    .joint_targets
                    .insert(sink.add_channel(topics::JOINT_TARGETS, schemas::joint_target())?),
            };
            let msg = JointTargetMsg {
                timestamp,
                name: names,
                position: t.q,
                velocity: t.qd,
                acceleration: t.qdd,
            };
            sink.put(id, topics::JOINT_TARGETS, seq, log_time, &msg)?;
        }

        let [dx, dy, dz] = s.tool_desired;
        let [ax, ay, az] = s.tool_actual;
        let error = [dx - ax, dy - ay, dz - az];
        let tool = ToolTrackingMsg {
            timestamp,
            desired: s.tool_desired.into(),
            actual: s.tool_actual.into(),
            error: error.into(),
            error_norm: error.iter().map(|e| e * e).sum::<f64>().sqrt(),
        };
        sink.put(
            self.channels.tool,
            topics::TOOL_POSITION,
            seq,
            log_time,
            &tool,
        )?;

        for ((sat, cmd), limit) in self
            .saturated
            .iter_mut()
            .zip(s.tau_commanded)
            .zip(&self.effort_limits)
        {
            *sat = cmd.abs() > *limit;
        }
        let saturation = SaturationMsg {
            timestamp,
            name: names,
            commanded: s.tau_commanded,
            applied: s.tau,
            limit: &self.effort_limits,
            saturated: &self.saturated,
            any_saturated: self.saturated.iter().any(|s| *s),
        };
        sink.put(
            self.channels.saturation,
            topics::SATURATION,
            seq,
            log_time,
            &saturation,
        )?;

        for (slot, topic, value) in [
            (&mut self.channels.offset, topics::OFFSET, s.offset),
            (
                &mut self.channels.prediction,
                topics::PREDICTION,
                s.prediction,
            ),
        ] {
            let Some(value) = value else { continue };
            let id = match *slot {
                Some(id) => id,
                None => *slot.insert(sink.add_channel(topic, schemas::joint_vector())?),
            };
            let msg = JointVectorMsg {
                timestamp,
                name: names,
                value,
            };
            sink.put(id, topic, seq, log_time, &msg)?;
        }

        let transforms: Vec<FrameTransformMsg<'_>> = (0..self.tree.len())
            .map(|i| {
                let (parent, child) = self.tree.edge(i);
                let pose = self.tree.parent_from_child(i, s.q);
                let t = pose.translation.vector;
                let r = pose.rotation.quaternion();
                FrameTransformMsg {
                    timestamp,
                    parent_frame_id: parent,
                    child_frame_id: child,
                    translation: Vec3 {
                        x: t.x,
                        y: t.y,
                        z: t.z,
                    },
                    rotation: Quat {
                        x: r.i,
                        y: r.j,
                        z: r.k,
                        w: r.w,
                    },
                }
            })
            .collect();
        sink.put(
            self.channels.tf,
            topics::TF,
            seq,
            log_time,
            &FrameTransformsMsg {
                transforms: &transforms,
            },
        )?;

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
        let Some(mut sink) = self.sink.take() else {
            return Ok(self.final_path.clone());
        };
        let mut end = BTreeMap::new();
        let (status_text, message) = match status {
            RunStatus::Complete => ("complete", None),
            RunStatus::Interrupted => ("interrupted", None),
            RunStatus::Failed(m) => ("failed", Some(m.clone())),
        };
        end.insert("status".to_owned(), status_text.to_owned());
        end.insert("steps_logged".to_owned(), self.steps_logged.to_string());
        if let Some(m) = message {
            end.insert("message".to_owned(), m);
        }
        sink.writer
            .write_metadata(&Metadata {
                name: RUN_END_METADATA.to_owned(),
                metadata: end,
            })
            .map_err(|e| sink.mcap_err(e))?;
        sink.writer.finish().map_err(|e| sink.mcap_err(e))?;
        let part_path = sink.part_path.clone();
        let mut out = sink.writer.into_inner();
        out.flush().map_err(|source| LogError::Io {
            action: "flush",
            path: part_path.clone(),
            source,
        })?;
        drop(out);
        if let Err(source) = std::fs::rename(&part_path, &self.final_path) {
            // a `.part` left behind must mean the process was killed, so an error removes it
            let _ = std::fs::remove_file(&part_path);
            return Err(LogError::Io {
                action: "rename to final name",
                path: part_path,
                source,
            });
        }
        Ok(self.final_path.clone())
    }
}

impl Drop for RunLogger {
    /// A logger dropped without `finish` (an early return on error, a panic) still leaves a
    /// finished file, marked `failed`.
    fn drop(&mut self) {
        if self.sink.is_some() {
            let _ = self.finish_in_place(&RunStatus::Failed(
                "logger dropped before finish".to_owned(),
            ));
        }
    }
}

/// Row `k` of a row-major `steps × nq` array (sizes checked by the caller).
fn row(v: &[f64], nq: usize, k: usize) -> &[f64] {
    &v[k * nq..(k + 1) * nq]
}

/// Row `k` of a row-major `steps × 3` array (sizes checked by the caller).
fn point(v: &[f64], k: usize) -> [f64; 3] {
    [v[3 * k], v[3 * k + 1], v[3 * k + 2]]
}

/// Writes the per-step signals of a finished run (`record.log`, which must be present) to
/// `path`, polling `stop` between steps; returns how the log ended ([`RunStatus::Interrupted`]
/// if `stop` fired). `initial_payload_mass` is the case's payload at step 0 (the record's event
/// list holds only the changes). The offset `w` is logged for every learned variant, the
/// network prediction for those that have a network.
pub fn write_run_log(
    path: &Path,
    meta: &RunMetadata,
    robot: Robot<'_>,
    record: &RunRecord,
    initial_payload_mass: f64,
    stop: &dyn Fn() -> bool,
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
    ] {
        check_len(what, v, steps * width)?;
    }
    let mut logger = RunLogger::create(path, meta, robot)?;
    let has_offset = record.controller != ControllerKind::Backstepping;
    let has_network = record.controller.needs_bank();
    let mut payload_mass = initial_payload_mass;
    let mut events = log.payload_events.iter().peekable();
    for k in 0..steps {
        if stop() {
            logger.finish(RunStatus::Interrupted)?;
            return Ok(RunStatus::Interrupted);
        }
        while let Some(&(_, mass)) = events.next_if(|(step, _)| *step <= k) {
            payload_mass = mass;
        }
        logger.log_step(&Step {
            step: k,
            time: log.time[k],
            q: row(&log.q, nq, k),
            qd: row(&log.qd, nq, k),
            qdd: row(&log.qdd, nq, k),
            tau: row(&log.tau_applied, nq, k),
            tau_commanded: row(&log.tau_command, nq, k),
            target: Some(JointTarget {
                q: row(&log.q_desired, nq, k),
                qd: row(&log.qd_desired, nq, k),
                qdd: row(&log.qdd_desired, nq, k),
            }),
            tool_desired: point(&log.p_desired, k),
            tool_actual: point(&log.p_actual, k),
            offset: has_offset.then(|| row(&log.offset, nq, k)),
            prediction: has_network.then(|| row(&log.prediction, nq, k)),
            payload_mass,
        })?;
    }
    logger.finish(RunStatus::Complete)?;
    Ok(RunStatus::Complete)
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    const PLANAR: &str = r#"<robot name="planar">
  <link name="base"/><link name="upper"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="upper"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
</robot>"#;

    fn scratch(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("idlearn-mcap-log-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir.join("log.mcap")
    }

    fn logger(path: &Path) -> RunLogger {
        let robot = Robot {
            urdf: PLANAR,
            joint_names: &["j1"],
            effort_limits: &[10.0],
        };
        RunLogger::create(path, &RunMetadata::default(), robot).unwrap()
    }

    fn step(k: usize, time: f64, tau_commanded: &[f64]) -> Step<'_> {
        Step {
            step: k,
            time,
            q: &[0.1],
            qd: &[0.0],
            qdd: &[0.0],
            tau: &[0.5],
            tau_commanded,
            target: None,
            tool_desired: [1.0, 2.0, 3.0],
            tool_actual: [1.0, 2.0, 3.0],
            offset: None,
            prediction: None,
            payload_mass: 0.0,
        }
    }

    fn end_status(path: &Path) -> BTreeMap<String, String> {
        let bytes = std::fs::read(path).unwrap();
        let summary = mcap::Summary::read(&bytes)
            .unwrap()
            .expect("finished file has a summary");
        let index = summary
            .metadata_indexes
            .iter()
            .find(|i| i.name == RUN_END_METADATA)
            .unwrap();
        mcap::read::metadata(&bytes, index).unwrap().metadata
    }

    #[test]
    fn the_part_file_is_renamed_only_when_finished() {
        let path = scratch("rename");
        let mut log = logger(&path);
        log.log_step(&step(0, 0.01, &[0.5])).unwrap();
        assert!(part_path(&path).exists() && !path.exists());
        assert_eq!(log.finish(RunStatus::Complete).unwrap(), path);
        assert!(path.exists() && !part_path(&path).exists());
        assert_eq!(end_status(&path)["status"], "complete");
    }

    #[test]
    fn a_dropped_logger_still_leaves_a_finished_file_marked_failed() {
        let path = scratch("drop");
        {
            let mut log = logger(&path);
            log.log_step(&step(0, 0.01, &[0.5])).unwrap();
            log.log_step(&step(1, 0.02, &[0.5])).unwrap();
        }
        let end = end_status(&path);
        assert_eq!(end["status"], "failed");
        assert_eq!(end["steps_logged"], "2");
    }

    #[test]
    fn time_must_increase_and_sizes_must_match() {
        let path = scratch("checks");
        let mut log = logger(&path);
        log.log_step(&step(0, 0.01, &[0.5])).unwrap();
        assert!(matches!(
            log.log_step(&step(1, 0.01, &[0.5])),
            Err(LogError::NonMonotonicTime { .. })
        ));
        assert!(matches!(
            log.log_step(&step(1, f64::NAN, &[0.5])),
            Err(LogError::NonMonotonicTime { .. })
        ));
        assert!(matches!(
            log.log_step(&step(1, 0.02, &[0.5, 0.5])),
            Err(LogError::SizeMismatch {
                what: "tau_commanded",
                expected: 1,
                got: 2
            })
        ));
        assert_eq!(log.steps_logged(), 1);
        log.finish(RunStatus::Interrupted).unwrap();
        assert_eq!(end_status(&path)["status"], "interrupted");
    }

    #[test]
    fn saturation_flags_compare_the_command_with_the_limit() {
        let path = scratch("saturation");
        let mut log = logger(&path);
        log.log_step(&step(0, 0.01, &[9.0])).unwrap();
        log.log_step(&step(1, 0.02, &[-12.0])).unwrap();
        log.finish(RunStatus::Complete).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        let flags: Vec<bool> = mcap::MessageStream::new(&bytes)
            .unwrap()
            .map(Result::unwrap)
            .filter(|m| m.channel.topic == topics::SATURATION)
            .map(|m| {
                serde_json::from_slice::<serde_json::Value>(&m.data).unwrap()["any_saturated"]
                    .as_bool()
                    .unwrap()
            })
            .collect();
        assert_eq!(flags, [false, true]);
    }
}
