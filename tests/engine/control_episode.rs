//! The episode runner and the fitness (docs/control.md §6, §9, §9.1), on a mock body.

use crate::support::control::{
    run_episode, run_penalised, seeded_genome, snn_settings, InchwormBody,
};
use spikewalk_engine::config::Config;
use spikewalk_engine::control::{
    ControlError, ControlProbe, Controller, SineController, SnnController, SnnInput,
};
use spikewalk_engine::episode::{
    score, Bodies, EpisodeError, EpisodeSettings, FallPenalty, Termination, TARGET_DISTANCE,
    WORST_FITNESS,
};

const STEPS: usize = 1000;
const VOXELS: usize = 4;

/// Wraps a controller and notes the step index of every control update.
struct StepSpy<C> {
    inner: C,
    steps: Vec<usize>,
}

impl<C: Controller> Controller for StepSpy<C> {
    fn actuator_count(&self) -> usize {
        self.inner.actuator_count()
    }
    fn genome_len(&self) -> usize {
        self.inner.genome_len()
    }
    fn reset(&mut self, genome: &[f64], xs: &[f64], ys: &[f64]) -> Result<(), ControlError> {
        self.steps.clear();
        self.inner.reset(genome, xs, ys)
    }
    fn act(
        &mut self,
        step_index: usize,
        xs: &[f64],
        ys: &[f64],
        actions: &mut [f64],
    ) -> Result<(), ControlError> {
        self.steps.push(step_index);
        self.inner.act(step_index, xs, ys, actions)
    }
    fn probe(&self) -> ControlProbe<'_> {
        self.inner.probe()
    }
}

fn snn_controller(body: &InchwormBody) -> SnnController {
    let settings = snn_settings(SnnInput::Corners, true);
    SnnController::new(&body.actuator_corners(), body.point_count(), settings).unwrap()
}

fn settings(control_every: usize, record: bool) -> EpisodeSettings {
    EpisodeSettings {
        steps: STEPS,
        control_every,
        record,
    }
}

/// A sine genome that swings every actuator through the whole range once per 50 steps.
fn swinging_sine() -> (SineController, Vec<f64>) {
    let controller = SineController::new(VOXELS, 1.1).unwrap();
    let genome = [1.0, 1.0, 0.0].repeat(VOXELS);
    (controller, genome)
}

fn run_cadence(control_every: usize) -> (Vec<usize>, Vec<usize>, usize, usize) {
    let mut body = InchwormBody::new(VOXELS);
    let mut spy = StepSpy {
        inner: snn_controller(&body),
        steps: Vec::new(),
    };
    let genome = seeded_genome(spy.genome_len(), 7);
    let outcome = run_episode(
        &mut body,
        &mut spy,
        &genome,
        &settings(control_every, false),
    )
    .unwrap();
    assert_eq!(outcome.termination, Termination::Completed);
    assert_eq!(outcome.steps_taken, STEPS);
    assert_eq!(body.steps_taken(), STEPS);
    (
        spy.steps,
        body.set_action_at,
        outcome.control_updates,
        STEPS,
    )
}

#[test]
fn cadence_12_makes_84_control_updates_at_multiples_of_12() {
    let (queried, set, updates, steps) = run_cadence(12);
    let expected: Vec<usize> = (0..steps).step_by(12).collect();
    assert_eq!(updates, 84);
    assert_eq!(queried, expected, "steps the controller was queried at");
    assert_eq!(set, expected, "steps the body received an action at");
    assert_eq!(*queried.last().unwrap(), 996);
    assert_eq!(settings(12, false).control_updates(), 84);
}

#[test]
fn cadence_1_makes_a_control_update_every_step() {
    let (queried, set, updates, steps) = run_cadence(1);
    let expected: Vec<usize> = (0..steps).collect();
    assert_eq!(updates, 1000);
    assert_eq!(queried, expected);
    assert_eq!(set, expected);
}

#[test]
fn action_is_held_between_control_updates() {
    let mut body = InchwormBody::new(VOXELS);
    let mut controller = snn_controller(&body);
    let genome = seeded_genome(controller.genome_len(), 3);
    let outcome = run_episode(&mut body, &mut controller, &genome, &settings(12, true)).unwrap();
    let record = outcome.record.unwrap();
    for step in 0..STEPS {
        let last_update = step - step % 12;
        assert_eq!(
            record.action(step),
            record.action(last_update),
            "step {step}"
        );
    }
    for (update, set) in body.actions_set.iter().enumerate() {
        assert_eq!(set.as_slice(), record.action(12 * update));
    }
}

