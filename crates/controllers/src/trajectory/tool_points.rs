//! The paper's trajectories read as tool points (§IV-B: "move the robot from one random point
//! in the workspace to another random point", "away from singularities", "we do not take the
//! orientation of the end-effector into account"): start and target tool points drawn
//! uniformly in a shell of the workspace ([`ToolShell`]), each solved by position-only inverse
//! kinematics ([`PositionIk`]) from one home posture, joined by the joint-space quintic
//! ([`ToolPointSampler`]).

use dynamics::{Model, check_vector};
use nalgebra::Vector3;
use rand::Rng;

use super::{
    IkSettings, JointBox, PAPER_DURATION, PAPER_STEPS, PathCheck, PositionIk, Quintic,
    TrajectorySampler, WorkspaceCheck, WorkspaceMargins,
};
use crate::error::ControllerError;

/// The region of the workspace tool points are drawn from, metres.
///
/// About the shoulder `s` (the origin of joint 2 at the home posture), with the base axis the
/// vertical through `s` and, for a tool point `p`, `ρ = |p − s|`, `h = p_z − s_z` and `r` the
/// distance of `p` from the base axis, the shell is
///
/// `min_radius ≤ ρ ≤ max_radius`, `min_height ≤ h ≤ max_height`, `r ≥ min_axis_distance`:
///
/// a spherical shell cut to a slab of heights, with a cylinder about the base axis taken out,
/// the paper's "threshold distance from the boundaries of the actual workspace". The defaults
/// are the UR5's, chosen against the margins of its [`WorkspaceCheck`] with the wrist anywhere
/// (its centre is 0.0823 m from the tool origin):
/// - outer radius 0.7 m: the 0.85 m reach less 0.15 m, inside the check's 0.75 m; the check's
///   elbow margin `|sin q3| ≥ 0.2` binds only with wrist 1 0.81 m from the shoulder, the arm
///   stretched;
/// - inner radius 0.35 m: inside it the forearm folds back onto the upper arm;
/// - lowest point 0.1 m above the shoulder (0.19 m above the table): the wrist centre, at most
///   0.0823 m lower, stays above the check's 0.1 m;
/// - 0.25 m from the base axis: the wrist centre stays at least 0.17 m from it, so at least
///   0.12 m from the plane of joint axes 1 and 2 where the shoulder singularity lies (the UR's
///   0.109 m shoulder offset runs along that plane);
/// - ceiling 0.6 m above the shoulder: below the top of the reach, where the arm stands up
///   straight.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ToolShell {
    /// Smallest distance of the tool point from the shoulder.
    pub min_radius: f64,
    /// Largest distance of the tool point from the shoulder: the reach less a margin.
    pub max_radius: f64,
    /// Lowest height of the tool point above the shoulder (negative: below it).
    pub min_height: f64,
    /// Highest height of the tool point above the shoulder.
    pub max_height: f64,
    /// Smallest distance of the tool point from the base axis (the vertical through the
    /// shoulder).
    pub min_axis_distance: f64,
}

impl Default for ToolShell {
    /// The UR5's shell (see the type's docs).
    fn default() -> ToolShell {
        ToolShell {
            min_radius: 0.35,
            max_radius: 0.7,
            min_height: 0.1,
            max_height: 0.6,
            min_axis_distance: 0.25,
        }
    }
}

impl ToolShell {
    /// Checks the bounds: finite, `0 ≤ min_radius < max_radius`, `min_height < max_height`,
    /// `min_axis_distance ≥ 0`, and some point of the shell off the base axis' cylinder
    /// ([`ControllerError::InvalidParameter`] naming the field otherwise).
    pub fn validate(&self) -> Result<(), ControllerError> {
        let invalid = |what: &'static str, value: f64, reason: &'static str| {
            Err(ControllerError::InvalidParameter {
                what,
                value,
                reason,
            })
        };
        for (what, value) in [
            ("shell.min_radius", self.min_radius),
            ("shell.max_radius", self.max_radius),
            ("shell.min_height", self.min_height),
            ("shell.max_height", self.max_height),
            ("shell.min_axis_distance", self.min_axis_distance),
        ] {
            if !value.is_finite() {
                return invalid(what, value, "must be finite");
            }
        }
        if !(0.0..self.max_radius).contains(&self.min_radius) {
            return invalid("shell.min_radius", self.min_radius, "in [0, max_radius)");
        }
        if self.min_height >= self.max_height {
            return invalid("shell.min_height", self.min_height, "below max_height");
        }
        if self.min_axis_distance < 0.0 {
            return invalid("shell.min_axis_distance", self.min_axis_distance, ">= 0");
        }
        // the lowest |h| in the slab, where the sphere leaves the most room off the axis
        let h = if self.min_height <= 0.0 && self.max_height >= 0.0 {
            0.0
        } else {
            self.min_height.abs().min(self.max_height.abs())
        };
        if self.min_axis_distance.hypot(h) >= self.max_radius {
            return invalid(
                "shell.min_axis_distance",
                self.min_axis_distance,
                "the shell is empty: no point of its heights within max_radius is this far \
                 from the base axis",
            );
        }
        Ok(())
    }

