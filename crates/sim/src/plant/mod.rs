//! The Rapier plant: a reduced-coordinate multibody built from a [`dynamics::Model`], driven by
//! exact joint torques. The plant's state and its step are here; building the multibody
//! (`build`), the torques of a step (`effort`), what changes between steps (`parameters`), the
//! divergence guard (`divergence`), the joint frames (`joint`) and the argument checks
//! (`checks`) each have their file.

mod build;
mod checks;
mod divergence;
mod effort;
mod joint;
mod parameters;

use dynamics::{Model, Payload, check_vector};
use nalgebra::{DVector, Isometry3};
use rapier3d_f64::prelude::{Multibody, MultibodyIndex, MultibodyJointSet, PhysicsWorld};

use crate::convert;
use crate::{FrictionModel, SimError, State, Stribeck};
use joint::Joint;

/// A UR5 (or any serial/tree arm a [`dynamics::Model`] describes) simulated by Rapier's
/// reduced-coordinate multibody solver.
///
/// Every model body becomes one dynamic Rapier body with the model's mass properties and no
/// collider (so no contacts and no self-collision), attached to its parent by a 1-DoF multibody
/// joint; links never sleep. A step holds the commanded joint torques, clamped to the effort
/// limits, over `dt` and integrates with `substeps` semi-implicit Euler substeps. Joint Coulomb
/// friction and viscous damping are exactly the configured values.
pub struct Plant {
    world: PhysicsWorld,
    multibody: MultibodyIndex,
    joints: Vec<Joint>,
    joint_names: Vec<String>,
    /// Owns the payload: validates it and folds it into the tool body's inertia.
    model: Model,
    dt: f64,
    /// Each joint's speed bound and where it comes from (the divergence guard).
    speed_bounds: Vec<(f64, String)>,
    /// The configured friction values (Coulomb torques, or thresholds of the paper's rule).
    friction: Vec<f64>,
    friction_model: FrictionModel,
    /// The Stribeck rise of each joint's friction bound, if configured.
    stribeck: Option<Vec<Stribeck>>,
    state: State,
    /// `qd` at the start of the step, for the finite-difference acceleration.
    qd_before: DVector<f64>,
    world_from_bodies: Vec<Isometry3<f64>>,
    /// Step at which the plant diverged, until the next reset.
    diverged_at: Option<u64>,
}

impl std::fmt::Debug for Plant {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Plant")
            .field("model", &self.model.name())
            .field("dt", &self.dt)
            .field(
                "substeps",
                &self.world.integration_parameters.num_solver_iterations,
            )
            .field("state", &self.state)
            .finish_non_exhaustive()
    }
}

impl Plant {
    /// Number of joints (= degrees of freedom).
    pub fn nq(&self) -> usize {
        self.joints.len()
    }

    /// Joint names in the model's (URDF chain) order, the order of every joint-space vector.
    pub fn joint_names(&self) -> &[String] {
        &self.joint_names
    }

    /// Control step length (s).
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Substeps per control step.
    pub fn substeps(&self) -> usize {
        self.world.integration_parameters.num_solver_iterations
    }

    /// The state after the latest step or reset.
    pub fn state(&self) -> &State {
        &self.state
    }

    /// Pose of every body frame in the world frame (nq, model body order), after the latest step
    /// or reset. Body `i`'s frame is its joint frame, as in [`dynamics::Body`].
    pub fn world_from_bodies(&self) -> &[Isometry3<f64>] {
        &self.world_from_bodies
    }

    /// The configured friction per joint (N·m or N): the Coulomb torques, or the thresholds of
    /// the paper's rule ([`Plant::friction_model`]).
    pub fn friction(&self) -> &[f64] {
        &self.friction
    }

    /// How the friction values act.
    pub fn friction_model(&self) -> FrictionModel {
        self.friction_model
    }

    /// The Stribeck rise of each joint's friction bound, if configured.
    pub fn stribeck(&self) -> Option<&[Stribeck]> {
        self.stribeck.as_deref()
    }

    /// The armature (reflected rotor inertia) per joint (kg·m² or kg), from the model.
    pub fn armature(&self) -> &[f64] {
        self.multibody().armature().as_slice()
    }

    /// Viscous damping per joint (N·m·s/rad or N·s/m).
    pub fn damping(&self) -> &[f64] {
        self.multibody().damping().as_slice()
    }

    /// The payload currently held at the tool frame.
    pub fn payload(&self) -> &Payload {
        self.model.payload()
    }

