//! [`RunWriter`]: a run directory opened by this process to write a run, or one task of it.
//! It holds the directory's lock for as long as it lives, the CSVs open for appending and the
//! manifest. [`RunWriter::create`] starts a run's files (refusing a directory that holds
//! another run); [`RunWriter::resume`] opens them to continue, after checking that the
//! checkpoint, the manifest and the CSVs belong to one run and that every committed row is
//! there; [`RunWriter::commit`] writes a generation: its rows, then the best genome, the
//! checkpoint (the commit point) and the manifest.

use std::path::Path;
use std::time::SystemTime;

use super::checkpoint::{resume_differences, Checkpoint, PopulationState};
use super::error::RunError;
use super::identity::{run_identity, short};
use super::layout::{RunLayout, RUN_FORMAT_VERSION};
use super::lock::RunLock;
use super::manifest::{Manifest, PopulationProgress, Program, RunFailure, Session};
use super::records::{BestRecord, PruneRecord, RunStatus};
use super::rows::{
    check_committed_rows, format_float, run_csv_header, run_csv_row, summary_rows, truncate_csv,
    CsvAppender, RowKey, RunCsvRow, SummaryRow, BEST_SO_FAR_START, SUMMARY_HEADER,
};
use super::time::utc_timestamp;
use super::write_atomic;
use crate::config::Config;
use crate::stored_scene::StoredScene;

/// What a new run's files start from.
#[derive(Debug, Clone)]
pub struct NewRun<'a> {
    /// Where the files go.
    pub layout: RunLayout,
    /// The resolved configuration.
    pub config: &'a Config,
    /// The robot and world files, with their content.
    pub scene: &'a StoredScene,
    /// The program writing the run.
    pub program: &'a Program,
    /// Genes per genome (the run CSVs' columns).
    pub genome_len: usize,
    /// Evaluations per population and generation.
    pub evaluations_per_population: usize,
    /// Threads of this session.
    pub threads: usize,
}

/// A run directory opened by this process for writing. See the [module](self) docs.
#[derive(Debug)]
pub struct RunWriter {
    /// Held for the life of the writer: no other process writes these files meanwhile.
    _lock: RunLock,
    layout: RunLayout,
    run_id: String,
    manifest: Manifest,
    /// Each population's `run_<i>.csv`, by population index.
    run_csvs: Vec<(usize, CsvAppender)>,
    summary: CsvAppender,
}

/// The lowest fitness, then the earliest generation, then the lowest population: the best
/// of several records, as a run keeps it.
pub fn best_of(records: impl IntoIterator<Item = BestRecord>) -> Option<BestRecord> {
    records.into_iter().min_by(|a, b| {
        a.fitness
            .total_cmp(&b.fitness)
            .then(a.generation.cmp(&b.generation))
            .then(a.population.cmp(&b.population))
    })
}

/// A population's published best so far: the lowest fitness so far, starting at 100.
pub fn best_so_far(best: Option<&BestRecord>) -> f64 {
    best.map_or(BEST_SO_FAR_START, |best| {
        best.fitness.min(BEST_SO_FAR_START)
    })
}

/// The checkpoint of the run (or task) laid out by `layout`; refuses a directory without.
pub fn read_checkpoint(layout: &RunLayout) -> Result<Checkpoint, RunError> {
    let path = layout.checkpoint();
    if !path.exists() {
        return Err(RunError::NoCheckpoint {
            dir: layout.dir.clone(),
            checkpoint: path,
        });
    }
    Checkpoint::read(&path)
}

fn new_session(threads: usize, populations: Vec<usize>, first_generation: usize) -> Session {
    Session {
        started: utc_timestamp(SystemTime::now()),
        finished: None,
        threads,
        populations,
        first_generation,
        completed_generations: first_generation,
        status: RunStatus::Running,
    }
}

