//! Prismatic joints: the joint force applied as a force pair reproduces the dynamics crate's
//! forward dynamics, alone and below a revolute joint (so an error in the pair's moment would
//! show up on the upstream joint).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::common;

use common::{one_joint, relative_error, rng, uniform};
use dynamics::{Body, Data, Frame, JointKind, JointLimits, Model, RigidInertia};
use nalgebra::{Isometry3, Matrix3, Unit, Vector3};
use sim::{Plant, PlantConfig};

fn body(
    kind: JointKind,
    parent: Option<usize>,
    origin: Isometry3<f64>,
    axis: Vector3<f64>,
    com: Vector3<f64>,
) -> Body {
    Body {
        joint_name: format!("joint{}", parent.map_or(0, |p| p + 1)),
        link_name: format!("link{}", parent.map_or(0, |p| p + 1)),
        kind,
        parent,
        parent_from_joint: origin,
        axis: Unit::new_normalize(axis),
        limits: JointLimits {
            lower: -10.0,
            upper: 10.0,
            effort: 200.0,
            velocity: 10.0,
        },
        friction: 0.0,
        damping: 0.0,
        inertia: RigidInertia {
            mass: 1.5,
            com,
            inertia_about_com: Matrix3::from_diagonal(&Vector3::new(0.02, 0.03, 0.04)),
        },
    }
}

/// A revolute shoulder about y with a prismatic slide below it along a tilted axis.
fn revolute_prismatic() -> Model {
    let shoulder = body(
        JointKind::Revolute,
        None,
        Isometry3::translation(0.0, 0.0, 0.2),
        Vector3::y(),
        Vector3::new(0.1, 0.0, 0.05),
    );
    let slide = body(
        JointKind::Prismatic,
        Some(0),
        Isometry3::new(Vector3::new(0.3, 0.05, 0.0), Vector3::new(0.2, -0.1, 0.3)),
        Vector3::new(1.0, 0.2, -0.3),
        Vector3::new(0.05, -0.04, 0.1),
    );
    let tool = Frame {
        name: "link1".into(),
        body: 1,
        body_from_frame: Isometry3::identity(),
    };
    Model::new("rp", vec![shoulder, slide], tool).unwrap()
}

fn at_rest_error(model: &Model, q: &[f64], tau: &[f64]) -> f64 {
    let config = PlantConfig {
        substeps: 1,
        ..PlantConfig::frictionless(model.nq())
    };
    let mut plant = Plant::new(model, config).unwrap();
    let qd = vec![0.0; model.nq()];
    plant.reset(q, &qd).unwrap();
    let measured = plant.step(tau).unwrap().qdd.as_slice().to_vec();
    let mut data = Data::new(model);
    let expected = dynamics::forward_dynamics(model, &mut data, q, &qd, tau).unwrap();
    relative_error(&measured, expected.as_slice())
}

#[test]
fn single_slide_under_gravity() {
    let model = one_joint(
        JointKind::Prismatic,
        Vector3::new(1.0, 0.0, 1.0),
        3.0,
        Vector3::new(0.1, 0.2, 0.0),
        Vector3::new(0.01, 0.01, 0.02),
        0.0,
        0.0,
    );
    for (q, tau) in [(0.0, 0.0), (0.4, 25.0), (-0.2, -7.0)] {
        let err = at_rest_error(&model, &[q], &[tau]);
        assert!(err < 1e-9, "q {q}, tau {tau}: relative error {err:e}");
    }
}

#[test]
fn slide_below_a_revolute_joint() {
    let model = revolute_prismatic();
    let mut rng = rng(7);
    for _ in 0..20 {
        let q = uniform(&mut rng, 2, 1.0);
        let tau = uniform(&mut rng, 2, 20.0);
        let err = at_rest_error(&model, &q, &tau);
        assert!(err < 1e-9, "q {q:?}, tau {tau:?}: relative error {err:e}");
    }
}
