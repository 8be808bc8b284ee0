//! Lesion experiments: which actuators "talk" through the body (morphological communication).
//!
//! Rieffel's test: silence one module's output and measure how much a distant module's
//! network changes. For an evolved genome the study runs the intact episode and one episode
//! per actuator with that actuator's output cut ([`Lesioned`]), then compares every network's
//! inputs, output and spike trains against the intact run ([`measures`]), and estimates the
//! information flow between the intact networks' spike trains ([`transfer_entropy`]).
//!
//! - [`silence`]: the controller wrapper that cuts one actuator's output.
//! - [`measures`]: mean absolute difference, spike-difference fraction, van Rossum distance.
//! - [`transfer_entropy`]: transfer entropy between binary spike trains.
//! - [`matrix`]: a matrix with labelled axes (lesioned × affected, source × target).
//! - [`study`]: the driver that runs the episodes and builds the matrices.
//! - [`output`]: the CSV matrices and the JSON summary.

pub mod matrix;
pub mod measures;
pub mod output;
pub mod silence;
pub mod study;
pub mod transfer_entropy;

use std::path::PathBuf;

pub use matrix::LabelledMatrix;
pub use silence::{LesionMode, Lesioned, NEUTRAL_ACTION};
pub use study::{
    check_study, run_lesion_study, run_lesion_study_until, LesionMatrices, LesionSettings,
    LesionStudy, RunSummary, StudyRecords, DEFAULT_VAN_ROSSUM_TAU,
};

use crate::control::ControlError;
use crate::evaluate::EvaluateError;

/// Why a lesion study could not be run or written.
#[derive(Debug, thiserror::Error)]
pub enum LesionError {
    /// The lesioned actuator does not exist.
    #[error("cannot lesion actuator {actuator}: the robot has {actuator_count} actuators")]
    ActuatorOutOfRange {
        /// The requested actuator.
        actuator: usize,
        /// Actuators of the robot.
        actuator_count: usize,
    },
    /// The van Rossum time constant must be a positive, finite number of control updates.
    #[error(
        "the van Rossum time constant must be positive and finite, found {}",
        crate::numeric::Readable(*.0)
    )]
    VanRossumTau(f64),
    /// Spike trains and transfer entropy need at least two control updates.
    #[error(
        "{steps} steps with control_every = {control_every} give {updates} control update(s); \
         a lesion study needs at least 2"
    )]
    TooFewUpdates {
        /// Episode steps.
        steps: usize,
        /// Control cadence.
        control_every: usize,
        /// Control updates that gives.
        updates: usize,
    },
    /// An episode could not be evaluated.
    #[error(transparent)]
    Evaluate(#[from] EvaluateError),
    /// The telemetry observer of an open-loop run could not be built or driven.
    #[error(transparent)]
    Control(#[from] ControlError),
    /// A file or directory could not be written.
    #[error("cannot write {}: {source}", path.display())]
    Write {
        /// The file or directory.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// A CSV file could not be written.
    #[error("cannot write {}: {source}", path.display())]
    Csv {
        /// The file.
        path: PathBuf,
        /// Why.
        source: csv::Error,
    },
}
