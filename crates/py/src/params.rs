//! The keyword arguments every binding shares: the controller parameters (`kp`, ...,
//! `net_input`, named and checked by `harness::ControllerParams`), `net_threads`, the `assets`
//! folder, the `robot` and the `realism` profile.

use std::path::PathBuf;

use harness::{Assets, ControllerParams, Preset, Realism, Robot, RobotSpec, RunOptions};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{from_toml, to_toml};
use crate::error::{self, input_error};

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

/// [`RunOptions`] with the parameters of `kwargs`, the trajectories holding `hold_joints`
/// (default: wrist 3) and the learned controller's nets on `net_threads` threads (default 1,
/// changes no number), on the ideal arm.
pub(crate) fn run_options(
    robot: &Robot,
    kwargs: Option<&Bound<'_, PyDict>>,
    net_threads: Option<&Bound<'_, PyAny>>,
    hold_joints: Option<Vec<usize>>,
) -> PyResult<RunOptions> {
    run_options_on(
        robot,
        Realism::ideal(),
        None,
        kwargs,
        net_threads,
        hold_joints,
    )
}

/// As [`run_options`], on the arm `realism` describes, under `preset` if one is given: the
/// controller parameters are the robot's, the preset's over them, the profile's over those and
/// `kwargs`' over all; the held joints `hold_joints`, or the preset's, or the robot's.
pub(crate) fn run_options_on(
    robot: &Robot,
    realism: Realism,
    preset: Option<&Preset>,
    kwargs: Option<&Bound<'_, PyDict>>,
    net_threads: Option<&Bound<'_, PyAny>>,
    hold_joints: Option<Vec<usize>>,
) -> PyResult<RunOptions> {
    let robots = match preset {
        Some(preset) => {
            preset.check_robot(robot).map_err(error::harness)?;
            preset.params_over(robot.params()).map_err(error::harness)?
        }
        None => robot.params().clone(),
    };
    let base = realism.params_over(&robots).map_err(error::harness)?;
    let mut options = RunOptions {
        realism,
        ..robot.run_options(params_over(base, kwargs)?)
    };
    if let Some(joints) = hold_joints.or_else(|| preset.map(|p| p.hold_joints.clone())) {
        options.hold_joints = joints;
    }
    if let Some(value) = net_threads.filter(|v| !v.is_none()) {
        options.net_threads = value
            .extract::<usize>()
            .ok()
            .filter(|n| *n >= 1)
            .ok_or_else(|| {
                input_error(format!("net_threads must be an integer >= 1, not {value}"))
            })?;
    }
    Ok(options)
}

/// The assets folder a binding's `assets=` names, or the default one.
pub(crate) fn assets(dir: Option<PathBuf>) -> PyResult<Assets> {
    Assets::locate(dir.as_deref()).map_err(error::harness)
}

/// The assets folder of `assets=` and the robot of `robot=` (a name in its `robots/`, or a
/// robot file's path; the UR5 by default), as `--assets` and `--robot` give them.
pub(crate) fn assets_and_robot(
    dir: Option<PathBuf>,
    robot: Option<PathBuf>,
) -> PyResult<(Assets, Robot)> {
    let assets = assets(dir)?;
    let spec = robot.map_or_else(RobotSpec::default, |r| {
        RobotSpec::parse(&r.to_string_lossy())
    });
    let robot = crate::error::guard(|| assets.robot(&spec).map_err(error::harness))?;
    Ok((assets, robot))
}

/// The realism profile `spec` names in `assets` (as `--realism` names one: `ur5`,
/// `ur5:sensors`, a `.toml` path, `ideal`); `None` is the ideal arm. An unknown name or a
/// malformed profile is an `InputError` naming what there is or the field; the profile's
/// per-joint lists are checked against the robot when the harness is built.
pub(crate) fn realism(assets: &Assets, spec: Option<PathBuf>) -> PyResult<Realism> {
    match spec {
        Some(spec) => assets
            .realism(&spec.to_string_lossy())
            .map_err(error::harness),
        None => Ok(Realism::ideal()),
    }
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
/// their `robot=`), that robot's: its file's `[params]` over the defaults.
#[pyfunction]
#[pyo3(signature = (robot = None, *, assets = None))]
pub(crate) fn default_parameters(
    py: Python<'_>,
    robot: Option<PathBuf>,
    assets: Option<PathBuf>,
) -> PyResult<Bound<'_, PyDict>> {
    match robot {
        None => params_dict(py, &ControllerParams::default()),
        Some(robot) => params_dict(py, assets_and_robot(assets, Some(robot))?.1.params()),
    }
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
