//! The Rapier plant: a reduced-coordinate multibody built from a [`dynamics::Model`], driven by
//! exact joint torques.

use dynamics::{JointKind, Model, Payload, RigidInertia};
use nalgebra::{DVector, Isometry3, UnitQuaternion, Vector3};
use rapier3d_f64::prelude::{
    GenericJointBuilder, JointAxesMask, MassProperties, Multibody, MultibodyIndex,
    MultibodyJointSet, PhysicsWorld, RigidBodyBuilder, RigidBodyHandle,
};

use crate::convert;
use crate::{FrictionModel, PlantConfig, SimError, State};

/// One model joint as the plant drives it.
#[derive(Debug, Clone)]
struct Joint {
    /// The Rapier body the joint moves (the model body of the same index).
    body: RigidBodyHandle,
    /// Its parent body (the fixed base for a root joint).
    parent: RigidBodyHandle,
    /// The parent's model index, `None` for the fixed base.
    parent_index: Option<usize>,
    kind: JointKind,
    /// Joint axis in the body frame.
    axis_in_body: Vector3<f64>,
    /// Centre of mass in the body frame (payload included), where Rapier sums a body's forces.
    com_in_body: Vector3<f64>,
    /// Largest absolute torque or force (URDF `<limit effort>`).
    effort: f64,
}

