//! Forward dynamics `qdd = M(q)⁻¹ (tau - C(q, qd) qd - g(q))` by CRBA, RNEA and the sparse
//! `LᵀDL` factorisation of RBDA 6.5 (Tables 6.3 and 6.4), which exploits the branch-induced
//! sparsity of `M` and needs no pivoting because `M` is symmetric positive definite.

use nalgebra::DVector;

use crate::check::check_vector;
use crate::crba;
use crate::data::Data;
use crate::error::DynamicsError;
use crate::model::Model;
use crate::rnea::nonlinear_effects;

/// Joint accelerations from joint torques, written to and returned as `d.qdd`. Also leaves
/// `M(q)` in `d.mass_matrix` and `C(q, qd) qd + g(q)` in `d.nle`.
pub fn forward_dynamics<'d>(
    m: &Model,
    d: &'d mut Data,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
) -> Result<&'d DVector<f64>, DynamicsError> {
    check_vector("tau", tau, m.nq())?;
    nonlinear_effects(m, d, q, qd)?;
    crba::mass_matrix(m, d);
    for (i, x) in d.qdd.iter_mut().enumerate() {
        *x = tau[i] - d.nle[i];
    }
    factorize(m, d);
    solve(m, d);
    Ok(&d.qdd)
}

/// RBDA Table 6.3: `M = Lᵀ D L` in place in `d.ltdl`, `L` unit lower triangular with
/// `L_kj` (j an ancestor of k) below the diagonal and `D` on the diagonal.
fn factorize(m: &Model, d: &mut Data) {
    let h = &mut d.ltdl;
    h.copy_from(&d.mass_matrix);
    for k in (0..m.nq()).rev() {
        let mut i = m.joints[k].parent;
        while let Some(ii) = i {
            let a = h[(k, ii)] / h[(k, k)];
            let mut j = Some(ii);
            while let Some(jj) = j {
                h[(ii, jj)] -= a * h[(k, jj)];
                j = m.joints[jj].parent;
            }
            h[(k, ii)] = a;
            i = m.joints[ii].parent;
        }
    }
}

/// RBDA Table 6.4: solves `Lᵀ D L x = b` in place in `d.qdd`.
fn solve(m: &Model, d: &mut Data) {
    let (l, x) = (&d.ltdl, &mut d.qdd);
    // x = L⁻ᵀ b
    for i in (0..m.nq()).rev() {
        let mut j = m.joints[i].parent;
        while let Some(jj) = j {
            x[jj] -= l[(i, jj)] * x[i];
            j = m.joints[jj].parent;
        }
    }
    // x = D⁻¹ x
    for i in 0..m.nq() {
        x[i] /= l[(i, i)];
    }
    // x = L⁻¹ x
    for i in 0..m.nq() {
        let mut j = m.joints[i].parent;
        while let Some(jj) = j {
            x[i] -= l[(i, jj)] * x[jj];
            j = m.joints[jj].parent;
        }
    }
}
