//! The closed loop from Python: `run_case`, `bench`, `sample_trajectory` and `case`, each a call
//! into `idlearn_cli::harness` with the GIL released.

use std::path::{Path, PathBuf};

use controllers::Case;
use idlearn_cli::harness::{self, ControllerKind, Harness, HarnessError, RunOptions, RunRecord};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use rayon::prelude::*;

use crate::control::{PyQuintic, controller_err};
use crate::convert;
use crate::error::{self, CaseError, WeightsError, guard, input_error};
use crate::model::UR5_URDF;
use crate::plant::sim;
use crate::tuning;

/// Maps a harness error onto the exception tree.
pub(crate) fn harness_error(err: HarnessError) -> PyErr {
    match err {
        HarnessError::Dynamics(e) => error::dynamics(e),
        HarnessError::Sim(e) => sim(e),
        HarnessError::Controller(e) => controller_err(e),
        HarnessError::Nn(_) | HarnessError::NoBank { .. } => WeightsError::new_err(err.to_string()),
        HarnessError::UnknownController { .. } => input_error(err.to_string()),
        _ => error::Error::new_err(err.to_string()),
    }
}

/// A controller name of `CONTROLLERS`.
pub(crate) fn controller_kind(name: &str) -> PyResult<ControllerKind> {
    name.parse().map_err(harness_error)
}

/// A case and the id its trajectories' seeds derive from.
pub(crate) struct NamedCase {
    pub case: Case,
    pub id: u64,
}

impl NamedCase {
    fn new(case: Case) -> Self {
        let id = harness::case_id(&case.name);
        Self { case, id }
    }
}

/// Resolves a case argument as the CLI does: `None` is case 1; an int `N` or a string `"N"` or
/// `"caseN"` is paper case N (compiled in); any other string or path is a case `.toml` file.
pub(crate) fn resolve_case(spec: Option<&Bound<'_, PyAny>>) -> PyResult<NamedCase> {
    let case = match spec {
        None => paper_case(1)?,
        Some(obj) => {
            if let Ok(n) = obj.extract::<i64>() {
                paper_case(n)?
            } else if let Ok(path) = obj.extract::<PathBuf>() {
                let text = path.to_string_lossy();
                let number = text.strip_prefix("case").unwrap_or(&text);
                match number.parse::<i64>() {
                    Ok(n) if !number.is_empty() => paper_case(n)?,
                    _ => case_file(&path)?,
                }
            } else {
                return Err(input_error(format!(
                    "case must be a number 1-5, a name `caseN` or a path to a case .toml file, not {}",
                    obj.get_type().name()?
                )));
            }
        }
    };
    Ok(NamedCase::new(case))
}

fn paper_case(n: i64) -> PyResult<Case> {
    let number = usize::try_from(n)
        .ok()
        .filter(|n| (1..=5).contains(n))
        .ok_or_else(|| {
            CaseError::new_err(format!("unknown case {n}: the paper has cases 1 to 5"))
        })?;
    guard(|| Case::paper(number).map_err(controller_err))
}

fn case_file(path: &Path) -> PyResult<Case> {
    if !path.is_file() {
        return Err(CaseError::new_err(format!(
            "unknown case `{}`: not a paper case (1-5) and no such file",
            path.display()
        )));
    }
    guard(|| Case::from_file(path).map_err(controller_err))
}

/// The shipped Table I model (`assets/weights/ur5_table1.safetensors`), compiled in beside the
/// UR5 URDF so an installed wheel runs the learned controllers without the repository.
const SHIPPED_WEIGHTS: &[u8] = include_bytes!("../../../assets/weights/ur5_table1.safetensors");

/// The harness on the compiled-in UR5 with `options` (checked here), with the network bank from
/// `weights` (default: the compiled-in shipped weights) when `needs_bank`.
pub(crate) fn build(
    needs_bank: bool,
    weights: Option<&Path>,
    options: RunOptions,
) -> PyResult<Harness> {
    guard(|| {
        let model = dynamics::Model::from_urdf_str(UR5_URDF, harness::TOOL_FRAME)
            .map_err(error::dynamics)?;
        let harness = Harness::new(model, options).map_err(harness_error)?;
        if !needs_bank {
            return Ok(harness);
        }
        let Some(path) = weights else {
            let bank = nn::Bank::from_safetensors(SHIPPED_WEIGHTS)
                .map_err(|err| WeightsError::new_err(format!("shipped weights: {err}")))?;
            return Ok(harness.with_bank(bank));
        };
        if !path.is_file() {
            return Err(WeightsError::new_err(format!(
                "no network weights at {} (pass weights=PATH to a safetensors bank)",
                path.display()
            )));
        }
        harness
            .with_bank_file(path)
            .map_err(|err| WeightsError::new_err(format!("weights {}: {err}", path.display())))
    })
}

