//! The recursive Newton–Euler algorithm (RBDA Table 5.1) and its special cases: nonlinear
//! effects (`qdd = 0`) and generalised gravity (`qd = qdd = 0`).

use nalgebra::DVector;

use crate::check::check_vector;
use crate::data::Data;
use crate::error::DynamicsError;
use crate::kinematics::update_local;
use crate::model::Model;
use crate::spatial::{Force, Motion};

/// Which terms of RNEA a pass keeps.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Terms {
    /// `M qdd + C qd + g`.
    All,
    /// `C qd + g`.
    NonlinearEffects,
    /// `g`.
    Gravity,
}

/// Inverse dynamics `tau = M(q) qdd + C(q, qd) qd + g(q)` by RNEA (RBDA Table 5.1), written to
/// and returned as `d.tau`; `M` includes the armature, so `tau_i` gains `a_i qdd_i`
/// ([`Model::armature`]; as Pinocchio's `rnea`).
pub fn rnea<'d>(
    m: &Model,
    d: &'d mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> Result<&'d DVector<f64>, DynamicsError> {
    d.check(m)?;
    check_vector("q", q, m.nq())?;
    check_vector("qd", qd, m.nq())?;
    check_vector("qdd", qdd, m.nq())?;
    pass(m, d, q, qd, qdd, Terms::All);
    Ok(&d.tau)
}

/// Nonlinear effects `C(q, qd) qd + g(q)`: RNEA with `qdd = 0`, written to and returned as
/// `d.nle`.
pub fn nonlinear_effects<'d>(
    m: &Model,
    d: &'d mut Data,
    q: &[f64],
    qd: &[f64],
) -> Result<&'d DVector<f64>, DynamicsError> {
    d.check(m)?;
    check_vector("q", q, m.nq())?;
    check_vector("qd", qd, m.nq())?;
    pass(m, d, q, qd, qd, Terms::NonlinearEffects);
    Ok(&d.nle)
}

/// Generalised gravity `g(q)`: RNEA with `qd = qdd = 0`, written to and returned as
/// `d.generalized_gravity`.
pub fn gravity<'d>(
    m: &Model,
    d: &'d mut Data,
    q: &[f64],
) -> Result<&'d DVector<f64>, DynamicsError> {
    d.check(m)?;
    check_vector("q", q, m.nq())?;
    pass(m, d, q, q, q, Terms::Gravity);
    Ok(&d.generalized_gravity)
}

/// One RNEA pass on checked inputs; `qd` and `qdd` are read only where `terms` keeps them.
#[inline(always)]
fn pass(m: &Model, d: &mut Data, q: &[f64], qd: &[f64], qdd: &[f64], terms: Terms) {
    update_local(m, d, q);
    let with_velocity = terms != Terms::Gravity;
    let with_acceleration = terms == Terms::All;
    // Gravity enters as a fictitious base acceleration a_0 = -g (RBDA 5.3).
    let a0 = Motion {
        w: nalgebra::Vector3::zeros(),
        v: -m.gravity(),
    };

    // forward pass over bodies: velocities, accelerations, net body forces
    for (i, joint) in m.joints.iter().enumerate() {
        let x = &d.parent_from_body[i];
        let (v_parent, a_parent) = match joint.parent {
            Some(p) => (d.v[p], d.a[p]),
            None => (Motion::ZERO, a0),
        };
        // RBDA Table 5.1: a_i = X_i a_parent + S_i qdd_i + v_i × S_i qd_i
        let mut a = x.motion_to_child(&a_parent);
        if with_acceleration {
            joint.add_motion(&mut a, qdd[i]);
        }
        let inertia = &m.inertias[i];
        if with_velocity {
            // RBDA Table 5.1: v_i = X_i v_parent + S_i qd_i
            let mut v = x.motion_to_child(&v_parent);
            joint.add_motion(&mut v, qd[i]);
            a = a + joint.velocity_product(&v, qd[i]);
            // RBDA Table 5.1: f_i = I_i a_i + v_i ×* I_i v_i
            d.f[i] = inertia.mul_motion(&a) + v.cross_force(&inertia.mul_motion(&v));
            d.v[i] = v;
        } else {
            d.f[i] = inertia.mul_motion(&a);
        }
        d.a[i] = a;
    }

    // backward pass over bodies: joint forces, accumulated into parents
    let out = match terms {
        Terms::All => &mut d.tau,
        Terms::NonlinearEffects => &mut d.nle,
        Terms::Gravity => &mut d.generalized_gravity,
    };
    let armature = m.armature();
    for (i, joint) in m.joints.iter().enumerate().rev() {
        let f = d.f[i];
        // RBDA Table 5.1: tau_i = S_iᵀ f_i; f_parent += X_iᵀ f_i
        out[i] = joint.project(&f);
        // the rotor's reflected inertia a_i qdd_i (RBDA ch. 9), skipped at a_i = 0 so that
        // the sign of a zero torque is kept
        if with_acceleration && armature[i] != 0.0 {
            out[i] += armature[i] * qdd[i];
        }
        if let Some(p) = joint.parent {
            let fp: Force = d.parent_from_body[i].force_to_parent(&f);
            d.f[p] += fp;
        }
    }
}
