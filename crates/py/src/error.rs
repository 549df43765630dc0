//! The Python exception tree and the one mapping from every Rust error of the workspace onto it.
//!
//! ```text
//! Exception
//!  └── idlearn.Error                  every failure idlearn reports
//!       ├── InputError (+ ValueError) wrong shape, dtype, length, NaN/inf, out-of-range argument,
//!       │                             unknown controller, parameter, realism profile or plant
//!       ├── ModelError                URDF, model or payload problems
//!       ├── SimError                  the plant: Rapier's, or another engine's step, or the
//!       │                             arm's protective stop
//!       │    └── DivergenceError      non-finite or runaway state on a step
//!       ├── ControllerError           trajectories and controllers
//!       ├── WeightsError              network weights and their manifest
//!       └── CaseError                 unknown, unreadable or invalid test case
//! ```
//! `InputError` also derives from `ValueError`, so `except ValueError` keeps working.

use std::any::Any;
use std::panic::{AssertUnwindSafe, catch_unwind};

use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyTuple, PyType};

pyo3::create_exception!(
    idlearn,
    Error,
    PyException,
    "Base class of every error idlearn raises."
);
pyo3::create_exception!(
    idlearn,
    ModelError,
    Error,
    "The robot model: URDF, inertial parameters, payload."
);
pyo3::create_exception!(idlearn, SimError, Error, "The simulated plant.");
pyo3::create_exception!(
    idlearn,
    DivergenceError,
    SimError,
    "The plant's state became non-finite or ran away on a step."
);
pyo3::create_exception!(
    idlearn,
    ControllerError,
    Error,
    "Trajectories and controllers."
);
pyo3::create_exception!(
    idlearn,
    WeightsError,
    Error,
    "Network weights or their manifest."
);
pyo3::create_exception!(
    idlearn,
    CaseError,
    Error,
    "An unknown, unreadable or invalid test case."
);

/// `InputError(Error, ValueError)`: two bases, which `create_exception!` cannot express, so the
/// class is made by calling `type(name, bases, dict)` once.
static INPUT_ERROR: PyOnceLock<Py<PyType>> = PyOnceLock::new();

/// The `InputError` class, created on first use.
pub(crate) fn input_error_type(py: Python<'_>) -> PyResult<&Bound<'_, PyType>> {
    INPUT_ERROR
        .get_or_try_init(py, || {
            let bases = PyTuple::new(
                py,
                [
                    py.get_type::<Error>(),
                    py.get_type::<pyo3::exceptions::PyValueError>(),
                ],
            )?;
            let dict = PyDict::new(py);
            dict.set_item("__module__", "idlearn")?;
            dict.set_item(
                "__doc__",
                "An argument has the wrong shape, dtype or length, is not finite, or is out of range.",
            )?;
            let class = py
                .get_type::<PyType>()
                .call1(("InputError", bases, dict))?
                .cast_into::<PyType>()?;
            Ok(class.unbind())
        })
        .map(|class| class.bind(py))
}

/// An `InputError` carrying `message`.
pub(crate) fn input_error(message: impl Into<String>) -> PyErr {
    let message = message.into();
    Python::attach(|py| match input_error_type(py) {
        Ok(class) => PyErr::from_type(class.clone(), message),
        Err(err) => err,
    })
}

/// The class an error of the workspace is raised as.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Class {
    Base,
    Input,
    Model,
    Sim,
    Divergence,
    Controller,
    Weights,
    Case,
}

impl Class {
    fn new_err(self, message: String) -> PyErr {
        match self {
            Class::Base => Error::new_err(message),
            Class::Input => input_error(message),
            Class::Model => ModelError::new_err(message),
            Class::Sim => SimError::new_err(message),
            Class::Divergence => DivergenceError::new_err(message),
            Class::Controller => ControllerError::new_err(message),
            Class::Weights => WeightsError::new_err(message),
            Class::Case => CaseError::new_err(message),
        }
    }
}

/// Size and finiteness problems are the caller's input, and so are values only an argument
/// sets (an armature, a body index, a perturbation spread); the rest the model's.
fn dynamics_class(err: &dynamics::DynamicsError) -> Class {
    use dynamics::DynamicsError as E;
    match err {
        E::Argument(_)
        | E::InvalidJointParameter {
            what: "armature", ..
        }
        | E::NoSuchBody { .. }
        | E::InvalidSpread { .. } => Class::Input,
        _ => Class::Model,
    }
}

