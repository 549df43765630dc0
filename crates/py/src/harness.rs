//! The experiment from Python: `run_case`, `bench` (and its `Report`), `Episode`,
//! `sample_trajectory` and `case`, each one call into the `harness` crate, the one the `idlearn`
//! binary calls, with the GIL released while it runs.

use std::path::PathBuf;

use harness::bench::{Bench, BenchPlan, Execution, Report};
use harness::{Assets, CaseSpec, ControllerKind, NamedCase, Robot, RunOptions, RunRecord, Setup};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::control::PyQuintic;
use crate::convert;
use crate::error::{self, CaseError, guard, input_error};
use crate::params;
use crate::plant::PyState;

/// A controller name of `CONTROLLERS`.
pub(crate) fn controller_kind(name: &str) -> PyResult<ControllerKind> {
    name.parse().map_err(error::harness)
}

/// Every controller name `run_case`, `bench` and `Controller` accept.
pub(crate) fn controller_names() -> Vec<&'static str> {
    ControllerKind::ALL.iter().map(|k| k.name()).collect()
}

/// A case argument as the command line names cases: `None` is case 1; an int `N` is
/// `cases/caseN.toml`; a string is a number, a name in `cases/` or a `.toml` path, as on the
/// command line; an `os.PathLike` a case file; a dict the case itself, in the case file's form.
pub(crate) fn case_spec(spec: Option<&Bound<'_, PyAny>>) -> PyResult<CaseSpec> {
    let Some(obj) = spec else {
        return Ok(CaseSpec::Number(1));
    };
    if obj.is_instance_of::<pyo3::types::PyBool>() {
        return Err(input_error(
            "case must be a number, a name, a path or a dict, not bool",
        ));
    }
    if let Ok(n) = obj.extract::<i64>() {
        return u64::try_from(n)
            .map(CaseSpec::Number)
            .map_err(|_| CaseError::new_err(format!("unknown case `{n}`: case numbers are >= 0")));
    }
    if let Ok(text) = obj.extract::<String>() {
        return Ok(CaseSpec::parse(&text));
    }
    if let Ok(dict) = obj.cast::<PyDict>() {
        let value = convert::to_toml(dict.as_any(), "case")?;
        let case: controllers::Case = value.try_into().map_err(|e: toml::de::Error| {
            CaseError::new_err(format!("case dict: {}", e.message()))
        })?;
        return Ok(CaseSpec::Inline(Box::new(case)));
    }
    if let Ok(path) = obj.extract::<PathBuf>() {
        return Ok(CaseSpec::Path(path));
    }
    Err(input_error(format!(
        "case must be a number, a name, a path to a case .toml file or a dict, not {}",
        obj.get_type().name()?
    )))
}

/// The case `spec` names in `assets`, fitted to `robot`.
pub(crate) fn resolve_case(
    assets: &Assets,
    robot: &Robot,
    spec: Option<&Bound<'_, PyAny>>,
) -> PyResult<NamedCase> {
    let spec = case_spec(spec)?;
    guard(|| assets.case_on(&spec, robot).map_err(error::harness))
}

/// The case `spec` names in `assets` on `robot`, and the setup with `options`, loading the
/// network bank (`weights`, default the robot's shipped model) when one of `kinds` needs it.
pub(crate) fn case_and_setup(
    spec: Option<&Bound<'_, PyAny>>,
    (assets, robot): (Assets, Robot),
    options: RunOptions,
    kinds: &[ControllerKind],
    weights: Option<&std::path::Path>,
) -> PyResult<(NamedCase, Setup)> {
    let case = resolve_case(&assets, &robot, spec)?;
    let setup =
        guard(|| Setup::new(assets, robot, options, kinds, weights).map_err(error::harness))?;
    Ok((case, setup))
}

