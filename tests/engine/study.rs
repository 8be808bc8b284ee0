//! Studies over seeds through the library: the table equals what the seeds' run
//! directories hold, a study refuses other settings than its own, and an interrupted study
//! run again ends with the files of an uninterrupted one.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use crate::support::{
    assert_same_run_files, fresh_dir, read_csv, read_json, small_evolution_config,
};
use spikewalk_engine::config::Config;
use spikewalk_engine::evolve::{EvolutionObserver, GenerationReport, NoObserver};
use spikewalk_engine::study::{
    seed_dir, NoStudyObserver, SeedStart, SeedState, Study, StudyError, StudyObserver,
    StudyOutcome, StudySettings,
};

/// 3 populations of 4 over `generations` generations of 48-step episodes.
fn tiny_config(generations: usize) -> Config {
    let mut config = small_evolution_config(3, generations);
    config.steps = 48;
    config
}

fn settings(dir: &Path, seeds: &[u64], config: Config) -> StudySettings {
    StudySettings {
        config,
        seeds: seeds.to_vec(),
        dir: dir.to_path_buf(),
        threads: 2,
        program: Default::default(),
    }
}

fn run_to_completion(study: &Study) {
    let outcome = study
        .run(
            &mut NoStudyObserver,
            &mut NoObserver,
            &AtomicBool::new(false),
        )
        .unwrap();
    assert!(
        matches!(outcome, StudyOutcome::Complete { .. }),
        "{outcome:?}"
    );
}