#[test]
fn same_genome_gives_the_same_fitness_bit_for_bit() {
    let genome_a = seeded_genome(VOXELS * 9, 21);
    let genome_b = seeded_genome(VOXELS * 9, 22);
    let run = |controller: &mut SnnController, genome: &[f64]| {
        let mut body = InchwormBody::new(VOXELS);
        run_episode(&mut body, controller, genome, &settings(1, false))
            .unwrap()
            .fitness
    };
    let mut first = snn_controller(&InchwormBody::new(VOXELS));
    let mut second = snn_controller(&InchwormBody::new(VOXELS));
    let a1 = run(&mut first, &genome_a);
    let b = run(&mut first, &genome_b);
    let a2 = run(&mut first, &genome_a);
    let a3 = run(&mut second, &genome_a);
    assert_ne!(
        a1.to_bits(),
        b.to_bits(),
        "the mock must make genomes matter"
    );
    assert_eq!(a1.to_bits(), a2.to_bits(), "reset clears all state");
    assert_eq!(a1.to_bits(), a3.to_bits(), "a fresh controller agrees");
}

#[test]
fn fitness_is_100_minus_the_mean_x_displacement() {
    let mut body = InchwormBody::new(VOXELS);
    let (mut controller, genome) = swinging_sine();
    let outcome = run_episode(&mut body, &mut controller, &genome, &settings(1, true)).unwrap();
    let record = outcome.record.as_ref().unwrap();
    let mean = |values: &[f64]| values.iter().sum::<f64>() / values.len() as f64;
    let dx = mean(record.positions(STEPS).0) - mean(record.positions(0).0);
    assert!(dx > 0.5, "the inchworm walks right: dx = {dx}");
    assert!((outcome.displacement - dx).abs() < 1e-9);
    assert_eq!(outcome.fitness, TARGET_DISTANCE - outcome.displacement);
    assert!(!outcome.fall_penalty_applied);
}

#[test]
fn robot_that_does_not_move_scores_100() {
    let mut body = InchwormBody::new(VOXELS);
    // Amplitude 0 around 1.0: every target is the rest length.
    let mut controller = SineController::new(VOXELS, 1.0).unwrap();
    let genome = vec![0.0; controller.genome_len()];
    let outcome = run_episode(&mut body, &mut controller, &genome, &settings(12, false)).unwrap();
    assert_eq!(outcome.fitness, 100.0);
}

#[test]
fn moving_backwards_scores_above_100() {
    let initial_xs = [3.0, 4.0];
    let final_xs = [2.0, 3.0];
    let ys = [1.0, 1.0];
    let scored = score(
        (&initial_xs, &ys),
        (&final_xs, &ys),
        &[0, 1],
        FallPenalty::None,
    );
    assert_eq!(scored.fitness, 101.0);
    assert_eq!(scored.displacement, -1.0);
}

#[test]
fn non_finite_position_ends_the_episode_with_the_worst_fitness() {
    for record in [false, true] {
        let mut body = InchwormBody::new(VOXELS);
        body.nan_after = Some(37);
        let mut controller = snn_controller(&body);
        let genome = seeded_genome(controller.genome_len(), 9);
        let outcome =
            run_episode(&mut body, &mut controller, &genome, &settings(12, record)).unwrap();
        assert_eq!(
            outcome.termination,
            Termination::NonFinitePosition {
                after_steps: 37,
                point: 0
            }
        );
        assert_eq!(outcome.fitness, WORST_FITNESS);
        assert_eq!(outcome.steps_taken, 37);
        assert_eq!(body.steps_taken(), 37, "no step after the NaN");
        assert_eq!(outcome.control_updates, 4, "updates at steps 0, 12, 24, 36");
        if let Some(record) = outcome.record {
            assert_eq!(record.position_rows(), 38);
        }
    }
}

#[test]
fn non_finite_initial_positions_score_worst_without_stepping() {
    let mut body = InchwormBody::new(VOXELS);
    body.nan_after = Some(0);
    let mut controller = snn_controller(&body);
    let genome = seeded_genome(controller.genome_len(), 9);
    let outcome = run_episode(&mut body, &mut controller, &genome, &settings(1, false)).unwrap();
    assert_eq!(outcome.fitness, WORST_FITNESS);
    assert_eq!(outcome.steps_taken, 0);
    assert_eq!(body.steps_taken(), 0);
}

