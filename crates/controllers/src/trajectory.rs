//! Point-to-point joint trajectories (quintic polynomials) and the random, singularity-free
//! start/target sampler of the paper's data generation and test runs (paper §IV-B).
//!
//! # Sampling choice
//! Start and target are drawn uniformly in a joint-space box ([`JointBox`]) and the straight
//! joint-space quintic between them is accepted only if every one of
//! [`WorkspaceMargins::path_checks`] evenly spaced points along it (ends included) passes the
//! workspace check ([`WorkspaceCheck`]); otherwise both points are drawn again (rejection
//! sampling). Joint space is used rather than Cartesian points plus analytic IK because the path,
//! not only its ends, must stay clear of the singularities, and a joint-space quintic is exactly
//! what the controllers track; the paper does not constrain the tool orientation, so nothing is
//! lost. The checks, with the defaults of [`WorkspaceMargins::default`]:
//! - wrist singularity: `|sin q5| >= 0.2` (q5 at least 11.5° from 0 and π);
//! - elbow singularity: `|sin q3| >= 0.2` (forearm at least 11.5° from folded/stretched);
//! - shoulder singularity: the wrist centre (where the axes of joints 5 and 6 meet) at least
//!   0.1 m from the plane spanned by the axes of joints 1 and 2 (the UR's shoulder offset keeps the
//!   wrist centre off the base axis itself, so its distance to that axis is never small; the
//!   Jacobian loses rank when the wrist centre crosses this plane);
//! - reach: the tool origin 0.25 m to 0.75 m (0.85 m reach − 0.1 m margin) from the shoulder
//!   (origin of joint 2);
//! - table: tool origin and wrist centre at least 0.1 m above the base plane `z = 0`;
//! - joint speed and acceleration: the quintic's peaks (closed form, [`Quintic::peak_speed`],
//!   [`Quintic::peak_acceleration`]) at most 80 % of the URDF velocity limit and at most 4 rad/s².

use dynamics::{Data, Model};
use rand::Rng;

use crate::error::ControllerError;

/// The paper's trajectory duration (s), §IV-D.
pub const PAPER_DURATION: f64 = 5.0;
/// The paper's number of control steps per trajectory, §IV-D.
pub const PAPER_STEPS: usize = 1540;

/// A joint-space quintic from `start` to `target` in `duration` seconds with zero velocity and
/// acceleration at both ends, sampled at `steps` control steps of `dt = duration / steps`.
///
/// With `s = t / T` and `Δ = target − start`, each joint follows the unique quintic meeting those
/// six boundary conditions: `q(t) = start + Δ·(10 s³ − 15 s⁴ + 6 s⁵)` (the minimum-jerk profile,
/// e.g. Siciliano et al., *Robotics: Modelling, Planning and Control*, eq. 4.4 with zero boundary
/// rates). Before `t = 0` it holds `start`, after `t = T` it holds `target`.
#[derive(Debug, Clone, PartialEq)]
pub struct Quintic {
    start: Vec<f64>,
    target: Vec<f64>,
    duration: f64,
    steps: usize,
}

/// Peak of `ds/dt · T` for the normalised quintic, reached at `s = 1/2`: `30/16`.
const PEAK_SPEED_FACTOR: f64 = 1.875;
/// Peak of `|d²s/dt²| · T²`, reached at `s = 1/2 ∓ √3/6`: `10/√3`.
const PEAK_ACCELERATION_FACTOR: f64 = 5.773_502_691_896_258;

impl Quintic {
    /// A quintic from `start` to `target`. `duration` must be positive and `steps` at least 1.
    pub fn new(
        start: &[f64],
        target: &[f64],
        duration: f64,
        steps: usize,
    ) -> Result<Quintic, ControllerError> {
        if target.len() != start.len() {
            return Err(ControllerError::SizeMismatch {
                what: "target",
                expected: start.len(),
                got: target.len(),
            });
        }
        check_finite("start", start)?;
        check_finite("target", target)?;
        if !(duration.is_finite() && duration > 0.0) {
            return Err(ControllerError::InvalidParameter {
                what: "duration",
                value: duration,
                reason: "must be positive and finite",
            });
        }
        if steps == 0 {
            return Err(ControllerError::InvalidParameter {
                what: "steps",
                value: 0.0,
                reason: "must be at least 1",
            });
        }
        Ok(Quintic {
            start: start.to_vec(),
            target: target.to_vec(),
            duration,
            steps,
        })
    }

