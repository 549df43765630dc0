//! `idlearn.Quintic` and `idlearn.Controller`: trajectories and the paper's controllers.

use std::sync::Mutex;

use controllers::Reference;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{self, read_exact};
use crate::error::{self, guard, input_error};
use crate::model::PyModel;
use crate::request::{self, Accepts, Keyword};

type Array1<'py> = Bound<'py, PyArray1<f64>>;
type Array2<'py> = Bound<'py, PyArray2<f64>>;

/// A joint-space quintic from `start` to `target` with zero velocity and acceleration at both
/// ends (the minimum-jerk profile), `steps` control steps over `duration` seconds.
#[pyclass(module = "idlearn", name = "Quintic", frozen)]
pub struct PyQuintic {
    pub(crate) quintic: controllers::Quintic,
}

#[pymethods]
impl PyQuintic {
    #[new]
    #[pyo3(signature = (start, target, duration = controllers::trajectory::PAPER_DURATION, steps = controllers::trajectory::PAPER_STEPS))]
    fn new(
        start: &Bound<'_, PyAny>,
        target: &Bound<'_, PyAny>,
        duration: f64,
        steps: usize,
    ) -> PyResult<Self> {
        let start = convert::read_vec(start, "start")?;
        let mut target_v = vec![0.0; start.len()];
        read_exact(target, "target", &[start.len()], &mut target_v)?;
        guard(|| {
            controllers::Quintic::new(&start, &target_v, duration, steps)
                .map(|quintic| Self { quintic })
                .map_err(error::controller)
        })
    }

    /// Pickles as the constructor call that rebuilds it: `Quintic(start, target, duration,
    /// steps)`, the same coefficients bit for bit.
    #[allow(clippy::type_complexity)]
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> (
        Bound<'py, pyo3::types::PyType>,
        (Array1<'py>, Array1<'py>, f64, usize),
    ) {
        let py = slf.py();
        let quintic = &slf.get().quintic;
        (
            slf.get_type(),
            (
                convert::vector(py, quintic.start()),
                convert::vector(py, quintic.target()),
                quintic.duration(),
                quintic.steps(),
            ),
        )
    }

    /// `(nq,)` start configuration (rad).
    #[getter]
    fn start<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        convert::vector(py, self.quintic.start())
    }

    /// `(nq,)` target configuration (rad).
    #[getter]
    fn target<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        convert::vector(py, self.quintic.target())
    }

    /// Duration (s).
    #[getter]
    fn duration(&self) -> f64 {
        self.quintic.duration()
    }

    /// Control steps.
    #[getter]
    fn steps(&self) -> usize {
        self.quintic.steps()
    }

    /// Control step length `duration / steps` (s).
    #[getter]
    fn dt(&self) -> f64 {
        self.quintic.dt()
    }

    /// Number of joints.
    #[getter]
    fn nq(&self) -> usize {
        self.quintic.nq()
    }

    /// Desired `(q, qd, qdd)` at time `t` (s), each `(nq,)`; the ends are held outside
    /// `[0, duration]`.
    fn sample<'py>(
        &self,
        py: Python<'py>,
        t: f64,
    ) -> PyResult<(Array1<'py>, Array1<'py>, Array1<'py>)> {
        if !t.is_finite() {
            return Err(input_error(format!("t = {t} is not finite")));
        }
        let nq = self.quintic.nq();
        let (mut q, mut qd, mut qdd) = (vec![0.0; nq], vec![0.0; nq], vec![0.0; nq]);
        guard(|| {
            self.quintic
                .sample(t, &mut q, &mut qd, &mut qdd)
                .map_err(error::controller)
        })?;
        Ok((
            convert::vector(py, &q),
            convert::vector(py, &qd),
            convert::vector(py, &qdd),
        ))
    }

    /// The whole trajectory at the control steps `k = 0 ..= steps`: `(time (steps + 1,),
    /// q, qd, qdd (steps + 1, nq))`.
    fn samples<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Array1<'py>, Array2<'py>, Array2<'py>, Array2<'py>)> {
        let (nq, rows) = (self.quintic.nq(), self.quintic.steps() + 1);
        let mut time = Vec::with_capacity(rows);
        let (mut q, mut qd, mut qdd) = (
            vec![0.0; rows * nq],
            vec![0.0; rows * nq],
            vec![0.0; rows * nq],
        );
        guard(|| {
            for k in 0..rows {
                let t = self.quintic.time_of_step(k);
                time.push(t);
                let r = k * nq..(k + 1) * nq;
                self.quintic
                    .sample(t, &mut q[r.clone()], &mut qd[r.clone()], &mut qdd[r])
                    .map_err(error::controller)?;
            }
            Ok(())
        })?;
        Ok((
            convert::vector(py, &time),
            convert::rows(py, rows, nq, q)?,
            convert::rows(py, rows, nq, qd)?,
            convert::rows(py, rows, nq, qdd)?,
        ))
    }

    fn __repr__(&self) -> String {
        format!(
            "Quintic(start={:?}, target={:?}, duration={}, steps={})",
            self.quintic.start(),
            self.quintic.target(),
            self.quintic.duration(),
            self.quintic.steps()
        )
    }
}

