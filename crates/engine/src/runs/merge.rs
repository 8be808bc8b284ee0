//! `merge`: the run-level `summary.csv`, `best.json` and `manifest.json` rebuilt from the
//! files of one-population tasks (`--population-index`) that shared a directory. When all
//! tasks are complete the result equals what one run of all populations writes, apart from
//! the manifest's `sessions`.

use std::fs;
use std::path::Path;

use super::atomic::write_atomic;
use super::error::RunError;
use super::layout::{task_dir_name, RunLayout, MANIFEST_FILE, SUMMARY_FILE};
use super::lock::{LockScope, RunLock};
use super::manifest::Manifest;
use super::records::{BestRecord, RunStatus};
use super::rows::{
    check_rows, read_lines, read_run_csv, run_csv_header, Line, RowKey, SUMMARY_HEADER,
};
use super::writer::{best_of, read_checkpoint};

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
    // What each task has committed: its checkpoint's count (a manifest written by a killed
    // task may lag it), the manifest's for a task that never wrote one.
    let committed = layouts
        .iter()
        .zip(&manifests)
        .map(|(layout, manifest)| match layout.checkpoint().exists() {
            true => Ok(read_checkpoint(layout)?
                .populations
                .first()
                .map_or(0, |p| p.completed_generations)),
            false => Ok(manifest.populations[0].completed_generations),
        })
        .collect::<Result<Vec<usize>, RunError>>()?;

    let (summary, summary_rows) = merged_summary(&layouts, &committed)?;
    write_atomic(&dir.join(SUMMARY_FILE), summary.as_bytes())?;

    let mut bests = Vec::new();
    for (layout, &generations) in layouts.iter().zip(&committed) {
        let index = layout.task.expect("task layouts");
        if let Some(best) =
            population_best(&layout.run_csv(index), index, first.genome_len, generations)?
        {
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

/// All tasks' committed summary rows (`committed[i]` generations of task `layouts[i]`),
/// ordered by generation and then population as a run of all populations writes them; the
/// rows are copied verbatim. Every committed row must be there, once and in order: a
/// truncated, repeated or foreign row is an error naming the file. Rows beyond the commit
/// (written by a task killed before its checkpoint) are left out.
fn merged_summary(layouts: &[RunLayout], committed: &[usize]) -> Result<(String, usize), RunError> {
    let mut rows: Vec<((usize, usize), String)> = Vec::new();
    for (layout, &generations) in layouts.iter().zip(committed) {
        let index = layout.task.expect("task layouts");
        let path = layout.summary();
        let keys: Vec<RowKey> = (0..generations)
            .map(|generation| RowKey {
                generation,
                population: Some(index),
            })
            .collect();
        let lines = committed_lines(&path, SUMMARY_HEADER, &keys, true)?;
        for (key, line) in keys.iter().zip(lines) {
            rows.push(((key.generation, index), line.text));
        }
    }
    rows.sort_by_key(|(key, _)| *key);
    let mut text = format!("{SUMMARY_HEADER}\n");
    for (_, line) in &rows {
        text.push_str(line);
    }
    Ok((text, rows.len()))
}

/// The lines of `path` holding exactly the committed rows `keys`, once and in order, after
/// any uncommitted ones (a generation at or past the commit) are left out.
fn committed_lines(
    path: &Path,
    header: &str,
    keys: &[RowKey],
    with_population: bool,
) -> Result<Vec<Line>, RunError> {
    let committed = keys.len();
    let lines: Vec<Line> = read_lines(path, header)?
        .into_iter()
        .filter(|line| {
            line.record
                .get(0)
                .and_then(|g| g.parse::<usize>().ok())
                .is_none_or(|g| g < committed)
        })
        .collect();
    check_rows(
        path,
        &lines,
        keys,
        with_population,
        "merge refused (restore the file, or run the population's task again)",
    )?;
    Ok(lines)
}

/// Population `index`'s best genome from its published-layout CSV over its `committed`
/// generations (the earliest of the lowest `best_fitness`), or `None` if it has none yet.
/// Every committed row must be there, once and in order.
fn population_best(
    path: &Path,
    index: usize,
    genome_len: usize,
    committed: usize,
) -> Result<Option<BestRecord>, RunError> {
    let keys: Vec<RowKey> = (0..committed)
        .map(|generation| RowKey {
            generation,
            population: None,
        })
        .collect();
    committed_lines(path, &run_csv_header(genome_len), &keys, false)?;
    let rows = read_run_csv(path, genome_len)?;
    let best = rows
        .into_iter()
        .filter(|row| row.generation < committed)
        .map(|row| BestRecord {
            fitness: row.best_fitness,
            genome: row.genome,
            generation: row.generation,
            population: index,
        })
        .fold(None, |best: Option<BestRecord>, row| {
            if row.beats(best.as_ref()) {
                Some(row)
            } else {
                best
            }
        });
    Ok(best)
}
