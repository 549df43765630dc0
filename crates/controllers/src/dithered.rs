//! A controller's torque plus a seeded white dither `scale_i · n_i`, `n ~ N(0, 1)` per joint and
//! step. Tracking quintics closely, an arm's acceleration never varies independently of its
//! state, so the torque's slope in `qdd` (the inertia) is not identified by data collected
//! along them; the dither makes it vary while the controller's feedback keeps the arm on the
//! quintic (not in the paper; the data collection's option).

use dynamics::check_len;
use rand_chacha::ChaCha8Rng;

use crate::controller::{Controller, Reference, Telemetry};
use crate::error::ControllerError;
use crate::standard_normal::standard_normal;

/// `inner`'s torque plus `scale_i · n_i`, `n_i` drawn from `rng`.
pub struct Dithered {
    inner: Box<dyn Controller>,
    scale: Vec<f64>,
    rng: ChaCha8Rng,
}

impl Dithered {
    /// `inner` dithered by `scale` (N·m per joint; all zero draws nothing) from `rng`.
    pub fn new(
        inner: Box<dyn Controller>,
        scale: Vec<f64>,
        rng: ChaCha8Rng,
    ) -> Result<Dithered, ControllerError> {
        check_len("dither scale", scale.len(), inner.nq())?;
        Ok(Dithered { inner, scale, rng })
    }
}

impl Controller for Dithered {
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
        self.inner.torque(q, qd, reference, tau)?;
        if self.scale.iter().any(|&s| s != 0.0) {
            for (t, s) in tau.iter_mut().zip(&self.scale) {
                *t += s * standard_normal(&mut self.rng);
            }
        }
        Ok(())
    }

    fn observe(&mut self, qdd: &[f64], tau_applied: &[f64]) -> Result<(), ControllerError> {
        self.inner.observe(qdd, tau_applied)
    }

    fn telemetry(&self) -> Telemetry<'_> {
        self.inner.telemetry()
    }
}
