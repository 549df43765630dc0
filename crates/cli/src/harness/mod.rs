//! The closed loop: a Rapier plant ([`sim::Plant`]) under one of the paper's controllers
//! ([`controllers`]) along a random quintic, with the case's payload schedule, friction and
//! damping; and the paper's data collection on top of the same loop.
//!
//! Every run is a pure function of `(case, controller, seed, trajectory index, options)`: the
//! trajectory's random stream is derived from `(seed, case id, trajectory index)` (the same
//! trajectory for every controller) and the learned controller's from
//! `(seed, case id, trajectory index, controller)`, so results are bit-identical whatever the
//! order or the thread runs execute in.
//!
//! ```no_run
//! use idlearn_cli::harness::{ControllerKind, Harness, RunOptions};
//! # fn main() -> Result<(), idlearn_cli::harness::HarnessError> {
//! let harness = Harness::from_assets(RunOptions::default())?;
//! let case = controllers::Case::paper(2)?;
//! let run = harness.run_trajectory(&case, 2, ControllerKind::Learned, 7, 0, false)?;
//! println!("RMS tool error {:.2e} m", run.metrics.rms_tool_error);
//! # Ok(()) }
//! ```

mod collect;
mod dataset;
mod error;
mod run;

use std::path::{Path, PathBuf};

pub use collect::CollectOptions;
pub use dataset::Dataset;
pub use error::HarnessError;
pub use run::{ControllerKind, Harness, RunOptions, RunRecord, StepLog};

/// The tool frame every metric refers to.
pub const TOOL_FRAME: &str = "tool0";

/// The repository's `assets/` directory (where the binaries and tests find the URDF, the cases
/// and the shipped weights).
pub fn assets_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets")
}

/// `assets/ur5/ur5.urdf`.
pub fn default_urdf_path() -> PathBuf {
    assets_dir().join("ur5/ur5.urdf")
}

/// `assets/weights/ur5_table1.safetensors`, the shipped Table I model.
pub fn default_weights_path() -> PathBuf {
    assets_dir().join("weights/ur5_table1.safetensors")
}

/// The id a case's trajectory and learner seeds derive from: `N` for a case named `caseN` (so
/// an edited copy of `case2.toml` that keeps the name runs the same trajectories), otherwise a
/// hash of the name. Shared by the CLI and the Python bindings so both replay the same runs.
pub fn case_id(name: &str) -> u64 {
    if let Some(n) = name
        .strip_prefix("case")
        .and_then(|n| n.parse::<u64>().ok())
    {
        return n;
    }
    // FNV-1a: stable across platforms and releases, unlike std's hasher
    name.bytes().fold(0xcbf2_9ce4_8422_2325_u64, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// The UR5 model from a URDF, tool frame [`TOOL_FRAME`], no payload.
pub fn load_model(urdf: impl AsRef<Path>) -> Result<dynamics::Model, HarnessError> {
    Ok(dynamics::Model::from_urdf_file(urdf, TOOL_FRAME)?)
}
