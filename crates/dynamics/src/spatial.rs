//! Small spatial-algebra helpers (Featherstone, *Rigid Body Dynamics Algorithms* (RBDA), ch. 2),
//! with every 6-vector split into its angular and linear 3-vectors so that no 6x6 matrix is ever
//! formed in the recursive algorithms.

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

/// A spatial motion vector `[w; v]` (RBDA 2.2): angular velocity `w` and the linear velocity `v`
/// of the body-fixed point at the frame origin.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct Motion {
    pub w: Vector3<f64>,
    pub v: Vector3<f64>,
}

/// A spatial force vector `[n; f]` (RBDA 2.3): moment `n` about the frame origin and force `f`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct Force {
    pub n: Vector3<f64>,
    pub f: Vector3<f64>,
}

impl Motion {
    pub const ZERO: Motion = Motion {
        w: Vector3::new(0.0, 0.0, 0.0),
        v: Vector3::new(0.0, 0.0, 0.0),
    };

    /// Motion cross product `self × m` (RBDA (2.31)): `[w × m_w; w × m_v + v × m_w]`.
    #[inline(always)]
    pub fn cross_motion(&self, m: &Motion) -> Motion {
        Motion {
            w: self.w.cross(&m.w),
            v: self.w.cross(&m.v) + self.v.cross(&m.w),
        }
    }

    /// `[w; v]` as one 6-vector.
    pub fn to_vector(self) -> Vector6<f64> {
        Vector6::new(self.w.x, self.w.y, self.w.z, self.v.x, self.v.y, self.v.z)
    }

    /// `self ×*` as a 6x6 matrix (RBDA (2.32)): `[S(w), S(v); 0, S(w)]`.
    pub fn cross_force_matrix(&self) -> Matrix6<f64> {
        let mut out = Matrix6::zeros();
        out.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&self.w.cross_matrix());
        out.fixed_view_mut::<3, 3>(0, 3)
            .copy_from(&self.v.cross_matrix());
        out.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&self.w.cross_matrix());
        out
    }

    /// Force cross product `self ×* f` (RBDA (2.32)): `[w × n + v × f; w × f]`.
    #[inline(always)]
    pub fn cross_force(&self, f: &Force) -> Force {
        Force {
            n: self.w.cross(&f.n) + self.v.cross(&f.f),
            f: self.w.cross(&f.f),
        }
    }
}

impl std::ops::Add for Motion {
    type Output = Motion;
    #[inline(always)]
    fn add(self, o: Motion) -> Motion {
        Motion {
            w: self.w + o.w,
            v: self.v + o.v,
        }
    }
}

impl std::ops::AddAssign for Force {
    #[inline(always)]
    fn add_assign(&mut self, o: Force) {
        self.n += o.n;
        self.f += o.f;
    }
}

impl std::ops::Add for Force {
    type Output = Force;
    #[inline(always)]
    fn add(self, o: Force) -> Force {
        Force {
            n: self.n + o.n,
            f: self.f + o.f,
        }
    }
}

/// A rigid transform stored as the pose of a child frame in its parent: `rot` is the rotation
/// parent_from_child (Featherstone's `Eᵀ`) and `trans` the child origin in parent coordinates
/// (Featherstone's `r`), so that the Plücker transform child_X_parent of RBDA (2.24) is never
/// built explicitly.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Transform {
    pub rot: Matrix3<f64>,
    pub trans: Vector3<f64>,
}

impl Default for Transform {
    fn default() -> Self {
        Transform {
            rot: Matrix3::identity(),
            trans: Vector3::zeros(),
        }
    }
}

impl Transform {
    /// child_X_parent · m (RBDA (2.24)): `[Rᵀ w; Rᵀ (v + w × r)]`.
    #[inline(always)]
    pub fn motion_to_child(&self, m: &Motion) -> Motion {
        Motion {
            w: mat_tr_vec(&self.rot, &m.w),
            v: mat_tr_vec(&self.rot, &(m.v + m.w.cross(&self.trans))),
        }
    }

    /// parent_X_child · m (inverse of RBDA (2.24)): `[R w; R v + r × (R w)]`.
    #[inline(always)]
    pub fn motion_to_parent(&self, m: &Motion) -> Motion {
        let w = mat_vec(&self.rot, &m.w);
        Motion {
            w,
            v: mat_vec(&self.rot, &m.v) + self.trans.cross(&w),
        }
    }

    /// parent_X*_child · f = child_X_parentᵀ f (RBDA (2.25)): `[R n + r × (R f); R f]`.
    #[inline(always)]
    pub fn force_to_parent(&self, f: &Force) -> Force {
        let ff = mat_vec(&self.rot, &f.f);
        Force {
            n: mat_vec(&self.rot, &f.n) + self.trans.cross(&ff),
            f: ff,
        }
    }

