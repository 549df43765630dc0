//! Python plants behind the plant door: `plant="pybullet"` (an engine of `idlearn.plants`, by
//! name) or `plant=("mine", make)` makes a [`harness::CustomPlant`] whose factory calls
//! `make(context)` once per run, with the GIL held, and steps the object it returns through
//! [`sim::Engine`]: `reset(q, qd)`, `set_payload(mass, com, inertia)` and
//! `step(tau) -> (q, qd)`. `sim::EnginePlant` wraps it in the Rapier plant's checks. A factory
//! that raises stops the benchmark (an effect the engine cannot apply fails every run alike); a
//! step that raises, or returns the wrong shape or a state that is not finite, fails its run.

use std::sync::Arc;

use harness::{CustomPlant, HarnessError, PlantChoice, PlantContext};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};

use crate::convert::{self, read_exact};
use crate::error::input_error;
use crate::model::PyModel;

/// The plants a name can give: Rapier's, and the engines of `idlearn.plants`.
fn plant_names(py: Python<'_>) -> PyResult<Vec<String>> {
    let registry = py.import("idlearn.plants")?.getattr("PLANTS")?;
    let mut names = vec!["rapier".to_owned()];
    for name in registry.try_iter()? {
        names.push(name?.extract()?);
    }
    Ok(names)
}

/// The plant `plant=` names, with the engine options `options` (a dict, or `None`).
pub(crate) fn plant_choice(
    py: Python<'_>,
    plant: &Bound<'_, PyAny>,
    options: Option<&Bound<'_, PyAny>>,
) -> PyResult<PlantChoice> {
    let options: Py<PyDict> = match options {
        None => PyDict::new(py).unbind(),
        Some(o) => o
            .cast::<PyDict>()
            .map_err(|_| input_error("plant_options must be a dict of engine options"))?
            .copy()?
            .unbind(),
    };
    let (name, make) = if let Ok(name) = plant.extract::<String>() {
        if name == "rapier" {
            if !options.bind(py).is_empty() {
                return Err(input_error("the rapier plant takes no plant_options"));
            }
            return Ok(PlantChoice::Rapier);
        }
        let names = plant_names(py)?;
        if !names.contains(&name) {
            return Err(input_error(format!(
                "unknown plant `{name}` (the plants are {})",
                names.join(", ")
            )));
        }
        let make = py
            .import("idlearn.plants")?
            .call_method1("factory", (&name,))
            .map_err(|e| input_error(e.value(py).to_string()))?;
        (name, make)
    } else if let Ok((name, make)) = plant.extract::<(String, Bound<'_, PyAny>)>()
        && make.is_callable()
    {
        (name, make)
    } else {
        return Err(input_error(format!(
            "plant must be a plant's name or a (name, factory) pair with a callable factory, not {}",
            plant
                .repr()
                .map_or_else(|_| "this".to_owned(), |r| r.to_string())
        )));
    };
    let make = make.unbind();
    let engine_name = name.clone();
    Ok(PlantChoice::Custom(CustomPlant {
        name,
        factory: Arc::new(move |context: &PlantContext<'_>| {
            Python::attach(|py| {
                build(py, make.bind(py), options.bind(py), &engine_name, context).map_err(|e| {
                    HarnessError::InvalidPlant {
                        plant: engine_name.clone(),
                        message: e.value(py).to_string(),
                    }
                })
            })
        }),
    }))
}

