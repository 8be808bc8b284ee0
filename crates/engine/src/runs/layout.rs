//! Where a run's files live: their names, and the directory of a one-population task.

use std::path::PathBuf;

use super::lock::LockScope;

/// Version written into manifests and checkpoints; other versions are refused. Version 2
/// added the run identity and the stored robot and world files.
pub const RUN_FORMAT_VERSION: u32 = 2;
/// The manifest file name.
pub const MANIFEST_FILE: &str = "manifest.json";
/// The per-generation statistics file name.
pub const SUMMARY_FILE: &str = "summary.csv";
/// The best-genome file name.
pub const BEST_FILE: &str = "best.json";
/// The checkpoint file name.
pub const CHECKPOINT_FILE: &str = "checkpoint";
/// The Rerun recording of a run (of a task: in its `population_<i>/`).
pub const RECORDING_FILE: &str = "recording.rrd";
/// The file name of population `population`'s published-layout CSV.
pub fn run_csv_name(population: usize) -> String {
    format!("run_{population}.csv")
}

/// The directory name of a one-population task's own files.
pub fn task_dir_name(population: usize) -> String {
    format!("population_{population}")
}

/// Where a run's files live.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunLayout {
    /// The run directory.
    pub dir: PathBuf,
    /// The one population this process runs (its files under `population_<i>/`), or
    /// `None` for a run of all populations.
    pub task: Option<usize>,
}

impl RunLayout {
    /// The directory of the manifest, summary, best genome and checkpoint.
    pub fn state_dir(&self) -> PathBuf {
        match self.task {
            None => self.dir.clone(),
            Some(population) => self.dir.join(task_dir_name(population)),
        }
    }

    /// The manifest.
    pub fn manifest(&self) -> PathBuf {
        self.state_dir().join(MANIFEST_FILE)
    }

    /// The summary CSV.
    pub fn summary(&self) -> PathBuf {
        self.state_dir().join(SUMMARY_FILE)
    }

    /// The best genome.
    pub fn best(&self) -> PathBuf {
        self.state_dir().join(BEST_FILE)
    }

    /// The checkpoint.
    pub fn checkpoint(&self) -> PathBuf {
        self.state_dir().join(CHECKPOINT_FILE)
    }

    /// The locks a process writing these files takes.
    pub fn lock_scope(&self) -> LockScope {
        match self.task {
            None => LockScope::WholeRun,
            Some(index) => LockScope::Task(index),
        }
    }

    /// Population `population`'s published-layout CSV (always in the run directory).
    pub fn run_csv(&self, population: usize) -> PathBuf {
        self.dir.join(run_csv_name(population))
    }

    /// The layout of the whole run that holds this one (itself for a whole run).
    pub fn whole_run(&self) -> RunLayout {
        RunLayout {
            dir: self.dir.clone(),
            task: None,
        }
    }

    /// The layout of task `population` of the run in this directory.
    pub fn task(&self, population: usize) -> RunLayout {
        RunLayout {
            dir: self.dir.clone(),
            task: Some(population),
        }
    }
}
