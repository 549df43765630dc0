//! A binding's keywords as one run request: `run_case`, `bench`, `Episode`, `Controller` and
//! `sample_trajectory` take the request's keywords (the assets folder, the robot, a preset, a
//! realism profile, a parameter file, the weights, the held joints, the nets' threads, the
//! plant, the supervisor, the protective stops) and the controller parameters in one `**options`, and this module only translates
//! them into a `harness::RunRequest`, which layers and checks them as it does the command
//! line's flags.

use std::path::PathBuf;

use harness::{
    Assets, ControllerKind, ControllerParams, Robot, RobotSpec, RunRequest, SupervisorRequest,
    Testbed,
};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::to_toml;
use crate::error::{self, guard, input_error};

/// A request keyword, beside the controller parameters.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Keyword {
    /// `assets`: the assets folder (`--assets`).
    Assets,
    /// `robot`: a robot's name or file (`--robot`).
    Robot,
    /// `preset`: a preset's name or file (`--preset`).
    Preset,
    /// `realism`: a realism profile, optionally `:effect` (`--realism`).
    Realism,
    /// `params_file`: a parameter file (`--params`).
    ParamsFile,
    /// `weights`: the learned controllers' weights (`--weights`).
    Weights,
    /// `hold_joints`: the joints the trajectories hold (`--hold-joints`).
    HoldJoints,
    /// `trajectory_family`: which points the trajectories join (`--trajectory-family`).
    TrajectoryFamily,
    /// `net_threads`: the threads of a learned controller's nets (`--net-threads`).
    NetThreads,
    /// `plant`: the plant's engine, a name or `(name, make)` (`--plant`).
    Plant,
    /// `plant_options`: the engine's options, a dict.
    PlantOptions,
    /// `supervisor`: the supervisor around every controller (`--supervisor`): `True` for the
    /// defaults, a fallback's name, a dict of settings, or `False` for none.
    Supervisor,
    /// `protective_stops`: whether the runs end where the arm would make a protective stop
    /// (`--protective-stops`).
    ProtectiveStops,
}

impl Keyword {
    /// Every keyword, in the order the stubs list them.
    pub(crate) const ALL: [Keyword; 13] = [
        Keyword::Assets,
        Keyword::Robot,
        Keyword::Preset,
        Keyword::Realism,
        Keyword::ParamsFile,
        Keyword::Weights,
        Keyword::HoldJoints,
        Keyword::TrajectoryFamily,
        Keyword::NetThreads,
        Keyword::Plant,
        Keyword::PlantOptions,
        Keyword::Supervisor,
        Keyword::ProtectiveStops,
    ];

    /// The keyword's name.
    pub(crate) fn name(self) -> &'static str {
        match self {
            Keyword::Assets => "assets",
            Keyword::Robot => "robot",
            Keyword::Preset => "preset",
            Keyword::Realism => "realism",
            Keyword::ParamsFile => "params_file",
            Keyword::Weights => "weights",
            Keyword::HoldJoints => "hold_joints",
            Keyword::TrajectoryFamily => "trajectory_family",
            Keyword::NetThreads => "net_threads",
            Keyword::Plant => "plant",
            Keyword::PlantOptions => "plant_options",
            Keyword::Supervisor => "supervisor",
            Keyword::ProtectiveStops => "protective_stops",
        }
    }
}

/// The keyword of each controller's own parameters, beside the shared ones:
/// `controller_params={"observer": {"observer_gain": 200.0}}`, a profile's
/// `[params.observer]`.
const CONTROLLER_PARAMS: &str = "controller_params";

/// What a binding accepts: the keywords its call takes, and whether it takes the controller
/// parameters.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Accepts {
    pub keywords: &'static [Keyword],
    pub params: bool,
}

