//! The ten inertial parameters of a body, the coordinates in which the dynamics are linear
//! (the regressors of [`crate::joint_torque_regressor`]), in Pinocchio's order
//! (`Inertia::toDynamicParameters`):
//! `π = [m, m c_x, m c_y, m c_z, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz]`, with `c` the centre of
//! mass and `I` the rotational inertia about the body frame's origin,
//! `I = I_c + m (|c|² 1 − c cᵀ)` (RBDA (2.63)).

use nalgebra::{DVector, Matrix3, Vector3};

use crate::model::{Model, RigidInertia};
use crate::regressor::PARAMETERS_PER_BODY;

/// The ten parameters by what they are: the vector `π` of Pinocchio's order unpacked, so that
/// the order is written in one place.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InertialParameters {
    /// `m` (kg).
    pub mass: f64,
    /// `m c` (kg·m).
    pub first_moment: Vector3<f64>,
    /// `I` about the frame's origin (kg·m²).
    pub inertia_about_origin: Matrix3<f64>,
}

impl InertialParameters {
    /// `π` unpacked.
    pub fn from_vector(pi: &[f64; PARAMETERS_PER_BODY]) -> InertialParameters {
        InertialParameters {
            mass: pi[0],
            first_moment: Vector3::new(pi[1], pi[2], pi[3]),
            inertia_about_origin: Matrix3::new(
                pi[4], pi[5], pi[7], pi[5], pi[6], pi[8], pi[7], pi[8], pi[9],
            ),
        }
    }

    /// `π`, packed in Pinocchio's order (the upper triangle of the inertia).
    pub fn to_vector(&self) -> [f64; PARAMETERS_PER_BODY] {
        let (h, i) = (self.first_moment, self.inertia_about_origin);
        [
            self.mass,
            h.x,
            h.y,
            h.z,
            i[(0, 0)],
            i[(0, 1)],
            i[(1, 1)],
            i[(0, 2)],
            i[(1, 2)],
            i[(2, 2)],
        ]
    }
}

impl RigidInertia {
    /// The ten parameters of this inertia, in the frame it is expressed in.
    pub fn to_dynamic_parameters(&self) -> [f64; PARAMETERS_PER_BODY] {
        let (m, c) = (self.mass, self.com);
        InertialParameters {
            mass: m,
            first_moment: c * m,
            inertia_about_origin: self.inertia_about_com
                + (Matrix3::identity() * c.dot(&c) - c * c.transpose()) * m,
        }
        .to_vector()
    }

    /// The inertia with parameters `pi` (see [`RigidInertia::to_dynamic_parameters`]); a zero
    /// mass puts the centre of mass at the origin. No consistency check: a parameter vector
    /// need not be a physical body.
    pub fn from_dynamic_parameters(pi: &[f64; PARAMETERS_PER_BODY]) -> RigidInertia {
        let p = InertialParameters::from_vector(pi);
        let m = p.mass;
        let c = if m != 0.0 {
            p.first_moment / m
        } else {
            Vector3::zeros()
        };
        RigidInertia {
            mass: m,
            com: c,
            inertia_about_com: p.inertia_about_origin
                - (Matrix3::identity() * c.dot(&c) - c * c.transpose()) * m,
        }
    }
}

/// The parameters of every body in body order, `(10 nq)`, the payload folded into the tool's
/// body ([`Model::body_inertia`]): `π` of `Y·π = rnea`.
pub fn dynamic_parameters(m: &Model) -> DVector<f64> {
    let mut pi = DVector::zeros(PARAMETERS_PER_BODY * m.nq());
    for i in 0..m.nq() {
        pi.rows_mut(PARAMETERS_PER_BODY * i, PARAMETERS_PER_BODY)
            .copy_from_slice(&m.body_inertia(i).to_dynamic_parameters());
    }
    pi
}
