//! Saturation, typed errors for bad inputs and divergence, and bit-identical repetition.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::common;

use common::{rng, uniform, ur5};
use dynamics::{ArgumentError, Data};
use sim::{Plant, PlantConfig, SimError, SpeedGuard};

#[test]
fn torques_beyond_the_effort_limit_are_clamped_and_reported() {
    let model = ur5();
    let limits: Vec<f64> = model.bodies().iter().map(|b| b.limits.effort).collect();
    // 28 N·m on the light wrist is far beyond any speed bound after one step; not the subject here
    let config = PlantConfig {
        substeps: 1,
        speed_guard: SpeedGuard::Uniform(f64::INFINITY),
        ..PlantConfig::frictionless(6)
    };
    let mut plant = Plant::new(&model, config).unwrap();
    let q = [0.2, -1.0, 1.2, -0.5, 0.8, 0.1];
    plant.reset(&q, &[0.0; 6]).unwrap();
    let tau = [200.0, -151.0, 10.0, 28.5, -3.0, -100.0];
    let state = plant.step(&tau).unwrap().clone();
    let expected_applied: Vec<f64> = tau
        .iter()
        .zip(&limits)
        .map(|(t, l)| t.clamp(-l, *l))
        .collect();
    assert_eq!(state.tau_applied.as_slice(), expected_applied.as_slice());
    let expected_flags: Vec<bool> = tau.iter().zip(&limits).map(|(t, l)| t.abs() > *l).collect();
    assert_eq!(state.saturated, expected_flags);
    assert!(state.saturated[0] && !state.saturated[2]);
    // the arm moves with the clamped torque, not the command
    let mut data = Data::new(&model);
    let qdd =
        dynamics::forward_dynamics(&model, &mut data, &q, &[0.0; 6], &expected_applied).unwrap();
    assert!(common::relative_error(state.qdd.as_slice(), qdd.as_slice()) < 1e-9);
    // and the flags clear when the command is back within the limits
    assert!(!plant.step(&[0.0; 6]).unwrap().any_saturated());
}

#[test]
fn bad_inputs_are_typed_errors_and_step_nothing() {
    let model = ur5();
    let mut plant = Plant::new(&model, PlantConfig::default()).unwrap();
    let before = plant.state().clone();
    let nan = [0.0, 0.0, f64::NAN, 0.0, 0.0, 0.0];
    assert!(matches!(
        plant.step(&nan),
        Err(SimError::Argument(ArgumentError::NonFinite {
            what,
            index: 2
        })) if what == "tau"
    ));
    let inf = [0.0, 0.0, 0.0, 0.0, f64::INFINITY, 0.0];
    assert!(matches!(
        plant.step(&inf),
        Err(SimError::Argument(ArgumentError::NonFinite {
            what,
            index: 4
        })) if what == "tau"
    ));
    assert!(matches!(
        plant.step(&[0.0; 5]),
        Err(SimError::Argument(ArgumentError::SizeMismatch {
            what,
            expected: 6,
            got: 5
        })) if what == "tau"
    ));
    assert_eq!(
        plant.state(),
        &before,
        "a rejected step leaves the state alone"
    );
    assert!(matches!(
        plant.reset(&nan, &[0.0; 6]),
        Err(SimError::Argument(ArgumentError::NonFinite {
            what,
            index: 2
        })) if what == "q"
    ));
    assert!(matches!(
        plant.reset(&[0.0; 6], &[0.0; 7]),
        Err(SimError::Argument(ArgumentError::SizeMismatch { what, .. })) if what == "qd"
    ));
    assert!(matches!(
        plant.set_friction(&[-1.0, 0.0, 0.0, 0.0, 0.0, 0.0]),
        Err(SimError::InvalidJointParameter {
            what: "friction",
            ..
        })
    ));
    assert!(matches!(
        plant.set_damping(&[0.0; 3]),
        Err(SimError::Argument(ArgumentError::SizeMismatch {
            what,
            ..
        })) if what == "damping"
    ));
    let bad_payload = dynamics::Payload {
        mass: -1.0,
        ..dynamics::Payload::none()
    };
    assert!(matches!(
        plant.set_payload(&bad_payload),
        Err(SimError::Dynamics(_))
    ));
    assert_eq!(plant.payload(), &dynamics::Payload::none());
    for config in [
        PlantConfig {
            dt: 0.0,
            ..PlantConfig::default()
        },
        PlantConfig {
            dt: f64::NAN,
            ..PlantConfig::default()
        },
        PlantConfig {
            substeps: 0,
            ..PlantConfig::default()
        },
        PlantConfig {
            friction_iterations: 0,
            ..PlantConfig::default()
        },
        PlantConfig {
            speed_guard: SpeedGuard::Uniform(-1.0),
            ..PlantConfig::default()
        },
        PlantConfig {
            speed_guard: SpeedGuard::VelocityLimits { margin: f64::NAN },
            ..PlantConfig::default()
        },
        PlantConfig {
            speed_guard: SpeedGuard::VelocityLimits { margin: 0.0 },
            ..PlantConfig::default()
        },
    ] {
        assert!(matches!(
            Plant::new(&model, config),
            Err(SimError::InvalidConfig { .. })
        ));
    }
    let short = PlantConfig {
        friction: Some(vec![0.0; 2]),
        ..PlantConfig::default()
    };
    assert!(matches!(
        Plant::new(&model, short),
        Err(SimError::Argument(ArgumentError::SizeMismatch {
            what,
            ..
        })) if what == "friction"
    ));
}

