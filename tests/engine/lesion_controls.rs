//! The lesion study's controls (a silent network's no-spike lesion changes nothing; an
//! open-loop lesion moves the others' inputs but never their outputs; the study is
//! reproducible), the matrices' shapes and labels, and bad settings.

use crate::support::lesion::{
    config, evaluator, sine_config, sine_genome, snn_genome, GENES_PER_NETWORK, OUTPUT_THRESHOLD,
    STEPS, UBOT_ACTUATORS,
};
use spikewalk_engine::lesion::{
    run_lesion_study, LabelledMatrix, LesionError, LesionMode, LesionSettings, LesionStudy,
};

fn settings(mode: LesionMode) -> LesionSettings {
    LesionSettings {
        keep_records: true,
        ..LesionSettings::new(mode)
    }
}

fn bits(matrix: &LabelledMatrix) -> Vec<u64> {
    matrix.values.iter().map(|v| v.to_bits()).collect()
}

#[test]
fn silencing_a_never_spiking_network_in_no_spike_mode_changes_nothing() {
    let silent = 3;
    let mut genome = snn_genome(11);
    genome[silent * GENES_PER_NETWORK + OUTPUT_THRESHOLD] = 1e9;
    let evaluator = evaluator(&config("exp-framework"));
    let study = run_lesion_study(&evaluator, &genome, &settings(LesionMode::NoSpike)).unwrap();
    let records = study.records.as_ref().unwrap();

    let counts = study.intact.output_spike_counts.as_ref().unwrap();
    assert_eq!(
        counts[silent], 0,
        "the constructed network must never spike"
    );
    let silent_lesion = &study.lesions[silent];
    assert!(silent_lesion.identical_to_intact);
    assert_eq!(
        records.lesioned[silent], records.intact,
        "whole episode record"
    );
    // `==` on floats would let 0.0 pass for -0.0: the trajectory is compared bit for bit.
    let (lesioned, intact) = (&records.lesioned[silent], &records.intact);
    for (a, b) in [(&lesioned.xs, &intact.xs), (&lesioned.ys, &intact.ys)] {
        assert!(a
            .iter()
            .zip(b.iter())
            .all(|(p, q)| p.to_bits() == q.to_bits()));
    }
    assert_eq!(
        silent_lesion.fitness.to_bits(),
        study.intact.fitness.to_bits()
    );
    assert_eq!(silent_lesion.fitness_change, 0.0);
    for matrix in study.matrices.all() {
        assert!(
            matrix.row(silent).iter().all(|&v| v == 0.0),
            "{}: row {silent} = {:?}",
            matrix.name,
            matrix.row(silent)
        );
    }

    // The comparison can fail: silencing a network that does spike changes the episode.
    let spiking = (0..UBOT_ACTUATORS)
        .find(|&a| counts[a] > 0)
        .expect("some network spikes");
    assert!(!study.lesions[spiking].identical_to_intact);
    assert_ne!(records.lesioned[spiking], records.intact);
    // And the same silent network under `neutral` (held at 1.0, not 0.6) is a real lesion.
    let neutral = run_lesion_study(&evaluator, &genome, &settings(LesionMode::Neutral)).unwrap();
    assert!(!neutral.lesions[silent].identical_to_intact);
}

#[test]
fn an_open_loop_lesion_moves_the_others_inputs_but_never_their_outputs() {
    let evaluator = evaluator(&sine_config());
    let genome = sine_genome(5);
    let study = run_lesion_study(&evaluator, &genome, &settings(LesionMode::Hold)).unwrap();
    let records = study.records.as_ref().unwrap();
    assert!(study.matrices.spike_difference.is_none());
    assert!(study.transfer_entropy.is_none());

    for lesioned in 0..UBOT_ACTUATORS {
        let record = &records.lesioned[lesioned];
        for step in 0..STEPS {
            let (intact, cut) = (records.intact.action(step), record.action(step));
            for other in (0..UBOT_ACTUATORS).filter(|&a| a != lesioned) {
                assert_eq!(
                    cut[other].to_bits(),
                    intact[other].to_bits(),
                    "lesion {lesioned} changed actuator {other}'s action at step {step}"
                );
            }
        }
        let outputs = study.matrices.output_mad.row(lesioned);
        let inputs = study.matrices.input_mad.row(lesioned);
        for other in (0..UBOT_ACTUATORS).filter(|&a| a != lesioned) {
            assert_eq!(outputs[other], 0.0);
        }
        assert!(outputs[lesioned] > 0.0, "lesion {lesioned} changed nothing");
        assert!(
            (0..UBOT_ACTUATORS).any(|other| other != lesioned && inputs[other] > 0.0),
            "lesion {lesioned}: the body carried no disturbance: {inputs:?}"
        );
    }
}

