//! Controllers the user brings: a factory that builds one per run from the run's
//! [`ControllerContext`], registered with [`crate::bench::Bench::with_controller`] and run in
//! the same loop, on the same plant and trajectories, as the built-ins.
//!
//! A custom controller sees what a built-in sees: the measured state, the desired motion, and
//! the nominal model the model-based built-ins are given (the case's controller payload on the
//! URDF model, with a realism profile's nominal rotor inertia where it gives one; never the
//! plant). What it returns is checked every step; an error or a torque that is not
//! finite fails its run with [`HarnessError::ControllerFailed`], naming it and the step.

use std::fmt;
use std::sync::Arc;

use controllers::{Controller, ControllerError, Reference, Telemetry};
use dynamics::Model;

use crate::error::HarnessError;
use crate::recipe::case_spec::NamedCase;
use crate::recipe::controller_id::ControllerId;
use crate::recipe::params::ControllerParams;

/// What a custom controller's factory is given for one run.
#[derive(Debug, Clone, Copy)]
pub struct ControllerContext<'a> {
    /// The nominal model: the robot's URDF model carrying the case's controller payload and a
    /// realism profile's nominal rotor inertia (`[model] armature`), the model the model-based
    /// built-in controllers are given (never the plant).
    pub model: &'a Model,
    /// The case of the run.
    pub case: &'a NamedCase,
    /// The robot's name (its robot file's `name`).
    pub robot: &'a str,
    /// The benchmark's master seed.
    pub seed: u64,
    /// The trajectory index within the case.
    pub trajectory: u64,
    /// The control period (s).
    pub dt: f64,
    /// The benchmark's controller parameters (gains and the rest), as the built-ins get them.
    pub params: &'a ControllerParams,
}

/// Builds a custom controller for one run; an error fails that run only.
pub type ControllerFactory =
    Arc<dyn Fn(&ControllerContext<'_>) -> Result<Box<dyn Controller>, HarnessError> + Send + Sync>;

/// A custom controller: its name and its factory.
#[derive(Clone)]
pub struct CustomController {
    /// Its [`ControllerId::Custom`] id.
    pub id: ControllerId,
    /// What builds it for each run.
    pub factory: ControllerFactory,
}

impl CustomController {
    /// The controller named `name` (checked by [`ControllerId::custom`]) built by `factory`.
    pub fn new(name: &str, factory: ControllerFactory) -> Result<CustomController, HarnessError> {
        Ok(CustomController {
            id: ControllerId::custom(name)?,
            factory,
        })
    }

    /// Builds it for the run of `context`, checking its joint count against the model's.
    pub(crate) fn build(
        &self,
        context: &ControllerContext<'_>,
    ) -> Result<Box<dyn Controller>, HarnessError> {
        let failed = |reason: String| HarnessError::ControllerFailed {
            controller: self.id.name().to_owned(),
            step: None,
            reason,
        };
        let controller = (self.factory)(context).map_err(|e| match e {
            HarnessError::Controller(ControllerError::External { message }) => failed(message),
            e => failed(e.to_string()),
        })?;
        let nq = context.model.nq();
        if controller.nq() != nq {
            return Err(failed(format!(
                "it has {} joints, the arm {nq}",
                controller.nq()
            )));
        }
        Ok(controller)
    }
}

impl fmt::Debug for CustomController {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("CustomController")
            .field("id", &self.id)
            .finish_non_exhaustive()
    }
}

/// A custom controller under watch: counts the steps and keeps the first failure, an error it
/// returned or a torque that is not finite, with its step.
pub(crate) struct Checked<'a> {
    inner: &'a mut dyn Controller,
    /// The control step of the next [`Controller::torque`] call (0-based).
    step: usize,
    failure: Option<(usize, String)>,
}

impl<'a> Checked<'a> {
    pub(crate) fn new(inner: &'a mut dyn Controller) -> Checked<'a> {
        Checked {
            inner,
            step: 0,
            failure: None,
        }
    }

    /// Records the failure of the current step and returns the error that stops the loop.
    fn fail(&mut self, step: usize, reason: String) -> ControllerError {
        self.failure = Some((step, reason.clone()));
        ControllerError::External { message: reason }
    }

    /// The error that stopped the loop, as the failure of controller `id` where it was one.
    pub(crate) fn error(&self, id: &ControllerId, error: HarnessError) -> HarnessError {
        match &self.failure {
            Some((step, reason)) => HarnessError::ControllerFailed {
                controller: id.name().to_owned(),
                step: Some(*step),
                reason: reason.clone(),
            },
            None => error,
        }
    }
}

impl Controller for Checked<'_> {
    fn nq(&self) -> usize {
        self.inner.nq()
    }

    fn torque(
        &mut self,
        q: &[f64],
        qd: &[f64],
        reference: &Reference<'_>,
        tau: &mut [f64],
    ) -> Result<(), ControllerError> {
        let step = self.step;
        if let Err(e) = self.inner.torque(q, qd, reference, tau) {
            return Err(self.fail(step, e.to_string()));
        }
        if let Some(j) = tau.iter().position(|t| !t.is_finite()) {
            return Err(self.fail(step, format!("tau[{j}] = {} is not finite", tau[j])));
        }
        Ok(())
    }

    fn observe(
        &mut self,
        qdd_measured: &[f64],
        tau_applied: &[f64],
    ) -> Result<(), ControllerError> {
        let step = self.step;
        self.step += 1;
        self.inner
            .observe(qdd_measured, tau_applied)
            .map_err(|e| self.fail(step, e.to_string()))
    }

    fn telemetry(&self) -> Telemetry<'_> {
        self.inner.telemetry()
    }
}
