//! Random corruptions of the files a run directory keeps (summary.csv, run_<p>.csv,
//! manifest.json, checkpoint, best.json) give an error with a message or a correct result,
//! never a panic, an abort or a hang: read alone, and read together as `resume`, `merge`,
//! `replay` and `plot` read them. A few dozen corrupted directories also go through the
//! binary, which must exit 0, or 1 with one line. The mutations are those of
//! `parser_fuzz`, from fixed seeds.

use std::fs;
use std::path::Path;
use std::process::Command;
use std::sync::atomic::AtomicBool;
use std::sync::OnceLock;

use proptest::test_runner::{Config as ProptestConfig, RngSeed, TestCaseError, TestRunner};

use crate::parser_fuzz::{mutate, mutations};
use crate::support::{evolution_settings, fresh_dir, small_evolution_config, TestDir};
use spikewalk_engine::evolve::{Evolution, NoObserver};
use spikewalk_engine::runs::genome_source::{best_of_generation, GenomeSource};
use spikewalk_engine::runs::history::FitnessHistory;
use spikewalk_engine::runs::rows::read_run_csv;
use spikewalk_engine::runs::Manifest;

/// Cases per file kind at the library level.
const CASES: u32 = 600;

/// A complete small run of 2 populations over 2 generations (sep-cma, 24-step episodes),
/// made once and shared; cases copy it.
fn pristine_run() -> &'static Path {
    static RUN: OnceLock<TestDir> = OnceLock::new();
    RUN.get_or_init(|| {
        let dir = fresh_dir("fuzz-run");
        let mut config = small_evolution_config(2, 2);
        config.steps = 24;
        config.optimizer.kind = spikewalk_engine::optim::OptimizerKind::SepCma;
        Evolution::create(evolution_settings(&config, &dir, 1))
            .unwrap()
            .run(&mut NoObserver, &AtomicBool::new(false))
            .unwrap();
        dir
    })
}

const FILES: [&str; 6] = [
    "summary.csv",
    "run_0.csv",
    "run_1.csv",
    "manifest.json",
    "checkpoint",
    "best.json",
];

fn copy_run(to: &Path) {
    for name in FILES {
        fs::copy(pristine_run().join(name), to.join(name)).unwrap();
    }
}

/// Everything the commands read from a run directory, as they read it: the messages of
/// the reads that refused it (each successful read is checked for what it promises).
fn read_everything(dir: &Path) -> Vec<String> {
    let mut errors = Vec::new();
    let mut note = |result: Result<(), String>| {
        if let Err(message) = result {
            errors.push(message);
        }
    };
    note(
        FitnessHistory::read(dir)
            .map_err(|e| e.to_string())
            .and_then(|history| {
                for generation in history.spread() {
                    let s = generation.populations;
                    let ordered = [s.min, s.q25, s.median, s.q75, s.max]
                        .windows(2)
                        .all(|w| w[0] <= w[1]);
                    if !ordered {
                        return Err(format!("quantiles out of order: {s:?}"));
                    }
                }
                Ok(())
            }),
    );
    let manifest = Manifest::read(&dir.join("manifest.json")).map_err(|e| e.to_string());
    if let Ok(manifest) = &manifest {
        for population in 0..manifest.population_count.min(2) {
            let path = dir.join(format!("run_{population}.csv"));
            note(
                read_run_csv(&path, manifest.genome_len)
                    .map_err(|e| e.to_string())
                    .and_then(|rows| {
                        match rows.iter().find(|r| r.genome.len() != manifest.genome_len) {
                            Some(row) => Err(format!("a row of {} genes", row.genome.len())),
                            None => Ok(()),
                        }
                    }),
            );
        }
        note(
            best_of_generation(dir, manifest, 1)
                .map(|_| ())
                .map_err(|e| e.to_string()),
        );
    }
    note(manifest.map(|_| ()));
    note(
        GenomeSource::load(&dir.join("best.json"), None, None)
            .map(|_| ())
            .map_err(|e| e.to_string()),
    );
    // What `evolve --resume` checks before it evaluates anything (3 generations: longer).
    let mut config = small_evolution_config(2, 3);
    config.steps = 24;
    config.optimizer.kind = spikewalk_engine::optim::OptimizerKind::SepCma;
    note(
        Evolution::resume(evolution_settings(&config, dir, 1))
            .map(drop)
            .map_err(|e| e.to_string()),
    );
    errors
}