/// Every controller name `run_case`, `bench` and `Controller` accept.
pub(crate) fn controller_names() -> Vec<&'static str> {
    ControllerKind::ALL.iter().map(|k| k.name()).collect()
}

/// The result of one closed-loop run: the Table III metrics and every per-step signal as numpy
/// arrays, row `k` being control step `k` (state *after* the step, desired motion at that time).
#[pyclass(module = "idlearn._native", name = "Run", frozen)]
pub struct PyRun {
    /// Case name.
    #[pyo3(get)]
    case: String,
    /// Case id the seeds derive from.
    #[pyo3(get)]
    case_id: u64,
    /// Controller name.
    #[pyo3(get)]
    controller: String,
    /// Master seed.
    #[pyo3(get)]
    seed: u64,
    /// Trajectory index within the case.
    #[pyo3(get)]
    trajectory: u64,
    /// Joint names, the column order.
    #[pyo3(get)]
    joint_names: Vec<String>,
    /// RMS over time of the tool position error (m), the Table III quantity.
    #[pyo3(get)]
    rms_tool_error: f64,
    /// Tool position error at the last step (m).
    #[pyo3(get)]
    final_tool_error: f64,
    /// Largest tool position error (m).
    #[pyo3(get)]
    max_tool_error: f64,
    /// RMS over time of the joint position error norm (rad).
    #[pyo3(get)]
    rms_joint_error: f64,
    /// Steps with at least one joint saturated.
    #[pyo3(get)]
    saturated_steps: usize,
    /// Number of control steps (rows of every per-step array).
    #[pyo3(get)]
    steps: usize,
    /// `(step, payload mass)` of each payload change.
    #[pyo3(get)]
    payload_events: Vec<(usize, f64)>,
    #[pyo3(get)]
    start: Py<PyArray1<f64>>,
    #[pyo3(get)]
    target: Py<PyArray1<f64>>,
    #[pyo3(get)]
    time: Py<PyArray1<f64>>,
    #[pyo3(get)]
    q: Py<PyArray2<f64>>,
    #[pyo3(get)]
    qd: Py<PyArray2<f64>>,
    #[pyo3(get)]
    qdd: Py<PyArray2<f64>>,
    #[pyo3(get)]
    q_desired: Py<PyArray2<f64>>,
    #[pyo3(get)]
    qd_desired: Py<PyArray2<f64>>,
    #[pyo3(get)]
    qdd_desired: Py<PyArray2<f64>>,
    #[pyo3(get)]
    qdd_reference: Py<PyArray2<f64>>,
    #[pyo3(get)]
    tau_command: Py<PyArray2<f64>>,
    #[pyo3(get)]
    tau_applied: Py<PyArray2<f64>>,
    #[pyo3(get)]
    saturated: Py<PyArray2<bool>>,
    #[pyo3(get)]
    offset: Py<PyArray2<f64>>,
    #[pyo3(get)]
    prediction: Py<PyArray2<f64>>,
    #[pyo3(get)]
    p_desired: Py<PyArray2<f64>>,
    #[pyo3(get)]
    p_actual: Py<PyArray2<f64>>,
}

impl PyRun {
    fn from_record(py: Python<'_>, record: RunRecord) -> PyResult<Self> {
        let log = record
            .log
            .ok_or_else(|| error::Error::new_err("internal error: the run kept no step log"))?;
        let (steps, nq) = (log.steps(), log.nq);
        let joints = |v: Vec<f64>| convert::rows(py, steps, nq, v).map(Bound::unbind);
        let points = |v: Vec<f64>| convert::rows(py, steps, 3, v).map(Bound::unbind);
        let saturated = numpy::ndarray::Array2::from_shape_vec((steps, nq), log.saturated)
            .map_err(|e| error::Error::new_err(format!("internal shape error: {e}")))?;
        Ok(Self {
            case: record.case,
            case_id: record.case_id,
            controller: record.controller.name().to_owned(),
            seed: record.seed,
            trajectory: record.trajectory,
            joint_names: log.joint_names,
            rms_tool_error: record.metrics.rms_tool_error,
            final_tool_error: record.metrics.final_tool_error,
            max_tool_error: record.metrics.max_tool_error,
            rms_joint_error: record.metrics.rms_joint_error,
            saturated_steps: record.saturated_steps,
            steps,
            payload_events: log.payload_events,
            start: convert::vector(py, &record.start).unbind(),
            target: convert::vector(py, &record.target).unbind(),
            time: convert::vector(py, &log.time).unbind(),
            q: joints(log.q)?,
            qd: joints(log.qd)?,
            qdd: joints(log.qdd)?,
            q_desired: joints(log.q_desired)?,
            qd_desired: joints(log.qd_desired)?,
            qdd_desired: joints(log.qdd_desired)?,
            qdd_reference: joints(log.qdd_reference)?,
            tau_command: joints(log.tau_command)?,
            tau_applied: joints(log.tau_applied)?,
            saturated: PyArray2::from_owned_array(py, saturated).unbind(),
            offset: joints(log.offset)?,
            prediction: joints(log.prediction)?,
            p_desired: points(log.p_desired)?,
            p_actual: points(log.p_actual)?,
        })
    }
}

