//! Episodes (docs/control.md §6) and their fitness (docs/control.md §9, §9.1).
//!
//! One [`Stepper`] advances every episode: it steps any [`Bodies`] (the physics' lockstep
//! batch, one world or several), clips actions, and hears per step the
//! [task](crate::task)'s reward, its termination and the truncation at the step limit. The
//! controllers' loop ([`run_lanes`]) drives it with one [`crate::control::Controller`] per
//! world, queried every `control_every` steps, the actions held in between, and scores each
//! lane with the task; the Python environments drive it one step at a time. The per-step
//! [`EpisodeRecord`] is optional and can be watched while it grows.

mod bodies;
mod lanes;
mod record;
mod stepper;

pub use bodies::Bodies;
pub use lanes::run_lanes;
pub use record::EpisodeRecord;
pub use stepper::{LaneStep, Stepper};

use serde::{Deserialize, Serialize};

use crate::control::ControlError;
use crate::limits::MAX_RECORD_MEMORY;
use crate::numeric::{bytes, numpy_mean};
use crate::step_ranges::StepRanges;

/// Distance to the far end of the standard 100-voxel platform: a robot that does not move
/// scores this.
pub const TARGET_DISTANCE: f64 = 100.0;
/// Fitness of an episode whose positions became NaN or infinite (fitness is minimised).
pub const WORST_FITNESS: f64 = f64::INFINITY;
/// `feet_up`: a bottom-row point ending higher than this (voxel units) counts as fallen over.
pub const FEET_UP_HEIGHT: f64 = 1.6;
/// `feet_up_unless_airborne`: a mean rise above this (voxel units) counts as a jump.
pub const AIRBORNE_RISE: f64 = 0.6;

/// The optional fall penalty of docs/control.md §9.1, tested on the final positions only.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FallPenalty {
    /// No penalty (HEAD and the paper's Methods formula).
    #[default]
    None,
    /// A bottom-row point ending above [`FEET_UP_HEIGHT`] voids the displacement.
    FeetUp,
    /// As `FeetUp`, except for a robot whose mean height rose by more than [`AIRBORNE_RISE`].
    FeetUpUnlessAirborne,
}

/// How one episode is run.
#[derive(Debug, Clone, PartialEq)]
pub struct EpisodeSettings {
    /// Physics steps T.
    pub steps: usize,
    /// Cadence k ≥ 1: a control update at every step with `step % k == 0`.
    pub control_every: usize,
    /// Keep a per-step [`EpisodeRecord`].
    pub record: bool,
}

impl EpisodeSettings {
    /// Number of control updates a full episode makes: ⌈T / k⌉ (steps 0, k, 2k, …).
    pub fn control_updates(&self) -> usize {
        self.steps.div_ceil(self.control_every.max(1))
    }

    /// Bytes the per-step [`EpisodeRecord`] of a full episode takes, for a body of
    /// `point_count` points and `actuator_count` actuators whose networks have `inputs` inputs
    /// and `neurons` neurons each (0 for open-loop controllers). Saturates instead of
    /// overflowing.
    pub fn record_bytes(
        &self,
        point_count: usize,
        actuator_count: usize,
        inputs: usize,
        neurons: usize,
    ) -> u64 {
        let n = |value: usize| value as u64;
        // Positions, lengths and the fitness so far per row, an action and a flag per step;
        // per control update its step, raw and fed inputs, and spikes, levels and thresholds.
        let per_row = 8 * (2 * n(point_count) + n(actuator_count) + 1);
        let per_step = 8 * n(actuator_count) + 1;
        let per_update = n(actuator_count)
            .saturating_mul(n(inputs).saturating_mul(2) + n(neurons).saturating_mul(3))
            .saturating_mul(8)
            .saturating_add(8);
        let rows = n(self.steps).saturating_add(1);
        rows.saturating_mul(per_row)
            .saturating_add(n(self.steps).saturating_mul(per_step))
            .saturating_add(n(self.control_updates()).saturating_mul(per_update))
    }

    /// Refuses, before anything is allocated, to keep `episodes` per-step records of this
    /// episode at once when they would need more than [`MAX_RECORD_MEMORY`] (arguments as
    /// for [`EpisodeSettings::record_bytes`]).
    pub fn check_record_memory(
        &self,
        episodes: usize,
        point_count: usize,
        actuator_count: usize,
        inputs: usize,
        neurons: usize,
    ) -> Result<(), EpisodeError> {
        let one = self.record_bytes(point_count, actuator_count, inputs, neurons);
        let total = one.saturating_mul(episodes as u64);
        if total <= MAX_RECORD_MEMORY {
            return Ok(());
        }
        let per_step = one / (self.steps as u64).max(1);
        let budget = MAX_RECORD_MEMORY / (episodes as u64).max(1);
        Err(EpisodeError::RecordTooLarge {
            episodes,
            steps: self.steps,
            bytes: total,
            max_steps: usize::try_from((budget / per_step.max(1)).saturating_sub(1))
                .unwrap_or(usize::MAX),
        })
    }
}

/// How an episode ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Termination {
    /// All steps were taken.
    Completed,
    /// The task ended the episode before its last step (EvoGym's `terminated`).
    Task {
        /// Steps taken.
        after_steps: usize,
    },
    /// A position became NaN or infinite; the episode stopped there with [`WORST_FITNESS`].
    NonFinitePosition {
        /// Steps taken when it was seen (0: already in the initial positions).
        after_steps: usize,
        /// The first offending point.
        point: usize,
    },
}

