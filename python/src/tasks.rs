//! spikewalk's own task from Python: a genome file scored as `spikewalk run` scores it.

use std::path::{Path, PathBuf};

use pyo3::prelude::*;

use crate::value_error;

use spikewalk_engine::evaluate::{Evaluator, Job};

use crate::interrupt::run_interruptibly;
use spikewalk_engine::runs::genome_source::GenomeSource;

/// A genome and the evaluator of the configuration it runs under, resolved as `spikewalk
/// run` resolves them ([`GenomeSource`]); `steps` overrides the episode length.
fn load(
    path: &Path,
    preset: Option<&str>,
    generation: Option<usize>,
    steps: Option<usize>,
) -> PyResult<(Evaluator, Vec<f64>)> {
    let mut source = GenomeSource::load(path, preset, generation).map_err(value_error)?;
    if let Some(steps) = steps {
        source.config.steps = steps;
    }
    let resolved = source.evaluator().map_err(value_error)?;
    Ok((resolved.evaluator, source.genome))
}

/// `evaluate_genome(path, preset=None, generation=None, steps=None)`: the fitness of a
/// genome file (or a published CSV's row), as `spikewalk run` prints it.
#[pyfunction]
#[pyo3(signature = (path, preset=None, generation=None, steps=None))]
pub fn evaluate_genome(
    py: Python<'_>,
    path: PathBuf,
    preset: Option<String>,
    generation: Option<usize>,
    steps: Option<usize>,
) -> PyResult<f64> {
    let (evaluator, genome) = load(&path, preset.as_deref(), generation, steps)?;
    // Ctrl-C gives the episode up within a step and raises KeyboardInterrupt.
    let outcomes = run_interruptibly(py, |cancel| evaluator.run(Job::one(&genome).cancel(cancel)))?;
    outcomes
        .map(|outcomes| outcomes[0].fitness)
        .map_err(value_error)
}