#[test]
fn the_same_lesion_study_twice_gives_the_same_result_on_any_thread_count() {
    let evaluator = evaluator(&config("paper"));
    let genome = snn_genome(2);
    let run_on = |threads: usize| -> LesionStudy {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| run_lesion_study(&evaluator, &genome, &settings(LesionMode::Hold)))
            .unwrap()
    };
    let first = run_on(1);
    let second = run_on(3);
    assert_eq!(first, second);
    for (a, b) in first.matrices.all().into_iter().zip(second.matrices.all()) {
        assert_eq!(bits(a), bits(b), "{}", a.name);
    }
    assert_eq!(
        bits(first.transfer_entropy.as_ref().unwrap()),
        bits(second.transfer_entropy.as_ref().unwrap())
    );
    // Not a vacuous comparison: this genome's lesions do change the other networks.
    let spikes = first.matrices.spike_difference.as_ref().unwrap();
    assert!(spikes.largest_off_diagonal()[0].2 > 0.0);
}

#[test]
fn matrices_are_actuator_by_actuator_with_labelled_axes() {
    let evaluator = evaluator(&config("paper"));
    let study = run_lesion_study(
        &evaluator,
        &snn_genome(4),
        &LesionSettings::new(LesionMode::Neutral),
    )
    .unwrap();
    let labels: Vec<String> = (0..UBOT_ACTUATORS).map(|a| format!("a{a}")).collect();
    assert_eq!(study.labels, labels);
    let names: Vec<&str> = study
        .matrices
        .all()
        .iter()
        .map(|m| m.name.as_str())
        .collect();
    assert_eq!(
        names,
        [
            "input_mad",
            "output_mad",
            "spike_difference",
            "neuron_spike_difference",
            "van_rossum"
        ]
    );
    for matrix in study.matrices.all() {
        assert_eq!((matrix.rows(), matrix.columns()), (8, 8), "{}", matrix.name);
        assert_eq!(matrix.values.len(), 64);
        assert_eq!(
            (matrix.row_axis.as_str(), matrix.column_axis.as_str()),
            ("lesioned", "affected")
        );
        assert_eq!(matrix.row_labels, labels);
        assert_eq!(matrix.column_labels, labels);
        assert!(matrix.values.iter().all(|v| v.is_finite() && *v >= 0.0));
        assert!(!matrix.description.is_empty());
    }
    for matrix in [
        &study.matrices.spike_difference,
        &study.matrices.neuron_spike_difference,
    ] {
        let matrix = matrix.as_ref().unwrap();
        assert!(matrix.values.iter().all(|&v| v <= 1.0));
    }
    let entropy = study.transfer_entropy.as_ref().unwrap();
    assert_eq!(
        (entropy.row_axis.as_str(), entropy.column_axis.as_str()),
        ("source", "target")
    );
    assert_eq!((entropy.rows(), entropy.columns()), (8, 8));
    assert!(entropy.values.iter().all(|&v| (0.0..=1.0).contains(&v)));
    for a in 0..UBOT_ACTUATORS {
        assert_eq!(entropy.get(a, a), 0.0, "a train tells nothing about itself");
    }
    assert_eq!(study.lesions.len(), 8);
    assert_eq!(study.fitness_changes().len(), 8);
    assert!(study.records.is_none(), "records are kept only on request");
}

#[test]
fn bad_study_settings_are_errors() {
    let evaluator = evaluator(&config("paper"));
    let genome = snn_genome(1);
    for tau in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let settings = LesionSettings {
            van_rossum_tau: tau,
            ..LesionSettings::new(LesionMode::Hold)
        };
        let error = run_lesion_study(&evaluator, &genome, &settings).unwrap_err();
        assert!(matches!(error, LesionError::VanRossumTau(_)), "{error}");
    }
    let mut short = config("paper");
    short.steps = 12;
    let error = run_lesion_study(
        &crate::support::lesion::evaluator(&short),
        &genome,
        &LesionSettings::new(LesionMode::Hold),
    )
    .unwrap_err();
    assert!(error.to_string().contains("at least 2"), "{error}");
    let error = run_lesion_study(
        &evaluator,
        &genome[1..],
        &LesionSettings::new(LesionMode::Hold),
    )
    .unwrap_err();
    assert!(error.to_string().contains("72"), "{error}");
}
