//! A genome and the configuration it runs under, resolved once for every caller (`run`,
//! `replay`, `lesion`, and Python's `evaluate_genome`): from a genome file (`.json`, as
//! `evolve` writes `best.json`) or a CSV in the published study's layout (a run's
//! `run_<i>.csv` included), with an optional preset that wins over the file's own
//! configuration (`paper` for a CSV). The evaluator runs over the robot and world files a
//! genome file keeps when its configuration names them, so a genome replays the robot it
//! was evolved with whatever happened to the files since.

use std::path::{Path, PathBuf};

use crate::config::{Config, ConfigError};
use crate::evaluate::{EvaluateError, Evaluator};
use crate::runs::genome_file::{read_published_csv, CsvRow, GenomeError, GenomeFile};
use crate::stored_scene::StoredScene;

use super::layout::run_csv_name;
use super::rows::read_run_csv;
use super::{BestRecord, Manifest, RunError};

/// Why a genome could not be resolved.
#[derive(Debug, thiserror::Error)]
pub enum GenomeSourceError {
    /// The preset is unusable.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The genome file or CSV is unusable.
    #[error(transparent)]
    Genome(#[from] GenomeError),
    /// A generation was asked of a genome file, which has one genome.
    #[error("--generation selects a row of a CSV genome; {} is a genome file", path.display())]
    GenerationOfGenomeFile {
        /// The genome file.
        path: PathBuf,
    },
    /// The configuration's world and robot cannot evaluate genomes.
    #[error(
        "the world {} and robot {} named by the config of {} (paths relative to the working \
         directory): {source}",
        world.display(),
        robot.display(),
        origin.display()
    )]
    Files {
        /// The world file the config names.
        world: PathBuf,
        /// The robot file the config names.
        robot: PathBuf,
        /// Where the config came from.
        origin: PathBuf,
        /// Why they cannot be used.
        source: Box<EvaluateError>,
    },
    /// The configuration cannot evaluate genomes over the stored files.
    #[error(transparent)]
    Evaluate(#[from] EvaluateError),
}

/// A genome and the configuration to run it under.
#[derive(Debug, Clone)]
pub struct GenomeSource {
    /// The configuration.
    pub config: Config,
    /// The genes.
    pub genome: Vec<f64>,
    /// The world and robot files stored with the genome (genome files of format 2).
    pub scene: Option<StoredScene>,
    /// Where the genome's config came from, for messages: the genome file, or the preset.
    pub origin: PathBuf,
}

/// An evaluator and what the caller should tell the user about the files it uses.
#[derive(Debug, Clone)]
pub struct ResolvedEvaluator {
    /// The evaluator.
    pub evaluator: Evaluator,
    /// One note per stored robot or world file that has changed on disk since the genome
    /// (or run) was written: the stored copy is what runs.
    pub notes: Vec<String>,
}

/// The evaluator of `config`: over `stored` (the robot and world files a genome file or
/// run directory keeps) when the config names those files, else over the files on disk.
/// `origin` is where the config came from, named in notes and errors.
pub fn evaluator_for(
    config: &Config,
    stored: Option<&StoredScene>,
    origin: &Path,
) -> Result<ResolvedEvaluator, GenomeSourceError> {
    if let Some(scene) = stored.filter(|s| s.names(&config.world, &config.robot)) {
        let notes = scene
            .changes_on_disk()
            .into_iter()
            .map(|change| {
                format!(
                    "{change} since {} was written; using the copy stored in it",
                    origin.display()
                )
            })
            .collect();
        return Ok(ResolvedEvaluator {
            evaluator: Evaluator::from_files(config, scene.clone())?,
            notes,
        });
    }
    let evaluator = Evaluator::new(config).map_err(|source| GenomeSourceError::Files {
        world: config.world.clone(),
        robot: config.robot.clone(),
        origin: origin.to_path_buf(),
        source: Box::new(source),
    })?;
    Ok(ResolvedEvaluator {
        evaluator,
        notes: Vec::new(),
    })
}

impl GenomeSource {
    /// Reads a genome (a JSON genome file, or the row `generation` of a published CSV, by
    /// default its best) and resolves its configuration: `preset` (a built-in name or a
    /// config file) wins, then the file's own, then `paper`.
    pub fn load(
        path: &Path,
        preset: Option<&str>,
        generation: Option<usize>,
    ) -> Result<Self, GenomeSourceError> {
        let is_csv = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("csv"));
        let preset_config = preset.map(Config::from_preset_arg).transpose()?;
        if is_csv {
            let row = generation.map_or(CsvRow::Best, CsvRow::Generation);
            let csv = read_published_csv(path, row)?;
            let config = match preset_config {
                Some(config) => config,
                None => Config::builtin("paper")?,
            };
            return Ok(GenomeSource {
                config,
                genome: csv.genome,
                scene: None,
                origin: PathBuf::from(preset.unwrap_or("preset paper")),
            });
        }
        if generation.is_some() {
            return Err(GenomeSourceError::GenerationOfGenomeFile {
                path: path.to_path_buf(),
            });
        }
        let file = GenomeFile::read(path)?;
        Ok(GenomeSource {
            origin: match preset {
                Some(preset) => PathBuf::from(preset),
                None => path.to_path_buf(),
            },
            config: preset_config.unwrap_or(file.config),
            genome: file.genome,
            scene: file.scene,
        })
    }

    /// The evaluator of the genome ([`evaluator_for`]), its length checked against it.
    pub fn evaluator(&self) -> Result<ResolvedEvaluator, GenomeSourceError> {
        let resolved = evaluator_for(&self.config, self.scene.as_ref(), &self.origin)?;
        resolved.evaluator.check_genome(&self.genome)?;
        Ok(resolved)
    }
}

/// The best genome of `generation` in the run directory `dir` (described by its `manifest`):
/// the lowest `best_fitness` of that generation's rows over every population's
/// `run_<p>.csv`, the lower population on a tie; `None` when no population has reached
/// it. A CSV that cannot be read is an error naming the file and the line, never skipped.
pub fn best_of_generation(
    dir: &Path,
    manifest: &Manifest,
    generation: usize,
) -> Result<Option<BestRecord>, RunError> {
    let mut best: Option<BestRecord> = None;
    for population in 0..manifest.population_count {
        let path = dir.join(run_csv_name(population));
        if !path.exists() {
            continue;
        }
        let rows = read_run_csv(&path, manifest.genome_len)?;
        let Some(row) = rows.into_iter().find(|row| row.generation == generation) else {
            continue;
        };
        let candidate = BestRecord {
            fitness: row.best_fitness,
            genome: row.genome,
            generation,
            population,
        };
        if candidate.beats(best.as_ref()) {
            best = Some(candidate);
        }
    }
    Ok(best)
}
