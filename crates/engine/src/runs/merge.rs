//! `merge`: the run-level `summary.csv`, `best.json` and `manifest.json` rebuilt from the
//! files of one-population tasks (`--population-index`) that shared a directory. When all
//! tasks are complete the result equals what one run of all populations writes, apart from
//! the manifest's `sessions`.

use std::fs;
use std::path::{Path, PathBuf};

use super::atomic::write_atomic;
use super::error::RunError;
use super::layout::{task_dir_name, RunLayout, MANIFEST_FILE, SUMMARY_FILE};
use super::lock::{LockScope, RunLock};
use super::manifest::Manifest;
use super::records::{BestRecord, RunStatus};
use super::rows::{read_lines, SUMMARY_HEADER};
use super::writer::best_of;
use crate::runs::genome_file::{read_published_csv, CsvRow};

/// What `merge` found and wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct MergeReport {
    /// The merged manifest, as written to `DIR/manifest.json`.
    pub manifest: Manifest,
    /// Populations of the run without a task directory or manifest (not started, failed
    /// before their first write, or run elsewhere).
    pub missing: Vec<usize>,
    /// Tasks that exist but have not completed the run: how far each got.
    pub unfinished: Vec<UnfinishedTask>,
    /// The best genome over the tasks, as written to `DIR/best.json` (none before any task
    /// completed a generation).
    pub best: Option<BestRecord>,
    /// Rows written to `DIR/summary.csv`.
    pub summary_rows: usize,
}

/// A task that has not completed its population.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UnfinishedTask {
    /// The population.
    pub population: usize,
    /// Its manifest's status (running while it runs, or if it was killed).
    pub status: RunStatus,
    /// Generations it has completed.
    pub completed_generations: usize,
    /// Generations the run asks for.
    pub generations: usize,
    /// The error that stopped it, for a failed task.
    pub error: Option<String>,
}

impl MergeReport {
    /// True when every population of the run is present and complete.
    pub fn is_complete(&self) -> bool {
        self.manifest.status == RunStatus::Complete
    }
}

/// Rebuilds `dir`'s `summary.csv`, `best.json` and `manifest.json` from its
/// `population_<i>/` task directories and `run_<i>.csv` files. The merged manifest says
/// what is complete: its status is `complete` only when every population is, and its
/// `completed_generations` is that of the least advanced population (0 for a missing one).
/// Takes the run directory's lock, so it never merges files a task is writing.
pub fn merge(dir: &Path) -> Result<MergeReport, RunError> {
    if !dir.is_dir() {
        return Err(RunError::Invalid {
            what: format!("{} is not a directory", dir.display()),
        });
    }
    let _lock = RunLock::acquire(dir, LockScope::Merge)?;
    let tasks = find_tasks(dir)?;
    if tasks.is_empty() {
        return Err(RunError::Invalid {
            what: format!(
                "{} has no population_<i>/ directories of --population-index runs to merge",
                dir.display()
            ),
        });
    }
    let top = RunLayout {
        dir: dir.to_path_buf(),
        task: None,
    };
    let layouts: Vec<RunLayout> = tasks.iter().map(|&index| top.task(index)).collect();
    let manifests = layouts
        .iter()
        .map(|layout| Manifest::read(&layout.manifest()))
        .collect::<Result<Vec<_>, _>>()?;
    let first = &manifests[0];
    for (layout, manifest) in layouts.iter().zip(&manifests) {
        let index = layout.task.expect("task layouts");
        let path = layout.manifest();
        let inconsistent = |what: String| RunError::corrupt(&path, what);
        if manifest.run_id != first.run_id || manifest.config != first.config {
            return Err(inconsistent(format!(
                "its config differs from {}'s; tasks of one run must share it",
                layouts[0].manifest().display()
            )));
        }
        if manifest.population_count != first.population_count
            || manifest.populations.len() != 1
            || manifest.populations[0].population != index
        {
            return Err(inconsistent(format!(
                "does not describe population {index} of a {}-population run",
                first.population_count
            )));
        }
    }
    let missing: Vec<usize> = (0..first.population_count)
        .filter(|index| !tasks.contains(index))
        .collect();

    let (summary, summary_rows) = merged_summary(&layouts)?;
    write_atomic(&dir.join(SUMMARY_FILE), summary.as_bytes())?;

    let mut bests = Vec::new();
    for layout in &layouts {
        let index = layout.task.expect("task layouts");
        if let Some(best) = population_best(&layout.run_csv(index), index)? {
            bests.push(best);
        }
    }
    let best = best_of(bests);
    if let Some(best) = &best {
        let text = best
            .genome_file(&first.config, &first.scene)
            .to_json_string();
        write_atomic(&top.best(), format!("{text}\n").as_bytes())?;
    }

    let unfinished: Vec<UnfinishedTask> = layouts
        .iter()
        .zip(&manifests)
        .filter(|(_, manifest)| manifest.status != RunStatus::Complete)
        .map(|(layout, manifest)| UnfinishedTask {
            population: layout.task.expect("task layouts"),
            status: manifest.status,
            completed_generations: manifest.completed_generations,
            generations: manifest.generations,
            error: manifest.error.as_ref().map(|e| e.message.clone()),
        })
        .collect();
    let any = |status: RunStatus| manifests.iter().any(|m| m.status == status);
    let status = if missing.is_empty() && unfinished.is_empty() {
        RunStatus::Complete
    } else if any(RunStatus::Failed) {
        RunStatus::Failed
    } else if any(RunStatus::Running) {
        // A task that runs now (or was killed without a word) may still complete.
        RunStatus::Running
    } else {
        // Interrupted tasks, or populations that never started: nothing is running.
        RunStatus::Interrupted
    };
    let least_advanced = if missing.is_empty() {
        manifests
            .iter()
            .map(|manifest| manifest.completed_generations)
            .min()
            .unwrap_or(0)
    } else {
        0
    };
    let manifest = Manifest {
        status,
        error: None,
        completed_generations: least_advanced,
        populations: manifests
            .iter()
            .flat_map(|manifest| manifest.populations.iter().cloned())
            .collect(),
        sessions: manifests
            .iter()
            .flat_map(|manifest| manifest.sessions.iter().cloned())
            .collect(),
        ..first.clone()
    };
    manifest.write(&top.manifest())?;
    Ok(MergeReport {
        manifest,
        missing,
        unfinished,
        best,
        summary_rows,
    })
}

