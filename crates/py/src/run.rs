//! `idlearn.Run`: the result of one closed-loop run, its metrics and per-step signals as
//! numpy arrays.

use harness::RunRecord;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;

use crate::convert;
use crate::error;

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
    /// What the controller read after each step, `(steps, nq)`, on a realism profile whose
    /// sensors or drives are not exact: the measured positions (rad); `None` otherwise, where
    /// it read `q` itself.
    #[pyo3(get)]
    measured_q: Option<Py<PyArray2<f64>>>,
    /// The measured velocities (rad/s), as `measured_q`.
    #[pyo3(get)]
    measured_qd: Option<Py<PyArray2<f64>>>,
    /// The acceleration estimated from the measured velocities (rad/s²), as `measured_q`.
    #[pyo3(get)]
    measured_qdd: Option<Py<PyArray2<f64>>>,
    /// The torque the drives reported (N·m), as `measured_q`.
    #[pyo3(get)]
    measured_tau_applied: Option<Py<PyArray2<f64>>>,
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
        let (measured_q, measured_qd, measured_qdd, measured_tau_applied) = match log.measured {
            Some(m) => (
                Some(joints(m.q)?),
                Some(joints(m.qd)?),
                Some(joints(m.qdd)?),
                Some(joints(m.tau_applied)?),
            ),
            None => (None, None, None, None),
        };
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
            measured_q,
            measured_qd,
            measured_qdd,
            measured_tau_applied,
            record: stored,
        })
    }
}

#[pymethods]
impl PyRun {
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<crate::pickle::Reduced<'py>> {
        crate::pickle::reduce(py, "Run", &(&self.record, &self.log_status))
    }

    /// What the supervisor did (`trips`, `first_trip_step`, `fallback_steps`, `bounds`, the
    /// peaks), as a row of `runs.json` gives it; `None` for a run without one.
    #[getter]
    fn supervision<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.record
            .supervision
            .as_ref()
            .map(|s| {
                let bytes = serde_json::to_vec(s)
                    .map_err(|e| error::Error::new_err(format!("serialising: {e}")))?;
                convert::json(py, &bytes)
            })
            .transpose()
    }

    fn __repr__(&self) -> String {
        format!(
            "Run(case={:?}, controller={:?}, seed={}, trajectory={}, rms_tool_error={:.3e})",
            self.case, self.controller, self.seed, self.trajectory, self.rms_tool_error
        )
    }
}
