//! The case argument every binding takes (a number, a name, a path or a dict, as the command
//! line names cases), resolved in an assets folder for a robot, and `case`, a case's
//! parameters as a dict.

use std::path::PathBuf;

use harness::{Assets, CaseSpec, NamedCase, Robot};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::convert;
use crate::error::{self, CaseError, guard, input_error};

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
        let case: harness::Case = value.try_into().map_err(|e: toml::de::Error| {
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
    let (assets, robot) = crate::request::assets_and_robot(assets, robot)?;
    let NamedCase { case, id, origin } = resolve_case(&assets, &robot, spec)?;
    let payload = |p: &harness::PayloadSpec| -> PyResult<Bound<'py, PyDict>> {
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