#[pymethods]
impl PyRun {
    fn __repr__(&self) -> String {
        format!(
            "Run(case={:?}, controller={:?}, seed={}, trajectory={}, rms_tool_error={:.3e})",
            self.case, self.controller, self.seed, self.trajectory, self.rms_tool_error
        )
    }
}

/// Runs trajectory `trajectory` of `case` under `controller` with master seed `seed`, exactly as
/// `idlearn run --case ... --controller ... --seed ... --trajectory ...` does, and returns every
/// per-step signal. The keyword-only controller parameters (`kp`, `kd`, `offset_rate`,
/// `learning_rate`, `window`, `draws`, `sgd_steps`, `net_input`) are those of `idlearn run`
/// (`--kp`, ...); each left out or `None` is its default, `default_parameters()`.
/// `net_threads` (`--net-threads`) spreads a learned controller's nets over that many threads,
/// this one included: the same numbers, faster on free cores, each extra thread spinning while
/// it waits for the next step. The GIL is released while it runs.
#[pyfunction]
#[pyo3(signature = (case, controller, seed = 0, trajectory = 0, *, weights = None, net_threads = None, **tuning))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn run_case(
    py: Python<'_>,
    case: &Bound<'_, PyAny>,
    controller: &str,
    seed: u64,
    trajectory: u64,
    weights: Option<PathBuf>,
    net_threads: Option<&Bound<'_, PyAny>>,
    tuning: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyRun> {
    let kind = controller_kind(controller)?;
    let case = resolve_case(Some(case))?;
    let harness = build(
        kind.needs_bank(),
        weights.as_deref(),
        tuning::run_options_on(tuning, net_threads)?,
    )?;
    let record = py.detach(|| {
        guard(|| {
            harness
                .run_trajectory(&case.case, case.id, kind, seed, trajectory, true)
                .map_err(harness_error)
        })
    })?;
    PyRun::from_record(py, record)
}

/// The trajectory `run_case(case, ..., seed, trajectory)` follows (the same for every
/// controller).
#[pyfunction]
#[pyo3(signature = (seed = 0, case = None, trajectory = 0))]
pub(crate) fn sample_trajectory(
    py: Python<'_>,
    seed: u64,
    case: Option<&Bound<'_, PyAny>>,
    trajectory: u64,
) -> PyResult<PyQuintic> {
    let case = resolve_case(case)?;
    let harness = build(false, None, RunOptions::default())?;
    py.detach(|| {
        guard(|| {
            harness
                .trajectory(case.id, seed, trajectory)
                .map(|quintic| PyQuintic { quintic })
                .map_err(harness_error)
        })
    })
}

/// A case's parameters as a dict: `name`, `description`, `id`, `payload` (`mass`,
/// `com_in_tool`, `inertia_diagonal`), `controller_knows_payload`, `friction`, `damping`,
/// `events` (list of `(step, payload)`), and `controller_payload_mass` (what backstepping assumes).
#[pyfunction]
#[pyo3(signature = (spec = None))]
pub(crate) fn case<'py>(
    py: Python<'py>,
    spec: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let NamedCase { case, id } = resolve_case(spec)?;
    let payload = |p: &controllers::PayloadSpec| -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("mass", p.mass)?;
        d.set_item("com_in_tool", convert::vector(py, &p.com_in_tool))?;
        d.set_item("inertia_diagonal", convert::vector(py, &p.inertia_diagonal))?;
        Ok(d)
    };
    let dict = PyDict::new(py);
    dict.set_item("name", &case.name)?;
    dict.set_item("description", &case.description)?;
    dict.set_item("id", id)?;
    dict.set_item("payload", payload(&case.payload)?)?;
    dict.set_item("controller_knows_payload", case.controller_knows_payload)?;
    dict.set_item("controller_payload_mass", case.controller_payload().mass)?;
    dict.set_item("friction", convert::vector(py, &case.friction))?;
    dict.set_item("damping", convert::vector(py, &case.damping))?;
    let events = PyList::empty(py);
    for e in &case.events {
        events.append((e.step, payload(&e.payload)?))?;
    }
    dict.set_item("events", events)?;
    Ok(dict)
}

