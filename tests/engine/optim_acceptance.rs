//! The acceptance protocol of docs/optimizer.md §9 against the reference table (Python
//! `cmaes` 0.13.1), the IPOP secondary check, the test functions, and determinism.
//!
//! Pass rule per row: median evaluations to f < 1e-8 ≤ 1.1 × the reference median, and a
//! success rate of at least the reference's, capped at 9/11 (docs/optimizer.md §9). Seeds
//! 1..=11, as the protocol states.

use spikewalk_engine::optim::bench::{run_protocol, run_seed, BenchConfig, BenchSummary};
use spikewalk_engine::optim::functions::{ellipsoid, rastrigin, rosenbrock, sphere, TestFunction};
use spikewalk_engine::optim::OptimError;

fn summary(function: TestFunction, lambda: usize) -> BenchSummary {
    let config = BenchConfig::acceptance(function, (lambda != 10).then_some(lambda));
    assert_eq!(config.seeds, (1..=11).collect::<Vec<_>>());
    run_protocol(&config).unwrap().summary
}

fn assert_median_within_reference(s: &BenchSummary, reference_median: f64) {
    let median = s.median_evaluations.expect("median is a failure (+inf)");
    assert!(
        median <= 1.1 * reference_median,
        "median {median} > 1.1 x reference {reference_median} ({s:?})"
    );
}

/// The reference's success rate, as the protocol compares it (docs/optimizer.md §9).
fn assert_successes_at_least_reference(
    s: &BenchSummary,
    reference_successes: usize,
    reference_runs: usize,
) {
    assert!(
        s.successes as f64 / s.runs as f64 >= reference_successes as f64 / reference_runs as f64,
        "{} of {} successes, reference {reference_successes} of {reference_runs}",
        s.successes,
        s.runs
    );
}

/// The success rate the protocol asks for where the reference's count on 11 seeds is above
/// what its rate over many seeds explains: 9 of 11 (docs/optimizer.md §9).
const CAPPED_SUCCESSES: usize = 9;

#[test]
fn sphere_default_lambda_meets_the_acceptance_rule() {
    let s = summary(TestFunction::Sphere, 10);
    assert_median_within_reference(&s, 1418.0);
    assert_successes_at_least_reference(&s, 11, 11);
}

#[test]
fn sphere_lambda_12_meets_the_acceptance_rule() {
    let s = summary(TestFunction::Sphere, 12);
    assert_median_within_reference(&s, 1556.0);
    assert_successes_at_least_reference(&s, 11, 11);
}

#[test]
fn ellipsoid_default_lambda_meets_the_acceptance_rule() {
    let s = summary(TestFunction::Ellipsoid, 10);
    assert_median_within_reference(&s, 4287.0);
    assert_successes_at_least_reference(&s, 11, 11);
}

#[test]
fn ellipsoid_lambda_12_meets_the_acceptance_rule() {
    let s = summary(TestFunction::Ellipsoid, 12);
    assert_median_within_reference(&s, 4320.0);
    assert_successes_at_least_reference(&s, 11, 11);
}

#[test]
fn rosenbrock_default_lambda_meets_the_acceptance_rule() {
    let s = summary(TestFunction::Rosenbrock, 10);
    assert_median_within_reference(&s, 5417.0);
    assert_successes_at_least_reference(&s, 9, 11);
}

#[test]
fn rosenbrock_lambda_12_median_is_within_1_1x_reference() {
    let s = summary(TestFunction::Rosenbrock, 12);
    assert_median_within_reference(&s, 5361.0);
}

/// The reference succeeded on all 11 seeds, but `cmaes` 0.13.1 itself succeeds on 194 of
/// seeds 1..=200 (this crate on 191): the rate, not the count, is what the two share, so the
/// row asks for 9 of 11 (seeds 8 and 11 end in rosenbrock's local optimum, f ≈ 3.99).
#[test]
fn rosenbrock_lambda_12_success_rate_is_at_least_9_of_11() {
    let s = summary(TestFunction::Rosenbrock, 12);
    assert_successes_at_least_reference(&s, CAPPED_SUCCESSES, 11);
}

/// IPOP on rastrigin, n = 10, budget 1e5: the median best f must lie in the reference's
/// band [6.3e-09, 0.497] or lower.
fn ipop_rastrigin_median_best(lambda: usize) -> f64 {
    let config = BenchConfig {
        ipop: true,
        ..BenchConfig::acceptance(TestFunction::Rastrigin, (lambda != 10).then_some(lambda))
    };
    let report = run_protocol(&config).unwrap();
    for run in &report.runs {
        for (k, pair) in run.population_sizes.windows(2).enumerate() {
            assert_eq!(pair[1], 2 * pair[0], "seed {}: restart {k}", run.seed);
        }
        assert!(run.evaluations <= 100_000);
    }
    report.summary.median_best_fitness
}

