//! spikewalk's own task from Python: a genome file scored as `spikewalk run` scores it.

use std::path::{Path, PathBuf};

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use spikewalk_engine::config::Config;
use spikewalk_engine::evaluate::{Evaluator, Job};
use spikewalk_engine::genome::{read_published_csv, CsvRow, GenomeFile};

fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A genome and the evaluator of the configuration it runs under, resolved as `spikewalk
/// run` resolves them: `preset` wins over the genome file's own config (`paper` for a
/// published CSV); the world and robot stored in a genome file are used when the config
/// names them.
fn load(
    path: &Path,
    preset: Option<&str>,
    generation: Option<usize>,
    steps: Option<usize>,
) -> PyResult<(Evaluator, Vec<f64>)> {
    let preset_config = preset
        .map(Config::from_preset_arg)
        .transpose()
        .map_err(value_error)?;
    let is_csv = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("csv"));
    let (mut config, genome, stored) = if is_csv {
        let row = generation.map_or(CsvRow::Best, CsvRow::Generation);
        let csv = read_published_csv(path, row).map_err(value_error)?;
        let config = match preset_config {
            Some(config) => config,
            None => Config::builtin("paper").map_err(value_error)?,
        };
        (config, csv.genome, None)
    } else {
        if generation.is_some() {
            return Err(PyValueError::new_err(format!(
                "generation selects a row of a CSV genome; {} is a genome file",
                path.display()
            )));
        }
        let file = GenomeFile::read(path).map_err(value_error)?;
        (
            preset_config.unwrap_or(file.config),
            file.genome,
            file.scene,
        )
    };
    if let Some(steps) = steps {
        config.steps = steps;
    }
    let evaluator = match stored.filter(|s| s.names(&config.world, &config.robot)) {
        Some(scene) => Evaluator::from_files(&config, scene),
        None => Evaluator::new(&config),
    }
    .map_err(value_error)?;
    evaluator.check_genome(&genome).map_err(value_error)?;
    Ok((evaluator, genome))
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
    py.allow_threads(|| evaluator.run(Job::one(&genome)))
        .map(|outcomes| outcomes[0].fitness)
        .map_err(value_error)
}
