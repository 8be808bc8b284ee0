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

pub mod matrix;
pub mod measures;
pub mod silence;
pub mod transfer_entropy;

pub use matrix::LabelledMatrix;
pub use silence::{LesionMode, Lesioned, NEUTRAL_ACTION};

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
}