/// The result of one closed-loop run: the Table III metrics and every per-step signal as numpy
/// arrays, row `k` being control step `k` (state *after* the step, desired motion at that time).
#[pyclass(module = "idlearn", name = "Run", frozen)]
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
    /// How the MCAP log ended (`complete`, `interrupted`), when one was written.
    #[pyo3(get)]
    log_status: Option<String>,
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
    #[pyo3(get)]
    payload_mass: Py<PyArray1<f64>>,
    /// The adaptive controller's payload estimate per step, `(steps, 4)`: mass (kg) and centre
    /// of mass in the tool frame (m); `None` for other controllers.
    #[pyo3(get)]
    payload_estimate: Option<Py<PyArray2<f64>>>,
    /// What the arrays were made from, which is what pickles (the arrays are read-only, so the
    /// two cannot drift apart).
    record: RunRecord,
}

impl PyRun {
    pub(crate) fn from_record(
        py: Python<'_>,
        record: RunRecord,
        log_status: Option<String>,
    ) -> PyResult<Self> {
        let stored = record.clone();
        let log = record
            .log
            .ok_or_else(|| error::Error::new_err("internal error: the run kept no step log"))?;
        let (steps, nq) = (log.steps(), log.nq);
        let joints = |v: Vec<f64>| convert::rows(py, steps, nq, v).and_then(convert::read_only);
        let points = |v: Vec<f64>| convert::rows(py, steps, 3, v).and_then(convert::read_only);
        let vector = |v: &[f64]| convert::read_only(convert::vector(py, v));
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
            log_status,
            start: vector(&record.start)?,
            target: vector(&record.target)?,
            time: vector(&log.time)?,
            q: joints(log.q)?,
            qd: joints(log.qd)?,
            qdd: joints(log.qdd)?,
            q_desired: joints(log.q_desired)?,
            qd_desired: joints(log.qd_desired)?,
            qdd_desired: joints(log.qdd_desired)?,
            qdd_reference: joints(log.qdd_reference)?,
            tau_command: joints(log.tau_command)?,
            tau_applied: joints(log.tau_applied)?,
            saturated: convert::read_only(PyArray2::from_owned_array(py, saturated))?,
            offset: joints(log.offset)?,
            prediction: joints(log.prediction)?,
            p_desired: points(log.p_desired)?,
            p_actual: points(log.p_actual)?,
            payload_mass: vector(&log.payload_mass)?,
            payload_estimate: if log.payload_estimate.is_empty() {
                None
            } else {
                Some(convert::read_only(convert::rows(
                    py,
                    steps,
                    4,
                    log.payload_estimate,
                )?)?)
            },
            record: stored,
        })
    }
}

#[pymethods]
impl PyRun {
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<crate::pickle::Reduced<'py>> {
        crate::pickle::reduce(py, "Run", &(&self.record, &self.log_status))
    }

    fn __repr__(&self) -> String {
        format!(
            "Run(case={:?}, controller={:?}, seed={}, trajectory={}, rms_tool_error={:.3e})",
            self.case, self.controller, self.seed, self.trajectory, self.rms_tool_error
        )
    }
}