/// The fitness of an episode and how it came about.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Score {
    /// `100 − dx` (minimised), 100 when the fall penalty applies.
    pub fitness: f64,
    /// dx: mean final x minus mean initial x of all robot points, before any penalty.
    pub displacement: f64,
    /// True if the fall penalty voided the displacement.
    pub fall_penalty_applied: bool,
}

/// The result of one episode.
#[derive(Debug, Clone, PartialEq)]
pub struct EpisodeOutcome {
    /// Fitness (minimised); [`WORST_FITNESS`] if the positions became non-finite.
    pub fitness: f64,
    /// dx before any penalty (NaN if the positions became non-finite).
    pub displacement: f64,
    /// True if the fall penalty voided the displacement.
    pub fall_penalty_applied: bool,
    /// Whether all steps ran.
    pub termination: Termination,
    /// Physics steps taken.
    pub steps_taken: usize,
    /// Control updates made.
    pub control_updates: usize,
    /// The steps (t -> t + 1) in which the body reported EvoGym's self-collision abort: the
    /// robot does not move in them. The published loop ignores it, and so does the runner;
    /// it is reported so it can be noticed.
    pub self_collisions: StepRanges,
    /// The per-step record, if requested.
    pub record: Option<EpisodeRecord>,
}

/// Why an episode could not be run at all.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EpisodeError {
    /// The cadence must be at least 1.
    #[error("control_every must be at least 1, found {0}")]
    ControlEvery(usize),
    /// Body and controller disagree on the number of actuators.
    #[error("the body has {body} actuators but the controller drives {controller}")]
    ActuatorCount {
        /// Actuators of the body.
        body: usize,
        /// Actuators of the controller.
        controller: usize,
    },
    /// The body's per-actuator description does not have one entry per actuator.
    #[error("the body lists {found} actuator {what} for {expected} actuators")]
    BodyDescription {
        /// Which list (`corners` or `axes`).
        what: &'static str,
        /// Actuators.
        expected: usize,
        /// Entries found.
        found: usize,
    },
    /// A robot without points has no position to score.
    #[error("the body has no point masses")]
    NoPoints,
    /// The per-step records asked for would not fit in [`MAX_RECORD_MEMORY`].
    #[error("{}", record_limit_message(*.episodes, *.steps, *.bytes, *.max_steps))]
    RecordTooLarge {
        /// Records kept at once.
        episodes: usize,
        /// Steps of each.
        steps: usize,
        /// Their estimated size.
        bytes: u64,
        /// The longest episode whose records would fit.
        max_steps: usize,
    },
    /// The controller rejected the genome or the body.
    #[error(transparent)]
    Control(#[from] ControlError),
}

fn record_limit_message(episodes: usize, steps: usize, needed: u64, max_steps: usize) -> String {
    let records = if episodes == 1 {
        "a per-step episode record".to_owned()
    } else {
        format!("{episodes} per-step episode records")
    };
    format!(
        "{records} of {steps} steps would need about {}, more than the limit of {} \
         (limits::MAX_RECORD_MEMORY); at most {max_steps} steps fit for this robot",
        bytes(needed),
        bytes(MAX_RECORD_MEMORY)
    )
}

/// Fitness of an episode from its initial and final positions (docs/control.md §9, §9.1):
/// `100 − dx`, with dx voided (set to 0) when the chosen fall penalty applies. `feet` are
/// the bottom-row points.
pub fn score(
    initial: (&[f64], &[f64]),
    last: (&[f64], &[f64]),
    feet: &[usize],
    penalty: FallPenalty,
) -> Score {
    let displacement = numpy_mean(last.0) - numpy_mean(initial.0);
    let feet_up = || feet.iter().any(|&point| last.1[point] > FEET_UP_HEIGHT);
    let airborne = || numpy_mean(last.1) - numpy_mean(initial.1) > AIRBORNE_RISE;
    let fall_penalty_applied = match penalty {
        FallPenalty::None => false,
        FallPenalty::FeetUp => feet_up(),
        FallPenalty::FeetUpUnlessAirborne => feet_up() && !airborne(),
    };
    let credited = if fall_penalty_applied {
        0.0
    } else {
        displacement
    };
    Score {
        fitness: TARGET_DISTANCE - credited,
        displacement,
        fall_penalty_applied,
    }
}

pub(crate) fn check_description(
    what: &'static str,
    expected: usize,
    found: usize,
) -> Result<(), EpisodeError> {
    if expected == found {
        Ok(())
    } else {
        Err(EpisodeError::BodyDescription {
            what,
            expected,
            found,
        })
    }
}

/// The first point whose position is NaN or infinite.
pub(crate) fn first_non_finite(xs: &[f64], ys: &[f64]) -> Option<usize> {
    xs.iter()
        .zip(ys)
        .position(|(x, y)| !x.is_finite() || !y.is_finite())
}

/// The outcome of an episode stopped by a non-finite position.
pub(crate) fn non_finite_outcome(
    after_steps: usize,
    point: usize,
    control_updates: usize,
    self_collisions: StepRanges,
    record: Option<EpisodeRecord>,
) -> EpisodeOutcome {
    EpisodeOutcome {
        fitness: WORST_FITNESS,
        displacement: f64::NAN,
        fall_penalty_applied: false,
        termination: Termination::NonFinitePosition { after_steps, point },
        steps_taken: after_steps,
        control_updates,
        self_collisions,
        record,
    }
}
