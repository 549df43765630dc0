//! The log-Cholesky parameters of a rigid body's inertia (Rucker & Wensing, "Smooth
//! parameterization of rigid-body inertia", IEEE RA-L 7(2), 2022) and the physically valid
//! random perturbation they allow.
//!
//! A body with mass `m`, centre of mass `c` and rotational inertia `I_c` about it has the
//! pseudo-inertia `J = [[Σ, m c], [m cᵀ, m]]`, with `Σ = Σ_c + m c cᵀ` its second moment of
//! mass about the body origin and `Σ_c = ½ tr(I_c) 1 − I_c` the one about the centre of mass.
//! `J` is positive definite exactly when `m > 0` and `I_c` is positive definite with strict
//! triangle inequalities (the eigenvalues of `Σ_c` are `½ (I_b + I_c − I_a)`).
//!
//! Factor `J / m = F Fᵀ` with `F = [[L, c], [0ᵀ, 1]]` and `L` the lower-triangular Cholesky
//! factor of `Σ_c / m` (positive diagonal): the last column of `F` is exactly the centre of
//! mass. Rucker & Wensing write `J = U Uᵀ` with `U = e^α [[U_c, c], [0ᵀ, 1]]` and `U_c`
//! upper triangular; the lower-triangular `L` used here is `U_c` of the axes taken in reverse
//! order, equally unique with a positive diagonal, so the map stays a smooth bijection
//! between all of `R¹⁰` and the physical inertias. The ten parameters are
//! `ln m`, `ln L_xx, ln L_yy, ln L_zz`, `L_yx, L_zy, L_zx` and `c`; every choice of them is a
//! physical body. (They write `m = e^{2α}`; here the first parameter is `ln m = 2α`.)

use nalgebra::{Cholesky, Matrix3, Vector3};

use crate::check::check_finite;
use crate::error::DynamicsError;
use crate::model::{RigidInertia, check_inertia};

/// The log-Cholesky parameters of a [`RigidInertia`] (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LogCholesky {
    /// `ln m`, the mass in kg.
    pub log_mass: f64,
    /// `[ln L_xx, ln L_yy, ln L_zz]`, `L` the Cholesky factor of `Σ_c / m` (m).
    pub log_diagonal: [f64; 3],
    /// `[L_yx, L_zy, L_zx]` (m).
    pub off_diagonal: [f64; 3],
    /// The centre of mass in the body frame (m).
    pub com: Vector3<f64>,
}

/// How far [`RigidInertia::perturbed`] moves a body, each a standard deviation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InertiaSpread {
    /// Relative σ of the mass: `ln m` moves by `mass · n`.
    pub mass: f64,
    /// σ of each centre-of-mass coordinate (m).
    pub com: f64,
    /// Relative σ of the rotational inertia's Cholesky factor: each `ln L_ii` moves by
    /// `inertia · n`, each `L_ij` by `inertia · n · sqrt(L_ii L_jj)`.
    pub inertia: f64,
}

impl LogCholesky {
    /// The inertia these parameters describe, always physical up to floating-point range:
    /// `m = e^{ln m}`, `Σ_c = m L Lᵀ`, `I_c = tr(Σ_c) 1 − Σ_c`.
    pub fn to_inertia(&self) -> RigidInertia {
        let [dx, dy, dz] = self.log_diagonal.map(f64::exp);
        let [yx, zy, zx] = self.off_diagonal;
        let l = Matrix3::new(dx, 0.0, 0.0, yx, dy, 0.0, zx, zy, dz);
        let mass = self.log_mass.exp();
        let sigma = l * l.transpose() * mass;
        RigidInertia {
            mass,
            com: self.com,
            inertia_about_com: Matrix3::identity() * sigma.trace() - sigma,
        }
    }
}