    /// Whether `offset` (a point less the shoulder, m) lies in the shell.
    pub fn contains(&self, offset: &Vector3<f64>) -> bool {
        let radius = offset.norm();
        radius >= self.min_radius
            && radius <= self.max_radius
            && offset.z >= self.min_height
            && offset.z <= self.max_height
            && offset.x.hypot(offset.y) >= self.min_axis_distance
    }
}

/// The tool-point trajectories' settings: the home posture, the shell and the solver.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ToolPointSettings {
    /// The posture inverse kinematics starts from and the held joints keep (rad or m), length
    /// `nq`, inside the joint box. The default is the UR5's elbow-up posture with the tool
    /// pointing down, 0.56 m from the shoulder, 0.23 m above it, and the wrist 2 at `−π/2`,
    /// 1.57 rad from its singularity.
    pub home: Vec<f64>,
    /// Where the tool points are drawn.
    pub shell: ToolShell,
    /// The inverse kinematics.
    pub ik: IkSettings,
}

impl Default for ToolPointSettings {
    fn default() -> ToolPointSettings {
        ToolPointSettings {
            home: vec![0.0, -1.5, 1.8, -1.9, -std::f64::consts::FRAC_PI_2, 0.0],
            shell: ToolShell::default(),
            ik: IkSettings::default(),
        }
    }
}

/// A sampled tool-point trajectory: the quintic and the two points its ends were solved for.
#[derive(Debug, Clone, PartialEq)]
pub struct ToolPointPath {
    /// The joint-space quintic from the start's solution to the target's.
    pub path: Quintic,
    /// The drawn start point in the world (m); the tool origin at `path.start()` lies within
    /// the solver's tolerance of it.
    pub start_point: Vector3<f64>,
    /// The drawn target point in the world (m).
    pub target_point: Vector3<f64>,
}

/// A drawn point (world, m) and the configuration solved for it.
struct Endpoint {
    point: Vector3<f64>,
    q: Vec<f64>,
}

/// Draws quintics between inverse-kinematics solutions of random tool points in a
/// [`ToolShell`] whose whole path passes a [`PathCheck`].
///
/// # One endpoint
/// A point is drawn uniformly in the box `[−max_radius, max_radius]² × [min_height,
/// min(max_height, max_radius)]` about the shoulder and kept if it lies in the shell (rejection
/// sampling: uniform in the shell's volume). Inverse kinematics starts from the home posture
/// turned about joint 1 to face the point (joint 1 turns the arm about the base axis on every
/// shipped arm): damped steps from one fixed posture reach a point behind the arm by folding
/// it over its top rather than by turning its base. The held joints keep their home angle.
///
/// # What is redrawn
/// Every failure draws again from the same generator, so a seed gives one trajectory: a point
/// outside the shell; a solve that does not converge within its iterations (a point out of
/// reach); a solution outside the joint box (the box the joint-space sampler draws from, which
/// keeps the UR5's upper arm above the horizontal; the box is convex, so the quintic between
/// two solutions in it stays in it) or failing the check's configuration test; and a quintic
/// failing the path check, which draws both points again. A shell whose outer radius is past
/// the arm's chain length from the shoulder, a bound on its reach, is refused when the sampler
/// is built.
#[derive(Debug, Clone)]
pub struct ToolPointSampler<C: PathCheck = WorkspaceCheck> {
    check: C,
    ik: PositionIk,
    joint_box: JointBox,
    settings: ToolPointSettings,
    duration: f64,
    steps: usize,
    max_attempts: usize,
    /// The origin of joint 2 at the home posture (world, m).
    shoulder: Vector3<f64>,
    /// The azimuth of the tool origin at the home posture about the base axis (rad).
    home_azimuth: f64,
}

