//! The path test for any serial arm, from its model alone: away from its joint limits and from
//! singular configurations, within its rated speeds, and within its effort limits under the
//! computed-torque feedforward the path needs.

use dynamics::{Data, Model, check_len};

use super::{PathCheck, Quintic};
use crate::error::ControllerError;

/// The margins of a [`LimitsCheck`].
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PathLimits {
    /// Fraction of each finite joint range kept clear at both ends.
    pub joint_margin: f64,
    /// Smallest allowed singular value of the 6 × nq tool Jacobian (its smallest of
    /// `min(6, nq)`), the distance from a singular configuration (m or m/rad).
    pub min_singular_value: f64,
    /// Largest peak joint speed as a fraction of the URDF velocity limit.
    pub max_speed_fraction: f64,
    /// Largest feedforward torque `|rnea(q_d, qd_d, qdd_d)|` as a fraction of the URDF effort
    /// limit, at every checked point.
    pub max_effort_fraction: f64,
    /// Number of evenly spaced points, ends included, at which the path is checked.
    pub path_checks: usize,
}

impl Default for PathLimits {
    fn default() -> PathLimits {
        PathLimits {
            joint_margin: 0.05,
            min_singular_value: 0.05,
            max_speed_fraction: 0.8,
            max_effort_fraction: 0.5,
            path_checks: 64,
        }
    }
}

/// Why a configuration or path fails a [`LimitsCheck`] (the first failure found).
#[derive(Debug, Clone, PartialEq)]
pub enum Rejection {
    /// Joint `joint` at `q` is within the margin of its limits.
    NearJointLimit {
        /// Joint index.
        joint: usize,
        /// Its position (rad or m).
        q: f64,
    },
    /// The tool Jacobian's smallest singular value is `sigma`, below the margin.
    NearSingularity {
        /// The singular value.
        sigma: f64,
    },
    /// Joint `joint`'s peak speed exceeds the fraction of its rated speed.
    TooFast {
        /// Joint index.
        joint: usize,
        /// Peak speed (rad/s or m/s).
        speed: f64,
    },
    /// Joint `joint` needs `tau` of feedforward, over the fraction of its effort limit.
    TooMuchEffort {
        /// Joint index.
        joint: usize,
        /// The feedforward torque (N·m or N).
        tau: f64,
    },
}

/// The path test for any serial arm (see the module docs).
#[derive(Debug, Clone)]
pub struct LimitsCheck {
    model: Model,
    data: Data,
    limits: PathLimits,
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
}

impl LimitsCheck {
    /// The test of `model`'s paths with `limits`: the joint margin in `[0, 0.5)`, the speed
    /// and effort fractions in `(0, 1]`, the singular value `>= 0` and `path_checks >= 2`
    /// ([`ControllerError::InvalidParameter`] naming the field otherwise).
    pub fn new(model: &Model, limits: PathLimits) -> Result<LimitsCheck, ControllerError> {
        let invalid = |what: &'static str, value: f64, reason: &'static str| {
            Err(ControllerError::InvalidParameter {
                what,
                value,
                reason,
            })
        };
        // NaN is in no range, so it is refused here too
        if !(0.0..0.5).contains(&limits.joint_margin) {
            return invalid("joint_margin", limits.joint_margin, "in [0, 0.5)");
        }
        if limits.min_singular_value.is_nan() || limits.min_singular_value < 0.0 {
            return invalid("min_singular_value", limits.min_singular_value, ">= 0");
        }
        for (what, value) in [
            ("max_speed_fraction", limits.max_speed_fraction),
            ("max_effort_fraction", limits.max_effort_fraction),
        ] {
            if !(value > 0.0 && value <= 1.0) {
                return invalid(what, value, "in (0, 1]");
            }
        }
        if limits.path_checks < 2 {
            return invalid(
                "path_checks",
                limits.path_checks as f64,
                "at least 2 (both ends)",
            );
        }
        let nq = model.nq();
        Ok(LimitsCheck {
            data: Data::new(model),
            model: model.clone(),
            limits,
            q: vec![0.0; nq],
            qd: vec![0.0; nq],
            qdd: vec![0.0; nq],
        })
    }

    /// The margins.
    pub fn limits(&self) -> &PathLimits {
        &self.limits
    }

    /// The first joint-limit or singularity failure of configuration `q`, if any.
    pub fn configuration_rejection(
        &mut self,
        q: &[f64],
    ) -> Result<Option<Rejection>, ControllerError> {
        for (joint, (body, &qj)) in self.model.bodies().iter().zip(q).enumerate() {
            let (lo, hi) = (body.limits.lower, body.limits.upper);
            if (hi - lo).is_finite() {
                let margin = self.limits.joint_margin * (hi - lo);
                if qj < lo + margin || qj > hi - margin {
                    return Ok(Some(Rejection::NearJointLimit { joint, q: qj }));
                }
            }
        }
        let jacobian = dynamics::tool_jacobian(&self.model, &mut self.data, q)?;
        let sigma = jacobian
            .clone()
            .svd(false, false)
            .singular_values
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        if sigma < self.limits.min_singular_value {
            return Ok(Some(Rejection::NearSingularity { sigma }));
        }
        Ok(None)
    }

    /// The first failure of `path`, if any: speeds, then each checked point's configuration and
    /// feedforward torque.
    pub fn path_rejection(&mut self, path: &Quintic) -> Result<Option<Rejection>, ControllerError> {
        let nq = self.model.nq();
        check_len("trajectory", path.nq(), nq)?;
        for (joint, body) in self.model.bodies().iter().enumerate() {
            let speed = path.peak_speed(joint);
            if speed > self.limits.max_speed_fraction * body.limits.velocity {
                return Ok(Some(Rejection::TooFast { joint, speed }));
            }
        }
        let n = self.limits.path_checks;
        let (mut q, mut qd, mut qdd) = (
            std::mem::take(&mut self.q),
            std::mem::take(&mut self.qd),
            std::mem::take(&mut self.qdd),
        );
        let mut found = None;
        for i in 0..n {
            let t = path.duration() * i as f64 / (n - 1) as f64;
            path.sample(t, &mut q, &mut qd, &mut qdd)?;
            found = self.configuration_rejection(&q)?;
            if found.is_none() {
                let tau = dynamics::rnea(&self.model, &mut self.data, &q, &qd, &qdd)?;
                found = tau
                    .iter()
                    .zip(self.model.bodies())
                    .position(|(t, b)| t.abs() > self.limits.max_effort_fraction * b.limits.effort)
                    .map(|joint| Rejection::TooMuchEffort {
                        joint,
                        tau: tau[joint],
                    });
            }
            if found.is_some() {
                break;
            }
        }
        (self.q, self.qd, self.qdd) = (q, qd, qdd);
        Ok(found)
    }
}

impl PathCheck for LimitsCheck {
    fn model(&self) -> &Model {
        &self.model
    }

    fn configuration_ok(&mut self, q: &[f64]) -> Result<bool, ControllerError> {
        Ok(self.configuration_rejection(q)?.is_none())
    }

    fn path_ok(&mut self, path: &Quintic) -> Result<bool, ControllerError> {
        Ok(self.path_rejection(path)?.is_none())
    }
}
