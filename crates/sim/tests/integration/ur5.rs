//! The UR5 plant against the rigid-body dynamics crate: kinematics, accelerations at rest and
//! in motion, gravity compensation and payload changes.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::common;

use common::{median, relative_error, rk4, rng, uniform, ur5};
use dynamics::{Data, Model, Payload};
use nalgebra::{Matrix3, Vector3};
use sim::{Plant, PlantConfig};

const JOINTS: [&str; 6] = [
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "elbow_joint",
    "wrist_1_joint",
    "wrist_2_joint",
    "wrist_3_joint",
];

fn ideal(model: &Model, substeps: usize) -> PlantConfig {
    PlantConfig {
        substeps,
        ..PlantConfig::frictionless(model.nq())
    }
}

/// Torques that produce a moderate random acceleration `qdd_target` (|qdd_i| <= 5 rad/s²)
/// at `(q, qd)`, by inverse dynamics.
fn moderate_torque(model: &Model, data: &mut Data, q: &[f64], qd: &[f64], qdd: &[f64]) -> Vec<f64> {
    dynamics::rnea(model, data, q, qd, qdd)
        .unwrap()
        .as_slice()
        .to_vec()
}

#[test]
fn joint_names_follow_the_urdf_chain() {
    let model = ur5();
    let plant = Plant::new(&model, PlantConfig::default()).unwrap();
    assert_eq!(plant.nq(), 6);
    assert_eq!(plant.joint_names(), JOINTS);
}

#[test]
fn link_and_tool_poses_match_forward_kinematics() {
    let model = ur5();
    let mut data = Data::new(&model);
    let mut plant = Plant::new(&model, PlantConfig::default()).unwrap();
    let mut rng = rng(1);
    for _ in 0..20 {
        let q = uniform(&mut rng, 6, std::f64::consts::PI);
        plant.reset(&q, &[0.0; 6]).unwrap();
        assert_eq!(
            plant.state().q.as_slice(),
            q.as_slice(),
            "reset sets q bit for bit"
        );
        dynamics::forward_kinematics(&model, &mut data, &q).unwrap();
        for (sim, dyn_) in plant.world_from_bodies().iter().zip(&data.world_from_body) {
            let err = (sim.inverse() * dyn_).to_homogeneous() - nalgebra::Matrix4::identity();
            assert!(err.amax() < 1e-12, "body pose differs by {}", err.amax());
        }
        let err = (plant.state().world_from_tool.inverse() * data.world_from_tool).to_homogeneous()
            - nalgebra::Matrix4::identity();
        assert!(err.amax() < 1e-12, "tool pose differs by {}", err.amax());
    }
}

/// With one substep and `qd = 0`, semi-implicit Euler gives `qd_1 = dt · M⁻¹(tau − g)`: the
/// measured `(qd_1 − 0) / dt` is the articulated-body acceleration itself.
#[test]
fn acceleration_at_rest_equals_forward_dynamics() {
    let model = ur5();
    let mut data = Data::new(&model);
    let mut plant = Plant::new(&model, ideal(&model, 1)).unwrap();
    let mut rng = rng(2);
    let mut worst: f64 = 0.0;
    for _ in 0..50 {
        let q = uniform(&mut rng, 6, std::f64::consts::PI);
        let qdd = uniform(&mut rng, 6, 5.0);
        let tau = moderate_torque(&model, &mut data, &q, &[0.0; 6], &qdd);
        plant.reset(&q, &[0.0; 6]).unwrap();
        let state = plant.step(&tau).unwrap();
        assert!(!state.any_saturated());
        let expected = dynamics::forward_dynamics(&model, &mut data, &q, &[0.0; 6], &tau).unwrap();
        worst = worst.max(relative_error(state.qdd.as_slice(), expected.as_slice()));
    }
    assert!(worst < 1e-9, "worst relative error {worst:e}");
}

