//! Recording a replay allocates nothing per frame on the simulating thread: a replay ten
//! times longer makes exactly as many allocations there. A counting global allocator
//! counts each thread's allocations on its own, so the logging thread (which does
//! allocate, to encode) and the test harness cannot disturb the measurement.

use std::sync::atomic::AtomicBool;

use crate::support::alloc::allocations_so_far;
use spikewalk_engine::config::Config;
use spikewalk_engine::evaluate::Evaluator;
use spikewalk_viz::replay::{record_replay, ReplayRequest};
use spikewalk_viz::{Recorder, RecorderOptions, Sink};

/// Allocations on this thread while one replay of `steps` steps of `robot` is recorded
/// (the recorder is started before and finished after the count).
fn replay_allocations(robot: Option<&str>, steps: usize) -> usize {
    let mut config = Config::builtin("paper").expect("the paper preset");
    config.steps = steps;
    if let Some(robot) = robot {
        config.robot = crate::support::root().join(robot);
    }
    let evaluator = Evaluator::new(&config).expect("the world builds");
    let request = ReplayRequest {
        prefix: "replay/genome".to_owned(),
        generation: 0,
        genome: (0..evaluator.genome_len())
            .map(|i| ((i * 31 % 17) as f64 - 8.0) * 0.3)
            .collect(),
        evaluated_fitness: None,
    };
    let cancel = AtomicBool::new(false);
    let recorder = Recorder::start(Sink::Memory, RecorderOptions::new("alloc", false))
        .expect("a memory recorder");
    let sender = recorder.sender();
    let before = allocations_so_far();
    record_replay(&sender, &evaluator, &request, 1, &cancel).expect("the replay records");
    let made = allocations_so_far() - before;
    drop(sender);
    recorder.finish().expect("the recording closes");
    made
}

#[test]
fn a_ten_times_longer_replay_makes_as_many_allocations_on_the_simulating_thread() {
    // Longer than the frame blocks a recorder owns (8 × 32 frames), so that blocks come back
    // from the logger and are reused.
    assert_eq!(
        replay_allocations(None, 400),
        replay_allocations(None, 4000)
    );
}

#[test]
fn a_robot_larger_than_the_ubot_records_without_allocating_per_frame_either() {
    let robot = Some("assets/bench/large_robot.json");
    assert_eq!(
        replay_allocations(robot, 400),
        replay_allocations(robot, 4000)
    );
}
