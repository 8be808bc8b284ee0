//! Run directories never mix or lose data: one writer at a time, a resume only of the run
//! the files belong to and only with every committed row present, a failed run marked as
//! such, and a merge that reports what is complete.

use std::fs;
use std::path::Path;
use std::sync::atomic::AtomicBool;

use crate::support::{assert_same_run_files, fresh_dir, small_evolution_config};
use spikewalk_engine::config::Config;
use spikewalk_engine::evolve::{
    Evolution, EvolutionObserver, EvolutionSettings, EvolveError, GenerationReport, Manifest,
    NoObserver, RunOutcome, RunStatus,
};
use spikewalk_engine::runs::{merge, RunError};

fn settings(config: &Config, dir: &Path, task: Option<usize>) -> EvolutionSettings {
    EvolutionSettings {
        config: config.clone(),
        out_dir: dir.to_path_buf(),
        population_index: task,
        threads: 2,
        program: Default::default(),
    }
}

fn run(settings: EvolutionSettings) -> RunOutcome {
    Evolution::create(settings)
        .expect("run starts")
        .run(&mut NoObserver, &AtomicBool::new(false))
        .expect("run ends")
}

fn resume(settings: EvolutionSettings) -> Result<RunOutcome, EvolveError> {
    Evolution::resume(settings)?.run(&mut NoObserver, &AtomicBool::new(false))
}

fn resume_error(settings: EvolutionSettings) -> String {
    match Evolution::resume(settings) {
        Ok(_) => panic!("the resume was accepted"),
        Err(error) => error.to_string(),
    }
}

#[test]
fn a_second_writer_of_a_run_is_refused_with_the_holders_pid_and_host() {
    let dir = fresh_dir("integrity-two-writers");
    let config = small_evolution_config(2, 3);
    let first = Evolution::create(settings(&config, &dir, None)).unwrap();
    let text = resume_error(settings(&config, &dir, None));
    assert!(text.contains("is writing it"), "{text}");
    assert!(
        text.contains(&format!("pid {}", std::process::id())),
        "{text}"
    );
    let host = gethostname_of_this_machine();
    assert!(text.contains(&host), "{text}");
    // A task of the same run and a merge are refused too while the whole run writes.
    assert!(matches!(
        Evolution::resume(settings(&config, &dir, Some(0))),
        Err(EvolveError::Run(RunError::Locked { .. }))
            | Err(EvolveError::Run(RunError::NoCheckpoint { .. }))
    ));
    assert!(matches!(merge(&dir), Err(RunError::Locked { .. })));
    first.run(&mut NoObserver, &AtomicBool::new(false)).unwrap();
    // Once it has ended, the run can be continued again.
    let mut longer = config.clone();
    longer.optimizer.generations = 4;
    assert_eq!(
        resume(settings(&longer, &dir, None))
            .unwrap()
            .completed_generations,
        4
    );
    fs::remove_dir_all(dir).unwrap();
}

fn gethostname_of_this_machine() -> String {
    fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|h| h.trim().to_owned())
        .unwrap_or_default()
}

