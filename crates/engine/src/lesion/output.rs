//! Writing a study: one CSV per matrix, the fitness table and a JSON summary.
//!
//! Files in the output directory:
//! - `<measure>.csv` for every matrix of [`LesionMatrices`]:
//!   `input_mad`, `output_mad`, and for spiking controllers `spike_difference`,
//!   `neuron_spike_difference`, `van_rossum`. Header `lesioned\affected,a0,…`, one row per
//!   lesioned actuator, its label first.
//! - `transfer_entropy.csv` (spiking controllers): header `source\target,a0,…`.
//! - `fitness.csv`: `lesioned,held_action,fitness_intact,fitness_lesioned,fitness_change,
//!   identical_to_intact`, one row per lesion.
//! - `summary.json`: the genome's source, the mode, steps, the estimators' parameters, every
//!   run's summary, every matrix with its labels, and the configuration.
//!
//! Numbers are written round-trip exact; non-finite values as `NaN`/`inf` in CSV and `null`
//! in JSON. Files of a previous study in the same directory that this study does not produce
//! (spike matrices after switching to an open-loop controller) are removed, so the directory
//! never mixes two studies.

use std::fs;
use std::io;
use std::path::{Path, PathBuf};

use serde::Serialize;
use serde_json::{json, Value};

use super::matrix::LabelledMatrix;
use super::study::{LesionMatrices, LesionStudy, RunSummary};
use super::LesionError;
use crate::config::{Config, ControllerKind};
use crate::runs::{write_atomic, write_atomic_with, RunError};

/// The JSON summary's file name.
pub const SUMMARY_FILE: &str = "summary.json";
/// The per-lesion fitness table's file name.
pub const FITNESS_FILE: &str = "fitness.csv";
/// Every matrix file a study can write.
pub const MATRIX_FILES: [&str; 6] = [
    "input_mad.csv",
    "output_mad.csv",
    "spike_difference.csv",
    "neuron_spike_difference.csv",
    "van_rossum.csv",
    "transfer_entropy.csv",
];

/// Writes the study into `dir` (created if missing) and returns the files written.
/// `genome_source` names the genome in the summary (its path, as given).
pub fn write_outputs(
    study: &LesionStudy,
    dir: &Path,
    genome_source: &str,
) -> Result<Vec<PathBuf>, LesionError> {
    fs::create_dir_all(dir).map_err(|source| LesionError::Write {
        path: dir.to_path_buf(),
        source,
    })?;
    let mut written = Vec::new();
    let matrices = study
        .matrices
        .all()
        .into_iter()
        .chain(study.transfer_entropy.iter());
    for matrix in matrices {
        let path = dir.join(format!("{}.csv", matrix.name));
        write_csv(&path, |writer| write_matrix_csv(matrix, writer))?;
        written.push(path);
    }
    for stale in MATRIX_FILES {
        let path = dir.join(stale);
        if !written.contains(&path) {
            remove_if_present(&path)?;
        }
    }
    let fitness = dir.join(FITNESS_FILE);
    write_csv(&fitness, |writer| write_fitness_csv(study, writer))?;
    written.push(fitness);
    let summary_path = dir.join(SUMMARY_FILE);
    let text = serde_json::to_string_pretty(&summary(study, genome_source))
        .expect("the summary holds only strings, numbers and maps");
    write_atomic(&summary_path, (text + "\n").as_bytes()).map_err(write_error)?;
    written.push(summary_path);
    Ok(written)
}

/// Writes `matrix` as CSV: a header of `row_axis\column_axis` and the column labels, then one
/// row per matrix row, its label first.
pub fn write_matrix_csv<W: io::Write>(
    matrix: &LabelledMatrix,
    writer: &mut csv::Writer<W>,
) -> Result<(), csv::Error> {
    let mut header = vec![matrix.corner_label()];
    header.extend(matrix.column_labels.iter().cloned());
    writer.write_record(&header)?;
    for (row, label) in matrix.row_labels.iter().enumerate() {
        let mut record = vec![label.clone()];
        record.extend(matrix.row(row).iter().map(f64::to_string));
        writer.write_record(&record)?;
    }
    writer.flush()?;
    Ok(())
}

/// Writes the per-lesion fitness table.
pub fn write_fitness_csv<W: io::Write>(
    study: &LesionStudy,
    writer: &mut csv::Writer<W>,
) -> Result<(), csv::Error> {
    writer.write_record([
        "lesioned",
        "held_action",
        "fitness_intact",
        "fitness_lesioned",
        "fitness_change",
        "identical_to_intact",
    ])?;
    for (label, run) in study.labels.iter().zip(&study.lesions) {
        writer.write_record([
            label.clone(),
            run.held_action.map_or_else(String::new, |a| a.to_string()),
            study.intact.fitness.to_string(),
            run.fitness.to_string(),
            run.fitness_change.to_string(),
            run.identical_to_intact.to_string(),
        ])?;
    }
    writer.flush()?;
    Ok(())
}

