//! What may change between steps without a rebuild: the payload, the joint friction and the
//! viscous damping.

use dynamics::Payload;

use super::checks::check_joint_parameters;
use super::{Plant, multibody_mut};
use crate::{SimError, convert};

impl Plant {
    /// Sets the payload held at the tool frame; it acts from the next step on.
    ///
    /// # Errors
    /// [`SimError::Dynamics`] if the model rejects the payload (negative mass, non-finite values,
    /// non-physical inertia).
    pub fn set_payload(&mut self, payload: &Payload) -> Result<(), SimError> {
        self.model.set_payload(*payload)?;
        let tool_body = self.model.tool().body;
        let inertia = self.model.body_inertia(tool_body);
        if let Some(joint) = self.joints.get_mut(tool_body) {
            joint.com_in_body = inertia.com;
            self.world.bodies[joint.body]
                .set_additional_mass_properties(convert::mass_properties(&inertia), false);
        }
        Ok(())
    }

    /// Replaces the friction value of every joint (N·m or N), read as the friction model reads
    /// it.
    ///
    /// # Errors
    /// [`SimError::Argument`] for the wrong length, or [`SimError::InvalidJointParameter`].
    pub fn set_friction(&mut self, friction: &[f64]) -> Result<(), SimError> {
        check_joint_parameters(&self.joint_names, "friction", friction)?;
        self.friction.copy_from_slice(friction);
        let mb = multibody_mut(&mut self.world.multibody_joints, self.multibody);
        mb.frictions_mut().copy_from_slice(friction);
        Ok(())
    }

    /// Replaces the viscous damping of every joint (N·m·s/rad or N·s/m).
    ///
    /// # Errors
    /// [`SimError::Argument`] for the wrong length, or [`SimError::InvalidJointParameter`].
    pub fn set_damping(&mut self, damping: &[f64]) -> Result<(), SimError> {
        check_joint_parameters(&self.joint_names, "damping", damping)?;
        self.multibody_mut().damping_mut().copy_from_slice(damping);
        Ok(())
    }
}
