//! The interface the closed-loop harness drives every controller through.
//!
//! One control step is two calls. [`Controller::torque`] gets the measured state `(q, qd)` at
//! step `k` and the desired `(q_d, qd_d, qdd_d)` at the same time and writes the torque command.
//! After the plant has integrated that command over one period, [`Controller::observe`] gets the
//! measured acceleration of that step (finite difference of `qd`) and the torque the plant
//! actually applied (after saturation), which is what an online learner trains on (paper eq. 8)
//! and what the offset update compares with its reference acceleration (paper eq. 12).

use dynamics::{check_len, check_vector};

use crate::error::ControllerError;

/// The desired motion at one control step, each slice of length `nq`.
#[derive(Debug, Clone, Copy)]
pub struct Reference<'a> {
    /// Desired joint positions `q_d` (rad).
    pub q: &'a [f64],
    /// Desired joint velocities `qd_d` (rad/s).
    pub qd: &'a [f64],
    /// Desired joint accelerations `qdd_d` (rad/s²).
    pub qdd: &'a [f64],
}

/// What a controller exposes for logging after [`Controller::torque`]; `None` where it has no
/// such quantity.
#[derive(Debug, Clone, Copy)]
pub struct Telemetry<'a> {
    /// The acceleration the controller asked for (rad/s², `nq`).
    pub qdd_reference: &'a [f64],
    /// The offset `w` of paper eq. 12 (N·m, `nq`).
    pub offset: Option<&'a [f64]>,
    /// The learned model's torque prediction `f(q, qd, qdd_ref)` of paper eq. 13 (N·m, `nq`).
    pub prediction: Option<&'a [f64]>,
    /// An adaptive controller's payload estimate: `[mass (kg), c_x, c_y, c_z (m, tool frame)]`.
    pub payload_estimate: Option<&'a [f64; 4]>,
}

impl<'a> Telemetry<'a> {
    /// The telemetry of a controller that exposes only its reference acceleration.
    pub fn reference_only(qdd_reference: &'a [f64]) -> Telemetry<'a> {
        Telemetry {
            qdd_reference,
            offset: None,
            prediction: None,
            payload_estimate: None,
        }
    }
}

/// A joint-torque controller driven one step at a time; implementations do not allocate per step.
pub trait Controller: Send {
    /// Number of joints.
    fn nq(&self) -> usize;

    /// Writes the torque command for state `(q, qd)` and `reference` into `tau` (N·m).
    fn torque(
        &mut self,
        q: &[f64],
        qd: &[f64],
        reference: &Reference<'_>,
        tau: &mut [f64],
    ) -> Result<(), ControllerError>;

    /// Reports the outcome of the last command: the measured acceleration over the step (rad/s²)
    /// and the torque the plant applied (N·m). Controllers that do not learn or observe keep
    /// the default, which ignores it.
    fn observe(
        &mut self,
        _qdd_measured: &[f64],
        _tau_applied: &[f64],
    ) -> Result<(), ControllerError> {
        Ok(())
    }

    /// Internal signals of the last [`Controller::torque`] call.
    fn telemetry(&self) -> Telemetry<'_>;

    /// Tells the controller that it commands the arm again after another one did for a while
    /// (a supervisor's fallback): neither [`Controller::torque`] nor [`Controller::observe`]
    /// was called in between, so what it learned or adapted is as it left it. A controller
    /// whose state integrates the arm's motion restarts that integral here (the momentum
    /// observer's); the default keeps everything.
    fn resume(&mut self) {}
}

/// Checks the arguments of [`Controller::torque`]: the state and the reference have length `nq`
/// and finite entries, and `tau` has length `nq`.
pub(crate) fn check_torque_args(
    nq: usize,
    q: &[f64],
    qd: &[f64],
    reference: &Reference<'_>,
    tau: &[f64],
) -> Result<(), ControllerError> {
    check_vector("q", q, nq)?;
    check_vector("qd", qd, nq)?;
    check_vector("q_d", reference.q, nq)?;
    check_vector("qd_d", reference.qd, nq)?;
    check_vector("qdd_d", reference.qdd, nq)?;
    Ok(check_len("tau", tau.len(), nq)?)
}

/// Checks a control period `dt` (s): finite and positive.
pub(crate) fn check_period(dt: f64) -> Result<(), ControllerError> {
    if dt.is_finite() && dt > 0.0 {
        Ok(())
    } else {
        Err(ControllerError::InvalidParameter {
            what: "dt",
            value: dt,
            reason: "the control period must be positive",
        })
    }
}