impl RunWriter {
    /// Starts a new run's files in `new.layout` (the directory created if needed): the CSV
    /// headers, the manifest and `checkpoint` (generation 0, so that even a run interrupted
    /// in its first generation can be resumed). Refuses, under the lock, a directory that
    /// already holds this run's files or another run's.
    pub fn create(new: NewRun<'_>, populations: Vec<PopulationState>) -> Result<Self, RunError> {
        let layout = new.layout;
        let state_dir = layout.state_dir();
        std::fs::create_dir_all(&state_dir).map_err(RunError::io(&state_dir))?;
        // Checked under the lock, so that two processes started at once cannot both pass.
        let lock = RunLock::acquire(&layout.dir, layout.lock_scope())?;
        check_fresh(&layout, new.config.optimizer.populations)?;
        let run_id = run_identity(new.config, new.scene);
        let header = run_csv_header(new.genome_len);
        let progress: Vec<PopulationProgress> = populations.iter().map(|p| p.progress()).collect();
        let run_csvs = progress
            .iter()
            .map(|p| {
                Ok((
                    p.population,
                    CsvAppender::create(&layout.run_csv(p.population), &header)?,
                ))
            })
            .collect::<Result<Vec<_>, RunError>>()?;
        let summary = CsvAppender::create(&layout.summary(), SUMMARY_HEADER)?;
        let config = new.config;
        let manifest = Manifest {
            format_version: RUN_FORMAT_VERSION,
            spikewalk_version: new.program.version.clone(),
            git_revision: new.program.git_revision.clone(),
            seed: config.optimizer.seed,
            population_count: config.optimizer.populations,
            generations: config.optimizer.generations,
            evaluations_per_population: new.evaluations_per_population,
            genome_len: new.genome_len,
            run_id: run_id.clone(),
            scene: new.scene.clone(),
            status: RunStatus::Running,
            error: None,
            completed_generations: 0,
            sessions: vec![new_session(
                new.threads,
                progress.iter().map(|p| p.population).collect(),
                0,
            )],
            populations: progress,
            config: config.clone(),
            prunings: Vec::new(),
        };
        let writer = RunWriter {
            _lock: lock,
            layout,
            run_id,
            manifest,
            run_csvs,
            summary,
        };
        writer.manifest.write(&writer.layout.manifest())?;
        writer
            .checkpoint(0, populations, &[])
            .write(&writer.layout.checkpoint())?;
        Ok(writer)
    }

    /// The checkpoint of this run after `completed` generations.
    fn checkpoint(
        &self,
        completed: usize,
        populations: Vec<PopulationState>,
        prunings: &[PruneRecord],
    ) -> Checkpoint {
        Checkpoint {
            format_version: RUN_FORMAT_VERSION,
            run_id: self.run_id.clone(),
            config: self.manifest.config.clone(),
            scene: self.manifest.scene.clone(),
            completed_generations: completed,
            populations,
            prunings: prunings.to_vec(),
        }
    }

