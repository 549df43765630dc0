//! The joint models the algorithms run on: a 1-DoF joint whose motion subspace `S` (RBDA 4.2) is
//! specialised for axis-aligned axes (the UR5's are all local `z`) with a general-axis fallback.

use nalgebra::{Matrix3, Rotation3, Unit, Vector3};

use crate::model::{Body, JointKind};
use crate::spatial::{Force, Motion, SpatialInertia, Transform};

/// The joint axis in the joint frame, with the coordinate axes singled out so that `S qd`,
/// `Sᵀ f` and the joint rotation touch only the components they need.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Axis {
    X,
    Y,
    Z,
    General(Vector3<f64>),
}

impl Axis {
    fn new(axis: &Unit<Vector3<f64>>) -> Axis {
        let a = axis.into_inner();
        if a == Vector3::x() {
            Axis::X
        } else if a == Vector3::y() {
            Axis::Y
        } else if a == Vector3::z() {
            Axis::Z
        } else {
            Axis::General(a)
        }
    }

    #[inline(always)]
    fn vector(&self, s: f64) -> Vector3<f64> {
        match self {
            Axis::X => Vector3::new(s, 0.0, 0.0),
            Axis::Y => Vector3::new(0.0, s, 0.0),
            Axis::Z => Vector3::new(0.0, 0.0, s),
            Axis::General(a) => a * s,
        }
    }

    #[inline(always)]
    fn dot(&self, x: &Vector3<f64>) -> f64 {
        match self {
            Axis::X => x.x,
            Axis::Y => x.y,
            Axis::Z => x.z,
            Axis::General(a) => a.dot(x),
        }
    }

    /// `v += axis · s`, touching one component for the coordinate axes.
    #[inline(always)]
    fn add_scaled(&self, v: &mut Vector3<f64>, s: f64) {
        match self {
            Axis::X => v.x += s,
            Axis::Y => v.y += s,
            Axis::Z => v.z += s,
            Axis::General(a) => *v += a * s,
        }
    }

    /// `v × (axis · s)`.
    #[inline(always)]
    fn cross_with(&self, v: &Vector3<f64>, s: f64) -> Vector3<f64> {
        match self {
            Axis::X => Vector3::new(0.0, v.z * s, -v.y * s),
            Axis::Y => Vector3::new(-v.z * s, 0.0, v.x * s),
            Axis::Z => Vector3::new(v.y * s, -v.x * s, 0.0),
            Axis::General(a) => v.cross(&(a * s)),
        }
    }

    /// `m · axis`: a column of `m` for the coordinate axes.
    #[inline(always)]
    fn mat_mul(&self, m: &Matrix3<f64>) -> Vector3<f64> {
        match self {
            Axis::X => m.column(0).into(),
            Axis::Y => m.column(1).into(),
            Axis::Z => m.column(2).into(),
            Axis::General(a) => crate::spatial::mat_vec(m, a),
        }
    }

    /// `r · Rot(axis, q)` without forming `Rot(axis, q)` for the coordinate axes.
    #[inline(always)]
    fn rotate(&self, r: &Matrix3<f64>, q: f64) -> Matrix3<f64> {
        let (s, c) = crate::trig::sin_cos(q);
        let (c0, c1, c2) = (r.column(0), r.column(1), r.column(2));
        match self {
            Axis::X => Matrix3::from_columns(&[c0.into(), c1 * c + c2 * s, c2 * c - c1 * s]),
            Axis::Y => Matrix3::from_columns(&[c0 * c - c2 * s, c1.into(), c0 * s + c2 * c]),
            Axis::Z => Matrix3::from_columns(&[c0 * c + c1 * s, c1 * c - c0 * s, c2.into()]),
            Axis::General(a) => {
                r * Rotation3::from_axis_angle(&Unit::new_unchecked(*a), q).matrix()
            }
        }
    }
}

/// One body's joint as the algorithms see it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct JointModel {
    /// Parent body index, `None` for the root (world).
    pub parent: Option<usize>,
    /// Joint frame in the parent body frame.
    pub parent_from_joint: Transform,
    pub revolute: bool,
    pub axis: Axis,
}

