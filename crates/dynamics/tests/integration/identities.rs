//! Identities between the algorithms (as Pinocchio's unit tests check them), on the UR5, a
//! random chain and a random branching tree, at seeded random states.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::common;

use common::*;
use dynamics::{Data, Model};
use nalgebra::{DMatrix, DVector, Vector3};

const STATES: u64 = 20;

fn for_each_state(mut check: impl FnMut(&Model, &mut Data, &[f64], &[f64], &[f64])) {
    for (k, m) in test_models().iter().enumerate() {
        let mut d = Data::new(m);
        let mut rng = rng(100 + k as u64);
        for _ in 0..STATES {
            let n = m.nq();
            let (q, qd, qdd) = (
                uniform(&mut rng, n, 3.0),
                uniform(&mut rng, n, 2.0),
                uniform(&mut rng, n, 5.0),
            );
            check(m, &mut d, &q, &qd, &qdd);
        }
    }
}

#[test]
fn crba_times_qdd_plus_nle_equals_rnea() {
    for_each_state(|m, d, q, qd, qdd| {
        let tau = dynamics::rnea(m, d, q, qd, qdd).unwrap().clone();
        let nle = dynamics::nonlinear_effects(m, d, q, qd).unwrap().clone();
        let mass = dynamics::crba(m, d, q).unwrap();
        let err = (mass * DVector::from_column_slice(qdd) + nle - &tau).amax();
        assert!(err < 1e-10 * (1.0 + tau.amax()), "{}: {err}", m.name());
    });
}

#[test]
fn rnea_at_rest_is_gravity_and_nle_at_rest_too() {
    for_each_state(|m, d, q, _, _| {
        let zero = vec![0.0; m.nq()];
        let tau = dynamics::rnea(m, d, q, &zero, &zero).unwrap().clone();
        let nle = dynamics::nonlinear_effects(m, d, q, &zero).unwrap().clone();
        let g = dynamics::gravity(m, d, q).unwrap();
        assert!((&tau - g).amax() < 1e-12 * (1.0 + g.amax()));
        assert!((&nle - g).amax() < 1e-12 * (1.0 + g.amax()));
    });
}

#[test]
fn mass_matrix_is_symmetric_positive_definite() {
    for_each_state(|m, d, q, _, _| {
        let mass = dynamics::crba(m, d, q).unwrap();
        assert!((mass - mass.transpose()).amax() == 0.0);
        let eig = mass.clone().symmetric_eigenvalues();
        assert!(eig.min() > 0.0, "{}: {eig}", m.name());
    });
}

#[test]
fn kinetic_energy_is_half_qd_m_qd() {
    for_each_state(|m, d, q, qd, _| {
        let t = dynamics::kinetic_energy(m, d, q, qd).unwrap();
        let qd = DVector::from_column_slice(qd);
        let mass = dynamics::crba(m, d, q).unwrap();
        let expected = 0.5 * qd.dot(&(mass * &qd));
        assert!(
            (t - expected).abs() < 1e-12 * (1.0 + expected),
            "{t} vs {expected}"
        );
    });
}

#[test]
fn gravity_is_the_gradient_of_potential_energy() {
    let h = 1e-6;
    for_each_state(|m, d, q, _, _| {
        let g = dynamics::gravity(m, d, q).unwrap().clone();
        for j in 0..m.nq() {
            let mut e = vec![0.0; m.nq()];
            e[j] = 1.0;
            let plus = dynamics::potential_energy(m, d, &axpy(q, h, &e)).unwrap();
            let minus = dynamics::potential_energy(m, d, &axpy(q, -h, &e)).unwrap();
            let fd = (plus - minus) / (2.0 * h);
            assert!(
                (fd - g[j]).abs() < 1e-6 * (1.0 + g.amax()),
                "{}: {fd} vs {}",
                m.name(),
                g[j]
            );
        }
    });
}