    /// The joint configuration at `t = 0`.
    pub fn start(&self) -> &[f64] {
        &self.start
    }

    /// The joint configuration at `t = T`.
    pub fn target(&self) -> &[f64] {
        &self.target
    }

    /// `T` (s).
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// Number of control steps.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// Control period `T / steps` (s).
    pub fn dt(&self) -> f64 {
        self.duration / self.steps as f64
    }

    /// Number of joints.
    pub fn nq(&self) -> usize {
        self.start.len()
    }

    /// Time of control step `k` (s): `k · dt`.
    pub fn time_of_step(&self, k: usize) -> f64 {
        k as f64 * self.dt()
    }

    /// Writes the desired position, velocity and acceleration at time `t` (s) into the three
    /// slices, each of length [`Quintic::nq`].
    pub fn sample(
        &self,
        t: f64,
        q: &mut [f64],
        qd: &mut [f64],
        qdd: &mut [f64],
    ) -> Result<(), ControllerError> {
        let n = self.nq();
        for (what, len) in [("q", q.len()), ("qd", qd.len()), ("qdd", qdd.len())] {
            if len != n {
                return Err(ControllerError::SizeMismatch {
                    what,
                    expected: n,
                    got: len,
                });
            }
        }
        let (p, dp, ddp) = self.profile(t);
        for j in 0..n {
            let delta = self.target[j] - self.start[j];
            q[j] = lerp(self.start[j], self.target[j], p);
            qd[j] = delta * dp;
            qdd[j] = delta * ddp;
        }
        Ok(())
    }

    /// Writes the desired position at `t` only (a cheaper [`Quintic::sample`]).
    pub fn position(&self, t: f64, q: &mut [f64]) -> Result<(), ControllerError> {
        if q.len() != self.nq() {
            return Err(ControllerError::SizeMismatch {
                what: "q",
                expected: self.nq(),
                got: q.len(),
            });
        }
        let (p, _, _) = self.profile(t);
        for (j, qj) in q.iter_mut().enumerate() {
            *qj = lerp(self.start[j], self.target[j], p);
        }
        Ok(())
    }

    /// Largest |qd| of joint `j` over the path (rad/s), at `t = T/2`.
    pub fn peak_speed(&self, j: usize) -> f64 {
        (self.target[j] - self.start[j]).abs() * PEAK_SPEED_FACTOR / self.duration
    }

    /// Largest |qdd| of joint `j` over the path (rad/s²), at `s = 1/2 ∓ √3/6`.
    pub fn peak_acceleration(&self, j: usize) -> f64 {
        (self.target[j] - self.start[j]).abs() * PEAK_ACCELERATION_FACTOR
            / (self.duration * self.duration)
    }

    /// The normalised profile `p(s)` and its time derivatives `dp/dt`, `d²p/dt²` at `t`.
    fn profile(&self, t: f64) -> (f64, f64, f64) {
        let big_t = self.duration;
        if t <= 0.0 {
            return (0.0, 0.0, 0.0);
        }
        if t >= big_t {
            return (1.0, 0.0, 0.0);
        }
        let s = t / big_t;
        let s2 = s * s;
        let s3 = s2 * s;
        let p = s3 * (10.0 - 15.0 * s + 6.0 * s2);
        let dp = 30.0 * s2 * (1.0 - 2.0 * s + s2) / big_t;
        let ddp = 60.0 * s * (1.0 - 3.0 * s + 2.0 * s2) / (big_t * big_t);
        (p, dp, ddp)
    }
}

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

/// Distances kept from the singularities and the workspace boundary; see the module docs.
#[derive(Debug, Clone, PartialEq)]
pub struct WorkspaceMargins {
    /// Smallest allowed `|sin q5|` (wrist singularity).
    pub min_abs_sin_wrist: f64,
    /// Smallest allowed `|sin q3|` (elbow singularity).
    pub min_abs_sin_elbow: f64,
    /// Smallest distance of the wrist centre from the plane of joint axes 1 and 2 (m).
    pub min_shoulder_distance: f64,
    /// Smallest tool distance from the shoulder (m).
    pub min_reach: f64,
    /// Largest tool distance from the shoulder (m): the UR5's 0.85 m reach minus a margin.
    pub max_reach: f64,
    /// Lowest allowed height of the tool origin and wrist centre above `z = 0` (m).
    pub min_height: f64,
    /// Largest peak joint speed as a fraction of the URDF velocity limit.
    pub max_speed_fraction: f64,
    /// Largest peak joint acceleration (rad/s²).
    pub max_acceleration: f64,
    /// Number of evenly spaced points, ends included, at which the path is checked.
    pub path_checks: usize,
}

