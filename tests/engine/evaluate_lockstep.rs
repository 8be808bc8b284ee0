//! Genomes evaluated in lockstep batches score exactly as they do one at a time.

use spikewalk_engine::config::{Config, ControllerKind};
use spikewalk_engine::episode::FallPenalty;
use spikewalk_engine::evaluate::{Evaluator, Job};
use spikewalk_engine::physics::Lockstep;

/// Genes spread over a wide range, from a small deterministic generator.
fn genomes(count: usize, len: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = crate::support::Lcg(seed);
    (0..count)
        .map(|_| (0..len).map(|_| (rng.uniform() - 0.5) * 6.0).collect())
        .collect()
}

fn assert_lockstep_matches_one_at_a_time(config: &Config, count: usize) {
    let evaluator = Evaluator::new(config).unwrap();
    let genomes = genomes(count, evaluator.genome_len(), 5);
    let refs: Vec<&[f64]> = genomes.iter().map(Vec::as_slice).collect();
    let together = evaluator.run(Job::many(&refs)).unwrap();
    assert_eq!(together.len(), count);
    for (i, (genome, batched)) in genomes.iter().zip(&together).enumerate() {
        let alone = evaluator.run(Job::one(genome)).unwrap().remove(0);
        assert_eq!(
            batched.fitness.to_bits(),
            alone.fitness.to_bits(),
            "genome {i}: fitness"
        );
        assert_eq!(batched, &alone, "genome {i}: outcome");
    }
}

#[test]
fn lockstep_batches_of_every_width_score_each_genome_as_alone() {
    let mut config = Config::builtin("paper").unwrap();
    config.steps = 300;
    config.fall_penalty = FallPenalty::FeetUpUnlessAirborne;
    // 31 = 16 + 8 + 4 + 2 + 1: every batch width runs.
    assert_lockstep_matches_one_at_a_time(&config, 31);
}

#[test]
fn lockstep_batches_score_the_sine_controller_as_alone() {
    let mut config = Config::builtin("exp-framework").unwrap();
    config.controller = ControllerKind::Sine;
    config.steps = 200;
    assert_lockstep_matches_one_at_a_time(&config, 9);
}

#[test]
fn batch_widths_cover_any_count_greedily() {
    let widths: Vec<usize> = [0, 1, 2, 3, 4, 7, 8, 9, 15, 16, 17, 100]
        .iter()
        .map(|&n| Lockstep::width_for(n))
        .collect();
    assert_eq!(widths, [1, 1, 2, 2, 4, 4, 8, 8, 8, 16, 16, 16]);
}
