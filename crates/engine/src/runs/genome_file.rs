//! Genome files: a genome stored with the full configuration that trained it, so a replay
//! uses the training settings (docs/control.md §14); and genomes read from the published
//! study's per-generation CSV files.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::config::{find_non_finite, parse_json_strict, Config, ConfigError, NonFiniteLiteral};
use crate::control::{ControlError, GenomeLengthMismatch};
use crate::limits::MAX_GENERATIONS;
use crate::stored_scene::StoredScene;

/// Version written into every genome file. Version 2 added the stored robot and world
/// files (`scene`); version 1 files, which only name them, are still read.
pub const GENOME_FORMAT_VERSION: u32 = 2;

/// A genome with everything needed to replay it.
#[derive(Debug, Clone, PartialEq)]
pub struct GenomeFile {
    /// The resolved configuration of the run that produced the genome.
    pub config: Config,
    /// The genes.
    pub genome: Vec<f64>,
    /// Its fitness (minimised), if known. Non-finite values are stored as absent, since
    /// JSON has no NaN or infinity.
    pub fitness: Option<f64>,
    /// The generation it was found in, if known.
    pub generation: Option<usize>,
    /// The population it was found in, if known.
    pub population: Option<usize>,
    /// The run's base seed, if known.
    pub seed: Option<u64>,
    /// The world and robot files the genome was evolved with, with their content (absent
    /// in files of format version 1).
    pub scene: Option<StoredScene>,
}

/// The on-disk layout of a genome file, as read.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct StoredGenome {
    format_version: u32,
    /// Kept as a value so it resolves like any config file (missing keys from its preset).
    config: Value,
    genome: Vec<f64>,
    fitness: Option<f64>,
    generation: Option<usize>,
    population: Option<usize>,
    seed: Option<u64>,
    #[serde(default)]
    scene: Option<StoredScene>,
}

/// The on-disk layout of a genome file, as written (the config in its own field order).
#[derive(Serialize)]
struct StoredGenomeRef<'a> {
    format_version: u32,
    config: &'a Config,
    genome: &'a [f64],
    fitness: Option<f64>,
    generation: Option<usize>,
    population: Option<usize>,
    seed: Option<u64>,
    scene: Option<&'a StoredScene>,
}

/// Which row of a published CSV to take.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CsvRow {
    /// The row of this generation.
    Generation(usize),
    /// The row with the lowest `best_fitness` (the first such row on ties).
    Best,
}

/// One row of a published CSV (`generation, best_fitness, best_so_far, weight0, …`).
#[derive(Debug, Clone, PartialEq)]
pub struct CsvGenome {
    /// The row's generation.
    pub generation: usize,
    /// Best fitness of that generation.
    pub best_fitness: f64,
    /// Best fitness so far in the run.
    pub best_so_far: f64,
    /// The generation's best genome.
    pub genome: Vec<f64>,
}

