//! Python bindings: the private native module `idlearn._native`, re-exported by the `idlearn`
//! package (`python/idlearn`). Glue only: numpy <-> Rust conversion and argument checks
//! (`convert.rs`), keyword arguments (`params.rs`) and the case argument (`case.rs`), the
//! exception tree and the one mapping of every Rust error onto it (`error.rs`), and releasing
//! the GIL for long runs; every algorithm and the experiment itself live in the Rust crates
//! (`harness` for the experiment).

mod bench;
mod case;
mod control;
mod convert;
mod custom;
mod engine;
mod episode;
mod error;
mod experiment;
mod model;
mod params;
mod pickle;
mod plant;
mod report;
mod request;
mod run;

use pyo3::prelude::*;

/// The native module. Its classes and functions are documented in `python/idlearn/_native.pyi`.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    error::register(m)?;
    m.add_class::<model::PyModel>()?;
    m.add_class::<plant::PyPlant>()?;
    m.add_class::<plant::PyState>()?;
    m.add_class::<control::PyQuintic>()?;
    m.add_class::<control::PyController>()?;
    m.add_class::<run::PyRun>()?;
    m.add_class::<report::PyReport>()?;
    m.add_class::<episode::PyEpisode>()?;
    m.add_function(wrap_pyfunction!(experiment::run_case, m)?)?;
    m.add_function(wrap_pyfunction!(bench::bench, m)?)?;
    m.add_function(wrap_pyfunction!(experiment::sample_trajectory, m)?)?;
    m.add_function(wrap_pyfunction!(experiment::collect, m)?)?;
    m.add_function(wrap_pyfunction!(case::case, m)?)?;
    m.add_function(wrap_pyfunction!(params::default_parameters, m)?)?;
    m.add_function(wrap_pyfunction!(params::parameters_toml, m)?)?;
    m.add_function(wrap_pyfunction!(params::read_parameters, m)?)?;
    // private (not in `__all__`): only pickle calls it
    m.setattr("_unpickle", wrap_pyfunction!(pickle::_unpickle, m)?)?;
    m.add_function(wrap_pyfunction!(params::parameter_table, m)?)?;
    m.add(
        "REQUEST_KEYWORDS",
        pyo3::types::PyTuple::new(m.py(), request::Keyword::ALL.map(request::Keyword::name))?,
    )?;
    m.add(
        "CONTROLLERS",
        pyo3::types::PyTuple::new(m.py(), experiment::controller_names())?,
    )?;
    m.add("PAPER_DT", sim::PAPER_DT)?;
    m.add("PAPER_STEPS", controllers::trajectory::PAPER_STEPS)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
