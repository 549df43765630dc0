//! JSON Schemas (encoding `jsonschema`) of every channel, and the serde types of their messages
//! (encoding `json`).
//!
//! `foxglove.FrameTransforms` follows Foxglove's published schema of that name (a `transforms`
//! array of `{timestamp {sec, nsec}, parent_frame_id, child_frame_id, translation {x, y, z},
//! rotation {x, y, z, w}}`), which the 3D panel recognises by the schema name.
//! `std_msgs/String` is the ROS message `{data: string}` that carries a URDF on
//! `/robot_description`. The `idlearn.*` schemas are ours.

use serde::Serialize;
use serde_json::{Value, json};

/// A time stamp as Foxglove and ROS write it.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Time {
    /// Whole seconds.
    pub sec: u64,
    /// Nanoseconds, `0..1e9`.
    pub nsec: u32,
}

impl Time {
    /// Splits nanoseconds since the log epoch.
    pub fn from_nanos(ns: u64) -> Time {
        Time {
            sec: ns / 1_000_000_000,
            nsec: (ns % 1_000_000_000) as u32,
        }
    }
}

/// A 3-vector `{x, y, z}` (`foxglove.Vector3`).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Vec3 {
    /// x (m).
    pub x: f64,
    /// y (m).
    pub y: f64,
    /// z (m).
    pub z: f64,
}

impl From<[f64; 3]> for Vec3 {
    fn from([x, y, z]: [f64; 3]) -> Vec3 {
        Vec3 { x, y, z }
    }
}

/// A unit quaternion `{x, y, z, w}` (`foxglove.Quaternion`).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Quat {
    /// i component.
    pub x: f64,
    /// j component.
    pub y: f64,
    /// k component.
    pub z: f64,
    /// Real part.
    pub w: f64,
}

/// `/joint_states` (`idlearn.JointState`): measured joint state and applied torque.
#[derive(Debug, Serialize)]
pub struct JointStateMsg<'a> {
    pub(super) timestamp: Time,
    pub(super) name: &'a [String],
    pub(super) position: &'a [f64],
    pub(super) velocity: &'a [f64],
    pub(super) acceleration: &'a [f64],
    pub(super) effort: &'a [f64],
}

/// `/joint_targets` (`idlearn.JointTarget`): the reference trajectory in joint space.
#[derive(Debug, Serialize)]
pub struct JointTargetMsg<'a> {
    pub(super) timestamp: Time,
    pub(super) name: &'a [String],
    pub(super) position: &'a [f64],
    pub(super) velocity: &'a [f64],
    pub(super) acceleration: &'a [f64],
}

/// `/tool/position` (`idlearn.ToolTracking`): desired vs actual tool position and the error.
#[derive(Debug, Serialize)]
pub struct ToolTrackingMsg {
    pub(super) timestamp: Time,
    pub(super) desired: Vec3,
    pub(super) actual: Vec3,
    pub(super) error: Vec3,
    pub(super) error_norm: f64,
}

/// `/controller/offset` and `/controller/prediction` (`idlearn.JointVector`).
#[derive(Debug, Serialize)]
pub struct JointVectorMsg<'a> {
    pub(super) timestamp: Time,
    pub(super) name: &'a [String],
    pub(super) value: &'a [f64],
}

/// `/controller/payload_estimate` (`idlearn.PayloadEstimate`).
#[derive(Debug, Serialize)]
pub struct PayloadEstimateMsg {
    pub(super) timestamp: Time,
    pub(super) mass: f64,
    pub(super) center_of_mass: Vec3,
}

/// `/controller/saturation` (`idlearn.TorqueSaturation`).
#[derive(Debug, Serialize)]
pub struct SaturationMsg<'a> {
    pub(super) timestamp: Time,
    pub(super) name: &'a [String],
    pub(super) commanded: &'a [f64],
    pub(super) applied: &'a [f64],
    pub(super) limit: &'a [f64],
    pub(super) saturated: &'a [bool],
    pub(super) any_saturated: bool,
}

/// `/payload` (`idlearn.PayloadEvent`): one message when the run starts and one per change.
#[derive(Debug, Serialize)]
pub struct PayloadEventMsg {
    pub(super) timestamp: Time,
    pub(super) step: usize,
    pub(super) event: &'static str,
    pub(super) mass: f64,
    pub(super) previous_mass: f64,
}

