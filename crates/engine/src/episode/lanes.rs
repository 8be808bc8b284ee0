//! The one episode loop (docs/control.md §6): any number of worlds stepped together, one
//! controller and genome per world. A lone simulation is a batch of one ([`Lone`]); the
//! lockstep batch that lets the physics use SIMD across worlds is another. Every lane is bit
//! for bit the episode it would be alone: lanes share nothing but the step count.

use std::sync::atomic::{AtomicBool, Ordering};

use crate::control::telemetry::{self, ActuatorAxis};
use crate::control::{clip_action, Controller};
use crate::step_ranges::StepRanges;

use super::{
    check_description, first_non_finite, non_finite_outcome, score, Body, EpisodeError,
    EpisodeOutcome, EpisodeRecord, EpisodeSettings, Termination,
};

/// What the episode loop needs from worlds stepped together ("lanes"), all holding the
/// same robot. Points are the robot's own point masses (robot-local indices), positions are
/// in voxel units.
pub trait Bodies {
    /// Number of worlds stepped together.
    fn lanes(&self) -> usize;
    /// Number of robot point masses (the same in every lane).
    fn point_count(&self) -> usize;
    /// Number of actuators (the action length).
    fn actuator_count(&self) -> usize;
    /// Per actuator, in action order, its corner point indices `[TL, TR, BL, BR]`.
    fn actuator_corners(&self) -> Vec<[usize; 4]>;
    /// Per actuator, in action order, which edge pair it drives (for recorded lengths).
    fn actuator_axes(&self) -> Vec<ActuatorAxis>;
    /// Writes the current positions of lane `lane`'s robot into `xs`, `ys`.
    fn read_positions(&self, lane: usize, xs: &mut [f64], ys: &mut [f64]);
    /// Sets lane `lane`'s actuator targets until the next call.
    fn set_action(&mut self, lane: usize, action: &[f64]);
    /// One physics step of every lane; `self_collided[lane]` says whether EvoGym's
    /// self-collision abort fired in it.
    fn step(&mut self, self_collided: &mut [bool]);
}

/// A single [`Body`] as a batch of one.
pub struct Lone<'a, B: Body + ?Sized>(pub &'a mut B);

impl<B: Body + ?Sized> Bodies for Lone<'_, B> {
    fn lanes(&self) -> usize {
        1
    }

    fn point_count(&self) -> usize {
        self.0.point_count()
    }

    fn actuator_count(&self) -> usize {
        self.0.actuator_count()
    }

    fn actuator_corners(&self) -> Vec<[usize; 4]> {
        self.0.actuator_corners()
    }

    fn actuator_axes(&self) -> Vec<ActuatorAxis> {
        self.0.actuator_axes()
    }

    fn read_positions(&self, _lane: usize, xs: &mut [f64], ys: &mut [f64]) {
        self.0.read_positions(xs, ys);
    }

    fn set_action(&mut self, _lane: usize, action: &[f64]) {
        self.0.set_action(action);
    }

    fn step(&mut self, self_collided: &mut [bool]) {
        self_collided[0] = self.0.step();
    }
}

