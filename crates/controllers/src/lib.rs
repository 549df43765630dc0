//! The trajectories and controllers of the paper "Combined Online and Offline Inverse Dynamics
//! Learning for a Robot Manipulator", and the model-based controllers it is compared with.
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
//! - the data collection's torques (paper §IV-B): [`Feedforward`], the nominal inverse
//!   dynamics alone, and [`Dithered`], a controller's torque plus a seeded dither
//!   ([`standard_normal`] draws).
//!
//! The experiment around them (Table II's cases, the Table III metrics and statistics, the
//! seeds of every run) is the harness crate's (`idlearn-harness`).
//!
//! Controllers never see the plant: the harness crate (`idlearn-harness`) closes the loop
//! through the [`Controller`] trait. Notation is the `dynamics` crate's: `q, qd, qdd, tau` are
//! joint positions, velocities, accelerations and torques (length `nq`), SI units and radians;
//! a `_d` suffix marks the desired trajectory, `_ref` the reference acceleration a controller
//! asks for, `_a`/`measured` the plant's finite-difference acceleration.

pub mod adaptive;
pub mod backstepping;
mod controller;
mod dithered;
mod error;
mod feedforward;
pub mod learned;
pub mod observer;
mod outer_loop;
pub mod pid;
mod standard_normal;
pub mod trajectory;

pub use adaptive::{AdaptationGains, SlotineLi};
pub use backstepping::{Backstepping, BacksteppingGains};
pub use controller::{Controller, Reference, Telemetry};
pub use dithered::Dithered;
pub use error::ControllerError;
pub use feedforward::Feedforward;
pub use learned::{
    AccelerationSignal, LearnedConfig, LearnedController, OffsetScale, OnlineBatch, OnlineMode,
    OnlineOptimizer,
};
pub use observer::MomentumObserver;
pub use pid::ComputedTorquePid;
pub use standard_normal::standard_normal;
pub use trajectory::{
    IkSettings, JointBox, LimitsCheck, PathCheck, PathLimits, PositionIk, Quintic, Rejection,
    ToolPointSampler, ToolPointSettings, ToolShell, TrajectorySampler, WorkspaceCheck,
    WorkspaceMargins,
};
