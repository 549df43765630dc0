//! The kinematic tree and its inertial parameters, built once from a URDF and never mutated by
//! an algorithm (the *model* half of Pinocchio's model/data split).
//!
//! Conventions (see the crate docs): every moving body owns exactly one 1-DoF joint, bodies are
//! stored in topological order (a parent's index is always smaller than its child's), and links
//! attached by fixed joints are merged into their moving ancestor.

use nalgebra::{Isometry3, Matrix3, Unit, Vector3};

/// How a joint moves along (or about) its axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the axis (URDF `revolute` and `continuous`), `q` in radians.
    Revolute,
    /// Translation along the axis (URDF `prismatic`), `q` in metres.
    Prismatic,
}

/// Position, velocity and effort limits of one joint, as the URDF `<limit>` gives them.
/// A `continuous` joint has infinite position limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    /// Lower position limit (rad or m).
    pub lower: f64,
    /// Upper position limit (rad or m).
    pub upper: f64,
    /// Largest absolute effort (N·m or N).
    pub effort: f64,
    /// Largest absolute velocity (rad/s or m/s).
    pub velocity: f64,
}

/// Mass, centre of mass and rotational inertia of a rigid body, in the body's own frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidInertia {
    /// Mass (kg), positive.
    pub mass: f64,
    /// Centre of mass in the body frame (m).
    pub com: Vector3<f64>,
    /// Rotational inertia about the centre of mass, in body-frame axes (kg·m²),
    /// symmetric positive definite and satisfying the triangle inequality.
    pub inertia_about_com: Matrix3<f64>,
}

/// A payload rigidly held at the tool frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Payload {
    /// Mass (kg); zero means no payload.
    pub mass: f64,
    /// Centre of mass in the tool frame (m).
    pub com_in_tool: Vector3<f64>,
    /// Rotational inertia about the payload's centre of mass, in tool-frame axes (kg·m²).
    pub inertia_about_com: Matrix3<f64>,
}

/// One moving body and the joint that connects it to its parent.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// Name of the URDF joint that moves this body.
    pub joint_name: String,
    /// Name of the URDF link this body is (fixed-joint children merged into it).
    pub link_name: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Index of the parent body, `None` when the parent is the fixed root link (the world frame).
    pub parent: Option<usize>,
    /// Placement of the joint frame in the parent body's frame (the URDF joint `<origin>`, with any
    /// fixed joints between the two moving bodies folded in). At `q = 0` the body frame equals
    /// the joint frame.
    pub parent_from_joint: Isometry3<f64>,
    /// Joint axis in the joint (= body) frame, unit length.
    pub axis: Unit<Vector3<f64>>,
    /// Position, velocity and effort limits.
    pub limits: JointLimits,
    /// Coulomb friction torque/force from the URDF `<dynamics friction>` (N·m or N), non-negative.
    pub friction: f64,
    /// Viscous damping from the URDF `<dynamics damping>` (N·m·s/rad or N·s/m), non-negative.
    pub damping: f64,
    /// Inertia of this body alone (merged fixed children included, payload excluded), body frame.
    pub inertia: RigidInertia,
}

/// A frame rigidly attached to a body (e.g. `tool0`).
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Name of the URDF link that defines the frame.
    pub name: String,
    /// Index of the body the frame is attached to.
    pub body: usize,
    /// Placement of the frame in the body frame.
    pub body_from_frame: Isometry3<f64>,
}
