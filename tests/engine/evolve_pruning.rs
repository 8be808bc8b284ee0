//! Pruning (docs/optimizer.md §8.3) through the library: which populations are replaced and
//! by which donors, the copy's fresh random stream, the records the checkpoint and manifest
//! keep, reproducibility over thread counts and resume, and the refusals.

use std::fs;
use std::sync::atomic::AtomicBool;

use crate::support::evolution_settings as settings;
use crate::support::{assert_same_run_files, fresh_dir, small_evolution_config, CancelDuring};
use spikewalk_engine::config::{Config, PruningConfig};
use spikewalk_engine::evolve::{
    pruning_seed, Evolution, EvolutionObserver, EvolutionSettings, EvolveError, Manifest,
    NoObserver, PruneRecord, RunEvent, RunStatus,
};
use spikewalk_engine::optim::OptimizerState;
use spikewalk_engine::runs::checkpoint::Checkpoint;

fn run(settings: EvolutionSettings, observer: &mut dyn EvolutionObserver) {
    let outcome = Evolution::create(settings)
        .expect("run starts")
        .run(observer, &AtomicBool::new(false))
        .expect("run completes");
    assert_eq!(outcome.status, RunStatus::Complete);
}

/// Four populations; pruning after 2 generations with a threshold between the second and
/// third best of the populations' best so far at that point, so that two are fit and two
/// are pruned. Returns the config and the populations ordered fittest first (`name` keeps
/// the scratch directories of tests running at once apart).
fn half_fit_config(name: &str, generations: usize) -> (Config, Vec<usize>) {
    let plain = small_evolution_config(4, 2);
    let dir = fresh_dir(&format!("pruning-threshold-{name}"));
    run(settings(&plain, &dir, 2), &mut NoObserver);
    let checkpoint = Checkpoint::read(&dir.join("checkpoint")).unwrap();
    fs::remove_dir_all(dir).unwrap();
    let mut bests: Vec<(f64, usize)> = checkpoint
        .populations
        .iter()
        .map(|p| (p.best.as_ref().unwrap().fitness.min(100.0), p.population))
        .collect();
    bests.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    assert!(
        bests[1].0 < bests[2].0,
        "the second and third best differ: {bests:?}"
    );
    let mut config = small_evolution_config(4, generations);
    config.optimizer.pruning = Some(PruningConfig {
        after: 2,
        threshold: (bests[1].0 + bests[2].0) / 2.0,
    });
    (config, bests.iter().map(|&(_, p)| p).collect())
}

#[derive(Default)]
struct Events(Vec<RunEvent>);

impl EvolutionObserver for Events {
    fn on_event(&mut self, event: &RunEvent) {
        self.0.push(event.clone());
    }
}

/// The optimizer state as JSON without its generator.
fn without_rng(state: &OptimizerState) -> (serde_json::Value, serde_json::Value) {
    fn strip(value: &mut serde_json::Value, rng: &mut Vec<serde_json::Value>) {
        match value {
            serde_json::Value::Object(map) => {
                if let Some(r) = map.remove("rng") {
                    rng.push(r);
                }
                map.values_mut().for_each(|v| strip(v, rng));
            }
            serde_json::Value::Array(items) => items.iter_mut().for_each(|v| strip(v, rng)),
            _ => {}
        }
    }
    let mut value = serde_json::to_value(state).unwrap();
    let mut rng = Vec::new();
    strip(&mut value, &mut rng);
    assert_eq!(rng.len(), 1, "one generator in the state");
    (value, rng.pop().unwrap())
}

