//! The files of a run directory, and how they are written so that a crash or an interrupt
//! never leaves one half-written.
//!
//! ```text
//! DIR/manifest.json      resolved config, seeds, version, git revision, status, sessions
//! DIR/run_<i>.csv        per population, the published layout: generation,best_fitness,best_so_far,weight0..
//! DIR/summary.csv        generation,population,best,mean,median,worst,best_so_far,sigma
//! DIR/best.json          the best genome so far, as a genome file
//! DIR/checkpoint         optimizer states and generators (JSON), the commit point of a generation
//! ```
//!
//! A run of one population out of N (`--population-index I`) writes `DIR/run_<I>.csv` and
//! keeps its own manifest, summary, best genome and checkpoint in `DIR/population_<I>/`, so
//! that many tasks can share one directory; `merge` then builds the top-level files.
//!
//! Whole files (checkpoint, manifest, best genome) are replaced atomically: written to a
//! temporary file in the same directory, synced, renamed over the old one. The CSV files
//! grow by appending one generation's rows at a time, synced before the checkpoint is
//! written; rows beyond the checkpoint (from a killed process) are cut off on resume.

use std::fs::{self, File, OpenOptions};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::time::SystemTime;

use serde::{Deserialize, Serialize};

use super::error::EvolveError;
use super::lock::LockScope;
use super::observer::{PopulationReport, PruneRecord, RunStatus};
use crate::config::Config;
use crate::optim::StopReason;
use crate::stored_scene::StoredScene;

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
/// The published study's best-so-far starts at the fitness of a robot that does not move.
pub const BEST_SO_FAR_START: f64 = 100.0;

/// Header of `summary.csv`.
pub const SUMMARY_HEADER: &str = "generation,population,best,mean,median,worst,best_so_far,sigma";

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
pub struct OutputLayout {
    /// The run directory.
    pub dir: PathBuf,
    /// The one population this process runs (its files under `population_<i>/`), or
    /// `None` for a run of all populations.
    pub task: Option<usize>,
}

impl OutputLayout {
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
}

/// An I/O error on `path`.
pub(crate) fn io_error(path: &Path) -> impl FnOnce(io::Error) -> EvolveError + '_ {
    move |source| EvolveError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Replaces `path` by `contents` atomically: a temporary file in the same directory is
/// written and synced, then renamed over `path`, and the directory entry is synced.
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<(), EvolveError> {
    let dir = parent_dir(path);
    let mut builder = tempfile::Builder::new();
    builder.prefix(".spikewalk-").suffix(".tmp");
    // Run files are as readable as any file the user creates (tempfile's default is 0600).
    #[cfg(unix)]
    builder.permissions(std::os::unix::fs::PermissionsExt::from_mode(0o666));
    let mut file = builder.tempfile_in(dir).map_err(io_error(dir))?;
    file.write_all(contents).map_err(io_error(file.path()))?;
    file.as_file().sync_all().map_err(io_error(file.path()))?;
    file.persist(path)
        .map_err(|error| io_error(path)(error.error))?;
    sync_parent(path)
}

/// The directory holding `path` (`.` for a bare file name).
fn parent_dir(path: &Path) -> &Path {
    match path.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent,
        _ => Path::new("."),
    }
}

/// Syncs the directory holding `path`, so a rename or a new file survives a power loss.
fn sync_parent(path: &Path) -> Result<(), EvolveError> {
    #[cfg(unix)]
    {
        let parent = parent_dir(path);
        File::open(parent)
            .and_then(|dir| dir.sync_all())
            .map_err(io_error(parent))?;
    }
    #[cfg(not(unix))]
    let _ = path;
    Ok(())
}

/// A CSV file that grows by whole, synced blocks of rows.
#[derive(Debug)]
pub(crate) struct CsvAppender {
    path: PathBuf,
    file: File,
}

