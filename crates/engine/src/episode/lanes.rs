//! The episode loop of the controllers (docs/control.md §6): any number of worlds stepped
//! together, one controller and genome per world, driving the one [`Stepper`]. Every lane is
//! bit for bit the episode it would be alone: lanes share nothing but the step count.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use crate::control::Controller;
use crate::step_ranges::StepRanges;
use crate::task::Task;

use super::{
    check_description, non_finite_outcome, Bodies, EpisodeError, EpisodeOutcome, EpisodeRecord,
    EpisodeSettings, Stepper, Termination,
};

/// Runs one episode of `task` per lane of `bodies`, lane `i` with `controllers[i]` and
/// `genomes[i]`, and scores each (docs/control.md §6, §9). Outcomes come in lane order.
///
/// The controllers are asked for actions every `settings.control_every` steps, which hold
/// in between; the episode runs `settings.steps` steps, or ends early in a lane whose
/// positions become NaN or infinite ([`Termination::NonFinitePosition`],
/// [`super::WORST_FITNESS`]; the other lanes go on; it is not an error) or whose task
/// terminates it ([`Termination::Task`]).
///
/// With `settings.record`, each lane keeps its per-step [`EpisodeRecord`] and
/// `observer(lane, record, rows)` hears, as it grows, that the first `rows` rows are
/// complete: row `t`'s positions and fitness so far, the action in force from `t` on (the
/// last row shows the last action) and the control update at step `t`, if any. Every row is
/// announced exactly once, in order; the last call for a lane announces them all. Without
/// a record the observer is never called.
///
/// `cancel` is looked at before every step: once it is set, the loop returns `Ok(None)`
/// within one step of every lane. Buffers are allocated up front; the step loop allocates
/// nothing.
pub fn run_lanes<B, C>(
    bodies: &mut B,
    task: &Arc<dyn Task>,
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

    let mut stepper = Stepper::new(bodies, Arc::clone(task), Some(settings.steps))?;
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
        let (x, y) = stepper.positions(lane);
        if let Some(record) = &mut records[lane] {
            record.push_positions(x, y, &corners, &axes, stepper.score(lane).fitness);
        }
        if let Some(point) = stepper.last_steps()[lane].non_finite {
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

    let mut actions = vec![0.0; actuator_count];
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
                let (x, y) = stepper.positions(lane);
                let controller = &mut controllers[lane];
                controller.act(step, x, y, &mut actions)?;
                // The stepper clips whatever the controller returned to the action range.
                stepper.set_action(bodies, lane, &actions);
                if let Some(record) = &mut records[lane] {
                    record.push_update(step, controller.probe());
                }
            }
            if let Some(record) = &mut records[lane] {
                record.actions.extend_from_slice(stepper.action(lane));
                observer(lane, record, step + 1);
            }
        }
        if update {
            control_updates += 1;
        }
        stepper.step(bodies);
        for lane in 0..lanes {
            if outcomes[lane].is_some() {
                continue;
            }
            let done = stepper.last_steps()[lane];
            if done.self_collision {
                self_collisions[lane].push(step);
            }
            if let Some(record) = &mut records[lane] {
                let (x, y) = stepper.positions(lane);
                record.self_collision.push(done.self_collision);
                record.push_positions(x, y, &corners, &axes, stepper.score(lane).fitness);
            }
            let termination = match done.non_finite {
                Some(point) => Some(Termination::NonFinitePosition {
                    after_steps: step + 1,
                    point,
                }),
                None if done.terminated => Some(Termination::Task {
                    after_steps: step + 1,
                }),
                None => None,
            };
            match termination {
                Some(Termination::NonFinitePosition { after_steps, point }) => {
                    let record = records[lane].take();
                    if let Some(record) = &record {
                        observer(lane, record, step + 2);
                    }
                    outcomes[lane] = Some(non_finite_outcome(
                        after_steps,
                        point,
                        control_updates,
                        std::mem::take(&mut self_collisions[lane]),
                        record,
                    ));
                }
                Some(termination) => {
                    outcomes[lane] = Some(completed_outcome(
                        &stepper,
                        lane,
                        termination,
                        step + 1,
                        control_updates,
                        &mut self_collisions[lane],
                        &mut records[lane],
                        observer,
                    ));
                }
                None => {}
            }
        }
    }

    let outcomes = outcomes
        .into_iter()
        .enumerate()
        .map(|(lane, outcome)| {
            outcome.unwrap_or_else(|| {
                completed_outcome(
                    &stepper,
                    lane,
                    Termination::Completed,
                    settings.steps,
                    control_updates,
                    &mut self_collisions[lane],
                    &mut records[lane],
                    observer,
                )
            })
        })
        .collect();
    Ok(Some(outcomes))
}

/// The outcome of lane `lane` of an episode that ended after `steps_taken` steps with
/// finite positions: the task's score of where it ended. Announces its last record rows.
#[allow(clippy::too_many_arguments)]
fn completed_outcome(
    stepper: &Stepper,
    lane: usize,
    termination: Termination,
    steps_taken: usize,
    control_updates: usize,
    self_collisions: &mut StepRanges,
    record: &mut Option<EpisodeRecord>,
    observer: &mut dyn FnMut(usize, &EpisodeRecord, usize),
) -> EpisodeOutcome {
    let record = record.take();
    if let Some(record) = &record {
        observer(lane, record, steps_taken + 1);
    }
    let score = stepper.score(lane);
    EpisodeOutcome {
        fitness: score.fitness,
        displacement: score.displacement,
        fall_penalty_applied: score.fall_penalty_applied,
        termination,
        steps_taken,
        control_updates,
        self_collisions: std::mem::take(self_collisions),
        record,
    }
}
