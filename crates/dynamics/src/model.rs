//! The kinematic tree and its inertial parameters, built once from a URDF and never mutated by
//! an algorithm (the *model* half of Pinocchio's model/data split).
//!
//! Conventions (see the crate docs): every moving body owns exactly one 1-DoF joint, bodies are
//! stored in topological order (a parent's index is always smaller than its child's), and links
//! attached by fixed joints are merged into their moving ancestor.

use std::path::Path;

use nalgebra::{Isometry3, Matrix3, SymmetricEigen, Unit, Vector3};
use serde::{Deserialize, Serialize};

use crate::check::{check_finite, check_vector};
use crate::description::ModelDescription;
use crate::error::DynamicsError;
use crate::joint::JointModel;
use crate::locked::LockedJoint;
use crate::spatial::{SpatialInertia, Transform};

/// How a joint moves along (or about) its axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum JointKind {
    /// Rotation about the axis (URDF `revolute` and `continuous`), `q` in radians.
    Revolute,
    /// Translation along the axis (URDF `prismatic`), `q` in metres.
    Prismatic,
}

/// Position, velocity and effort limits of one joint, as the URDF `<limit>` gives them.
/// A `continuous` joint has infinite position limits.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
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
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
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
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Payload {
    /// Mass (kg); zero means no payload.
    pub mass: f64,
    /// Centre of mass in the tool frame (m).
    pub com_in_tool: Vector3<f64>,
    /// Rotational inertia about the payload's centre of mass, in tool-frame axes (kg·m²).
    pub inertia_about_com: Matrix3<f64>,
}

/// One moving body and the joint that connects it to its parent.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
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
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Frame {
    /// Name of the URDF link that defines the frame.
    pub name: String,
    /// Index of the body the frame is attached to.
    pub body: usize,
    /// Placement of the frame in the body frame.
    pub body_from_frame: Isometry3<f64>,
}

/// Standard gravity in the world frame (m/s²), the default of [`Model::gravity`].
pub const DEFAULT_GRAVITY: Vector3<f64> = Vector3::new(0.0, 0.0, -9.81);

impl RigidInertia {
    /// Inertia of two rigidly joined bodies, expressed in `self`'s frame (parallel-axis theorem,
    /// RBDA (2.71)): masses add, centres of mass average by mass, and each rotational inertia is
    /// rotated into `self`'s axes and shifted to the joint centre of mass.
    pub fn combined(&self, other: &RigidInertia, self_from_other: &Isometry3<f64>) -> RigidInertia {
        let mass = self.mass + other.mass;
        let other_com = self_from_other.transform_point(&other.com.into()).coords;
        let com = if mass > 0.0 {
            (self.com * self.mass + other_com * other.mass) / mass
        } else {
            Vector3::zeros()
        };
        let rot = self_from_other.rotation.to_rotation_matrix();
        let shift = |m: f64, c: Vector3<f64>| {
            let d = (c - com).cross_matrix();
            -(d * d) * m
        };
        RigidInertia {
            mass,
            com,
            inertia_about_com: self.inertia_about_com
                + shift(self.mass, self.com)
                + rot.matrix() * other.inertia_about_com * rot.matrix().transpose()
                + shift(other.mass, other_com),
        }
    }

    /// The inertia of no body at all: zero mass and zero rotational inertia.
    pub fn zero() -> RigidInertia {
        RigidInertia {
            mass: 0.0,
            com: Vector3::zeros(),
            inertia_about_com: Matrix3::zeros(),
        }
    }
}

impl Payload {
    /// No payload (zero mass).
    pub fn none() -> Payload {
        Payload {
            mass: 0.0,
            com_in_tool: Vector3::zeros(),
            inertia_about_com: Matrix3::zeros(),
        }
    }

    /// A point mass at `com_in_tool` (tool frame, m).
    pub fn point_mass(mass: f64, com_in_tool: Vector3<f64>) -> Payload {
        Payload {
            mass,
            com_in_tool,
            inertia_about_com: Matrix3::zeros(),
        }
    }
}

