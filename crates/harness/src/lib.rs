//! The experiment of "Combined Online and Offline Inverse Dynamics Learning for a Robot
//! Manipulator" as a library: the one place that sees both the plant ([`sim`]) and the
//! controllers ([`controllers`]), and that both front ends, the `idlearn` binary and the Python
//! bindings, call.
//!
//! - [`Assets`], [`RobotSpec`] and [`CaseSpec`]: where the robots (a robot file each,
//!   [`RobotFile`]), the cases and the shipped weights come from, and how they are named;
//!   [`Robot`] fits a case to its arm and gives its [`RunOptions`];
//! - [`ControllerKind`] (the built-ins) and [`ControllerId`] (a built-in or a controller you
//!   bring, [`CustomController`]: a [`ControllerFactory`] given a [`ControllerContext`]),
//!   [`ControllerParams`] (each described by a [`Parameter`], which the
//!   command line makes a flag of), [`RunOptions`]: which controller, with which parameters;
//! - [`Setup`]: the robot, the cases and the weights loaded from the assets, with the
//!   [`Harness`] over them; use it first, and for a run by case with its MCAP log ([`mcap_log`]);
//! - [`Harness`]: the closed loop on one model (and bank), a whole trajectory a call with its
//!   record ([`RunRecord`], [`StepLog`]); use [`Setup::harness`]'s, or one on a model of yours;
//! - [`Preset`]: a whole recipe under one name (cases, weights, held joints, parameters), e.g.
//!   the paper's own;
//! - [`Realism`]: the arm as it is built and sensed (a plant that is not the model, sensors,
//!   drives), a profile file each, in [`RunOptions::realism`];
//! - [`Episode`]: one trajectory that a loop of your own steps, a control step a call; use it
//!   when the torques come from outside the harness (the Gymnasium environment);
//! - [`mod@bench`]: the Table III benchmark plan, its parallel run and its [`bench::Report`];
//! - [`calibrate`]: the procedure that fixes the paper's unstated gains and friction;
//! - [`Harness::collect`] and [`Dataset`]: the paper's data collection for offline training;
//! - [`output`]: result files written atomically.
//!
//! ```no_run
//! use harness::{Assets, CaseSpec, ControllerKind, ControllerParams, RobotSpec, Setup};
//! # fn main() -> Result<(), harness::HarnessError> {
//! let assets = Assets::locate(None)?;
//! let robot = assets.robot(&RobotSpec::parse("ur10"))?;
//! let options = robot.run_options(ControllerParams::default());
//! let setup = Setup::new(assets, robot, options, &[ControllerKind::Learned], None)?;
//! let case = setup.case(&CaseSpec::Number(2))?;
//! let run = setup.harness().run_trajectory(&case, ControllerKind::Learned, 7, 0, false)?;
//! println!("RMS tool error {:.2e} m", run.metrics.rms_tool_error);
//! # Ok(()) }
//! ```

mod assets;
pub mod bench;
pub mod calibrate;
mod case_spec;
mod closed_loop;
mod collect;
mod custom;
mod dataset;
mod episode;
mod error;
mod kind;
pub mod mcap_log;
mod normal;
mod options;
pub mod output;
mod params;
mod path_test;
mod preset;
pub mod realism;
mod record;
mod robot;
mod setup;

pub use assets::{Assets, repository_assets_dir};
pub use case_spec::{CaseSpec, NamedCase, case_id};
pub use closed_loop::{Harness, StoppedRun};
pub use collect::{CollectFeedback, CollectOptions};
pub use custom::{ControllerContext, ControllerFactory, CustomController};
pub use dataset::Dataset;
pub use episode::{Episode, Measured};
pub use error::HarnessError;
pub use kind::{ControllerId, ControllerKind};
pub use options::RunOptions;
pub use params::{ControllerParams, Parameter};
pub use path_test::{AnyCheck, PathTest};
pub use preset::Preset;
pub use realism::Realism;
pub use record::{MeasuredLog, PayloadTracking, RunRecord, StepLog};
pub use robot::{
    CollectSettings, DEFAULT_ROBOT, Robot, RobotFile, RobotSpec, TrajectorySettings, WeightsFile,
};
pub use setup::{LogTo, LoggedRun, Setup};
