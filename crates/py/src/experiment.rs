//! The experiment from Python: `run_case` (one run) and `sample_trajectory` (the trajectory of
//! a run), each one call into the `harness` crate, the one the `idlearn` binary calls, with the
//! GIL released while it runs; `bench` is `bench.rs`'s.

use std::path::PathBuf;

use harness::{ControllerKind, RunRequest};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::case::case_spec;
use crate::control::PyQuintic;
use crate::error::{self, guard};
use crate::request::{self, Accepts, Keyword};
use crate::run::PyRun;

/// A controller name of `CONTROLLERS`.
pub(crate) fn controller_kind(name: &str) -> PyResult<ControllerKind> {
    name.parse().map_err(error::harness)
}

/// Every controller name `run_case`, `bench` and `Controller` accept.
pub(crate) fn controller_names() -> Vec<&'static str> {
    ControllerKind::ALL.iter().map(|k| k.name()).collect()
}

/// What `run_case` takes beside its case, controller, seed, trajectory and log.
const RUN_CASE: Accepts = Accepts {
    keywords: &Keyword::ALL,
    params: true,
};

/// What `sample_trajectory` takes beside its seed, case and trajectory.
const SAMPLE_TRAJECTORY: Accepts = Accepts {
    keywords: &[
        Keyword::Assets,
        Keyword::Robot,
        Keyword::Preset,
        Keyword::HoldJoints,
        Keyword::TrajectoryFamily,
    ],
    params: false,
};

