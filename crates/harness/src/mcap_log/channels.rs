//! The per-step channels of a run's log, one writer each: [`StepWriter`] puts one step's
//! message on a channel, adding an optional channel on its first message.

use serde::Serialize;
use serde_json::Value;

use crate::closed_loop::supervisor::SupervisorStep;
use crate::mcap_log::schemas::{
    self, FrameTransformMsg, FrameTransformsMsg, JointStateMsg, JointTargetMsg, JointVectorMsg,
    PayloadEstimateMsg, PayloadEventMsg, Quat, SaturationMsg, SupervisorMsg, Time, ToolTrackingMsg,
    Vec3,
};
use crate::mcap_log::writer::McapFile;
use crate::mcap_log::{JointReading, JointTarget, LogError, Step, UrdfTree, topics};

/// The channel ids of a log; optional channels are added on first use.
#[derive(Debug)]
pub(super) struct Channels {
    pub(super) joint_states: u16,
    pub(super) tool: u16,
    pub(super) saturation: u16,
    pub(super) payload: u16,
    pub(super) tf: u16,
    pub(super) joint_targets: Option<u16>,
    pub(super) offset: Option<u16>,
    pub(super) prediction: Option<u16>,
    pub(super) payload_estimate: Option<u16>,
    pub(super) joint_states_measured: Option<u16>,
    pub(super) supervisor: Option<u16>,
}

impl Channels {
    /// Adds the channels every step writes to `file`; the optional ones wait for their first
    /// message.
    pub(super) fn add_to(file: &mut McapFile) -> Result<Channels, LogError> {
        Ok(Channels {
            joint_states: file.add_channel(topics::JOINT_STATES, schemas::joint_state())?,
            tool: file.add_channel(topics::TOOL_POSITION, schemas::tool_tracking())?,
            saturation: file.add_channel(topics::SATURATION, schemas::saturation())?,
            payload: file.add_channel(topics::PAYLOAD, schemas::payload_event())?,
            tf: file.add_channel(topics::TF, schemas::frame_transforms())?,
            joint_targets: None,
            offset: None,
            prediction: None,
            payload_estimate: None,
            joint_states_measured: None,
            supervisor: None,
        })
    }
}

/// One step's messages: the file they go to, the joint names they carry, and the step's
/// sequence number and log time.
pub(super) struct StepWriter<'a> {
    pub(super) file: &'a mut McapFile,
    pub(super) names: &'a [String],
    /// Sequence numbers count steps.
    pub(super) seq: u32,
    /// Nanoseconds since the run's start.
    pub(super) log_time: u64,
}

