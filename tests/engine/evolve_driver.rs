//! The evolution driver through the library: resume, interrupts, merge of one-population
//! tasks, bounds, and what the observer receives.

use std::fs;
use std::sync::atomic::AtomicBool;

use crate::support::evolution_settings as settings;
use crate::support::{assert_same_run_files, fresh_dir, small_evolution_config, CancelDuring};
use spikewalk_engine::config::{Config, OptimizerKind};
use spikewalk_engine::evolve::{
    population_seed, EvaluationProgress, Evolution, EvolutionObserver, EvolutionSettings,
    EvolveError, GenerationReport, Manifest, NoObserver, RunEvent, RunOutcome, RunStart, RunStatus,
};
use spikewalk_engine::runs::checkpoint::Checkpoint;
use spikewalk_engine::runs::genome_file::{read_published_csv, CsvRow, GenomeFile};
use spikewalk_engine::runs::{merge, RunError};

fn run_to_end(settings: EvolutionSettings) -> RunOutcome {
    let outcome = Evolution::create(settings)
        .expect("run starts")
        .run(&mut NoObserver, &AtomicBool::new(false))
        .expect("run completes");
    assert_eq!(outcome.status, RunStatus::Complete);
    outcome
}

fn resume_to_end(settings: EvolutionSettings) -> RunOutcome {
    let outcome = Evolution::resume(settings)
        .expect("run resumes")
        .run(&mut NoObserver, &AtomicBool::new(false))
        .expect("resumed run completes");
    assert_eq!(outcome.status, RunStatus::Complete);
    outcome
}

/// Runs until cancelled during `generation` and checks what is left on disk.
fn interrupt_during(settings: EvolutionSettings, generation: usize) {
    let dir = settings.out_dir.clone();
    let cancel = AtomicBool::new(false);
    assert!(
        generation > 0,
        "the cancel is set when the previous generation ends"
    );
    let mut observer = CancelDuring {
        generation,
        cancel: &cancel,
    };
    let outcome = Evolution::create(settings)
        .unwrap()
        .run(&mut observer, &cancel)
        .unwrap();
    assert_eq!(outcome.status, RunStatus::Interrupted);
    assert_eq!(outcome.completed_generations, generation);
    let checkpoint = Checkpoint::read(&dir.join("checkpoint")).unwrap();
    assert_eq!(checkpoint.completed_generations, generation);
    let manifest = Manifest::read(&dir.join("manifest.json")).unwrap();
    assert_eq!(manifest.status, RunStatus::Interrupted);
    let summary = fs::read_to_string(dir.join("summary.csv")).unwrap();
    let populations = manifest.population_count;
    assert_eq!(
        summary.lines().count(),
        1 + generation * populations,
        "the dropped generation left rows in summary.csv"
    );
}

#[test]
fn interrupted_and_resumed_run_equals_an_uninterrupted_one() {
    let config = small_evolution_config(2, 3);
    let reference = fresh_dir("driver-resume-reference");
    run_to_end(settings(&config, &reference, 2));

    let resumed = fresh_dir("driver-resume-interrupted");
    interrupt_during(settings(&config, &resumed, 2), 2);
    resume_to_end(settings(&config, &resumed, 1));
    assert_same_run_files(&reference, &resumed, &[]);
    let manifest = Manifest::read(&resumed.join("manifest.json")).unwrap();
    assert_eq!(manifest.sessions.len(), 2);
    assert_eq!(manifest.sessions[1].first_generation, 2);
    for dir in [reference, resumed] {
        fs::remove_dir_all(dir).unwrap();
    }
}

#[test]
fn resume_drops_rows_a_killed_process_wrote_after_its_last_checkpoint() {
    let config = small_evolution_config(2, 3);
    let reference = fresh_dir("driver-killed-reference");
    run_to_end(settings(&config, &reference, 2));

    // A kill between appending generation 1's rows and committing its checkpoint leaves
    // rows (the last one possibly cut short) beyond the generation-1 checkpoint.
    let killed = fresh_dir("driver-killed");
    interrupt_during(settings(&config, &killed, 2), 1);
    for file in ["run_0.csv", "summary.csv"] {
        let reference_text = fs::read_to_string(reference.join(file)).unwrap();
        let row = reference_text
            .lines()
            .find(|line| line.starts_with("1,"))
            .expect("a generation-1 row");
        let mut text = fs::read_to_string(killed.join(file)).unwrap();
        assert!(!text.contains(row));
        text.push_str(row);
        text.push('\n');
        text.push_str(&row[..row.len() / 2]);
        fs::write(killed.join(file), text).unwrap();
    }
    resume_to_end(settings(&config, &killed, 2));
    assert_same_run_files(&reference, &killed, &[]);
    for dir in [reference, killed] {
        fs::remove_dir_all(dir).unwrap();
    }
}