impl Default for WorkspaceMargins {
    fn default() -> WorkspaceMargins {
        WorkspaceMargins {
            min_abs_sin_wrist: 0.2,
            min_abs_sin_elbow: 0.2,
            min_shoulder_distance: 0.1,
            min_reach: 0.25,
            max_reach: 0.75,
            min_height: 0.1,
            max_speed_fraction: 0.8,
            max_acceleration: 4.0,
            path_checks: 64,
        }
    }
}

/// Body indices of the UR5 chain in the model (topological order, one body per joint).
const SHOULDER_PAN: usize = 0;
const SHOULDER_LIFT: usize = 1;
const ELBOW: usize = 2;
const WRIST_2: usize = 4;
/// Body whose origin is the wrist centre: joint 6 sits on the axis of joint 5.
const WRIST_3: usize = 5;

/// The workspace quantities of one configuration, as [`WorkspaceCheck::measure`] computes them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorkspaceMeasures {
    /// `|sin q5|`.
    pub abs_sin_wrist: f64,
    /// `|sin q3|`.
    pub abs_sin_elbow: f64,
    /// Wrist-centre distance from the plane of joint axes 1 and 2 (m).
    pub shoulder_distance: f64,
    /// Tool distance from the origin of joint 2 (m).
    pub reach: f64,
    /// Smaller of the tool and wrist-centre heights (m).
    pub height: f64,
}

/// Evaluates the singularity and workspace margins of a configuration or a whole path with a
/// pre-allocated kinematics workspace (the nominal model's forward kinematics).
#[derive(Debug, Clone)]
pub struct WorkspaceCheck {
    model: Model,
    data: Data,
    margins: WorkspaceMargins,
    q: Vec<f64>,
}

impl WorkspaceCheck {
    /// A checker for `model`, which must be the six-joint UR5 chain.
    pub fn new(
        model: &Model,
        margins: WorkspaceMargins,
    ) -> Result<WorkspaceCheck, ControllerError> {
        if model.nq() != 6 {
            return Err(ControllerError::NotASixJointArm { nq: model.nq() });
        }
        if margins.path_checks < 2 {
            return Err(ControllerError::InvalidParameter {
                what: "path_checks",
                value: margins.path_checks as f64,
                reason: "at least 2 (both ends)",
            });
        }
        Ok(WorkspaceCheck {
            data: Data::new(model),
            model: model.clone(),
            margins,
            q: vec![0.0; 6],
        })
    }

    /// The margins in use.
    pub fn margins(&self) -> &WorkspaceMargins {
        &self.margins
    }

    /// Singularity and workspace quantities at `q`.
    pub fn measure(&mut self, q: &[f64]) -> Result<WorkspaceMeasures, ControllerError> {
        dynamics::forward_kinematics(&self.model, &mut self.data, q)?;
        let bodies = self.model.bodies();
        let world_from = &self.data.world_from_body;
        // shoulder: the plane through axis 1 spanned by the directions of axes 1 and 2
        let axis_1 = world_from[SHOULDER_PAN].rotation * bodies[SHOULDER_PAN].axis.into_inner();
        let axis_2 = world_from[SHOULDER_LIFT].rotation * bodies[SHOULDER_LIFT].axis.into_inner();
        let normal = axis_1.cross(&axis_2).normalize();
        let wrist_centre = world_from[WRIST_3].translation.vector;
        let on_axis_1 = world_from[SHOULDER_PAN].translation.vector;
        let shoulder_distance = normal.dot(&(wrist_centre - on_axis_1)).abs();
        // reach and height of the tool
        let tool = self.data.world_from_tool.translation.vector;
        let shoulder = world_from[SHOULDER_LIFT].translation.vector;
        Ok(WorkspaceMeasures {
            abs_sin_wrist: q[WRIST_2].sin().abs(),
            abs_sin_elbow: q[ELBOW].sin().abs(),
            shoulder_distance,
            reach: (tool - shoulder).norm(),
            height: tool.z.min(wrist_centre.z),
        })
    }

