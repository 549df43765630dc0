//! The experiment from Python: `run_case` (one run) and `sample_trajectory` (the trajectory of
//! a run), each one call into the `harness` crate, the one the `idlearn` binary calls, with the
//! GIL released while it runs; `bench` is `bench.rs`'s.

use std::path::PathBuf;

use harness::ControllerKind;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::case::case_and_setup;
use crate::control::PyQuintic;
use crate::error::{self, guard};
use crate::params;
use crate::run::PyRun;

/// A controller name of `CONTROLLERS`.
pub(crate) fn controller_kind(name: &str) -> PyResult<ControllerKind> {
    name.parse().map_err(error::harness)
}

/// Every controller name `run_case`, `bench` and `Controller` accept.
pub(crate) fn controller_names() -> Vec<&'static str> {
    ControllerKind::ALL.iter().map(|k| k.name()).collect()
}

/// Runs trajectory `trajectory` of `case` under `controller` with master seed `seed`, exactly as
/// `idlearn run --case ... --controller ... --seed ... --trajectory ...` does (the same library
/// call), and returns every per-step signal; `mcap` also writes the run's MCAP log there (a run
/// the plant loses raises `DivergenceError` naming its log of the steps before). The
/// keyword-only controller parameters, every name of `default_parameters()` (`kp`, `kd`,
/// `offset_rate`, `offset_scale`, `learning_rate`, `polyak_c`, `window`, `draws`, `sgd_steps`,
/// `net_input`, `offset_target`, `ki`, `observer_gain`, `adaptation_gain`,
/// `friction_adaptation_gain`), are those of `idlearn run` (`--kp`, ...); each left out or
/// `None` is its default, `default_parameters()`. `weights` (`--weights`) is the learned
/// controllers' network bank (default: the robot's shipped weights) and `hold_joints`
/// (`--hold-joints`) the joints the trajectory holds at their start angle (default: the
/// robot's, the UR5's wrist 3). `net_threads` (`--net-threads`)
/// spreads a learned controller's nets over that many threads, this one included: the same
/// numbers, faster on free cores, each extra thread spinning while it waits for the next step.
/// `assets` is `--assets`, `robot` `--robot` (a name or a robot file; the UR5 by default),
/// `realism` `--realism` (a profile's name, `ur5`, a `.toml` path, either optionally followed
/// by `:plant`, `:sensors` or `:actuators`; the ideal arm by default): on a profile whose
/// sensors or drives are not exact the run also returns what the controller read
/// (`measured_q`, ...) and its log has `/joint_states/measured`. The GIL is released while it
/// runs.
#[pyfunction]
#[pyo3(signature = (case, controller, seed = 0, trajectory = 0, *, weights = None, net_threads = None, assets = None, robot = None, mcap = None, hold_joints = None, realism = None, **params))]
#[expect(
    clippy::too_many_arguments,
    reason = "the arguments of the Python function `run_case`"
)]
pub(crate) fn run_case(
    py: Python<'_>,
    case: &Bound<'_, PyAny>,
    controller: &str,
    seed: u64,
    trajectory: u64,
    weights: Option<PathBuf>,
    net_threads: Option<&Bound<'_, PyAny>>,
    assets: Option<PathBuf>,
    robot: Option<PathBuf>,
    mcap: Option<PathBuf>,
    hold_joints: Option<Vec<usize>>,
    realism: Option<PathBuf>,
    params: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyRun> {
    let kind = controller_kind(controller)?;
    let target = params::assets_and_robot(assets, robot)?;
    let realism = params::realism(&target.0, realism)?;
    let options =
        params::run_options_on(&target.1, realism, None, params, net_threads, hold_joints)?;
    let (case, setup) = case_and_setup(Some(case), target, options, &[kind], weights.as_deref())?;
    let never = || false;
    let log = mcap
        .as_deref()
        .map(|path| harness::LogTo { path, stop: &never });
    let run = py.detach(|| {
        guard(|| {
            setup
                .run(&case, kind, seed, trajectory, true, log)
                .map_err(error::harness)
        })
    })?;
    let status = run.log_status.map(|s| s.name().to_owned());
    PyRun::from_record(py, run.record, status)
}

/// The trajectory `run_case(case, ..., seed, trajectory)` follows (the same for every
/// controller).
#[pyfunction]
#[pyo3(signature = (seed = 0, case = None, trajectory = 0, *, assets = None, robot = None, hold_joints = None))]
pub(crate) fn sample_trajectory(
    py: Python<'_>,
    seed: u64,
    case: Option<&Bound<'_, PyAny>>,
    trajectory: u64,
    assets: Option<PathBuf>,
    robot: Option<PathBuf>,
    hold_joints: Option<Vec<usize>>,
) -> PyResult<PyQuintic> {
    let target = params::assets_and_robot(assets, robot)?;
    let options = params::run_options(&target.1, None, None, hold_joints)?;
    let (case, setup) = case_and_setup(case, target, options, &[], None)?;
    py.detach(|| {
        guard(|| {
            setup
                .harness()
                .trajectory(case.id, seed, trajectory)
                .map(|quintic| PyQuintic { quintic })
                .map_err(error::harness)
        })
    })
}