impl Joint {
    /// Index of the free coordinate in Rapier's spatial joint coordinates `[lin xyz, ang xyz]`:
    /// the joint frame's local X (see [`joint_frame_from_axis`]).
    fn coordinate(&self) -> usize {
        match self.kind {
            JointKind::Revolute => 3,
            JointKind::Prismatic => 0,
        }
    }
}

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
    /// Builds the multibody from `model` (its bodies, joints, gravity and current payload) and
    /// sets it at `q = 0`, `qd = 0`.
    ///
    /// # Errors
    /// [`SimError::InvalidConfig`] for a non-positive or non-finite `dt`, a non-positive
    /// `max_speed`, or zero `substeps` or `friction_iterations`; [`SimError::SizeMismatch`] or
    /// [`SimError::InvalidJointParameter`] for friction or damping overrides of the wrong
    /// length or with negative or non-finite entries; [`SimError::Build`] if Rapier builds a
    /// different chain than the model's.
    pub fn new(model: &Model, config: PlantConfig) -> Result<Plant, SimError> {
        let nq = model.nq();
        if !(config.dt.is_finite() && config.dt > 0.0) {
            return Err(SimError::InvalidConfig {
                what: "dt",
                value: config.dt,
            });
        }
        if config.substeps == 0 {
            return Err(SimError::InvalidConfig {
                what: "substeps",
                value: 0.0,
            });
        }
        if config.friction_iterations == 0 {
            return Err(SimError::InvalidConfig {
                what: "friction_iterations",
                value: 0.0,
            });
        }
        let speed_bounds = config.speed_guard.bounds(model)?;
        let joint_names: Vec<String> = model.joint_names().map(str::to_owned).collect();
        let friction = match &config.friction {
            Some(f) => f.clone(),
            None => model.bodies().iter().map(|b| b.friction).collect(),
        };
        let damping = match &config.damping {
            Some(b) => b.clone(),
            None => model.bodies().iter().map(|b| b.damping).collect(),
        };
        check_joint_parameters(&joint_names, "friction", &friction)?;
        check_joint_parameters(&joint_names, "damping", &damping)?;

        let mut world = PhysicsWorld::new();
        world.gravity = convert::vector(&model.gravity());
        world.integration_parameters.dt = config.dt;
        world.integration_parameters.num_solver_iterations = config.substeps;
        world.integration_parameters.num_internal_pgs_iterations = config.friction_iterations;

        // insert root to leaf: the model's bodies are topologically ordered
        let base = world.bodies.insert(RigidBodyBuilder::fixed());
        let mut joints: Vec<Joint> = Vec::with_capacity(nq);
        for (i, body) in model.bodies().iter().enumerate() {
            let inertia = model.body_inertia(i);
            let handle = world.bodies.insert(
                RigidBodyBuilder::dynamic()
                    .additional_mass_properties(mass_properties(&inertia))
                    .can_sleep(false),
            );
            let parent = match body.parent {
                None => base,
                Some(p) => joints
                    .get(p)
                    .map(|j| j.body)
                    .ok_or_else(|| SimError::Build {
                        joint: body.joint_name.clone(),
                        reason: "parent body comes after its child",
                    })?,
            };
            let mask = match body.kind {
                JointKind::Revolute => JointAxesMask::LOCKED_REVOLUTE_AXES,
                JointKind::Prismatic => JointAxesMask::LOCKED_PRISMATIC_AXES,
            };
            let joint_from_free = joint_frame_from_axis(&body.axis);
            let generic = GenericJointBuilder::new(mask)
                .local_frame1(convert::pose(&(body.parent_from_joint * joint_from_free)))
                .local_frame2(convert::pose(&joint_from_free))
                .build();
            world
                .multibody_joints
                .insert(parent, handle, generic, true)
                .ok_or_else(|| SimError::Build {
                    joint: body.joint_name.clone(),
                    reason: "Rapier refused the multibody joint",
                })?;
            joints.push(Joint {
                body: handle,
                parent,
                parent_index: body.parent,
                kind: body.kind,
                axis_in_body: body.axis.into_inner(),
                com_in_body: inertia.com,
                effort: body.limits.effort,
            });
        }

        let multibody = world
            .multibody_joints
            .rigid_body_link(base)
            .map(|link| link.multibody)
            .ok_or_else(|| SimError::Build {
                joint: joint_names.first().cloned().unwrap_or_default(),
                reason: "no multibody holds the base",
            })?;
        let mb = world
            .multibody_joints
            .get_multibody_mut(multibody)
            .ok_or_else(|| SimError::Build {
                joint: joint_names.first().cloned().unwrap_or_default(),
                reason: "no multibody holds the base",
            })?;
        // resolves the fixed root (removing its 6 free DoFs) and places every link
        mb.forward_kinematics(&world.bodies, true);
        check_dof_order(mb, &joints, &joint_names)?;
        mb.damping_mut().copy_from_slice(&damping);
        mb.frictions_mut().copy_from_slice(&friction);
        mb.update_rigid_bodies(&mut world.bodies, true);

        let mut plant = Plant {
            world,
            multibody,
            joints,
            joint_names,
            model: model.clone(),
            dt: config.dt,
            speed_bounds,
            friction,
            friction_model: config.friction_model,
            state: State::zeros(nq),
            qd_before: DVector::zeros(nq),
            world_from_bodies: vec![Isometry3::identity(); nq],
            diverged_at: None,
        };
        plant.read_state();
        Ok(plant)
    }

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
    /// [`SimError::SizeMismatch`] or [`SimError::NonFinite`] for a bad `q` or `qd`.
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
                .set_additional_mass_properties(mass_properties(&inertia), false);
        }
        Ok(())
    }

    /// Replaces the friction value of every joint (N·m or N), read as the friction model reads
    /// it.
    ///
    /// # Errors
    /// [`SimError::SizeMismatch`] or [`SimError::InvalidJointParameter`].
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
    /// [`SimError::SizeMismatch`] or [`SimError::InvalidJointParameter`].
    pub fn set_damping(&mut self, damping: &[f64]) -> Result<(), SimError> {
        check_joint_parameters(&self.joint_names, "damping", damping)?;
        self.multibody_mut().damping_mut().copy_from_slice(damping);
        Ok(())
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
    /// [`SimError::SizeMismatch`] / [`SimError::NonFinite`] for a bad `tau` (nothing is stepped);
    /// [`SimError::Diverged`] if the new state is non-finite or a speed exceeds its guard;
    /// [`Plant::state`] then shows the offending state, and further steps give
    /// [`SimError::ResetRequired`] until a [`Plant::reset`].
    pub fn step(&mut self, tau: &[f64]) -> Result<&State, SimError> {
        if let Some(step) = self.diverged_at {
            return Err(SimError::ResetRequired { step });
        }
        check_vector("tau", tau, self.nq())?;

        // clamp to the effort limits and report saturation
        for (i, (joint, &tau_i)) in self.joints.iter().zip(tau).enumerate() {
            self.state.tau_applied[i] = tau_i.clamp(-joint.effort, joint.effort);
            self.state.saturated[i] = tau_i.abs() > joint.effort;
        }
        if self.friction_model != FrictionModel::Coulomb {
            let model = self.friction_model;
            let mb = multibody_mut(&mut self.world.multibody_joints, self.multibody);
            for ((bound, &value), &tau_i) in mb
                .frictions_mut()
                .iter_mut()
                .zip(&self.friction)
                .zip(self.state.tau_applied.iter())
            {
                *bound = model.bound(value, tau_i);
            }
        }
        self.apply_joint_efforts();

        self.qd_before.copy_from(&self.state.qd);
        self.world.step();
        self.read_state();

        // backward difference of qd over the step (the paper's measured acceleration)
        let inv_dt = 1.0 / self.dt;
        for ((qdd, &qd), &qd_before) in self
            .state
            .qdd
            .iter_mut()
            .zip(self.state.qd.iter())
            .zip(self.qd_before.iter())
        {
            *qdd = (qd - qd_before) * inv_dt;
        }
        self.state.step += 1;
        self.state.time = self.state.step as f64 * self.dt;
        self.check_divergence()?;
        Ok(&self.state)
    }

    fn multibody(&self) -> &Multibody {
        &self.world.multibody_joints[self.multibody]
    }

    fn multibody_mut(&mut self) -> &mut Multibody {
        multibody_mut(&mut self.world.multibody_joints, self.multibody)
    }

    /// Writes `state.tau_applied` into Rapier as world-frame torque (force) pairs; user forces
    /// accumulate in Rapier, so every body's are cleared first.
    fn apply_joint_efforts(&mut self) {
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

    fn check_divergence(&mut self) -> Result<(), SimError> {
        let not_finite = |quantity: &'static str, values: &DVector<f64>| {
            values
                .iter()
                .position(|v| !v.is_finite())
                .map(|i| (quantity, i, false))
        };
        let too_fast = || {
            self.state
                .qd
                .iter()
                .zip(&self.speed_bounds)
                .position(|(v, (bound, _))| v.abs() > *bound)
                .map(|i| ("qd", i, true))
        };
        let found = not_finite("q", &self.state.q)
            .or_else(|| not_finite("qd", &self.state.qd))
            .or_else(too_fast);
        let Some((quantity, i, speed)) = found else {
            return Ok(());
        };
        self.diverged_at = Some(self.state.step);
        let value = if quantity == "q" {
            self.state.q[i]
        } else {
            self.state.qd[i]
        };
        Err(SimError::Diverged {
            step: self.state.step,
            joint: self.joint_names[i].clone(),
            quantity,
            value,
            limit: if speed {
                self.speed_bounds[i].1.clone()
            } else {
                "a finite value".to_owned()
            },
        })
    }
}