/// The context dict of a run (the keys `idlearn.plants` documents, and `model`, the plant's
/// `idlearn.Model`) and the engine `make` builds from it.
fn build(
    py: Python<'_>,
    make: &Bound<'_, PyAny>,
    options: &Bound<'_, PyDict>,
    name: &str,
    context: &PlantContext<'_>,
) -> PyResult<Box<dyn sim::Engine>> {
    let model = context.model;
    let Some(urdf) = context.urdf else {
        return Err(input_error(
            "the plant needs the robot's URDF: run it from a robot file",
        ));
    };
    let dict = PyDict::new(py);
    dict.set_item("model", Py::new(py, PyModel::wrap(model.clone()))?)?;
    dict.set_item("urdf", urdf)?;
    dict.set_item("tool_frame", &model.tool().name)?;
    dict.set_item("joint_names", model.joint_names().collect::<Vec<_>>())?;
    dict.set_item("dt", context.dt)?;
    dict.set_item("substeps", context.substeps)?;
    dict.set_item("friction", convert::vector(py, context.friction))?;
    dict.set_item("friction_model", context.friction_model.name())?;
    dict.set_item("damping", convert::vector(py, context.damping))?;
    dict.set_item("armature", convert::vector(py, model.armature()))?;
    match context.stribeck {
        None => dict.set_item("stribeck", py.None())?,
        Some(stribeck) => {
            let list = PyList::empty(py);
            for s in stribeck {
                let entry = PyDict::new(py);
                entry.set_item("static_excess", s.static_excess)?;
                entry.set_item("velocity", s.velocity)?;
                list.append(entry)?;
            }
            dict.set_item("stribeck", list)?;
        }
    }
    let bodies = PyList::empty(py);
    for body in model.bodies() {
        let entry = PyDict::new(py);
        entry.set_item("link", &body.link_name)?;
        entry.set_item("mass", body.inertia.mass)?;
        entry.set_item("com", convert::vector3(py, &body.inertia.com))?;
        entry.set_item(
            "inertia",
            convert::matrix(py, &body.inertia.inertia_about_com),
        )?;
        bodies.append(entry)?;
    }
    dict.set_item("bodies", bodies)?;
    let locked = PyDict::new(py);
    for joint in model.locked_joints() {
        locked.set_item(&joint.name, joint.position)?;
    }
    dict.set_item("locked", locked)?;
    dict.set_item("gravity", convert::vector3(py, &model.gravity()))?;
    dict.set_item("options", options.copy()?)?;
    dict.set_item("case", &context.case.case.name)?;
    dict.set_item("seed", context.seed)?;
    dict.set_item("trajectory", context.trajectory)?;
    let object = make.call1((dict,))?;
    for method in ["reset", "set_payload", "step"] {
        if !object.hasattr(method)? {
            return Err(pyo3::exceptions::PyTypeError::new_err(format!(
                "the plant `{name}` factory returned an object without a {method} method"
            )));
        }
    }
    Ok(Box::new(PyEngine {
        object: object.unbind(),
        name: name.to_owned(),
    }))
}

/// One run's Python plant object.
struct PyEngine {
    object: Py<PyAny>,
    name: String,
}

/// `err`'s type and message, the engine's error.
fn message(py: Python<'_>, err: &PyErr) -> String {
    let kind = err
        .get_type(py)
        .name()
        .map_or_else(|_| "Exception".to_owned(), |n| n.to_string());
    format!("{kind}: {}", err.value(py))
}

impl sim::Engine for PyEngine {
    fn name(&self) -> &str {
        &self.name
    }

    fn reset(&mut self, q: &[f64], qd: &[f64]) -> Result<(), String> {
        Python::attach(|py| {
            self.object
                .call_method1(
                    py,
                    "reset",
                    (convert::vector(py, q), convert::vector(py, qd)),
                )
                .map(drop)
                .map_err(|e| format!("reset raised {}", message(py, &e)))
        })
    }

    fn set_payload(&mut self, payload: &dynamics::Payload) -> Result<(), String> {
        Python::attach(|py| {
            let args = (
                payload.mass,
                convert::vector3(py, &payload.com_in_tool),
                convert::matrix(py, &payload.inertia_about_com),
            );
            self.object
                .call_method1(py, "set_payload", args)
                .map(drop)
                .map_err(|e| format!("set_payload raised {}", message(py, &e)))
        })
    }

    fn step(&mut self, tau: &[f64], q: &mut [f64], qd: &mut [f64]) -> Result<(), String> {
        Python::attach(|py| {
            let out = self
                .object
                .call_method1(py, "step", (convert::vector(py, tau),))
                .map_err(|e| format!("step raised {}", message(py, &e)))?;
            let out = out.bind(py);
            let pair = out
                .cast::<PyTuple>()
                .ok()
                .filter(|t| t.len() == 2)
                .ok_or_else(|| "step must return a (q, qd) pair".to_owned())?;
            let nq = q.len();
            let read = |i: usize, name: &str, buffer: &mut [f64]| -> Result<(), String> {
                let item = pair.get_item(i).map_err(|e| message(py, &e))?;
                read_exact(&item, name, &[nq], buffer).map_err(|e| e.value(py).to_string())
            };
            read(0, "step()'s q", q)?;
            read(1, "step()'s qd", qd)
        })
    }
}