    /// Puts the arm at `(q, qd)`, discarding any previous motion: time and step count restart
    /// at zero, the measured acceleration and applied torques are zero, and a divergence is
    /// cleared. Payload, friction and damping are kept.
    ///
    /// # Errors
    /// [`SimError::Argument`] for a `q` or `qd` of the wrong length or not finite.
    pub fn reset(&mut self, q: &[f64], qd: &[f64]) -> Result<&State, SimError> {
        check_vector("q", q, self.nq())?;
        check_vector("qd", qd, self.nq())?;
        let mb = multibody_mut(&mut self.world.multibody_joints, self.multibody);
        // link 0 is the fixed base; link i + 1 is model body i (checked by `check_dof_order`)
        for ((link, joint), &q_i) in mb.links_mut().skip(1).zip(&self.joints).zip(q) {
            let coordinate = joint.coordinate();
            // zero the coordinate first (x + (-x) is exactly 0), so q is set bit for bit
            let current = link.joint.coords()[coordinate];
            link.joint.apply_displacement(&[-current]);
            link.joint.apply_displacement(&[q_i]);
        }
        mb.generalized_velocity_mut().copy_from_slice(qd);
        mb.forward_kinematics(&self.world.bodies, false);
        mb.update_rigid_bodies(&mut self.world.bodies, false);

        self.state.qdd.fill(0.0);
        self.state.tau_applied.fill(0.0);
        self.state.saturated.fill(false);
        self.state.time = 0.0;
        self.state.step = 0;
        self.diverged_at = None;
        self.read_state();
        Ok(&self.state)
    }

    /// Applies the joint torques `tau` (N·m, or N on prismatic joints), clamped to the effort
    /// limits, for one step of `dt` and returns the new state.
    ///
    /// Rapier has no generalized-force input, so joint `i`'s torque is applied as the pair
    /// `+tau_i·a_i` on its body and `−tau_i·a_i` on the parent (`a_i` the joint axis in the
    /// world). The generalized force is `Jᵀ·w`, and both bodies share every upstream joint's
    /// Jacobian column, so the pair contributes exactly `tau_i` to joint `i` and nothing
    /// elsewhere. A prismatic joint's force pair acts at the body origin, so its moments cancel.
    ///
    /// # Errors
    /// [`SimError::Argument`] for a bad `tau` (nothing is stepped);
    /// [`SimError::Diverged`] if the new state is non-finite or a speed exceeds its guard;
    /// [`Plant::state`] then shows the offending state, and further steps give
    /// [`SimError::ResetRequired`] until a [`Plant::reset`].
    pub fn step(&mut self, tau: &[f64]) -> Result<&State, SimError> {
        if let Some(step) = self.diverged_at {
            return Err(SimError::ResetRequired { step });
        }
        check_vector("tau", tau, self.nq())?;

        self.clamp_command(tau);
        self.update_friction_bounds();
        self.apply_joint_efforts();

        self.qd_before.copy_from(&self.state.qd);
        self.world.step();
        self.read_state();

        // backward difference of qd over the step (the paper's measured acceleration)
        crate::readout::finish_step(&mut self.state, &self.qd_before, self.dt);
        self.check_divergence()?;
        Ok(&self.state)
    }

    /// Rapier's part of [`Plant::step`] alone, its floor: `tau` goes into the multibody as
    /// the same world torque pairs and Rapier steps, but nothing is checked, clamped, updated
    /// or read back (no argument or divergence check, no effort clamp, no friction bound, no
    /// state). [`Plant::state`] keeps the last state [`Plant::step`] or [`Plant::reset`] read,
    /// but for its `tau_applied`, which holds `tau`; the next [`Plant::step`] reads the state
    /// these steps reached. For benches that measure what the plant adds to Rapier; a `tau` past
    /// the effort limits is applied unclamped.
    pub fn bare_step(&mut self, tau: &[f64]) {
        for (applied, &tau_i) in self.state.tau_applied.iter_mut().zip(tau) {
            *applied = tau_i;
        }
        self.apply_joint_efforts();
        self.world.step();
    }

    fn multibody(&self) -> &Multibody {
        &self.world.multibody_joints[self.multibody]
    }

    fn multibody_mut(&mut self) -> &mut Multibody {
        multibody_mut(&mut self.world.multibody_joints, self.multibody)
    }

    /// Copies q, qd and the link poses out of Rapier.
    fn read_state(&mut self) {
        let mb = &self.world.multibody_joints[self.multibody];
        let qd = mb.generalized_velocity();
        // link 0 is the fixed base; link i + 1 is model body i (checked by `check_dof_order`)
        for (i, (link, joint)) in mb.links().skip(1).zip(&self.joints).enumerate() {
            self.state.q[i] = link.joint().coords()[joint.coordinate()];
            self.state.qd[i] = qd[i];
            self.world_from_bodies[i] = convert::isometry(link.local_to_world());
        }
        let tool = self.model.tool();
        if let Some(world_from_body) = self.world_from_bodies.get(tool.body) {
            self.state.world_from_tool = world_from_body * tool.body_from_frame;
        }
    }
}

fn multibody_mut(set: &mut MultibodyJointSet, index: MultibodyIndex) -> &mut Multibody {
    match set.get_multibody_mut(index) {
        Some(mb) => mb,
        // `Plant::new` found it, and the plant never changes the topology
        None => unreachable!("the plant's multibody is always in its set"),
    }
}
