//! What a directory holds and the data its figures are drawn from: a run's fitness history
//! ([`spikewalk_engine::history`]), a study's seeds and their histories, a lesion study's matrices
//! (read back from its CSV files, with their descriptions from `summary.json`).

use std::path::{Path, PathBuf};

use serde_json::Value;

use super::PlotError;
use spikewalk_engine::lesion::matrix::LabelledMatrix;
use spikewalk_engine::lesion::output::{MATRIX_FILES, SUMMARY_FILE as LESION_SUMMARY_FILE};
use spikewalk_engine::runs::history::{FitnessHistory, HistoryError};
use spikewalk_engine::runs::layout::SUMMARY_FILE;
use spikewalk_engine::study::{seed_dir, StudyFile, STUDY_FILE};

/// The kinds of directory `spikewalk plot` draws.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DirectoryKind {
    /// An evolution run (`summary.csv`), also a merged `--population-index` run.
    Run,
    /// A study over seeds (`study.json`).
    Study,
    /// A lesion study (`summary.json` and its matrix CSVs).
    Lesion,
}

impl std::fmt::Display for DirectoryKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            DirectoryKind::Run => "run",
            DirectoryKind::Study => "study",
            DirectoryKind::Lesion => "lesion study",
        })
    }
}

/// What kind of directory `dir` is, from the files it holds.
pub fn detect(dir: &Path) -> Result<DirectoryKind, PlotError> {
    match std::fs::metadata(dir) {
        Ok(metadata) if metadata.is_dir() => {}
        Ok(_) => {
            return Err(PlotError::NotADirectory {
                path: dir.to_path_buf(),
            })
        }
        Err(source) => {
            return Err(PlotError::Io {
                path: dir.to_path_buf(),
                source,
            })
        }
    }
    if dir.join(STUDY_FILE).is_file() {
        return Ok(DirectoryKind::Study);
    }
    if dir.join(SUMMARY_FILE).is_file() {
        return Ok(DirectoryKind::Run);
    }
    let has_matrix = MATRIX_FILES.iter().any(|file| dir.join(file).is_file());
    if dir.join(LESION_SUMMARY_FILE).is_file() && has_matrix {
        return Ok(DirectoryKind::Lesion);
    }
    if has_task_dirs(dir) {
        return Err(PlotError::Unmerged {
            dir: dir.to_path_buf(),
        });
    }
    Err(PlotError::Unrecognised {
        dir: dir.to_path_buf(),
    })
}

/// Whether `dir` holds `population_<i>/` task directories (a `--population-index` run).
fn has_task_dirs(dir: &Path) -> bool {
    std::fs::read_dir(dir).is_ok_and(|entries| {
        entries.flatten().any(|entry| {
            let name = entry.file_name();
            let name = name.to_string_lossy();
            entry.path().is_dir()
                && name
                    .strip_prefix("population_")
                    .is_some_and(|index| index.parse::<usize>().is_ok())
        })
    })
}

/// A line describing the run in `dir` from its manifest: preset, seed, populations,
/// generations, popsize, steps. Without a readable manifest, just the directory's name.
pub fn run_description(dir: &Path) -> String {
    let name = dir
        .file_name()
        .map_or_else(|| dir.display().to_string(), |n| n.to_string_lossy().into());
    let manifest = std::fs::read_to_string(dir.join("manifest.json"))
        .ok()
        .and_then(|text| serde_json::from_str::<Value>(&text).ok());
    match manifest {
        Some(manifest) => {
            let config = &manifest["config"];
            let seed = config["optimizer"]["seed"]
                .as_u64()
                .map_or_else(|| "?".into(), |seed| seed.to_string());
            format!(
                "{name}: {}",
                config_description(config, &format!("seed {seed}"))
            )
        }
        None => name,
    }
}

/// A line describing a configuration: preset, `seeds` (as given: "seed 42"),
/// populations x generations x popsize, steps per episode, and the pruning if any.
pub fn config_description(config: &Value, seeds: &str) -> String {
    let optimizer = &config["optimizer"];
    let number = |value: &Value| value.as_u64().map_or_else(|| "?".into(), |n| n.to_string());
    let pruning = &optimizer["pruning"];
    let pruned = if pruning.is_object() {
        let after = number(&pruning["after"]);
        let plural = if after == "1" { "" } else { "s" };
        format!(
            ", pruning after {after} generation{plural}, threshold {}",
            pruning["threshold"]
                .as_f64()
                .map_or_else(|| "?".into(), |t| t.to_string()),
        )
    } else {
        String::new()
    };
    format!(
        "preset {}, {seeds}, {} populations x {} generations x {} candidates, {} steps{pruned}",
        config["preset"].as_str().unwrap_or("?"),
        number(&optimizer["populations"]),
        number(&optimizer["generations"]),
        number(&optimizer["popsize"]),
        number(&config["steps"]),
    )
}

