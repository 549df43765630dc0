//! Point-to-point joint trajectories (quintic polynomials) and the random, singularity-free
//! start/target samplers of the paper's data generation and test runs (paper §IV-B). Two
//! families share the quintic and the path checks ([`PathCheck`]):
//! - joint-space points ([`TrajectorySampler`], below);
//! - tool points in a workspace shell, each solved by position-only inverse kinematics from a
//!   home posture ([`ToolPointSampler`], the paper's "from one random point in the workspace to
//!   another"; [`ToolShell`] and [`PositionIk`] give the shell and the solver).
//!
//! # Joint-space points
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

mod check;
mod ik;
mod limits_check;
mod quintic;
mod sampler;
mod tool_points;
mod workspace;

pub use check::PathCheck;
pub use ik::{IkSettings, IkSolution, PositionIk};
pub use limits_check::{LimitsCheck, PathLimits, Rejection};
pub use quintic::Quintic;
pub use sampler::{JointBox, TrajectorySampler};
pub use tool_points::{ToolPointPath, ToolPointSampler, ToolPointSettings, ToolShell};
pub use workspace::{WorkspaceCheck, WorkspaceMargins, WorkspaceMeasures};

/// The paper's trajectory duration (s), §IV-D.
pub const PAPER_DURATION: f64 = 5.0;
/// The paper's number of control steps per trajectory, §IV-D.
pub const PAPER_STEPS: usize = 1540;