#[test]
fn resumed_run_may_be_extended_to_more_generations() {
    let long = small_evolution_config(1, 3);
    let reference = fresh_dir("driver-extend-reference");
    run_to_end(settings(&long, &reference, 2));

    let mut short = long.clone();
    short.optimizer.generations = 2;
    let extended = fresh_dir("driver-extend");
    run_to_end(settings(&short, &extended, 2));
    resume_to_end(settings(&long, &extended, 2));
    assert_same_run_files(&reference, &extended, &[]);
    for dir in [reference, extended] {
        fs::remove_dir_all(dir).unwrap();
    }
}

#[test]
fn resume_refuses_a_different_config_and_a_directory_without_checkpoint() {
    let config = small_evolution_config(1, 1);
    let dir = fresh_dir("driver-resume-refusals");
    run_to_end(settings(&config, &dir, 1));
    let mut other = config.clone();
    other.optimizer.sigma = 0.5;
    let error = Evolution::resume(settings(&other, &dir, 1)).unwrap_err();
    assert!(
        matches!(&error, EvolveError::Run(RunError::ConfigMismatch { differences, .. })
            if differences.contains("optimizer.sigma")),
        "{error}"
    );
    let empty = fresh_dir("driver-resume-empty");
    let error = Evolution::resume(settings(&config, &empty, 1)).unwrap_err();
    assert!(
        matches!(error, EvolveError::Run(RunError::NoCheckpoint { .. })),
        "{error}"
    );
    let error = Evolution::create(settings(&config, &dir, 1)).unwrap_err();
    assert!(
        matches!(error, EvolveError::Run(RunError::AlreadyARun { .. })),
        "{error}"
    );
    for dir in [dir, empty] {
        fs::remove_dir_all(dir).unwrap();
    }
}

#[test]
fn merge_of_population_index_runs_equals_the_combined_run() {
    let config = small_evolution_config(2, 3);
    let combined = fresh_dir("driver-merge-combined");
    run_to_end(settings(&config, &combined, 2));

    let tasks = fresh_dir("driver-merge-tasks");
    for index in [1, 0] {
        run_to_end(EvolutionSettings {
            population_index: Some(index),
            ..settings(&config, &tasks, 1)
        });
    }
    let report = merge(&tasks).unwrap();
    assert!(report.missing.is_empty());
    assert_eq!(report.manifest.status, RunStatus::Complete);
    // The tasks keep their own state under population_<i>/; the combined run's checkpoint
    // has no counterpart. Everything else must be equal.
    let task_files: Vec<String> = crate::support::files_under(&tasks)
        .into_iter()
        .filter(|f| f.starts_with("population_0") || f.starts_with("population_1"))
        .map(|f| f.display().to_string())
        .collect();
    let mut skip: Vec<&str> = task_files.iter().map(String::as_str).collect();
    skip.push("checkpoint");
    assert_same_run_files(&combined, &tasks, &skip);
    let seeds: Vec<u64> = report.manifest.populations.iter().map(|p| p.seed).collect();
    assert_eq!(
        seeds,
        [population_seed(42, 0), population_seed(42, 1)],
        "population seeds derive from (base seed, index)"
    );
    for dir in [combined, tasks] {
        fs::remove_dir_all(dir).unwrap();
    }
}

#[test]
fn merge_names_missing_populations_and_refuses_a_directory_without_tasks() {
    let config = small_evolution_config(3, 1);
    let tasks = fresh_dir("driver-merge-missing");
    run_to_end(EvolutionSettings {
        population_index: Some(1),
        ..settings(&config, &tasks, 1)
    });
    let report = merge(&tasks).unwrap();
    assert_eq!(report.missing, [0, 2]);
    assert_eq!(report.manifest.status, RunStatus::Interrupted);
    assert_eq!(report.best.unwrap().population, 1);
    let empty = fresh_dir("driver-merge-empty");
    assert!(matches!(merge(&empty), Err(RunError::Invalid { .. })));
    for dir in [tasks, empty] {
        fs::remove_dir_all(dir).unwrap();
    }
}

