//! The tool's geometric Jacobian in the world frame (RBDA 4.1.4 / Siciliano et al., *Robotics*,
//! (3.30)): column `j` is the world-frame motion of joint `j` seen at the tool origin,
//! `[a_j; a_j × (p_tool − p_j)]` for a revolute joint and `[0; a_j]` for a prismatic one, with
//! `a_j` the world-frame axis and `p_j` the joint origin; joints not supporting the tool give 0.

use nalgebra::Matrix6xX;

use crate::check::check_vector;
use crate::data::Data;
use crate::error::DynamicsError;
use crate::kinematics::{update_local, update_world};
use crate::model::Model;

/// Geometric Jacobian of the tool at `q`, written to and returned as `d.tool_jacobian`
/// `(6 x nq)`: rows `[angular; linear]` in world axes, the linear rows being the velocity of
/// the tool origin, so `[ω; ṗ_tool] = J qd`.
pub fn tool_jacobian<'d>(
    m: &Model,
    d: &'d mut Data,
    q: &[f64],
) -> Result<&'d Matrix6xX<f64>, DynamicsError> {
    d.check(m)?;
    check_vector("q", q, m.nq())?;
    update_local(m, d, q);
    update_world(m, d);
    let tool_body = m.tool().body;
    let world_from_tool_body = &d.world[tool_body];
    let p_tool = world_from_tool_body.rot * m.body_from_tool.trans + world_from_tool_body.trans;
    d.tool_jacobian.as_mut_slice().fill(0.0);
    // walk from the tool's body to the root over the supporting joints
    let mut j = Some(tool_body);
    while let Some(jj) = j {
        let joint = &m.joints[jj];
        let x = &d.world[jj];
        let s = joint.motion(1.0);
        let axis = x.rot * if joint.revolute { s.w } else { s.v };
        let mut column = d.tool_jacobian.column_mut(jj);
        if joint.revolute {
            let linear = axis.cross(&(p_tool - x.trans));
            column.fixed_rows_mut::<3>(0).copy_from(&axis);
            column.fixed_rows_mut::<3>(3).copy_from(&linear);
        } else {
            column.fixed_rows_mut::<3>(3).copy_from(&axis);
        }
        j = joint.parent;
    }
    Ok(&d.tool_jacobian)
}
