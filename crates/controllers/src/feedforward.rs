//! The nominal inverse dynamics alone: `tau = RNEA(q, qd, qdd_d)` at the measured state and the
//! desired acceleration, with no feedback of the tracking error. The paper's data collection
//! (§IV-B) drives the arm with it.

use dynamics::{Data, Model};

use crate::controller::{Controller, Reference, Telemetry};
use crate::error::ControllerError;

/// `tau = RNEA(q, qd, qdd_d)` on the nominal model (Featherstone's RBDA, algorithm 5.1).
#[derive(Debug, Clone)]
pub struct Feedforward {
    model: Model,
    data: Data,
    qdd_d: Vec<f64>,
}

impl Feedforward {
    /// The feedforward of `model` (the nominal model, with the payload the controller knows).
    pub fn new(model: Model) -> Feedforward {
        Feedforward {
            data: Data::new(&model),
            qdd_d: vec![0.0; model.nq()],
            model,
        }
    }
}

impl Controller for Feedforward {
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
        self.qdd_d.copy_from_slice(reference.qdd);
        let out = dynamics::rnea(&self.model, &mut self.data, q, qd, reference.qdd)?;
        tau.copy_from_slice(out.as_slice());
        Ok(())
    }

    fn telemetry(&self) -> Telemetry<'_> {
        Telemetry::reference_only(&self.qdd_d)
    }
}