#[test]
fn short_evolution_improves_on_generation_zero() {
    let mut config = small_evolution_config(1, 8);
    config.steps = 200;
    config.optimizer.popsize = 6;
    let dir = fresh_dir("driver-improves");
    let outcome = run_to_end(settings(&config, &dir, 2));
    let first = read_published_csv(&dir.join("run_0.csv"), CsvRow::Generation(0)).unwrap();
    let last = read_published_csv(&dir.join("run_0.csv"), CsvRow::Generation(7)).unwrap();
    let best = outcome.best.unwrap();
    assert!(
        best.fitness < first.best_fitness,
        "best {} after 8 generations, generation 0 had {}",
        best.fitness,
        first.best_fitness
    );
    assert!(best.generation > 0);
    assert_eq!(last.best_so_far, best.fitness.min(100.0));
    // best.json replays to its recorded fitness.
    let file = GenomeFile::read(&dir.join("best.json")).unwrap();
    let evaluator = spikewalk_engine::evaluate::Evaluator::new(&file.config).unwrap();
    let outcomes = evaluator
        .run(spikewalk_engine::evaluate::Job::one(&file.genome))
        .unwrap();
    assert_eq!(outcomes[0].fitness, best.fitness);
    assert_eq!(file.generation, Some(best.generation));
    fs::remove_dir_all(dir).unwrap();
}

#[test]
fn bounded_runs_evaluate_only_genomes_within_the_bounds() {
    // exp-framework bounds every third gene (the thresholds) to [0, 2e5]; with the mean on
    // that lower bound, unclipped samples would have negative thresholds half the time.
    for kind in [OptimizerKind::SepCma, OptimizerKind::Rmhc] {
        let mut config = Config::builtin("exp-framework").unwrap();
        config.robot = crate::support::robot_file("ubot.json");
        config.world = crate::support::robot_file("platform.json");
        config.steps = 100;
        config.optimizer.kind = kind;
        config.optimizer.popsize = 4;
        config.optimizer.generations = 3;
        let dir = fresh_dir(&format!("driver-bounds-{kind:?}"));
        let mut recorder = Recorder::default();
        Evolution::create(settings(&config, &dir, 2))
            .unwrap()
            .run(&mut recorder, &AtomicBool::new(false))
            .unwrap();
        let bounds = config.gene_bounds(8).unwrap().unwrap();
        let genomes = recorder
            .reports
            .iter()
            .flat_map(|r| r.populations.iter().map(|p| p.best_genome.clone()));
        let mut checked = 0;
        for genome in genomes {
            for (gene, (value, [low, high])) in genome.iter().zip(&bounds).enumerate() {
                assert!(
                    (*low..=*high).contains(value),
                    "{kind:?}: gene {gene} = {value} outside [{low}, {high}]"
                );
            }
            checked += 1;
        }
        assert_eq!(checked, 3);
        fs::remove_dir_all(dir).unwrap();
    }
}

/// Keeps everything the observer is told.
#[derive(Default)]
struct Recorder {
    starts: Vec<RunStart>,
    progress: Vec<EvaluationProgress>,
    reports: Vec<GenerationReport>,
    events: Vec<RunEvent>,
    finishes: Vec<RunOutcome>,
}

impl EvolutionObserver for Recorder {
    fn on_start(&mut self, start: &RunStart) {
        self.starts.push(start.clone());
    }
    fn on_evaluation(&mut self, progress: &EvaluationProgress) {
        self.progress.push(*progress);
    }
    fn on_generation(&mut self, report: &GenerationReport) {
        self.reports.push(report.clone());
    }
    fn on_event(&mut self, event: &RunEvent) {
        self.events.push(event.clone());
    }
    fn on_finish(&mut self, outcome: &RunOutcome) {
        self.finishes.push(outcome.clone());
    }
}

