//! The Python module `spikewalk._native`: EvoGym's simulator on spikewalk's engine. The
//! Python package `spikewalk` wraps it in EvoGym's classes (`EvoWorld`, `EvoSim`, ...).
//! Every error is a Python exception; nothing here panics on user input.

mod batch;
mod copies;
mod env;
mod interrupt;
mod scene;
mod sim;
mod tasks;
mod vector;

use pyo3::prelude::*;

/// An engine error as Python's `ValueError`, its message the error's own line.
fn value_error(e: impl std::fmt::Display) -> PyErr {
    pyo3::exceptions::PyValueError::new_err(e.to_string())
}

/// The native half of the `spikewalk` package.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<sim::Sim>()?;
    m.add_class::<batch::SimBatch>()?;
    m.add_class::<env::Env>()?;
    m.add_class::<vector::VecEnv>()?;
    m.add_function(wrap_pyfunction!(tasks::evaluate_genome, m)?)?;
    m.add_function(wrap_pyfunction!(env::evogym_envs, m)?)?;
    m.add("ENGINE_VERSION", spikewalk_engine::VERSION)?;
    Ok(())
}
