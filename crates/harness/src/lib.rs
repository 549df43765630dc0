//! The experiment of "Combined Online and Offline Inverse Dynamics Learning for a Robot
//! Manipulator" as a library: the one place that sees both the plant ([`sim`]) and the
//! controllers ([`controllers`]), and that both front ends, the `idlearn` binary and the Python
//! bindings, call.
//!
//! - [`Assets`] and [`CaseSpec`]: where the robot, the cases and the shipped weights come from,
//!   and how a case is named;
//! - [`ControllerKind`], [`ControllerParams`], [`RunOptions`]: which controller, with which
//!   parameters;
//! - [`Episode`] and [`Harness`]: the closed loop, one control step or one whole trajectory at a
//!   time, with its per-step record ([`RunRecord`], [`StepLog`]);
//! - [`Setup`]: the robot, harness and weights a front end builds first, and single runs with
//!   their MCAP log ([`mcap_log`]);
//! - [`mod@bench`]: the Table III benchmark plan, its parallel run and its [`bench::Report`];
//! - [`calibrate`]: the procedure that fixes the paper's unstated gains and friction;
//! - [`Harness::collect`] and [`Dataset`]: the paper's data collection for offline training;
//! - [`output`]: result files written atomically.
//!
//! ```no_run
//! use harness::{Assets, CaseSpec, ControllerKind, RunOptions, Setup};
//! # fn main() -> Result<(), harness::HarnessError> {
//! let assets = Assets::locate(None)?;
//! let case = assets.case(&CaseSpec::Number(2))?;
//! let setup = Setup::new(assets, RunOptions::default(), &[ControllerKind::Learned], None)?;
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
mod dataset;
mod episode;
mod error;
mod kind;
pub mod mcap_log;
mod options;
pub mod output;
mod params;
mod record;
mod setup;

pub use assets::{Assets, Robot, TOOL_FRAME, WeightsFile, repository_assets_dir};
pub use case_spec::{CaseSpec, NamedCase, case_id};
pub use closed_loop::Harness;
pub use collect::CollectOptions;
pub use dataset::Dataset;
pub use episode::Episode;
pub use error::HarnessError;
pub use kind::ControllerKind;
pub use options::RunOptions;
pub use params::ControllerParams;
pub use record::{PayloadTracking, RunRecord, StepLog};
pub use setup::{LogTo, LoggedRun, Setup};