#[test]
fn ipop_rastrigin_from_lambda_10_reaches_the_reference_band() {
    let median = ipop_rastrigin_median_best(10);
    assert!(median <= 0.497, "median best f {median}");
}

#[test]
fn ipop_rastrigin_from_lambda_12_reaches_the_reference_band() {
    let median = ipop_rastrigin_median_best(12);
    assert!(median <= 0.497, "median best f {median}");
}

#[test]
fn a_run_counts_evaluations_one_by_one_and_finishes_the_hitting_generation() {
    let config = BenchConfig::acceptance(TestFunction::Sphere, None);
    let run = run_seed(&config, 1).unwrap();
    let hit = run.evaluations_to_target.unwrap();
    assert!(run.best_fitness < 1e-8);
    // The generation in progress is finished: evaluations round up to whole generations.
    assert_eq!(run.evaluations % 10, 0);
    assert!(run.evaluations >= hit && run.evaluations - hit < 10);
    assert_eq!(run.generations * 10, run.evaluations);
}

#[test]
fn the_budget_stops_a_run_mid_generation() {
    let config = BenchConfig {
        budget: 25,
        ..BenchConfig::acceptance(TestFunction::Ellipsoid, None)
    };
    let run = run_seed(&config, 2).unwrap();
    assert_eq!(run.evaluations, 25);
    assert_eq!(run.generations, 2);
    assert_eq!(run.evaluations_to_target, None);
}

#[test]
fn the_same_seeds_give_the_same_report_bit_for_bit() {
    let config = BenchConfig {
        seeds: vec![3, 4, 5],
        ..BenchConfig::acceptance(TestFunction::Rosenbrock, Some(12))
    };
    let a = serde_json::to_string(&run_protocol(&config).unwrap()).unwrap();
    let b = serde_json::to_string(&run_protocol(&config).unwrap()).unwrap();
    assert_eq!(a, b);
}

#[test]
fn parallel_runs_equal_serial_runs_and_seeds_differ() {
    let config = BenchConfig {
        seeds: vec![1, 2, 3, 4],
        ..BenchConfig::acceptance(TestFunction::Ellipsoid, None)
    };
    let report = run_protocol(&config).unwrap();
    let serial: Vec<_> = config
        .seeds
        .iter()
        .map(|&s| run_seed(&config, s).unwrap())
        .collect();
    assert_eq!(report.runs, serial);
    assert_ne!(
        serial[0].evaluations_to_target,
        serial[1].evaluations_to_target
    );
}

#[test]
fn bad_protocol_input_is_an_error() {
    let base = BenchConfig::acceptance(TestFunction::Sphere, None);
    let dim0 = BenchConfig {
        dim: 0,
        ..base.clone()
    };
    assert!(matches!(
        run_protocol(&dim0),
        Err(OptimError::DimensionTooSmall { .. })
    ));
    let negative = BenchConfig {
        sigma: -1.0,
        ..base.clone()
    };
    assert!(matches!(
        run_protocol(&negative),
        Err(OptimError::InvalidSigma { .. })
    ));
    let no_seeds = BenchConfig {
        seeds: vec![],
        ..base.clone()
    };
    assert!(matches!(
        run_protocol(&no_seeds),
        Err(OptimError::InvalidConfig { .. })
    ));
    let no_budget = BenchConfig { budget: 0, ..base };
    assert!(matches!(
        run_protocol(&no_budget),
        Err(OptimError::InvalidConfig { .. })
    ));
    assert!(matches!(
        "griewank".parse::<TestFunction>(),
        Err(OptimError::UnknownFunction { .. })
    ));
}

#[test]
fn test_functions_match_their_definitions_at_known_points() {
    assert_eq!(sphere(&[1.0, -2.0, 3.0]), 14.0);
    // Coefficients 10^{6(i−1)/(n−1)}: 1, 1e3, 1e6 for n = 3.
    assert_eq!(ellipsoid(&[1.0, 1.0, 1.0]), 1.0 + 1e3 + 1e6);
    assert_eq!(ellipsoid(&[2.0, 0.0]), 4.0);
    assert_eq!(ellipsoid(&[0.0, 1.0]), 1e6);
    assert_eq!(rosenbrock(&[1.0; 10]), 0.0);
    assert_eq!(rosenbrock(&[0.0; 10]), 9.0);
    assert_eq!(rosenbrock(&[0.0, 1.0]), 101.0);
    assert_eq!(rastrigin(&[0.0; 10]), 0.0);
    assert!((rastrigin(&[1.0; 10]) - 10.0).abs() < 1e-12);
    assert!((rastrigin(&[0.5]) - 20.25).abs() < 1e-12);
    assert_eq!(
        "rastrigin"
            .parse::<TestFunction>()
            .unwrap()
            .evaluate(&[0.0]),
        0.0
    );
}