#[test]
fn gravity_compensation_holds_a_pose() {
    let model = ur5();
    let mut data = Data::new(&model);
    let mut plant = Plant::new(&model, PlantConfig::frictionless(6)).unwrap();
    let mut rng = rng(3);
    for _ in 0..5 {
        let q0 = uniform(&mut rng, 6, std::f64::consts::PI);
        plant.reset(&q0, &[0.0; 6]).unwrap();
        let steps = (1.0 / plant.dt()).ceil() as usize;
        let mut drift: f64 = 0.0;
        for _ in 0..steps {
            let q = plant.state().q.as_slice().to_vec();
            let g = dynamics::gravity(&model, &mut data, &q)
                .unwrap()
                .as_slice()
                .to_vec();
            let state = plant.step(&g).unwrap();
            let moved = state
                .q
                .iter()
                .zip(&q0)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            drift = drift.max(moved);
        }
        assert!(plant.state().time >= 1.0);
        assert!(drift < 1e-9, "pose drifted by {drift:e} rad");
    }
}

/// One step from random moving states: the measured acceleration against (a) the
/// articulated-body acceleration at the start of the step and (b) the exact mean acceleration
/// over the step, `(qd(dt) − qd(0)) / dt` from a fine RK4 integration of the same dynamics.
/// (b) is the integrator's own error; (a) adds the change of `qdd` over the step.
fn one_step_errors(substeps: usize, samples: usize) -> (f64, f64) {
    let model = ur5();
    let mut data = Data::new(&model);
    let mut plant = Plant::new(&model, ideal(&model, substeps)).unwrap();
    let mut rng = rng(4);
    let (mut vs_aba, mut vs_exact) = (Vec::new(), Vec::new());
    for _ in 0..samples {
        let q = uniform(&mut rng, 6, std::f64::consts::PI);
        let qd = uniform(&mut rng, 6, 1.5);
        let qdd = uniform(&mut rng, 6, 5.0);
        let tau = moderate_torque(&model, &mut data, &q, &qd, &qdd);
        plant.reset(&q, &qd).unwrap();
        let measured = plant.step(&tau).unwrap().qdd.as_slice().to_vec();
        vs_aba.push(relative_error(&measured, &qdd));
        let (_, qd_exact) = rk4(&model, &mut data, &q, &qd, &tau, plant.dt(), 32);
        let mean: Vec<f64> = qd_exact
            .iter()
            .zip(&qd)
            .map(|(a, b)| (a - b) / plant.dt())
            .collect();
        vs_exact.push(relative_error(&measured, &mean));
    }
    (median(vs_aba), median(vs_exact))
}

#[test]
fn one_step_acceleration_in_motion_is_within_the_integrator_error() {
    let mut table = Vec::new();
    for substeps in [1, 2, 4, 8] {
        let (vs_aba, vs_exact) = one_step_errors(substeps, 200);
        eprintln!(
            "substeps {substeps}: median relative error vs ABA at start {vs_aba:.2e}, vs exact step {vs_exact:.2e}"
        );
        table.push((substeps, vs_aba, vs_exact));
    }
    // the integrator's error: first order in the substep length, 1e-2 or less at 4 substeps
    let (_, aba4, exact4) = table[2];
    assert!(exact4 <= 1e-2, "vs exact step at 4 substeps: {exact4:e}");
    let (_, _, exact1) = table[0];
    let (_, _, exact8) = table[3];
    // against the start-of-step ABA the change of qdd over the step adds its own O(dt) gap
    assert!(aba4 <= 5e-2, "vs ABA at 4 substeps: {aba4:e}");
    assert!(
        exact1 / exact8 > 4.0,
        "error does not shrink with substeps: {exact1:e} -> {exact8:e}"
    );
}

fn two_kg() -> Payload {
    Payload {
        mass: 2.0,
        com_in_tool: Vector3::new(0.01, -0.02, 0.05),
        inertia_about_com: Matrix3::from_diagonal(&Vector3::new(2e-3, 2e-3, 1e-3)),
    }
}

