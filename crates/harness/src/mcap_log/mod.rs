//! MCAP logs of closed-loop runs, readable by Foxglove and by any MCAP reader.
//!
//! One file per run: chunked, zstd-compressed, every channel JSON-encoded with a JSON Schema.
//!
//! | topic | schema | messages |
//! |---|---|---|
//! | `/robot_description` | `std_msgs/String` | one, at the start (the URDF text) |
//! | `/joint_states` | `idlearn.JointState` | one per step: names, q, qd, measured qdd, applied tau |
//! | `/joint_states/measured` | `idlearn.JointState` | one per step, on a realistic arm's sensors or drives: what the controller read, the reported tau |
//! | `/joint_targets` | `idlearn.JointTarget` | one per step, when the run has a joint reference |
//! | `/tool/position` | `idlearn.ToolTracking` | one per step: desired, actual, error, its norm |
//! | `/controller/saturation` | `idlearn.TorqueSaturation` | one per step |
//! | `/controller/offset` | `idlearn.JointVector` | one per step, learned controllers only (`w`) |
//! | `/controller/prediction` | `idlearn.JointVector` | one per step, learned controllers only (`f`) |
//! | `/controller/payload_estimate` | `idlearn.PayloadEstimate` | one per step, adaptive controller only |
//! | `/supervisor` | `idlearn.Supervisor` | one per step, supervised runs only: who commanded, the bounds the controller's command broke, the trips so far, its rate, its distance from the nominal command and the tracking error |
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

mod channels;
mod error;
mod frames;
mod run_log;
mod schemas;
mod writer;

pub use error::LogError;
pub use frames::UrdfTree;
pub(crate) use run_log::check_len;
pub use run_log::{
    JointReading, JointTarget, Robot, RunLogger, RunMetadata, RunStatus, Step, write_run_log,
};
pub use writer::part_path;

/// Topic names, for readers and tests.
pub mod topics {
    /// The URDF text.
    pub const ROBOT_DESCRIPTION: &str = "/robot_description";
    /// The plant's joint state and applied torque.
    pub const JOINT_STATES: &str = "/joint_states";
    /// What the controller read on a realistic arm: the sensors' joint state and the torque
    /// the drives reported.
    pub const JOINT_STATES_MEASURED: &str = "/joint_states/measured";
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
    /// The adaptive controller's payload estimate.
    pub const PAYLOAD_ESTIMATE: &str = "/controller/payload_estimate";
    /// The supervisor's step.
    pub const SUPERVISOR: &str = "/supervisor";
    /// Payload pick / release events.
    pub const PAYLOAD: &str = "/payload";
    /// Link poses for Foxglove's 3D panel.
    pub const TF: &str = "/tf";
}

/// Name of the metadata record written at the start.
pub const RUN_METADATA: &str = "idlearn.run";
/// Name of the metadata record written at the end.
pub const RUN_END_METADATA: &str = "idlearn.run_end";

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use std::collections::BTreeMap;
    use std::path::{Path, PathBuf};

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

    fn step<'a>(k: usize, time: f64, tau_commanded: &'a [f64], saturated: &'a [bool]) -> Step<'a> {
        Step {
            step: k,
            time,
            q: &[0.1],
            qd: &[0.0],
            qdd: &[0.0],
            tau: &[0.5],
            tau_commanded,
            saturated,
            target: None,
            tool_desired: [1.0, 2.0, 3.0],
            tool_actual: [1.0, 2.0, 3.0],
            offset: None,
            prediction: None,
            payload_estimate: None,
            payload_mass: 0.0,
            measured: None,
            supervisor: None,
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
        log.log_step(&step(0, 0.01, &[0.5], &[false])).unwrap();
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
            log.log_step(&step(0, 0.01, &[0.5], &[false])).unwrap();
            log.log_step(&step(1, 0.02, &[0.5], &[false])).unwrap();
        }
        let end = end_status(&path);
        assert_eq!(end["status"], "failed");
        assert_eq!(end["steps_logged"], "2");
    }

    #[test]
    fn time_must_increase_and_sizes_must_match() {
        let path = scratch("checks");
        let mut log = logger(&path);
        log.log_step(&step(0, 0.01, &[0.5], &[false])).unwrap();
        assert!(matches!(
            log.log_step(&step(1, 0.01, &[0.5], &[false])),
            Err(LogError::NonMonotonicTime { .. })
        ));
        assert!(matches!(
            log.log_step(&step(1, f64::NAN, &[0.5], &[false])),
            Err(LogError::NonMonotonicTime { .. })
        ));
        assert!(matches!(
            log.log_step(&step(1, 0.02, &[0.5, 0.5], &[false])),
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
    fn saturation_flags_are_the_steps_own() {
        // the plant's flags, not a rule of the logger's: a command past the limit that the
        // step does not flag is logged unflagged, and the other way round
        let path = scratch("saturation");
        let mut log = logger(&path);
        log.log_step(&step(0, 0.01, &[12.0], &[false])).unwrap();
        log.log_step(&step(1, 0.02, &[1.0], &[true])).unwrap();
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

    #[test]
    fn the_readings_have_their_own_channel_only_where_there_are_readings() {
        let messages = |measured: Option<JointReading<'static>>| {
            let path = scratch(if measured.is_some() {
                "measured"
            } else {
                "exact"
            });
            let mut log = logger(&path);
            for k in 0..2 {
                log.log_step(&Step {
                    measured,
                    ..step(k, 0.01 * (k + 1) as f64, &[0.5], &[false])
                })
                .unwrap();
            }
            log.finish(RunStatus::Complete).unwrap();
            let bytes = std::fs::read(&path).unwrap();
            mcap::MessageStream::new(&bytes)
                .unwrap()
                .map(Result::unwrap)
                .map(|m| {
                    let value = serde_json::from_slice::<serde_json::Value>(&m.data).unwrap();
                    (m.channel.topic.clone(), value)
                })
                .collect::<Vec<_>>()
        };
        let exact = messages(None);
        assert!(
            exact
                .iter()
                .all(|(t, _)| t != topics::JOINT_STATES_MEASURED)
        );
        let reading = JointReading {
            q: &[0.125],
            qd: &[-1.0],
            qdd: &[2.0],
            tau: &[0.75],
        };
        let read: Vec<_> = messages(Some(reading))
            .into_iter()
            .filter(|(t, _)| t == topics::JOINT_STATES_MEASURED)
            .map(|(_, v)| v)
            .collect();
        assert_eq!(read.len(), 2);
        for v in read {
            assert_eq!(v["position"], serde_json::json!([0.125]));
            assert_eq!(v["velocity"], serde_json::json!([-1.0]));
            assert_eq!(v["acceleration"], serde_json::json!([2.0]));
            assert_eq!(v["effort"], serde_json::json!([0.75]));
            assert_eq!(v["name"], serde_json::json!(["j1"]));
        }
    }
}
