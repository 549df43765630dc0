//! Trajectories, controllers, test cases and tracking metrics of the paper
//! "Combined Online and Offline Inverse Dynamics Learning for a Robot Manipulator".
//!
//! - [`trajectory`]: joint-space quintics between random, singularity-free start and target
//!   configurations (paper §IV-B);
//! - [`backstepping`]: the baseline, paper eq. 14, on a nominal [`dynamics::Model`];
//! - beyond the paper, model-based answers to the same disturbances: [`pid`] (computed torque
//!   with integral action), [`adaptive`] (Slotine–Li, estimating the payload and the friction)
//!   and [`observer`] (computed torque with a generalised-momentum disturbance observer);
//! - [`learned`]: the learned inverse-dynamics controller, paper eqs. 7–13: a bank of MLPs
//!   trained offline, updated online by SGD on a sliding window (eq. 8), plus the offset `w`
//!   driven by the acceleration error (eq. 12);
//! - [`cases`]: the operating conditions of Table II, read from `assets/cases/*.toml`;
//! - [`metrics`]: the Table III error and its statistics;
//! - [`statistics`]: the confidence interval of a mean and the Wilcoxon signed-rank test;
//! - [`seed`]: per-run seeds derived from a master seed, so results do not depend on run order.
//!
//! Controllers never see the plant: the harness crate (`idlearn-harness`) closes the loop
//! through the [`Controller`] trait. Notation is the `dynamics` crate's: `q, qd, qdd, tau` are
//! joint positions, velocities, accelerations and torques (length `nq`), SI units and radians;
//! a `_d` suffix marks the desired trajectory, `_ref` the reference acceleration a controller
//! asks for, `_a`/`measured` the plant's finite-difference acceleration.

pub mod adaptive;
pub mod backstepping;
pub mod cases;
mod controller;
mod error;
mod joint_values;
pub mod learned;
pub mod metrics;
pub mod observer;
mod outer_loop;
pub mod pid;
pub mod seed;
pub mod statistics;
pub mod trajectory;

pub use adaptive::{AdaptationGains, SlotineLi};
pub use backstepping::{Backstepping, BacksteppingGains};
pub use cases::{Case, NOMINAL_PAYLOAD_MASS, PayloadEvent, PayloadSpec};
pub use controller::{Controller, Reference, Telemetry};
pub use error::ControllerError;
pub use joint_values::JointValues;
pub use learned::{AccelerationSignal, LearnedConfig, LearnedController, OffsetScale, OnlineMode};
pub use metrics::{Summary, TrackingAccumulator, TrackingMetrics, improvement_percent};
pub use observer::MomentumObserver;
pub use pid::ComputedTorquePid;
pub use trajectory::{
    IkSettings, JointBox, LimitsCheck, PathCheck, PathLimits, PositionIk, Quintic, Rejection,
    ToolPointSampler, ToolPointSettings, ToolShell, TrajectorySampler, WorkspaceCheck,
    WorkspaceMargins,
};