/// The request of `options` (a binding's `**options`), each keyword `accepts` takes translated,
/// each controller parameter (where it takes them) collected for the request to layer; a
/// keyword set to `None` is left out. A keyword the binding does not take is a `TypeError`, as
/// for any Python function; a value of the wrong type an `InputError` naming the keyword.
pub(crate) fn request(
    py: Python<'_>,
    options: Option<&Bound<'_, PyDict>>,
    accepts: Accepts,
) -> PyResult<RunRequest> {
    let mut request = RunRequest::default();
    let mut plant = None;
    let mut plant_options = None;
    for (key, value) in options.into_iter().flat_map(|d| d.iter()) {
        let key: String = key.extract()?;
        let keyword = accepts.keywords.iter().copied().find(|k| k.name() == key);
        let is_param = accepts.params
            && (ControllerParams::names().contains(&key) || key == CONTROLLER_PARAMS);
        if keyword.is_none() && !is_param {
            return Err(unexpected(&key, accepts));
        }
        if value.is_none() {
            continue;
        }
        let path = || -> PyResult<PathBuf> {
            value.extract().map_err(|_| {
                input_error(format!("{key} must be a path, not {}", type_name(&value)))
            })
        };
        match keyword {
            Some(Keyword::Assets) => request.assets = Some(path()?),
            Some(Keyword::Robot) => {
                request.robot = Some(RobotSpec::parse(&path()?.to_string_lossy()));
            }
            Some(Keyword::Preset) => request.preset = Some(path()?.to_string_lossy().into_owned()),
            Some(Keyword::Realism) => {
                request.realism = Some(path()?.to_string_lossy().into_owned());
            }
            Some(Keyword::ParamsFile) => request.params_file = Some(path()?),
            Some(Keyword::Weights) => request.weights = Some(path()?),
            Some(Keyword::HoldJoints) => {
                request.hold_joints = Some(value.extract().map_err(|_| {
                    input_error(format!(
                        "hold_joints must be a sequence of joint indices (0, 1, ...), not {value}"
                    ))
                })?);
            }
            Some(Keyword::TrajectoryFamily) => {
                let name: String = value.extract().map_err(|_| {
                    input_error(format!(
                        "trajectory_family must be `joint_box` or `tool_points`, not {value}"
                    ))
                })?;
                request.trajectory_family = Some(name.parse().map_err(error::harness)?);
            }
            Some(Keyword::NetThreads) => {
                request.net_threads = Some(value.extract::<usize>().map_err(|_| {
                    input_error(format!("net_threads must be an integer >= 1, not {value}"))
                })?);
            }
            Some(Keyword::Supervisor) => request.supervisor = Some(supervisor(&value)?),
            Some(Keyword::ProtectiveStops) => {
                request.protective_stops = Some(value.extract::<bool>().map_err(|_| {
                    input_error(format!(
                        "protective_stops must be True or False, not {value}"
                    ))
                })?);
            }
            Some(Keyword::Plant) => plant = Some(value.clone()),
            Some(Keyword::PlantOptions) => plant_options = Some(value.clone()),
            None if key == CONTROLLER_PARAMS => {
                let tables = match to_toml(&value, &key) {
                    Ok(toml::Value::Table(tables))
                        if tables.values().all(toml::Value::is_table) =>
                    {
                        tables
                    }
                    _ => {
                        return Err(input_error(format!(
                            "{CONTROLLER_PARAMS} must be a dict of each controller's parameters \
                             ({{\"observer\": {{\"observer_gain\": 200.0}}}}), not {value}"
                        )));
                    }
                };
                request.params.extend(tables);
            }
            None => {
                request.params.insert(key.clone(), to_toml(&value, &key)?);
            }
        }
    }
    if let Some(plant) = plant {
        request.plant = crate::engine::plant_choice(py, &plant, plant_options.as_ref())?;
    } else if plant_options.is_some() {
        return Err(input_error(
            "plant_options without a plant: name one with plant=",
        ));
    }
    Ok(request)
}

/// The supervisor `supervisor=` asks for: `True` (the defaults), `False` (none), a fallback's
/// name (or `"off"`), or a dict of settings.
fn supervisor(value: &Bound<'_, PyAny>) -> PyResult<SupervisorRequest> {
    if let Ok(on) = value.extract::<bool>() {
        return Ok(if on {
            SupervisorRequest::On(toml::Table::new())
        } else {
            SupervisorRequest::Off
        });
    }
    if let Ok(name) = value.extract::<String>() {
        return SupervisorRequest::parse(&name).map_err(error::harness);
    }
    match to_toml(value, "supervisor") {
        Ok(toml::Value::Table(table)) => Ok(SupervisorRequest::On(table)),
        _ => Err(input_error(format!(
            "supervisor must be True, False, a fallback's name or a dict of settings, not {value}"
        ))),
    }
}

/// The `TypeError` of a keyword the binding does not take, naming what it does take.
fn unexpected(key: &str, accepts: Accepts) -> PyErr {
    let keywords: Vec<&str> = accepts.keywords.iter().map(|k| k.name()).collect();
    let params = if accepts.params {
        format!(
            "; the controller parameters are {} and {CONTROLLER_PARAMS}",
            ControllerParams::names().join(", ")
        )
    } else {
        String::new()
    };
    PyTypeError::new_err(format!(
        "unexpected keyword argument '{key}' (the keywords are {}{params})",
        keywords.join(", ")
    ))
}

fn type_name(value: &Bound<'_, PyAny>) -> String {
    value
        .get_type()
        .name()
        .map_or_else(|_| "this".to_owned(), |n| n.to_string())
}

/// The testbed `request` resolves, with the bank when one of `kinds` needs it, its Rust errors
/// mapped to the exception tree and the GIL released.
pub(crate) fn testbed(
    py: Python<'_>,
    request: &RunRequest,
    kinds: &[ControllerKind],
) -> PyResult<Testbed> {
    py.detach(|| guard(|| request.resolve(kinds).map_err(error::harness)))
}

/// The assets folder of `assets=` and the robot of `robot=` (a name in its `robots/`, or a
/// robot file's path; the UR5 by default), as `--assets` and `--robot` give them: for the
/// calls that read a robot's files and run nothing (`case`, `Model.robot`,
/// `default_parameters`).
pub(crate) fn assets_and_robot(
    dir: Option<PathBuf>,
    robot: Option<PathBuf>,
) -> PyResult<(Assets, Robot)> {
    let assets = Assets::locate(dir.as_deref()).map_err(error::harness)?;
    let spec = robot.map_or_else(RobotSpec::default, |r| {
        RobotSpec::parse(&r.to_string_lossy())
    });
    let robot = guard(|| assets.robot(&spec).map_err(error::harness))?;
    Ok((assets, robot))
}