/// Errors reading or writing genomes.
#[derive(Debug, thiserror::Error)]
pub enum GenomeError {
    /// The file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The file is not a valid genome file.
    #[error("{path}: not a valid genome file: {source}")]
    Json {
        /// The file.
        path: PathBuf,
        /// The parser's message.
        source: serde_json::Error,
    },
    /// A number outside the genes is written `NaN` or `Infinity`, which JSON does not have.
    #[error("{path}: {found}{hint})")]
    NonFiniteNumber {
        /// The file.
        path: PathBuf,
        /// The literal, where it stands and its key.
        found: NonFiniteLiteral,
        /// What to write instead, where that is known (`; write null ...`).
        hint: &'static str,
    },
    /// A gene is NaN or infinite (JSON has no such numbers, but Python writes `NaN`).
    #[error("{path}: {where_}: {literal} is not a valid gene; genes must be finite numbers")]
    NonFiniteGene {
        /// The file.
        path: PathBuf,
        /// Which gene: `gene 3`, or `data row 2 (generation 1), weight3` in a CSV.
        where_: String,
        /// The value as written (`NaN`, `inf`, `-Infinity`).
        literal: String,
    },
    /// The file was written by an incompatible version.
    #[error("{path}: genome file format version {found} is not supported (this spikewalk reads versions 1 to {GENOME_FORMAT_VERSION})")]
    FormatVersion {
        /// The file.
        path: PathBuf,
        /// Version found.
        found: u32,
    },
    /// The stored configuration is not valid.
    #[error("{path}: stored config: {source}")]
    Config {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        source: ConfigError,
    },
    /// The genome does not fit the configuration.
    #[error("{0}")]
    Length(GenomeLengthMismatch),
    /// The configuration does not fit the robot.
    #[error(transparent)]
    Control(#[from] ControlError),
    /// The CSV file could not be parsed.
    #[error("{path}: {source}")]
    Csv {
        /// The file.
        path: PathBuf,
        /// The parser's message.
        source: csv::Error,
    },
    /// The CSV does not have the published layout.
    #[error("{path}: {reason}")]
    CsvLayout {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// No row matches the request.
    #[error("{path}: {reason}")]
    NoSuchRow {
        /// The file.
        path: PathBuf,
        /// What was looked for.
        reason: String,
    },
}

impl GenomeFile {
    /// A genome file for `genome` trained with `config`; fill in the optional fields as known.
    pub fn new(config: Config, genome: Vec<f64>) -> Self {
        Self {
            config,
            genome,
            fitness: None,
            generation: None,
            population: None,
            seed: None,
            scene: None,
        }
    }

    /// Reads a genome file.
    pub fn read(path: &Path) -> Result<Self, GenomeError> {
        let text = std::fs::read_to_string(path).map_err(|source| GenomeError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_json_str(&text, path)
    }

    /// Parses genome file text; `path` names it in errors.
    pub fn from_json_str(text: &str, path: &Path) -> Result<Self, GenomeError> {
        let json_error = |source| {
            non_finite_gene(text, path).unwrap_or_else(|| GenomeError::Json {
                path: path.to_path_buf(),
                source,
            })
        };
        // A key given twice anywhere is refused, the config's included.
        let value = parse_json_strict(text).map_err(json_error)?;
        let stored: StoredGenome = serde_json::from_value(value).map_err(json_error)?;
        if !(1..=GENOME_FORMAT_VERSION).contains(&stored.format_version) {
            return Err(GenomeError::FormatVersion {
                path: path.to_path_buf(),
                found: stored.format_version,
            });
        }
        let config =
            Config::from_value(stored.config, &path.display().to_string()).map_err(|source| {
                GenomeError::Config {
                    path: path.to_path_buf(),
                    source,
                }
            })?;
        Ok(Self {
            config,
            genome: stored.genome,
            fitness: stored.fitness,
            generation: stored.generation,
            population: stored.population,
            seed: stored.seed,
            scene: stored.scene,
        })
    }

    /// The file's JSON text (pretty, with every config key written out).
    pub fn to_json_string(&self) -> String {
        let stored = StoredGenomeRef {
            format_version: GENOME_FORMAT_VERSION,
            config: &self.config,
            genome: &self.genome,
            fitness: self.fitness.filter(|fitness| fitness.is_finite()),
            generation: self.generation,
            population: self.population,
            seed: self.seed,
            scene: self.scene.as_ref(),
        };
        serde_json::to_string_pretty(&stored).expect("a genome file always serialises")
    }

    /// Writes the genome file.
    pub fn write(&self, path: &Path) -> Result<(), GenomeError> {
        super::write_atomic(path, self.to_json_string().as_bytes()).map_err(|error| match error {
            super::RunError::Io { path, source } => GenomeError::Io { path, source },
            other => GenomeError::Io {
                path: path.to_path_buf(),
                source: std::io::Error::other(other.to_string()),
            },
        })
    }

    /// Checks the genome's length against its configuration for a robot with
    /// `actuator_count` actuators.
    pub fn check_length(&self, actuator_count: usize) -> Result<(), GenomeError> {
        self.config
            .check_genome_length(actuator_count, &self.genome)
            .map_err(|error| match error {
                ConfigError::GenomeLength(mismatch) => GenomeError::Length(mismatch),
                ConfigError::Control(error) => GenomeError::Control(error),
                other => GenomeError::Config {
                    path: PathBuf::from("the genome file"),
                    source: other,
                },
            })
    }
}

/// When `text` fails to parse because a number is written `NaN` or `Infinity` (as Python
/// writes them), the error that says so and names the gene, or where the number stands.
fn non_finite_gene(text: &str, path: &Path) -> Option<GenomeError> {
    let found = find_non_finite(text)?;
    if let Some(gene) = found
        .key
        .strip_prefix("genome[")
        .and_then(|rest| rest.strip_suffix(']'))
    {
        return Some(GenomeError::NonFiniteGene {
            path: path.to_path_buf(),
            where_: format!("gene {gene}"),
            literal: found.literal,
        });
    }
    Some(GenomeError::NonFiniteNumber {
        path: path.to_path_buf(),
        hint: if found.key == "fitness" {
            "; write null for an unknown fitness"
        } else {
            ""
        },
        found,
    })
}

/// Reads one genome from a CSV in the published layout:
/// `generation, best_fitness, best_so_far, weight0, weight1, …` (an unnamed leading index
/// column, as pandas writes it, is ignored).
pub fn read_published_csv(path: &Path, row: CsvRow) -> Result<CsvGenome, GenomeError> {
    let file = std::fs::File::open(path).map_err(|source| GenomeError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_published_csv(file, path, row)
}

/// [`read_published_csv`] from any reader; `path` names it in errors.
pub fn parse_published_csv(
    input: impl std::io::Read,
    path: &Path,
    row: CsvRow,
) -> Result<CsvGenome, GenomeError> {
    let csv_error = |source| GenomeError::Csv {
        path: path.to_path_buf(),
        source,
    };
    let layout_error = |reason: String| GenomeError::CsvLayout {
        path: path.to_path_buf(),
        reason,
    };
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(input);
    let columns =
        CsvColumns::from_header(reader.headers().map_err(csv_error)?).map_err(layout_error)?;
    let mut chosen: Option<(usize, CsvGenome)> = None;
    for (line, record) in reader.records().enumerate() {
        let record = record.map_err(csv_error)?;
        let data_row = line + 1;
        let parsed = columns
            .parse(&record)
            .map_err(|reason| layout_error(format!("data row {data_row}: {reason}")))?;
        match row {
            CsvRow::Generation(generation) if parsed.generation == generation => {
                return finite_genes(path, data_row, parsed)
            }
            CsvRow::Generation(_) => {}
            CsvRow::Best => {
                // Strictly lower: the earliest of equally good rows is kept; NaN never wins.
                let better = chosen
                    .as_ref()
                    .is_none_or(|(_, best)| parsed.best_fitness < best.best_fitness);
                if better && !parsed.best_fitness.is_nan() {
                    chosen = Some((data_row, parsed));
                }
            }
        }
    }
    if let Some((data_row, parsed)) = chosen {
        return finite_genes(path, data_row, parsed);
    }
    Err(GenomeError::NoSuchRow {
        path: path.to_path_buf(),
        reason: match row {
            CsvRow::Generation(generation) => format!("no row for generation {generation}"),
            CsvRow::Best => "no row with a numeric best_fitness".into(),
        },
    })
}

/// The chosen row, unless one of its genes is NaN or infinite (the error names the file, the
/// row and the gene). Only the row used is checked: others may hold anything numeric.
fn finite_genes(path: &Path, data_row: usize, row: CsvGenome) -> Result<CsvGenome, GenomeError> {
    match row.genome.iter().position(|gene| !gene.is_finite()) {
        None => Ok(row),
        Some(gene) => Err(GenomeError::NonFiniteGene {
            path: path.to_path_buf(),
            where_: format!(
                "data row {data_row} (generation {}), weight{gene}",
                row.generation
            ),
            literal: row.genome[gene].to_string(),
        }),
    }
}

/// Column positions of the published CSV layout.
struct CsvColumns {
    generation: usize,
    best_fitness: usize,
    best_so_far: usize,
    weights: Vec<usize>,
}

impl CsvColumns {
    fn from_header(header: &csv::StringRecord) -> Result<Self, String> {
        let find = |name: &str| {
            header
                .iter()
                .position(|column| column == name)
                .ok_or_else(|| format!("missing column `{name}`"))
        };
        let generation = find("generation")?;
        let best_fitness = find("best_fitness")?;
        let best_so_far = find("best_so_far")?;
        let mut weights = Vec::new();
        for (position, column) in header.iter().enumerate() {
            if let Some(number) = column.strip_prefix("weight") {
                let index: usize = number
                    .parse()
                    .map_err(|_| format!("column `{column}` is not weight<N>"))?;
                if index != weights.len() {
                    return Err(format!(
                        "column `{column}` found where weight{} was expected",
                        weights.len()
                    ));
                }
                weights.push(position);
            } else if column.is_empty()
                || [generation, best_fitness, best_so_far].contains(&position)
            {
                continue;
            } else {
                return Err(format!("unexpected column `{column}`"));
            }
        }
        if weights.is_empty() {
            return Err("no weight columns (weight0, weight1, ...)".into());
        }
        Ok(Self {
            generation,
            best_fitness,
            best_so_far,
            weights,
        })
    }

    fn parse(&self, record: &csv::StringRecord) -> Result<CsvGenome, String> {
        let field = |position: usize| {
            record
                .get(position)
                .ok_or_else(|| format!("has only {} fields", record.len()))
        };
        let number = |position: usize| -> Result<f64, String> {
            let text = field(position)?;
            text.parse::<f64>()
                .map_err(|_| format!("`{text}` is not a number"))
        };
        let generation_value = number(self.generation)?;
        // pandas may write integer columns as floats ("3.0"); accept exact integers only.
        if !(generation_value >= 0.0 && generation_value.fract() == 0.0) {
            return Err(format!(
                "generation `{generation_value}` is not a whole number"
            ));
        }
        if generation_value > MAX_GENERATIONS as f64 {
            return Err(format!(
                "generation `{}` is beyond any run's (at most {MAX_GENERATIONS}, \
                 limits::MAX_GENERATIONS)",
                crate::numeric::Readable(generation_value)
            ));
        }
        let genome = self
            .weights
            .iter()
            .map(|&position| number(position))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(CsvGenome {
            generation: generation_value as usize,
            best_fitness: number(self.best_fitness)?,
            best_so_far: number(self.best_so_far)?,
            genome,
        })
    }
}