    /// Whether `q` respects every position margin.
    pub fn configuration_ok(&mut self, q: &[f64]) -> Result<bool, ControllerError> {
        let m = self.measure(q)?;
        let k = &self.margins;
        Ok(m.abs_sin_wrist >= k.min_abs_sin_wrist
            && m.abs_sin_elbow >= k.min_abs_sin_elbow
            && m.shoulder_distance >= k.min_shoulder_distance
            && m.reach >= k.min_reach
            && m.reach <= k.max_reach
            && m.height >= k.min_height)
    }

    /// Whether the whole path respects the margins: peak speed and acceleration (closed form)
    /// and every position margin at [`WorkspaceMargins::path_checks`] evenly spaced times.
    pub fn path_ok(&mut self, path: &Quintic) -> Result<bool, ControllerError> {
        if path.nq() != self.model.nq() {
            return Err(ControllerError::SizeMismatch {
                what: "trajectory",
                expected: self.model.nq(),
                got: path.nq(),
            });
        }
        for (j, body) in self.model.bodies().iter().enumerate() {
            if path.peak_speed(j) > self.margins.max_speed_fraction * body.limits.velocity
                || path.peak_acceleration(j) > self.margins.max_acceleration
            {
                return Ok(false);
            }
        }
        let n = self.margins.path_checks;
        let mut q = std::mem::take(&mut self.q);
        let mut ok = true;
        for i in 0..n {
            let t = path.duration() * i as f64 / (n - 1) as f64;
            path.position(t, &mut q)?;
            if !self.configuration_ok(&q)? {
                ok = false;
                break;
            }
        }
        self.q = q;
        Ok(ok)
    }
}

/// Draws random quintics whose whole path passes a [`WorkspaceCheck`] (rejection sampling).
#[derive(Debug, Clone)]
pub struct TrajectorySampler {
    check: WorkspaceCheck,
    joint_box: JointBox,
    duration: f64,
    steps: usize,
    max_attempts: usize,
}

impl TrajectorySampler {
    /// Default cap on rejected candidates before [`ControllerError::NoValidTrajectory`].
    pub const DEFAULT_MAX_ATTEMPTS: usize = 100_000;

