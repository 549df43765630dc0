//! `idlearn.Episode`: one trajectory of a case on the plant, stepped by the caller.

use harness::RunRequest;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::case::case_spec;
use crate::control::PyQuintic;
use crate::convert;
use crate::error::{self, guard};
use crate::plant::PyState;
use crate::request::{self, Accepts, Keyword};

/// What `Episode` takes beside its case, seed and trajectory.
const EPISODE: Accepts = Accepts {
    keywords: &[
        Keyword::Assets,
        Keyword::Robot,
        Keyword::Preset,
        Keyword::HoldJoints,
        Keyword::TrajectoryFamily,
        Keyword::Realism,
        Keyword::Plant,
        Keyword::PlantOptions,
    ],
    params: false,
};

/// One trajectory of a case on the plant, stepped by the caller (the Gymnasium environment's
/// engine): the case's payload schedule, the desired motion and the tool error, exactly as in
/// `run_case`. Trajectory `trajectory` of `case` under `seed`, the plant at rest on its start;
/// `options` are `run_case`'s that choose the trajectory and the arm (`assets`, `robot`,
/// `preset`, `hold_joints`, `trajectory_family`, `realism`, `plant`, `plant_options`): `state`
/// is the plant's true
/// state, `measured()` what a controller may read.
#[pyclass(module = "idlearn", name = "Episode")]
pub struct PyEpisode {
    episode: harness::Episode,
}

#[pymethods]
impl PyEpisode {
    #[new]
    #[pyo3(signature = (case = None, seed = 0, trajectory = 0, **options))]
    fn new(
        py: Python<'_>,
        case: Option<&Bound<'_, PyAny>>,
        seed: u64,
        trajectory: u64,
        options: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let request = RunRequest {
            cases: Some(vec![case_spec(case)?]),
            ..request::request(py, options, EPISODE)?
        };
        let testbed = request::testbed(py, &request, &[])?;
        guard(|| {
            testbed
                .closed_loop()
                .episode(&testbed.cases()[0], seed, trajectory)
                .map(|episode| Self { episode })
                .map_err(error::harness)
        })
    }

    /// The plant's state now.
    #[getter]
    fn state(&self) -> PyState {
        PyState::from(self.episode.state().clone())
    }

    /// What a controller reads now, each `(nq,)`: `q`, `qd` (the sensors' readings), `qdd`
    /// (their acceleration estimate over the last step, zero before the first) and
    /// `tau_applied` (the torque the drives report for the last step); the plant's `state`
    /// where the sensors and drives are exact.
    fn measured<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let m = self.episode.measured();
        let dict = PyDict::new(py);
        dict.set_item("q", convert::vector(py, m.q))?;
        dict.set_item("qd", convert::vector(py, m.qd))?;
        dict.set_item("qdd", convert::vector(py, m.qdd))?;
        dict.set_item("tau_applied", convert::vector(py, m.tau_applied))?;
        Ok(dict)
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