#[test]
fn tasks_of_one_array_run_side_by_side_but_never_twice_or_beside_a_whole_run() {
    let dir = fresh_dir("integrity-tasks");
    let config = small_evolution_config(3, 2);
    let zero = Evolution::create(settings(&config, &dir, Some(0))).unwrap();
    let one = Evolution::create(settings(&config, &dir, Some(1))).unwrap();
    let again = resume_error(settings(&config, &dir, Some(1)));
    assert!(again.contains("--population-index 1"), "{again}");
    let whole = match Evolution::create(settings(&config, &dir, None)) {
        Ok(_) => panic!("a whole run beside tasks is refused"),
        Err(error) => error.to_string(),
    };
    assert!(
        whole.contains("--population-index 0") && whole.contains("--population-index 1"),
        "{whole}"
    );
    assert!(matches!(merge(&dir), Err(RunError::Locked { .. })));
    for task in [zero, one] {
        task.run(&mut NoObserver, &AtomicBool::new(false)).unwrap();
    }
    run(settings(&config, &dir, Some(2)));
    let report = merge(&dir).unwrap();
    assert!(report.is_complete());
    fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_checkpoint_copied_from_another_run_is_refused() {
    let here = fresh_dir("integrity-copied-here");
    let there = fresh_dir("integrity-copied-there");
    let config = small_evolution_config(2, 2);
    let mut other = config.clone();
    other.optimizer.seed += 1;
    run(settings(&config, &here, None));
    run(settings(&other, &there, None));
    fs::copy(there.join("checkpoint"), here.join("checkpoint")).unwrap();
    // The stored config is the copied checkpoint's: the manifest tells the runs apart.
    let text = resume_error(settings(&other, &here, None));
    assert!(text.contains("belongs to another run"), "{text}");
    assert!(
        text.contains(&format!("seed {}", config.optimizer.seed)),
        "{text}"
    );
    for dir in [here, there] {
        fs::remove_dir_all(dir).unwrap();
    }
}

#[test]
fn a_run_csv_of_another_run_is_refused() {
    let here = fresh_dir("integrity-csv-here");
    let there = fresh_dir("integrity-csv-there");
    let config = small_evolution_config(2, 3);
    let mut other = config.clone();
    other.optimizer.seed += 1;
    run(settings(&config, &here, None));
    run(settings(&other, &there, None));
    fs::copy(there.join("run_0.csv"), here.join("run_0.csv")).unwrap();
    let mut longer = config.clone();
    longer.optimizer.generations = 4;
    let text = resume_error(settings(&longer, &here, None));
    assert!(text.contains("run_0.csv"), "{text}");
    assert!(text.contains("another run"), "{text}");
    for dir in [here, there] {
        fs::remove_dir_all(dir).unwrap();
    }
}

#[test]
fn a_run_csv_missing_committed_generations_is_refused_naming_them() {
    let dir = fresh_dir("integrity-missing-rows");
    let config = small_evolution_config(2, 5);
    run(settings(&config, &dir, None));
    let path = dir.join("run_1.csv");
    let text = fs::read_to_string(&path).unwrap();
    let kept: Vec<&str> = text.lines().take(3).collect(); // header, generations 0 and 1
    fs::write(&path, format!("{}\n", kept.join("\n"))).unwrap();
    let mut longer = config.clone();
    longer.optimizer.generations = 6;
    let error = resume_error(settings(&longer, &dir, None));
    assert!(error.contains("run_1.csv"), "{error}");
    assert!(error.contains("generations 2-4"), "{error}");
    fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_summary_missing_committed_rows_is_refused_naming_them() {
    let dir = fresh_dir("integrity-missing-summary");
    let config = small_evolution_config(2, 3);
    run(settings(&config, &dir, None));
    let path = dir.join("summary.csv");
    let text = fs::read_to_string(&path).unwrap();
    let kept: String = text
        .lines()
        .filter(|line| !line.starts_with("1,1,"))
        .map(|line| format!("{line}\n"))
        .collect();
    fs::write(&path, kept).unwrap();
    let mut longer = config.clone();
    longer.optimizer.generations = 4;
    let error = resume_error(settings(&longer, &dir, None));
    assert!(error.contains("summary.csv"), "{error}");
    assert!(error.contains("generation 1 of population 1"), "{error}");
    fs::remove_dir_all(dir).unwrap();
}

/// Turns `best.json` into a directory once generation 0 is on disk, so that writing
/// generation 1 fails as a full disk would.
struct BreakBestFile<'a> {
    dir: &'a Path,
}

impl EvolutionObserver for BreakBestFile<'_> {
    fn on_generation(&mut self, report: &GenerationReport) {
        if report.generation == 0 {
            let best = self.dir.join("best.json");
            fs::remove_file(&best).unwrap();
            fs::create_dir_all(best.join("blocked")).unwrap();
        }
    }
}

#[test]
fn an_error_during_a_run_marks_it_failed_with_the_error_and_the_time() {
    let dir = fresh_dir("integrity-failed");
    let reference = fresh_dir("integrity-failed-reference");
    let config = small_evolution_config(2, 3);
    let error = Evolution::create(settings(&config, &dir, None))
        .unwrap()
        .run(&mut BreakBestFile { dir: &dir }, &AtomicBool::new(false))
        .expect_err("the run fails when best.json cannot be written");
    let manifest = Manifest::read(&dir.join("manifest.json")).unwrap();
    assert_eq!(manifest.status, RunStatus::Failed);
    let failure = manifest.error.expect("the manifest holds the error");
    assert_eq!(failure.message, error.to_string());
    assert!(failure.message.contains("best.json"), "{}", failure.message);
    assert!(failure.time.ends_with('Z'), "{}", failure.time);
    let session = manifest.sessions.last().unwrap();
    assert_eq!(session.status, RunStatus::Failed);
    assert!(session.finished.is_some());
    // With the cause removed, the run resumes from its last checkpoint to the same end.
    fs::remove_dir_all(dir.join("best.json")).unwrap();
    assert_eq!(
        resume(settings(&config, &dir, None)).unwrap().status,
        RunStatus::Complete
    );
    run(settings(&config, &reference, None));
    assert_same_run_files(&reference, &dir, &[]);
    for dir in [dir, reference] {
        fs::remove_dir_all(dir).unwrap();
    }
}