impl StepWriter<'_> {
    fn timestamp(&self) -> Time {
        Time::from_nanos(self.log_time)
    }

    fn put<T: Serialize>(
        &mut self,
        channel: u16,
        topic: &'static str,
        msg: &T,
    ) -> Result<(), LogError> {
        self.file.put(channel, topic, self.seq, self.log_time, msg)
    }

    /// The id of an optional channel, added to the file on its first message.
    fn optional_channel(
        &mut self,
        slot: &mut Option<u16>,
        topic: &str,
        schema: fn() -> (&'static str, Value),
    ) -> Result<u16, LogError> {
        match *slot {
            Some(id) => Ok(id),
            None => Ok(*slot.insert(self.file.add_channel(topic, schema())?)),
        }
    }

    /// `/payload`: an event when the payload mass differs from `last_mass` (the first step's
    /// is `initial`), which then becomes the step's mass.
    pub(super) fn payload_event(
        &mut self,
        channel: u16,
        last_mass: &mut Option<f64>,
        s: &Step<'_>,
    ) -> Result<(), LogError> {
        if *last_mass == Some(s.payload_mass) {
            return Ok(());
        }
        let previous_mass = last_mass.unwrap_or(0.0);
        let event = match *last_mass {
            None => "initial",
            Some(_) if s.payload_mass > previous_mass => "pick",
            Some(_) if s.payload_mass < previous_mass => "release",
            Some(_) => "change",
        };
        let msg = PayloadEventMsg {
            timestamp: self.timestamp(),
            step: s.step,
            event,
            mass: s.payload_mass,
            previous_mass,
        };
        self.put(channel, topics::PAYLOAD, &msg)?;
        *last_mass = Some(s.payload_mass);
        Ok(())
    }

    /// `/joint_states`: the plant's state and the applied torque.
    pub(super) fn joint_state(&mut self, channel: u16, s: &Step<'_>) -> Result<(), LogError> {
        let msg = JointStateMsg {
            timestamp: self.timestamp(),
            name: self.names,
            position: s.q,
            velocity: s.qd,
            acceleration: s.qdd,
            effort: s.tau,
        };
        self.put(channel, topics::JOINT_STATES, &msg)
    }

    /// `/joint_states/measured`: what the controller read, the sensors' readings and the
    /// torque the drives reported, in `/joint_states`' schema.
    pub(super) fn measured_joint_state(
        &mut self,
        slot: &mut Option<u16>,
        m: &JointReading<'_>,
    ) -> Result<(), LogError> {
        let channel =
            self.optional_channel(slot, topics::JOINT_STATES_MEASURED, schemas::joint_state)?;
        let msg = JointStateMsg {
            timestamp: self.timestamp(),
            name: self.names,
            position: m.q,
            velocity: m.qd,
            acceleration: m.qdd,
            effort: m.tau,
        };
        self.put(channel, topics::JOINT_STATES_MEASURED, &msg)
    }

    /// `/joint_targets`: the joint-space reference.
    pub(super) fn joint_target(
        &mut self,
        slot: &mut Option<u16>,
        t: &JointTarget<'_>,
    ) -> Result<(), LogError> {
        let channel = self.optional_channel(slot, topics::JOINT_TARGETS, schemas::joint_target)?;
        let msg = JointTargetMsg {
            timestamp: self.timestamp(),
            name: self.names,
            position: t.q,
            velocity: t.qd,
            acceleration: t.qdd,
        };
        self.put(channel, topics::JOINT_TARGETS, &msg)
    }

    /// `/tool/position`: desired and actual tool position and the error between them.
    pub(super) fn tool(&mut self, channel: u16, s: &Step<'_>) -> Result<(), LogError> {
        let [dx, dy, dz] = s.tool_desired;
        let [ax, ay, az] = s.tool_actual;
        let error = [dx - ax, dy - ay, dz - az];
        let msg = ToolTrackingMsg {
            timestamp: self.timestamp(),
            desired: s.tool_desired.into(),
            actual: s.tool_actual.into(),
            error: error.into(),
            error_norm: error.iter().map(|e| e * e).sum::<f64>().sqrt(),
        };
        self.put(channel, topics::TOOL_POSITION, &msg)
    }

    /// `/controller/saturation`: commanded and applied torque against the effort `limits`.
    pub(super) fn saturation(
        &mut self,
        channel: u16,
        s: &Step<'_>,
        limits: &[f64],
    ) -> Result<(), LogError> {
        let msg = SaturationMsg {
            timestamp: self.timestamp(),
            name: self.names,
            commanded: s.tau_commanded,
            applied: s.tau,
            limit: limits,
            saturated: s.saturated,
            any_saturated: s.saturated.iter().any(|s| *s),
        };
        self.put(channel, topics::SATURATION, &msg)
    }

    /// `/controller/offset` or `/controller/prediction` (`topic`): one value per joint.
    pub(super) fn joint_vector(
        &mut self,
        slot: &mut Option<u16>,
        topic: &'static str,
        value: &[f64],
    ) -> Result<(), LogError> {
        let channel = self.optional_channel(slot, topic, schemas::joint_vector)?;
        let msg = JointVectorMsg {
            timestamp: self.timestamp(),
            name: self.names,
            value,
        };
        self.put(channel, topic, &msg)
    }

    /// `/controller/payload_estimate`: mass (kg) and centre of mass in the tool frame (m).
    pub(super) fn payload_estimate(
        &mut self,
        slot: &mut Option<u16>,
        [mass, x, y, z]: [f64; 4],
    ) -> Result<(), LogError> {
        let topic = topics::PAYLOAD_ESTIMATE;
        let channel = self.optional_channel(slot, topic, schemas::payload_estimate)?;
        let msg = PayloadEstimateMsg {
            timestamp: self.timestamp(),
            mass,
            center_of_mass: Vec3 { x, y, z },
        };
        self.put(channel, topic, &msg)
    }

    /// `/supervisor`: who commanded the step, what the controller's command broke and how
    /// close it came.
    pub(super) fn supervisor(
        &mut self,
        slot: &mut Option<u16>,
        s: &SupervisorStep,
    ) -> Result<(), LogError> {
        let channel = self.optional_channel(slot, topics::SUPERVISOR, schemas::supervisor)?;
        let tripped: Vec<&str> = s.tripped.iter().map(|b| b.name()).collect();
        let msg = SupervisorMsg {
            timestamp: self.timestamp(),
            mode: s.mode,
            tripped: &tripped,
            trips: s.trips,
            slew: s.slew,
            model: s.model,
            tracking: s.tracking,
        };
        self.put(channel, topics::SUPERVISOR, &msg)
    }

    /// `/tf`: every joint's child frame in its parent frame at the joint positions `q`.
    pub(super) fn transforms(
        &mut self,
        channel: u16,
        tree: &UrdfTree,
        q: &[f64],
    ) -> Result<(), LogError> {
        let timestamp = self.timestamp();
        let transforms: Vec<FrameTransformMsg<'_>> = (0..tree.len())
            .map(|i| {
                let (parent, child) = tree.edge(i);
                let pose = tree.parent_from_child(i, q);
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
        let msg = FrameTransformsMsg {
            transforms: &transforms,
        };
        self.put(channel, topics::TF, &msg)
    }
}
