//! Pre-allocated results and workspaces of the algorithms (the *data* half of Pinocchio's
//! model/data split): built once per model, so that no algorithm call allocates.

use nalgebra::{DMatrix, DVector, Isometry3, Matrix6, Matrix6xX, Vector6};

use crate::model::Model;
use crate::spatial::{Force, Motion, SpatialInertia, Transform};

/// Outputs and scratch space for one [`Model`]. Public fields hold the latest result of the
/// algorithm named in their doc; the others are workspaces.
#[derive(Debug, Clone)]
pub struct Data {
    /// Joint torques/forces of [`crate::rnea`], `(nq)`.
    pub tau: DVector<f64>,
    /// Nonlinear effects `C(q, qd) qd + g(q)` of [`crate::nonlinear_effects`], `(nq)`.
    pub nle: DVector<f64>,
    /// Generalised gravity `g(q)` of [`crate::gravity`], `(nq)`.
    pub generalized_gravity: DVector<f64>,
    /// Joint-space mass matrix `M(q)` of [`crate::crba`], full and symmetric, `(nq x nq)`.
    pub mass_matrix: DMatrix<f64>,
    /// Coriolis matrix `C(q, qd)` of [`crate::coriolis_matrix`], `(nq x nq)`.
    pub coriolis: DMatrix<f64>,
    /// Regressor of [`crate::joint_torque_regressor`] or [`crate::slotine_li_regressor`],
    /// `(nq x 10 nq)`.
    pub regressor: DMatrix<f64>,
    /// Joint accelerations of [`crate::forward_dynamics`], `(nq)`.
    pub qdd: DVector<f64>,
    /// Pose of every body frame in the world, from [`crate::forward_kinematics`], `(nbodies)`.
    pub world_from_body: Vec<Isometry3<f64>>,
    /// Pose of the tool frame in the world, from [`crate::forward_kinematics`].
    pub world_from_tool: Isometry3<f64>,
    /// Geometric Jacobian of the tool from [`crate::tool_jacobian`], `(6 x nq)`, world frame,
    /// rows `[angular; linear]`, the linear rows being the velocity of the tool origin.
    pub tool_jacobian: Matrix6xX<f64>,

    /// parent_from_body at the current `q`, `(nbodies)`.
    pub(crate) parent_from_body: Vec<Transform>,
    /// world_from_body at the current `q`, `(nbodies)`.
    pub(crate) world: Vec<Transform>,
    /// Body spatial velocities in body coordinates, `(nbodies)`.
    pub(crate) v: Vec<Motion>,
    /// Reference velocities `J_i qd_r` of the Slotine–Li pass, body coordinates, `(nbodies)`.
    pub(crate) v_ref: Vec<Motion>,
    /// Body spatial accelerations (gravity included) in body coordinates, `(nbodies)`.
    pub(crate) a: Vec<Motion>,
    /// Forces transmitted across each joint, body coordinates, `(nbodies)`.
    pub(crate) f: Vec<Force>,
    /// Composite-rigid-body inertias, body coordinates, `(nbodies)`.
    pub(crate) composite: Vec<SpatialInertia>,
    /// `L` factor of `M = Lᵀ D L` with `D` on its diagonal, `(nq x nq)`.
    pub(crate) ltdl: DMatrix<f64>,
    /// World-frame motion subspaces `S_i` and their rates `Ṡ_i = v_i × S_i`, `(nbodies)`.
    pub(crate) s_world: Vec<Vector6<f64>>,
    pub(crate) sdot_world: Vec<Vector6<f64>>,
    /// Subtree sums of world-frame inertias `I_i` and of `(v_i ×*) I_i`, `(nbodies)`.
    pub(crate) subtree_inertia: Vec<Matrix6<f64>>,
    pub(crate) subtree_gyro: Vec<Matrix6<f64>>,
}

impl Data {
    /// Allocates every buffer for `model`.
    pub fn new(model: &Model) -> Data {
        let n = model.nq();
        Data {
            tau: DVector::zeros(n),
            nle: DVector::zeros(n),
            generalized_gravity: DVector::zeros(n),
            mass_matrix: DMatrix::zeros(n, n),
            coriolis: DMatrix::zeros(n, n),
            regressor: DMatrix::zeros(n, crate::PARAMETERS_PER_BODY * n),
            qdd: DVector::zeros(n),
            world_from_body: vec![Isometry3::identity(); n],
            world_from_tool: Isometry3::identity(),
            tool_jacobian: Matrix6xX::zeros(n),
            parent_from_body: vec![Transform::default(); n],
            world: vec![Transform::default(); n],
            v: vec![Motion::ZERO; n],
            v_ref: vec![Motion::ZERO; n],
            a: vec![Motion::ZERO; n],
            f: vec![Force::default(); n],
            composite: vec![SpatialInertia::ZERO; n],
            ltdl: DMatrix::zeros(n, n),
            s_world: vec![Vector6::zeros(); n],
            sdot_world: vec![Vector6::zeros(); n],
            subtree_inertia: vec![Matrix6::zeros(); n],
            subtree_gyro: vec![Matrix6::zeros(); n],
        }
    }

    /// Checks that `self` was built for a model with `m.nq()` coordinates.
    pub(crate) fn check(&self, m: &Model) -> Result<(), crate::ArgumentError> {
        crate::check::check_len("data (built for another model)", self.tau.len(), m.nq())
    }
}
