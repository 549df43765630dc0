//! Joint armature (reflected rotor inertia, `Model::armature`) against the same model without
//! it, on the UR5, a random chain and a random branching tree with prismatic joints: `M` gains
//! `diag(a)`, `rnea` gains `a∘qdd`, forward dynamics inverts the new `rnea`, the kinetic energy
//! stays `½ qdᵀ M qd`, the regressors exclude it (`Y·π + a∘qdd_r`), and it survives serde.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::common;

use common::*;
use dynamics::{ArgumentError, Data, DynamicsError, Model};
use nalgebra::{DMatrix, DVector};

const STATES: u64 = 10;

/// Every test model with a random armature (revolute and prismatic joints alike), and the
/// same model without.
fn pairs() -> Vec<(Model, Model)> {
    let mut rng = rng(700);
    test_models()
        .into_iter()
        .map(|plain| {
            let mut geared = plain.clone();
            let a: Vec<f64> = uniform(&mut rng, plain.nq(), 1.0)
                .iter()
                .map(|x| x.abs())
                .collect();
            geared.set_armature(&a).unwrap();
            (plain, geared)
        })
        .collect()
}

fn for_each_state(mut check: impl FnMut(&Model, &Model, &[f64], &[f64], &[f64])) {
    for (k, (plain, geared)) in pairs().iter().enumerate() {
        let mut rng = rng(710 + k as u64);
        for _ in 0..STATES {
            let n = plain.nq();
            let (q, qd, qdd) = (
                uniform(&mut rng, n, 3.0),
                uniform(&mut rng, n, 2.0),
                uniform(&mut rng, n, 5.0),
            );
            check(plain, geared, &q, &qd, &qdd);
        }
    }
}

fn tol(x: &DVector<f64>) -> f64 {
    1e-12 * (1.0 + x.amax())
}

#[test]
fn a_model_has_no_armature_until_one_is_set() {
    for m in test_models() {
        assert_eq!(m.armature(), vec![0.0; m.nq()].as_slice());
    }
}

#[test]
fn armature_adds_its_diagonal_to_the_mass_matrix_and_a_qdd_to_rnea() {
    for_each_state(|plain, geared, q, qd, qdd| {
        let (mut dp, mut dg) = (Data::new(plain), Data::new(geared));
        let a = DVector::from_column_slice(geared.armature());
        let m_plain = dynamics::crba(plain, &mut dp, q).unwrap().clone();
        let m_geared = dynamics::crba(geared, &mut dg, q).unwrap().clone();
        assert!((&m_plain + DMatrix::from_diagonal(&a) - &m_geared).amax() < 1e-12);
        let qdd_v = DVector::from_column_slice(qdd);
        let tau_plain = dynamics::rnea(plain, &mut dp, q, qd, qdd).unwrap().clone();
        let tau_geared = dynamics::rnea(geared, &mut dg, q, qd, qdd).unwrap().clone();
        assert!((&tau_plain + a.component_mul(&qdd_v) - &tau_geared).amax() < tol(&tau_geared));
        // gravity and nonlinear effects do not see the armature
        let nle_plain = dynamics::nonlinear_effects(plain, &mut dp, q, qd)
            .unwrap()
            .clone();
        assert_eq!(
            &nle_plain,
            dynamics::nonlinear_effects(geared, &mut dg, q, qd).unwrap()
        );
        // M qdd + nle = rnea, with the armature in both
        let split = &m_geared * &qdd_v + &nle_plain;
        assert!((split - &tau_geared).amax() < tol(&tau_geared));
    });
}

#[test]
fn forward_dynamics_with_armature_inverts_rnea_with_armature() {
    for_each_state(|_, geared, q, qd, qdd| {
        let mut d = Data::new(geared);
        let tau = dynamics::rnea(geared, &mut d, q, qd, qdd).unwrap().clone();
        let back = dynamics::forward_dynamics(geared, &mut d, q, qd, tau.as_slice()).unwrap();
        assert!((back - DVector::from_column_slice(qdd)).amax() < 1e-9);
    });
}

