//! Forward kinematics: the pose of every body and of the tool (RBDA 4.1, the recursion
//! world_from_i = world_from_parent · parent_from_joint · joint(q_i)).

use nalgebra::{Isometry3, Rotation3, Translation3, UnitQuaternion};

use crate::check::check_vector;
use crate::data::Data;
use crate::error::DynamicsError;
use crate::model::Model;
use crate::spatial::Transform;

/// Fills `d.parent_from_body` for every body at `q` (inputs already checked).
#[inline]
pub(crate) fn update_local(m: &Model, d: &mut Data, q: &[f64]) {
    for ((x, joint), &qi) in d.parent_from_body.iter_mut().zip(&m.joints).zip(q) {
        *x = joint.parent_from_body(qi);
    }
}

/// Fills `d.world` from `d.parent_from_body` (call [`update_local`] first).
#[inline]
pub(crate) fn update_world(m: &Model, d: &mut Data) {
    for (i, joint) in m.joints.iter().enumerate() {
        d.world[i] = match joint.parent {
            Some(p) => d.world[p].compose(&d.parent_from_body[i]),
            None => d.parent_from_body[i],
        };
    }
}

fn to_isometry(x: &Transform) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::from(x.trans),
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(x.rot)),
    )
}

/// Forward kinematics at `q` (RBDA 4.1): fills `d.world_from_body` (every body frame in the
/// world) and `d.world_from_tool`.
pub fn forward_kinematics(m: &Model, d: &mut Data, q: &[f64]) -> Result<(), DynamicsError> {
    d.check(m)?;
    check_vector("q", q, m.nq())?;
    update_local(m, d, q);
    update_world(m, d);
    for (out, x) in d.world_from_body.iter_mut().zip(&d.world) {
        *out = to_isometry(x);
    }
    d.world_from_tool = to_isometry(&d.world[m.tool().body].compose(&m.body_from_tool));
    Ok(())
}
