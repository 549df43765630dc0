//! Position-only inverse kinematics of the tool origin by damped least squares.

use dynamics::{ArgumentError, Data, Model, check_finite, check_len};
use nalgebra::{Matrix3, Matrix3xX, Vector3};

use super::sampler::check_joint_indices;
use crate::error::ControllerError;

/// The settings of a [`PositionIk`].
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct IkSettings {
    /// The damping `λ` (m): along a singular direction of `J` with a singular value below it
    /// the step is damped rather than inverted. 0.05 m is 1/6 of the UR5's smallest position
    /// singular value at its home posture (0.30 m).
    pub damping: f64,
    /// The longest error the step is asked to remove at once (m): far from the target the
    /// linearisation is poor, so the tool is moved toward it by at most this much per step.
    pub max_step: f64,
    /// Steps taken before the solve counts as failed.
    pub max_iterations: usize,
    /// The distance from tool origin to target point at which the solve has converged (m).
    pub tolerance: f64,
}

impl Default for IkSettings {
    fn default() -> IkSettings {
        IkSettings {
            damping: 0.05,
            max_step: 0.1,
            max_iterations: 100,
            tolerance: 1e-6,
        }
    }
}

impl IkSettings {
    /// Checks every field: damping, step and tolerance positive and finite, at least one
    /// iteration ([`ControllerError::InvalidParameter`] naming the field otherwise).
    pub fn validate(&self) -> Result<(), ControllerError> {
        for (what, value) in [
            ("ik.damping", self.damping),
            ("ik.max_step", self.max_step),
            ("ik.tolerance", self.tolerance),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(ControllerError::InvalidParameter {
                    what,
                    value,
                    reason: "must be positive and finite",
                });
            }
        }
        if self.max_iterations == 0 {
            return Err(ControllerError::InvalidParameter {
                what: "ik.max_iterations",
                value: 0.0,
                reason: "at least 1",
            });
        }
        Ok(())
    }
}

/// A converged solve of [`PositionIk::solve`].
#[derive(Debug, Clone, PartialEq)]
pub struct IkSolution {
    /// The configuration (rad or m), length `nq`.
    pub q: Vec<f64>,
    /// Steps taken (0 when the start was already within the tolerance).
    pub iterations: usize,
    /// The final distance from the tool origin to the target (m), at most the tolerance.
    pub residual: f64,
}

/// The position-only damped-least-squares solver of one arm, with its kinematics workspace
/// (Wampler, "Manipulator inverse kinematic solutions based on vector formulations and damped
/// least-squares methods", IEEE Trans. SMC 16(1), 1986; Buss, "Introduction to inverse
/// kinematics with Jacobian transpose, pseudoinverse and damped least squares methods", 2004,
/// §5).
///
/// Each iteration takes, with `J` the linear (position) rows of the tool Jacobian on the free
/// joints, `e` the error from the tool origin to the target point shortened to
/// [`IkSettings::max_step`] and `λ` the damping,
///
/// `Δq = Jᵀ (J Jᵀ + λ² I₃)⁻¹ e`,
///
/// the minimiser of `|J Δq − e|² + λ² |Δq|²`: a step that shrinks near a singularity instead of
/// growing without bound, and one in the row space of `J`, with no motion in its null space, so
/// the joints the tool point leaves free (the wrist's orientation) stay near where they
/// started. Held joints do not move. The tool orientation is not solved for.
#[derive(Debug, Clone)]
pub struct PositionIk {
    model: Model,
    data: Data,
    settings: IkSettings,
    /// Joints the solve moves (every joint not held), in index order.
    free: Vec<usize>,
    /// The position rows of the tool Jacobian, free columns only `(3 x free.len())`.
    jacobian: Matrix3xX<f64>,
    /// The step being built (length `nq`).
    dq: Vec<f64>,
}

impl PositionIk {
    /// A solver for `model` moving every joint but `held` (0-based indices, each `< nq`).
    pub fn new(
        model: &Model,
        settings: IkSettings,
        held: &[usize],
    ) -> Result<PositionIk, ControllerError> {
        settings.validate()?;
        let nq = model.nq();
        check_joint_indices("hold_joints", held, nq)?;
        let free: Vec<usize> = (0..nq).filter(|j| !held.contains(j)).collect();
        Ok(PositionIk {
            data: Data::new(model),
            model: model.clone(),
            settings,
            jacobian: Matrix3xX::zeros(free.len()),
            free,
            dq: vec![0.0; nq],
        })
    }

    /// The settings in use.
    pub fn settings(&self) -> &IkSettings {
        &self.settings
    }

    /// The joints the solve moves, in index order.
    pub fn free_joints(&self) -> &[usize] {
        &self.free
    }

    /// The tool origin in the world at `q` (m).
    pub fn tool_position(&mut self, q: &[f64]) -> Result<Vector3<f64>, ControllerError> {
        dynamics::forward_kinematics(&self.model, &mut self.data, q)?;
        Ok(self.data.world_from_tool.translation.vector)
    }

    /// Writes into `dq` (length `nq`) the damped-least-squares step at `q` toward `point`
    /// ([`PositionIk`]), zero on the held joints, and returns the unclamped error's length `|e|`
    /// (m).
    pub fn step(
        &mut self,
        q: &[f64],
        point: &Vector3<f64>,
        dq: &mut [f64],
    ) -> Result<f64, ControllerError> {
        check_len("dq", dq.len(), self.model.nq())?;
        check_finite("point", point.as_slice())?;
        let error = point - self.tool_position(q)?;
        let distance = error.norm();
        let clamped = if distance > self.settings.max_step {
            error * (self.settings.max_step / distance)
        } else {
            error
        };
        let full = dynamics::tool_jacobian(&self.model, &mut self.data, q)?;
        for (column, &j) in self.free.iter().enumerate() {
            self.jacobian
                .column_mut(column)
                .copy_from(&full.fixed_view::<3, 1>(3, j));
        }
        // Δq = Jᵀ (J Jᵀ + λ² I)⁻¹ e; J Jᵀ + λ² I is symmetric positive definite
        let lambda_sq = self.settings.damping * self.settings.damping;
        let gram = &self.jacobian * self.jacobian.transpose() + Matrix3::identity() * lambda_sq;
        let Some(cholesky) = gram.cholesky() else {
            return Err(ArgumentError::NonFinite {
                what: "tool Jacobian".into(),
                index: 0,
            }
            .into());
        };
        let dq_free = self.jacobian.transpose() * cholesky.solve(&clamped);
        dq.fill(0.0);
        for (&j, &value) in self.free.iter().zip(dq_free.iter()) {
            dq[j] = value;
        }
        Ok(distance)
    }

    /// Damped-least-squares iterations from `q_start` until the tool origin is within
    /// [`IkSettings::tolerance`] of `point`; `None` when [`IkSettings::max_iterations`] steps
    /// do not get there (a point out of reach, or one the damped steps cannot reach from
    /// `q_start`).
    pub fn solve(
        &mut self,
        q_start: &[f64],
        point: &Vector3<f64>,
    ) -> Result<Option<IkSolution>, ControllerError> {
        let mut q = q_start.to_vec();
        let mut dq = std::mem::take(&mut self.dq);
        let mut solution = None;
        for iterations in 0..=self.settings.max_iterations {
            let residual = self.step(&q, point, &mut dq)?;
            if residual <= self.settings.tolerance {
                solution = Some(IkSolution {
                    q,
                    iterations,
                    residual,
                });
                break;
            }
            for (qj, dqj) in q.iter_mut().zip(&dq) {
                *qj += dqj;
            }
        }
        self.dq = dq;
        Ok(solution)
    }
}