#[test]
fn kinetic_energy_with_armature_is_half_qd_m_qd() {
    for_each_state(|_, geared, q, qd, _| {
        let mut d = Data::new(geared);
        let m = dynamics::crba(geared, &mut d, q).unwrap().clone();
        let qd_v = DVector::from_column_slice(qd);
        let t = dynamics::kinetic_energy(geared, &mut d, q, qd).unwrap();
        assert!((t - 0.5 * qd_v.dot(&(&m * &qd_v))).abs() < 1e-12 * (1.0 + t));
    });
}

#[test]
fn the_regressors_exclude_armature() {
    for_each_state(|_, geared, q, qd, qdd| {
        let mut d = Data::new(geared);
        let a = DVector::from_column_slice(geared.armature());
        let pi = dynamics::dynamic_parameters(geared);
        let qdd_v = DVector::from_column_slice(qdd);
        let y = dynamics::joint_torque_regressor(geared, &mut d, q, qd, qdd)
            .unwrap()
            .clone();
        let tau = dynamics::rnea(geared, &mut d, q, qd, qdd).unwrap().clone();
        assert!((&y * &pi + a.component_mul(&qdd_v) - &tau).amax() < tol(&tau));
        // Slotine–Li with qd_r = qd/2: the O(n) pass is M qdd_r + C qd_r + g, armature in M
        let qd_r: Vec<f64> = qd.iter().map(|x| 0.5 * x).collect();
        let y = dynamics::slotine_li_regressor(geared, &mut d, q, qd, &qd_r, qdd)
            .unwrap()
            .clone();
        let fast = dynamics::slotine_li_torque(geared, &mut d, q, qd, &qd_r, qdd)
            .unwrap()
            .clone();
        assert!((&y * &pi + a.component_mul(&qdd_v) - &fast).amax() < tol(&fast));
        let m = dynamics::crba(geared, &mut d, q).unwrap().clone();
        let c = dynamics::coriolis_matrix(geared, &mut d, q, qd)
            .unwrap()
            .clone();
        let g = dynamics::gravity(geared, &mut d, q).unwrap().clone();
        let slow = m * qdd_v + c * DVector::from_vec(qd_r) + g;
        assert!((slow - &fast).amax() < 1e-10 * (1.0 + fast.amax()));
    });
}

#[test]
fn armature_survives_serde_and_a_model_without_stores_as_before() {
    for (plain, geared) in pairs() {
        let stored = serde_json::to_string(&geared).unwrap();
        let back: Model = serde_json::from_str(&stored).unwrap();
        assert_eq!(back.armature(), geared.armature());
        // zero armature is left out, and a model stored without the field loads with zeros
        let plain_stored = serde_json::to_string(&plain).unwrap();
        assert!(!plain_stored.contains("armature"));
        let back: Model = serde_json::from_str(&plain_stored).unwrap();
        assert_eq!(back.armature(), plain.armature());
    }
}

#[test]
fn set_armature_refuses_bad_values() {
    let mut m = ur5();
    assert!(matches!(
        m.set_armature(&[0.1; 5]),
        Err(DynamicsError::Argument(ArgumentError::SizeMismatch {
            what,
            expected: 6,
            got: 5
        })) if what == "armature"
    ));
    assert!(matches!(
        m.set_armature(&[0.1, 0.1, f64::NAN, 0.1, 0.1, 0.1]),
        Err(DynamicsError::Argument(ArgumentError::NonFinite {
            index: 2,
            ..
        }))
    ));
    let err = m
        .set_armature(&[0.1, 0.1, 0.1, -0.1, 0.1, 0.1])
        .unwrap_err();
    assert!(matches!(
        err,
        DynamicsError::InvalidJointParameter {
            what: "armature",
            ..
        }
    ));
    assert!(err.to_string().contains("wrist_1_joint"), "{err}");
    assert_eq!(m.armature(), &[0.0; 6]);
}