/// Asks the run to stop once `generations` generations are complete.
struct StopAfter<'a> {
    generations: usize,
    cancel: &'a AtomicBool,
}

impl EvolutionObserver for StopAfter<'_> {
    fn on_generation(&mut self, report: &GenerationReport) {
        if report.generation + 1 == self.generations {
            self.cancel.store(true, std::sync::atomic::Ordering::SeqCst);
        }
    }
}

#[test]
fn merge_reports_what_is_complete_not_what_the_most_advanced_task_did() {
    let dir = fresh_dir("integrity-merge-partial");
    let config = small_evolution_config(3, 4);
    run(settings(&config, &dir, Some(0)));
    // Population 1 is interrupted after 2 of the 4 generations.
    let cancel = AtomicBool::new(false);
    let outcome = Evolution::create(settings(&config, &dir, Some(1)))
        .unwrap()
        .run(
            &mut StopAfter {
                generations: 2,
                cancel: &cancel,
            },
            &cancel,
        )
        .unwrap();
    assert_eq!(outcome.status, RunStatus::Interrupted);
    let report = merge(&dir).unwrap();
    assert!(!report.is_complete());
    assert_eq!(report.missing, vec![2]);
    assert_eq!(report.manifest.completed_generations, 0);
    run(settings(&config, &dir, Some(2)));
    let report = merge(&dir).unwrap();
    assert!(!report.is_complete());
    assert!(report.missing.is_empty());
    assert_eq!(report.manifest.completed_generations, 2);
    assert_eq!(report.manifest.status, RunStatus::Interrupted);
    assert_eq!(report.unfinished.len(), 1);
    assert_eq!(report.unfinished[0].population, 1);
    assert_eq!(report.unfinished[0].completed_generations, 2);
    resume(settings(&config, &dir, Some(1))).unwrap();
    let report = merge(&dir).unwrap();
    assert!(report.is_complete());
    assert_eq!(report.manifest.completed_generations, 4);
    fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_checkpoint_of_the_first_run_format_is_refused_saying_why() {
    let dir = fresh_dir("integrity-format-1");
    let config = small_evolution_config(1, 1);
    run(settings(&config, &dir, None));
    let path = dir.join("checkpoint");
    let text = fs::read_to_string(&path).unwrap();
    fs::write(
        &path,
        text.replacen("\"format_version\":2", "\"format_version\":1", 1),
    )
    .unwrap();
    let error = resume_error(settings(&config, &dir, None));
    assert!(error.contains("run format 1"), "{error}");
    assert!(error.contains("start the run again"), "{error}");
    fs::remove_dir_all(dir).unwrap();
}

#[test]
fn the_run_identity_is_the_same_in_manifest_checkpoint_and_every_task() {
    let whole = fresh_dir("integrity-identity-whole");
    let tasks = fresh_dir("integrity-identity-tasks");
    let config = small_evolution_config(2, 2);
    run(settings(&config, &whole, None));
    for task in 0..2 {
        run(settings(&config, &tasks, Some(task)));
    }
    merge(&tasks).unwrap();
    let id = Manifest::read(&whole.join("manifest.json")).unwrap().run_id;
    assert_eq!(id.len(), 64);
    let checkpoint =
        spikewalk_engine::runs::checkpoint::Checkpoint::read(&whole.join("checkpoint")).unwrap();
    assert_eq!(checkpoint.run_id, id);
    assert_eq!(
        Manifest::read(&tasks.join("manifest.json")).unwrap().run_id,
        id
    );
    assert_eq!(
        Manifest::read(&tasks.join("population_1/manifest.json"))
            .unwrap()
            .run_id,
        id
    );
    for dir in [whole, tasks] {
        fs::remove_dir_all(dir).unwrap();
    }
}
