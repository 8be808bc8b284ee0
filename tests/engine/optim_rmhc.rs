//! Random-mutation hill climber (docs/optimizer.md §7).

use crate::support::generation;
use spikewalk_engine::optim::functions::sphere;
use spikewalk_engine::optim::rmhc::Mutation;
use spikewalk_engine::optim::{Initializer, OptimError, Optimizer, Rmhc, RmhcOptions};

fn climber(dim: usize, options: RmhcOptions, seed: u64) -> Rmhc {
    Rmhc::new(Initializer::uniform_box(dim, 0.0, 1.0), options, seed).unwrap()
}

#[test]
fn the_first_ask_is_the_initial_genome_drawn_from_the_initialiser() {
    let mut opt = climber(20, RmhcOptions::default(), 1);
    assert_eq!(opt.population_size(), 1);
    let x = opt.ask();
    assert_eq!(x, opt.genome());
    assert!(x.iter().all(|g| (0.0..1.0).contains(g)));
    assert_eq!(opt.fitness(), None);
}

#[test]
fn only_strictly_better_mutants_are_accepted() {
    let mut opt = climber(5, RmhcOptions::default(), 2);
    let initial = opt.ask();
    opt.tell(&[(initial.clone(), 3.0)]).unwrap();
    assert_eq!(opt.fitness(), Some(3.0));

    let equal = vec![0.5; 5];
    opt.tell(&[(equal, 3.0)]).unwrap();
    assert_eq!(
        opt.genome(),
        initial.as_slice(),
        "an equal fitness was accepted"
    );
    opt.tell(&[(vec![0.25; 5], f64::NAN)]).unwrap();
    assert_eq!(
        opt.genome(),
        initial.as_slice(),
        "a NaN fitness was accepted"
    );
    opt.tell(&[(vec![0.75; 5], 2.5)]).unwrap();
    assert_eq!(opt.genome(), &[0.75; 5]);
    assert_eq!(opt.fitness(), Some(2.5));

    let log = opt.acceptances();
    assert_eq!(log.len(), 2);
    assert_eq!((log[0].iteration, log[0].fitness), (0, 3.0));
    assert_eq!((log[1].iteration, log[1].fitness), (3, 2.5));
    assert_eq!(log[1].genome, vec![0.75; 5]);
}

#[test]
fn resample_mutation_replaces_about_ten_percent_of_genes() {
    let (dim, asks) = (100, 400);
    let mut opt = climber(dim, RmhcOptions::default(), 3);
    let x = opt.ask();
    opt.tell(&[(x, 1.0)]).unwrap();
    let parent = opt.genome().to_vec();
    let mut changed = 0usize;
    for _ in 0..asks {
        let child = opt.ask();
        changed += child.iter().zip(&parent).filter(|(c, p)| c != p).count();
        assert!(
            child.iter().all(|g| (0.0..1.0).contains(g)),
            "a resampled gene left [0, 1)"
        );
    }
    // Binomial(40,000, 0.1): mean 4,000, standard deviation 60; allow five of them.
    let trials = (dim * asks) as f64;
    let sd = (trials * 0.1 * 0.9).sqrt();
    assert!(
        (changed as f64 - 0.1 * trials).abs() < 5.0 * sd,
        "{changed} of {trials} genes mutated"
    );
}

#[test]
fn without_force_one_a_mutant_may_equal_its_parent_and_with_it_one_gene_changes() {
    let never = RmhcOptions {
        mutation_probability: 0.0,
        ..RmhcOptions::default()
    };
    let mut opt = climber(8, never.clone(), 4);
    let x = opt.ask();
    opt.tell(&[(x.clone(), 1.0)]).unwrap();
    assert_eq!(opt.ask(), x);

    let mut forced = climber(
        8,
        RmhcOptions {
            force_one: true,
            ..never
        },
        4,
    );
    let x = forced.ask();
    forced.tell(&[(x.clone(), 1.0)]).unwrap();
    for _ in 0..50 {
        let child = forced.ask();
        assert_eq!(child.iter().zip(&x).filter(|(c, p)| c != p).count(), 1);
    }
}

#[test]
fn gaussian_mutation_adds_sigma_times_a_standard_normal() {
    let options = RmhcOptions {
        mutation_probability: 1.0,
        mutation: Mutation::Gaussian { sigma: 0.5 },
        ..RmhcOptions::default()
    };
    let mut opt = climber(4000, options, 5);
    let x = opt.ask();
    opt.tell(&[(x.clone(), 1.0)]).unwrap();
    let child = opt.ask();
    let deltas: Vec<f64> = child.iter().zip(&x).map(|(c, p)| c - p).collect();
    let n = deltas.len() as f64;
    let mean = deltas.iter().sum::<f64>() / n;
    let sd = (deltas.iter().map(|d| (d - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    // Standard errors: mean 0.5/√4000 ≈ 0.008, sd ≈ 0.5/√8000 ≈ 0.0056; five of each.
    assert!(mean.abs() < 0.04, "mean step {mean}");
    assert!((sd - 0.5).abs() < 0.028, "step sd {sd}");
}

#[test]
fn rmhc_descends_monotonically_on_sphere() {
    let mut opt = climber(10, RmhcOptions::default(), 6);
    for _ in 0..3000 {
        generation(&mut opt, sphere);
    }
    let log = opt.acceptances();
    assert!(log.len() > 5);
    for pair in log.windows(2) {
        assert!(pair[1].fitness < pair[0].fitness && pair[1].iteration > pair[0].iteration);
    }
    assert!(
        opt.fitness().unwrap() < 0.1 * log[0].fitness,
        "{:?}",
        opt.fitness()
    );
    assert_eq!(opt.generation(), 3000);
}

#[test]
fn rmhc_rejects_bad_options_and_tells() {
    let bad_p = RmhcOptions {
        mutation_probability: 1.5,
        ..RmhcOptions::default()
    };
    assert!(matches!(
        Rmhc::new(Initializer::uniform_box(3, 0.0, 1.0), bad_p, 1),
        Err(OptimError::InvalidConfig { .. })
    ));
    let bad_sigma = RmhcOptions {
        mutation: Mutation::Gaussian { sigma: -1.0 },
        ..RmhcOptions::default()
    };
    assert!(matches!(
        Rmhc::new(Initializer::uniform_box(3, 0.0, 1.0), bad_sigma, 1),
        Err(OptimError::InvalidSigma { .. })
    ));
    assert!(Rmhc::new(
        Initializer::uniform_box(0, 0.0, 1.0),
        RmhcOptions::default(),
        1
    )
    .is_err());
    let mut opt = climber(3, RmhcOptions::default(), 1);
    let x = opt.ask();
    assert!(matches!(
        opt.tell(&[(x.clone(), 1.0), (x, 2.0)]),
        Err(OptimError::WrongSolutionCount {
            expected: 1,
            found: 2
        })
    ));
    assert!(matches!(
        opt.tell(&[(vec![0.0; 2], 1.0)]),
        Err(OptimError::SolutionDimension { .. })
    ));
}