#[test]
fn coriolis_matrix_times_qd_is_nle_minus_gravity() {
    for_each_state(|m, d, q, qd, _| {
        let nle = dynamics::nonlinear_effects(m, d, q, qd).unwrap().clone();
        let g = dynamics::gravity(m, d, q).unwrap().clone();
        let c = dynamics::coriolis_matrix(m, d, q, qd).unwrap();
        let err = (c * DVector::from_column_slice(qd) - (&nle - &g)).amax();
        assert!(err < 1e-10 * (1.0 + nle.amax()), "{}: {err}", m.name());
    });
}

#[test]
fn mdot_minus_two_c_is_skew_symmetric() {
    // Ṁ = dM/dt along qd, by central differences (error O(h²)).
    let h = 1e-5;
    for_each_state(|m, d, q, qd, _| {
        let mdot: DMatrix<f64> =
            (mass_matrix(m, &axpy(q, h, qd)) - mass_matrix(m, &axpy(q, -h, qd))) / (2.0 * h);
        let c = dynamics::coriolis_matrix(m, d, q, qd).unwrap();
        let n = mdot - c * 2.0;
        let err = (&n + n.transpose()).amax();
        assert!(err < 1e-6 * (1.0 + c.amax()), "{}: {err}", m.name());
    });
}

#[test]
fn forward_dynamics_inverts_rnea() {
    for_each_state(|m, d, q, qd, qdd| {
        let tau = dynamics::rnea(m, d, q, qd, qdd).unwrap().clone();
        let back = dynamics::forward_dynamics(m, d, q, qd, tau.as_slice()).unwrap();
        let err = (back - DVector::from_column_slice(qdd)).amax();
        assert!(err < 1e-9, "{}: {err}", m.name());
    });
}

#[test]
fn tool_jacobian_matches_finite_differenced_forward_kinematics() {
    let h = 1e-6;
    for_each_state(|m, d, q, _, _| {
        let jac = dynamics::tool_jacobian(m, d, q).unwrap().clone();
        for j in 0..m.nq() {
            let mut e = vec![0.0; m.nq()];
            e[j] = 1.0;
            dynamics::forward_kinematics(m, d, &axpy(q, h, &e)).unwrap();
            let plus = d.world_from_tool;
            dynamics::forward_kinematics(m, d, &axpy(q, -h, &e)).unwrap();
            let minus = d.world_from_tool;
            let linear = (plus.translation.vector - minus.translation.vector) / (2.0 * h);
            // world-frame angular velocity: R(q+h) R(q-h)ᵀ = exp(2h ω×) + O(h³); its
            // quaternion's vector part is h ω (acos-based angles lose half the digits here)
            let rel = plus.rotation * minus.rotation.inverse();
            let angular: Vector3<f64> = rel.imag() * rel.w.signum() / h;
            let col = jac.column(j);
            let err_w = (col.fixed_rows::<3>(0) - angular).amax();
            let err_v = (col.fixed_rows::<3>(3) - linear).amax();
            assert!(
                err_w < 1e-7 && err_v < 1e-7,
                "{} column {j}: {err_w} {err_v}",
                m.name()
            );
        }
    });
}

#[test]
fn power_balance_d_dt_energy_equals_qd_dot_tau() {
    // Along the motion qdd = FD(q, qd, tau): d/dt (T + V) = qdᵀ tau.
    let h = 1e-6;
    for_each_state(|m, d, q, qd, tau| {
        let qdd = dynamics::forward_dynamics(m, d, q, qd, tau)
            .unwrap()
            .clone();
        let mut energy = |s: f64| {
            let (qs, qds) = (axpy(q, s, qd), axpy(qd, s, qdd.as_slice()));
            dynamics::kinetic_energy(m, d, &qs, &qds).unwrap()
                + dynamics::potential_energy(m, d, &qs).unwrap()
        };
        let de_dt = (energy(h) - energy(-h)) / (2.0 * h);
        let power: f64 = qd.iter().zip(tau).map(|(a, b)| a * b).sum();
        assert!(
            (de_dt - power).abs() < 1e-5 * (1.0 + power.abs()),
            "{}: {de_dt} vs {power}",
            m.name()
        );
    });
}

