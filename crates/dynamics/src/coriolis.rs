//! The Coriolis matrix `C(q, qd)` with `Ṁ − 2C` skew-symmetric.
//!
//! Derivation (the construction of Echeandia & Wensing, "Numerical methods to compute the
//! Coriolis matrix and Christoffel symbols for rigid-body systems", J. Comput. Nonlinear Dyn.
//! 2021, in its simplest admissible form). With world-frame body Jacobians `J_i` (columns
//! `S_j` for the joints `j` supporting body `i`) and world-frame inertias `I_i`,
//! `M = Σ_i J_iᵀ I_i J_i`. Take
//!
//! `C = Σ_i J_iᵀ (I_i J̇_i + (v_i ×*) I_i J_i)`.
//!
//! Then `C qd = Σ_i J_iᵀ (I_i J̇_i qd + v_i ×* I_i v_i)` is the velocity-product part of RNEA
//! (RBDA Table 5.1), and with `İ_i = (v_i ×*) I_i − I_i (v_i ×)` (RBDA (2.70)),
//! `Ṁ − 2C = (J̇ᵀ I J − Jᵀ I J̇) − Jᵀ ((v ×*) I + I (v ×)) J` summed over bodies; both terms
//! are skew because `(v ×*) = −(v ×)ᵀ` (RBDA (2.33)). The world-frame column rate is
//! `Ṡ_j = v_j × S_j` (RBDA (2.46) for a constant body-frame `S_j`).
//!
//! Entry-wise, for `j` an ancestor of (or equal to) `k`, only bodies in the subtree of `k`
//! see both joints, so with subtree sums `I^c_k = Σ I_i` and `B^c_k = Σ (v_i ×*) I_i`:
//! `C_kj = S_kᵀ (I^c_k Ṡ_j + B^c_k S_j)` and `C_jk = S_jᵀ (I^c_k Ṡ_k + B^c_k S_k)`.

use nalgebra::DMatrix;

use crate::check::check_vector;
use crate::data::Data;
use crate::error::DynamicsError;
use crate::kinematics::{update_local, update_world};
use crate::model::Model;
use crate::spatial::Motion;

/// The Coriolis matrix `C(q, qd)`, written to and returned as `d.coriolis`; `C qd` equals
/// `nonlinear_effects − gravity` and `Ṁ − 2C` is skew-symmetric (see the module docs).
pub fn coriolis_matrix<'d>(
    m: &Model,
    d: &'d mut Data,
    q: &[f64],
    qd: &[f64],
) -> Result<&'d DMatrix<f64>, DynamicsError> {
    d.check(m)?;
    check_vector("q", q, m.nq())?;
    check_vector("qd", qd, m.nq())?;
    update_local(m, d, q);
    update_world(m, d);

    // forward pass over bodies: world-frame S_i, v_i, Ṡ_i, I_i and (v_i ×*) I_i
    for (i, joint) in m.joints.iter().enumerate() {
        let x = &d.world[i];
        let s = x.motion_to_parent(&joint.motion(1.0));
        let v_parent = joint.parent.map_or(Motion::ZERO, |p| d.v[p]);
        let v = Motion {
            w: v_parent.w + s.w * qd[i],
            v: v_parent.v + s.v * qd[i],
        };
        d.v[i] = v;
        d.s_world[i] = s.to_vector();
        d.sdot_world[i] = v.cross_motion(&s).to_vector();
        let inertia = m.inertias[i].expressed_in_parent(x).to_matrix();
        d.subtree_gyro[i] = v.cross_force_matrix() * inertia;
        d.subtree_inertia[i] = inertia;
    }

    // backward pass over bodies: subtree sums
    for (i, joint) in m.joints.iter().enumerate().rev() {
        if let Some(p) = joint.parent {
            let (ic, bc) = (d.subtree_inertia[i], d.subtree_gyro[i]);
            d.subtree_inertia[p] += ic;
            d.subtree_gyro[p] += bc;
        }
    }

    // C_kj and C_jk for every ancestor j of k (the other entries vanish)
    d.coriolis.as_mut_slice().fill(0.0);
    for k in 0..m.nq() {
        let (ic, bc) = (&d.subtree_inertia[k], &d.subtree_gyro[k]);
        let (s_k, sdot_k) = (&d.s_world[k], &d.sdot_world[k]);
        let column_k = ic * sdot_k + bc * s_k;
        let row_k = ic.transpose() * s_k;
        let row_k_gyro = bc.transpose() * s_k;
        let mut j = Some(k);
        while let Some(jj) = j {
            d.coriolis[(k, jj)] = row_k.dot(&d.sdot_world[jj]) + row_k_gyro.dot(&d.s_world[jj]);
            d.coriolis[(jj, k)] = d.s_world[jj].dot(&column_k);
            j = m.joints[jj].parent;
        }
    }
    Ok(&d.coriolis)
}
