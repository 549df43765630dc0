//! Joint Coulomb friction, the paper's friction rule and viscous damping on a single joint,
//! against the closed-form single-joint motion `M qdd = tau − F·sign(qd) − b·qd`, with
//! `F = f` (Coulomb) or `F = max(f, |tau|/3)` (the paper's §IV-D).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::common;

use common::one_joint;
use dynamics::{Data, JointKind, Model};
use nalgebra::Vector3;
use sim::{FrictionModel, Plant, PlantConfig};

/// A link turning about the vertical axis, its centre of mass 0.3 m off the axis (gravity
/// does no work on it).
fn turntable(friction: f64, damping: f64) -> Model {
    one_joint(
        JointKind::Revolute,
        Vector3::z(),
        2.0,
        Vector3::new(0.3, 0.0, 0.1),
        Vector3::new(0.01, 0.02, 0.03),
        friction,
        damping,
    )
}

/// `M_11` of the single joint, from the dynamics crate's composite-rigid-body algorithm.
fn joint_inertia(model: &Model) -> f64 {
    let mut data = Data::new(model);
    dynamics::crba(model, &mut data, &[0.0]).unwrap()[(0, 0)]
}

#[test]
fn coulomb_friction_holds_below_the_threshold() {
    let model = turntable(2.0, 0.0);
    let mut plant = Plant::new(&model, PlantConfig::default()).unwrap();
    assert_eq!(plant.friction(), [2.0]);
    for tau in [1.9, -1.5, 0.5] {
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
fn coulomb_friction_above_the_threshold_leaves_tau_minus_f() {
    let f = 2.0;
    let model = turntable(f, 0.0);
    let m = joint_inertia(&model);
    for substeps in [1, 4] {
        let config = PlantConfig {
            substeps,
            ..PlantConfig::default()
        };
        let mut plant = Plant::new(&model, config).unwrap();
        for tau in [3.0, -5.0] {
            plant.reset(&[0.0], &[0.0]).unwrap();
            let expected = (tau - f * f64::signum(tau)) / m;
            for _ in 0..100 {
                let qdd = plant.step(&[tau]).unwrap().qdd[0];
                assert!(
                    ((qdd - expected) / expected).abs() < 1e-9,
                    "substeps {substeps}, tau {tau}: qdd {qdd} vs {expected}"
                );
            }
        }
    }
}

/// Coasting with no torque, friction decelerates at f/M until the joint stops, then holds it.
#[test]
fn coulomb_friction_stops_a_coasting_joint() {
    let f = 0.5;
    let model = turntable(f, 0.0);
    let m = joint_inertia(&model);
    let mut plant = Plant::new(&model, PlantConfig::default()).unwrap();
    plant.reset(&[0.0], &[1.0]).unwrap();
    let stop_time = m * 1.0 / f;
    let stop_angle = 0.5 * 1.0 * stop_time;
    while plant.state().time < stop_time - 2.0 * plant.dt() {
        let qdd = plant.step(&[0.0]).unwrap().qdd[0];
        assert!(
            (qdd + f / m).abs() < 1e-9 * f / m,
            "qdd {qdd} vs {}",
            -f / m
        );
    }
    for _ in 0..300 {
        plant.step(&[0.0]).unwrap();
    }
    let s = plant.state();
    assert!(s.qd[0].abs() < 1e-9, "still moving at {:e}", s.qd[0]);
    // the stopping angle of the exact motion, within the integrator's first-order error
    assert!(
        (s.q[0] - stop_angle).abs() < 2.0 * plant.dt(),
        "stopped at {} vs {stop_angle}",
        s.q[0]
    );
}

/// With no torque, `M qdd = −b qd` gives `qd(t) = qd0·exp(−b t / M)` and
/// `q(t) = qd0·(M / b)·(1 − exp(−b t / M))`. Rapier's damping is implicit Euler per substep,
/// `(1 + h b / M)^(−n)`, whose relative error after time t is about `(b/M)² h t / 2`.
#[test]
fn viscous_damping_decays_exponentially() {
    let model = turntable(0.0, 1.0);
    let m = joint_inertia(&model);
    let b = 2.0 * m; // decay rate b/M = 2 /s
    let mut plant = Plant::new(&model, PlantConfig::default()).unwrap();
    plant.set_damping(&[b]).unwrap();
    assert_eq!(plant.damping(), [b]);
    plant.reset(&[0.0], &[1.0]).unwrap();
    let rate = b / m;
    let h = plant.dt() / plant.substeps() as f64;
    let mut worst: (f64, f64) = (0.0, 0.0);
    for _ in 0..308 {
        let s = plant.step(&[0.0]).unwrap();
        let t = s.time;
        let qd_exact = (-rate * t).exp();
        let q_exact = (1.0 - (-rate * t).exp()) / rate;
        let bound = rate * rate * h * t; // twice the leading error term
        assert!(
            (s.qd[0] / qd_exact - 1.0).abs() <= bound,
            "t {t}: qd {} vs {qd_exact}",
            s.qd[0]
        );
        // q accumulates the end-of-substep speed, one substep ahead: a further h·rate
        assert!(
            (s.q[0] / q_exact - 1.0).abs() <= bound + h * rate,
            "t {t}: q {} vs {q_exact}",
            s.q[0]
        );
        worst.0 = worst.0.max((s.qd[0] / qd_exact - 1.0).abs());
        worst.1 = worst.1.max((s.q[0] / q_exact - 1.0).abs());
    }
    eprintln!(
        "damping: worst relative error qd {:.2e}, q {:.2e} (h = {h:.2e} s)",
        worst.0, worst.1
    );
}

/// Without an override the URDF `<dynamics>` values are used, and Rapier's default 0.1 joint
/// damping is gone: an undamped joint keeps its speed exactly.
#[test]
fn urdf_values_replace_rapier_defaults() {
    let model = turntable(0.0, 0.0);
    let mut plant = Plant::new(&model, PlantConfig::default()).unwrap();
    assert_eq!(plant.damping(), [0.0]);
    plant.reset(&[0.0], &[1.0]).unwrap();
    for _ in 0..308 {
        plant.step(&[0.0]).unwrap();
    }
    assert!((plant.state().qd[0] - 1.0).abs() < 1e-12);
    let damped = Plant::new(&turntable(0.7, 0.3), PlantConfig::default()).unwrap();
    assert_eq!(damped.friction(), [0.7]);
    assert_eq!(damped.damping(), [0.3]);
}

/// The paper's rule (§IV-D): under a constant torque the joint stays put while `|tau| <= thr`,
/// and otherwise accelerates with `tau − sign(tau)·max(thr, |tau|/3)`: by `tau − thr` between
/// `thr` and `3·thr`, by `2/3·tau` beyond.
#[test]
fn the_papers_friction_rule_holds_below_the_threshold_and_keeps_two_thirds_above() {
    let thr = 2.0;
    let model = turntable(thr, 0.0);
    let m = joint_inertia(&model);
    for substeps in [1, 4] {
        let config = PlantConfig {
            substeps,
            friction_model: FrictionModel::Paper,
            ..PlantConfig::default()
        };
        let mut plant = Plant::new(&model, config).unwrap();
        assert_eq!(
            (plant.friction(), plant.friction_model()),
            (&[thr][..], FrictionModel::Paper)
        );
        for tau in [1.9, -2.0, 0.5] {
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
        for tau in [3.0, -5.0, 9.0, -30.0] {
            plant.reset(&[0.0], &[0.0]).unwrap();
            let friction = thr.max(f64::abs(tau) / 3.0);
            let expected = (tau - friction * f64::signum(tau)) / m;
            for _ in 0..100 {
                let qdd = plant.step(&[tau]).unwrap().qdd[0];
                assert!(
                    ((qdd - expected) / expected).abs() < 1e-9,
                    "substeps {substeps}, tau {tau}: qdd {qdd} vs {expected}"
                );
            }
        }
    }
    // the bound follows the torque of each step: a joint sliding under 30 N·m that is then
    // driven by 3 N·m feels thr = 2 N·m again, not 10 N·m
    let mut plant = Plant::new(
        &model,
        PlantConfig {
            friction_model: FrictionModel::Paper,
            ..PlantConfig::default()
        },
    )
    .unwrap();
    plant.reset(&[0.0], &[0.0]).unwrap();
    for _ in 0..10 {
        plant.step(&[30.0]).unwrap();
    }
    let qdd = plant.step(&[3.0]).unwrap().qdd[0];
    assert!(
        ((qdd - 1.0 / m) * m).abs() < 1e-9,
        "qdd {qdd} vs {}",
        1.0 / m
    );
}
