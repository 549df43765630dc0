//! What the plant reports after each step.

use nalgebra::{DVector, Isometry3};

/// The plant's state after the latest [`crate::Plant::step`] (or [`crate::Plant::reset`]).
/// Every joint-space vector has length `nq`, in the model's joint order; all of it is
/// allocated once, when the plant is built.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct State {
    /// Joint positions `q` (nq; rad or m). Revolute angles are unwrapped (not reduced to ±π).
    pub q: DVector<f64>,
    /// Joint velocities `qd` (nq; rad/s or m/s).
    pub qd: DVector<f64>,
    /// Measured joint accelerations (nq; rad/s² or m/s²): the backward finite difference
    /// `(qd_k − qd_{k−1}) / dt` over the last step, as the paper measures them. Zero after a reset.
    pub qdd: DVector<f64>,
    /// Joint torques or forces actually applied over the last step (nq; N·m or N): the command
    /// clamped to the URDF effort limits. Zero after a reset.
    pub tau_applied: DVector<f64>,
    /// Whether each joint's command exceeded its effort limit and was clamped on the last step.
    pub saturated: Vec<bool>,
    /// Pose of the tool frame in the world (root) frame.
    pub world_from_tool: Isometry3<f64>,
    /// Simulated time since the last reset (s), `step · dt`.
    pub time: f64,
    /// Steps taken since the last reset.
    pub step: u64,
}

impl State {
    pub(crate) fn zeros(nq: usize) -> Self {
        Self {
            q: DVector::zeros(nq),
            qd: DVector::zeros(nq),
            qdd: DVector::zeros(nq),
            tau_applied: DVector::zeros(nq),
            saturated: vec![false; nq],
            world_from_tool: Isometry3::identity(),
            time: 0.0,
            step: 0,
        }
    }

    /// Whether any joint saturated on the last step.
    pub fn any_saturated(&self) -> bool {
        self.saturated.iter().any(|&s| s)
    }
}
