//! The divergence guard after a step: a non-finite state or a speed past its bound stops the
//! plant until the next reset.

use super::Plant;
use crate::SimError;
use crate::readout::divergence;

impl Plant {
    /// Checks the new state; on a divergence, records its step and returns the error.
    pub(super) fn check_divergence(&mut self) -> Result<(), SimError> {
        match divergence(&self.state, &self.speed_bounds, &self.joint_names) {
            None => Ok(()),
            Some(error) => {
                self.diverged_at = Some(self.state.step);
                Err(error)
            }
        }
    }
}
