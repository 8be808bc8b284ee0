//! The open-loop sine controller (docs/control.md §8): one wave per actuator, no telemetry,
//! no state. An alternative to the SNN behind the same [`Controller`] interface.

use std::f64::consts::PI;

use crate::control::{check_genome, clip_action, ControlError, Controller, GenomeLengthMismatch};

/// Genes per actuator: frequency, amplitude, phase.
pub const GENES_PER_ACTUATOR: usize = 3;

/// Frames per second of the published videos; the wave's clock is `step / FRAME_RATE`.
pub const FRAME_RATE: f64 = 50.0;

/// Frequency of the historic starting mean.
pub const HISTORIC_FREQUENCY: f64 = 0.1;
/// Amplitude of the historic starting mean.
pub const HISTORIC_AMPLITUDE: f64 = 1.0;
/// Phase of the historic starting mean.
pub const HISTORIC_PHASE: f64 = 0.0;

/// One wave per actuator: `clip(A·sin(2π·f·t + φ) + offset, 0.6, 1.6)` with `t = step / 50`.
#[derive(Debug, Clone)]
pub struct SineController {
    actuator_count: usize,
    offset: f64,
    /// `[f, A, φ]` per actuator, loaded at reset; `None` before.
    waves: Option<Vec<[f64; 3]>>,
}

impl SineController {
    /// A controller for `actuator_count` actuators whose waves are centred on `offset`
    /// (0.0 as published; 1.1 centres them in the action range).
    pub fn new(actuator_count: usize, offset: f64) -> Result<Self, ControlError> {
        if actuator_count == 0 {
            return Err(ControlError::NoActuators);
        }
        Ok(Self {
            actuator_count,
            offset,
            waves: None,
        })
    }

    /// The wave centre.
    pub fn offset(&self) -> f64 {
        self.offset
    }

    /// The historic starting mean `[0.1, 1, 0]` per actuator, in genome layout.
    pub fn historic_mean(actuator_count: usize) -> Vec<f64> {
        [HISTORIC_FREQUENCY, HISTORIC_AMPLITUDE, HISTORIC_PHASE].repeat(actuator_count)
    }
}

impl Controller for SineController {
    fn actuator_count(&self) -> usize {
        self.actuator_count
    }

    fn genome_len(&self) -> usize {
        GENES_PER_ACTUATOR * self.actuator_count
    }

    fn reset(&mut self, genome: &[f64], _xs: &[f64], _ys: &[f64]) -> Result<(), ControlError> {
        check_genome(genome, self.genome_len(), || {
            GenomeLengthMismatch::sine_basis(self.actuator_count)
        })?;
        self.waves = Some(
            genome
                .chunks_exact(GENES_PER_ACTUATOR)
                .map(|wave| [wave[0], wave[1], wave[2]])
                .collect(),
        );
        Ok(())
    }

    fn act(
        &mut self,
        step_index: usize,
        _xs: &[f64],
        _ys: &[f64],
        actions: &mut [f64],
    ) -> Result<(), ControlError> {
        let waves = self.waves.as_ref().ok_or(ControlError::NotReset)?;
        if actions.len() != self.actuator_count {
            return Err(ControlError::ActionCount {
                expected: self.actuator_count,
                found: actions.len(),
            });
        }
        let t = step_index as f64 / FRAME_RATE;
        for (action, &[frequency, amplitude, phase]) in actions.iter_mut().zip(waves) {
            *action =
                clip_action(amplitude * (2.0 * PI * frequency * t + phase).sin() + self.offset);
        }
        Ok(())
    }
}
