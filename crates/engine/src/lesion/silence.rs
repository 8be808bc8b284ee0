//! Silencing one actuator's network: a [`Controller`] wrapper that runs the inner controller
//! unchanged and overrides one actuator's action.
//!
//! The silenced network keeps running: it still reads its own telemetry and updates its
//! neurons, so the episode record shows its inputs and its (now disconnected) spikes. Only
//! its output is cut: the action sent to its actuator is the lesion's fixed value.

use serde::{Deserialize, Serialize};

use super::LesionError;
use crate::control::{clip_action, ControlError, ControlProbe, Controller, REST_ACTION};

/// The action of the `neutral` lesion: the actuator's rest length (no contraction or expansion).
pub const NEUTRAL_ACTION: f64 = 1.0;

/// Which fixed value replaces the silenced actuator's action, for the whole episode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LesionMode {
    /// The action the intact network commands at the first control update (step 0), held for
    /// the whole episode. The lesion starts at step 0, so "its last value" before the lesion
    /// is this first command: with `scale_inputs` every input is 1.0 there, so it is fixed by
    /// the genome alone (1.6 if the output neuron fires on the undeformed body, else 0.6).
    Hold,
    /// [`NEUTRAL_ACTION`] (1.0, the rest length) at every control update.
    Neutral,
    /// [`REST_ACTION`] (0.6): the action of a network that never spikes.
    NoSpike,
}

impl LesionMode {
    /// The name used on the command line and in outputs (`hold`, `neutral`, `no-spike`).
    pub fn name(self) -> &'static str {
        match self {
            LesionMode::Hold => "hold",
            LesionMode::Neutral => "neutral",
            LesionMode::NoSpike => "no-spike",
        }
    }

    /// The action the mode imposes regardless of the network, or `None` for [`LesionMode::Hold`]
    /// (which takes it from the first control update).
    pub fn fixed_action(self) -> Option<f64> {
        match self {
            LesionMode::Hold => None,
            LesionMode::Neutral => Some(NEUTRAL_ACTION),
            LesionMode::NoSpike => Some(REST_ACTION),
        }
    }

    /// One sentence saying what the mode does, for summaries.
    pub fn description(self) -> &'static str {
        match self {
            LesionMode::Hold => {
                "the silenced actuator keeps the action its network commanded at the first \
                 control update (step 0) for the whole episode"
            }
            LesionMode::Neutral => "the silenced actuator is held at 1.0 (its rest length)",
            LesionMode::NoSpike => {
                "the silenced actuator is held at 0.6, the action of a network that never spikes"
            }
        }
    }
}

/// A controller with one actuator's output cut (see the module docs).
#[derive(Debug, Clone)]
pub struct Lesioned<C> {
    inner: C,
    actuator: usize,
    mode: LesionMode,
    /// The action in force for the silenced actuator; `None` until the first control update
    /// of an episode.
    held: Option<f64>,
}

impl<C: Controller> Lesioned<C> {
    /// Wraps `inner`, silencing `actuator` (action order) with `mode`.
    pub fn new(inner: C, actuator: usize, mode: LesionMode) -> Result<Self, LesionError> {
        let actuator_count = inner.actuator_count();
        if actuator >= actuator_count {
            return Err(LesionError::ActuatorOutOfRange {
                actuator,
                actuator_count,
            });
        }
        Ok(Self {
            inner,
            actuator,
            mode,
            held: None,
        })
    }

    /// The silenced actuator.
    pub fn actuator(&self) -> usize {
        self.actuator
    }

    /// The lesion mode.
    pub fn mode(&self) -> LesionMode {
        self.mode
    }

    /// The action imposed on the silenced actuator in the current episode, once its first
    /// control update has run.
    pub fn held_action(&self) -> Option<f64> {
        self.held
    }

    /// The wrapped controller (its logs include the silenced network's internal activity).
    pub fn inner(&self) -> &C {
        &self.inner
    }

    /// Unwraps the controller.
    pub fn into_inner(self) -> C {
        self.inner
    }
}

impl<C: Controller> Controller for Lesioned<C> {
    fn actuator_count(&self) -> usize {
        self.inner.actuator_count()
    }

    fn genome_len(&self) -> usize {
        self.inner.genome_len()
    }

    fn reset(&mut self, genome: &[f64], xs: &[f64], ys: &[f64]) -> Result<(), ControlError> {
        self.held = None;
        self.inner.reset(genome, xs, ys)
    }

    fn act(
        &mut self,
        step_index: usize,
        xs: &[f64],
        ys: &[f64],
        actions: &mut [f64],
    ) -> Result<(), ControlError> {
        if actions.len() != self.actuator_count() {
            return Err(ControlError::ActionCount {
                expected: self.actuator_count(),
                found: actions.len(),
            });
        }
        self.inner.act(step_index, xs, ys, actions)?;
        let commanded = clip_action(actions[self.actuator]);
        let imposed = *self
            .held
            .get_or_insert_with(|| self.mode.fixed_action().unwrap_or(commanded));
        actions[self.actuator] = imposed;
        Ok(())
    }

    fn reserve_updates(&mut self, updates: usize) {
        self.inner.reserve_updates(updates);
    }

    fn probe(&self) -> ControlProbe<'_> {
        self.inner.probe()
    }
}
