//! Python bindings: the private native module `idlearn._native`, re-exported by the `idlearn`
//! package (`python/idlearn`). Glue only: numpy <-> Rust conversion and argument checks
//! (`convert.rs`), the exception tree (`error.rs`), and releasing the GIL for long runs; every
//! algorithm lives in the Rust crates.

mod control;
mod convert;
mod error;
mod harness;
mod model;
mod plant;
mod tuning;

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
    m.add_class::<harness::PyRun>()?;
    m.add_function(wrap_pyfunction!(harness::run_case, m)?)?;
    m.add_function(wrap_pyfunction!(harness::bench, m)?)?;
    m.add_function(wrap_pyfunction!(harness::sample_trajectory, m)?)?;
    m.add_function(wrap_pyfunction!(harness::case, m)?)?;
    m.add_function(wrap_pyfunction!(tuning::default_parameters, m)?)?;
    m.add(
        "CONTROLLERS",
        pyo3::types::PyTuple::new(m.py(), harness::controller_names())?,
    )?;
    m.add("PAPER_DT", sim::PAPER_DT)?;
    m.add("PAPER_STEPS", controllers::trajectory::PAPER_STEPS)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