    /// Composition `self · child` (poses compose like homogeneous matrices).
    #[inline(always)]
    pub fn compose(&self, child: &Transform) -> Transform {
        Transform {
            rot: mat_mat(&self.rot, &child.rot),
            trans: mat_vec(&self.rot, &child.trans) + self.trans,
        }
    }
}

/// A spatial inertia (RBDA (2.63)) stored by its ten parameters in the frame it is expressed in:
/// mass `m`, first moment `h = m c` and rotational inertia `ibar` about the frame origin,
/// `ibar = I_c + m S(c)ᵀ S(c)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct SpatialInertia {
    pub mass: f64,
    pub h: Vector3<f64>,
    pub ibar: Matrix3<f64>,
}

impl SpatialInertia {
    pub const ZERO: SpatialInertia = SpatialInertia {
        mass: 0.0,
        h: Vector3::new(0.0, 0.0, 0.0),
        ibar: Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    };

    /// From mass, centre of mass and inertia about the centre of mass (RBDA (2.63)).
    pub fn from_com(mass: f64, com: &Vector3<f64>, inertia_about_com: &Matrix3<f64>) -> Self {
        let c = com.cross_matrix();
        SpatialInertia {
            mass,
            h: com * mass,
            ibar: inertia_about_com - c * c * mass,
        }
    }

    /// The 6x6 matrix (RBDA (2.63)): `[ibar, S(h); S(h)ᵀ, m 1]`.
    pub fn to_matrix(self) -> Matrix6<f64> {
        let h = self.h.cross_matrix();
        let mut out = Matrix6::zeros();
        out.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.ibar);
        out.fixed_view_mut::<3, 3>(0, 3).copy_from(&h);
        out.fixed_view_mut::<3, 3>(3, 0).copy_from(&h.transpose());
        out.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(Matrix3::identity() * self.mass));
        out
    }

    /// I · m (RBDA (2.63)): `[ibar w + h × v; m v - h × w]`.
    #[inline(always)]
    pub fn mul_motion(&self, m: &Motion) -> Force {
        Force {
            n: mat_vec(&self.ibar, &m.w) + self.h.cross(&m.v),
            f: m.v * self.mass - self.h.cross(&m.w),
        }
    }

    /// The same inertia expressed in the parent frame, `Xᵀ I X` with X = child_X_parent
    /// (RBDA (2.66)): `h' = R h + m r`,
    /// `ibar' = R ibar Rᵀ - S(r) S(y) - S(y) S(r) - m S(r) S(r)` with `y = R h`.
    #[inline(always)]
    pub fn expressed_in_parent(&self, x: &Transform) -> SpatialInertia {
        let (r, rot) = (&x.trans, &x.rot);
        let y = mat_vec(rot, &self.h);
        // R ibar Rᵀ is symmetric: form R ibar, then only the upper triangle of (R ibar) Rᵀ.
        let a = mat_mat(rot, &self.ibar);
        let row_dot = |i: usize, j: usize| {
            a[(i, 0)] * rot[(j, 0)] + a[(i, 1)] * rot[(j, 1)] + a[(i, 2)] * rot[(j, 2)]
        };
        // S(a) S(b) = b aᵀ - (a·b) 1, so the shift -S(r)S(y) - S(y)S(r) - m S(r)S(r) is
        // -(y rᵀ + r yᵀ + m r rᵀ) + (2 r·y + m r·r) 1.
        let m = self.mass;
        let diag = 2.0 * r.dot(&y) + m * r.dot(r);
        let entry = |i: usize, j: usize| {
            let shift = y[i] * r[j] + r[i] * y[j] + m * r[i] * r[j];
            row_dot(i, j) - shift + if i == j { diag } else { 0.0 }
        };
        let (xx, yy, zz) = (entry(0, 0), entry(1, 1), entry(2, 2));
        let (xy, xz, yz) = (entry(0, 1), entry(0, 2), entry(1, 2));
        SpatialInertia {
            mass: m,
            h: y + r * m,
            ibar: Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz),
        }
    }
}

/// `R v` as a sum of scaled columns, written out: nalgebra's generic product does not unroll for
/// 3x3, and the column form lets the compiler pair up x and y lanes.
#[inline(always)]
pub(crate) fn mat_vec(r: &Matrix3<f64>, v: &Vector3<f64>) -> Vector3<f64> {
    let (x, y, z) = (v.x, v.y, v.z);
    Vector3::new(
        r[(0, 0)] * x + r[(0, 1)] * y + r[(0, 2)] * z,
        r[(1, 0)] * x + r[(1, 1)] * y + r[(1, 2)] * z,
        r[(2, 0)] * x + r[(2, 1)] * y + r[(2, 2)] * z,
    )
}