/// Runs trajectory `trajectory` of `case` under `controller` with master seed `seed`, exactly as
/// `idlearn run --case ... --controller ... --seed ... --trajectory ...` does (the same library
/// call), and returns every per-step signal; `mcap` also writes the run's MCAP log there (a run
/// the plant loses raises `DivergenceError` naming its log of the steps before). The
/// keyword-only controller parameters (`kp`, `kd`, `offset_rate`, `learning_rate`, `polyak_c`,
/// `window`, `draws`, `sgd_steps`, `net_input`) are those of `idlearn run` (`--kp`, ...); each
/// left out or `None` is its default, `default_parameters()`. `net_threads` (`--net-threads`)
/// spreads a learned controller's nets over that many threads, this one included: the same
/// numbers, faster on free cores, each extra thread spinning while it waits for the next step.
/// `assets` is `--assets`, `robot` `--robot` (a name or a robot file; the UR5 by default). The
/// GIL is released while it runs.
#[pyfunction]
#[pyo3(signature = (case, controller, seed = 0, trajectory = 0, *, weights = None, net_threads = None, assets = None, robot = None, mcap = None, hold_joints = None, **params))]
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
    params: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyRun> {
    let kind = controller_kind(controller)?;
    let target = params::assets_and_robot(assets, robot)?;
    let options = params::run_options(&target.1, params, net_threads, hold_joints)?;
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

/// A case's parameters as a dict: `name`, `description`, `id`, `origin` (the file it was read
/// from), `payload` (`mass`, `com_in_tool`, `inertia_diagonal`), `controller_knows_payload`,
/// `friction`, `damping` (per joint of `robot`, the UR5 by default), `events` (list of
/// `(step, payload)`), and `controller_payload_mass` (what backstepping assumes).
#[pyfunction]
#[pyo3(signature = (spec = None, *, assets = None, robot = None))]
pub(crate) fn case<'py>(
    py: Python<'py>,
    spec: Option<&Bound<'py, PyAny>>,
    assets: Option<PathBuf>,
    robot: Option<PathBuf>,
) -> PyResult<Bound<'py, PyDict>> {
    let (assets, robot) = params::assets_and_robot(assets, robot)?;
    let NamedCase { case, id, origin } = resolve_case(&assets, &robot, spec)?;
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
    dict.set_item("origin", origin)?;
    dict.set_item("payload", payload(&case.payload)?)?;
    dict.set_item("controller_knows_payload", case.controller_knows_payload)?;
    dict.set_item("controller_payload_mass", case.controller_payload().mass)?;
    dict.set_item("friction", convert::vector(py, case.friction.as_slice()))?;
    dict.set_item("friction_model", case.friction_model.name())?;
    dict.set_item("damping", convert::vector(py, case.damping.as_slice()))?;
    let events = PyList::empty(py);
    for e in &case.events {
        events.append((e.step, payload(&e.payload)?))?;
    }
    dict.set_item("events", events)?;
    Ok(dict)
}

/// A benchmark's result, as `idlearn bench` writes it: `runs` (one dict per run, `runs.json`),
/// `summary` (the statistics and settings, `summary.json`), and the table as text.
#[pyclass(module = "idlearn", name = "Report", frozen)]
pub struct PyReport {
    report: Report,
}

impl From<Report> for PyReport {
    fn from(report: Report) -> Self {
        Self { report }
    }
}

#[pymethods]
impl PyReport {
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<crate::pickle::Reduced<'py>> {
        crate::pickle::reduce(py, "Report", &self.report)
    }

    /// One dict per run, in plan order, as in `runs.json` (a diverged run has `status`
    /// `"diverged"`, its `error`, and `None` metrics).
    #[getter]
    fn runs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let bytes = serde_json::to_vec(&self.report.runs)
            .map_err(|e| error::Error::new_err(format!("serialising runs: {e}")))?;
        convert::json(py, &bytes)
    }

    /// The statistics per case and controller and the settings, as in `summary.json`.
    #[getter]
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let bytes = serde_json::to_vec(&self.report.summary)
            .map_err(|e| error::Error::new_err(format!("serialising the summary: {e}")))?;
        convert::json(py, &bytes)
    }

    /// `complete`, or `interrupted` when the benchmark stopped early.
    #[getter]
    fn status(&self) -> &'static str {
        match self.report.summary.status {
            harness::bench::BenchStatus::Complete => "complete",
            harness::bench::BenchStatus::Interrupted => "interrupted",
        }
    }

    /// The whole report as JSON text (`{"runs": [...], "summary": {...}}`).
    fn to_json(&self) -> PyResult<String> {
        let bytes = self.report.to_json().map_err(error::harness)?;
        String::from_utf8(bytes).map_err(|e| error::Error::new_err(e.to_string()))
    }

    /// Table III as `idlearn bench` prints it.
    fn table(&self) -> String {
        self.report.text()
    }

    /// Table III as `table3.md`.
    fn markdown(&self) -> String {
        self.report.markdown()
    }

    /// `runs.csv`.
    fn runs_csv(&self) -> String {
        self.report.runs_csv()
    }

    /// Writes `runs.csv`, `runs.json`, `summary.json` and `table3.md` into `out` (created if
    /// missing), each atomically, as `idlearn bench --out` does.
    fn write(&self, py: Python<'_>, out: PathBuf) -> PyResult<()> {
        py.detach(|| {
            harness::output::prepare_dir(&out)
                .and_then(|()| self.report.write(&out))
                .map_err(error::harness)
        })
    }

    fn __repr__(&self) -> String {
        let s = &self.report.summary;
        format!(
            "Report({} runs, {} cases, seed {}, {})",
            s.runs_completed,
            s.cases.len(),
            s.seed,
            self.status()
        )
    }
}