    /// A sampler of `duration`-second, `steps`-step quintics in `joint_box`, checked by `check`.
    pub fn new(
        check: WorkspaceCheck,
        joint_box: JointBox,
        duration: f64,
        steps: usize,
    ) -> Result<TrajectorySampler, ControllerError> {
        let nq = check.model.nq();
        for (what, len) in [
            ("joint_box.lower", joint_box.lower.len()),
            ("joint_box.upper", joint_box.upper.len()),
        ] {
            if len != nq {
                return Err(ControllerError::SizeMismatch {
                    what,
                    expected: nq,
                    got: len,
                });
            }
        }
        for (lo, hi) in joint_box.lower.iter().zip(&joint_box.upper) {
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(ControllerError::InvalidParameter {
                    what: "joint_box",
                    value: *lo,
                    reason: "each lower bound must be finite and below its upper bound",
                });
            }
        }
        // validates duration and steps once
        Quintic::new(&joint_box.lower, &joint_box.upper, duration, steps)?;
        Ok(TrajectorySampler {
            check,
            joint_box,
            duration,
            steps,
            max_attempts: Self::DEFAULT_MAX_ATTEMPTS,
        })
    }

    /// The paper's set-up on `model`: default box and margins, 5 s, 1540 steps.
    pub fn paper(model: &Model) -> Result<TrajectorySampler, ControllerError> {
        TrajectorySampler::new(
            WorkspaceCheck::new(model, WorkspaceMargins::default())?,
            JointBox::default(),
            PAPER_DURATION,
            PAPER_STEPS,
        )
    }

    /// The checker (for re-checking or measuring a path).
    pub fn check_mut(&mut self) -> &mut WorkspaceCheck {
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

/// `a·(1 − p) + b·p`, exact at both ends (`p = 0` gives `a`, `p = 1` gives `b`).
fn lerp(a: f64, b: f64, p: f64) -> f64 {
    a * (1.0 - p) + b * p
}

fn check_finite(what: &'static str, v: &[f64]) -> Result<(), ControllerError> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(index) => Err(ControllerError::NonFinite { what, index }),
        None => Ok(()),
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    fn example() -> Quintic {
        Quintic::new(&[0.1, -1.0, 2.0], &[1.3, 0.5, -0.7], 5.0, 1540).unwrap()
    }

    #[test]
    fn boundary_conditions_hold() {
        let path = example();
        let (mut q, mut qd, mut qdd) = ([0.0; 3], [0.0; 3], [0.0; 3]);
        path.sample(0.0, &mut q, &mut qd, &mut qdd).unwrap();
        for j in 0..3 {
            assert!((q[j] - path.start()[j]).abs() < 1e-15);
            assert!(qd[j].abs() < 1e-15 && qdd[j].abs() < 1e-15);
        }
        // evaluate the polynomial branch just inside both ends: velocity and acceleration
        // vanish like t² and t respectively
        let eps = 1e-7;
        path.sample(eps, &mut q, &mut qd, &mut qdd).unwrap();
        for j in 0..3 {
            assert!(qd[j].abs() < 1e-12 && qdd[j].abs() < 1e-6);
        }
        path.sample(path.duration() - eps, &mut q, &mut qd, &mut qdd)
            .unwrap();
        for j in 0..3 {
            assert!((q[j] - path.target()[j]).abs() < 1e-12);
            assert!(qd[j].abs() < 1e-12 && qdd[j].abs() < 1e-6);
        }
        path.sample(path.duration(), &mut q, &mut qd, &mut qdd)
            .unwrap();
        assert_eq!(q.as_slice(), path.target());
    }

    #[test]
    fn derivatives_match_central_differences() {
        let path = example();
        let h = 1e-5;
        let (mut q, mut qd, mut qdd) = ([0.0; 3], [0.0; 3], [0.0; 3]);
        let (mut qm, mut qdm, mut qddm) = ([0.0; 3], [0.0; 3], [0.0; 3]);
        let (mut qp, mut qdp, mut qddp) = ([0.0; 3], [0.0; 3], [0.0; 3]);
        for i in 1..50 {
            let t = path.duration() * i as f64 / 50.0;
            path.sample(t, &mut q, &mut qd, &mut qdd).unwrap();
            path.sample(t - h, &mut qm, &mut qdm, &mut qddm).unwrap();
            path.sample(t + h, &mut qp, &mut qdp, &mut qddp).unwrap();
            for j in 0..3 {
                let fd_qd = (qp[j] - qm[j]) / (2.0 * h);
                let fd_qdd = (qdp[j] - qdm[j]) / (2.0 * h);
                assert!((fd_qd - qd[j]).abs() < 1e-8, "qd at t = {t}");
                assert!((fd_qdd - qdd[j]).abs() < 1e-8, "qdd at t = {t}");
            }
        }
    }

    #[test]
    fn closed_form_peaks_match_dense_sampling() {
        let path = example();
        let (mut q, mut qd, mut qdd) = ([0.0; 3], [0.0; 3], [0.0; 3]);
        let (mut vmax, mut amax) = ([0.0f64; 3], [0.0f64; 3]);
        for i in 0..=100_000 {
            path.sample(
                path.duration() * i as f64 / 100_000.0,
                &mut q,
                &mut qd,
                &mut qdd,
            )
            .unwrap();
            for j in 0..3 {
                vmax[j] = vmax[j].max(qd[j].abs());
                amax[j] = amax[j].max(qdd[j].abs());
            }
        }
        for j in 0..3 {
            assert!((vmax[j] - path.peak_speed(j)).abs() < 1e-9 * path.peak_speed(j).max(1.0));
            assert!((amax[j] - path.peak_acceleration(j)).abs() < 1e-6);
            assert!(amax[j] <= path.peak_acceleration(j) + 1e-12);
        }
    }

    #[test]
    fn rejects_bad_arguments() {
        assert!(Quintic::new(&[0.0], &[0.0, 1.0], 5.0, 10).is_err());
        assert!(Quintic::new(&[0.0], &[1.0], 0.0, 10).is_err());
        assert!(Quintic::new(&[0.0], &[1.0], 5.0, 0).is_err());
        assert!(Quintic::new(&[f64::NAN], &[1.0], 5.0, 10).is_err());
        let path = example();
        let mut short = [0.0; 2];
        let mut ok = [0.0; 3];
        assert!(
            path.sample(1.0, &mut short, &mut ok.clone(), &mut ok)
                .is_err()
        );
    }
}
