//! The one error type of this crate.

use std::path::PathBuf;

/// Everything that can go wrong when building a [`crate::Model`] or calling an algorithm.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DynamicsError {
    /// The URDF file could not be read.
    #[error("cannot read URDF file {path}: {source}")]
    Io {
        /// The file that was opened.
        path: PathBuf,
        /// The underlying I/O error.
        source: std::io::Error,
    },
    /// The URDF text is not well-formed XML or does not follow the URDF schema.
    #[error("malformed URDF: {message}")]
    MalformedUrdf {
        /// The parser's message.
        message: String,
    },
    /// XML elements nest deeper than [`crate::Model::from_urdf_str`] accepts: URDF itself
    /// needs five levels, and the XML layer under urdf-rs recurses once per level, so an
    /// unbounded depth would overflow the stack.
    #[error("URDF element `<{element}>` is nested more than {limit} levels deep")]
    NestingTooDeep {
        /// The first element past the limit.
        element: String,
        /// The deepest nesting accepted.
        limit: usize,
    },
    /// Two links or two joints share a name.
    #[error("duplicate {what} name `{name}`")]
    DuplicateName {
        /// `"link"` or `"joint"`.
        what: &'static str,
        /// The repeated name.
        name: String,
    },
    /// A joint names a parent or child link that the URDF does not define.
    #[error("joint `{joint}` refers to undefined {role} link `{link}`")]
    MissingLink {
        /// The joint.
        joint: String,
        /// `"parent"` or `"child"`.
        role: &'static str,
        /// The undefined link name.
        link: String,
    },
    /// A link is the child of more than one joint.
    #[error("link `{link}` is the child of both `{first}` and `{second}`")]
    MultipleParents {
        /// The link.
        link: String,
        /// The first joint naming it as child.
        first: String,
        /// The second joint naming it as child.
        second: String,
    },
    /// The joints form a closed loop, so the links are not a tree.
    #[error("kinematic loop through link `{link}`")]
    KinematicLoop {
        /// A link on the loop.
        link: String,
    },
    /// More than one link has no parent joint.
    #[error("URDF has several root links: {roots:?}")]
    MultipleRoots {
        /// Every parentless link.
        roots: Vec<String>,
    },
    /// No link is parentless (or there are no links at all).
    #[error("URDF has no root link")]
    NoRoot,
    /// The joint type is not revolute, continuous, prismatic or fixed.
    #[error("joint `{joint}` has unsupported type `{kind}`")]
    UnsupportedJoint {
        /// The joint.
        joint: String,
        /// Its URDF type.
        kind: String,
    },
    /// A joint to lock, or the master a `<mimic>` names, is not a joint of the URDF.
    #[error("no joint `{name}` in the URDF ({what})")]
    UnknownJoint {
        /// The name given.
        name: String,
        /// Where it was named.
        what: String,
    },
    /// A joint cannot be locked: it is not movable, or it is a mimic joint (its master is).
    #[error("cannot lock joint `{joint}`: {reason}")]
    CannotLock {
        /// The joint.
        joint: String,
        /// Why not.
        reason: String,
    },
    /// A moving body (its link plus every link fixed to it) has zero total mass.
    #[error("moving body `{link}` has no mass (no <inertial> on it or on its fixed children)")]
    MasslessBody {
        /// The body's link.
        link: String,
    },
    /// A mass is negative, zero where it must be positive, or a payload mass is negative.
    #[error("{what}: mass {mass} must be positive")]
    NonPositiveMass {
        /// The body or payload.
        what: String,
        /// The offending mass (kg).
        mass: f64,
    },
    /// A rotational inertia is not symmetric positive definite (semi-definite for a payload).
    #[error("{what}: inertia is not symmetric positive definite (eigenvalues {eigenvalues:?})")]
    InertiaNotPositiveDefinite {
        /// The body or payload.
        what: String,
        /// Eigenvalues of its symmetric part (kg·m²).
        eigenvalues: [f64; 3],
    },
    /// The principal moments violate `I_a <= I_b + I_c`, which every physical body satisfies.
    #[error("{what}: principal moments {principal:?} break the triangle inequality")]
    TriangleInequality {
        /// The body or payload.
        what: String,
        /// The principal moments (kg·m²).
        principal: [f64; 3],
    },
    /// An argument or a model value is NaN or infinite, or a joint-space vector has the wrong
    /// length.
    #[error(transparent)]
    Argument(#[from] crate::ArgumentError),
    /// A joint axis is zero or not unit length.
    #[error("joint `{joint}`: axis {axis:?} is not a unit vector")]
    BadAxis {
        /// The joint.
        joint: String,
        /// The axis as given.
        axis: [f64; 3],
    },
    /// A joint parameter is out of range (negative friction or damping, non-positive effort or
    /// velocity limit, lower limit above upper limit).
    #[error("joint `{joint}`: {what} = {value} is out of range")]
    InvalidJointParameter {
        /// The joint.
        joint: String,
        /// Which parameter.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// Bodies are not in topological order (a parent index must be smaller than its child's).
    #[error("body {body} has parent {parent}, which is not an earlier body")]
    BadTopology {
        /// The body index.
        body: usize,
        /// Its parent index.
        parent: usize,
    },
    /// The model has no moving body.
    #[error("model has no moving joint")]
    NoMovingJoint,
    /// The requested tool frame is not a link of the URDF.
    #[error("tool frame `{name}` is not a link of the URDF")]
    UnknownToolFrame {
        /// The requested name.
        name: String,
    },
    /// The tool frame is fixed to the root, so it cannot carry a payload or have a Jacobian.
    #[error("tool frame `{name}` is rigidly attached to the fixed root")]
    ToolOnRoot {
        /// The requested name.
        name: String,
    },
    /// A body index is not one of the model's bodies.
    #[error("there is no body {body}: the model has {nbodies} bodies")]
    NoSuchBody {
        /// The index given.
        body: usize,
        /// The number of bodies.
        nbodies: usize,
    },
    /// A perturbation spread is negative or not finite.
    #[error("inertia spread: {what} = {value} must be finite and >= 0")]
    InvalidSpread {
        /// The field of [`crate::InertiaSpread`].
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// The tool frame refers to a body index the model does not have.
    #[error("tool frame refers to body {body}, but the model has {nbodies} bodies")]
    BadToolBody {
        /// The index given.
        body: usize,
        /// The number of bodies.
        nbodies: usize,
    },
}