impl CsvAppender {
    /// Creates (or empties) `path` and writes `header`.
    pub(crate) fn create(path: &Path, header: &str) -> Result<Self, EvolveError> {
        write_atomic(path, format!("{header}\n").as_bytes())?;
        Self::open(path)
    }

    /// Opens an existing file for appending.
    pub(crate) fn open(path: &Path) -> Result<Self, EvolveError> {
        let file = OpenOptions::new()
            .append(true)
            .open(path)
            .map_err(io_error(path))?;
        Ok(Self {
            path: path.to_path_buf(),
            file,
        })
    }

    /// Appends `rows` (each ending in a newline) and syncs them.
    pub(crate) fn append(&mut self, rows: &str) -> Result<(), EvolveError> {
        self.file
            .write_all(rows.as_bytes())
            .map_err(io_error(&self.path))?;
        self.file.sync_data().map_err(io_error(&self.path))
    }
}

/// Keeps the header of the CSV at `path` and the complete rows whose first field (the
/// generation) is below `generations`, dropping the rest (rows written after the last
/// checkpoint, or a row cut short by a kill). The file must start with `header`.
pub(crate) fn truncate_csv(
    path: &Path,
    header: &str,
    generations: usize,
) -> Result<(), EvolveError> {
    let text = fs::read_to_string(path).map_err(io_error(path))?;
    let mut lines = text.split_inclusive('\n');
    if lines.next().map(str::trim_end) != Some(header) {
        return Err(EvolveError::Corrupt {
            path: path.to_path_buf(),
            what: "does not start with the expected header".into(),
        });
    }
    let mut kept = format!("{header}\n");
    for line in lines {
        if !line.ends_with('\n') {
            break;
        }
        let generation = line.split(',').next().and_then(|g| g.parse::<usize>().ok());
        match generation {
            Some(generation) if generation < generations => kept.push_str(line),
            Some(_) => {}
            None => {
                return Err(EvolveError::Corrupt {
                    path: path.to_path_buf(),
                    what: format!("row `{}` has no generation number", line.trim_end()),
                })
            }
        }
    }
    if kept.len() != text.len() {
        write_atomic(path, kept.as_bytes())?;
    }
    Ok(())
}

/// A float as the CSV files write it: the shortest text that reads back to the same bits
/// (`100.0`, `0.125`, `1e-7`, `inf`).
pub fn format_float(value: f64) -> String {
    format!("{value:?}")
}

/// The header of a published-layout CSV for genomes of `genome_len` genes.
pub fn run_csv_header(genome_len: usize) -> String {
    let mut fields = vec![
        "generation".to_owned(),
        "best_fitness".to_owned(),
        "best_so_far".to_owned(),
    ];
    fields.extend((0..genome_len).map(|gene| format!("weight{gene}")));
    csv_line(&fields).trim_end().to_owned()
}

/// One row of a published-layout CSV.
pub(crate) fn run_csv_row(generation: usize, report: &PopulationReport) -> String {
    let mut fields = vec![
        generation.to_string(),
        format_float(report.fitness.best),
        format_float(report.best_so_far),
    ];
    fields.extend(report.best_genome.iter().copied().map(format_float));
    csv_line(&fields)
}

/// One row of `summary.csv` (sigma is empty for the hill climber).
pub(crate) fn summary_row(generation: usize, report: &PopulationReport) -> String {
    let stats = &report.fitness;
    csv_line(&[
        generation.to_string(),
        report.population.to_string(),
        format_float(stats.best),
        format_float(stats.mean),
        format_float(stats.median),
        format_float(stats.worst),
        format_float(report.best_so_far),
        report.sigma.map(format_float).unwrap_or_default(),
    ])
}

/// `fields` as one CSV record ending in `\n`, written by the csv crate.
fn csv_line(fields: &[String]) -> String {
    let mut writer = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(Vec::new());
    writer
        .write_record(fields)
        .expect("writing to memory cannot fail");
    let bytes = writer.into_inner().expect("writing to memory cannot fail");
    String::from_utf8(bytes).expect("the fields are UTF-8")
}