#[test]
fn observer_reports_match_the_files_and_each_other() {
    let config = small_evolution_config(2, 3);
    let dir = fresh_dir("driver-observer");
    let mut recorder = Recorder::default();
    let outcome = Evolution::create(settings(&config, &dir, 2))
        .unwrap()
        .run(&mut recorder, &AtomicBool::new(false))
        .unwrap();

    let [start] = recorder.starts.as_slice() else {
        panic!("one on_start, got {}", recorder.starts.len());
    };
    assert_eq!(start.populations, [0, 1]);
    assert_eq!(start.evaluations_per_generation(), 8);
    assert_eq!(start.genome_len, 72);
    assert_eq!(recorder.finishes, std::slice::from_ref(&outcome));

    // Evaluations are counted 1..=8 in every generation.
    assert_eq!(recorder.progress.len(), 3 * 8);
    for (i, progress) in recorder.progress.iter().enumerate() {
        assert_eq!(
            (progress.generation, progress.done, progress.total),
            (i / 8, i % 8 + 1, 8)
        );
    }

    // summary.csv holds exactly the reported statistics.
    let mut expected_summary =
        String::from("generation,population,best,mean,median,worst,best_so_far,sigma\n");
    let mut previous_best = f64::INFINITY;
    let mut new_bests = Vec::new();
    for (generation, report) in recorder.reports.iter().enumerate() {
        assert_eq!(report.generation, generation);
        assert_eq!(report.evaluations, 8);
        for population in &report.populations {
            let stats = population.fitness;
            assert!(stats.best <= stats.q25 && stats.q25 <= stats.median);
            assert!(stats.median <= stats.q75 && stats.q75 <= stats.worst);
            assert!(stats.best <= stats.mean && stats.mean <= stats.worst);
            expected_summary.push_str(&format!(
                "{generation},{},{:?},{:?},{:?},{:?},{:?},{:?}\n",
                population.population,
                stats.best,
                stats.mean,
                stats.median,
                stats.worst,
                population.best_so_far,
                population.sigma.unwrap()
            ));
        }
        let generation_best = report
            .populations
            .iter()
            .map(|p| p.fitness.best)
            .fold(f64::INFINITY, f64::min);
        assert_eq!(report.best.fitness, generation_best);
        assert!(report.best_so_far.fitness <= previous_best);
        assert_eq!(report.new_best, report.best_so_far.fitness < previous_best);
        if report.new_best {
            new_bests.push(generation);
        }
        previous_best = report.best_so_far.fitness;
    }
    assert_eq!(
        fs::read_to_string(dir.join("summary.csv")).unwrap(),
        expected_summary
    );
    let event_generations: Vec<usize> = recorder
        .events
        .iter()
        .map(|event| match event {
            RunEvent::NewBest { generation, .. } => *generation,
            other => panic!("unexpected event {other}"),
        })
        .collect();
    assert_eq!(event_generations, new_bests);
    let best = outcome.best.unwrap();
    assert_eq!(&best, &recorder.reports[2].best_so_far);
    let file = GenomeFile::read(&dir.join("best.json")).unwrap();
    assert_eq!(file.genome, best.genome);
    assert_eq!(file.population, Some(best.population));
    fs::remove_dir_all(dir).unwrap();
}

#[test]
fn population_whose_optimizer_stops_is_finished_and_the_run_completes() {
    // sigma = 1e5 trips CMA-ES's TolXUp (sigma * max D > 1e4) at its first tell.
    let mut config = small_evolution_config(2, 3);
    config.optimizer.sigma = 1e5;
    let dir = fresh_dir("driver-stop");
    let mut recorder = Recorder::default();
    let outcome = Evolution::create(settings(&config, &dir, 2))
        .unwrap()
        .run(&mut recorder, &AtomicBool::new(false))
        .unwrap();
    assert_eq!(outcome.status, RunStatus::Complete);
    assert_eq!(outcome.completed_generations, 1);
    let stopped: Vec<(usize, usize)> = recorder
        .events
        .iter()
        .filter_map(|event| match event {
            RunEvent::PopulationStopped {
                generation,
                population,
                ..
            } => Some((*generation, *population)),
            _ => None,
        })
        .collect();
    assert_eq!(stopped, [(0, 0), (0, 1)]);
    let manifest = Manifest::read(&dir.join("manifest.json")).unwrap();
    assert!(manifest.populations.iter().all(|p| p.stopped.is_some()));
    let rows = fs::read_to_string(dir.join("run_1.csv"))
        .unwrap()
        .lines()
        .count();
    assert_eq!(rows, 2, "header and generation 0 only");
    fs::remove_dir_all(dir).unwrap();
}
