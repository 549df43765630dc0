//! Building the Rapier multibody from a [`dynamics::Model`]: one dynamic body per model body,
//! each attached to its parent by a 1-DoF multibody joint.

use dynamics::{JointKind, Model};
use nalgebra::{DVector, Isometry3};
use rapier3d_f64::prelude::{
    GenericJointBuilder, JointAxesMask, Multibody, MultibodyIndex, PhysicsWorld, RigidBodyBuilder,
    RigidBodyHandle,
};

use super::Plant;
use super::checks::{check_joint_parameters, check_stribeck};
use super::joint::{Joint, joint_frame_from_axis};
use crate::convert;
use crate::{PlantConfig, SimError, State};

impl Plant {
    /// Builds the multibody from `model` (its bodies, joints, armature, gravity and current
    /// payload) and sets it at `q = 0`, `qd = 0`.
    ///
    /// # Errors
    /// [`SimError::InvalidConfig`] for a non-positive or non-finite `dt`, a non-positive
    /// `max_speed`, or zero `substeps` or `friction_iterations`; [`SimError::Argument`] or
    /// [`SimError::InvalidJointParameter`] for friction or damping overrides of the wrong
    /// length or with negative or non-finite entries, or Stribeck entries of the wrong length,
    /// with a negative or non-finite `static_excess` or a non-positive or non-finite
    /// `velocity`; [`SimError::Build`] if Rapier builds a different chain than the model's.
    pub fn new(model: &Model, config: PlantConfig) -> Result<Plant, SimError> {
        let nq = model.nq();
        check_config(&config)?;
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
        if let Some(stribeck) = &config.stribeck {
            check_stribeck(&joint_names, stribeck)?;
        }

        let mut world = new_world(model, &config);
        let (base, joints) = insert_links(&mut world, model)?;
        let multibody = multibody_of(&world, base, &joint_names)?;
        let mb = world
            .multibody_joints
            .get_multibody_mut(multibody)
            .ok_or_else(|| no_multibody(&joint_names))?;
        // resolves the fixed root (removing its 6 free DoFs) and places every link
        mb.forward_kinematics(&world.bodies, true);
        check_dof_order(mb, &joints, &joint_names)?;
        mb.damping_mut().copy_from_slice(&damping);
        mb.frictions_mut().copy_from_slice(&friction);
        mb.armature_mut().copy_from_slice(model.armature());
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
            stribeck: config.stribeck,
            state: State::zeros(nq),
            qd_before: DVector::zeros(nq),
            world_from_bodies: vec![Isometry3::identity(); nq],
            diverged_at: None,
        };
        plant.read_state();
        Ok(plant)
    }
}

/// Checks the settings that `Plant::new` uses directly: `dt`, `substeps`, `friction_iterations`.
fn check_config(config: &PlantConfig) -> Result<(), SimError> {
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
    Ok(())
}

/// An empty world with the model's gravity and the configured step and solver iterations.
fn new_world(model: &Model, config: &PlantConfig) -> PhysicsWorld {
    let mut world = PhysicsWorld::new();
    world.gravity = convert::vector(&model.gravity());
    world.integration_parameters.dt = config.dt;
    world.integration_parameters.num_solver_iterations = config.substeps;
    world.integration_parameters.num_internal_pgs_iterations = config.friction_iterations;
    world
}

/// Inserts the fixed base (returned first) and, root to leaf (the model's bodies are
/// topologically ordered), one dynamic body per model body with its multibody joint.
fn insert_links(
    world: &mut PhysicsWorld,
    model: &Model,
) -> Result<(RigidBodyHandle, Vec<Joint>), SimError> {
    let base = world.bodies.insert(RigidBodyBuilder::fixed());
    let mut joints: Vec<Joint> = Vec::with_capacity(model.nq());
    for (i, body) in model.bodies().iter().enumerate() {
        let inertia = model.body_inertia(i);
        let handle = world.bodies.insert(
            RigidBodyBuilder::dynamic()
                .additional_mass_properties(convert::mass_properties(&inertia))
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
    Ok((base, joints))
}

/// The multibody that holds the fixed `base`.
fn multibody_of(
    world: &PhysicsWorld,
    base: RigidBodyHandle,
    names: &[String],
) -> Result<MultibodyIndex, SimError> {
    world
        .multibody_joints
        .rigid_body_link(base)
        .map(|link| link.multibody)
        .ok_or_else(|| no_multibody(names))
}

fn no_multibody(names: &[String]) -> SimError {
    SimError::Build {
        joint: names.first().cloned().unwrap_or_default(),
        reason: "no multibody holds the base",
    }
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