/// The program that writes a run: its version and, if known, the git commit it was built
/// from. The binary that writes the run says (the command line, the Python package), so
/// that the engine need not be rebuilt on every commit.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Program {
    /// Its version.
    pub version: String,
    /// The git commit it was built from, if known.
    pub git_revision: Option<String>,
}

impl Default for Program {
    /// The engine itself, its commit unknown (a library user's own program).
    fn default() -> Self {
        Program {
            version: crate::VERSION.to_owned(),
            git_revision: None,
        }
    }
}

/// One process's work on a run directory.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Session {
    /// When it started (UTC, RFC 3339).
    pub started: String,
    /// When it ended, if it did.
    pub finished: Option<String>,
    /// Threads that evaluated candidates.
    pub threads: usize,
    /// The populations it ran.
    pub populations: Vec<usize>,
    /// The generation it started at (0, or where it resumed).
    pub first_generation: usize,
    /// Generations complete when it last wrote the manifest.
    pub completed_generations: usize,
    /// How it ended (`running` while it runs, or if it was killed).
    pub status: RunStatus,
}

/// Where one population stands.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct PopulationProgress {
    /// The population.
    pub population: usize,
    /// Its optimizer seed, derived from (base seed, index).
    pub seed: u64,
    /// Generations it has completed.
    pub completed_generations: usize,
    /// Set when its optimizer's termination criterion ended it early.
    pub stopped: Option<StopReason>,
}

/// `manifest.json`: what a run is and how far it got. Everything but `sessions` is
/// determined by the configuration and the results, so two runs of the same configuration
/// have equal manifests apart from their sessions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// [`RUN_FORMAT_VERSION`].
    pub format_version: u32,
    /// spikewalk's version.
    pub spikewalk_version: String,
    /// The git commit of the build, if known.
    pub git_revision: Option<String>,
    /// The base seed (also in the config).
    pub seed: u64,
    /// Populations in the whole run (N).
    pub population_count: usize,
    /// Generations per population.
    pub generations: usize,
    /// Evaluations per population and generation.
    pub evaluations_per_population: usize,
    /// Genes per genome.
    pub genome_len: usize,
    /// The run's identity (see `identity`): equal in the manifest and the checkpoint of
    /// one run, and in every task of one job array.
    pub run_id: String,
    /// The world and robot files the run simulates, with their content.
    pub scene: StoredScene,
    /// `complete` once every generation ran (or every optimizer stopped).
    pub status: RunStatus,
    /// Why the run stopped, when its status is `failed`.
    pub error: Option<RunFailure>,
    /// Generations complete: of a run of all populations, the generations it has done (a
    /// population whose optimizer stopped early has done fewer); of a merged run, those of
    /// its least advanced population.
    pub completed_generations: usize,
    /// The populations this manifest covers (all of them, or one task's).
    pub populations: Vec<PopulationProgress>,
    /// The resolved configuration.
    pub config: Config,
    /// Every process that worked on the run, oldest first.
    pub sessions: Vec<Session>,
    /// Every pruning so far, in order (docs/optimizer.md §8.8); absent when none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub prunings: Vec<PruneRecord>,
}

/// The error that stopped a failed run, and when.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunFailure {
    /// The error, as the command printed it.
    pub message: String,
    /// When it happened (UTC, RFC 3339).
    pub time: String,
}

impl Manifest {
    /// Reads a manifest.
    pub fn read(path: &Path) -> Result<Self, EvolveError> {
        let text = fs::read_to_string(path).map_err(io_error(path))?;
        check_format_version(path, &text, "manifest")?;
        serde_json::from_str(&text).map_err(|source| EvolveError::Corrupt {
            path: path.to_path_buf(),
            what: format!("not a valid manifest: {source}"),
        })
    }

