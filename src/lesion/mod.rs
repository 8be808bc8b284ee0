//! Lesion experiments: which actuators "talk" through the body (morphological communication).
//!
//! Rieffel's test: silence one module's output and measure how much a distant module's
//! network changes. For an evolved genome the study runs the intact episode and one episode
//! per actuator with that actuator's output cut, then compares every network's
//! inputs, output and spike trains against the intact run ([`measures`]), and estimates the
//! information flow between the intact networks' spike trains ([`transfer_entropy`]).
//!
//! - [`measures`]: mean absolute difference, spike-difference fraction, van Rossum distance.
//! - [`transfer_entropy`]: transfer entropy between binary spike trains.
//! - [`matrix`]: a matrix with labelled axes (lesioned × affected, source × target).

pub mod matrix;
pub mod measures;
pub mod transfer_entropy;

pub use matrix::LabelledMatrix;