impl JointModel {
    pub fn new(body: &Body) -> JointModel {
        JointModel {
            parent: body.parent,
            parent_from_joint: Transform {
                rot: *body
                    .parent_from_joint
                    .rotation
                    .to_rotation_matrix()
                    .matrix(),
                trans: body.parent_from_joint.translation.vector,
            },
            revolute: body.kind == JointKind::Revolute,
            axis: Axis::new(&body.axis),
        }
    }

    /// Pose of the body in its parent at joint position `q`: parent_from_joint · joint(q).
    #[inline(always)]
    pub fn parent_from_body(&self, q: f64) -> Transform {
        let pj = &self.parent_from_joint;
        if self.revolute {
            Transform {
                rot: self.axis.rotate(&pj.rot, q),
                trans: pj.trans,
            }
        } else {
            Transform {
                rot: pj.rot,
                trans: pj.trans + pj.rot * self.axis.vector(q),
            }
        }
    }

    /// `S qd` (RBDA Table 4.1): `[axis qd; 0]` for revolute, `[0; axis qd]` for prismatic.
    #[inline(always)]
    pub fn motion(&self, qd: f64) -> Motion {
        if self.revolute {
            Motion {
                w: self.axis.vector(qd),
                v: Vector3::zeros(),
            }
        } else {
            Motion {
                w: Vector3::zeros(),
                v: self.axis.vector(qd),
            }
        }
    }

    /// `m += S qd` (RBDA Table 4.1).
    #[inline(always)]
    pub fn add_motion(&self, m: &mut Motion, qd: f64) {
        if self.revolute {
            self.axis.add_scaled(&mut m.w, qd);
        } else {
            self.axis.add_scaled(&mut m.v, qd);
        }
    }

    /// `I S` (RBDA (2.63) applied to the motion subspace): `[ibar a; a × h]` for revolute,
    /// `[h × a; m a]` for prismatic.
    #[inline(always)]
    pub fn inertia_times_s(&self, inertia: &SpatialInertia) -> Force {
        if self.revolute {
            Force {
                n: self.axis.mat_mul(&inertia.ibar),
                f: self.axis.cross_with(&inertia.h, -1.0),
            }
        } else {
            Force {
                n: self.axis.cross_with(&inertia.h, 1.0),
                f: self.axis.vector(inertia.mass),
            }
        }
    }

    /// `Sᵀ f`: the generalised force a spatial force exerts along this joint.
    #[inline(always)]
    pub fn project(&self, f: &Force) -> f64 {
        if self.revolute {
            self.axis.dot(&f.n)
        } else {
            self.axis.dot(&f.f)
        }
    }

    /// `v × S qd` (RBDA (5.7) velocity-product term for a joint with constant `S`).
    #[inline(always)]
    pub fn velocity_product(&self, v: &Motion, qd: f64) -> Motion {
        if self.revolute {
            Motion {
                w: self.axis.cross_with(&v.w, qd),
                v: self.axis.cross_with(&v.v, qd),
            }
        } else {
            Motion {
                w: Vector3::zeros(),
                v: self.axis.cross_with(&v.w, qd),
            }
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    #[test]
    fn specialised_rotations_equal_the_general_axis_rotation() {
        let r = *Rotation3::from_euler_angles(0.4, -0.7, 1.9).matrix();
        for (axis, v) in [
            (Axis::X, Vector3::x()),
            (Axis::Y, Vector3::y()),
            (Axis::Z, Vector3::z()),
        ] {
            let fast = axis.rotate(&r, 0.83);
            let general = Axis::General(v).rotate(&r, 0.83);
            assert!((fast - general).norm() < 1e-15, "{axis:?}");
            assert_eq!(axis.vector(2.0), v * 2.0);
            let w = Vector3::new(0.3, -1.2, 0.7);
            assert!((axis.cross_with(&w, 1.5) - w.cross(&(v * 1.5))).norm() < 1e-15);
            assert_eq!(axis.mat_mul(&r), r * v);
            let mut sum = w;
            axis.add_scaled(&mut sum, 0.4);
            assert_eq!(sum, w + v * 0.4);
            assert_eq!(
                axis.dot(&Vector3::new(1.0, 2.0, 3.0)),
                v.dot(&Vector3::new(1.0, 2.0, 3.0))
            );
        }
    }
}
