//! The open-loop sine controller (docs/control.md §8).

use spikewalk_engine::control::sine::HISTORIC_FREQUENCY;
use spikewalk_engine::control::{ControlError, Controller, SineController};

fn act_at(controller: &mut SineController, step: usize) -> Vec<f64> {
    let mut actions = vec![0.0; controller.actuator_count()];
    controller.act(step, &[], &[], &mut actions).unwrap();
    actions
}

#[test]
fn sine_genome_has_frequency_amplitude_phase_per_actuator() {
    let mut controller = SineController::new(2, 1.1).unwrap();
    assert_eq!(controller.genome_len(), 6);
    // Actuator 0: f = 0.5, A = 0.4, phi = 0; actuator 1: A = 0, so it rests at the offset.
    controller
        .reset(&[0.5, 0.4, 0.0, 3.0, 0.0, 1.0], &[], &[])
        .unwrap();
    assert_eq!(act_at(&mut controller, 0), vec![1.1, 1.1]);
    // Step 25 is t = 0.5 s of frame time: a quarter period of f = 0.5, sin = 1.
    let quarter = act_at(&mut controller, 25);
    assert!((quarter[0] - 1.5).abs() < 1e-12, "{quarter:?}");
    assert_eq!(quarter[1], 1.1);
}

#[test]
fn sine_actions_are_clipped_to_the_action_range() {
    let mut controller = SineController::new(1, 0.0).unwrap();
    controller.reset(&[0.5, 3.0, 0.0], &[], &[]).unwrap();
    assert_eq!(act_at(&mut controller, 0), vec![0.6], "0 clips up to 0.6");
    assert_eq!(
        act_at(&mut controller, 25),
        vec![1.6],
        "3 clips down to 1.6"
    );
}

#[test]
fn published_offset_keeps_the_actuator_at_0_6_for_most_of_the_wave() {
    // offset 0: only the part of the positive half-wave above 0.6 leaves the floor.
    let mut controller = SineController::new(1, 0.0).unwrap();
    controller.reset(&[1.0, 1.0, 0.0], &[], &[]).unwrap();
    let above: usize = (0..50)
        .filter(|&step| act_at(&mut controller, step)[0] > 0.6)
        .count();
    assert!(
        above > 0 && above < 25,
        "{above} of 50 frames above the floor"
    );
}

#[test]
fn sine_controller_has_no_state_between_updates() {
    let mut controller = SineController::new(3, 1.1).unwrap();
    let genome = SineController::historic_mean(3);
    assert_eq!(genome[..3], [HISTORIC_FREQUENCY, 1.0, 0.0]);
    controller.reset(&genome, &[], &[]).unwrap();
    let late_first = act_at(&mut controller, 700);
    for step in 0..700 {
        act_at(&mut controller, step);
    }
    assert_eq!(act_at(&mut controller, 700), late_first);
}

#[test]
fn sine_rejects_wrong_genomes_and_use_before_reset() {
    let mut controller = SineController::new(8, 0.0).unwrap();
    let mut actions = vec![0.0; 8];
    assert_eq!(
        controller.act(0, &[], &[], &mut actions),
        Err(ControlError::NotReset)
    );
    let err = controller.reset(&[0.0; 72], &[], &[]).unwrap_err();
    let ControlError::GenomeLength(mismatch) = &err else {
        panic!("expected a length error, got {err}");
    };
    assert_eq!((mismatch.expected, mismatch.found), (24, 72));
    let mut genome = vec![0.0; 24];
    genome[4] = f64::NAN;
    assert!(matches!(
        controller.reset(&genome, &[], &[]),
        Err(ControlError::NonFiniteGene { index: 4, .. })
    ));
}