    /// Opens the run (or task) in `layout` to continue it with `requested`, which must equal
    /// the checkpoint's configuration except for `optimizer.generations` (at least the
    /// generations complete). The CSVs have the columns of the manifest's `genome_len`.
    /// Checks, under the lock, that the checkpoint covers exactly
    /// `populations`, that the checkpoint, the manifest and the CSVs belong to one run (their
    /// identity), and that every committed row is in the CSVs, once and in order; rows
    /// written after the checkpoint (by a killed process) are dropped. Returns the writer and
    /// the checkpoint to continue from.
    pub fn resume(
        layout: RunLayout,
        requested: &Config,
        populations: &[usize],
        threads: usize,
    ) -> Result<(Self, Checkpoint), RunError> {
        if !layout.checkpoint().exists() {
            return Err(RunError::NoCheckpoint {
                dir: layout.dir.clone(),
                checkpoint: layout.checkpoint(),
            });
        }
        let lock = RunLock::acquire(&layout.dir, layout.lock_scope())?;
        let checkpoint = read_checkpoint(&layout)?;
        if requested.optimizer.generations < checkpoint.completed_generations {
            return Err(RunError::Invalid {
                what: format!(
                    "--generations {} is fewer than the {} generations already complete in {}; \
                     a run can be extended, not shortened",
                    requested.optimizer.generations,
                    checkpoint.completed_generations,
                    layout.dir.display()
                ),
            });
        }
        let differences = resume_differences(&checkpoint.config, requested);
        if !differences.is_empty() {
            return Err(RunError::ConfigMismatch {
                dir: layout.dir.clone(),
                differences,
            });
        }
        let checkpoint_path = layout.checkpoint();
        let found: Vec<usize> = checkpoint
            .populations
            .iter()
            .map(|p| p.population)
            .collect();
        if found != populations {
            return Err(RunError::corrupt(
                &checkpoint_path,
                format!("holds populations {found:?}, this run needs {populations:?}"),
            ));
        }
        let run_id = run_identity(requested, &checkpoint.scene);
        if checkpoint.run_id != run_id {
            return Err(RunError::corrupt(
                &checkpoint_path,
                format!(
                    "its run identity {} does not match its own config and files ({}): it was \
                     edited or damaged; resume refused",
                    short(&checkpoint.run_id),
                    short(&run_id)
                ),
            ));
        }
        let mut manifest = Manifest::read(&layout.manifest())?;
        if manifest.run_id != run_id {
            return Err(RunError::corrupt(
                &layout.manifest(),
                format!(
                    "belongs to another run (identity {}: seed {}, popsize {}, {} steps) than \
                     the checkpoint (identity {}: seed {}, popsize {}, {} steps), which was \
                     probably copied from another run directory; resume refused",
                    short(&manifest.run_id),
                    manifest.config.optimizer.seed,
                    manifest.config.optimizer.popsize,
                    manifest.config.steps,
                    short(&run_id),
                    requested.optimizer.seed,
                    requested.optimizer.popsize,
                    requested.steps,
                ),
            ));
        }
        let completed = checkpoint.completed_generations;
        // Rows beyond the checkpoint (from a killed process) are dropped; every committed
        // row must then be there, in order, and agree with the checkpoint.
        let header = run_csv_header(manifest.genome_len);
        let mut run_csvs = Vec::new();
        for population in &checkpoint.populations {
            let path = layout.run_csv(population.population);
            truncate_csv(&path, &header, completed)?;
            let keys: Vec<RowKey> = (0..population.completed_generations)
                .map(|generation| RowKey {
                    generation,
                    population: None,
                })
                .collect();
            let rows = check_committed_rows(&path, &header, &keys, false)?;
            // Their values too: a run resumed on a row that `plot` cannot read would carry it on.
            for row in &rows {
                run_csv_row(&path, row, manifest.genome_len)?;
            }
            if let Some(last) = rows.last() {
                let expected = format_float(best_so_far(population.best.as_ref()));
                let found = last.record.get(2).unwrap_or("nothing");
                if found != expected {
                    return Err(RunError::corrupt(
                        &path,
                        format!(
                            "its last committed row says best_so_far {found}, the checkpoint \
                             {expected}: the file belongs to another run; resume refused"
                        ),
                    ));
                }
            }
            run_csvs.push((population.population, CsvAppender::open(&path)?));
        }
        truncate_csv(&layout.summary(), SUMMARY_HEADER, completed)?;
        let summary_keys: Vec<RowKey> = (0..completed)
            .flat_map(|generation| {
                checkpoint
                    .populations
                    .iter()
                    .filter(move |p| p.completed_generations > generation)
                    .map(move |p| RowKey {
                        generation,
                        population: Some(p.population),
                    })
            })
            .collect();
        let summary_lines =
            check_committed_rows(&layout.summary(), SUMMARY_HEADER, &summary_keys, true)?;
        summary_rows(&layout.summary(), &summary_lines)?;
        let summary = CsvAppender::open(&layout.summary())?;
        manifest.generations = requested.optimizer.generations;
        manifest.config = requested.clone();
        manifest.status = RunStatus::Running;
        manifest.error = None;
        manifest.completed_generations = completed;
        manifest.populations = checkpoint
            .populations
            .iter()
            .map(|p| p.progress())
            .collect();
        manifest
            .sessions
            .push(new_session(threads, populations.to_vec(), completed));
        // The checkpoint is the commit point: a manifest written by a killed process may
        // lag it by a generation. From here on the manifest holds the run's prunings.
        manifest.prunings = checkpoint.prunings.clone();
        let writer = RunWriter {
            _lock: lock,
            layout,
            run_id,
            manifest,
            run_csvs,
            summary,
        };
        writer.manifest.write(&writer.layout.manifest())?;
        Ok((writer, checkpoint))
    }

    /// The run's identity.
    pub fn run_id(&self) -> &str {
        &self.run_id
    }

    /// Where the files go.
    pub fn layout(&self) -> &RunLayout {
        &self.layout
    }

    /// The manifest as this process last wrote it.
    pub fn manifest(&self) -> &Manifest {
        &self.manifest
    }

