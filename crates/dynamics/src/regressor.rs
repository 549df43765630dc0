//! The dynamics as linear functions of the inertial parameters: the joint-torque regressor
//! `Y(q, qd, qdd)` with `Y·π = rnea(q, qd, qdd)`, and the Slotine–Li regressor
//! `Y(q, qd, qd_r, qdd_r)` with `Y·π = M(q)·qdd_r + C(q, qd)·qd_r + g(q)`, plus that torque
//! itself by one modified Newton–Euler pass.
//!
//! `π` stacks the ten parameters of every body in body order ([`crate::dynamic_parameters`],
//! Pinocchio's `computeJointTorqueRegressor` convention). Both regressors come from one
//! modified RNEA (Niemeyer & Slotine, "Performance in adaptive manipulator control", IJRR
//! 10(2), 1991) that propagates the actual velocity `v_i = J_i qd` next to the reference
//! velocity `v_r,i = J_i qd_r` and acceleration `a_r,i = J_i qdd_r + J̇_i(q, qd) qd_r − a_g`
//! (RBDA Table 5.1's recursions with `qd_r`, `qdd_r` where they multiply `S_i`), and takes
//! the body force `f_i = I_i a_r,i + v_i ×* I_i v_r,i`. Then
//! `Σ_i J_iᵀ f_i = M qdd_r + C qd_r + g` for
//! `C = Σ_i J_iᵀ (I_i J̇_i + (v_i ×*) I_i J_i)`, the Coriolis matrix of
//! [`crate::coriolis_matrix`], whose `Ṁ − 2C` is skew-symmetric (see there), as the Slotine–Li
//! stability proof needs; with `qd_r = qd` it is RNEA. `f_i` is linear in body `i`'s
//! parameters: `f_i = A_i π_i`, `A_i = K(a_r,i) + (v_i ×*) K(v_r,i)`, where `K(w) π = I(π) w`
//! (RBDA (2.63) written column by column), and joint `j`'s row collects `S_jᵀ` of every
//! `A_i` of its subtree, carried to body `j`'s frame (RBDA Table 5.1's backward pass).
//!
//! `π` holds the links' inertial parameters only, not the joints' armature
//! ([`crate::Model::armature`]), which is not a body's inertia and which a model identified
//! from link parameters does not know. So with armature `a`, `Y·π + diag(a)·qdd_r` is
//! [`slotine_li_torque`] and `Y·π + diag(a)·qdd` is [`crate::rnea`]; at zero armature (every
//! URDF model) the regressors are the whole dynamics.

use nalgebra::{DMatrix, DVector, Vector3};

use crate::check::check_vector;
use crate::data::Data;
use crate::error::DynamicsError;
use crate::kinematics::update_local;
use crate::model::Model;
use crate::spatial::{Force, Motion};

/// The inertial parameters per body.
pub const PARAMETERS_PER_BODY: usize = 10;

/// The joint-torque regressor `Y(q, qd, qdd)`, `(nq x 10 nq)`, with
/// `Y·π + diag(a)·qdd = rnea(q, qd, qdd)` for `π` = [`crate::dynamic_parameters`] and `a`
/// the armature (see the module docs); written to and returned as `d.regressor`.
pub fn joint_torque_regressor<'d>(
    m: &Model,
    d: &'d mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> Result<&'d DMatrix<f64>, DynamicsError> {
    slotine_li_regressor(m, d, q, qd, qd, qdd)
}

/// The Slotine–Li regressor `Y(q, qd, qd_r, qdd_r)`, `(nq x 10 nq)`, with
/// `Y·π + diag(a)·qdd_r = M(q)·qdd_r + C(q, qd)·qd_r + g(q)`, `a` the armature (see the
/// module docs); written to and returned as `d.regressor`.
pub fn slotine_li_regressor<'d>(
    m: &Model,
    d: &'d mut Data,
    q: &[f64],
    qd: &[f64],
    qd_r: &[f64],
    qdd_r: &[f64],
) -> Result<&'d DMatrix<f64>, DynamicsError> {
    check(m, d, q, qd, qd_r, qdd_r)?;
    reference_pass(m, d, q, qd, qd_r, qdd_r);
    d.regressor.as_mut_slice().fill(0.0);
    for i in 0..m.nq() {
        let (v, v_r, a_r) = (&d.v[i], &d.v_ref[i], &d.a[i]);
        // A_i = K(a_r) + (v ×*) K(v_r), column by column
        let mut columns: [Force; PARAMETERS_PER_BODY] = std::array::from_fn(|c| {
            inertia_column(c, a_r) + v.cross_force(&inertia_column(c, v_r))
        });
        let mut j = i;
        loop {
            for (c, f) in columns.iter().enumerate() {
                d.regressor[(j, PARAMETERS_PER_BODY * i + c)] = m.joints[j].project(f);
            }
            let Some(p) = m.joints[j].parent else { break };
            for f in &mut columns {
                *f = d.parent_from_body[j].force_to_parent(f);
            }
            j = p;
        }
    }
    Ok(&d.regressor)
}