/// The Table III benchmark: every case x controller x trajectory (in parallel on `threads`
/// workers, 0 = one per core, GIL released), as `idlearn bench` runs it. The keyword-only
/// controller parameters are those of `run_case` (and of `idlearn bench`). Returns
/// `{"runs": [row, ...], "summary": [entry, ...], "parameters": {...}}`: one row per run
/// (case, controller, trajectory, seed, the four metrics, saturated_steps), one summary entry
/// per case and controller (n, mean, std, variance, min, max of the RMS tool error, and the
/// paper's improvement over backstepping when it ran too), and the controller parameters the
/// runs used, as `summary.json` records them.
#[pyfunction]
#[pyo3(signature = (cases = None, controllers = None, trajectories = 50, seed = 0, threads = 0, *, weights = None, **tuning))]
#[expect(
    clippy::too_many_arguments,
    reason = "the arguments of the Python function `bench`"
)]
pub(crate) fn bench<'py>(
    py: Python<'py>,
    cases: Option<Vec<Bound<'py, PyAny>>>,
    controllers: Option<Vec<String>>,
    trajectories: u64,
    seed: u64,
    threads: usize,
    weights: Option<PathBuf>,
    tuning: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let options = tuning::run_options(tuning)?;
    let cases: Vec<NamedCase> = match cases {
        None => (1..=5)
            .map(|n| paper_case(n).map(NamedCase::new))
            .collect::<PyResult<_>>()?,
        Some(specs) => specs
            .iter()
            .map(|s| resolve_case(Some(s)))
            .collect::<PyResult<_>>()?,
    };
    let kinds: Vec<ControllerKind> = match controllers {
        None => vec![ControllerKind::Backstepping, ControllerKind::Learned],
        Some(names) => names
            .iter()
            .map(|n| controller_kind(n))
            .collect::<PyResult<_>>()?,
    };
    if trajectories == 0 || cases.is_empty() || kinds.is_empty() {
        return Err(input_error(
            "bench needs at least one case, one controller and one trajectory",
        ));
    }
    let harness = build(
        kinds.iter().any(|k| k.needs_bank()),
        weights.as_deref(),
        options,
    )?;
    let tasks: Vec<(usize, ControllerKind, u64)> = (0..cases.len())
        .flat_map(|c| {
            kinds
                .iter()
                .flat_map(move |&k| (0..trajectories).map(move |t| (c, k, t)))
        })
        .collect();
    let records = py.detach(|| {
        guard(|| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .map_err(|e| error::Error::new_err(format!("cannot start worker threads: {e}")))?;
            pool.install(|| {
                tasks
                    .par_iter()
                    .map(|&(c, kind, t)| {
                        harness.run_trajectory(&cases[c].case, cases[c].id, kind, seed, t, false)
                    })
                    .collect::<Result<Vec<RunRecord>, HarnessError>>()
            })
            .map_err(harness_error)
        })
    })?;

    let runs = PyList::empty(py);
    for r in &records {
        let row = PyDict::new(py);
        row.set_item("case", &r.case)?;
        row.set_item("controller", r.controller.name())?;
        row.set_item("trajectory", r.trajectory)?;
        row.set_item("seed", r.seed)?;
        row.set_item("rms_tool_error", r.metrics.rms_tool_error)?;
        row.set_item("final_tool_error", r.metrics.final_tool_error)?;
        row.set_item("max_tool_error", r.metrics.max_tool_error)?;
        row.set_item("rms_joint_error", r.metrics.rms_joint_error)?;
        row.set_item("saturated_steps", r.saturated_steps)?;
        runs.append(row)?;
    }
    let summary = PyList::empty(py);
    for case in &cases {
        let rms_of = |kind: ControllerKind| -> Vec<f64> {
            records
                .iter()
                .filter(|r| r.case == case.case.name && r.controller == kind)
                .map(|r| r.metrics.rms_tool_error)
                .collect()
        };
        let baseline = kinds
            .contains(&ControllerKind::Backstepping)
            .then(|| controllers::Summary::of(&rms_of(ControllerKind::Backstepping)))
            .flatten();
        for &kind in &kinds {
            let Some(s) = controllers::Summary::of(&rms_of(kind)) else {
                continue;
            };
            let entry = PyDict::new(py);
            entry.set_item("case", &case.case.name)?;
            entry.set_item("controller", kind.name())?;
            entry.set_item("n", s.n)?;
            entry.set_item("mean", s.mean)?;
            entry.set_item("std", s.std)?;
            entry.set_item("variance", s.variance)?;
            entry.set_item("min", s.min)?;
            entry.set_item("max", s.max)?;
            let improvement = baseline
                .filter(|_| kind != ControllerKind::Backstepping)
                .map(|b| controllers::improvement_percent(b.mean, s.mean));
            entry.set_item("improvement_percent", improvement)?;
            summary.append(entry)?;
        }
    }
    let out = PyDict::new(py);
    out.set_item("runs", runs)?;
    out.set_item("summary", summary)?;
    out.set_item("parameters", tuning::parameters(py, harness.options())?)?;
    Ok(out)
}
