//! Episodes on the real physics: both presets, the sine controller through the same runner,
//! determinism, and the `spikewalk run` command.

use crate::support::cli::spikewalk;

use rand::rngs::StdRng;
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use spikewalk_engine::config::{Config, ControllerKind};
use spikewalk_engine::episode::{EpisodeOutcome, EpisodeRecord, Termination};
use spikewalk_engine::evaluate::{Evaluator, Job};
use spikewalk_engine::runs::genome_file::GenomeFile;

fn genome(len: usize, seed: u64) -> Vec<f64> {
    let mut rng = StdRng::seed_from_u64(seed);
    (0..len).map(|_| StandardNormal.sample(&mut rng)).collect()
}

/// One episode of `genome`, with its record if `record`.
fn evaluate(evaluator: &Evaluator, genome: &[f64], record: bool) -> EpisodeOutcome {
    let job = Job::one(genome);
    let job = if record { job.record() } else { job };
    evaluator.run(job).unwrap().remove(0)
}

fn evaluator(preset: &str) -> Evaluator {
    Evaluator::new(&Config::builtin(preset).unwrap()).unwrap()
}

#[test]
fn both_presets_evaluate_a_72_gene_genome_with_their_own_cadence() {
    let paper = evaluator("paper");
    let framework = evaluator("exp-framework");
    assert_eq!(paper.genome_len(), 72);
    assert_eq!(framework.genome_len(), 72);
    let mut differs = false;
    for seed in 0..6 {
        let g = genome(72, seed);
        let a = evaluate(&paper, &g, false);
        let b = evaluate(&framework, &g, false);
        assert_eq!(a.termination, Termination::Completed);
        assert_eq!((a.steps_taken, a.control_updates), (1000, 84));
        assert_eq!((b.steps_taken, b.control_updates), (1000, 1000));
        assert!(a.fitness.is_finite() && b.fitness.is_finite());
        assert_eq!(a.fitness, 100.0 - a.displacement);
        differs |= a.fitness != b.fitness;
    }
    assert!(differs, "cadence and decay change the gait for some genome");
}

#[test]
fn the_same_genome_gives_the_same_fitness_bit_for_bit() {
    let paper = evaluator("paper");
    let g = genome(72, 11);
    let first = evaluate(&paper, &g, false).fitness;
    let handles: Vec<_> = (0..2)
        .map(|_| {
            let (paper, g) = (paper.clone(), g.clone());
            std::thread::spawn(move || evaluate(&paper, &g, false).fitness)
        })
        .collect();
    for handle in handles {
        assert_eq!(handle.join().unwrap().to_bits(), first.to_bits());
    }
    assert_eq!(
        evaluate(&paper, &g, true).fitness.to_bits(),
        first.to_bits()
    );
}

#[test]
fn the_sine_controller_runs_through_the_same_runner() {
    let mut config = Config::builtin("paper").unwrap();
    config.controller = ControllerKind::Sine;
    config.sine_offset = 1.1;
    let sine = Evaluator::new(&config).unwrap();
    assert_eq!(sine.genome_len(), 24);
    let g: Vec<f64> = (0..8).flat_map(|a| [2.0, 0.5, a as f64]).collect();
    let outcome = evaluate(&sine, &g, true);
    assert_eq!(outcome.termination, Termination::Completed);
    let record = outcome.record.unwrap();
    assert_ne!(
        record.action(0),
        record.action(12),
        "the waves move the targets"
    );
}

#[test]
fn a_genome_of_the_wrong_length_names_both_lengths_and_the_settings() {
    let message = evaluator("paper")
        .run(Job::one(&[0.0; 70]))
        .unwrap_err()
        .to_string();
    assert!(message.contains("70"), "{message}");
    assert!(message.contains("72"), "{message}");
    assert!(message.contains("hidden"), "{message}");
}

#[test]
fn run_prints_the_fitness_of_a_genome_file_and_writes_neuron_logs() {
    let dir = crate::support::fresh_dir("run");
    let config = Config::builtin("paper").unwrap();
    let g = genome(72, 5);
    let expected = evaluate(&Evaluator::new(&config).unwrap(), &g, false).fitness;
    let path = dir.join("genome.json");
    GenomeFile::new(config, g).write(&path).unwrap();
    let logs = dir.join("logs.csv");
    let output = spikewalk(&[
        "run",
        "--genome",
        path.to_str().unwrap(),
        "--log-csv",
        logs.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let printed: f64 = stdout
        .lines()
        .find_map(|l| l.strip_prefix("fitness "))
        .unwrap()
        .parse()
        .unwrap();
    assert_eq!(printed.to_bits(), expected.to_bits());
    let (header, rows) = {
        let mut reader = csv::Reader::from_path(&logs).unwrap();
        let header = reader.headers().unwrap().clone();
        (header, reader.records().count())
    };
    assert_eq!(
        header.iter().take(4).collect::<Vec<_>>(),
        ["SNN", "layer", "neuron", "log"]
    );
    assert_eq!(header.len(), 4 + 84, "one column per control update");
    assert_eq!(rows, 8 * 3 * 3, "8 networks x 3 neurons x 3 logs");

    let short = spikewalk(&["run", "--genome", path.to_str().unwrap(), "--steps", "24"]);
    assert!(String::from_utf8_lossy(&short.stdout).contains("over 24 steps (2 control updates)"));

    let wrong = dir.join("wrong.json");
    GenomeFile::new(Config::builtin("paper").unwrap(), vec![0.5; 9])
        .write(&wrong)
        .unwrap();
    let failed = spikewalk(&["run", "--genome", wrong.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&failed.stderr);
    assert!(!failed.status.success());
    assert!(stderr.contains("72") && stderr.contains('9'), "{stderr}");
}

#[test]
fn an_observed_episode_announces_each_record_row_once_in_order_and_all_at_the_end() {
    let paper = evaluator("paper");
    let g = genome(72, 5);
    let mut announced = Vec::new();
    let mut complete = true;
    let mut observe = |_: usize, record: &EpisodeRecord, rows: usize| {
        let actions = record.actions.len() / record.actuator_count;
        // Row t needs its positions, fitness so far and the action in force from t (or the
        // last one).
        complete &= record.position_rows() >= rows
            && record.fitness.len() >= rows
            && actions >= rows.min(1000);
        announced.push(rows);
    };
    let outcome = paper
        .run(Job::one(&g).observe(&mut observe))
        .unwrap()
        .remove(0);
    assert!(complete, "a row was announced before it was complete");
    assert_eq!(announced, (1..=1001).collect::<Vec<_>>());
    let plain = evaluate(&paper, &g, true);
    assert_eq!(outcome.fitness.to_bits(), plain.fitness.to_bits());
    assert_eq!(outcome.record, plain.record);
}