/// `/supervisor` (`idlearn.Supervisor`).
#[derive(Debug, Serialize)]
pub struct SupervisorMsg<'a> {
    pub(super) timestamp: Time,
    pub(super) mode: crate::closed_loop::supervisor::Mode,
    pub(super) tripped: &'a [&'a str],
    pub(super) trips: usize,
    pub(super) slew: Option<f64>,
    pub(super) model: Option<f64>,
    pub(super) tracking: f64,
}

/// One element of `foxglove.FrameTransforms`.
#[derive(Debug, Serialize)]
pub struct FrameTransformMsg<'a> {
    pub(super) timestamp: Time,
    pub(super) parent_frame_id: &'a str,
    pub(super) child_frame_id: &'a str,
    pub(super) translation: Vec3,
    pub(super) rotation: Quat,
}

/// `/tf` (`foxglove.FrameTransforms`).
#[derive(Debug, Serialize)]
pub struct FrameTransformsMsg<'a> {
    pub(super) transforms: &'a [FrameTransformMsg<'a>],
}

/// `/robot_description` (`std_msgs/String`).
#[derive(Debug, Serialize)]
pub struct StringMsg<'a> {
    pub(super) data: &'a str,
}

fn time_schema() -> Value {
    json!({
        "type": "object", "title": "time",
        "properties": {
            "sec": {"type": "integer", "minimum": 0},
            "nsec": {"type": "integer", "minimum": 0, "maximum": 999_999_999}
        },
        "required": ["sec", "nsec"]
    })
}

fn number_array(description: &str) -> Value {
    json!({"type": "array", "items": {"type": "number"}, "description": description})
}

fn names() -> Value {
    json!({"type": "array", "items": {"type": "string"}, "description": "joint names, in the order of q"})
}

fn vector3(title: &str, description: &str) -> Value {
    json!({
        "title": title, "description": description, "type": "object",
        "properties": {"x": {"type": "number"}, "y": {"type": "number"}, "z": {"type": "number"}},
        "required": ["x", "y", "z"]
    })
}

fn object(title: &str, description: &str, properties: Value) -> Value {
    let required: Vec<String> = properties
        .as_object()
        .map(|p| p.keys().cloned().collect())
        .unwrap_or_default();
    json!({
        "title": title, "description": description, "type": "object",
        "properties": properties, "required": required
    })
}

/// Schema name and JSON Schema of `/joint_states`.
pub fn joint_state() -> (&'static str, Value) {
    let name = "idlearn.JointState";
    let props = json!({
        "timestamp": time_schema(),
        "name": names(),
        "position": number_array("q (rad)"),
        "velocity": number_array("qd (rad/s)"),
        "acceleration": number_array("measured qdd (rad/s^2)"),
        "effort": number_array("applied joint torque tau (N m), after saturation"),
    });
    (
        name,
        object(name, "Measured joint state and applied torque", props),
    )
}

/// Schema name and JSON Schema of `/joint_targets`.
pub fn joint_target() -> (&'static str, Value) {
    let name = "idlearn.JointTarget";
    let props = json!({
        "timestamp": time_schema(),
        "name": names(),
        "position": number_array("q_d (rad)"),
        "velocity": number_array("qd_d (rad/s)"),
        "acceleration": number_array("qdd_d (rad/s^2)"),
    });
    (
        name,
        object(name, "Reference trajectory in joint space", props),
    )
}

/// Schema name and JSON Schema of `/tool/position`.
pub fn tool_tracking() -> (&'static str, Value) {
    let name = "idlearn.ToolTracking";
    let props = json!({
        "timestamp": time_schema(),
        "desired": vector3("foxglove.Vector3", "desired tool position in the world frame (m)"),
        "actual": vector3("foxglove.Vector3", "actual tool position in the world frame (m)"),
        "error": vector3("foxglove.Vector3", "desired - actual (m)"),
        "error_norm": {"type": "number", "description": "|desired - actual| (m), the Table III integrand"},
    });
    (name, object(name, "Tool position tracking", props))
}

/// Schema name and JSON Schema of `/controller/offset` and `/controller/prediction`.
pub fn joint_vector() -> (&'static str, Value) {
    let name = "idlearn.JointVector";
    let props = json!({
        "timestamp": time_schema(),
        "name": names(),
        "value": number_array("one value per joint (N m)"),
    });
    (name, object(name, "A per-joint torque vector", props))
}

