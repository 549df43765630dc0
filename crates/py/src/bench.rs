//! `bench`: the Table III benchmark from Python, the library call `idlearn bench` makes, with
//! the GIL released while it runs, Ctrl-C stopping it as it stops the binary, and, for Python
//! controllers that hold the GIL at each step, its runs spread over worker processes
//! (`workers`, `python/idlearn/_workers.py`) and merged back ([`Report::merge`]).

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use harness::bench::{Bench, BenchPlan, Execution, Part, Report};
use harness::{ControllerKind, RunRequest};
use pyo3::exceptions::PyKeyboardInterrupt;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::case::case_spec;
use crate::error::{self, guard};
use crate::experiment::controller_kind;
use crate::report::PyReport;
use crate::request::{self, Accepts, Keyword};

/// A custom controller of `bench`: its name and the factory `make(context)` of its objects.
type CustomEntry = (String, Py<PyAny>);

/// `bench`'s `controllers`: built-in names, and `(name, make)` pairs of custom controllers.
fn split_controllers(
    entries: &[Bound<'_, PyAny>],
) -> PyResult<(Vec<ControllerKind>, Vec<CustomEntry>)> {
    let (mut built_in, mut custom) = (Vec::new(), Vec::new());
    for entry in entries {
        if let Ok(name) = entry.extract::<String>() {
            built_in.push(controller_kind(&name)?);
        } else if let Ok((name, make)) = entry.extract::<(String, Bound<'_, PyAny>)>()
            && make.is_callable()
        {
            custom.push((name, make.unbind()));
        } else {
            return Err(error::input_error(format!(
                "controllers: {} is neither a controller name nor a (name, factory) pair with a callable factory",
                entry
                    .repr()
                    .map_or_else(|_| "an entry".to_owned(), |r| r.to_string())
            )));
        }
    }
    Ok((built_in, custom))
}

/// Runs `work` on a thread of its own with the GIL released, while this thread checks for
/// signals every 50 ms: a `KeyboardInterrupt` (Ctrl-C) raises the stop flag `work` is given
/// and is consumed (the benchmark returns its interrupted report); any other exception a signal
/// handler raises stops it too and is raised once it has stopped.
fn interruptible<T: Send>(
    py: Python<'_>,
    work: impl FnOnce(&(dyn Fn() -> bool + Sync)) -> PyResult<T> + Send,
) -> PyResult<T> {
    let stopped = AtomicBool::new(false);
    let stop = || stopped.load(Ordering::Relaxed);
    let mut raised = None;
    let result = py.detach(|| {
        let waiting = std::thread::current();
        std::thread::scope(|scope| {
            let worker = scope.spawn(|| {
                let result = guard(|| work(&stop));
                waiting.unpark();
                result
            });
            while !worker.is_finished() {
                std::thread::park_timeout(Duration::from_millis(50));
                if raised.is_none()
                    && let Err(e) = Python::attach(|py| py.check_signals())
                {
                    stopped.store(true, Ordering::Relaxed);
                    raised = Some(e);
                }
            }
            worker.join().unwrap_or_else(|_| {
                Err(error::Error::new_err(
                    "internal error: the benchmark's thread ended in a panic",
                ))
            })
        })
    });
    match raised {
        Some(e) if !e.is_instance_of::<PyKeyboardInterrupt>(py) => Err(e),
        _ => result,
    }
}

/// What `bench` takes beside its plan, parallelism, part and logs: every request keyword but
/// `net_threads` (its runs already fill the cores) and the controller parameters.
const BENCH: Accepts = Accepts {
    keywords: &[
        Keyword::Assets,
        Keyword::Robot,
        Keyword::Preset,
        Keyword::Realism,
        Keyword::ParamsFile,
        Keyword::Weights,
        Keyword::HoldJoints,
        Keyword::TrajectoryFamily,
        Keyword::Plant,
        Keyword::PlantOptions,
        Keyword::Supervisor,
        Keyword::ProtectiveStops,
    ],
    params: true,
};

/// The keyword arguments that give each worker process the same benchmark.
fn worker_kwargs<'py>(
    py: Python<'py>,
    cases: Option<&[Bound<'py, PyAny>]>,
    controllers: Option<&[Bound<'py, PyAny>]>,
    (trajectories, seed, threads): (Option<u64>, Option<u64>, usize),
    mcap: Option<PathBuf>,
    options: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let kwargs = PyDict::new(py);
    kwargs.set_item("cases", cases.map(|c| PyList::new(py, c)).transpose()?)?;
    kwargs.set_item(
        "controllers",
        controllers.map(|c| PyList::new(py, c)).transpose()?,
    )?;
    kwargs.set_item("trajectories", trajectories)?;
    kwargs.set_item("seed", seed)?;
    // each worker on one thread unless told otherwise: the processes are the parallelism
    kwargs.set_item("threads", threads.max(1))?;
    kwargs.set_item("mcap", mcap)?;
    if let Some(options) = options {
        kwargs.update(options.as_mapping())?;
    }
    Ok(kwargs)
}

/// The Table III benchmark, as `idlearn bench` runs it (the same library call, so the same
/// report): every case × controller × trajectory, in parallel on `threads` workers (0 = one per
/// core), with the GIL released. `cases`, `controllers`, `trajectories` and `seed` left `None`
/// are the request's or the paper's (its preset's cases, or cases 1–5; backstepping and
/// learned, 50, 0). `options` are those of `run_case` (the request's keywords and the
/// controller parameters of `idlearn bench`) but `net_threads`; the summary names the realism
/// profile unless it is ideal, and the plant unless it is Rapier's. `mcap` is `--mcap DIR`. A
/// `controllers` entry may also be a custom controller,
/// `(name, make)`: `make(context)` returns, for each run, an object with
/// `torque(q, qd, q_d, qd_d, qdd_d) -> tau` and `observe(qdd, tau_applied)` (optional
/// `telemetry()`), from the run's `context` dict (`model`, the controllers' nominal model;
/// `case`, `case_id`, `robot`, `seed`, `trajectory`, `dt`, `parameters`); custom controllers
/// follow the built-ins in the table, and one that raises or returns a bad torque fails its own
/// runs (`status` `"failed"`), as a Python plant's step that raises or returns a bad state
/// does. A Python controller or plant holds the GIL at each step, so its runs share one core
/// whatever `threads` is: `workers` > 1 runs the plan in that many processes (each on
/// `threads` threads, 1 by default there), the arguments sent by pickle (a factory must be
/// importable: a module-level function or class, or a `functools.partial` of one), and merges
/// their parts into the report one process gives, byte for byte. `part`, `(i, n)`, runs only part
/// `i` of `n` (every `n`-th run from the `i`-th) for `Report.merge`. Ctrl-C stops it early:
/// the runs in flight finish, their logs are finished, and the report returned is
/// `interrupted`. Returns a `Report`.
#[pyfunction]
#[pyo3(signature = (cases = None, controllers = None, trajectories = None, seed = None, threads = 0, *, workers = 1, part = None, mcap = None, **options))]
#[expect(
    clippy::too_many_arguments,
    reason = "the arguments of the Python function `bench`"
)]
pub(crate) fn bench(
    py: Python<'_>,
    cases: Option<Vec<Bound<'_, PyAny>>>,
    controllers: Option<Vec<Bound<'_, PyAny>>>,
    trajectories: Option<u64>,
    seed: Option<u64>,
    threads: usize,
    workers: usize,
    part: Option<(usize, usize)>,
    mcap: Option<PathBuf>,
    options: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyReport> {
    if workers == 0 {
        return Err(error::input_error("workers must be at least 1"));
    }
    if workers > 1 && part.is_some() {
        return Err(error::input_error(
            "part and workers > 1 do not go together: each worker runs a part",
        ));
    }
    let part = part
        .map(|(index, count)| Part::new(index, count))
        .transpose()
        .map_err(error::harness)?;
    let (built_in, custom) = match &controllers {
        Some(entries) => split_controllers(entries)?,
        None => (Vec::new(), Vec::new()),
    };
    let default = BenchPlan::default();
    let plan = BenchPlan {
        controllers: match &controllers {
            None => default.controllers,
            Some(_) => built_in,
        },
        trajectories: trajectories.unwrap_or(default.trajectories),
        seed: seed.unwrap_or(default.seed),
    };
    let request = RunRequest {
        cases: cases
            .as_ref()
            .map(|specs| specs.iter().map(|s| case_spec(Some(s))).collect())
            .transpose()?,
        ..request::request(py, options, BENCH)?
    };
    // every argument is checked here, before any worker process starts
    let mut bench = py.detach(|| guard(|| Bench::new(&request, plan).map_err(error::harness)))?;
    for (name, make) in custom {
        bench = bench
            .with_controller(&name, crate::custom::factory(make))
            .map_err(error::harness)?;
    }
    if workers > 1 {
        if let Some(dir) = &mcap {
            harness::output::prepare_dir(dir).map_err(error::harness)?;
        }
        let kwargs = worker_kwargs(
            py,
            cases.as_deref(),
            controllers.as_deref(),
            (trajectories, seed, threads),
            mcap,
            options,
        )?;
        let parts: Vec<PyRef<'_, PyReport>> = py
            .import("idlearn._workers")?
            .call_method1("run_parts", (kwargs, workers))?
            .extract()?;
        let parts: Vec<Report> = parts.iter().map(|p| p.report().clone()).collect();
        return Ok(PyReport::from(
            Report::merge(parts).map_err(error::harness)?,
        ));
    }
    let report = interruptible(py, |stop| {
        bench
            .run(&Execution {
                threads,
                mcap_dir: mcap.as_deref(),
                stop,
                part,
                ..Execution::default()
            })
            .map_err(error::harness)
    })?;
    Ok(PyReport::from(report))
}