fn penalised(penalty: FallPenalty, lift_all: f64, lift_feet: f64) -> (f64, f64, bool) {
    let mut body = InchwormBody::new(VOXELS);
    body.lift_per_step = lift_all;
    body.feet_lift_per_step = lift_feet;
    let (mut controller, genome) = swinging_sine();
    let outcome = run_penalised(
        &mut body,
        &mut controller,
        &genome,
        &settings(12, false),
        penalty,
    )
    .unwrap();
    (
        outcome.fitness,
        outcome.displacement,
        outcome.fall_penalty_applied,
    )
}

#[test]
fn feet_up_penalty_voids_the_displacement_when_a_foot_ends_above_1_6() {
    // Feet rise 0.001 per step: they end at y = 2.0 (> 1.6), the mean rises by 0.5 only.
    let (fitness, dx, applied) = penalised(FallPenalty::FeetUp, 0.0, 0.001);
    assert!(applied && dx > 0.0);
    assert_eq!(fitness, 100.0);
    let (fitness, _, applied) = penalised(FallPenalty::FeetUpUnlessAirborne, 0.0, 0.001);
    assert!(applied, "a mean rise of 0.5 is not a jump");
    assert_eq!(fitness, 100.0);
    let (fitness, dx, applied) = penalised(FallPenalty::None, 0.0, 0.001);
    assert!(!applied);
    assert_eq!(fitness, 100.0 - dx);
}

#[test]
fn airborne_robot_escapes_the_penalty_only_in_the_unless_airborne_variant() {
    // Everything rises by 1.0: feet at 2.0, mean rise 1.0 > 0.6.
    let (fitness, _, applied) = penalised(FallPenalty::FeetUp, 0.001, 0.0);
    assert!(applied);
    assert_eq!(fitness, 100.0);
    let (fitness, dx, applied) = penalised(FallPenalty::FeetUpUnlessAirborne, 0.001, 0.0);
    assert!(!applied);
    assert_eq!(fitness, 100.0 - dx);
}

#[test]
fn feet_below_the_limit_are_not_penalised() {
    // Feet end at 1.5.
    let (fitness, dx, applied) = penalised(FallPenalty::FeetUp, 0.0, 0.0005);
    assert!(!applied);
    assert_eq!(fitness, 100.0 - dx);
}

#[test]
fn record_holds_positions_actions_lengths_and_neuron_states() {
    let mut body = InchwormBody::new(VOXELS);
    let mut controller = snn_controller(&body);
    let genome = seeded_genome(controller.genome_len(), 4);
    let outcome = run_episode(&mut body, &mut controller, &genome, &settings(12, true)).unwrap();
    let record = outcome.record.unwrap();
    assert_eq!(record.position_rows(), STEPS + 1);
    assert_eq!(record.actions.len(), STEPS * VOXELS);
    assert_eq!(record.actuator_lengths.len(), (STEPS + 1) * VOXELS);
    assert_eq!(record.self_collision.len(), STEPS);
    assert_eq!(record.control_steps.len(), 84);
    assert_eq!(record.inputs_per_actuator, 2);
    assert_eq!(record.neurons_per_actuator, 3);
    assert_eq!(record.spikes.len(), 84 * VOXELS * 3);
    assert!(
        record.lengths(0).iter().all(|&l| l == 1.0),
        "undeformed at t = 0"
    );
    assert!(
        record.fed_inputs_at(0).iter().all(|&v| v == 1.0),
        "scaled inputs start at 1"
    );
    // The record's last update agrees with the controller's own state (it keeps no logs).
    let network = &controller.networks()[VOXELS - 1];
    let output = network.output();
    assert!(output.fire_log().is_empty(), "an episode keeps no logs");
    let last = record.spikes_at(83);
    assert_eq!(last[VOXELS * 3 - 1], f64::from(output.last_fire()));
    assert_eq!(record.levels_at(83)[VOXELS * 3 - 1], output.last_level());
    // An actuator commanded to 1.6 has grown by the next control update.
    let (update, actuator) = (0..84)
        .flat_map(|u| (0..VOXELS).map(move |a| (u, a)))
        .find(|&(u, a)| record.action(12 * u)[a] == 1.6 && record.lengths(12 * u)[a] < 1.6)
        .expect("some actuator is driven to 1.6");
    assert!(record.lengths(12 * update + 12)[actuator] > record.lengths(12 * update)[actuator]);
}

