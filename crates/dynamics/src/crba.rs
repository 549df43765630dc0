//! The composite-rigid-body algorithm for the joint-space mass matrix (RBDA Table 6.2).

use nalgebra::DMatrix;

use crate::check::check_vector;
use crate::data::Data;
use crate::error::DynamicsError;
use crate::kinematics::update_local;
use crate::model::Model;

/// Joint-space mass matrix `M(q)` by CRBA (RBDA Table 6.2), written to and returned as
/// `d.mass_matrix` (full and symmetric), the joints' armature on its diagonal
/// ([`Model::armature`]; as Pinocchio's `crba` adds `model.armature`).
pub fn crba<'d>(m: &Model, d: &'d mut Data, q: &[f64]) -> Result<&'d DMatrix<f64>, DynamicsError> {
    d.check(m)?;
    check_vector("q", q, m.nq())?;
    update_local(m, d, q);
    mass_matrix(m, d);
    Ok(&d.mass_matrix)
}

/// CRBA on `d.parent_from_body` (already updated for `q`).
pub(crate) fn mass_matrix(m: &Model, d: &mut Data) {
    d.composite.copy_from_slice(&m.inertias);
    d.mass_matrix.as_mut_slice().fill(0.0);
    // backward pass over bodies: composite inertias and the columns they induce
    for (i, joint) in m.joints.iter().enumerate().rev() {
        let ic = d.composite[i];
        // RBDA Table 6.2: I^c_parent += X_iᵀ I^c_i X_i
        if let Some(p) = joint.parent {
            let moved = ic.expressed_in_parent(&d.parent_from_body[i]);
            d.composite[p] += moved;
        }
        // RBDA Table 6.2: F = I^c_i S_i; H_ii = S_iᵀ F, plus the armature a_i (RBDA ch. 9)
        let mut f = joint.inertia_times_s(&ic);
        d.mass_matrix[(i, i)] = joint.project(&f) + m.armature()[i];
        // RBDA Table 6.2: up the ancestors, F = X_jᵀ F; H_ij = H_ji = S_jᵀ F
        let mut j = i;
        while let Some(p) = m.joints[j].parent {
            f = d.parent_from_body[j].force_to_parent(&f);
            j = p;
            let h = m.joints[j].project(&f);
            d.mass_matrix[(i, j)] = h;
            d.mass_matrix[(j, i)] = h;
        }
    }
}