impl RigidInertia {
    /// The log-Cholesky parameters of this inertia (see the module docs).
    ///
    /// # Errors
    /// [`crate::ArgumentError::NonFinite`] or [`DynamicsError::NonPositiveMass`] for a bad mass or
    /// centre of mass; [`DynamicsError::InertiaNotPositiveDefinite`] or
    /// [`DynamicsError::TriangleInequality`] for a rotational inertia that is not strictly
    /// physical (then `J` has no Cholesky factor).
    pub fn to_log_cholesky(&self) -> Result<LogCholesky, DynamicsError> {
        check_finite("mass", &[self.mass])?;
        check_finite("centre of mass", self.com.as_slice())?;
        check_finite("inertia", self.inertia_about_com.as_slice())?;
        if self.mass <= 0.0 {
            return Err(DynamicsError::NonPositiveMass {
                what: "inertia to parameterise".into(),
                mass: self.mass,
            });
        }
        check_inertia("inertia to parameterise", &self.inertia_about_com, true)?;
        let i_c = (self.inertia_about_com + self.inertia_about_com.transpose()) * 0.5;
        // Σ_c = ½ tr(I_c) 1 − I_c, the second moment of mass about the centre of mass
        let sigma = Matrix3::identity() * (0.5 * i_c.trace()) - i_c;
        // nalgebra's factorisation fails on a zero, negative or NaN pivot, so every diagonal
        // entry of L is the root of a positive number: its logarithm is finite
        let l = Cholesky::new(sigma / self.mass)
            .ok_or_else(|| DynamicsError::TriangleInequality {
                what: "inertia to parameterise".into(),
                principal: i_c.symmetric_eigenvalues().into(),
            })?
            .unpack();
        Ok(LogCholesky {
            log_mass: self.mass.ln(),
            log_diagonal: [l[(0, 0)].ln(), l[(1, 1)].ln(), l[(2, 2)].ln()],
            off_diagonal: [l[(1, 0)], l[(2, 1)], l[(2, 0)]],
            com: self.com,
        })
    }

    /// This inertia moved at random in log-Cholesky coordinates, so that the result is a
    /// physical body whatever the draw (Rucker & Wensing 2022): with `n` = `normals`, ten
    /// standard-normal draws the caller makes,
    /// - `ln m += spread.mass · n[0]` (a log-normal mass, relative σ about `spread.mass`),
    /// - `c += spread.com · n[1..4]`,
    /// - `ln L_ii += spread.inertia · n[4 + i]`,
    /// - `[L_yx, L_zy, L_zx] += spread.inertia · n[7..10] · sqrt(L_ii L_jj)` (the diagonal
    ///   entries of `L` the off-diagonal one couples, before the move).
    ///
    /// With every spread zero it returns `self` unchanged, bit for bit.
    ///
    /// # Errors
    /// [`DynamicsError::InvalidSpread`] for a negative or non-finite spread;
    /// [`crate::ArgumentError::NonFinite`] for a non-finite draw; the errors of
    /// [`RigidInertia::to_log_cholesky`] for an input that is not strictly physical; and those
    /// of the physicality check for a draw so far out that the result leaves floating-point
    /// range.
    pub fn perturbed(
        &self,
        spread: &InertiaSpread,
        normals: &[f64; 10],
    ) -> Result<RigidInertia, DynamicsError> {
        for (what, value) in [
            ("mass", spread.mass),
            ("com", spread.com),
            ("inertia", spread.inertia),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(DynamicsError::InvalidSpread { what, value });
            }
        }
        check_finite("normals", normals)?;
        if spread.mass == 0.0 && spread.com == 0.0 && spread.inertia == 0.0 {
            return Ok(*self);
        }
        let mut p = self.to_log_cholesky()?;
        let scale = p.log_diagonal.map(f64::exp);
        p.log_mass += spread.mass * normals[0];
        p.com += Vector3::new(normals[1], normals[2], normals[3]) * spread.com;
        for (k, d) in p.log_diagonal.iter_mut().enumerate() {
            *d += spread.inertia * normals[4 + k];
        }
        // off-diagonal entries (1, 0), (2, 1), (2, 0) and the diagonal entries they couple
        for (k, (i, j)) in [(1, 0), (2, 1), (2, 0)].into_iter().enumerate() {
            p.off_diagonal[k] += spread.inertia * normals[7 + k] * (scale[i] * scale[j]).sqrt();
        }
        let out = p.to_inertia();
        check_finite("perturbed mass", &[out.mass])?;
        check_finite("perturbed inertia", out.inertia_about_com.as_slice())?;
        if out.mass <= 0.0 {
            return Err(DynamicsError::NonPositiveMass {
                what: "perturbed inertia".into(),
                mass: out.mass,
            });
        }
        check_inertia("perturbed inertia", &out.inertia_about_com, true)?;
        Ok(out)
    }
}