/// Schema name and JSON Schema of `/controller/payload_estimate`.
pub fn payload_estimate() -> (&'static str, Value) {
    let name = "idlearn.PayloadEstimate";
    let props = json!({
        "timestamp": time_schema(),
        "mass": {"type": "number", "description": "estimated payload mass (kg)"},
        "center_of_mass": vector3("foxglove.Vector3", "estimated centre of mass in the tool frame (m)"),
    });
    (
        name,
        object(name, "An adaptive controller's payload estimate", props),
    )
}

/// Schema name and JSON Schema of `/controller/saturation`.
pub fn saturation() -> (&'static str, Value) {
    let name = "idlearn.TorqueSaturation";
    let props = json!({
        "timestamp": time_schema(),
        "name": names(),
        "commanded": number_array("controller output before clamping (N m)"),
        "applied": number_array("torque sent to the plant (N m)"),
        "limit": number_array("URDF effort limit (N m)"),
        "saturated": {"type": "array", "items": {"type": "boolean"}, "description": "|commanded| > limit"},
        "any_saturated": {"type": "boolean"},
    });
    (
        name,
        object(name, "Torque saturation against the effort limits", props),
    )
}

/// Schema name and JSON Schema of `/supervisor`.
pub fn supervisor() -> (&'static str, Value) {
    let name = "idlearn.Supervisor";
    let props = json!({
        "timestamp": time_schema(),
        "mode": {"type": "string", "enum": ["primary", "fallback", "returning"],
            "description": "who commanded the step: the controller, the fallback, or the controller again while the command moves back to its own"},
        "tripped": {"type": "array", "items": {"type": "string", "enum": ["slew", "model", "tracking"]},
            "description": "the bounds the controller's command broke this step (a trip)"},
        "trips": {"type": "integer", "minimum": 0, "description": "trips so far, this step's included"},
        "slew": {"type": ["number", "null"], "description": "max over joints of |tau - tau_last| / (effort limit * dt) (1/s), null where not checked"},
        "model": {"type": ["number", "null"], "description": "max over joints of |tau - RNEA(q, qd, qdd_ref)| / effort limit, null while the controller is frozen"},
        "tracking": {"type": "number", "description": "max over joints of |q - q_d| (rad)"},
    });
    (name, object(name, "The supervisor's step", props))
}

/// Schema name and JSON Schema of `/payload`.
pub fn payload_event() -> (&'static str, Value) {
    let name = "idlearn.PayloadEvent";
    let props = json!({
        "timestamp": time_schema(),
        "step": {"type": "integer", "minimum": 0},
        "event": {"type": "string", "enum": ["initial", "pick", "release", "change"]},
        "mass": {"type": "number", "description": "payload mass held from this step on (kg)"},
        "previous_mass": {"type": "number", "description": "payload mass before (kg)"},
    });
    (
        name,
        object(name, "Payload held at the tool changed", props),
    )
}

/// Schema name and JSON Schema of `/tf` (Foxglove's `foxglove.FrameTransforms`).
pub fn frame_transforms() -> (&'static str, Value) {
    let transform = json!({
        "title": "foxglove.FrameTransform",
        "description": "Pose of a child frame in its parent frame",
        "type": "object",
        "properties": {
            "timestamp": time_schema(),
            "parent_frame_id": {"type": "string"},
            "child_frame_id": {"type": "string"},
            "translation": vector3("foxglove.Vector3", "child origin in the parent frame"),
            "rotation": {
                "title": "foxglove.Quaternion", "type": "object",
                "properties": {
                    "x": {"type": "number"}, "y": {"type": "number"},
                    "z": {"type": "number"}, "w": {"type": "number"}
                },
                "required": ["x", "y", "z", "w"]
            }
        },
        "required": ["timestamp", "parent_frame_id", "child_frame_id", "translation", "rotation"]
    });
    let name = "foxglove.FrameTransforms";
    let schema = json!({
        "title": name,
        "description": "An array of FrameTransform messages",
        "type": "object",
        "properties": {"transforms": {"type": "array", "items": transform}},
        "required": ["transforms"]
    });
    (name, schema)
}

/// Schema name and JSON Schema of `/robot_description`.
pub fn string() -> (&'static str, Value) {
    let name = "std_msgs/String";
    let props = json!({"data": {"type": "string", "description": "the URDF text"}});
    (
        name,
        object(name, "A string (here the robot's URDF)", props),
    )
}