/// A kinematic tree of 1-DoF bodies with its inertial parameters, a tool frame, gravity and a
/// payload: everything the algorithms read and never write.
///
/// It serialises as what defines it (name, bodies, tool frame, gravity, payload, armature) and
/// deserialises through [`Model::new`], so a stored model is checked like a built one and its
/// derived quantities are recomputed bit for bit.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(into = "ModelDescription", try_from = "ModelDescription")]
pub struct Model {
    name: String,
    bodies: Vec<Body>,
    tool: Frame,
    gravity: Vector3<f64>,
    payload: Payload,
    /// Reflected rotor inertia per joint, `(nq)` (kg·m² or kg), default zeros.
    armature: Vec<f64>,
    /// URDF joints held fixed (mimic joints, and those the caller locked), in file order.
    locked: Vec<LockedJoint>,
    /// Per-body joint models (same order as `bodies`).
    pub(crate) joints: Vec<JointModel>,
    /// Per-body spatial inertia in the body frame, payload folded into the tool's body.
    pub(crate) inertias: Vec<SpatialInertia>,
    /// The tool frame in its body's frame.
    pub(crate) body_from_tool: Transform,
}

impl Model {
    /// Validating constructor (used by the URDF builder and by tests that build chains in code).
    ///
    /// Checks: at least one body; topological order (every parent index smaller than its
    /// child's); unit, finite axes; finite placements; positive mass, finite centre of mass,
    /// inertia symmetric positive definite and satisfying the triangle inequality; friction and
    /// damping `>= 0`; effort and velocity limits `> 0`; `lower <= upper`; a tool body that exists.
    pub fn new(
        name: impl Into<String>,
        bodies: Vec<Body>,
        tool: Frame,
    ) -> Result<Model, DynamicsError> {
        if bodies.is_empty() {
            return Err(DynamicsError::NoMovingJoint);
        }
        for (i, b) in bodies.iter().enumerate() {
            validate_body(i, b)?;
        }
        if tool.body >= bodies.len() {
            return Err(DynamicsError::BadToolBody {
                body: tool.body,
                nbodies: bodies.len(),
            });
        }
        check_isometry(
            format!("tool frame `{}` placement", tool.name),
            &tool.body_from_frame,
        )?;
        let joints = bodies.iter().map(JointModel::new).collect();
        let bodies_len = bodies.len();
        let body_from_tool = Transform {
            rot: *tool.body_from_frame.rotation.to_rotation_matrix().matrix(),
            trans: tool.body_from_frame.translation.vector,
        };
        let mut model = Model {
            name: name.into(),
            bodies,
            tool,
            gravity: DEFAULT_GRAVITY,
            payload: Payload::none(),
            armature: vec![0.0; bodies_len],
            locked: Vec::new(),
            joints,
            inertias: Vec::new(),
            body_from_tool,
        };
        model.inertias = (0..model.bodies.len())
            .map(|i| {
                let r = model.body_inertia(i);
                SpatialInertia::from_com(r.mass, &r.com, &r.inertia_about_com)
            })
            .collect();
        Ok(model)
    }

    /// Builds the model from a URDF file; see [`Model::from_urdf_str`].
    pub fn from_urdf_file(
        path: impl AsRef<Path>,
        tool_frame: &str,
    ) -> Result<Model, DynamicsError> {
        Model::from_urdf_file_locking(path, tool_frame, &[])
    }