/// The Table III benchmark, as `idlearn bench` runs it (the same library call, so the same
/// report): every case × controller × trajectory, in parallel on `threads` workers (0 = one per
/// core), with the GIL released. `cases`, `controllers`, `trajectories` and `seed` left `None`
/// are the paper's (cases 1–5, backstepping and learned, 50, 0). The keyword-only controller
/// parameters are those of `run_case` (and of `idlearn bench`); `mcap` is `--mcap DIR`,
/// `robot` `--robot`. Returns a `Report`.
#[pyfunction]
#[pyo3(signature = (cases = None, controllers = None, trajectories = None, seed = None, threads = 0, *, weights = None, assets = None, robot = None, mcap = None, hold_joints = None, **params))]
#[expect(
    clippy::too_many_arguments,
    reason = "the arguments of the Python function `bench`"
)]
pub(crate) fn bench(
    py: Python<'_>,
    cases: Option<Vec<Bound<'_, PyAny>>>,
    controllers: Option<Vec<String>>,
    trajectories: Option<u64>,
    seed: Option<u64>,
    threads: usize,
    weights: Option<PathBuf>,
    assets: Option<PathBuf>,
    robot: Option<PathBuf>,
    mcap: Option<PathBuf>,
    hold_joints: Option<Vec<usize>>,
    params: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyReport> {
    let (assets, robot) = params::assets_and_robot(assets, robot)?;
    let options = params::run_options(&robot, params, None, hold_joints)?;
    let default = BenchPlan::default();
    let plan = BenchPlan {
        cases: match cases {
            None => default.cases,
            Some(specs) => specs
                .iter()
                .map(|s| case_spec(Some(s)))
                .collect::<PyResult<_>>()?,
        },
        controllers: match controllers {
            None => default.controllers,
            Some(names) => names
                .iter()
                .map(|n| controller_kind(n))
                .collect::<PyResult<_>>()?,
        },
        trajectories: trajectories.unwrap_or(default.trajectories),
        seed: seed.unwrap_or(default.seed),
    };
    let bench = py.detach(|| {
        guard(|| {
            Bench::new(assets, robot, plan, options, weights.as_deref()).map_err(error::harness)
        })
    })?;
    let report = py.detach(|| {
        guard(|| {
            bench
                .run(&Execution {
                    threads,
                    mcap_dir: mcap.as_deref(),
                    ..Execution::default()
                })
                .map_err(error::harness)
        })
    })?;
    Ok(PyReport { report })
}

/// One trajectory of a case on the plant, stepped by the caller (the Gymnasium environment's
/// engine): the case's payload schedule, the desired motion and the tool error, exactly as in
/// `run_case`. Trajectory `trajectory` of `case` under `seed`, the plant at rest on its start.
#[pyclass(module = "idlearn", name = "Episode")]
pub struct PyEpisode {
    episode: harness::Episode,
}

#[pymethods]
impl PyEpisode {
    #[new]
    #[pyo3(signature = (case = None, seed = 0, trajectory = 0, *, assets = None, robot = None, hold_joints = None))]
    fn new(
        case: Option<&Bound<'_, PyAny>>,
        seed: u64,
        trajectory: u64,
        assets: Option<PathBuf>,
        robot: Option<PathBuf>,
        hold_joints: Option<Vec<usize>>,
    ) -> PyResult<Self> {
        let target = params::assets_and_robot(assets, robot)?;
        let options = params::run_options(&target.1, None, None, hold_joints)?;
        let (case, setup) = case_and_setup(case, target, options, &[], None)?;
        guard(|| {
            setup
                .harness()
                .episode(&case, seed, trajectory)
                .map(|episode| Self { episode })
                .map_err(error::harness)
        })
    }

    /// The plant's state now.
    #[getter]
    fn state(&self) -> PyState {
        PyState::from(self.episode.state().clone())
    }

    /// The desired `(q_d, qd_d, qdd_d)` at the time of `state`, each `(nq,)`.
    #[allow(clippy::type_complexity)]
    fn reference<'py>(
        &self,
        py: Python<'py>,
    ) -> (
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
    ) {
        let r = self.episode.reference();
        (
            convert::vector(py, r.q),
            convert::vector(py, r.qd),
            convert::vector(py, r.qdd),
        )
    }

    /// `(3,)` desired tool position `FK(q_d)` in the world (m).
    #[getter]
    fn p_desired<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        convert::vector(py, self.episode.p_desired())
    }

    /// `(3,)` the plant's tool position in the world (m).
    #[getter]
    fn p_actual<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        convert::vector(py, &self.episode.p_actual())
    }

    /// The payload mass the plant carries now (kg).
    #[getter]
    fn payload_mass(&self) -> f64 {
        self.episode.payload_mass()
    }

    /// Control steps taken.
    #[getter]
    fn steps_taken(&self) -> usize {
        self.episode.steps_taken()
    }

    /// Control steps of the trajectory.
    #[getter]
    fn steps(&self) -> usize {
        self.episode.trajectory().steps()
    }

    /// Whether the trajectory's last step has been taken.
    #[getter]
    fn is_finished(&self) -> bool {
        self.episode.is_finished()
    }

    /// The trajectory.
    #[getter]
    fn trajectory(&self) -> PyQuintic {
        PyQuintic {
            quintic: self.episode.trajectory().clone(),
        }
    }

    /// The Table III metrics over the steps taken: `rms_tool_error`, `final_tool_error`,
    /// `max_tool_error` (m), `rms_joint_error` (rad), `samples`.
    fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let m = self.episode.metrics();
        let dict = PyDict::new(py);
        dict.set_item("rms_tool_error", m.rms_tool_error)?;
        dict.set_item("final_tool_error", m.final_tool_error)?;
        dict.set_item("max_tool_error", m.max_tool_error)?;
        dict.set_item("rms_joint_error", m.rms_joint_error)?;
        dict.set_item("samples", m.samples)?;
        Ok(dict)
    }

    /// One control step with joint torques `tau` `(nq,)` (N·m; the plant clamps them to the
    /// effort limits); returns the new state. Raises `DivergenceError` if the plant diverges.
    fn step(&mut self, tau: &Bound<'_, PyAny>) -> PyResult<PyState> {
        let nq = self.episode.state().q.len();
        let mut buffer = vec![0.0; nq];
        convert::read_exact(tau, "tau", &[nq], &mut buffer)?;
        guard(|| self.episode.step(&buffer).map_err(error::harness))?;
        Ok(self.state())
    }

    fn __repr__(&self) -> String {
        format!(
            "Episode(case={:?}, step {} of {})",
            self.episode.case().name,
            self.episode.steps_taken(),
            self.episode.trajectory().steps()
        )
    }
}
