//! The controller parameters `run_case`, `bench` and `Controller` take as keyword arguments,
//! the `--kp ... --net-input` options of `idlearn run` and `idlearn bench`: one parser from the
//! keywords to [`RunOptions`], whose defaults are the only source of every default value.

use controllers::NetInput;
use idlearn_cli::harness::RunOptions;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::error::input_error;

/// The keyword names, as `summary.json` of `idlearn bench` spells them under `parameters`.
const NAMES: [&str; 8] = [
    "kp",
    "kd",
    "offset_rate",
    "learning_rate",
    "window",
    "draws",
    "sgd_steps",
    "net_input",
];

/// [`RunOptions::default`] with the parameters given in `tuning` (the `**tuning` of a binding)
/// replaced; a keyword set to `None` keeps its default. `kp` and `kd` are backstepping's gains
/// and the learned controller's outer loop alike, as on the command line. Only the types are
/// checked here; the ranges are checked by `Harness::new` (`LearnedConfig::validate`), whose
/// error names the parameter.
pub(crate) fn run_options(tuning: Option<&Bound<'_, PyDict>>) -> PyResult<RunOptions> {
    let mut options = RunOptions::default();
    for (key, value) in tuning.into_iter().flat_map(|d| d.iter()) {
        let key: String = key.extract()?;
        if value.is_none() {
            continue;
        }
        let (gains, learned) = (&mut options.gains, &mut options.learned);
        match key.as_str() {
            "kp" => gains.kp = number(&value, "kp")?,
            "kd" => gains.kd = number(&value, "kd")?,
            "offset_rate" => learned.offset_rate = number(&value, "offset_rate")?,
            "learning_rate" => learned.learning_rate = number(&value, "learning_rate")?,
            "window" => learned.window = count(&value, "window")?,
            "draws" => learned.draws = count(&value, "draws")?,
            "sgd_steps" => learned.sgd_steps = count(&value, "sgd_steps")?,
            "net_input" => learned.net_input = net_input(&value)?,
            _ => {
                return Err(PyTypeError::new_err(format!(
                    "unexpected keyword argument '{key}' (the controller parameters are {})",
                    NAMES.join(", ")
                )));
            }
        }
    }
    options.learned.gains = options.gains;
    Ok(options)
}

/// [`run_options`] with the learned controller's nets on `net_threads` threads (default 1), a
/// keyword of `run_case` and `Controller` beside the parameters: it changes no number, so
/// `bench`, whose trajectories already fill the cores, neither takes nor records it.
pub(crate) fn run_options_on(
    tuning: Option<&Bound<'_, PyDict>>,
    net_threads: Option<&Bound<'_, PyAny>>,
) -> PyResult<RunOptions> {
    let mut options = run_options(tuning)?;
    if let Some(value) = net_threads.filter(|v| !v.is_none()) {
        options.learned.net_threads = count(value, "net_threads")?;
    }
    Ok(options)
}

/// The parameters of `options` under the keyword names, the values `idlearn bench` records in
/// `summary.json` as `parameters`.
pub(crate) fn parameters<'py>(
    py: Python<'py>,
    options: &RunOptions,
) -> PyResult<Bound<'py, PyDict>> {
    let learned = &options.learned;
    let dict = PyDict::new(py);
    dict.set_item("kp", options.gains.kp)?;
    dict.set_item("kd", options.gains.kd)?;
    dict.set_item("offset_rate", learned.offset_rate)?;
    dict.set_item("learning_rate", learned.learning_rate)?;
    dict.set_item("window", learned.window)?;
    dict.set_item("draws", learned.draws)?;
    dict.set_item("sgd_steps", learned.sgd_steps)?;
    dict.set_item("net_input", learned.net_input.name())?;
    Ok(dict)
}

/// The default controller parameters, a fresh dict on each call: what `run_case`, `bench` and
/// `Controller` use for a keyword left out or `None`.
#[pyfunction]
pub(crate) fn default_parameters(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    parameters(py, &RunOptions::default())
}

fn number(value: &Bound<'_, PyAny>, name: &str) -> PyResult<f64> {
    value.extract::<f64>().map_err(|_| {
        input_error(format!(
            "{name} must be a real number, not {}",
            type_name(value)
        ))
    })
}

fn count(value: &Bound<'_, PyAny>, name: &str) -> PyResult<usize> {
    value.extract::<usize>().map_err(|_| {
        input_error(format!(
            "{name} must be a non-negative integer, not {value}"
        ))
    })
}

fn net_input(value: &Bound<'_, PyAny>) -> PyResult<NetInput> {
    match value
        .extract::<String>()
        .ok()
        .as_deref()
        .and_then(NetInput::from_name)
    {
        Some(input) => Ok(input),
        None => Err(input_error(format!(
            "net_input must be \"desired\" or \"reference\", not {}",
            value
                .repr()
                .map_or_else(|_| type_name(value), |r| r.to_string())
        ))),
    }
}

fn type_name(value: &Bound<'_, PyAny>) -> String {
    value
        .get_type()
        .name()
        .map_or_else(|_| "an unknown type".to_owned(), |n| n.to_string())
}
