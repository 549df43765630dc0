//! Random start and target configurations, redrawn until the whole quintic passes the
//! workspace check (rejection sampling).

use dynamics::{Model, check_len};
use rand::Rng;

use super::{PAPER_DURATION, PAPER_STEPS, PathCheck, Quintic, WorkspaceCheck, WorkspaceMargins};
use crate::error::ControllerError;

/// The joint-space box start and target points are drawn from (rad), uniform per joint.
#[derive(Debug, Clone, PartialEq)]
pub struct JointBox {
    /// Lower bound per joint.
    pub lower: Vec<f64>,
    /// Upper bound per joint.
    pub upper: Vec<f64>,
}

impl Default for JointBox {
    /// The UR5 box: base, elbow and wrists over a full turn `[−π, π]`; shoulder lift over `[−π, 0]`
    /// (upper arm above the horizontal, which with the table check keeps the arm off the table).
    fn default() -> JointBox {
        use std::f64::consts::PI;
        JointBox {
            lower: vec![-PI, -PI, -PI, -PI, -PI, -PI],
            upper: vec![PI, 0.0, PI, PI, PI, PI],
        }
    }
}

/// Draws random quintics whose whole path passes a [`PathCheck`] (rejection sampling): the
/// UR5's [`WorkspaceCheck`] by default, or any arm's [`crate::LimitsCheck`].
#[derive(Debug, Clone)]
pub struct TrajectorySampler<C: PathCheck = WorkspaceCheck> {
    check: C,
    joint_box: JointBox,
    duration: f64,
    steps: usize,
    max_attempts: usize,
    /// Joints whose target is their start: they hold their angle over the whole trajectory.
    hold_joints: Vec<usize>,
}

impl<C: PathCheck> TrajectorySampler<C> {
    /// Default cap on rejected candidates before [`ControllerError::NoValidTrajectory`].
    pub const DEFAULT_MAX_ATTEMPTS: usize = 100_000;

    /// A sampler of `duration`-second, `steps`-step quintics in `joint_box`, checked by `check`.
    pub fn new(
        check: C,
        joint_box: JointBox,
        duration: f64,
        steps: usize,
    ) -> Result<TrajectorySampler<C>, ControllerError> {
        joint_box.check(check.model().nq())?;
        // validates duration and steps once
        Quintic::new(&joint_box.lower, &joint_box.upper, duration, steps)?;
        Ok(TrajectorySampler {
            check,
            joint_box,
            duration,
            steps,
            max_attempts: Self::DEFAULT_MAX_ATTEMPTS,
            hold_joints: Vec::new(),
        })
    }

    /// The same sampler with the joints `hold_joints` held at their (random) start angle: the
    /// paper's training data hold wrist 3 ("the acceleration values of sixth joints ... were
    /// mostly zero", §IV-C), and Table I gives it no net.
    pub fn holding(
        mut self,
        hold_joints: &[usize],
    ) -> Result<TrajectorySampler<C>, ControllerError> {
        check_joint_indices("hold_joints", hold_joints, self.joint_box.lower.len())?;
        self.hold_joints = hold_joints.to_vec();
        Ok(self)
    }

    /// The checker (for re-checking or measuring a path).
    pub fn check_mut(&mut self) -> &mut C {
        &mut self.check
    }

    /// Draws start and target until the quintic between them passes the check.
    pub fn sample(&mut self, rng: &mut impl Rng) -> Result<Quintic, ControllerError> {
        let nq = self.joint_box.lower.len();
        let mut start = vec![0.0; nq];
        let mut target = vec![0.0; nq];
        for _ in 0..self.max_attempts {
            self.draw(rng, &mut start);
            if !self.check.configuration_ok(&start)? {
                continue;
            }
            self.draw(rng, &mut target);
            for &j in &self.hold_joints {
                target[j] = start[j];
            }
            let path = Quintic::new(&start, &target, self.duration, self.steps)?;
            if self.check.path_ok(&path)? {
                return Ok(path);
            }
        }
        Err(ControllerError::NoValidTrajectory {
            attempts: self.max_attempts,
        })
    }

    fn draw(&self, rng: &mut impl Rng, q: &mut [f64]) {
        for (j, qj) in q.iter_mut().enumerate() {
            *qj = rng.random_range(self.joint_box.lower[j]..self.joint_box.upper[j]);
        }
    }
}

impl TrajectorySampler {
    /// The paper's set-up on `model`: default box and margins, 5 s, 1540 steps.
    pub fn paper(model: &Model) -> Result<TrajectorySampler, ControllerError> {
        TrajectorySampler::new(
            WorkspaceCheck::new(model, WorkspaceMargins::default())?,
            JointBox::default(),
            PAPER_DURATION,
            PAPER_STEPS,
        )
    }
}

impl JointBox {
    /// Checks the box against an `nq`-joint arm: one bound of each per joint
    /// ([`ControllerError::Argument`]), each lower bound finite and below its upper bound
    /// ([`ControllerError::InvalidParameter`]).
    pub fn check(&self, nq: usize) -> Result<(), ControllerError> {
        check_len("joint_box.lower", self.lower.len(), nq)?;
        check_len("joint_box.upper", self.upper.len(), nq)?;
        for (lo, hi) in self.lower.iter().zip(&self.upper) {
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(ControllerError::InvalidParameter {
                    what: "joint_box",
                    value: *lo,
                    reason: "each lower bound must be finite and below its upper bound",
                });
            }
        }
        Ok(())
    }

    /// Whether `q` lies in the box, bounds included.
    pub fn contains(&self, q: &[f64]) -> bool {
        q.len() == self.lower.len()
            && q.iter()
                .zip(self.lower.iter().zip(&self.upper))
                .all(|(qj, (lo, hi))| lo <= qj && qj <= hi)
    }

    /// Each joint's URDF range, or `[−π, π]` where it is unbounded: the box of any arm's
    /// [`crate::LimitsCheck`] sampler.
    pub fn of_limits(model: &Model) -> JointBox {
        use std::f64::consts::PI;
        let (lower, upper) = model
            .bodies()
            .iter()
            .map(|b| {
                let (lo, hi) = (b.limits.lower, b.limits.upper);
                if (hi - lo).is_finite() {
                    (lo, hi)
                } else {
                    (-PI, PI)
                }
            })
            .unzip();
        JointBox { lower, upper }
    }
}

/// Checks that every index in `joints` names a joint of an `nq`-joint arm.
pub(super) fn check_joint_indices(
    what: &'static str,
    joints: &[usize],
    nq: usize,
) -> Result<(), ControllerError> {
    match joints.iter().find(|&&j| j >= nq) {
        Some(&j) => Err(ControllerError::InvalidParameter {
            what,
            value: j as f64,
            reason: "a joint index of the arm",
        }),
        None => Ok(()),
    }
}