/// Runs one episode per lane of `bodies`, lane `i` with `controllers[i]` and `genomes[i]`,
/// and scores each (docs/control.md §6, §9). Outcomes come in lane order.
///
/// With `settings.record`, each lane keeps its per-step [`EpisodeRecord`] and
/// `observer(lane, record, rows)` hears, as it grows, that the first `rows` rows are
/// complete: row `t`'s positions, the action in force from `t` on (the last row shows the
/// last action) and the control update at step `t`, if any. Every row is announced exactly
/// once, in order; the last call for a lane announces them all. Without a record the
/// observer is never called.
///
/// `cancel` is looked at before every step: once it is set, the loop returns `Ok(None)`
/// within one step of every lane. A NaN or infinite position ends that lane's episode with
/// [`Termination::NonFinitePosition`] and [`super::WORST_FITNESS`] (the other lanes go
/// on); it is not an error. Buffers are allocated up front; the step loop allocates
/// nothing.
pub fn run_lanes<B, C>(
    bodies: &mut B,
    controllers: &mut [&mut C],
    genomes: &[&[f64]],
    settings: &EpisodeSettings,
    observer: &mut dyn FnMut(usize, &EpisodeRecord, usize),
    cancel: Option<&AtomicBool>,
) -> Result<Option<Vec<EpisodeOutcome>>, EpisodeError>
where
    B: Bodies + ?Sized,
    C: Controller + ?Sized,
{
    let lanes = bodies.lanes();
    assert!(
        controllers.len() == lanes && genomes.len() == lanes,
        "one controller and one genome per lane"
    );
    if settings.control_every == 0 {
        return Err(EpisodeError::ControlEvery(settings.control_every));
    }
    let n = bodies.point_count();
    let actuator_count = bodies.actuator_count();
    if n == 0 {
        return Err(EpisodeError::NoPoints);
    }
    for controller in controllers.iter() {
        if controller.actuator_count() != actuator_count {
            return Err(EpisodeError::ActuatorCount {
                body: actuator_count,
                controller: controller.actuator_count(),
            });
        }
    }
    let (corners, axes) = if settings.record {
        let probe = controllers.first().map(|c| c.probe());
        settings.check_record_memory(
            lanes,
            n,
            actuator_count,
            probe.map_or(0, |p| p.inputs_per_actuator),
            probe.map_or(0, |p| p.neurons_per_actuator),
        )?;
        let corners = bodies.actuator_corners();
        let axes = bodies.actuator_axes();
        check_description("corners", actuator_count, corners.len())?;
        check_description("axes", actuator_count, axes.len())?;
        (corners, axes)
    } else {
        (Vec::new(), Vec::new())
    };
    let lane_of = |lane: usize| lane * n..(lane + 1) * n;

    let (mut xs, mut ys) = (vec![0.0; n * lanes], vec![0.0; n * lanes]);
    let mut outcomes: Vec<Option<EpisodeOutcome>> = vec![None; lanes];
    let mut records: Vec<Option<EpisodeRecord>> = (0..lanes)
        .map(|_| {
            settings
                .record
                .then(|| EpisodeRecord::with_capacity(settings, n, actuator_count))
        })
        .collect();
    let updates = settings.control_updates();
    for lane in 0..lanes {
        let range = lane_of(lane);
        let (x, y) = (&mut xs[range.clone()], &mut ys[range]);
        bodies.read_positions(lane, x, y);
        if let Some(record) = &mut records[lane] {
            record.push_positions(x, y, &corners, &axes);
        }
        if let Some(point) = first_non_finite(x, y) {
            let record = records[lane].take();
            if let Some(record) = &record {
                observer(lane, record, 1);
            }
            outcomes[lane] = Some(non_finite_outcome(0, point, 0, StepRanges::new(), record));
            continue;
        }
        let controller = &mut controllers[lane];
        controller.reset(genomes[lane], x, y)?;
        controller.reserve_updates(updates);
        if let Some(record) = &mut records[lane] {
            record.reserve_probe_rows(controller.probe(), updates);
        }
    }
    let (initial_xs, initial_ys) = (xs.clone(), ys.clone());

    let mut actions = vec![0.0; actuator_count];
    let mut collided = vec![false; lanes];
    let mut control_updates = 0;
    let mut self_collisions: Vec<StepRanges> = (0..lanes).map(|_| StepRanges::new()).collect();
    for step in 0..settings.steps {
        if outcomes.iter().all(Option::is_some) {
            break;
        }
        if cancel.is_some_and(|flag| flag.load(Ordering::Relaxed)) {
            return Ok(None);
        }
        let update = step.is_multiple_of(settings.control_every);
        for lane in 0..lanes {
            if outcomes[lane].is_some() {
                continue;
            }
            if update {
                let range = lane_of(lane);
                let controller = &mut controllers[lane];
                controller.act(step, &xs[range.clone()], &ys[range], &mut actions)?;
                // The loop's own clip (docs/control.md §6) holds whatever the controller
                // returned to the range.
                for action in &mut actions {
                    *action = clip_action(*action);
                }
                bodies.set_action(lane, &actions);
                if let Some(record) = &mut records[lane] {
                    record.push_update(step, controller.probe());
                }
            }
            if let Some(record) = &mut records[lane] {
                // The action in force: the one just set, or the one held since the last
                // update (the record's previous row).
                if !update {
                    let held = record.actions.len() - actuator_count;
                    record.actions.extend_from_within(held..);
                } else {
                    record.actions.extend_from_slice(&actions);
                }
                observer(lane, record, step + 1);
            }
        }
        if update {
            control_updates += 1;
        }
        bodies.step(&mut collided);
        for lane in 0..lanes {
            if outcomes[lane].is_some() {
                continue;
            }
            if collided[lane] {
                self_collisions[lane].push(step);
            }
            let range = lane_of(lane);
            let (x, y) = (&mut xs[range.clone()], &mut ys[range]);
            bodies.read_positions(lane, x, y);
            if let Some(record) = &mut records[lane] {
                record.self_collision.push(collided[lane]);
                record.push_positions(x, y, &corners, &axes);
            }
            if let Some(point) = first_non_finite(x, y) {
                let record = records[lane].take();
                if let Some(record) = &record {
                    observer(lane, record, step + 2);
                }
                outcomes[lane] = Some(non_finite_outcome(
                    step + 1,
                    point,
                    control_updates,
                    std::mem::take(&mut self_collisions[lane]),
                    record,
                ));
            }
        }
    }

    let outcomes = outcomes
        .into_iter()
        .enumerate()
        .map(|(lane, outcome)| {
            outcome.unwrap_or_else(|| {
                let record = records[lane].take();
                if let Some(record) = &record {
                    observer(lane, record, settings.steps + 1);
                }
                let range = lane_of(lane);
                let first = (&initial_xs[range.clone()], &initial_ys[range.clone()]);
                let last = (&xs[range.clone()], &ys[range]);
                let feet = telemetry::bottom_row_points(first.1);
                let score = score(first, last, &feet, settings.fall_penalty);
                EpisodeOutcome {
                    fitness: score.fitness,
                    displacement: score.displacement,
                    fall_penalty_applied: score.fall_penalty_applied,
                    termination: Termination::Completed,
                    steps_taken: settings.steps,
                    control_updates,
                    self_collisions: std::mem::take(&mut self_collisions[lane]),
                    record,
                }
            })
        })
        .collect();
    Ok(Some(outcomes))
}