#[test]
fn unforced_rk4_motion_conserves_energy() {
    for m in test_models() {
        let mut d = Data::new(&m);
        let n = m.nq();
        let zero = vec![0.0; n];
        let mut rng = rng(7);
        let (mut q, mut qd) = (uniform(&mut rng, n, 2.0), uniform(&mut rng, n, 1.0));
        let energy = |d: &mut Data, q: &[f64], qd: &[f64]| {
            dynamics::kinetic_energy(&m, d, q, qd).unwrap()
                + dynamics::potential_energy(&m, d, q).unwrap()
        };
        let e0 = energy(&mut d, &q, &qd);
        let dt = 1e-4;
        for _ in 0..200 {
            let mut accel = |q: &[f64], qd: &[f64]| {
                dynamics::forward_dynamics(&m, &mut d, q, qd, &zero)
                    .unwrap()
                    .as_slice()
                    .to_vec()
            };
            let k1 = (qd.clone(), accel(&q, &qd));
            let k2q = axpy(&q, dt / 2.0, &k1.0);
            let k2v = axpy(&qd, dt / 2.0, &k1.1);
            let k2 = (k2v.clone(), accel(&k2q, &k2v));
            let k3q = axpy(&q, dt / 2.0, &k2.0);
            let k3v = axpy(&qd, dt / 2.0, &k2.1);
            let k3 = (k3v.clone(), accel(&k3q, &k3v));
            let k4q = axpy(&q, dt, &k3.0);
            let k4v = axpy(&qd, dt, &k3.1);
            let k4 = (k4v.clone(), accel(&k4q, &k4v));
            for i in 0..n {
                q[i] += dt / 6.0 * (k1.0[i] + 2.0 * k2.0[i] + 2.0 * k3.0[i] + k4.0[i]);
                qd[i] += dt / 6.0 * (k1.1[i] + 2.0 * k2.1[i] + 2.0 * k3.1[i] + k4.1[i]);
            }
        }
        let e1 = energy(&mut d, &q, &qd);
        assert!(
            (e1 - e0).abs() < 1e-8 * (1.0 + e0.abs()),
            "{}: {e0} -> {e1}",
            m.name()
        );
    }
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]

    /// On the UR5 over arbitrary states: forward dynamics inverts RNEA, and RNEA splits into
    /// `M qdd + C qd + g` with the Coriolis matrix.
    #[test]
    fn ur5_inverse_and_forward_dynamics_agree(
        q in proptest::array::uniform6(-6.2f64..6.2),
        qd in proptest::array::uniform6(-3.15f64..3.15),
        qdd in proptest::array::uniform6(-20.0f64..20.0),
    ) {
        let m = ur5();
        let mut d = Data::new(&m);
        let tau = dynamics::rnea(&m, &mut d, &q, &qd, &qdd).unwrap().clone();
        let g = dynamics::gravity(&m, &mut d, &q).unwrap().clone();
        let c = dynamics::coriolis_matrix(&m, &mut d, &q, &qd).unwrap().clone();
        let mass = dynamics::crba(&m, &mut d, &q).unwrap().clone();
        let split = &mass * DVector::from_column_slice(&qdd) + c * DVector::from_column_slice(&qd) + g;
        proptest::prop_assert!((&split - &tau).amax() < 1e-10 * (1.0 + tau.amax()));
        let back = dynamics::forward_dynamics(&m, &mut d, &q, &qd, tau.as_slice()).unwrap();
        proptest::prop_assert!((back - DVector::from_column_slice(&qdd)).amax() < 1e-9);
    }
}