/// Mid-run at rest (gravity compensation holds the arm, one substep), a payload change takes
/// effect on the very next step with the acceleration `dynamics` predicts for the same payload;
/// so does its release.
#[test]
fn payload_change_at_rest_matches_dynamics_with_payload() {
    let bare = ur5();
    let mut loaded = bare.clone();
    loaded.set_payload(two_kg()).unwrap();
    let mut data = Data::new(&bare);
    let mut plant = Plant::new(&bare, ideal(&bare, 1)).unwrap();
    let q0 = [0.3, -1.2, 1.5, -0.8, 1.2, 0.4];
    let g_bare = dynamics::gravity(&bare, &mut data, &q0)
        .unwrap()
        .as_slice()
        .to_vec();
    let g_loaded = dynamics::gravity(&loaded, &mut data, &q0)
        .unwrap()
        .as_slice()
        .to_vec();
    let hold = |plant: &mut Plant, g: &[f64]| {
        for _ in 0..200 {
            plant.step(g).unwrap();
        }
        let moved = plant
            .state()
            .q
            .iter()
            .zip(&q0)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(moved < 1e-10, "held pose moved by {moved:e}");
    };
    // pick up: the bare arm's compensation no longer holds the loaded arm
    plant.reset(&q0, &[0.0; 6]).unwrap();
    hold(&mut plant, &g_bare);
    plant.set_payload(&two_kg()).unwrap();
    let (q, qd) = (
        plant.state().q.as_slice().to_vec(),
        plant.state().qd.as_slice().to_vec(),
    );
    let measured = plant.step(&g_bare).unwrap().qdd.as_slice().to_vec();
    let expected = dynamics::forward_dynamics(&loaded, &mut data, &q, &qd, &g_bare).unwrap();
    let err = relative_error(&measured, expected.as_slice());
    assert!(err < 1e-9, "pick-up: relative error {err:e}");
    // release: the loaded arm's compensation no longer holds the bare arm
    plant.reset(&q0, &[0.0; 6]).unwrap();
    hold(&mut plant, &g_loaded);
    plant.set_payload(&Payload::none()).unwrap();
    let (q, qd) = (
        plant.state().q.as_slice().to_vec(),
        plant.state().qd.as_slice().to_vec(),
    );
    let measured = plant.step(&g_loaded).unwrap().qdd.as_slice().to_vec();
    let expected = dynamics::forward_dynamics(&bare, &mut data, &q, &qd, &g_loaded).unwrap();
    let err = relative_error(&measured, expected.as_slice());
    assert!(err < 1e-9, "release: relative error {err:e}");
}

/// Mid-motion at the default configuration (a computed-torque PD on the bare model drives the
/// arm), the step after the change agrees with the exact step of the loaded model within the
/// integrator error, and is far from the exact step of the bare model.
#[test]
fn payload_change_in_motion_matches_dynamics_with_payload() {
    let bare = ur5();
    let mut loaded = bare.clone();
    loaded.set_payload(two_kg()).unwrap();
    let mut data = Data::new(&bare);
    let mut plant = Plant::new(&bare, PlantConfig::frictionless(6)).unwrap();
    let q_goal = [0.3, -1.2, 1.5, -0.8, 1.2, 0.4];
    plant
        .reset(&q_goal, &[0.8, -0.6, 0.9, 0.5, -0.7, 1.0])
        .unwrap();
    let control = |plant: &Plant, data: &mut Data| {
        let s = plant.state();
        let qdd: Vec<f64> = (0..6)
            .map(|i| -25.0 * (s.q[i] - q_goal[i]) - 10.0 * s.qd[i])
            .collect();
        moderate_torque(&bare, data, s.q.as_slice(), s.qd.as_slice(), &qdd)
    };
    for _ in 0..50 {
        let tau = control(&plant, &mut data);
        plant.step(&tau).unwrap();
    }
    assert!(plant.state().qd.norm() > 0.1, "still moving");
    plant.set_payload(&two_kg()).unwrap();
    let (q, qd) = (
        plant.state().q.as_slice().to_vec(),
        plant.state().qd.as_slice().to_vec(),
    );
    let tau = control(&plant, &mut data);
    let measured = plant.step(&tau).unwrap().qdd.as_slice().to_vec();
    let exact_step = |model: &Model, data: &mut Data| -> Vec<f64> {
        let (_, qd1) = rk4(model, data, &q, &qd, &tau, plant.dt(), 32);
        qd1.iter()
            .zip(&qd)
            .map(|(a, b)| (a - b) / plant.dt())
            .collect()
    };
    let with = exact_step(&loaded, &mut data);
    let without = exact_step(&bare, &mut data);
    let err = relative_error(&measured, &with);
    let gap = relative_error(&without, &with);
    eprintln!("payload in motion: error vs loaded {err:.2e}, loaded vs bare {gap:.2e}");
    assert!(err < 1e-2, "relative error with payload {err:e}");
    assert!(
        gap > 10.0 * err,
        "payload effect {gap:e} not resolved above the error {err:e}"
    );
}