/// Bad arguments are the caller's, a divergence has its own class.
fn sim_class(err: &sim::SimError) -> Class {
    use sim::SimError as E;
    match err {
        E::Argument(_) | E::InvalidConfig { .. } | E::InvalidJointParameter { .. } => Class::Input,
        E::Dynamics(inner) => dynamics_class(inner),
        E::Diverged { .. } | E::ResetRequired { .. } => Class::Divergence,
        _ => Class::Sim,
    }
}

/// Bad arguments are the caller's, cases and weights have their own classes, a network thread
/// that stopped is the controller's.
fn controller_class(err: &controllers::ControllerError) -> Class {
    use controllers::ControllerError as E;
    match err {
        E::Dynamics(inner) => dynamics_class(inner),
        E::Nn(nn::NnError::NonFinite { .. }) => Class::Input,
        E::Nn(nn::NnError::WorkerFailed { .. }) => Class::Controller,
        E::Nn(_) | E::BankMismatch { .. } => Class::Weights,
        E::Argument(_) | E::InvalidParameter { .. } => Class::Input,
        _ => Class::Controller,
    }
}

/// The class of a harness error: that of the error it wraps, where it wraps one.
fn harness_class(err: &harness::HarnessError) -> Class {
    use harness::HarnessError as E;
    match err {
        E::Dynamics(inner) => dynamics_class(inner),
        E::Robot { .. } | E::UnknownRobot { .. } | E::RobotFile { .. } | E::InvalidRobot { .. } => {
            Class::Model
        }
        E::Sim(inner) => sim_class(inner),
        E::Controller(inner) => controller_class(inner),
        E::Case(_) => Class::Case,
        E::Nn(_) | E::NoBank { .. } | E::NoWeights { .. } | E::Weights { .. } => Class::Weights,
        E::UnknownController { .. }
        | E::InvalidControllerName { .. }
        | E::UnknownParameter { .. }
        | E::ParameterNotRead { .. }
        | E::InvalidParameter { .. }
        | E::InvalidSupervisor { .. }
        | E::ParameterFile { .. }
        | E::UnknownRealism { .. }
        | E::RealismFile { .. }
        | E::UnknownPreset { .. }
        | E::PresetFile { .. }
        | E::EmptyPlan { .. }
        | E::InvalidPart { .. }
        | E::InvalidPlant { .. }
        | E::PartsMismatch { .. }
        | E::JointCount { .. }
        | E::InvalidWindow { .. }
        | E::Output { .. } => Class::Input,
        E::UnknownCase { .. } | E::EventAfterRun { .. } => Class::Case,
        E::EpisodeFinished { .. } | E::ProtectiveStop { .. } => Class::Sim,
        E::ControllerFailed { .. } => Class::Controller,
        E::InRun { source, .. } | E::Logged { source, .. } => harness_class(source),
        _ => Class::Base,
    }
}

/// Maps a dynamics error.
pub(crate) fn dynamics(err: dynamics::DynamicsError) -> PyErr {
    dynamics_class(&err).new_err(err.to_string())
}

/// Maps a plant error.
pub(crate) fn sim(err: sim::SimError) -> PyErr {
    sim_class(&err).new_err(err.to_string())
}

/// Maps a controllers error.
pub(crate) fn controller(err: controllers::ControllerError) -> PyErr {
    controller_class(&err).new_err(err.to_string())
}

/// Maps a harness error; the message keeps the run or file it happened in.
pub(crate) fn harness(err: harness::HarnessError) -> PyErr {
    harness_class(&err).new_err(err.to_string())
}

/// Runs Rust code that must not unwind into Python: a panic (a bug, never an input error) becomes
/// an `idlearn.Error` naming it instead of pyo3's `PanicException`.
pub(crate) fn guard<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or_else(|payload| {
        Err(Error::new_err(format!(
            "internal error (a Rust panic, please report it): {}",
            panic_message(payload.as_ref())
        )))
    })
}

fn panic_message(payload: &(dyn Any + Send)) -> &str {
    if let Some(s) = payload.downcast_ref::<&str>() {
        s
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s
    } else {
        "unknown panic payload"
    }
}

/// Adds the exception classes to the native module.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("Error", py.get_type::<Error>())?;
    m.add("InputError", input_error_type(py)?)?;
    m.add("ModelError", py.get_type::<ModelError>())?;
    m.add("SimError", py.get_type::<SimError>())?;
    m.add("DivergenceError", py.get_type::<DivergenceError>())?;
    m.add("ControllerError", py.get_type::<ControllerError>())?;
    m.add("WeightsError", py.get_type::<WeightsError>())?;
    m.add("CaseError", py.get_type::<CaseError>())?;
    Ok(())
}
