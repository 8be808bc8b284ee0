//! The episode's step loop allocates nothing: an episode ten times longer makes exactly as
//! many allocations. A counting global allocator counts each thread's allocations on its
//! own, so the test harness's threads (or another test) cannot disturb a measurement.

use crate::support::alloc::{allocations_so_far, bytes_allocated_so_far};
use crate::support::control::{run_penalised, seeded_genome, snn_settings, InchwormBody};
use spikewalk_engine::control::snn::Homeostasis;
use spikewalk_engine::control::{Controller, SineController, SnnController, SnnInput, SnnSettings};
use spikewalk_engine::episode::{Bodies, EpisodeSettings, FallPenalty};
use spikewalk_engine::evaluate::Job;

#[derive(Clone, Copy, Debug)]
enum Kind {
    /// The paper's SNN: scaled corner inputs.
    SnnCorners,
    /// All-distance inputs, two hidden layers, homeostasis on.
    SnnAllDistHomeostatic,
    /// The open-loop sine controller.
    Sine,
}

fn controller(kind: Kind, body: &InchwormBody) -> Box<dyn Controller> {
    let snn = |input, hidden_sizes, enabled| {
        let settings = SnnSettings {
            hidden_sizes,
            output_decay: 0.01,
            homeostasis: Homeostasis {
                enabled,
                ..Homeostasis::default()
            },
            ..snn_settings(input, true)
        };
        Box::new(
            SnnController::new(&body.actuator_corners(), body.point_count(), settings).unwrap(),
        )
    };
    match kind {
        Kind::SnnCorners => snn(SnnInput::Corners, vec![2], false),
        Kind::SnnAllDistHomeostatic => snn(SnnInput::AllDist, vec![3, 2], true),
        Kind::Sine => Box::new(SineController::new(body.actuator_count(), 1.1).unwrap()),
    }
}

/// Allocations of one episode of `steps` steps, controller and body built beforehand.
fn allocations_of_episode(kind: Kind, control_every: usize, steps: usize, record: bool) -> usize {
    let mut body = InchwormBody::new(3);
    body.log_calls = false;
    let mut controller = controller(kind, &body);
    let genome = seeded_genome(controller.genome_len(), 8);
    let settings = EpisodeSettings {
        steps,
        control_every,
        record,
    };
    let penalty = FallPenalty::FeetUpUnlessAirborne;
    let before = allocations_so_far();
    let outcome =
        run_penalised(&mut body, controller.as_mut(), &genome, &settings, penalty).unwrap();
    let after = allocations_so_far();
    assert_eq!(outcome.steps_taken, steps);
    after - before
}

#[test]
fn step_loop_does_not_allocate() {
    for kind in [Kind::SnnCorners, Kind::SnnAllDistHomeostatic, Kind::Sine] {
        for control_every in [1, 12] {
            for record in [false, true] {
                let short = allocations_of_episode(kind, control_every, 120, record);
                let long = allocations_of_episode(kind, control_every, 1200, record);
                assert_eq!(
                    short, long,
                    "{kind:?}, k = {control_every}, record {record}: allocations grow with steps"
                );
            }
        }
    }
}

/// Allocations of a whole real-physics episode (simulation and controller built inside).
fn allocations_of_physics_episode(steps: usize) -> usize {
    let mut config = spikewalk_engine::config::Config::builtin("paper").unwrap();
    config.steps = steps;
    let evaluator = spikewalk_engine::evaluate::Evaluator::new(&config).unwrap();
    let genome = seeded_genome(evaluator.genome_len(), 3);
    let before = allocations_so_far();
    let outcome = evaluator.run(Job::one(&genome)).unwrap().remove(0);
    let after = allocations_so_far();
    assert_eq!(outcome.steps_taken, steps);
    after - before
}

#[test]
fn physics_episode_allocates_nothing_per_step() {
    assert_eq!(
        allocations_of_physics_episode(120),
        allocations_of_physics_episode(1200),
        "allocations grow with the number of physics steps"
    );
}

/// Allocations of 24 real-physics episodes in lockstep (batches of 16 and 8, built
/// inside).
fn allocations_of_lockstep_episodes(steps: usize) -> usize {
    let mut config = spikewalk_engine::config::Config::builtin("paper").unwrap();
    config.steps = steps;
    let evaluator = spikewalk_engine::evaluate::Evaluator::new(&config).unwrap();
    let genomes: Vec<Vec<f64>> = (0..24)
        .map(|seed| seeded_genome(evaluator.genome_len(), seed))
        .collect();
    let refs: Vec<&[f64]> = genomes.iter().map(Vec::as_slice).collect();
    let before = allocations_so_far();
    let outcomes = evaluator.run(Job::many(&refs)).unwrap();
    let after = allocations_so_far();
    assert!(outcomes.iter().all(|o| o.steps_taken == steps));
    after - before
}

#[test]
fn lockstep_episodes_allocate_nothing_per_step() {
    assert_eq!(
        allocations_of_lockstep_episodes(120),
        allocations_of_lockstep_episodes(1200),
        "allocations grow with the number of physics steps"
    );
}

/// Bytes a real-physics episode of the paper preset with `hidden_sizes` and a control
/// update every step asks for, simulation and controller built inside.
fn bytes_of_physics_episode(steps: usize, hidden: usize) -> usize {
    let mut config = spikewalk_engine::config::Config::builtin("paper").unwrap();
    config.steps = steps;
    config.control_every = 1;
    config.hidden_sizes = vec![hidden];
    let evaluator = spikewalk_engine::evaluate::Evaluator::new(&config).unwrap();
    let genome = seeded_genome(evaluator.genome_len(), 3);
    let before = bytes_allocated_so_far();
    let outcome = evaluator.run(Job::one(&genome)).unwrap().remove(0);
    let after = bytes_allocated_so_far();
    assert_eq!(outcome.steps_taken, steps);
    after - before
}

#[test]
fn an_episode_keeps_the_networks_state_not_their_history() {
    // The networks' logs grew by 17 bytes per neuron and control update: 100 hidden
    // neurons updated every step made a 10-times-longer episode ask for megabytes more.
    assert_eq!(
        bytes_of_physics_episode(100, 100),
        bytes_of_physics_episode(1000, 100),
        "the memory of an episode grows with its length"
    );
}