impl<C: PathCheck> ToolPointSampler<C> {
    /// Default cap on rejected candidates (points and paths) before
    /// [`ControllerError::NoValidTrajectory`].
    pub const DEFAULT_MAX_ATTEMPTS: usize = TrajectorySampler::<C>::DEFAULT_MAX_ATTEMPTS;

    /// A sampler of `duration`-second, `steps`-step quintics between tool points of
    /// `settings`' shell, their solutions inside `joint_box`, checked by `check`; no joint held.
    /// Refuses a home posture of the wrong length or outside the box, invalid settings, an arm
    /// of fewer than two joints and a shell beyond the arm's chain length.
    pub fn new(
        check: C,
        joint_box: JointBox,
        settings: ToolPointSettings,
        duration: f64,
        steps: usize,
    ) -> Result<ToolPointSampler<C>, ControllerError> {
        let model = check.model();
        let nq = model.nq();
        if nq < 2 {
            return Err(ControllerError::InvalidParameter {
                what: "nq",
                value: nq as f64,
                reason: "tool points need a shoulder: at least 2 joints",
            });
        }
        joint_box.check(nq)?;
        check_vector("home", &settings.home, nq)?;
        let outside =
            |(j, q): (usize, &f64)| !(joint_box.lower[j]..=joint_box.upper[j]).contains(q);
        if let Some((_, &value)) = settings.home.iter().enumerate().find(|&jq| outside(jq)) {
            return Err(ControllerError::InvalidParameter {
                what: "home",
                value,
                reason: "each joint inside the joint box",
            });
        }
        settings.shell.validate()?;
        if settings.shell.max_radius >= chain_length_from_shoulder(model) {
            return Err(ControllerError::InvalidParameter {
                what: "shell.max_radius",
                value: settings.shell.max_radius,
                reason: "below the arm's chain length from the shoulder, a bound on its reach",
            });
        }
        // validates duration and steps once
        Quintic::new(&settings.home, &settings.home, duration, steps)?;
        let ik = PositionIk::new(model, settings.ik.clone(), &[])?;
        // the shoulder and the home tool point's azimuth about the base axis
        let mut data = dynamics::Data::new(model);
        dynamics::forward_kinematics(model, &mut data, &settings.home)?;
        let shoulder = data.world_from_body[1].translation.vector;
        let home_offset = data.world_from_tool.translation.vector - shoulder;
        Ok(ToolPointSampler {
            check,
            ik,
            joint_box,
            settings,
            duration,
            steps,
            max_attempts: Self::DEFAULT_MAX_ATTEMPTS,
            shoulder,
            home_azimuth: home_offset.y.atan2(home_offset.x),
        })
    }

    /// The same sampler with the joints `hold_joints` held at their home angle: the paper's
    /// training data hold wrist 3 ("the acceleration values of sixth joints ... were mostly
    /// zero", §IV-C).
    pub fn holding(
        mut self,
        hold_joints: &[usize],
    ) -> Result<ToolPointSampler<C>, ControllerError> {
        self.ik = PositionIk::new(self.check.model(), self.settings.ik.clone(), hold_joints)?;
        Ok(self)
    }

    /// The settings in use.
    pub fn settings(&self) -> &ToolPointSettings {
        &self.settings
    }

    /// The shell's centre, the origin of joint 2 at the home posture (world, m).
    pub fn shoulder(&self) -> Vector3<f64> {
        self.shoulder
    }

    /// The checker (for re-checking or measuring a path).
    pub fn check_mut(&mut self) -> &mut C {
        &mut self.check
    }

    /// The solver (its settings, or a solve from any start).
    pub fn ik_mut(&mut self) -> &mut PositionIk {
        &mut self.ik
    }

    /// Draws start and target points until the quintic between their solutions passes the
    /// check.
    pub fn sample(&mut self, rng: &mut impl Rng) -> Result<Quintic, ControllerError> {
        Ok(self.sample_path(rng)?.path)
    }