/// `M(q)·qdd_r + C(q, qd)·qd_r + g(q)` by the modified Newton–Euler pass of the module docs
/// (O(n), no regressor formed), `M` with the armature on its diagonal as in [`crate::crba`];
/// written to and returned as `d.tau`.
pub fn slotine_li_torque<'d>(
    m: &Model,
    d: &'d mut Data,
    q: &[f64],
    qd: &[f64],
    qd_r: &[f64],
    qdd_r: &[f64],
) -> Result<&'d DVector<f64>, DynamicsError> {
    check(m, d, q, qd, qd_r, qdd_r)?;
    reference_pass(m, d, q, qd, qd_r, qdd_r);
    for (i, inertia) in m.inertias.iter().enumerate() {
        d.f[i] = inertia.mul_motion(&d.a[i]) + d.v[i].cross_force(&inertia.mul_motion(&d.v_ref[i]));
    }
    // RBDA Table 5.1 backward pass: tau_i = S_iᵀ f_i; f_parent += X_iᵀ f_i
    let armature = m.armature();
    for (i, joint) in m.joints.iter().enumerate().rev() {
        let f = d.f[i];
        d.tau[i] = joint.project(&f);
        // the rotor's reflected inertia a_i qdd_r,i (RBDA ch. 9), skipped at a_i = 0 as in RNEA
        if armature[i] != 0.0 {
            d.tau[i] += armature[i] * qdd_r[i];
        }
        if let Some(p) = joint.parent {
            let fp = d.parent_from_body[i].force_to_parent(&f);
            d.f[p] += fp;
        }
    }
    Ok(&d.tau)
}

fn check(
    m: &Model,
    d: &Data,
    q: &[f64],
    qd: &[f64],
    qd_r: &[f64],
    qdd_r: &[f64],
) -> Result<(), DynamicsError> {
    d.check(m)?;
    check_vector("q", q, m.nq())?;
    check_vector("qd", qd, m.nq())?;
    check_vector("qd_r", qd_r, m.nq())?;
    Ok(check_vector("qdd_r", qdd_r, m.nq())?)
}

/// Forward pass: `d.v` (actual), `d.v_ref` and `d.a` (reference, gravity included as the base
/// acceleration `−g`, RBDA 5.3) in body coordinates.
fn reference_pass(m: &Model, d: &mut Data, q: &[f64], qd: &[f64], qd_r: &[f64], qdd_r: &[f64]) {
    update_local(m, d, q);
    let a0 = Motion {
        w: Vector3::zeros(),
        v: -m.gravity(),
    };
    for (i, joint) in m.joints.iter().enumerate() {
        let x = &d.parent_from_body[i];
        let (v_parent, v_r_parent, a_parent) = match joint.parent {
            Some(p) => (d.v[p], d.v_ref[p], d.a[p]),
            None => (Motion::ZERO, Motion::ZERO, a0),
        };
        // RBDA Table 5.1 with two velocities: v_i = X v_parent + S qd_i,
        // v_r,i = X v_r,parent + S qd_r,i, a_r,i = X a_r,parent + S qdd_r,i + v_i × S qd_r,i
        let mut v = x.motion_to_child(&v_parent);
        joint.add_motion(&mut v, qd[i]);
        let mut v_r = x.motion_to_child(&v_r_parent);
        joint.add_motion(&mut v_r, qd_r[i]);
        let mut a = x.motion_to_child(&a_parent);
        joint.add_motion(&mut a, qdd_r[i]);
        d.a[i] = a + joint.velocity_product(&v, qd_r[i]);
        d.v[i] = v;
        d.v_ref[i] = v_r;
    }
}

/// Column `c` of `K(w)`, the spatial inertia times `w = [ω; v]` as a linear map of
/// `π = [m, h_x, h_y, h_z, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz]` (RBDA (2.63):
/// `I w = [Ī ω + h × v; m v − h × ω]`, `Ī` about the frame origin).
#[inline(always)]
fn inertia_column(c: usize, w: &Motion) -> Force {
    let (o, v) = (&w.w, &w.v);
    let zero = Vector3::zeros();
    let first_moment = |e: Vector3<f64>| Force {
        n: e.cross(v),
        f: o.cross(&e),
    };
    let rotational = |n: Vector3<f64>| Force { n, f: zero };
    match c {
        0 => Force { n: zero, f: *v },
        1 => first_moment(Vector3::x()),
        2 => first_moment(Vector3::y()),
        3 => first_moment(Vector3::z()),
        4 => rotational(Vector3::new(o.x, 0.0, 0.0)),
        5 => rotational(Vector3::new(o.y, o.x, 0.0)),
        6 => rotational(Vector3::new(0.0, o.y, 0.0)),
        7 => rotational(Vector3::new(o.z, 0.0, o.x)),
        8 => rotational(Vector3::new(0.0, o.z, o.y)),
        _ => rotational(Vector3::new(0.0, 0.0, o.z)),
    }
}
