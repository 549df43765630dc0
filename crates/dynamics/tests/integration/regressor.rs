//! The regressors against the algorithms they linearise, on the UR5 (with a payload), a random
//! chain and a random branching tree with prismatic joints, at seeded random states:
//! - `Y(q, qd, qdd)·π = rnea(q, qd, qdd)`;
//! - `Y(q, qd, qd_r, qdd_r)·π = crba·qdd_r + coriolis_matrix·qd_r + gravity`, and the O(n)
//!   pass equals it;
//! - `Y` does not depend on the inertias: one model's `Y` times another's `π` (same kinematics,
//!   other payload) is the other's `rnea`.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::common;

use common::*;
use dynamics::{ArgumentError, Data, DynamicsError, Model, Payload, RigidInertia};
use nalgebra::{DVector, Matrix3, Vector3};

const STATES: u64 = 12;

fn models() -> Vec<Model> {
    let mut loaded = ur5();
    loaded
        .set_payload(Payload {
            mass: 1.7,
            com_in_tool: Vector3::new(0.03, -0.02, 0.08),
            inertia_about_com: Matrix3::new(4e-3, 1e-4, 0.0, 1e-4, 3e-3, -2e-4, 0.0, -2e-4, 5e-3),
        })
        .unwrap();
    let mut models = test_models();
    models.push(loaded);
    models
}

fn for_each_state(mut check: impl FnMut(&Model, &mut Data, [Vec<f64>; 4])) {
    for (k, m) in models().iter().enumerate() {
        let mut d = Data::new(m);
        let mut rng = rng(300 + k as u64);
        for _ in 0..STATES {
            let n = m.nq();
            let state = [
                uniform(&mut rng, n, 3.0),
                uniform(&mut rng, n, 2.0),
                uniform(&mut rng, n, 2.0),
                uniform(&mut rng, n, 5.0),
            ];
            check(m, &mut d, state);
        }
    }
}

#[test]
fn the_joint_torque_regressor_times_the_parameters_is_rnea() {
    for_each_state(|m, d, [q, qd, _, qdd]| {
        let pi = dynamics::dynamic_parameters(m);
        let y = dynamics::joint_torque_regressor(m, d, &q, &qd, &qdd)
            .unwrap()
            .clone();
        assert_eq!(y.shape(), (m.nq(), 10 * m.nq()));
        let tau = dynamics::rnea(m, d, &q, &qd, &qdd).unwrap();
        let err = (&y * &pi - tau).amax();
        assert!(err < 1e-10 * (1.0 + tau.amax()), "{}: {err}", m.name());
    });
}

#[test]
fn the_slotine_li_regressor_is_m_qdd_r_plus_c_qd_r_plus_g() {
    for_each_state(|m, d, [q, qd, qd_r, qdd_r]| {
        let mass = dynamics::crba(m, d, &q).unwrap().clone();
        let c = dynamics::coriolis_matrix(m, d, &q, &qd).unwrap().clone();
        let g = dynamics::gravity(m, d, &q).unwrap().clone();
        let expected =
            &mass * DVector::from_column_slice(&qdd_r) + &c * DVector::from_column_slice(&qd_r) + g;
        let scale = 1e-10 * (1.0 + expected.amax());
        let y = dynamics::slotine_li_regressor(m, d, &q, &qd, &qd_r, &qdd_r)
            .unwrap()
            .clone();
        let err = (&y * dynamics::dynamic_parameters(m) - &expected).amax();
        assert!(err < scale, "{}: regressor {err}", m.name());
        let tau = dynamics::slotine_li_torque(m, d, &q, &qd, &qd_r, &qdd_r).unwrap();
        let err = (tau - &expected).amax();
        assert!(err < scale, "{}: torque {err}", m.name());
        // with the actual velocity as the reference, it is the plain regressor
        let plain = dynamics::joint_torque_regressor(m, d, &q, &qd, &qdd_r)
            .unwrap()
            .clone();
        let same = dynamics::slotine_li_regressor(m, d, &q, &qd, &qd, &qdd_r).unwrap();
        assert!((same - plain).amax() < 1e-12, "{}", m.name());
    });
}

