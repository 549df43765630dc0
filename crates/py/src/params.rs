//! The controller parameters as Python sees them (`kp`, ..., `net_input`, named and checked by
//! `harness::ControllerParams`): their defaults, a parameter file's text and back, and a
//! parameter set as a dict.

use std::path::PathBuf;

use harness::{ControllerKind, ControllerParams, RobotSpec, RunOptions, RunRequest};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{from_toml, to_toml};
use crate::error::{self, guard};

/// The parameters in `kwargs` (the `**params` of a binding) over the defaults; a keyword set to
/// `None` keeps its default. An unknown keyword is a `TypeError`, as for any Python function; a
/// value of the wrong type or out of range an `InputError` naming the parameter.
pub(crate) fn controller_params(kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<ControllerParams> {
    params_over(ControllerParams::default(), kwargs)
}

/// The parameters in `kwargs` over `base`, as [`controller_params`].
fn params_over(
    mut params: ControllerParams,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<ControllerParams> {
    for (key, value) in kwargs.into_iter().flat_map(|d| d.iter()) {
        let key: String = key.extract()?;
        if !ControllerParams::names().contains(&key) {
            return Err(PyTypeError::new_err(format!(
                "unexpected keyword argument '{key}' (the controller parameters are {})",
                ControllerParams::names().join(", ")
            )));
        }
        if value.is_none() {
            continue;
        }
        params
            .set(&key, to_toml(&value, &key)?)
            .map_err(error::harness)?;
    }
    validate(&params)?;
    Ok(params)
}

/// Checks the ranges, before any work; a 6-joint arm at the paper's period is what every
/// binding drives.
fn validate(params: &ControllerParams) -> PyResult<()> {
    let paper = RunOptions::default();
    params
        .validate(6, paper.duration / paper.steps as f64)
        .map_err(error::harness)
}

/// `params` as a dict under the keyword names, as `summary.json` records them.
pub(crate) fn params_dict<'py>(
    py: Python<'py>,
    params: &ControllerParams,
) -> PyResult<Bound<'py, PyDict>> {
    let dict = PyDict::new(py);
    for (key, value) in params.to_table() {
        dict.set_item(key, from_toml(py, &value)?)?;
    }
    Ok(dict)
}

/// The default controller parameters, a fresh dict on each call: what `run_case`, `bench` and
/// `Controller` use for a keyword left out or `None`; with `robot` (a name or a robot file, as
/// their `robot=`), that robot's: its file's `[params]` over the defaults; with `realism` (a
/// profile, as their `realism=`), the profile's over those, and with `controller` that
/// controller's (the profile's `[params.<controller>]` over its shared lines).
#[pyfunction]
#[pyo3(signature = (robot = None, *, assets = None, realism = None, controller = None))]
pub(crate) fn default_parameters(
    py: Python<'_>,
    robot: Option<PathBuf>,
    assets: Option<PathBuf>,
    realism: Option<String>,
    controller: Option<String>,
) -> PyResult<Bound<'_, PyDict>> {
    let kind: Option<ControllerKind> = controller
        .map(|name| name.parse().map_err(error::harness))
        .transpose()?;
    if realism.is_none() {
        return match robot {
            None => params_dict(py, &ControllerParams::default()),
            Some(robot) => params_dict(
                py,
                crate::request::assets_and_robot(assets, Some(robot))?
                    .1
                    .params(),
            ),
        };
    }
    let request = RunRequest {
        assets,
        robot: robot.map(|r| RobotSpec::parse(&r.to_string_lossy())),
        realism,
        ..RunRequest::default()
    };
    let testbed = guard(|| request.resolve(&[]).map_err(error::harness))?;
    let options = testbed.closed_loop().options();
    params_dict(py, kind.map_or(&options.params, |k| options.params_of(k)))
}

/// The parameters given (over the defaults, checked as `bench` checks them) as a parameter
/// file's text, which `idlearn bench --params FILE` and `read_parameters` read back.
#[pyfunction]
#[pyo3(signature = (**params))]
pub(crate) fn parameters_toml(params: Option<&Bound<'_, PyDict>>) -> PyResult<String> {
    Ok(controller_params(params)?.to_toml_text())
}

/// The parameters of a parameter file (`idlearn bench --params FILE`) as a dict of every
/// parameter, the file's values over the defaults; a file with an unknown name, a value of the
/// wrong type or out of range raises `InputError`.
#[pyfunction]
pub(crate) fn read_parameters(py: Python<'_>, path: PathBuf) -> PyResult<Bound<'_, PyDict>> {
    let params = ControllerParams::read(&path).map_err(error::harness)?;
    validate(&params)?;
    params_dict(py, &params)
}

/// The controller parameters as the command line offers them, in its order: a dict per
/// parameter with its `name`, `help` (the flag's help, one line), `value_name` (`GAIN`, `N`)
/// and `default` (as text, the flag's `[default: ...]`); `python -m idlearn bench` builds its
/// flags from it, so both front ends offer the same ones.
#[pyfunction]
pub(crate) fn parameter_table(py: Python<'_>) -> PyResult<Vec<Bound<'_, PyDict>>> {
    ControllerParams::parameters()
        .into_iter()
        .map(|p| {
            let dict = PyDict::new(py);
            dict.set_item("name", p.name)?;
            dict.set_item("help", p.help)?;
            dict.set_item("value_name", p.value_name)?;
            dict.set_item("default", p.default)?;
            Ok(dict)
        })
        .collect()
}
