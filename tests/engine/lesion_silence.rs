//! The silencing wrapper: one fixed action per mode, the silenced network keeps running,
//! and an actuator that does not exist is an error.

use crate::support::lesion::{
    config, evaluator, snn_genome, GENES_PER_NETWORK, OUTPUT_THRESHOLD, STEPS,
};
use spikewalk_engine::control::{REST_ACTION, SPIKE_ACTION};
use spikewalk_engine::episode::EpisodeRecord;
use spikewalk_engine::evaluate::Job;
use spikewalk_engine::lesion::{LesionError, LesionMode, Lesioned, NEUTRAL_ACTION};

/// The output spike train of `network` in a record (the output neuron is its last).
fn output_spikes(record: &EpisodeRecord, network: usize) -> Vec<f64> {
    let neurons = record.neurons_per_actuator;
    (0..record.control_steps.len())
        .map(|update| record.spikes_at(update)[network * neurons + neurons - 1])
        .collect()
}

#[test]
fn a_lesion_holds_one_value_while_the_silenced_network_keeps_running() {
    let evaluator = evaluator(&config("exp-framework"));
    let genome = snn_genome(9);
    let intact = evaluator.run(Job::one(&genome).record()).unwrap()[0]
        .record
        .clone()
        .unwrap();
    for (mode, actuator) in [
        (LesionMode::Hold, 0),
        (LesionMode::Neutral, 4),
        (LesionMode::NoSpike, 7),
    ] {
        let mut lesioned = Lesioned::new(evaluator.controller().unwrap(), actuator, mode).unwrap();
        let record = evaluator
            .run(Job::one(&genome).record().controller(&mut lesioned))
            .unwrap()
            .remove(0)
            .record
            .unwrap();
        let expected = match mode {
            LesionMode::Hold => intact.action(0)[actuator],
            LesionMode::Neutral => NEUTRAL_ACTION,
            LesionMode::NoSpike => REST_ACTION,
        };
        assert_eq!(lesioned.held_action(), Some(expected));
        assert!(
            (0..STEPS).all(|step| record.action(step)[actuator] == expected),
            "{mode:?}: actuator {actuator} not held at {expected}"
        );
        // Its network still runs: the record holds its spikes, and they are not all silent.
        assert!(
            output_spikes(&record, actuator).contains(&1.0),
            "{mode:?}: network {actuator} stopped"
        );
        // The other actuators still follow their own networks.
        assert!((0..STEPS).any(|step| record.action(step) != intact.action(step)));
    }
    assert!([SPIKE_ACTION, REST_ACTION].contains(&intact.action(0)[0]));
}

#[test]
fn hold_takes_each_episodes_own_first_action() {
    let evaluator = evaluator(&config("paper"));
    let threshold = 2 * GENES_PER_NETWORK + OUTPUT_THRESHOLD;
    let mut always = snn_genome(9);
    always[threshold] = -1e9;
    let mut never = always.clone();
    never[threshold] = 1e9;
    let mut reused = Lesioned::new(evaluator.controller().unwrap(), 2, LesionMode::Hold).unwrap();
    evaluator
        .run(Job::one(&always).controller(&mut reused))
        .unwrap();
    assert_eq!(reused.held_action(), Some(SPIKE_ACTION));
    let second = evaluator
        .run(Job::one(&never).controller(&mut reused))
        .unwrap();
    assert_eq!(reused.held_action(), Some(REST_ACTION));
    let mut fresh = Lesioned::new(evaluator.controller().unwrap(), 2, LesionMode::Hold).unwrap();
    assert_eq!(
        second,
        evaluator
            .run(Job::one(&never).controller(&mut fresh))
            .unwrap()
    );
}

#[test]
fn lesioning_an_actuator_the_robot_lacks_is_an_error() {
    let evaluator = evaluator(&config("paper"));
    let Err(error) = Lesioned::new(evaluator.controller().unwrap(), 8, LesionMode::Hold) else {
        panic!("actuator 8 of 8 was accepted");
    };
    assert!(matches!(
        error,
        LesionError::ActuatorOutOfRange {
            actuator: 8,
            actuator_count: 8
        }
    ));
    assert_eq!(
        error.to_string(),
        "cannot lesion actuator 8: the robot has 8 actuators"
    );
}