/// A controller plus the buffers its calls read into.
struct Driven {
    controller: Box<dyn controllers::Controller>,
    /// `[q, qd, q_d, qd_d, qdd_d, tau]`, each `(nq,)`.
    buffers: [Vec<f64>; 6],
}

/// A joint-torque controller driven one step at a time: `torque(...)` with the measured state
/// and the desired motion, then `observe(...)` with the measured acceleration and the applied
/// torque (what the learned controller trains on, paper eq. 8).
#[pyclass(module = "idlearn", name = "Controller")]
pub struct PyController {
    /// The controller is `Send` but not `Sync`; the mutex makes the Python object shareable.
    inner: Mutex<Driven>,
    name: String,
    nq: usize,
}

impl PyController {
    pub(crate) fn wrap(controller: Box<dyn controllers::Controller>, name: String) -> Self {
        let nq = controller.nq();
        Self {
            inner: Mutex::new(Driven {
                controller,
                buffers: std::array::from_fn(|_| vec![0.0; nq]),
            }),
            name,
            nq,
        }
    }

    fn lock(&self) -> PyResult<std::sync::MutexGuard<'_, Driven>> {
        self.inner
            .lock()
            .map_err(|_| error::Error::new_err("controller state poisoned by an earlier panic"))
    }
}

#[pymethods]
impl PyController {
    /// The controller `run_case(case, kind, seed, trajectory, **options)` uses: `kind` is one
    /// of `CONTROLLERS`; its nominal model carries the payload the case lets it know, and its
    /// random stream derives from `(seed, case, trajectory)`. `options` are `run_case`'s that
    /// choose the controller (`assets`, `robot`, `preset`, `realism`, `params_file`,
    /// `weights`, `net_threads` and the controller parameters), each checked here whatever the
    /// kind.
    #[new]
    #[pyo3(signature = (kind, case = None, seed = 0, trajectory = 0, **options))]
    fn new(
        py: Python<'_>,
        kind: &str,
        case: Option<&Bound<'_, PyAny>>,
        seed: u64,
        trajectory: u64,
        options: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        const CONTROLLER: Accepts = Accepts {
            keywords: &[
                Keyword::Assets,
                Keyword::Robot,
                Keyword::Preset,
                Keyword::Realism,
                Keyword::ParamsFile,
                Keyword::Weights,
                Keyword::NetThreads,
            ],
            params: true,
        };
        let kind = crate::experiment::controller_kind(kind)?;
        let request = harness::RunRequest {
            cases: Some(vec![crate::case::case_spec(case)?]),
            ..request::request(py, options, CONTROLLER)?
        };
        let testbed = request::testbed(py, &request, &[kind])?;
        let controller = guard(|| {
            testbed
                .closed_loop()
                .controller(&testbed.cases()[0], kind, seed, trajectory)
                .map_err(error::harness)
        })?;
        Ok(Self::wrap(controller, kind.name().to_owned()))
    }

