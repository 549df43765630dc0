//! Rigid-body dynamics of fixed-base kinematic trees with 1-DoF joints, built from URDF, after
//! Featherstone's *Rigid Body Dynamics Algorithms* (RBDA, 2008) and Pinocchio's model/data
//! split: a [`Model`] (never mutated by an algorithm) and a [`Data`] holding every result and
//! workspace, so that no algorithm call allocates.
//!
//! # Notation
//! - `q`, `qd`, `qdd`, `tau`: joint positions (rad or m), velocities, accelerations and
//!   torques/forces (N·m or N), each a slice of length [`Model::nq`] in the order of
//!   [`Model::joint_names`].
//! - Poses are named `a_from_b` (`world_from_body`, `parent_from_joint`): they map coordinates
//!   in frame `b` to coordinates in frame `a`.
//! - Spatial 6-vectors are `[angular; linear]` (Featherstone); Pinocchio uses
//!   `[linear; angular]`, so cross-checks permute.
//! - The dynamics are `tau = M(q) qdd + C(q, qd) qd + g(q)`; `nle = C(q, qd) qd + g(q)`.
//!   `M` includes the joints' armature (reflected rotor inertia, [`Model::armature`]) on its
//!   diagonal.
//! - The world is the URDF root link; gravity is given in it ([`Model::gravity`]).
//!
//! # Example
//! ```
//! # fn main() -> Result<(), dynamics::DynamicsError> {
//! let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/ur5/ur5.urdf");
//! let model = dynamics::Model::from_urdf_file(path, "tool0")?;
//! let mut data = dynamics::Data::new(&model);
//! let q = [0.1, -1.2, 1.0, -0.5, 1.4, 0.3];
//! let g = dynamics::gravity(&model, &mut data, &q)?.clone();
//! let tau = dynamics::rnea(&model, &mut data, &q, &[0.0; 6], &[0.0; 6])?;
//! assert!((tau - g).norm() < 1e-12);
//! # Ok(())
//! # }
//! ```

mod check;
mod coriolis;
mod crba;
mod data;
mod description;
mod energy;
mod error;
mod forward_dynamics;
mod friction;
mod jacobian;
mod joint;
mod kinematics;
mod locked;
mod log_cholesky;
mod model;
mod parameters;
mod regressor;
mod rnea;
mod spatial;
mod trig;
mod urdf;

pub use check::{ArgumentError, check_finite, check_len, check_vector};
pub use coriolis::coriolis_matrix;
pub use crba::crba;
pub use data::Data;
pub use energy::{kinetic_energy, potential_energy};
pub use error::DynamicsError;
pub use forward_dynamics::forward_dynamics;
pub use friction::FrictionModel;
pub use jacobian::tool_jacobian;
pub use kinematics::forward_kinematics;
pub use locked::{LockReason, LockedJoint};
pub use log_cholesky::{InertiaSpread, LogCholesky};
pub use model::{
    Body, DEFAULT_GRAVITY, Frame, JointKind, JointLimits, Model, Payload, RigidInertia,
};
pub use parameters::{InertialParameters, dynamic_parameters};
pub use regressor::{
    PARAMETERS_PER_BODY, joint_torque_regressor, slotine_li_regressor, slotine_li_torque,
};
pub use rnea::{gravity, nonlinear_effects, rnea};