    /// [`Model::from_urdf_file`] with the joints of `locks` held at their positions; see
    /// [`Model::from_urdf_str_locking`].
    pub fn from_urdf_file_locking(
        path: impl AsRef<Path>,
        tool_frame: &str,
        locks: &[(String, f64)],
    ) -> Result<Model, DynamicsError> {
        let path = path.as_ref();
        let xml = std::fs::read_to_string(path).map_err(|source| DynamicsError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Model::from_urdf_str_locking(&xml, tool_frame, locks)
    }

    /// Builds the model from URDF text; `tool_frame` names the link that becomes
    /// [`Model::tool`]. Rules, as in Pinocchio's `buildModel` for a fixed base:
    /// - the single parentless link is the fixed world (links fixed to it are ignored);
    /// - `revolute`/`continuous` joints are revolute, `prismatic` prismatic; `floating`,
    ///   `planar` and `spherical` joints are [`DynamicsError::UnsupportedJoint`], and a type
    ///   name URDF does not know is [`DynamicsError::MalformedUrdf`];
    /// - a `<mimic>` joint is locked where the relation puts it with its master at 0 (its
    ///   `offset`), listed in [`Model::locked_joints`] with a [`LockedJoint::warning`];
    /// - a link on a `fixed` joint is merged into its nearest moving ancestor (inertia added,
    ///   placement folded into the next joint's `parent_from_joint`);
    /// - a link without `<inertial>` (or with mass 0 and zero inertia) is massless, which is
    ///   fine unless its whole moving body is massless ([`DynamicsError::MasslessBody`]);
    /// - bodies are numbered depth first from the root, children in file order;
    /// - axes are normalised; `continuous` joints have infinite position limits and, without
    ///   `<limit>`, infinite effort and velocity limits; no `<dynamics>` means zero friction
    ///   and damping.
    pub fn from_urdf_str(xml: &str, tool_frame: &str) -> Result<Model, DynamicsError> {
        crate::urdf::build(xml, tool_frame, &[])
    }

    /// [`Model::from_urdf_str`] with each joint of `locks` (name, position in rad or m) held
    /// at its position: a fixed joint to the dynamics, its displacement folded into the
    /// placement (Pinocchio's `buildReducedModel`). A mimic joint of a locked master is held
    /// at `multiplier · q_master + offset`. A name the URDF does not have is
    /// [`DynamicsError::UnknownJoint`]; a fixed or mimic joint, [`DynamicsError::CannotLock`].
    pub fn from_urdf_str_locking(
        xml: &str,
        tool_frame: &str,
        locks: &[(String, f64)],
    ) -> Result<Model, DynamicsError> {
        crate::urdf::build(xml, tool_frame, locks)
    }

    /// The URDF joints this model holds fixed, in file order: mimic joints and those the
    /// caller locked.
    pub fn locked_joints(&self) -> &[LockedJoint] {
        &self.locked
    }

    /// This model, recording `locked` as its locked joints (the URDF builder's last step).
    pub(crate) fn with_locked(mut self, locked: Vec<LockedJoint>) -> Model {
        self.locked = locked;
        self
    }

    /// The robot name (URDF `<robot name>`).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Number of joint coordinates; equals the number of velocity coordinates and of bodies.
    pub fn nq(&self) -> usize {
        self.bodies.len()
    }

    /// The moving bodies in topological order.
    pub fn bodies(&self) -> &[Body] {
        &self.bodies
    }

    /// Joint names in the order of `q`.
    pub fn joint_names(&self) -> impl Iterator<Item = &str> {
        self.bodies.iter().map(|b| b.joint_name.as_str())
    }

    /// The tool frame.
    pub fn tool(&self) -> &Frame {
        &self.tool
    }

    /// Gravity in the world frame (m/s²), default [`DEFAULT_GRAVITY`].
    pub fn gravity(&self) -> Vector3<f64> {
        self.gravity
    }

    /// Sets gravity (world frame, m/s²).
    pub fn set_gravity(&mut self, g: Vector3<f64>) -> Result<(), DynamicsError> {
        check_finite("gravity", g.as_slice())?;
        self.gravity = g;
        Ok(())
    }

    /// The payload held at the tool frame (default: none).
    pub fn payload(&self) -> &Payload {
        &self.payload
    }

    /// Replaces the payload. Mass must be `>= 0`; zero means no payload and the rest is ignored.
    /// The inertia about the payload's centre of mass must be symmetric positive semi-definite
    /// and satisfy the triangle inequality (a point mass has zero inertia).
    pub fn set_payload(&mut self, p: Payload) -> Result<(), DynamicsError> {
        check_finite("payload mass", &[p.mass])?;
        check_finite("payload centre of mass", p.com_in_tool.as_slice())?;
        check_finite("payload inertia", p.inertia_about_com.as_slice())?;
        if p.mass < 0.0 {
            return Err(DynamicsError::NonPositiveMass {
                what: "payload".into(),
                mass: p.mass,
            });
        }
        if p.mass > 0.0 {
            check_inertia("payload", &p.inertia_about_com, false)?;
        }
        self.payload = p;
        let i = self.tool.body;
        let r = self.body_inertia(i);
        self.inertias[i] = SpatialInertia::from_com(r.mass, &r.com, &r.inertia_about_com);
        Ok(())
    }

    /// The armature (reflected rotor inertia) of each joint, `(nq)`: kg·m² on a revolute joint,
    /// kg on a prismatic one (default zeros). It is the inertia `a_i` of a motor and gearbox
    /// that move with `qd_i` alone (Featherstone, RBDA ch. 9: a geared rotor's inertia
    /// reflected through its gear ratio; MuJoCo's `dof_armature`, Pinocchio's
    /// `model.armature`), so the dynamics become
    /// `tau = (M(q) + diag(a)) qdd + C(q, qd) qd + g(q)`: [`crate::crba`] adds `a_i` to
    /// `M_ii`, [`crate::rnea`] adds `a_i qdd_i` to `tau_i`, [`crate::kinetic_energy`] adds
    /// `½ a_i qd_i²`. The inertial-parameter regressors exclude it (see
    /// [`crate::joint_torque_regressor`]).
    pub fn armature(&self) -> &[f64] {
        &self.armature
    }

    /// Replaces the armature of every joint (see [`Model::armature`]): `nq` finite values,
    /// each `>= 0`.
    ///
    /// # Errors
    /// [`crate::ArgumentError::SizeMismatch`], [`crate::ArgumentError::NonFinite`], or
    /// [`DynamicsError::InvalidJointParameter`] for a negative value.
    pub fn set_armature(&mut self, armature: &[f64]) -> Result<(), DynamicsError> {
        check_vector("armature", armature, self.nq())?;
        if let Some(i) = armature.iter().position(|&a| a < 0.0) {
            return Err(DynamicsError::InvalidJointParameter {
                joint: self.bodies[i].joint_name.clone(),
                what: "armature",
                value: armature[i],
            });
        }
        self.armature.copy_from_slice(armature);
        Ok(())
    }

    /// Replaces the inertia of body `i` alone (merged fixed children included, payload
    /// excluded, as [`Body::inertia`]), checked as [`Model::new`] checks it; the payload stays
    /// folded into the tool's body.
    ///
    /// # Errors
    /// [`DynamicsError::NoSuchBody`] for `i >= nq()`; [`crate::ArgumentError::NonFinite`],
    /// [`DynamicsError::NonPositiveMass`], [`DynamicsError::InertiaNotPositiveDefinite`] or
    /// [`DynamicsError::TriangleInequality`] for an inertia [`Model::new`] would refuse.
    pub fn set_body_inertia(
        &mut self,
        i: usize,
        inertia: RigidInertia,
    ) -> Result<(), DynamicsError> {
        let nbodies = self.nq();
        let Some(body) = self.bodies.get(i) else {
            return Err(DynamicsError::NoSuchBody { body: i, nbodies });
        };
        let changed = Body {
            inertia,
            ..body.clone()
        };
        validate_body(i, &changed)?;
        self.bodies[i] = changed;
        let r = self.body_inertia(i);
        self.inertias[i] = SpatialInertia::from_com(r.mass, &r.com, &r.inertia_about_com);
        Ok(())
    }

    /// Inertia the algorithms use for body `i`: its own, plus the payload if body `i` holds the
    /// tool. Panics if `i >= nq()`.
    pub fn body_inertia(&self, i: usize) -> RigidInertia {
        let own = self.bodies[i].inertia;
        if i != self.tool.body || self.payload.mass == 0.0 {
            return own;
        }
        let payload = RigidInertia {
            mass: self.payload.mass,
            com: self.payload.com_in_tool,
            inertia_about_com: self.payload.inertia_about_com,
        };
        own.combined(&payload, &self.tool.body_from_frame)
    }
}

fn check_isometry(what: String, x: &Isometry3<f64>) -> Result<(), DynamicsError> {
    check_finite(what.clone(), x.translation.vector.as_slice())?;
    Ok(check_finite(what, x.rotation.coords.as_slice())?)
}

/// Symmetric, positive definite (semi-definite unless `strict`), and principal moments obeying
/// `I_a <= I_b + I_c`, each up to a relative tolerance for rounding in the input.
pub(crate) fn check_inertia(
    what: &str,
    inertia: &Matrix3<f64>,
    strict: bool,
) -> Result<(), DynamicsError> {
    let scale = inertia.abs().max().max(f64::MIN_POSITIVE);
    let tol = 1e-9 * scale;
    let eig = SymmetricEigen::new((inertia + inertia.transpose()) * 0.5).eigenvalues;
    let e = [eig[0], eig[1], eig[2]];
    let asymmetric = (inertia - inertia.transpose()).abs().max() > tol;
    let definite = if strict {
        e.iter().all(|&x| x > 0.0)
    } else {
        e.iter().all(|&x| x >= -tol)
    };
    if asymmetric || !definite {
        return Err(DynamicsError::InertiaNotPositiveDefinite {
            what: what.to_owned(),
            eigenvalues: e,
        });
    }
    let sum: f64 = e.iter().sum();
    if e.iter().any(|&x| x > sum - x + tol) {
        return Err(DynamicsError::TriangleInequality {
            what: what.to_owned(),
            principal: e,
        });
    }
    Ok(())
}

fn validate_body(i: usize, b: &Body) -> Result<(), DynamicsError> {
    let what = |s: &str| format!("body {i} (`{}`) {s}", b.link_name);
    if let Some(p) = b.parent
        && p >= i
    {
        return Err(DynamicsError::BadTopology { body: i, parent: p });
    }
    let axis = b.axis.into_inner();
    if !axis.iter().all(|x| x.is_finite()) || (axis.norm() - 1.0).abs() > 1e-9 {
        return Err(DynamicsError::BadAxis {
            joint: b.joint_name.clone(),
            axis: [axis.x, axis.y, axis.z],
        });
    }
    check_isometry(what("parent_from_joint"), &b.parent_from_joint)?;
    let l = &b.limits;
    check_finite(what("friction, damping"), &[b.friction, b.damping])?;
    let bad = |what: &'static str, value: f64| DynamicsError::InvalidJointParameter {
        joint: b.joint_name.clone(),
        what,
        value,
    };
    if b.friction < 0.0 {
        return Err(bad("friction", b.friction));
    }
    if b.damping < 0.0 {
        return Err(bad("damping", b.damping));
    }
    // Limits may be infinite (a continuous joint) but never NaN.
    if l.lower.is_nan() || l.upper.is_nan() || l.lower > l.upper {
        return Err(bad("lower limit", l.lower));
    }
    if l.effort.is_nan() || l.effort <= 0.0 {
        return Err(bad("effort limit", l.effort));
    }
    if l.velocity.is_nan() || l.velocity <= 0.0 {
        return Err(bad("velocity limit", l.velocity));
    }
    let inertia = &b.inertia;
    check_finite(what("mass"), &[inertia.mass])?;
    check_finite(what("centre of mass"), inertia.com.as_slice())?;
    check_finite(what("inertia"), inertia.inertia_about_com.as_slice())?;
    if inertia.mass <= 0.0 {
        return Err(DynamicsError::NonPositiveMass {
            what: what("").trim_end().to_owned(),
            mass: inertia.mass,
        });
    }
    check_inertia(what("").trim_end(), &inertia.inertia_about_com, true)
}