    /// Backstepping (paper eq. 14) on an arbitrary nominal `model` with gains `kp`, `kd` (s⁻¹);
    /// `None` is the default gain, `default_parameters()["kp"]` and `["kd"]`.
    #[staticmethod]
    #[pyo3(signature = (model, kp = None, kd = None))]
    fn backstepping(model: PyRef<'_, PyModel>, kp: Option<f64>, kd: Option<f64>) -> PyResult<Self> {
        let default = controllers::BacksteppingGains::default();
        let gains = controllers::BacksteppingGains {
            kp: kp.unwrap_or(default.kp),
            kd: kd.unwrap_or(default.kd),
        };
        let controller = guard(|| {
            controllers::Backstepping::new(model.model.clone(), gains).map_err(error::controller)
        })?;
        Ok(Self::wrap(Box::new(controller), "backstepping".to_owned()))
    }

    /// The controller's kind (`"backstepping"`, `"learned"`, ...).
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }

    /// Number of joints.
    #[getter]
    fn nq(&self) -> usize {
        self.nq
    }

    /// The torque command `(nq,)` (N·m) for the measured state `(q, qd)` and the desired
    /// `(q_desired, qd_desired, qdd_desired)` at the same time.
    fn torque<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        q_desired: &Bound<'py, PyAny>,
        qd_desired: &Bound<'py, PyAny>,
        qdd_desired: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let mut guard_ = self.lock()?;
        let Driven {
            controller,
            buffers: [b_q, b_qd, b_qdes, b_qddes, b_qdddes, tau],
        } = &mut *guard_;
        let shape = [self.nq];
        read_exact(q, "q", &shape, b_q)?;
        read_exact(qd, "qd", &shape, b_qd)?;
        read_exact(q_desired, "q_desired", &shape, b_qdes)?;
        read_exact(qd_desired, "qd_desired", &shape, b_qddes)?;
        read_exact(qdd_desired, "qdd_desired", &shape, b_qdddes)?;
        let reference = Reference {
            q: b_qdes,
            qd: b_qddes,
            qdd: b_qdddes,
        };
        guard(|| {
            controller
                .torque(b_q, b_qd, &reference, tau)
                .map_err(error::controller)
        })?;
        Ok(convert::vector(py, tau))
    }

    /// Reports the outcome of the last command: the acceleration measured over the step
    /// (rad/s²) and the torque the plant applied (N·m).
    fn observe(&self, qdd: &Bound<'_, PyAny>, tau_applied: &Bound<'_, PyAny>) -> PyResult<()> {
        let mut guard_ = self.lock()?;
        let Driven {
            controller,
            buffers: [b_qdd, b_tau, ..],
        } = &mut *guard_;
        let shape = [self.nq];
        read_exact(qdd, "qdd", &shape, b_qdd)?;
        read_exact(tau_applied, "tau_applied", &shape, b_tau)?;
        guard(|| controller.observe(b_qdd, b_tau).map_err(error::controller))
    }

    /// Internal signals of the last `torque` call: `qdd_reference`, and for the learned kinds
    /// `offset` (paper eq. 12's `w`) and `prediction` (the network's `f(q, qd, qdd_ref)`).
    fn telemetry<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let guard_ = self.lock()?;
        let t = guard_.controller.telemetry();
        let dict = PyDict::new(py);
        dict.set_item("qdd_reference", convert::vector(py, t.qdd_reference))?;
        dict.set_item("offset", t.offset.map(|w| convert::vector(py, w)))?;
        dict.set_item("prediction", t.prediction.map(|f| convert::vector(py, f)))?;
        dict.set_item(
            "payload_estimate",
            t.payload_estimate.map(|e| convert::vector(py, e)),
        )?;
        Ok(dict)
    }

    fn __repr__(&self) -> String {
        format!("Controller({:?}, nq={})", self.name, self.nq)
    }
}
