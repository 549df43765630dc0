//! What a run leaves: its metrics and, when asked for, every per-step signal.

use serde::{Deserialize, Serialize};

use crate::closed_loop::metrics::TrackingMetrics;
use crate::closed_loop::supervisor::{Supervision, SupervisorStep};
use crate::recipe::controller_id::ControllerId;

/// Per-step signals of one run, row-major `steps × nq` (or `steps × 3`) arrays.
///
/// Row `k` is control step `k` and its outcome: the state *after* the step (`time = (k+1)·dt`,
/// `q`, `qd`, `p_actual`) next to the desired motion at that same time (`q_desired`, ...,
/// `p_desired`); the acceleration measured over the step; the command of step `k`, what the
/// plant applied and whether it saturated; and the controller's internals of step `k`, which it
/// computed from the state and desired motion of row `k − 1` (the initial state for `k = 0`):
/// its reference acceleration and prediction, and its offset after the step's update (so
/// `tau_command_k = prediction_k + offset_{k−1}`, paper eq. 13).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StepLog {
    /// Joints per row.
    pub nq: usize,
    /// Joint names, in column order.
    pub joint_names: Vec<String>,
    /// Time after the step (s).
    pub time: Vec<f64>,
    /// Joint positions after the step (rad).
    pub q: Vec<f64>,
    /// Joint velocities after the step (rad/s).
    pub qd: Vec<f64>,
    /// Acceleration measured over the step, finite difference of `qd` (rad/s²).
    pub qdd: Vec<f64>,
    /// Desired positions at `time` (rad).
    pub q_desired: Vec<f64>,
    /// Desired velocities at `time` (rad/s).
    pub qd_desired: Vec<f64>,
    /// Desired accelerations at `time` (rad/s²).
    pub qdd_desired: Vec<f64>,
    /// The controller's reference acceleration of step `k` (rad/s²).
    pub qdd_reference: Vec<f64>,
    /// Torque command of step `k` (N·m).
    pub tau_command: Vec<f64>,
    /// Torque the plant applied, the command clamped to the effort limits (N·m).
    pub tau_applied: Vec<f64>,
    /// Whether each joint's command was clamped.
    pub saturated: Vec<bool>,
    /// The learned controller's offset `w` after step `k`'s update, paper eq. 12 (N·m); zeros
    /// for backstepping.
    pub offset: Vec<f64>,
    /// The network's prediction `f(q, qd, qdd_ref)` (N·m); zeros where there is none.
    pub prediction: Vec<f64>,
    /// An adaptive controller's payload estimate after step `k`'s update: mass (kg) and
    /// centre of mass in the tool frame (m), `steps × 4`; empty for other controllers.
    pub payload_estimate: Vec<f64>,
    /// `FK(q_desired)`, tool origin in the world (m), `steps × 3`.
    pub p_desired: Vec<f64>,
    /// The plant's tool origin in the world (m), `steps × 3`.
    pub p_actual: Vec<f64>,
    /// The payload mass (kg) the plant carried during each step.
    pub payload_mass: Vec<f64>,
    /// `(step, payload mass in kg)` for each payload change the plant received.
    pub payload_events: Vec<(usize, f64)>,
    /// What the controller read after each step, where a realism profile's sensors or drives
    /// make it differ from the true state above; `None` otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub measured: Option<MeasuredLog>,
    /// The supervisor's steps, when the run had one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub supervisor: Option<Vec<SupervisorStep>>,
}

/// The readings of a run on a realistic arm, row-major `steps × nq` as [`StepLog`]'s.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MeasuredLog {
    /// Measured positions after the step (rad).
    pub q: Vec<f64>,
    /// Measured velocities after the step (rad/s).
    pub qd: Vec<f64>,
    /// The acceleration estimated from the measured velocities (rad/s²).
    pub qdd: Vec<f64>,
    /// The torque the drives reported for the step (N·m).
    pub tau_applied: Vec<f64>,
}

impl StepLog {
    /// An empty log for `steps` rows of `nq` joints, with room for the readings if `measured`.
    pub(crate) fn with_capacity(
        nq: usize,
        steps: usize,
        joint_names: Vec<String>,
        measured: bool,
    ) -> StepLog {
        let joint = || Vec::with_capacity(steps * nq);
        let point = || Vec::with_capacity(steps * 3);
        StepLog {
            nq,
            joint_names,
            time: Vec::with_capacity(steps),
            q: joint(),
            qd: joint(),
            qdd: joint(),
            q_desired: joint(),
            qd_desired: joint(),
            qdd_desired: joint(),
            qdd_reference: joint(),
            tau_command: joint(),
            tau_applied: joint(),
            saturated: Vec::with_capacity(steps * nq),
            offset: joint(),
            prediction: joint(),
            payload_estimate: Vec::new(),
            p_desired: point(),
            p_actual: point(),
            payload_mass: Vec::with_capacity(steps),
            payload_events: Vec::new(),
            measured: measured.then(|| MeasuredLog {
                q: joint(),
                qd: joint(),
                qdd: joint(),
                tau_applied: joint(),
            }),
            supervisor: None,
        }
    }

    /// Number of rows.
    pub fn steps(&self) -> usize {
        self.time.len()
    }
}

/// The result of one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// The case's name.
    pub case: String,
    /// The case id the seeds were derived with.
    pub case_id: u64,
    /// The controller.
    pub controller: ControllerId,
    /// The master seed.
    pub seed: u64,
    /// Trajectory index within the case.
    pub trajectory: u64,
    /// Start configuration (rad).
    pub start: Vec<f64>,
    /// Target configuration (rad).
    pub target: Vec<f64>,
    /// Table III metrics.
    pub metrics: TrackingMetrics,
    /// Steps on which at least one joint saturated.
    pub saturated_steps: usize,
    /// How an adaptive controller's payload estimate followed the payload; `None` for others.
    pub payload_estimate: Option<PayloadTracking>,
    /// What the supervisor did, when the run had one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub supervision: Option<Supervision>,
    /// Per-step signals, when asked for.
    pub log: Option<StepLog>,
}

/// How an adaptive controller's payload mass estimate followed the mass the plant carried.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PayloadTracking {
    /// The estimate after the last step (kg).
    pub final_mass: f64,
    /// The mass the plant carried in the last step (kg).
    pub carried_mass: f64,
    /// The time (s) from which the estimate stayed within [`PayloadTracking::TOLERANCE`] of
    /// the carried mass to the end; `None` if it ended outside.
    pub settled_after: Option<f64>,
}

impl PayloadTracking {
    /// The relative tolerance of "the estimate matches": 5 % of the carried mass, or of the
    /// nominal payload ([`crate::recipe::case::NOMINAL_PAYLOAD_MASS`]) while the plant carries less.
    pub const TOLERANCE: f64 = 0.05;

    /// Whether `estimate` (kg) matches `carried` (kg) within [`PayloadTracking::TOLERANCE`].
    pub fn within_tolerance(estimate: f64, carried: f64) -> bool {
        (estimate - carried).abs()
            <= Self::TOLERANCE * carried.max(crate::recipe::case::NOMINAL_PAYLOAD_MASS)
    }
}