    /// [`ToolPointSampler::sample`] with the two points the path's ends were solved for.
    pub fn sample_path(&mut self, rng: &mut impl Rng) -> Result<ToolPointPath, ControllerError> {
        let mut attempts = 0;
        while attempts < self.max_attempts {
            attempts += 1;
            let Some(start) = self.endpoint(rng)? else {
                continue;
            };
            let Some(target) = self.endpoint(rng)? else {
                continue;
            };
            let path = Quintic::new(&start.q, &target.q, self.duration, self.steps)?;
            if self.check.path_ok(&path)? {
                return Ok(ToolPointPath {
                    path,
                    start_point: start.point,
                    target_point: target.point,
                });
            }
        }
        Err(ControllerError::NoValidTrajectory {
            attempts: self.max_attempts,
        })
    }

    /// A point drawn uniformly in the box about the shoulder ([`ToolPointSampler`]), whether or not it
    /// lies in the shell (world, m).
    pub fn draw_point(&self, rng: &mut impl Rng) -> Vector3<f64> {
        let shell = &self.settings.shell;
        let r = shell.max_radius;
        let top = shell.max_height.min(r);
        let offset = Vector3::new(
            rng.random_range(-r..r),
            rng.random_range(-r..r),
            rng.random_range(shell.min_height..top),
        );
        self.shoulder + offset
    }

    /// The configuration the sampler gives `point` (world, m): solved from the home posture
    /// turned to face it, inside the joint box and passing the check's configuration test; `None`
    /// where it gives none (the point is redrawn). Points outside the shell are solved too.
    pub fn solve(&mut self, point: &Vector3<f64>) -> Result<Option<Vec<f64>>, ControllerError> {
        let offset = point - self.shoulder;
        let mut q_start = self.settings.home.clone();
        if self.ik_moves(0) {
            let turn = offset.y.atan2(offset.x) - self.home_azimuth;
            // the shorter way round: the turn in [−π, π]
            q_start[0] += turn.sin().atan2(turn.cos());
        }
        let Some(solution) = self.ik.solve(&q_start, point)? else {
            return Ok(None);
        };
        let q = solution.q;
        if self.joint_box.contains(&q) && self.check.configuration_ok(&q)? {
            Ok(Some(q))
        } else {
            Ok(None)
        }
    }

    /// One endpoint: a drawn point in the shell and its configuration, or `None` (one rejected
    /// candidate).
    fn endpoint(&mut self, rng: &mut impl Rng) -> Result<Option<Endpoint>, ControllerError> {
        let point = self.draw_point(rng);
        if !self.settings.shell.contains(&(point - self.shoulder)) {
            return Ok(None);
        }
        Ok(self.solve(&point)?.map(|q| Endpoint { point, q }))
    }

    /// Whether the solver moves joint `j` (it is not held).
    fn ik_moves(&self, j: usize) -> bool {
        self.ik.free_joints().contains(&j)
    }
}

impl ToolPointSampler {
    /// The paper's set-up on the UR5 `model`: the default box, margins and settings, 5 s,
    /// 1540 steps, no joint held.
    pub fn paper(model: &Model) -> Result<ToolPointSampler, ControllerError> {
        ToolPointSampler::new(
            WorkspaceCheck::new(model, WorkspaceMargins::default())?,
            JointBox::default(),
            ToolPointSettings::default(),
            PAPER_DURATION,
            PAPER_STEPS,
        )
    }
}

/// The length of the kinematic chain from the origin of joint 2 to the tool origin (m): the
/// sum of each joint origin's distance from the previous one's and the tool's from the last,
/// each fixed by the arm's geometry for a revolute joint (a prismatic joint adds its longest
/// travel). No point farther than this from the shoulder is reachable.
fn chain_length_from_shoulder(model: &Model) -> f64 {
    let bodies = model.bodies();
    let tool = model.tool();
    let mut length = tool.body_from_frame.translation.vector.norm();
    let mut body = Some(tool.body);
    while let Some(b) = body.filter(|&b| b > 1) {
        let joint = &bodies[b];
        length += joint.parent_from_joint.translation.vector.norm();
        if joint.kind == dynamics::JointKind::Prismatic {
            length += joint.limits.lower.abs().max(joint.limits.upper.abs());
        }
        body = joint.parent;
    }
    length
}