    /// Writes `best.json`, the best genome so far with the run's config and files.
    pub fn write_best(&self, best: &BestRecord) -> Result<(), RunError> {
        let manifest = &self.manifest;
        let text = best
            .genome_file(&manifest.config, &manifest.scene)
            .to_json_string();
        write_atomic(&self.layout.best(), format!("{text}\n").as_bytes())
    }

    /// Commits a generation, the run's `completed`th: appends every population's rows
    /// (`run_<i>.csv`, then `summary.csv`), writes the best genome so far, then the
    /// checkpoint (the populations' states and the prunings so far), the commit point, then
    /// the manifest with the populations' progress.
    pub fn commit(
        &mut self,
        rows: &[(RunCsvRow, SummaryRow)],
        best: Option<&BestRecord>,
        completed: usize,
        populations: Vec<PopulationState>,
        prunings: &[PruneRecord],
    ) -> Result<(), RunError> {
        let mut summary = String::new();
        for (run_row, summary_row) in rows {
            let population = summary_row.population;
            let (_, csv) = self
                .run_csvs
                .iter_mut()
                .find(|(index, _)| *index == population)
                .expect("rows come from this run's populations");
            csv.append(&run_row.to_line())?;
            summary.push_str(&summary_row.to_line());
        }
        self.summary.append(&summary)?;
        if let Some(best) = best {
            self.write_best(best)?;
        }
        let checkpoint = self.checkpoint(completed, populations, prunings);
        checkpoint.write(&self.layout.checkpoint())?;
        let manifest = &mut self.manifest;
        manifest.completed_generations = completed;
        manifest.populations = checkpoint
            .populations
            .iter()
            .map(|p| p.progress())
            .collect();
        manifest.prunings = checkpoint.prunings;
        let session = manifest.sessions.last_mut().expect("this run's session");
        session.completed_generations = completed;
        manifest.write(&self.layout.manifest())
    }

    /// Ends this session with `status` in the manifest.
    pub fn finish(&mut self, status: RunStatus) -> Result<(), RunError> {
        self.manifest.status = status;
        self.manifest.error = None;
        let session = self
            .manifest
            .sessions
            .last_mut()
            .expect("this run's session");
        session.status = status;
        session.finished = Some(utc_timestamp(SystemTime::now()));
        self.manifest.write(&self.layout.manifest())
    }

    /// Marks the run failed in its manifest, with `message` and the time. The checkpoint
    /// still holds the last complete generation, so the run can be resumed once the cause
    /// is fixed. A manifest that cannot be written either (a full disk) is left as it was:
    /// the original error is the one to report.
    pub fn fail(&mut self, message: String) {
        let now = utc_timestamp(SystemTime::now());
        self.manifest.status = RunStatus::Failed;
        self.manifest.error = Some(RunFailure {
            message,
            time: now.clone(),
        });
        if let Some(session) = self.manifest.sessions.last_mut() {
            session.status = RunStatus::Failed;
            session.finished = Some(now);
        }
        let _ = self.manifest.write(&self.layout.manifest());
    }
}

/// The configuration stored in the checkpoint of the run in `dir` (of task
/// `population_index`, if given), to resolve a `--resume` command line against.
pub fn stored_config(dir: &Path, population_index: Option<usize>) -> Result<Config, RunError> {
    let layout = RunLayout {
        dir: dir.to_path_buf(),
        task: population_index,
    };
    Ok(read_checkpoint(&layout)?.config)
}

/// Refuses to start a run over files of an existing one.
fn check_fresh(layout: &RunLayout, population_count: usize) -> Result<(), RunError> {
    let dir = &layout.dir;
    let taken = |what: String| RunError::AlreadyARun {
        dir: dir.clone(),
        what,
    };
    let top = layout.whole_run();
    if top.checkpoint().exists() {
        return Err(taken("a run of all populations (a checkpoint)".into()));
    }
    match layout.task {
        Some(index) => {
            if layout.run_csv(index).exists() || layout.checkpoint().exists() {
                return Err(taken(format!("population {index} of a run")));
            }
        }
        None => {
            if top.manifest().exists() {
                return Err(taken("a run (a manifest)".into()));
            }
            if let Some(index) = (0..population_count).find(|&i| layout.run_csv(i).exists()) {
                return Err(taken(format!("population {index} of a run")));
            }
        }
    }
    Ok(())
}