#[test]
fn the_regressor_does_not_depend_on_the_inertias() {
    let bare = ur5();
    let mut loaded = ur5();
    loaded
        .set_payload(Payload::point_mass(2.0, Vector3::new(0.0, 0.05, 0.1)))
        .unwrap();
    let (mut d_bare, mut d_loaded) = (Data::new(&bare), Data::new(&loaded));
    let mut rng = rng(9);
    for _ in 0..STATES {
        let [q, qd, qdd] = [3.0, 2.0, 5.0].map(|s| uniform(&mut rng, 6, s));
        let y = dynamics::joint_torque_regressor(&bare, &mut d_bare, &q, &qd, &qdd).unwrap();
        let tau = dynamics::rnea(&loaded, &mut d_loaded, &q, &qd, &qdd).unwrap();
        let err = (y * dynamics::dynamic_parameters(&loaded) - tau).amax();
        assert!(err < 1e-10 * (1.0 + tau.amax()), "{err}");
        // and the payload changed only the tool body's ten parameters
        let delta = dynamics::dynamic_parameters(&loaded) - dynamics::dynamic_parameters(&bare);
        assert!(delta.rows(0, 50).amax() == 0.0 && (delta[50] - 2.0).abs() < 1e-15);
    }
}

#[test]
fn parameters_convert_both_ways() {
    let mut rng = rng(4);
    for _ in 0..10 {
        let body = random_inertia(&mut rng);
        let pi = body.to_dynamic_parameters();
        // Pinocchio's order: m, m c, then the inertia about the origin by rows of its triangle
        let c = body.com;
        let origin = body.inertia_about_com
            + (Matrix3::identity() * c.norm_squared() - c * c.transpose()) * body.mass;
        assert_eq!(pi[0], body.mass);
        assert!((Vector3::new(pi[1], pi[2], pi[3]) - c * body.mass).amax() < 1e-15);
        let expected = [
            origin[(0, 0)],
            origin[(0, 1)],
            origin[(1, 1)],
            origin[(0, 2)],
            origin[(1, 2)],
            origin[(2, 2)],
        ];
        for (a, b) in pi[4..].iter().zip(expected) {
            assert!((a - b).abs() < 1e-15, "{pi:?}");
        }
        let back = RigidInertia::from_dynamic_parameters(&pi);
        assert!((back.mass - body.mass).abs() < 1e-15);
        assert!((back.com - body.com).amax() < 1e-14);
        assert!((back.inertia_about_com - body.inertia_about_com).amax() < 1e-14);
    }
    let empty = RigidInertia::from_dynamic_parameters(&[0.0; 10]);
    assert_eq!((empty.mass, empty.com), (0.0, Vector3::zeros()));
}

#[test]
fn regressor_arguments_are_checked() {
    let m = ur5();
    let mut d = Data::new(&m);
    let ok = [0.0; 6];
    for (which, short) in ["q", "qd", "qd_r", "qdd_r"].into_iter().zip(0..) {
        let args: [&[f64]; 4] =
            std::array::from_fn(|k| if k == short { &ok[..5] } else { &ok[..] });
        let err = dynamics::slotine_li_regressor(&m, &mut d, args[0], args[1], args[2], args[3])
            .unwrap_err();
        assert!(
            matches!(&err, DynamicsError::Argument(ArgumentError::SizeMismatch { what, expected: 6, got: 5 }) if what == which),
            "{which}: {err:?}"
        );
        let err = dynamics::slotine_li_torque(&m, &mut d, args[0], args[1], args[2], args[3])
            .unwrap_err();
        assert!(
            matches!(err, DynamicsError::Argument(ArgumentError::SizeMismatch { what, .. }) if what == which)
        );
    }
    let nan = [0.0, f64::NAN, 0.0, 0.0, 0.0, 0.0];
    assert!(matches!(
        dynamics::joint_torque_regressor(&m, &mut d, &ok, &ok, &nan),
        Err(DynamicsError::Argument(ArgumentError::NonFinite { .. }))
    ));
    let other = random_tree(3, 4, false);
    assert!(matches!(
        dynamics::joint_torque_regressor(&other, &mut d, &ok[..4], &ok[..4], &ok[..4]),
        Err(DynamicsError::Argument(ArgumentError::SizeMismatch { .. }))
    ));
}