/// A study's seeds that have at least one complete generation, with their histories, in
/// the study's order; seeds not started yet are left out.
pub fn study_histories(dir: &Path) -> Result<(StudyFile, Vec<(u64, FitnessHistory)>), PlotError> {
    let file = StudyFile::read(dir)?;
    let mut histories = Vec::new();
    for &seed in &file.seeds {
        match FitnessHistory::read(&seed_dir(dir, seed)) {
            Ok(history) => histories.push((seed, history)),
            Err(HistoryError::Empty { .. }) => {}
            Err(HistoryError::Io { source, .. })
                if source.kind() == std::io::ErrorKind::NotFound => {}
            Err(error) => return Err(error.into()),
        }
    }
    if histories.is_empty() {
        return Err(PlotError::NothingYet {
            dir: dir.to_path_buf(),
        });
    }
    Ok((file, histories))
}

/// A lesion study's matrices, as its CSV files hold them, in the order `spikewalk lesion`
/// writes them, and a line describing the study (genome, mode, steps).
pub fn lesion_matrices(dir: &Path) -> Result<(Vec<LabelledMatrix>, String), PlotError> {
    let summary_path = dir.join(LESION_SUMMARY_FILE);
    let summary: Value = std::fs::read_to_string(&summary_path)
        .map_err(|source| PlotError::Io {
            path: summary_path.clone(),
            source,
        })
        .and_then(|text| {
            serde_json::from_str(&text).map_err(|error| PlotError::Malformed {
                path: summary_path.clone(),
                what: format!("not a lesion study's summary: {error}"),
            })
        })?;
    let mut matrices = Vec::new();
    for file in MATRIX_FILES {
        let path = dir.join(file);
        if !path.is_file() {
            continue;
        }
        let mut matrix = read_matrix_csv(&path)?;
        if let Some(description) = description_of(&summary, &matrix.name) {
            matrix.description = description;
        }
        matrices.push(matrix);
    }
    let genome = summary["genome"].as_str().map_or_else(
        || "?".to_owned(),
        |genome| {
            Path::new(genome)
                .file_name()
                .map_or(genome.to_owned(), |n| n.to_string_lossy().into_owned())
        },
    );
    let description = format!(
        "genome {genome}, mode {}, {} steps ({} control updates)",
        summary["mode"].as_str().unwrap_or("?"),
        summary["steps"]
            .as_u64()
            .map_or_else(|| "?".into(), |n| n.to_string()),
        summary["control_updates"]
            .as_u64()
            .map_or_else(|| "?".into(), |n| n.to_string()),
    );
    Ok((matrices, description))
}

/// The description `summary.json` gives the matrix `name` (under `matrices`, or the
/// transfer entropy at the top level).
fn description_of(summary: &Value, name: &str) -> Option<String> {
    let matrix = if name == "transfer_entropy" {
        &summary["transfer_entropy"]
    } else {
        &summary["matrices"][name]
    };
    matrix["description"].as_str().map(str::to_owned)
}

/// Reads a matrix CSV: header `row_axis\column_axis,<column labels>`, then one row per
/// matrix row, its label first.
pub fn read_matrix_csv(path: &Path) -> Result<LabelledMatrix, PlotError> {
    let malformed = |what: String| PlotError::Malformed {
        path: path.to_path_buf(),
        what,
    };
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .from_path(path)
        .map_err(|error| malformed(error.to_string()))?;
    let mut records = reader.records();
    let header = records
        .next()
        .ok_or_else(|| malformed("empty file".into()))?
        .map_err(|error| malformed(error.to_string()))?;
    let corner = header.get(0).unwrap_or_default();
    let (row_axis, column_axis) = corner.split_once('\\').ok_or_else(|| {
        malformed(format!(
            "the first cell is {corner:?}, expected row_axis\\column_axis (lesioned\\affected)"
        ))
    })?;
    let column_labels: Vec<String> = header.iter().skip(1).map(str::to_owned).collect();
    let mut row_labels = Vec::new();
    let mut values = Vec::new();
    for (line, record) in records.enumerate() {
        let record = record.map_err(|error| malformed(error.to_string()))?;
        row_labels.push(record.get(0).unwrap_or_default().to_owned());
        for cell in record.iter().skip(1) {
            let value: f64 = cell
                .parse()
                .map_err(|_| malformed(format!("line {}: {cell:?} is not a number", line + 2)))?;
            values.push(value);
        }
    }
    if row_labels.is_empty() || column_labels.is_empty() {
        return Err(malformed("no values".into()));
    }
    let name = path
        .file_stem()
        .map_or_else(String::new, |stem| stem.to_string_lossy().into_owned());
    Ok(LabelledMatrix {
        name,
        description: String::new(),
        row_axis: row_axis.to_owned(),
        column_axis: column_axis.to_owned(),
        row_labels,
        column_labels,
        values,
    })
}

/// The figures directory of `dir` when `--out` is not given: `DIR/figures`.
pub fn default_out_dir(dir: &Path) -> PathBuf {
    dir.join("figures")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pruned_configuration_says_so_in_its_description() {
        let mut config =
            serde_json::to_value(spikewalk_engine::config::Config::builtin("paper").unwrap())
                .expect("a config serialises");
        let plain = config_description(&config, "seed 42");
        assert_eq!(
            plain,
            "preset paper, seed 42, 30 populations x 100 generations x 12 candidates, 1000 steps"
        );
        config["optimizer"]["pruning"] = serde_json::json!({"after": 30, "threshold": 50.0});
        assert_eq!(
            config_description(&config, "seed 42"),
            format!("{plain}, pruning after 30 generations, threshold 50")
        );
    }
}