fn multibody_mut(set: &mut MultibodyJointSet, index: MultibodyIndex) -> &mut Multibody {
    match set.get_multibody_mut(index) {
        Some(mb) => mb,
        // `Plant::new` found it, and the plant never changes the topology
        None => unreachable!("the plant's multibody is always in its set"),
    }
}

/// Rotation taking the joint frame's local X (Rapier's free axis) onto the joint `axis`.
fn joint_frame_from_axis(axis: &nalgebra::Unit<Vector3<f64>>) -> Isometry3<f64> {
    let rotation = UnitQuaternion::rotation_between(&Vector3::x(), axis).unwrap_or_else(|| {
        // antiparallel: any half turn about an axis orthogonal to X
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI)
    });
    Isometry3::from_parts(nalgebra::Translation3::identity(), rotation)
}

fn mass_properties(inertia: &RigidInertia) -> MassProperties {
    MassProperties::with_inertia_matrix(
        convert::vector(&inertia.com),
        inertia.mass,
        convert::matrix(&inertia.inertia_about_com),
    )
}

/// Checks that Rapier gave model body `i` the link `i + 1` and the generalized coordinate `i`.
fn check_dof_order(mb: &Multibody, joints: &[Joint], names: &[String]) -> Result<(), SimError> {
    for (i, (joint, name)) in joints.iter().zip(names).enumerate() {
        let link = mb.link(i + 1);
        let ok = link.is_some_and(|l| {
            l.rigid_body_handle() == joint.body && l.assembly_id() == i && l.joint().ndofs() == 1
        });
        if !ok {
            return Err(SimError::Build {
                joint: name.clone(),
                reason: "its link or degree of freedom is out of the model's order",
            });
        }
    }
    if mb.ndofs() != joints.len() {
        return Err(SimError::Build {
            joint: names.last().cloned().unwrap_or_default(),
            reason: "the multibody has extra degrees of freedom",
        });
    }
    Ok(())
}

fn check_size(what: &'static str, v: &[f64], nq: usize) -> Result<(), SimError> {
    if v.len() == nq {
        Ok(())
    } else {
        Err(SimError::SizeMismatch {
            what,
            expected: nq,
            got: v.len(),
        })
    }
}

fn check_vector(what: &'static str, v: &[f64], nq: usize) -> Result<(), SimError> {
    check_size(what, v, nq)?;
    match v.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(index) => Err(SimError::NonFinite { what, index }),
    }
}

fn check_joint_parameters(
    names: &[String],
    what: &'static str,
    values: &[f64],
) -> Result<(), SimError> {
    check_size(what, values, names.len())?;
    match values.iter().position(|v| !(v.is_finite() && *v >= 0.0)) {
        None => Ok(()),
        Some(i) => Err(SimError::InvalidJointParameter {
            joint: names[i].clone(),
            what,
            value: values[i],
        }),
    }
}