/// An arm falling under gravity with no torque passes any speed bound: the step that crosses
/// it is the error, the same step an unbounded plant first exceeds it, and stepping stays
/// refused until a reset.
#[test]
fn divergence_is_an_error_on_the_step_it_happens() {
    let model = ur5();
    let bound = 2.0;
    let q0 = [0.0, -0.3, 0.2, 0.0, 0.5, 0.0];
    let mut bounded = Plant::new(
        &model,
        PlantConfig {
            speed_guard: SpeedGuard::Uniform(bound),
            ..PlantConfig::frictionless(6)
        },
    )
    .unwrap();
    let mut free = Plant::new(&model, PlantConfig::frictionless(6)).unwrap();
    bounded.reset(&q0, &[0.0; 6]).unwrap();
    free.reset(&q0, &[0.0; 6]).unwrap();
    let first_over = (1..=1000u64)
        .find(|_| free.step(&[0.0; 6]).unwrap().qd.amax() > bound)
        .expect("the arm falls fast enough");
    let err = (1..=1000u64)
        .find_map(|_| bounded.step(&[0.0; 6]).err())
        .unwrap();
    match err {
        SimError::Diverged {
            step,
            quantity,
            value,
            ..
        } => {
            assert_eq!(step, first_over);
            assert_eq!(quantity, "qd");
            assert!(value.abs() > bound);
        }
        other => panic!("expected Diverged, got {other:?}"),
    }
    assert!(
        matches!(bounded.step(&[0.0; 6]), Err(SimError::ResetRequired { step }) if step == first_over)
    );
    bounded.reset(&q0, &[0.0; 6]).unwrap();
    assert!(bounded.step(&[0.0; 6]).is_ok());
}

/// The default guard is each joint's own URDF velocity limit times the margin, and the error
/// names the joint, the bound and the limit it comes from: a wrist rated at a tenth of the
/// others' speed trips first, on the step its speed first passes 16 × its own limit.
#[test]
fn the_default_guard_scales_each_joints_urdf_velocity_limit() {
    // wrist 2's limit is the fifth `velocity` attribute in the chain order
    let xml = common::ur5_xml();
    let (at, _) = xml.match_indices("velocity=\"3.15\"").nth(4).unwrap();
    let edited = format!("{}velocity=\"0.315\"{}", &xml[..at], &xml[at + 15..]);
    let model = dynamics::Model::from_urdf_str(&edited, "tool0").unwrap();
    let limits: Vec<f64> = model.bodies().iter().map(|b| b.limits.velocity).collect();
    assert_eq!(limits, [3.15, 3.15, 3.15, 3.15, 0.315, 3.15]);
    let bound = SpeedGuard::DEFAULT_MARGIN * 0.315;
    let q0 = [0.0, -0.3, 0.2, 0.0, 0.5, 0.0];
    let mut guarded = Plant::new(&model, PlantConfig::frictionless(6)).unwrap();
    let mut free = Plant::new(
        &model,
        PlantConfig {
            speed_guard: SpeedGuard::Uniform(f64::INFINITY),
            ..PlantConfig::frictionless(6)
        },
    )
    .unwrap();
    guarded.reset(&q0, &[0.0; 6]).unwrap();
    free.reset(&q0, &[0.0; 6]).unwrap();
    let first_over = (1..=1540u64)
        .find(|_| {
            let qd = &free.step(&[0.0; 6]).unwrap().qd;
            qd.iter()
                .zip(&limits)
                .any(|(v, l)| v.abs() > SpeedGuard::DEFAULT_MARGIN * l)
        })
        .expect("the free swing passes a guard");
    let err = (1..=1540u64)
        .find_map(|_| guarded.step(&[0.0; 6]).err())
        .unwrap();
    let SimError::Diverged {
        step, joint, value, ..
    } = &err
    else {
        panic!("expected Diverged, got {err:?}");
    };
    assert_eq!((*step, joint.as_str()), (first_over, "wrist_2_joint"));
    assert!(value.abs() > bound && value.abs() < 50.0, "{value}");
    let message = err.to_string();
    for words in [
        "wrist_2_joint",
        &format!("{bound}"),
        "16 × its URDF velocity limit 0.315",
    ] {
        assert!(message.contains(words), "`{words}` not in `{message}`");
    }
}

