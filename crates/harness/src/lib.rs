//! The experiment of "Combined Online and Offline Inverse Dynamics Learning for a Robot
//! Manipulator" as a library: the one place that sees both the plant ([`sim`]) and the
//! controllers ([`controllers`]), and that both front ends, the `idlearn` binary and the Python
//! bindings, call. Its folders are its layers:
//!
//! - [`recipe`]: files and arguments → one [`RunRequest`] → a [`Testbed`]. The request layers
//!   the robot file ([`RobotFile`]), a [`Preset`], a realism profile ([`Realism`]), a parameter
//!   file and a front end's explicit values ([`ControllerParams`], each described by a
//!   [`Parameter`] that the command line makes a flag of), validates them once, and resolves
//!   the cases ([`CaseSpec`] → [`NamedCase`], [`Case`]), the controllers ([`ControllerKind`],
//!   [`ControllerId`]), the weights and the plant; the front ends only translate their
//!   arguments into it;
//! - [`closed_loop`]: the loop itself, [`ClosedLoop`] (a whole trajectory a call, with its
//!   record: [`RunRecord`], [`StepLog`]) and [`Episode`] (one trajectory that a loop of your own
//!   steps, a control step a call), controllers you bring ([`CustomController`]: a
//!   [`ControllerFactory`] given a [`ControllerContext`]), the supervisor around any of them
//!   ([`SupervisorSettings`]: bounds, a model-based fallback, the return) and the Table III
//!   metrics;
//! - [`plant`]: the plant door: the Rapier plant by default, or an engine you bring
//!   ([`CustomPlant`]), built for each run under the case and the profile's plant effects;
//! - [`realism`]: what the controllers read and what the drives apply on a realistic arm;
//! - [`mod@bench`]: the Table III benchmark plan, its parallel run and its [`bench::Report`];
//! - [`procedures`]: the paper's data collection ([`CollectOptions`], [`Dataset`]) and the
//!   calibration that fixes its unstated gains and friction;
//! - [`mcap_log`]: a run's MCAP log; [`output`]: result files written atomically; [`seed`]: the
//!   random streams every run derives from its coordinates.
//!
//! ```no_run
//! use harness::{CaseSpec, ControllerKind, RobotSpec, RunRequest};
//! # fn main() -> Result<(), harness::HarnessError> {
//! let request = RunRequest {
//!     robot: Some(RobotSpec::parse("ur10")),
//!     cases: Some(vec![CaseSpec::Number(2)]),
//!     ..RunRequest::default()
//! };
//! let testbed = request.resolve(&[ControllerKind::Learned])?;
//! let case = &testbed.cases()[0];
//! let run = testbed.closed_loop().run_trajectory(case, ControllerKind::Learned, 7, 0, false)?;
//! println!("RMS tool error {:.2e} m", run.metrics.rms_tool_error);
//! # Ok(()) }
//! ```

pub mod bench;
pub mod closed_loop;
mod error;
pub mod mcap_log;
pub mod output;
pub mod plant;
pub mod procedures;
pub mod realism;
pub mod recipe;
pub mod seed;

pub use closed_loop::custom_controller::{ControllerContext, ControllerFactory, CustomController};
pub use closed_loop::episode::{Episode, Measured};
pub use closed_loop::metrics::{TrackingAccumulator, TrackingMetrics};
pub use closed_loop::record::{MeasuredLog, PayloadTracking, RunRecord, StepLog};
pub use closed_loop::supervisor::{
    Bound, Bounds, Supervision, SupervisorRequest, SupervisorSettings, SupervisorStep,
};
pub use closed_loop::{ClosedLoop, StoppedRun};
pub use error::{CaseError, HarnessError};
pub use plant::{CustomPlant, PlantChoice, PlantContext, PlantFactory, TorquePlant};
pub use procedures::collect::{CollectFeedback, CollectOptions, CollectRequest};
pub use procedures::dataset::Dataset;
pub use realism::Realism;
pub use recipe::assets::{Assets, repository_assets_dir};
pub use recipe::case::{Case, NOMINAL_PAYLOAD_MASS, PayloadEvent, PayloadSpec};
pub use recipe::case_spec::{CaseSpec, NamedCase, case_id};
pub use recipe::controller_id::{ControllerId, ControllerKind};
pub use recipe::joint_values::JointValues;
pub use recipe::param_set::{ParamSet, parameters_read_by};
pub use recipe::params::{ControllerParams, Parameter};
pub use recipe::path_check::{AnyCheck, PathTest};
pub use recipe::preset::Preset;
pub use recipe::request::RunRequest;
pub use recipe::robot::{
    CollectSettings, DEFAULT_ROBOT, Robot, RobotFile, RobotSpec, TrajectoryFamily,
    TrajectorySettings, WeightsFile,
};
pub use recipe::run_options::RunOptions;
pub use recipe::testbed::{LogTo, LoggedRun, Testbed};
