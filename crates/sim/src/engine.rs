//! A plant around another simulator's engine (PyBullet, MuJoCo, one of your own): the engine
//! only integrates the applied torque over a control period, with its own friction, damping
//! and armature; the plant around it does what the Rapier plant does around Rapier, with the
//! same code ([`crate::readout`]): it clamps the command to the effort limits and reports
//! saturation, measures the acceleration by a backward difference of `qd`, places the tool by
//! forward kinematics on the model, and guards the new state against divergence.

use dynamics::{Data, Model, Payload, check_vector};
use nalgebra::DVector;

use crate::readout::{clamp_command, divergence, finish_step};
use crate::{SimError, SpeedGuard, State};

/// An engine that integrates an arm: what [`EnginePlant`] needs of another simulator. Every
/// vector is `nq` long, in the model's joint order. An error is the engine's own message; the
/// plant reports it as [`SimError::EngineFailed`].
pub trait Engine: Send + Sync {
    /// The engine's name, for messages (`pybullet`).
    fn name(&self) -> &str;

    /// Puts the arm at rest on `(q, qd)`, discarding any motion.
    fn reset(&mut self, q: &[f64], qd: &[f64]) -> Result<(), String>;

    /// A rigid payload fixed to the tool frame from the next step on, replacing the last.
    fn set_payload(&mut self, payload: &Payload) -> Result<(), String>;

    /// Holds the torque `tau` (already clamped to the effort limits) over one control period
    /// and writes the state after it into `q` and `qd`.
    fn step(&mut self, tau: &[f64], q: &mut [f64], qd: &mut [f64]) -> Result<(), String>;
}

/// The plant of an [`Engine`]: the same state, the same checks and the same errors as
/// [`crate::Plant`], its integration the engine's.
pub struct EnginePlant {
    engine: Box<dyn Engine>,
    /// The plant's model: effort limits, the tool frame, the payload carried.
    model: Model,
    fk: Data,
    dt: f64,
    speed_bounds: Vec<(f64, String)>,
    joint_names: Vec<String>,
    state: State,
    qd_before: DVector<f64>,
    /// The step at which the plant diverged, until the next reset.
    diverged_at: Option<u64>,
}

impl std::fmt::Debug for EnginePlant {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("EnginePlant")
            .field("engine", &self.engine.name())
            .field("model", &self.model.name())
            .field("dt", &self.dt)
            .field("state", &self.state)
            .finish_non_exhaustive()
    }
}

impl EnginePlant {
    /// The plant of `engine` on `model` (the plant's model, whose effort and velocity limits
    /// the plant clamps and guards) stepped every `dt` seconds, at `q = 0`, `qd = 0` until the
    /// first reset.
    ///
    /// # Errors
    /// [`SimError::InvalidConfig`] for a non-positive or non-finite `dt` or a bad speed guard.
    pub fn new(
        model: &Model,
        dt: f64,
        speed_guard: SpeedGuard,
        engine: Box<dyn Engine>,
    ) -> Result<EnginePlant, SimError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(SimError::InvalidConfig {
                what: "dt",
                value: dt,
            });
        }
        let nq = model.nq();
        let mut plant = EnginePlant {
            engine,
            speed_bounds: speed_guard.bounds(model)?,
            joint_names: model.joint_names().map(str::to_owned).collect(),
            fk: Data::new(model),
            model: model.clone(),
            dt,
            state: State::zeros(nq),
            qd_before: DVector::zeros(nq),
            diverged_at: None,
        };
        plant.place_tool()?;
        Ok(plant)
    }

    /// Number of joints.
    pub fn nq(&self) -> usize {
        self.model.nq()
    }

    /// The engine's name.
    pub fn engine_name(&self) -> &str {
        self.engine.name()
    }

    /// The state after the latest step or reset.
    pub fn state(&self) -> &State {
        &self.state
    }

    /// The payload currently held at the tool frame.
    pub fn payload(&self) -> &Payload {
        self.model.payload()
    }

    /// Puts the arm at `(q, qd)`, as [`crate::Plant::reset`] does.
    ///
    /// # Errors
    /// [`SimError::Argument`] for a `q` or `qd` of the wrong length or not finite;
    /// [`SimError::EngineFailed`] if the engine refuses.
    pub fn reset(&mut self, q: &[f64], qd: &[f64]) -> Result<&State, SimError> {
        check_vector("q", q, self.nq())?;
        check_vector("qd", qd, self.nq())?;
        self.engine
            .reset(q, qd)
            .map_err(|reason| self.failed(None, reason))?;
        self.state.q.copy_from_slice(q);
        self.state.qd.copy_from_slice(qd);
        self.state.qdd.fill(0.0);
        self.state.tau_applied.fill(0.0);
        self.state.saturated.fill(false);
        self.state.time = 0.0;
        self.state.step = 0;
        self.diverged_at = None;
        self.place_tool()?;
        Ok(&self.state)
    }

    /// Sets the payload held at the tool frame; it acts from the next step on.
    ///
    /// # Errors
    /// [`SimError::Dynamics`] if the model rejects the payload; [`SimError::EngineFailed`] if
    /// the engine does.
    pub fn set_payload(&mut self, payload: &Payload) -> Result<(), SimError> {
        self.model.set_payload(*payload)?;
        self.engine
            .set_payload(payload)
            .map_err(|reason| self.failed(None, reason))
    }

    /// Applies `tau` clamped to the effort limits for one step, as [`crate::Plant::step`] does.
    ///
    /// # Errors
    /// As [`crate::Plant::step`]'s, and [`SimError::EngineFailed`] if the engine fails or
    /// returns a state that is not finite (the engine's failure, not a divergence).
    pub fn step(&mut self, tau: &[f64]) -> Result<&State, SimError> {
        if let Some(step) = self.diverged_at {
            return Err(SimError::ResetRequired { step });
        }
        check_vector("tau", tau, self.nq())?;
        let efforts = self.model.bodies().iter().map(|b| b.limits.effort);
        clamp_command(&mut self.state, tau, efforts);
        self.qd_before.copy_from(&self.state.qd);
        let State {
            tau_applied, q, qd, ..
        } = &mut self.state;
        let outcome = self
            .engine
            .step(tau_applied.as_slice(), q.as_mut_slice(), qd.as_mut_slice());
        let step = self.state.step;
        outcome.map_err(|reason| self.failed(Some(step), reason))?;
        for (what, values) in [("q", &self.state.q), ("qd", &self.state.qd)] {
            if let Some(i) = values.iter().position(|v| !v.is_finite()) {
                let reason = format!("it returned {what}[{i}] = {}", values[i]);
                return Err(self.failed(Some(step), reason));
            }
        }
        finish_step(&mut self.state, &self.qd_before, self.dt);
        self.place_tool()?;
        if let Some(error) = divergence(&self.state, &self.speed_bounds, &self.joint_names) {
            self.diverged_at = Some(self.state.step);
            return Err(error);
        }
        Ok(&self.state)
    }

    /// The tool's pose by forward kinematics at the state's `q`.
    fn place_tool(&mut self) -> Result<(), SimError> {
        dynamics::forward_kinematics(&self.model, &mut self.fk, self.state.q.as_slice())?;
        self.state.world_from_tool = self.fk.world_from_tool;
        Ok(())
    }

    fn failed(&self, step: Option<u64>, reason: String) -> SimError {
        SimError::EngineFailed {
            engine: self.engine.name().to_owned(),
            step,
            reason,
        }
    }
}