#[test]
fn self_collision_abort_is_counted_and_the_episode_goes_on() {
    let mut body = InchwormBody::new(VOXELS);
    body.self_collision_at = vec![5, 17];
    let (mut controller, genome) = swinging_sine();
    let outcome = run_episode(&mut body, &mut controller, &genome, &settings(12, true)).unwrap();
    assert_eq!(outcome.self_collisions.count(), 2);
    assert_eq!(outcome.self_collisions.ranges(), &[(5, 5), (17, 17)]);
    assert_eq!(outcome.self_collisions.to_string(), "5, 17");
    assert_eq!(outcome.steps_taken, STEPS);
    let record = outcome.record.unwrap();
    let flagged: Vec<usize> = (0..STEPS).filter(|&s| record.self_collision[s]).collect();
    assert_eq!(flagged, vec![5, 17]);
}

#[test]
fn a_record_too_large_for_memory_is_refused_before_the_episode_runs() {
    let mut body = InchwormBody::new(VOXELS);
    let (mut controller, genome) = swinging_sine();
    let long = EpisodeSettings {
        steps: 100_000_000,
        ..settings(12, true)
    };
    let error = run_episode(&mut body, &mut controller, &genome, &long).unwrap_err();
    assert!(
        matches!(
            error,
            EpisodeError::RecordTooLarge {
                steps: 100_000_000,
                ..
            }
        ),
        "{error:?}"
    );
    let message = error.to_string();
    assert!(
        message.contains("4.00 GiB") && message.contains("MAX_RECORD_MEMORY"),
        "{message}"
    );
    assert_eq!(body.steps_taken(), 0, "no step ran");
    // The same episode without a record streams and is not limited.
    let short_unrecorded = EpisodeSettings {
        steps: 2_000,
        ..settings(12, false)
    };
    assert!(run_episode(&mut body, &mut controller, &genome, &short_unrecorded).is_ok());
}

#[test]
fn both_controller_kinds_run_behind_the_same_interface() {
    for kind in ["snn", "sine"] {
        let config =
            Config::from_json_str(&format!(r#"{{"controller": "{kind}"}}"#), "test").unwrap();
        let mut body = InchwormBody::new(VOXELS);
        let mut controller = config
            .build_controller(&body.actuator_corners(), body.point_count())
            .unwrap();
        assert_eq!(controller.genome_len(), config.genome_len(VOXELS).unwrap());
        let genome = seeded_genome(controller.genome_len(), 1);
        let outcome = run_episode(
            &mut body,
            &mut controller,
            &genome,
            &config.episode_settings(false),
        )
        .unwrap();
        assert_eq!(outcome.control_updates, 84, "{kind}");
        assert!(outcome.fitness.is_finite());
    }
}

#[test]
fn runner_rejects_a_zero_cadence_and_mismatched_actuators() {
    let mut body = InchwormBody::new(VOXELS);
    let mut controller = snn_controller(&body);
    let genome = seeded_genome(controller.genome_len(), 1);
    assert_eq!(
        run_episode(&mut body, &mut controller, &genome, &settings(0, false)),
        Err(EpisodeError::ControlEvery(0))
    );
    let mut other = SineController::new(VOXELS + 1, 0.0).unwrap();
    let genome = vec![0.0; other.genome_len()];
    assert_eq!(
        run_episode(&mut body, &mut other, &genome, &settings(1, false)),
        Err(EpisodeError::ActuatorCount {
            body: VOXELS,
            controller: VOXELS + 1
        })
    );
}

#[test]
fn wrong_genome_length_is_an_error_not_a_panic() {
    let mut body = InchwormBody::new(VOXELS);
    let mut controller = snn_controller(&body);
    let result = run_episode(&mut body, &mut controller, &[0.5; 5], &settings(1, false));
    let Err(EpisodeError::Control(ControlError::GenomeLength(mismatch))) = result else {
        panic!("expected a genome length error, got {result:?}");
    };
    assert_eq!((mismatch.expected, mismatch.found), (VOXELS * 9, 5));
    assert_eq!(body.steps_taken(), 0);
}
