//! Two results pinned to the bit, so that no reorganisation of the code can change what a
//! run computes: the best fitness of the README's first command (`spikewalk evolve`: the
//! paper preset scaled down to 2 populations x 20 generations, seed 42) and that of seed 42
//! of the whole paper preset (docs/reproduction.md §2: fitness 12.51, found by population 0
//! in generation 95). Populations are independent, so the second is checked on population 0
//! alone, for the 96 generations that reach it: the same episodes the full run makes for
//! that population.

use std::sync::atomic::AtomicBool;

use crate::support::fresh_dir;
use spikewalk_engine::config::Config;
use spikewalk_engine::evolve::{Evolution, EvolutionSettings, NoObserver, RunStatus};

/// The best record of a run of `config` (population `population_index` alone, if given).
fn best_of_run(
    name: &str,
    config: Config,
    population_index: Option<usize>,
) -> spikewalk_engine::evolve::BestRecord {
    let dir = fresh_dir(name);
    let settings = EvolutionSettings {
        config,
        out_dir: dir.to_path_buf(),
        population_index,
        threads: 2,
        program: Default::default(),
    };
    let outcome = Evolution::create(settings)
        .expect("the run starts")
        .run(&mut NoObserver, &AtomicBool::new(false))
        .expect("the run completes");
    assert_eq!(outcome.status, RunStatus::Complete);
    let _ = std::fs::remove_dir_all(&dir);
    outcome.best.expect("a complete run has a best genome")
}

#[test]
fn the_readme_run_keeps_its_best_fitness_to_the_bit() {
    let mut config = Config::builtin("paper").expect("the paper preset exists");
    config.optimizer.populations = 2;
    config.optimizer.generations = 20;
    assert_eq!(config.optimizer.seed, 42, "the README run uses seed 42");
    let best = best_of_run("pinned-readme", config, None);
    assert_eq!(
        best.fitness.to_bits(),
        68.13977833010868_f64.to_bits(),
        "best fitness {} (generation {}, population {})",
        best.fitness,
        best.generation,
        best.population
    );
}

#[test]
fn seed_42_of_the_paper_preset_keeps_its_best_fitness_to_the_bit() {
    let mut config = Config::builtin("paper").expect("the paper preset exists");
    assert_eq!(
        (config.optimizer.seed, config.optimizer.populations),
        (42, 30),
        "the paper preset: seed 42, 30 populations"
    );
    config.optimizer.generations = 96;
    let best = best_of_run("pinned-paper-42", config, Some(0));
    assert_eq!((best.generation, best.population), (95, 0));
    assert_eq!(
        best.fitness.to_bits(),
        12.505001661239419_f64.to_bits(),
        "best fitness {}",
        best.fitness
    );
}