/// The population indices of `dir`'s `population_<i>/` directories, ascending.
fn find_tasks(dir: &Path) -> Result<Vec<usize>, RunError> {
    let entries = fs::read_dir(dir).map_err(RunError::io(dir))?;
    let mut tasks = Vec::new();
    for entry in entries {
        let entry = entry.map_err(RunError::io(dir))?;
        let name = entry.file_name();
        let Some(index) = name
            .to_str()
            .and_then(|name| name.strip_prefix("population_"))
            .and_then(|number| number.parse::<usize>().ok())
        else {
            continue;
        };
        // Only the canonical spelling (population_3, not population_03) is a task, and only
        // once it has written its manifest (a task that failed at once left none).
        if entry.path().join(MANIFEST_FILE).is_file()
            && name.to_str() == Some(task_dir_name(index).as_str())
        {
            tasks.push(index);
        }
    }
    tasks.sort_unstable();
    Ok(tasks)
}

/// All tasks' summary rows, ordered by generation and then population as a run of all
/// populations writes them; the rows are copied verbatim.
fn merged_summary(layouts: &[RunLayout]) -> Result<(String, usize), RunError> {
    let mut rows: Vec<((usize, usize), String)> = Vec::new();
    for layout in layouts {
        let path = layout.summary();
        for line in read_lines(&path, SUMMARY_HEADER)? {
            let number = |i: usize| line.record.get(i).and_then(|f| f.parse::<usize>().ok());
            let (Some(generation), Some(population)) = (number(0), number(1)) else {
                return Err(RunError::corrupt(
                    &path,
                    format!("line {}: bad row `{}`", line.number, line.text.trim_end()),
                ));
            };
            rows.push(((generation, population), line.text));
        }
    }
    rows.sort_by_key(|(key, _)| *key);
    let mut text = format!("{SUMMARY_HEADER}\n");
    for (_, line) in &rows {
        text.push_str(line);
    }
    Ok((text, rows.len()))
}

/// Population `index`'s best genome from its published-layout CSV (the earliest of the
/// lowest `best_fitness` rows), or `None` if it has no rows yet.
fn population_best(path: &PathBuf, index: usize) -> Result<Option<BestRecord>, RunError> {
    let text = fs::read_to_string(path).map_err(RunError::io(path))?;
    if text.lines().nth(1).is_none() {
        return Ok(None);
    }
    let row = read_published_csv(path, CsvRow::Best)?;
    Ok(Some(BestRecord {
        fitness: row.best_fitness,
        genome: row.genome,
        generation: row.generation,
        population: index,
    }))
}
