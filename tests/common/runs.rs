//! Helpers of the tests that run evolutions: small configurations, fresh directories, and
//! run directories compared file by file.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

use spikewalk_engine::evolve::{EvolutionObserver, EvolutionSettings, GenerationReport};

use super::files::{read_json, robot_file};

/// The paper preset, made small enough for tests: the shipped Ubot world by absolute
/// path, 150-step episodes, 4 candidates per generation.
pub fn small_evolution_config(
    populations: usize,
    generations: usize,
) -> spikewalk_engine::config::Config {
    let mut config = spikewalk_engine::config::Config::builtin("paper").expect("paper preset");
    config.robot = robot_file("ubot.json");
    config.world = robot_file("platform.json");
    config.steps = 150;
    config.optimizer.popsize = 4;
    config.optimizer.populations = populations;
    config.optimizer.generations = generations;
    config
}

/// Every file under `dir`, as paths relative to it, sorted.
pub fn files_under(dir: &Path) -> Vec<PathBuf> {
    fn walk(root: &Path, dir: &Path, out: &mut Vec<PathBuf>) {
        for entry in std::fs::read_dir(dir).expect("readable dir") {
            let path = entry.expect("dir entry").path();
            if path.is_dir() {
                walk(root, &path, out);
            } else {
                out.push(path.strip_prefix(root).expect("under root").to_path_buf());
            }
        }
    }
    let mut files = Vec::new();
    walk(dir, dir, &mut files);
    files.sort();
    files
}

/// A manifest without its `sessions` (start and end times, threads), the only part that
/// differs between equal runs.
pub fn manifest_without_sessions(path: &Path) -> serde_json::Value {
    let mut manifest = read_json(path);
    manifest
        .as_object_mut()
        .expect("manifest is an object")
        .remove("sessions")
        .expect("manifest has sessions");
    manifest
}

/// Asserts that `a` and `b` hold the same files, byte for byte, except that manifests are
/// compared without their sessions. `skip` names files (relative paths) not compared.
/// Rerun recordings (`*.rrd`) are not results: each carries a fresh recording id and wall
/// clock times, and a resumed session writes its own; `a` must still have `recording.rrd`.
pub fn assert_same_run_files(a: &Path, b: &Path, skip: &[&str]) {
    let keep = |files: Vec<PathBuf>| -> Vec<PathBuf> {
        files
            .into_iter()
            .filter(|f| !skip.iter().any(|s| f == Path::new(s)))
            .filter(|f| f.extension().is_none_or(|e| e != "rrd"))
            .collect()
    };
    let recorded = |dir: &Path| {
        files_under(dir)
            .iter()
            .any(|f| f.extension().is_some_and(|e| e == "rrd"))
    };
    assert_eq!(
        recorded(a),
        recorded(b),
        "one of {} and {} has a recording and the other not",
        a.display(),
        b.display()
    );
    let files = keep(files_under(a));
    assert_eq!(
        files,
        keep(files_under(b)),
        "{} and {} hold different files",
        a.display(),
        b.display()
    );
    assert!(!files.is_empty(), "{} holds no files", a.display());
    for file in &files {
        if file.file_name().is_some_and(|n| n == "manifest.json") {
            assert_eq!(
                manifest_without_sessions(&a.join(file)),
                manifest_without_sessions(&b.join(file)),
                "{} differs beyond its sessions",
                file.display()
            );
        } else {
            let same = std::fs::read(a.join(file)).unwrap() == std::fs::read(b.join(file)).unwrap();
            assert!(
                same,
                "{} differs between {} and {}",
                file.display(),
                a.display(),
                b.display()
            );
        }
    }
}

/// Sets the cancel flag as soon as the generation before `generation` is on disk, so that
/// `generation`'s episodes see it while they run (the episode loop looks at it before every
/// step), as a Ctrl-C in the middle of that generation would.
pub struct CancelDuring<'a> {
    pub generation: usize,
    pub cancel: &'a AtomicBool,
}

impl EvolutionObserver for CancelDuring<'_> {
    fn on_generation(&mut self, report: &GenerationReport) {
        if report.generation + 1 == self.generation {
            self.cancel.store(true, Ordering::SeqCst);
        }
    }
}

/// A run of all populations of `config` into `dir` on `threads` threads.
pub fn evolution_settings(
    config: &spikewalk_engine::config::Config,
    dir: &Path,
    threads: usize,
) -> EvolutionSettings {
    EvolutionSettings {
        config: config.clone(),
        out_dir: dir.to_path_buf(),
        population_index: None,
        threads,
        program: spikewalk_engine::evolve::Program::default(),
    }
}