    /// Writes the manifest atomically.
    pub fn write(&self, path: &Path) -> Result<(), EvolveError> {
        let text = serde_json::to_string_pretty(self).expect("a manifest always serialises");
        write_atomic(path, format!("{text}\n").as_bytes())
    }
}

/// Refuses a manifest or checkpoint of another format version with a message that says
/// why, before its fields are read (so an old file is never misread as a damaged one).
pub(crate) fn check_format_version(path: &Path, text: &str, what: &str) -> Result<(), EvolveError> {
    #[derive(Deserialize)]
    struct Versioned {
        format_version: u32,
    }
    let version = serde_json::from_str::<Versioned>(text).map(|v| v.format_version);
    match version {
        Ok(RUN_FORMAT_VERSION) | Err(_) => Ok(()),
        Ok(1) => Err(EvolveError::Corrupt {
            path: path.to_path_buf(),
            what: format!(
                "this {what} is of run format 1, written by spikewalk 0.1 before runs had an \
                 identity and kept their robot and world files; this version (run format \
                 {RUN_FORMAT_VERSION}) cannot continue or merge it: finish it with the \
                 spikewalk that started it, or start the run again"
            ),
        }),
        Ok(found) => Err(EvolveError::Corrupt {
            path: path.to_path_buf(),
            what: format!(
                "{what} format version {found} is not supported (this spikewalk reads \
                 version {RUN_FORMAT_VERSION})"
            ),
        }),
    }
}

/// The key of a row of a run CSV: its generation, and for `summary.csv` its population.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) struct RowKey {
    /// The row's generation.
    pub generation: usize,
    /// Its population (`summary.csv` only).
    pub population: Option<usize>,
}

impl std::fmt::Display for RowKey {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.population {
            Some(population) => write!(
                f,
                "generation {} of population {population}",
                self.generation
            ),
            None => write!(f, "generation {}", self.generation),
        }
    }
}

/// Checks that the rows of the CSV at `path` (after [`truncate_csv`]) are exactly the
/// committed ones, `expected`, in order; returns the rows' fields. A missing, repeated,
/// foreign or out-of-order row is an error that names it.
pub(crate) fn check_committed_rows(
    path: &Path,
    expected: &[RowKey],
    with_population: bool,
) -> Result<Vec<Vec<String>>, EvolveError> {
    let text = fs::read_to_string(path).map_err(io_error(path))?;
    let mut rows = Vec::new();
    let mut keys = Vec::new();
    for line in text.lines().skip(1) {
        let fields: Vec<String> = line.split(',').map(str::to_owned).collect();
        let number = |i: usize| fields.get(i).and_then(|f| f.parse::<usize>().ok());
        let key = RowKey {
            generation: number(0).unwrap_or(usize::MAX),
            population: if with_population { number(1) } else { None },
        };
        keys.push(key);
        rows.push(fields);
    }
    if keys == expected {
        return Ok(rows);
    }
    let missing: Vec<&RowKey> = expected.iter().filter(|k| !keys.contains(k)).collect();
    let what = if !missing.is_empty() {
        format!(
            "lacks {} of the {} rows the checkpoint commits: {}",
            missing.len(),
            expected.len(),
            list_keys(&missing)
        )
    } else if let Some(extra) = keys.iter().find(|k| !expected.contains(k)) {
        format!("holds a row that this run never committed ({extra})")
    } else if let Some(twice) = keys
        .iter()
        .enumerate()
        .find(|(i, k)| keys[..*i].contains(k))
        .map(|(_, k)| k)
    {
        format!("holds {twice} twice")
    } else {
        "holds its rows out of order".to_owned()
    };
    Err(EvolveError::Corrupt {
        path: path.to_path_buf(),
        what: format!("{what}; resume refused (restore the file, or start the run again)"),
    })
}