/// Runs trajectory `trajectory` of `case` under `controller` with master seed `seed`, exactly as
/// `idlearn run --case ... --controller ... --seed ... --trajectory ...` does (the same library
/// call), and returns every per-step signal; `mcap` also writes the run's MCAP log there (a run
/// the plant loses raises `DivergenceError` naming its log of the steps before). `options` are
/// the run request's keywords, each `None` or left out taking its default: `assets`
/// (`--assets`), `robot` (`--robot`, a name or a robot file; the UR5 by default), `preset`
/// (`--preset`), `realism` (`--realism`, a profile's name, `ur5`, or a `.toml` path, either
/// optionally followed by `:plant`, `:sensors` or `:actuators`; the ideal arm by default: on a
/// profile whose sensors or drives are not exact the run also returns what the controller read,
/// `measured_q`, ..., and its log has `/joint_states/measured`), `params_file` (`--params`),
/// `weights` (`--weights`), `hold_joints` (`--hold-joints`), `trajectory_family`
/// (`--trajectory-family`: `"joint_box"` or `"tool_points"`), `net_threads` (`--net-threads`:
/// the learned controller's nets on that many threads, this one included, the same numbers),
/// `plant` (the plant's engine: `"rapier"`, the default, an engine of `idlearn.plants` such as
/// `"pybullet"` or `"mujoco"`, or a `(name, make)` pair, `make(context)` returning an object
/// with `reset(q, qd)`, `set_payload(mass, com, inertia)` and `step(tau) -> (q, qd)`) with its
/// `plant_options` (a dict); `supervisor` (`--supervisor`: `True` for a supervisor with the
/// defaults, a fallback's name such as `"pid"`, a dict of its settings, `fallback`,
/// `slew_limit`, `model_bound`, `tracking_bound`, `return_bound`, `hold_time`, `recovery_time`,
/// or `False`; the run's `supervision` then says what it did, docs/supervisor.md);
/// `protective_stops` (`--protective-stops`: the run ends where the arm would make a
/// protective stop, raising `SimError` naming it); and the
/// controller parameters of `idlearn run`, the names of
/// `default_parameters()`: `kp`, `kd`, `offset_rate`, `offset_scale`, `learning_rate`,
/// `polyak_c`, `window`, `draws`, `sgd_steps`, `net_input`, `offset_target`, `online_optimizer`,
/// `online_batch`, `ki`, `observer_gain`, `adaptation_gain`, `friction_adaptation_gain`,
/// `model_armature`, over every controller; and `controller_params`, each controller's own
/// (`{"observer": {"observer_gain": 200.0}}`, a profile's `[params.observer]`; a parameter the
/// controller does not read is refused by name). The GIL is released while it runs but for a
/// Python plant's steps.
#[pyfunction]
#[pyo3(signature = (case, controller, seed = 0, trajectory = 0, *, mcap = None, **options))]
pub(crate) fn run_case(
    py: Python<'_>,
    case: &Bound<'_, PyAny>,
    controller: &str,
    seed: u64,
    trajectory: u64,
    mcap: Option<PathBuf>,
    options: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyRun> {
    let kind = controller_kind(controller)?;
    let request = RunRequest {
        cases: Some(vec![case_spec(Some(case))?]),
        ..request::request(py, options, RUN_CASE)?
    };
    let testbed = request::testbed(py, &request, &[kind])?;
    let never = || false;
    let log = mcap
        .as_deref()
        .map(|path| harness::LogTo { path, stop: &never });
    let run = py.detach(|| {
        guard(|| {
            testbed
                .run(&testbed.cases()[0], kind, seed, trajectory, true, log)
                .map_err(error::harness)
        })
    })?;
    let status = run.log_status.map(|s| s.name().to_owned());
    PyRun::from_record(py, run.record, status)
}

/// The trajectory `run_case(case, ..., seed, trajectory)` follows (the same for every
/// controller); `options` are `run_case`'s that choose it (`assets`, `robot`, `preset`,
/// `hold_joints`, `trajectory_family`).
#[pyfunction]
#[pyo3(signature = (seed = 0, case = None, trajectory = 0, **options))]
pub(crate) fn sample_trajectory(
    py: Python<'_>,
    seed: u64,
    case: Option<&Bound<'_, PyAny>>,
    trajectory: u64,
    options: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyQuintic> {
    let request = RunRequest {
        cases: Some(vec![case_spec(case)?]),
        ..request::request(py, options, SAMPLE_TRAJECTORY)?
    };
    let testbed = request::testbed(py, &request, &[])?;
    py.detach(|| {
        guard(|| {
            testbed
                .closed_loop()
                .trajectory(testbed.cases()[0].id, seed, trajectory)
                .map(|quintic| PyQuintic { quintic })
                .map_err(error::harness)
        })
    })
}

/// What `collect` takes beside its file, seed, case and recipe.
const COLLECT: Accepts = Accepts {
    keywords: &[
        Keyword::Assets,
        Keyword::Robot,
        Keyword::HoldJoints,
        Keyword::TrajectoryFamily,
        Keyword::Plant,
        Keyword::PlantOptions,
    ],
    params: true,
};

/// The paper's data collection (§IV-B), as `idlearn collect` makes it (the same library
/// call): the dataset `python -m idlearn.training` trains on, written to `out` (a safetensors
/// file, atomically). `trajectories`, `dither`, `stride`, `window` and `feedback`
/// (`"backstepping"` or `"none"`, the paper's) left `None` are the robot file's `[collect]`
/// recipe; `case` is the conditions collected under (case 1 by default); `options` are
/// `run_case`'s that choose the arm and its trajectories (`assets`, `robot`, `hold_joints`,
/// `trajectory_family`, `plant`, `plant_options`) and the collecting backstepping's `kp` and
/// `kd`. Returns the number of samples written.
#[pyfunction]
#[pyo3(signature = (out, *, seed = 0, case = None, trajectories = None, dither = None, stride = None, window = None, feedback = None, threads = 0, **options))]
#[expect(
    clippy::too_many_arguments,
    reason = "the arguments of the Python function `collect`, `idlearn collect`'s flags"
)]
pub(crate) fn collect(
    py: Python<'_>,
    out: PathBuf,
    seed: u64,
    case: Option<&Bound<'_, PyAny>>,
    trajectories: Option<usize>,
    dither: Option<f64>,
    stride: Option<usize>,
    window: Option<usize>,
    feedback: Option<String>,
    threads: usize,
    options: Option<&Bound<'_, PyDict>>,
) -> PyResult<usize> {
    let request = RunRequest {
        cases: Some(vec![case_spec(case)?]),
        ..request::request(py, options, COLLECT)?
    };
    let feedback = feedback
        .as_deref()
        .map(str::parse::<harness::CollectFeedback>)
        .transpose()
        .map_err(error::harness)?;
    let testbed = request::testbed(py, &request, &[])?;
    py.detach(|| {
        guard(|| {
            let collection = testbed
                .collect_options(&harness::CollectRequest {
                    seed,
                    trajectories,
                    dither,
                    stride,
                    window,
                    feedback,
                    threads,
                    ..harness::CollectRequest::default()
                })
                .map_err(error::harness)?;
            harness::output::prepare_file(&out).map_err(error::harness)?;
            let dataset = testbed.collect(&collection).map_err(error::harness)?;
            let bytes = dataset.to_safetensors().map_err(error::harness)?;
            harness::output::write_atomic(&out, &bytes).map_err(error::harness)?;
            Ok(dataset.len())
        })
    })
}
