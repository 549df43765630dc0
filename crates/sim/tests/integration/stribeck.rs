//! The Stribeck rise of the friction bound on a single joint, against the closed-form motion
//! `M qdd = tau − F(qd)·sign(qd)`, `F(qd) = f + F_s·exp(−(qd / v_s)²)` with `qd` the speed at
//! the start of the step: at rest the joint sticks below `f + F_s` and breaks away above it, at
//! speeds far above `v_s` the bound is the Coulomb `f` again; a zero rise changes no number.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::common;

use common::one_joint;
use dynamics::{ArgumentError, Data, JointKind, Model};
use nalgebra::Vector3;
use sim::{FrictionModel, Plant, PlantConfig, SimError, Stribeck};

const COULOMB: f64 = 2.0;
const EXCESS: f64 = 1.0;
const VELOCITY: f64 = 0.01;

/// A link turning about the vertical axis (gravity does no work on it).
fn turntable() -> Model {
    one_joint(
        JointKind::Revolute,
        Vector3::z(),
        2.0,
        Vector3::new(0.3, 0.0, 0.1),
        Vector3::new(0.01, 0.02, 0.03),
        COULOMB,
        0.0,
    )
}

fn with_stribeck(static_excess: f64) -> PlantConfig {
    PlantConfig {
        stribeck: Some(vec![Stribeck {
            static_excess,
            velocity: VELOCITY,
        }]),
        ..PlantConfig::default()
    }
}

fn joint_inertia(model: &Model) -> f64 {
    let mut data = Data::new(model);
    dynamics::crba(model, &mut data, &[0.0]).unwrap()[(0, 0)]
}

#[test]
fn a_joint_at_rest_sticks_below_coulomb_plus_the_static_excess() {
    let mut plant = Plant::new(&turntable(), with_stribeck(EXCESS)).unwrap();
    // between the Coulomb bound and Coulomb + static excess: Coulomb alone would slide
    for tau in [2.5, -2.9, 2.1] {
        plant.reset(&[0.0], &[0.0]).unwrap();
        for _ in 0..308 {
            plant.step(&[tau]).unwrap();
        }
        let s = plant.state();
        assert!(
            s.q[0].abs() < 1e-9 && s.qd[0].abs() < 1e-9,
            "tau {tau}: crept to q {:e}, qd {:e}",
            s.q[0],
            s.qd[0]
        );
    }
}

#[test]
fn above_it_the_joint_breaks_away_and_at_speed_feels_coulomb_alone() {
    let model = turntable();
    let m = joint_inertia(&model);
    let mut plant = Plant::new(&model, with_stribeck(EXCESS)).unwrap();
    for tau in [3.5, -4.0] {
        plant.reset(&[0.0], &[0.0]).unwrap();
        // the first step from rest is resisted by the whole static bound
        let qdd = plant.step(&[tau]).unwrap().qdd[0];
        let breakaway = (tau - (COULOMB + EXCESS) * tau.signum()) / m;
        assert!(
            ((qdd - breakaway) / breakaway).abs() < 1e-9,
            "tau {tau}: first step qdd {qdd} vs {breakaway}"
        );
        let sliding = (tau - COULOMB * tau.signum()) / m;
        let mut checked = 0;
        for _ in 0..300 {
            let qd_before = plant.state().qd[0];
            let qdd = plant.step(&[tau]).unwrap().qdd[0];
            // exp(−(qd / v_s)²) < 1e-40 beyond 10 v_s
            if qd_before.abs() > 10.0 * VELOCITY {
                assert!(
                    ((qdd - sliding) / sliding).abs() < 1e-9,
                    "tau {tau} at qd {qd_before}: qdd {qdd} vs {sliding}"
                );
                checked += 1;
            }
        }
        assert!(checked > 250, "only {checked} steps at speed");
    }
}

/// Coasting from a speed far above `v_s` with no torque decelerates at `f / M`, as with
/// Coulomb friction alone.
#[test]
fn a_fast_coasting_joint_decelerates_at_the_coulomb_rate() {
    let model = turntable();
    let m = joint_inertia(&model);
    let mut plant = Plant::new(&model, with_stribeck(EXCESS)).unwrap();
    plant.reset(&[0.0], &[1.0]).unwrap();
    while plant.state().qd[0] > 10.0 * VELOCITY {
        let qdd = plant.step(&[0.0]).unwrap().qdd[0];
        assert!((qdd + COULOMB / m).abs() < 1e-9 * COULOMB / m, "qdd {qdd}");
    }
}

/// A rise of zero adds `+0.0` to every bound: the motion is the Coulomb plant's bit for bit,
/// under either friction model.
#[test]
fn a_zero_rise_is_the_plant_without_stribeck_bit_for_bit() {
    for friction_model in FrictionModel::ALL {
        let plain = PlantConfig {
            friction_model,
            ..PlantConfig::default()
        };
        let zero = PlantConfig {
            friction_model,
            ..with_stribeck(0.0)
        };
        let (mut a, mut b) = (
            Plant::new(&turntable(), plain).unwrap(),
            Plant::new(&turntable(), zero).unwrap(),
        );
        a.reset(&[0.0], &[0.5]).unwrap();
        b.reset(&[0.0], &[0.5]).unwrap();
        for k in 0..400 {
            let tau = [4.0 * (k as f64 * 0.05).sin()];
            assert_eq!(a.step(&tau).unwrap(), b.step(&tau).unwrap());
        }
    }
}

#[test]
fn bad_stribeck_entries_are_refused() {
    let bad = |static_excess, velocity, n| PlantConfig {
        stribeck: Some(vec![
            Stribeck {
                static_excess,
                velocity
            };
            n
        ]),
        ..PlantConfig::default()
    };
    assert!(matches!(
        Plant::new(&turntable(), bad(1.0, 0.1, 2)),
        Err(SimError::Argument(ArgumentError::SizeMismatch {
            what,
            expected: 1,
            got: 2
        })) if what == "stribeck"
    ));
    for (excess, velocity, what) in [
        (-1.0, 0.1, "stribeck static_excess"),
        (f64::NAN, 0.1, "stribeck static_excess"),
        (1.0, 0.0, "stribeck velocity"),
        (1.0, f64::INFINITY, "stribeck velocity"),
    ] {
        match Plant::new(&turntable(), bad(excess, velocity, 1)) {
            Err(SimError::InvalidJointParameter { what: w, .. }) => assert_eq!(w, what),
            other => panic!("{excess}, {velocity}: {other:?}"),
        }
    }
}
