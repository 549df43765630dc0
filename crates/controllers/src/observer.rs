//! Computed torque on the nominal model with the generalised-momentum disturbance observer as
//! feedforward (De Luca & Mattone, "Actuator failure detection and isolation using
//! generalized momenta", ICRA 2003; Haddadin, De Luca & Albu-Schäffer, "Robot collisions: a
//! survey on detection, isolation, and identification", IEEE T-RO 33(6), 2017, §IV).
//!
//! With `M·qdd + C·qd + g = tau + tau_d` (`tau_d` everything the nominal model misses: payload,
//! friction, damping) and the momentum `p = M(q)·qd`, `ṗ = tau + tau_d + Cᵀ(q, qd)·qd − g(q)`.
//! The residual
//!
//! `r(t) = K_O·(p(t) − p(0) − ∫₀ᵗ (tau + Ĉᵀ·qd − ĝ + r) dt)`
//!
//! obeys `ṙ = K_O·(tau_d − r)` for an exact model: a first-order low-pass estimate of the
//! disturbance with bandwidth `K_O`, from positions and velocities only. The command is
//! backstepping's (paper eq. 14, the same gains) minus the estimate, `tau = tau_bs − r`, so
//! `K_O = 0` is backstepping exactly. The integral is a left Riemann sum over the control
//! periods of the torque the plant applied; `K_O·dt ≤ 1` keeps the discrete filter free of
//! overshoot.

use dynamics::{Data, Model, check_vector};
use nalgebra::DVector;

use crate::backstepping::BacksteppingGains;
use crate::controller::{Controller, Reference, Telemetry, check_period};
use crate::error::ControllerError;
use crate::outer_loop::checked_reference_acceleration;

/// Backstepping plus the momentum observer's disturbance estimate (see the module docs).
#[derive(Debug, Clone)]
pub struct MomentumObserver {
    model: Model,
    data: Data,
    gains: BacksteppingGains,
    observer_gain: f64,
    dt: f64,
    qdd_ref: Vec<f64>,
    /// The disturbance estimate `r` (N·m).
    residual: Vec<f64>,
    /// `p(0) + ∫ (tau + Ĉᵀ qd − ĝ + r) dt` (N·m·s).
    expected_momentum: DVector<f64>,
    /// `Ĉᵀ qd − ĝ + r` at the last command, the integrand less the torque.
    integrand: DVector<f64>,
    momentum: DVector<f64>,
    started: bool,
}

impl MomentumObserver {
    /// A controller on the nominal `model` with backstepping's `gains`, observer gain
    /// `observer_gain` (`K_O`, 1/s) and control period `dt` (s).
    ///
    /// # Errors
    /// [`ControllerError::InvalidParameter`] for invalid gains, a negative or non-finite
    /// `K_O`, `K_O·dt > 1`, or a non-positive `dt`.
    pub fn new(
        model: Model,
        gains: BacksteppingGains,
        observer_gain: f64,
        dt: f64,
    ) -> Result<MomentumObserver, ControllerError> {
        MomentumObserver::check_parameters(gains, observer_gain, dt)?;
        let nq = model.nq();
        Ok(MomentumObserver {
            data: Data::new(&model),
            model,
            gains,
            observer_gain,
            dt,
            qdd_ref: vec![0.0; nq],
            residual: vec![0.0; nq],
            expected_momentum: DVector::zeros(nq),
            integrand: DVector::zeros(nq),
            momentum: DVector::zeros(nq),
            started: false,
        })
    }

    /// Checks the arguments of [`MomentumObserver::new`] (see there).
    ///
    /// # Errors
    /// As [`MomentumObserver::new`].
    pub fn check_parameters(
        gains: BacksteppingGains,
        observer_gain: f64,
        dt: f64,
    ) -> Result<(), ControllerError> {
        gains.validate()?;
        check_period(dt)?;
        if observer_gain.is_finite() && observer_gain >= 0.0 && observer_gain * dt <= 1.0 {
            Ok(())
        } else {
            Err(ControllerError::InvalidParameter {
                what: "observer_gain",
                value: observer_gain,
                reason: "the observer gain must be non-negative with observer_gain·dt <= 1",
            })
        }
    }

    /// The disturbance estimate `r` of the last command (N·m).
    pub fn disturbance(&self) -> &[f64] {
        &self.residual
    }
}

impl Controller for MomentumObserver {
    fn nq(&self) -> usize {
        self.model.nq()
    }

    fn torque(
        &mut self,
        q: &[f64],
        qd: &[f64],
        reference: &Reference<'_>,
        tau: &mut [f64],
    ) -> Result<(), ControllerError> {
        checked_reference_acceleration(&self.gains, q, qd, reference, tau, &mut self.qdd_ref)?;
        let (m, d) = (&self.model, &mut self.data);
        let qd_vec = nalgebra::DVectorView::from_slice(qd, qd.len());
        dynamics::crba(m, d, q)?;
        self.momentum.gemv(1.0, &d.mass_matrix, &qd_vec, 0.0);
        if !std::mem::replace(&mut self.started, true) {
            self.expected_momentum.copy_from(&self.momentum);
        }
        for (j, r) in self.residual.iter_mut().enumerate() {
            *r = self.observer_gain * (self.momentum[j] - self.expected_momentum[j]);
        }
        // the integrand's model part at this state: Ĉᵀ qd − ĝ + r
        dynamics::coriolis_matrix(m, d, q, qd)?;
        self.integrand.gemv_tr(1.0, &d.coriolis, &qd_vec, 0.0);
        self.integrand -= dynamics::gravity(m, d, q)?;
        for (i, r) in self.integrand.iter_mut().zip(&self.residual) {
            *i += r;
        }
        let out = dynamics::rnea(m, d, q, qd, &self.qdd_ref)?;
        for ((t, bs), r) in tau.iter_mut().zip(out.iter()).zip(&self.residual) {
            *t = bs - r;
        }
        Ok(())
    }

    fn observe(
        &mut self,
        qdd_measured: &[f64],
        tau_applied: &[f64],
    ) -> Result<(), ControllerError> {
        check_vector("qdd_measured", qdd_measured, self.nq())?;
        check_vector("tau_applied", tau_applied, self.nq())?;
        for ((p, i), t) in self
            .expected_momentum
            .iter_mut()
            .zip(self.integrand.iter())
            .zip(tau_applied)
        {
            *p += self.dt * (t + i);
        }
        Ok(())
    }

    fn telemetry(&self) -> Telemetry<'_> {
        Telemetry::reference_only(&self.qdd_ref)
    }

    /// Restarts the momentum integral from the arm's state at the next command: the steps
    /// another controller commanded are missing from it, so the residual starts again at 0.
    fn resume(&mut self) {
        self.started = false;
    }
}
