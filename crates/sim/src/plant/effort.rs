//! The joint torques of a step: the command clamped to the effort limits, the friction bound
//! that depends on it, and the equal-and-opposite world torque pairs that carry it into Rapier.

use dynamics::JointKind;

use super::{Plant, multibody_mut};
use crate::{FrictionModel, convert};

impl Plant {
    /// Clamps `tau` to the effort limits into `state.tau_applied` and reports saturation.
    pub(super) fn clamp_command(&mut self, tau: &[f64]) {
        let efforts = self.joints.iter().map(|joint| joint.effort);
        crate::readout::clamp_command(&mut self.state, tau, efforts);
    }

    /// Sets each joint's friction bound for the applied torque and the speed at the start of
    /// the step, where the friction model or a Stribeck rise makes it depend on them (plain
    /// Coulomb friction keeps the configured values).
    pub(super) fn update_friction_bounds(&mut self) {
        if self.friction_model == FrictionModel::Coulomb && self.stribeck.is_none() {
            return;
        }
        let model = self.friction_model;
        let mb = multibody_mut(&mut self.world.multibody_joints, self.multibody);
        for (i, ((bound, &value), &tau_i)) in mb
            .frictions_mut()
            .iter_mut()
            .zip(&self.friction)
            .zip(self.state.tau_applied.iter())
            .enumerate()
        {
            *bound = model.bound(value, tau_i);
            if let Some(stribeck) = &self.stribeck {
                *bound += stribeck[i].excess(self.state.qd[i]);
            }
        }
    }

    /// Writes `state.tau_applied` into Rapier as world-frame torque (force) pairs; user forces
    /// accumulate in Rapier, so every body's are cleared first.
    pub(super) fn apply_joint_efforts(&mut self) {
        let bodies = &mut self.world.bodies;
        for joint in &self.joints {
            let body = &mut bodies[joint.body];
            body.reset_forces(false);
            body.reset_torques(false);
        }
        for (joint, &tau) in self.joints.iter().zip(self.state.tau_applied.iter()) {
            let world_from_body = convert::isometry(bodies[joint.body].position());
            let effort_in_world = world_from_body.rotation * joint.axis_in_body * tau;
            let effort = convert::vector(&effort_in_world);
            match joint.kind {
                JointKind::Revolute => {
                    bodies[joint.body].add_torque(effort, false);
                    bodies[joint.parent].add_torque(-effort, false);
                }
                JointKind::Prismatic => {
                    // the pair acts at the body origin; Rapier sums a body's forces at its
                    // centre of mass, so each side also carries the moment (origin − com) × force
                    let origin = world_from_body.translation.vector;
                    let force = effort_in_world;
                    let moment_on_body = (origin
                        - world_from_body
                            .transform_point(&joint.com_in_body.into())
                            .coords)
                        .cross(&force);
                    let body = &mut bodies[joint.body];
                    body.add_force(effort, false);
                    body.add_torque(convert::vector(&moment_on_body), false);
                    if let Some(parent) = joint.parent_index.and_then(|p| self.joints.get(p)) {
                        let world_from_parent = convert::isometry(bodies[joint.parent].position());
                        let com = world_from_parent
                            .transform_point(&parent.com_in_body.into())
                            .coords;
                        let moment_on_parent = (origin - com).cross(&-force);
                        let parent = &mut bodies[joint.parent];
                        parent.add_force(-effort, false);
                        parent.add_torque(convert::vector(&moment_on_parent), false);
                    }
                }
            }
        }
    }
}