/// What `summary.json` holds, in this field order.
#[derive(Debug, Serialize)]
pub struct Summary<'a> {
    /// The genome's source, as given.
    pub genome: &'a str,
    /// `snn` or `sine`.
    pub controller: ControllerKind,
    /// `hold`, `neutral` or `no-spike`.
    pub mode: &'static str,
    /// What the mode does.
    pub mode_description: &'static str,
    /// Episode steps.
    pub steps: usize,
    /// Control cadence.
    pub control_every: usize,
    /// Control updates of a full episode.
    pub control_updates: usize,
    /// Actuator labels, the labels of every axis.
    pub actuators: &'a [String],
    /// What the measures mean and the estimators' parameters.
    pub definitions: Value,
    /// The intact run.
    pub intact: &'a RunSummary,
    /// One run per lesion.
    pub lesions: &'a [RunSummary],
    /// The lesion matrices (null where the controller has no spikes).
    pub matrices: &'a LesionMatrices,
    /// Transfer entropy between the intact run's output spike trains (null without spikes).
    pub transfer_entropy: Option<&'a LabelledMatrix>,
    /// The configuration the episodes ran under.
    pub config: &'a Config,
}

/// The summary of `study` (what `summary.json` holds).
pub fn summary<'a>(study: &'a LesionStudy, genome_source: &'a str) -> Summary<'a> {
    let config = &study.config;
    Summary {
        genome: genome_source,
        controller: config.controller,
        mode: study.mode.name(),
        mode_description: study.mode.description(),
        steps: config.steps,
        control_every: config.control_every,
        control_updates: study.control_updates,
        actuators: &study.labels,
        definitions: definitions(study.van_rossum_tau),
        intact: &study.intact,
        lesions: &study.lesions,
        matrices: &study.matrices,
        transfer_entropy: study.transfer_entropy.as_ref(),
        config,
    }
}

fn definitions(van_rossum_tau: f64) -> Value {
    json!({
        "lesion": "each lesion runs a whole episode with one actuator's output replaced from \
                   step 0 on; its network keeps running internally",
        "inputs": "what each network was fed per control update (scaled or raw as \
                   configured); for an open-loop controller, what the configured SNN \
                   telemetry would have fed it",
        "spike_train": "the output neuron's spike per control update",
        "diagonal": "the silenced network itself: its own inputs and internal spikes",
        "fitness_change": "lesioned minus intact fitness; fitness is minimised, so positive \
                           means the robot walked less far",
        "van_rossum": {
            "tau_control_updates": van_rossum_tau,
            "definition": "D^2 = (1/tau) sum_u (f_u - g_u)^2 with f_u = f_(u-1) exp(-1/tau) \
                           + s_u, including the decaying tail after the last update",
            "reference": "van Rossum (2001), A novel spike distance, Neural Computation \
                          13(4):751-763",
        },
        "transfer_entropy": {
            "history_length": 1,
            "estimator": "plug-in (maximum-likelihood) probabilities over the n-1 \
                          transitions of the intact run's output spike trains",
            "units": "bits",
            "reference": "Schreiber (2000), Measuring information transfer, Phys. Rev. \
                          Lett. 85(2):461-464",
        },
    })
}

/// Writes a CSV atomically (written aside, then renamed over `path`), so that an
/// interrupted or failed write (a full disk) leaves the old file or none, never a part.
fn write_csv(
    path: &Path,
    write: impl FnOnce(&mut csv::Writer<&mut dyn io::Write>) -> Result<(), csv::Error>,
) -> Result<(), LesionError> {
    write_atomic_with(path, |file| {
        let mut writer = csv::Writer::from_writer(file);
        write(&mut writer).map_err(io::Error::other)?;
        writer.flush()
    })
    .map_err(write_error)
}

/// A failed atomic write as the lesion study reports it.
fn write_error(error: RunError) -> LesionError {
    match error {
        RunError::Io { path, source } => LesionError::Write { path, source },
        other => LesionError::Write {
            path: PathBuf::new(),
            source: io::Error::other(other.to_string()),
        },
    }
}

fn remove_if_present(path: &Path) -> Result<(), LesionError> {
    match fs::remove_file(path) {
        Err(error) if error.kind() != io::ErrorKind::NotFound => Err(LesionError::Write {
            path: path.to_path_buf(),
            source: error,
        }),
        _ => Ok(()),
    }
}