/// Row keys as a short list: consecutive generations of one population as ranges.
fn list_keys(keys: &[&RowKey]) -> String {
    let mut parts: Vec<String> = Vec::new();
    let mut i = 0;
    while i < keys.len() {
        let mut j = i;
        while j + 1 < keys.len()
            && keys[j + 1].population == keys[i].population
            && keys[j + 1].generation == keys[j].generation + 1
        {
            j += 1;
        }
        let of = keys[i]
            .population
            .map(|p| format!(" of population {p}"))
            .unwrap_or_default();
        parts.push(if i == j {
            format!("generation {}{of}", keys[i].generation)
        } else {
            format!(
                "generations {}-{}{of}",
                keys[i].generation, keys[j].generation
            )
        });
        i = j + 1;
    }
    const SHOWN: usize = 6;
    if parts.len() > SHOWN {
        let more = parts.len() - SHOWN;
        parts.truncate(SHOWN);
        parts.push(format!("and {more} more"));
    }
    parts.join(", ")
}

/// `time` as UTC in RFC 3339 with whole seconds, e.g. `2025-06-01T12:34:56Z`.
pub fn utc_timestamp(time: SystemTime) -> String {
    utc_format(time, "%Y-%m-%dT%H:%M:%SZ")
}

/// `time` as a directory name, UTC, e.g. `2025-06-01_12-34-56`.
pub fn utc_dir_name(time: SystemTime) -> String {
    utc_format(time, "%Y-%m-%d_%H-%M-%S")
}

/// `time` in UTC, truncated to whole seconds, formatted by `strftime`-style `format`.
/// Times before 1970 or beyond jiff's range (which no clock reports) print as 1970.
fn utc_format(time: SystemTime, format: &str) -> String {
    let seconds = time
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |since| since.as_secs());
    let timestamp = i64::try_from(seconds)
        .ok()
        .and_then(|seconds| jiff::Timestamp::from_second(seconds).ok())
        .unwrap_or(jiff::Timestamp::UNIX_EPOCH);
    timestamp.strftime(format).to_string()
}

#[cfg(test)]
mod tests {
    use std::time::{Duration, UNIX_EPOCH};

    use super::*;

    #[test]
    fn timestamps_are_utc_calendar_dates() {
        assert_eq!(utc_timestamp(UNIX_EPOCH), "1970-01-01T00:00:00Z");
        // 2000-02-29 (a leap day) 12:34:56 UTC.
        let leap_day = UNIX_EPOCH + Duration::from_secs(951_827_696);
        assert_eq!(utc_timestamp(leap_day), "2000-02-29T12:34:56Z");
        assert_eq!(utc_dir_name(leap_day), "2000-02-29_12-34-56");
        // 2024-12-31T23:59:59Z.
        let new_year_eve = UNIX_EPOCH + Duration::from_secs(1_735_689_599);
        assert_eq!(utc_timestamp(new_year_eve), "2024-12-31T23:59:59Z");
    }

    #[test]
    fn floats_are_written_round_trip_exact() {
        for value in [
            100.0,
            0.1,
            1e-7,
            -3.25e300,
            f64::INFINITY,
            97.123_456_789_012_34,
        ] {
            let text = format_float(value);
            assert_eq!(
                text.parse::<f64>().unwrap().to_bits(),
                value.to_bits(),
                "{text}"
            );
        }
    }

    #[test]
    fn truncation_keeps_complete_rows_below_the_checkpoint() {
        let dir = std::env::temp_dir().join(format!("spikewalk-truncate-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        let path = dir.join("rows.csv");
        fs::write(&path, "generation,x\n0,a\n1,b\n2,c\n3,partial").unwrap();
        truncate_csv(&path, "generation,x", 2).unwrap();
        assert_eq!(
            fs::read_to_string(&path).unwrap(),
            "generation,x\n0,a\n1,b\n"
        );
        assert!(matches!(
            truncate_csv(&path, "other,header", 2),
            Err(EvolveError::Corrupt { .. })
        ));
        fs::remove_dir_all(&dir).unwrap();
    }
}
