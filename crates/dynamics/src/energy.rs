//! Kinetic and potential energy, computed body by body (independently of `M`), for energy
//! balance checks.

use crate::check::check_vector;
use crate::data::Data;
use crate::error::DynamicsError;
use crate::kinematics::{update_local, update_world};
use crate::model::Model;
use crate::spatial::Motion;

/// Kinetic energy `T = ½ Σ_i v_iᵀ I_i v_i + ½ Σ_i a_i qd_i²` (RBDA (2.74), plus the rotors'
/// armature `a_i`, RBDA ch. 9) with the body velocities of RNEA's forward pass (RBDA
/// Table 5.1); payload included. Equals `½ qdᵀ M(q) qd`.
pub fn kinetic_energy(
    m: &Model,
    d: &mut Data,
    q: &[f64],
    qd: &[f64],
) -> Result<f64, DynamicsError> {
    d.check(m)?;
    check_vector("q", q, m.nq())?;
    check_vector("qd", qd, m.nq())?;
    update_local(m, d, q);
    let mut twice_t = 0.0;
    for (i, joint) in m.joints.iter().enumerate() {
        let v_parent = joint.parent.map_or(Motion::ZERO, |p| d.v[p]);
        let mut v = d.parent_from_body[i].motion_to_child(&v_parent);
        joint.add_motion(&mut v, qd[i]);
        let h = m.inertias[i].mul_motion(&v);
        twice_t += v.w.dot(&h.n) + v.v.dot(&h.f) + m.armature()[i] * qd[i] * qd[i];
        d.v[i] = v;
    }
    Ok(0.5 * twice_t)
}

/// Potential energy `V = −Σ_i m_i gᵀ c_i` of gravity, with `c_i` the world position of body
/// `i`'s centre of mass (payload included), zero at the world origin; `∂V/∂q = g(q)`.
pub fn potential_energy(m: &Model, d: &mut Data, q: &[f64]) -> Result<f64, DynamicsError> {
    d.check(m)?;
    check_vector("q", q, m.nq())?;
    update_local(m, d, q);
    update_world(m, d);
    let g = m.gravity();
    // Σ m_i c_i in world coordinates is the world-frame first moment Σ (R_i h_i + m_i p_i).
    let first_moment = d
        .world
        .iter()
        .zip(&m.inertias)
        .fold(nalgebra::Vector3::zeros(), |acc, (x, i)| {
            acc + x.rot * i.h + x.trans * i.mass
        });
    Ok(-g.dot(&first_moment))
}