/// A payload already on the model when the plant is built is simulated from the first step.
#[test]
fn payload_on_the_model_is_built_in() {
    let mut loaded = ur5();
    loaded.set_payload(two_kg()).unwrap();
    let mut data = Data::new(&loaded);
    let mut plant = Plant::new(&loaded, ideal(&loaded, 1)).unwrap();
    assert_eq!(plant.payload(), &two_kg());
    let q = [0.1, -0.9, 1.1, -1.3, 0.7, 0.2];
    plant.reset(&q, &[0.0; 6]).unwrap();
    let tau = [0.0; 6];
    let measured = plant.step(&tau).unwrap().qdd.as_slice().to_vec();
    let expected = dynamics::forward_dynamics(&loaded, &mut data, &q, &[0.0; 6], &tau).unwrap();
    assert!(relative_error(&measured, expected.as_slice()) < 1e-9);
}

const FRICTION: [f64; 6] = [6.0, 6.0, 4.0, 1.0, 1.0, 0.3];
const SIGNS: [f64; 6] = [1.0, -1.0, 1.0, -1.0, 1.0, -1.0];

/// With friction on every (coupled) joint, gravity compensation plus 90% of each joint's
/// friction torque leaves the arm at rest (to the friction solver's convergence, see
/// `PlantConfig::friction_iterations`).
#[test]
fn coulomb_friction_holds_the_arm_below_the_threshold() {
    let model = ur5();
    let mut data = Data::new(&model);
    let config = PlantConfig {
        friction: Some(FRICTION.to_vec()),
        ..PlantConfig::frictionless(6)
    };
    let mut plant = Plant::new(&model, config).unwrap();
    let q0 = [0.3, -1.2, 1.5, -0.8, 1.2, 0.4];
    plant.reset(&q0, &[0.0; 6]).unwrap();
    for _ in 0..308 {
        let q = plant.state().q.as_slice().to_vec();
        let g = dynamics::gravity(&model, &mut data, &q).unwrap().clone();
        let tau: Vec<f64> = (0..6)
            .map(|i| g[i] + 0.9 * FRICTION[i] * SIGNS[i])
            .collect();
        plant.step(&tau).unwrap();
    }
    let moved = plant
        .state()
        .q
        .iter()
        .zip(&q0)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    eprintln!("UR5 held by friction: moved {moved:.2e} rad in 1 s");
    assert!(moved < 1e-6, "crept by {moved:e} rad");
}

/// Above the thresholds every joint slides, and friction subtracts exactly `f_i` against the
/// motion: from rest with one substep the acceleration is ABA with `tau − f·sign(qd)`.
#[test]
fn coulomb_friction_on_the_sliding_arm_subtracts_f() {
    let model = ur5();
    let mut data = Data::new(&model);
    let config = PlantConfig {
        substeps: 1,
        friction: Some(FRICTION.to_vec()),
        ..PlantConfig::frictionless(6)
    };
    let mut plant = Plant::new(&model, config).unwrap();
    let q = [0.3, -1.2, 1.5, -0.8, 1.2, 0.4];
    plant.reset(&q, &[0.0; 6]).unwrap();
    let g = dynamics::gravity(&model, &mut data, &q).unwrap().clone();
    let tau: Vec<f64> = (0..6)
        .map(|i| g[i] + 1.5 * FRICTION[i] * SIGNS[i])
        .collect();
    let s = plant.step(&tau).unwrap();
    assert!(
        s.qd.iter().all(|v| v.abs() > 1e-6),
        "every joint slides: {:?}",
        s.qd
    );
    let net: Vec<f64> = (0..6)
        .map(|i| tau[i] - FRICTION[i] * s.qd[i].signum())
        .collect();
    let expected = dynamics::forward_dynamics(&model, &mut data, &q, &[0.0; 6], &net).unwrap();
    let err = relative_error(s.qdd.as_slice(), expected.as_slice());
    assert!(err < 1e-9, "relative error {err:e}");
}