fn run(plant: &mut Plant, seed: u64) -> Vec<sim::State> {
    let mut rng = rng(seed);
    let q = uniform(&mut rng, 6, 2.0);
    let qd = uniform(&mut rng, 6, 1.0);
    plant.reset(&q, &qd).unwrap();
    (0..200)
        .map(|k| {
            if k == 100 {
                plant
                    .set_payload(&dynamics::Payload::point_mass(
                        1.0,
                        nalgebra::Vector3::new(0.0, 0.0, 0.05),
                    ))
                    .unwrap();
            }
            let scale = [20.0, 20.0, 10.0, 0.5, 0.5, 0.05];
            let tau: Vec<f64> = uniform(&mut rng, 6, 1.0)
                .iter()
                .zip(scale)
                .map(|(u, s)| u * s)
                .collect();
            plant.step(&tau).unwrap().clone()
        })
        .collect()
}

#[test]
fn same_inputs_give_bit_identical_states() {
    let model = ur5();
    let mut a = Plant::new(&model, PlantConfig::default()).unwrap();
    let mut b = Plant::new(&model, PlantConfig::default()).unwrap();
    let first = run(&mut a, 11);
    assert_eq!(first, run(&mut b, 11), "two plants");
    a.set_payload(&dynamics::Payload::none()).unwrap();
    assert_eq!(first, run(&mut a, 11), "the same plant after a reset");
    // a different input does change the trajectory
    let mut c = Plant::new(&model, PlantConfig::default()).unwrap();
    assert_ne!(first, run(&mut c, 12));
}

#[test]
fn plant_is_send() {
    fn assert_send<T: Send>() {}
    assert_send::<Plant>();
}

/// A bare step applies a torque past the effort limits as it is: after it, a checked step
/// reaches the state a plant whose limits are ten times higher reaches with the same torque,
/// and not the clamped plant's.
#[test]
fn a_bare_step_applies_a_torque_past_the_effort_limits_unclamped() {
    let model = ur5();
    let mut bodies = model.bodies().to_vec();
    for body in &mut bodies {
        body.limits.effort *= 10.0;
    }
    let strong = dynamics::Model::new("ur5", bodies, model.tool().clone()).unwrap();
    let config = PlantConfig {
        speed_guard: SpeedGuard::Uniform(f64::INFINITY),
        ..PlantConfig::frictionless(6)
    };
    let (mut bare, mut clamped, mut unlimited) = (
        Plant::new(&model, config.clone()).unwrap(),
        Plant::new(&model, config.clone()).unwrap(),
        Plant::new(&strong, config).unwrap(),
    );
    let q = [0.2, -1.0, 1.2, -0.5, 0.8, 0.1];
    // past the limits on joints 0, 1 and 3 (150, 150, 28 N·m)
    let tau = [200.0, -151.0, 10.0, 28.5, -3.0, 1.0];
    for plant in [&mut bare, &mut clamped, &mut unlimited] {
        plant.reset(&q, &[0.0; 6]).unwrap();
    }
    bare.bare_step(&tau);
    assert_eq!(bare.state().tau_applied.as_slice(), tau);
    let after_bare = bare.step(&[0.0; 6]).unwrap();
    unlimited.step(&tau).unwrap();
    let after_unlimited = unlimited.step(&[0.0; 6]).unwrap();
    assert_eq!(after_bare.q, after_unlimited.q);
    assert_eq!(after_bare.qd, after_unlimited.qd);
    clamped.step(&tau).unwrap();
    assert!(clamped.state().saturated[..4] == [true, true, false, true]);
    let after_clamped = clamped.step(&[0.0; 6]).unwrap();
    assert_ne!(after_bare.qd, after_clamped.qd);
}

#[test]
fn bare_steps_reach_the_state_checked_steps_reach_and_read_nothing() {
    let model = ur5();
    // friction and damping, so that Rapier's joint constraints are part of both steps
    let config = PlantConfig {
        friction: Some(vec![0.5, 0.5, 0.3, 0.1, 0.1, 0.1]),
        damping: Some(vec![0.2; 6]),
        ..PlantConfig::default()
    };
    let mut checked = Plant::new(&model, config.clone()).unwrap();
    let mut bare = Plant::new(&model, config).unwrap();
    let q = [0.3, -1.2, 1.5, -0.8, 1.2, 0.4];
    let qd = [0.5, -0.4, 0.6, 0.3, -0.5, 0.8];
    checked.reset(&q, &qd).unwrap();
    let start = bare.reset(&q, &qd).unwrap().clone();
    let mut r = rng(5);
    let torques: Vec<Vec<f64>> = (0..20).map(|_| uniform(&mut r, 6, 5.0)).collect();
    for tau in &torques[..19] {
        checked.step(tau).unwrap();
        bare.bare_step(tau);
    }
    // nothing was read back: the state is still the reset's
    assert_eq!(bare.state().q, start.q);
    assert_eq!(bare.state().qd, start.qd);
    let after_checked = checked.step(&torques[19]).unwrap().clone();
    let after_bare = bare.step(&torques[19]).unwrap();
    assert_eq!(after_bare.q, after_checked.q);
    assert_eq!(after_bare.qd, after_checked.qd);
    assert_ne!(after_checked.q, start.q);
}