#[test]
fn corrupted_run_files_are_refused_with_a_message_or_read_correctly() {
    let work = fresh_dir("fuzz-run-case");
    copy_run(&work);
    let originals: Vec<String> = FILES
        .iter()
        .map(|name| fs::read_to_string(pristine_run().join(name)).unwrap())
        .collect();
    let mut runner = TestRunner::new(ProptestConfig {
        cases: CASES * FILES.len() as u32,
        rng_seed: RngSeed::Fixed(26),
        failure_persistence: None,
        ..ProptestConfig::default()
    });
    let result = runner.run(&(0..FILES.len(), mutations()), |(which, edits)| {
        let path = work.join(FILES[which]);
        let text = mutate(&originals[which], &edits);
        fs::write(&path, &text).unwrap();
        let errors = read_everything(&work);
        fs::write(&path, &originals[which]).unwrap();
        if std::env::var_os("SPIKEWALK_FUZZ_COUNT").is_some() {
            eprintln!(
                "fuzz case: {} refused by {} reads",
                FILES[which],
                errors.len()
            );
        }
        match errors.iter().find(|message| message.trim().is_empty()) {
            Some(_) => Err(TestCaseError::fail(format!(
                "an error without a message for {} = {text:?}",
                FILES[which]
            ))),
            None => Ok(()),
        }
    });
    if let Err(failure) = result {
        panic!("{failure}");
    }
    // The pristine run reads without an error at all.
    copy_run(&work);
    assert_eq!(read_everything(&work), Vec::<String>::new());
}

#[test]
fn corrupted_run_directories_through_the_binary_exit_0_or_1_with_one_line() {
    let binary = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/debug/spikewalk");
    if !binary.exists() {
        assert!(
            std::env::var_os("SPIKEWALK_REQUIRE_CLI").is_none(),
            "SPIKEWALK_REQUIRE_CLI is set but {} is not built",
            binary.display()
        );
        eprintln!("skipped: {} is not built (cargo build)", binary.display());
        return;
    }
    let originals: Vec<String> = FILES
        .iter()
        .map(|name| fs::read_to_string(pristine_run().join(name)).unwrap())
        .collect();
    let mut runner = TestRunner::new(ProptestConfig {
        cases: 36,
        rng_seed: RngSeed::Fixed(27),
        failure_persistence: None,
        ..ProptestConfig::default()
    });
    let result = runner.run(
        &(0..FILES.len(), 0..3usize, mutations()),
        |(which, command, edits)| {
            let dir = fresh_dir("fuzz-cli");
            copy_run(&dir);
            fs::write(dir.join(FILES[which]), mutate(&originals[which], &edits)).unwrap();
            let dir_arg = dir.to_str().unwrap().to_owned();
            // Three commands take turns: each reads the whole directory its own way.
            let args: Vec<&str> = match command {
                0 => vec!["plot", &dir_arg],
                1 => vec![
                    "replay",
                    "--run",
                    &dir_arg,
                    "--generations",
                    "1,best",
                    "--no-viz",
                ],
                _ => vec!["merge", &dir_arg],
            };
            let out = Command::new(&binary).args(&args).output().unwrap();
            let stderr = String::from_utf8_lossy(&out.stderr);
            let errors: Vec<&str> = stderr.lines().filter(|l| l.starts_with("error")).collect();
            let fine = match out.status.code() {
                Some(0) => true,
                Some(1) => errors.len() == 1 && !stderr.contains("panicked"),
                _ => false,
            };
            if fine {
                Ok(())
            } else {
                Err(TestCaseError::fail(format!(
                    "{args:?} with a corrupted {}: {:?}: {stderr}",
                    FILES[which], out.status
                )))
            }
        },
    );
    if let Err(failure) = result {
        panic!("{failure}");
    }
}