/// `Rᵀ v`, written out.
#[inline(always)]
pub(crate) fn mat_tr_vec(r: &Matrix3<f64>, v: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(
        r[(0, 0)] * v.x + r[(1, 0)] * v.y + r[(2, 0)] * v.z,
        r[(0, 1)] * v.x + r[(1, 1)] * v.y + r[(2, 1)] * v.z,
        r[(0, 2)] * v.x + r[(1, 2)] * v.y + r[(2, 2)] * v.z,
    )
}

/// `A B`, written out column by column.
#[inline(always)]
pub(crate) fn mat_mat(a: &Matrix3<f64>, b: &Matrix3<f64>) -> Matrix3<f64> {
    let col = |j: usize| mat_vec(a, &Vector3::new(b[(0, j)], b[(1, j)], b[(2, j)]));
    Matrix3::from_columns(&[col(0), col(1), col(2)])
}

impl std::ops::AddAssign for SpatialInertia {
    #[inline(always)]
    fn add_assign(&mut self, o: SpatialInertia) {
        self.mass += o.mass;
        self.h += o.h;
        self.ibar += o.ibar;
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;
    use nalgebra::{Matrix6, Rotation3, Vector6};

    fn fv(f: &Force) -> Vector6<f64> {
        Vector6::new(f.n.x, f.n.y, f.n.z, f.f.x, f.f.y, f.f.z)
    }

    fn plucker_child_x_parent(x: &Transform) -> Matrix6<f64> {
        // RBDA (2.24): X = [E 0; -E S(r) E], E = rotᵀ.
        let e = x.rot.transpose();
        let mut m = Matrix6::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&e);
        m.fixed_view_mut::<3, 3>(3, 3).copy_from(&e);
        m.fixed_view_mut::<3, 3>(3, 0)
            .copy_from(&(-e * x.trans.cross_matrix()));
        m
    }

    fn sample() -> (Transform, SpatialInertia, Motion) {
        let x = Transform {
            rot: *Rotation3::from_euler_angles(0.3, -1.1, 2.0).matrix(),
            trans: Vector3::new(0.2, -0.5, 0.7),
        };
        let i = SpatialInertia::from_com(
            2.5,
            &Vector3::new(0.1, 0.3, -0.2),
            &Matrix3::new(0.3, 0.01, 0.02, 0.01, 0.2, -0.03, 0.02, -0.03, 0.25),
        );
        let m = Motion {
            w: Vector3::new(0.4, -0.9, 1.3),
            v: Vector3::new(-0.2, 0.8, 0.5),
        };
        (x, i, m)
    }

    #[test]
    fn split_operations_match_6x6_plucker_algebra() {
        let (x, i, m) = sample();
        let xm = plucker_child_x_parent(&x);
        let m6 = m.to_vector();
        let child = x.motion_to_child(&m);
        let expected = xm * m6;
        assert!((child.to_vector() - expected).norm() < 1e-14);
        let back = x.motion_to_parent(&child);
        assert!((back.w - m.w).norm() < 1e-14 && (back.v - m.v).norm() < 1e-14);

        let f = i.mul_motion(&m);
        let f6 = i.to_matrix() * m6;
        assert!((fv(&f) - f6).norm() < 1e-14);
        let fp = x.force_to_parent(&f);
        let fp6 = xm.transpose() * f6;
        assert!((fv(&fp) - fp6).norm() < 1e-13);

        let ip = i.expressed_in_parent(&x).to_matrix();
        let expected = xm.transpose() * i.to_matrix() * xm;
        assert!((ip - expected).norm() < 1e-13);
    }

    #[test]
    fn cross_products_match_6x6_operators() {
        let (_, _, m) = sample();
        let n = Motion {
            w: Vector3::new(-0.3, 0.2, 0.9),
            v: Vector3::new(1.1, -0.4, 0.6),
        };
        // RBDA (2.31): m× = [S(w) 0; S(v) S(w)], m×* = -(m×)ᵀ.
        let mut op = Matrix6::zeros();
        op.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&m.w.cross_matrix());
        op.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&m.w.cross_matrix());
        op.fixed_view_mut::<3, 3>(3, 0)
            .copy_from(&m.v.cross_matrix());
        let n6 = n.to_vector();
        let c = m.cross_motion(&n);
        assert!((c.to_vector() - op * n6).norm() < 1e-14);
        let f = Force { n: n.w, f: n.v };
        let cf = m.cross_force(&f);
        let expected = -op.transpose() * n6;
        assert!((fv(&cf) - expected).norm() < 1e-14);
        assert!((m.cross_force_matrix() + op.transpose()).norm() < 1e-15);
    }
}