#[test]
fn unfit_populations_continue_from_copies_of_the_fittest_round_robin_under_fresh_streams() {
    let (config, fittest_first) = half_fit_config("copies", 2);
    let dir = fresh_dir("pruning-copies");
    let mut events = Events::default();
    run(settings(&config, &dir, 2), &mut events);

    let mut pruned = fittest_first[2..].to_vec();
    pruned.sort();
    let checkpoint = Checkpoint::read(&dir.join("checkpoint")).unwrap();
    let threshold = config.optimizer.pruning.unwrap().threshold;
    let expected: Vec<(usize, usize, u64)> = pruned
        .iter()
        .enumerate()
        .map(|(k, &p)| {
            (
                p,
                fittest_first[k],
                pruning_seed(config.optimizer.seed, p, 1),
            )
        })
        .collect();
    let found: Vec<(usize, usize, u64)> = checkpoint
        .prunings
        .iter()
        .map(|r| (r.population, r.donor, r.seed))
        .collect();
    assert_eq!(
        found, expected,
        "pruned in index order, donors fittest first"
    );
    for record in &checkpoint.prunings {
        assert_eq!(record.generation, 1);
        assert!(record.best >= threshold && record.donor_best < threshold);
    }
    let state = |p: usize| &checkpoint.populations[p].optimizer;
    for record in &checkpoint.prunings {
        let (copy, copy_rng) = without_rng(state(record.population));
        let (donor, donor_rng) = without_rng(state(record.donor));
        assert_eq!(copy, donor, "the copy holds the donor's optimizer state");
        assert_ne!(copy_rng, donor_rng, "the copy draws from its own stream");
    }
    // The pruned populations keep their own best so far; the fit ones are untouched.
    for record in &checkpoint.prunings {
        let own = checkpoint.populations[record.population].best.as_ref();
        assert_eq!(own.unwrap().fitness.min(100.0), record.best);
    }
    let manifest = Manifest::read(&dir.join("manifest.json")).unwrap();
    assert_eq!(manifest.prunings, checkpoint.prunings);
    let reported: Vec<PruneRecord> = events
        .0
        .iter()
        .filter_map(|event| match event {
            RunEvent::Pruned(record) => Some(*record),
            _ => None,
        })
        .collect();
    assert_eq!(reported, checkpoint.prunings, "each pruning is an event");
    fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_run_without_pruning_keeps_its_files_free_of_pruning_records() {
    let config = small_evolution_config(2, 1);
    let dir = fresh_dir("pruning-absent");
    run(settings(&config, &dir, 1), &mut NoObserver);
    for file in ["checkpoint", "manifest.json"] {
        let text = fs::read_to_string(dir.join(file)).unwrap();
        assert!(!text.contains("prun"), "{file} mentions pruning");
    }
    fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_pruned_run_is_the_same_on_any_thread_count_and_after_an_interrupt_and_resume() {
    let (config, _) = half_fit_config("resume", 5);
    let reference = fresh_dir("pruning-reference");
    run(settings(&config, &reference, 2), &mut NoObserver);
    let checkpoint = Checkpoint::read(&reference.join("checkpoint")).unwrap();
    assert!(!checkpoint.prunings.is_empty());

    let one_thread = fresh_dir("pruning-one-thread");
    run(settings(&config, &one_thread, 1), &mut NoObserver);
    assert_same_run_files(&reference, &one_thread, &[]);

    let resumed = fresh_dir("pruning-resumed");
    let cancel = AtomicBool::new(false);
    let mut observer = CancelDuring {
        generation: 4,
        cancel: &cancel,
    };
    let outcome = Evolution::create(settings(&config, &resumed, 2))
        .unwrap()
        .run(&mut observer, &cancel)
        .unwrap();
    assert_eq!(outcome.status, RunStatus::Interrupted);
    let outcome = Evolution::resume(settings(&config, &resumed, 2))
        .unwrap()
        .run(&mut NoObserver, &AtomicBool::new(false))
        .unwrap();
    assert_eq!(outcome.status, RunStatus::Complete);
    assert_same_run_files(&reference, &resumed, &[]);
    for dir in [reference, one_thread, resumed] {
        fs::remove_dir_all(dir).unwrap();
    }
}

#[test]
fn pruning_is_refused_for_one_population_task_and_for_a_single_population() {
    let (config, _) = half_fit_config("refused", 3);
    let dir = fresh_dir("pruning-task");
    let task = EvolutionSettings {
        population_index: Some(0),
        ..settings(&config, &dir, 1)
    };
    let error = Evolution::create(task).unwrap_err();
    assert!(matches!(error, EvolveError::Invalid { .. }), "{error}");
    assert!(error.to_string().contains("--population-index"), "{error}");
    assert!(!dir.join("population_0").exists(), "nothing was written");

    let mut single = config.clone();
    single.optimizer.populations = 1;
    let error = single.validate("test").unwrap_err().to_string();
    assert!(error.contains("at least 2 populations"), "{error}");
    let mut never = config;
    never.optimizer.pruning = Some(PruningConfig {
        after: 0,
        threshold: 50.0,
    });
    let error = never.validate("test").unwrap_err().to_string();
    assert!(error.contains("optimizer.pruning.after"), "{error}");
    fs::remove_dir_all(dir).unwrap();
}