/// numpy's default (linear) quantile of sorted values, written out again for the test.
fn numpy_quantile(sorted: &[f64], p: f64) -> f64 {
    let h = (sorted.len() - 1) as f64 * p;
    let (lo, hi) = (h.floor() as usize, h.ceil() as usize);
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

#[test]
fn the_study_table_equals_what_the_seeds_run_directories_hold() {
    let dir = fresh_dir("study-table").join("study");
    let seeds = [5, 6];
    let study = Study::open(settings(&dir, &seeds, tiny_config(3))).unwrap();
    let outcome = study
        .run(
            &mut NoStudyObserver,
            &mut NoObserver,
            &AtomicBool::new(false),
        )
        .unwrap();
    let StudyOutcome::Complete { table } = outcome else {
        panic!("not complete: {outcome:?}");
    };
    assert_eq!(
        std::fs::read_to_string(dir.join("study.csv")).unwrap(),
        table.to_csv()
    );
    assert_eq!(table.rows.len(), 2);
    for (row, seed) in table.rows.iter().zip(seeds) {
        let run = seed_dir(&dir, seed);
        assert_eq!(row.seed, seed);
        let manifest = read_json(&run.join("manifest.json"));
        assert_eq!(manifest["config"]["optimizer"]["seed"], seed);
        assert_eq!(manifest["status"], "complete");
        // The best genome file says where the best fitness was reached.
        let best = read_json(&run.join("best.json"));
        assert_eq!(Some(row.best_fitness), best["fitness"].as_f64());
        assert_eq!(
            Some(row.best_generation as u64),
            best["generation"].as_u64()
        );
        assert_eq!(
            Some(row.best_population as u64),
            best["population"].as_u64()
        );
        // The published-layout CSVs hold every population's best so far.
        let mut finals = Vec::new();
        let mut run_best = [f64::INFINITY; 3];
        for population in 0..3 {
            let (header, rows) = read_csv(&run.join(format!("run_{population}.csv")));
            let column = header.iter().position(|h| h == "best_so_far").unwrap();
            assert_eq!(rows.len(), 3);
            for row in &rows {
                let generation = row[0] as usize;
                run_best[generation] = run_best[generation].min(row[column]);
            }
            finals.push(rows.last().unwrap()[column]);
        }
        finals.sort_by(f64::total_cmp);
        assert_eq!((row.generations, row.populations), (3, 3));
        let spread = &row.final_spread;
        assert_eq!(spread.q25, numpy_quantile(&finals, 0.25));
        assert_eq!(spread.median, numpy_quantile(&finals, 0.5));
        assert_eq!(spread.q75, numpy_quantile(&finals, 0.75));
        assert_eq!(
            row.populations_above,
            finals.iter().filter(|&&v| v > 90.0).count()
        );
        assert_eq!(
            row.first_generation_below,
            run_best.iter().position(|&v| v < 30.0)
        );
    }
    std::fs::remove_dir_all(dir.parent().unwrap()).unwrap();
}

#[test]
fn a_study_refuses_other_seeds_or_settings_but_may_grow_its_generations() {
    let root = fresh_dir("study-settings");
    let dir = root.join("study");
    let study = Study::open(settings(&dir, &[5, 6], tiny_config(1))).unwrap();
    run_to_completion(&study);
    // An open study holds its directory's lock: a second one is refused while it lives.
    let locked = Study::open(settings(&dir, &[5, 6], tiny_config(1))).unwrap_err();
    assert!(
        locked
            .to_string()
            .contains("is writing it; wait for it to end"),
        "{locked}"
    );
    drop(study);

    let other_seeds = Study::open(settings(&dir, &[5], tiny_config(1))).unwrap_err();
    assert!(
        other_seeds.to_string().contains("its seeds are 5,6, not 5"),
        "{other_seeds}"
    );
    let mut other_sigma = tiny_config(1);
    other_sigma.optimizer.sigma = 0.5;
    let error = Study::open(settings(&dir, &[5, 6], other_sigma)).unwrap_err();
    assert!(
        matches!(error, StudyError::Mismatch { .. })
            && error
                .to_string()
                .contains("optimizer.sigma: 1.0 in the study, 0.5 requested"),
        "{error}"
    );

    // More generations: every finished seed becomes unfinished, and study.json says so.
    let longer = Study::open(settings(&dir, &[5, 6], tiny_config(2))).unwrap();
    let states: Vec<SeedState> = longer.plan().unwrap().iter().map(|p| p.state).collect();
    let unfinished = SeedState::Unfinished {
        completed_generations: 1,
    };
    assert_eq!(states, [unfinished, unfinished]);
    assert_eq!(
        read_json(&dir.join("study.json"))["config"]["optimizer"]["generations"],
        2
    );
    drop(longer);
    let back = Study::open(settings(&dir, &[5, 6], tiny_config(1))).unwrap();
    let states: Vec<SeedState> = back.plan().unwrap().iter().map(|p| p.state).collect();
    assert_eq!(states, [SeedState::Finished, SeedState::Finished]);

    // A directory holding something else, and settings that cannot work.
    let occupied = root.join("occupied");
    std::fs::create_dir_all(&occupied).unwrap();
    std::fs::write(occupied.join("notes.txt"), "mine").unwrap();
    let error = Study::open(settings(&occupied, &[5], tiny_config(1))).unwrap_err();
    assert!(matches!(error, StudyError::NotAStudy { .. }), "{error}");
    let fresh = root.join("fresh");
    let error = Study::open(settings(&fresh, &[5, 7, 5], tiny_config(1))).unwrap_err();
    assert!(
        error.to_string().contains("seed 5 is listed twice"),
        "{error}"
    );
    let error = Study::open(settings(&fresh, &[], tiny_config(1))).unwrap_err();
    assert!(error.to_string().contains("at least one seed"), "{error}");
    let mut no_robot = tiny_config(1);
    no_robot.robot = PathBuf::from("/nonexistent/robot.json");
    assert!(Study::open(settings(&fresh, &[5], no_robot)).is_err());
    assert!(
        !fresh.exists(),
        "a study that cannot run left a directory behind"
    );
    std::fs::remove_dir_all(root).unwrap();
}

/// Raises `cancel` after the `at`-th generation the study completes (over all seeds).
struct CancelAfter {
    at: usize,
    seen: usize,
    cancel: Arc<AtomicBool>,
}

impl EvolutionObserver for CancelAfter {
    fn on_generation(&mut self, _report: &GenerationReport) {
        self.seen += 1;
        if self.seen == self.at {
            self.cancel.store(true, Ordering::SeqCst);
        }
    }
}

/// Remembers where each seed stood when the study reached it.
#[derive(Default)]
struct States(Vec<(u64, SeedState)>);

impl StudyObserver for States {
    fn on_seed(&mut self, start: &SeedStart) {
        self.0.push((start.plan.seed, start.plan.state));
    }
}

#[test]
fn an_interrupted_study_run_again_ends_with_the_files_of_an_uninterrupted_one() {
    let root = fresh_dir("study-resume");
    let reference = root.join("reference");
    run_to_completion(&Study::open(settings(&reference, &[5, 6], tiny_config(3))).unwrap());
    // Fewer generations than the seeds have done is refused, and leaves study.json as it was.
    let before = std::fs::read(reference.join("study.json")).unwrap();
    let shorter = Study::open(settings(&reference, &[5, 6], tiny_config(2))).unwrap_err();
    assert!(
        shorter
            .to_string()
            .contains("seed 5 has 3 generations complete, more than the 2 asked for"),
        "{shorter}"
    );
    assert_eq!(std::fs::read(reference.join("study.json")).unwrap(), before);

    let dir = root.join("interrupted");
    let study = Study::open(settings(&dir, &[5, 6], tiny_config(3))).unwrap();
    let cancel = Arc::new(AtomicBool::new(false));
    // Seed 5's three generations, then seed 6's first.
    let mut observer = CancelAfter {
        at: 4,
        seen: 0,
        cancel: Arc::clone(&cancel),
    };
    let outcome = study
        .run(&mut NoStudyObserver, &mut observer, &cancel)
        .unwrap();
    match outcome {
        StudyOutcome::Interrupted {
            seed,
            seeds_complete,
            run: Some(run),
        } => {
            assert_eq!((seed, seeds_complete), (6, 1));
            assert_eq!(run.completed_generations, 1);
        }
        other => panic!("not interrupted in seed 6: {other:?}"),
    }
    assert!(
        !dir.join("study.csv").exists(),
        "a table of an unfinished study"
    );

    drop(study);
    let again = Study::open(settings(&dir, &[5, 6], tiny_config(3))).unwrap();
    let mut states = States::default();
    let outcome = again
        .run(&mut states, &mut NoObserver, &AtomicBool::new(false))
        .unwrap();
    assert!(matches!(outcome, StudyOutcome::Complete { .. }));
    assert_eq!(
        states.0,
        [
            (5, SeedState::Finished),
            (
                6,
                SeedState::Unfinished {
                    completed_generations: 1
                }
            )
        ]
    );
    drop(again);
    assert_same_run_files(&reference, &dir, &[]);
    std::fs::remove_dir_all(root).unwrap();
}
