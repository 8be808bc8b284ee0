//! The run's CSV files: `run_<i>.csv` (the published study's layout:
//! `generation,best_fitness,best_so_far,weight0..`) and `summary.csv`
//! (`generation,population,best,mean,median,worst,best_so_far,sigma`), written and read
//! through the `csv` crate, their rows as typed records ([`RunCsvRow`], [`SummaryRow`]).
//!
//! The files grow by whole, synced generations ([`CsvAppender`]). Only complete lines are
//! rows: a last line without its line end (a process killed while writing) is not one. On
//! resume, rows written after the last checkpoint are cut off ([`truncate_csv`]) and every
//! committed row must be there, once, in order ([`check_committed_rows`]).

use std::collections::HashSet;
use std::fs::OpenOptions;
use std::io::Write;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::atomic::write_atomic;
use super::error::RunError;
use crate::limits::{MAX_GENERATIONS, MAX_POPULATIONS};

/// The published study's best-so-far starts at the fitness of a robot that does not move.
pub const BEST_SO_FAR_START: f64 = 100.0;

/// Header of `summary.csv`.
pub const SUMMARY_HEADER: &str = "generation,population,best,mean,median,worst,best_so_far,sigma";

/// A float as the CSV files write it: the shortest text that reads back to the same bits
/// (`100.0`, `0.125`, `1e-7`, `inf`).
pub fn format_float(value: f64) -> String {
    format!("{value:?}")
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

/// One row of `summary.csv`: one population's fitness in one generation.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct SummaryRow {
    /// The generation, from 0.
    pub generation: usize,
    /// The population.
    pub population: usize,
    /// The generation's best fitness (lowest).
    pub best: f64,
    /// The generation's mean fitness.
    pub mean: f64,
    /// The generation's median fitness.
    pub median: f64,
    /// The generation's worst fitness (highest).
    pub worst: f64,
    /// The population's best so far (starts at 100, the robot that stands still).
    pub best_so_far: f64,
    /// The step size the generation was sampled with (none for the hill climber).
    pub sigma: Option<f64>,
}

impl SummaryRow {
    /// The row as the file holds it, ending in `\n` (sigma empty without one).
    pub fn to_line(&self) -> String {
        csv_line(&[
            self.generation.to_string(),
            self.population.to_string(),
            format_float(self.best),
            format_float(self.mean),
            format_float(self.median),
            format_float(self.worst),
            format_float(self.best_so_far),
            self.sigma.map(format_float).unwrap_or_default(),
        ])
    }
}

/// One row of a population's `run_<i>.csv`: a generation's best genome.
#[derive(Debug, Clone, PartialEq)]
pub struct RunCsvRow {
    /// The generation, from 0.
    pub generation: usize,
    /// The generation's best fitness.
    pub best_fitness: f64,
    /// The population's best so far.
    pub best_so_far: f64,
    /// The generation's best genome.
    pub genome: Vec<f64>,
}

impl RunCsvRow {
    /// The row as the file holds it, ending in `\n`.
    pub fn to_line(&self) -> String {
        let mut fields = vec![
            self.generation.to_string(),
            format_float(self.best_fitness),
            format_float(self.best_so_far),
        ];
        fields.extend(self.genome.iter().copied().map(format_float));
        csv_line(&fields)
    }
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

/// One complete line of a run CSV: its line number (from 1, the header being line 1), its
/// fields, and its text with the line end.
#[derive(Debug, Clone)]
pub(crate) struct Line {
    pub number: usize,
    pub record: csv::StringRecord,
    pub text: String,
}

/// The complete lines after the header of the CSV at `path`, which must start with
/// `header` (a last line without its line end is left out). Every line is parsed by the
/// csv crate; one it cannot read is an error naming the file and the line.
pub(crate) fn read_lines(path: &Path, header: &str) -> Result<Vec<Line>, RunError> {
    let text = std::fs::read_to_string(path).map_err(RunError::io(path))?;
    parse_lines(&text, path, header)
}

/// What a file with `header` is, for messages.
fn kind_of(header: &str) -> &'static str {
    if header == SUMMARY_HEADER {
        "run's summary"
    } else {
        "population's run CSV"
    }
}

/// A header as a message shows it: a long run of `weightN` columns as `weight0..weightK`.
fn abridged(header: &str) -> String {
    let fields: Vec<&str> = header.split(',').collect();
    let first = fields.iter().position(|f| *f == "weight0");
    match first {
        Some(start) if fields.len() - start > 3 => {
            let weights = &fields[start..];
            let numbered = weights
                .iter()
                .enumerate()
                .all(|(i, f)| *f == format!("weight{i}"));
            if numbered {
                let head = fields[..start].join(",");
                let last = weights.len() - 1;
                return format!("{head},weight0..weight{last}");
            }
            header.chars().take(200).collect()
        }
        _ => header.chars().take(200).collect(),
    }
}

/// [`read_lines`] of a file's text; `path` names it in errors.
pub(crate) fn parse_lines(text: &str, path: &Path, header: &str) -> Result<Vec<Line>, RunError> {
    let mut lines = text.split_inclusive('\n');
    let found = lines
        .next()
        .unwrap_or_default()
        .trim_end_matches(['\n', '\r']);
    if text.is_empty() {
        return Err(RunError::corrupt(
            path,
            format!("is empty, not a {}", kind_of(header)),
        ));
    }
    if found != header {
        return Err(RunError::corrupt(
            path,
            format!(
                "not a {}: the header is {:?}, expected {:?}",
                kind_of(header),
                abridged(found),
                abridged(header)
            ),
        ));
    }
    let mut out = Vec::new();
    for (index, line) in lines.enumerate() {
        if !line.ends_with('\n') {
            break;
        }
        let number = index + 2;
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(false)
            .from_reader(line.as_bytes());
        let record = match reader.records().next() {
            Some(Ok(record)) => record,
            Some(Err(error)) => {
                return Err(RunError::corrupt(path, format!("line {number}: {error}")));
            }
            // An empty line is no row.
            None => continue,
        };
        out.push(Line {
            number,
            record,
            text: line.to_owned(),
        });
    }
    Ok(out)
}

/// The first field of a line as a generation number.
fn generation_of(path: &Path, line: &Line) -> Result<usize, RunError> {
    line.record
        .get(0)
        .and_then(|field| field.parse::<usize>().ok())
        // A run has at most MAX_GENERATIONS generations, numbered from 0.
        .filter(|&generation| generation < MAX_GENERATIONS)
        .ok_or_else(|| {
            RunError::corrupt(
                path,
                format!(
                    "line {}: {:?} is not a generation number (0 to {}, \
                     limits::MAX_GENERATIONS)",
                    line.number,
                    line.record.get(0).unwrap_or_default(),
                    MAX_GENERATIONS - 1
                ),
            )
        })
}

/// The rows of the `summary.csv` at `path`, each checked: the right number of fields,
/// whole numbers where the generation and population stand and numbers elsewhere. An error
/// names the file and the line.
pub fn read_summary(path: &Path) -> Result<Vec<SummaryRow>, RunError> {
    let text = std::fs::read_to_string(path).map_err(RunError::io(path))?;
    parse_summary(&text, path)
}

/// [`read_summary`] of a file's text; `path` names it in errors.
pub fn parse_summary(text: &str, path: &Path) -> Result<Vec<SummaryRow>, RunError> {
    summary_rows(path, &parse_lines(text, path, SUMMARY_HEADER)?)
}

/// The lines of the `summary.csv` at `path` as rows, each checked as [`read_summary`] does.
pub(crate) fn summary_rows(path: &Path, lines: &[Line]) -> Result<Vec<SummaryRow>, RunError> {
    let header = csv::StringRecord::from(SUMMARY_HEADER.split(',').collect::<Vec<_>>());
    lines
        .iter()
        .map(|line| summary_row(path, &header, line))
        .collect()
}

fn summary_row(
    path: &Path,
    header: &csv::StringRecord,
    line: &Line,
) -> Result<SummaryRow, RunError> {
    if line.record.len() != header.len() {
        return Err(RunError::corrupt(
            path,
            format!(
                "line {}: {} fields, expected {} ({SUMMARY_HEADER})",
                line.number,
                line.record.len(),
                header.len()
            ),
        ));
    }
    let row: SummaryRow = line.record.deserialize(Some(header)).map_err(|error| {
        let field = match error.kind() {
            csv::ErrorKind::Deserialize { err, .. } => err.field().map(|i| i as usize),
            _ => None,
        };
        let what = match field {
            Some(i) => format!(
                "{:?} is not a {} ({})",
                line.record.get(i).unwrap_or_default(),
                if i < 2 { "whole number" } else { "number" },
                header.get(i).unwrap_or_default()
            ),
            None => error.to_string(),
        };
        RunError::corrupt(path, format!("line {}: {what}", line.number))
    })?;
    generation_of(path, line)?;
    if row.population >= MAX_POPULATIONS {
        return Err(RunError::corrupt(
            path,
            format!(
                "line {}: population {} is beyond the largest run (at most {MAX_POPULATIONS} \
                 populations, limits::MAX_POPULATIONS)",
                line.number, row.population
            ),
        ));
    }
    Ok(row)
}

/// The rows of a population's `run_<i>.csv` at `path` for genomes of `genome_len` genes.
pub fn read_run_csv(path: &Path, genome_len: usize) -> Result<Vec<RunCsvRow>, RunError> {
    read_lines(path, &run_csv_header(genome_len))?
        .iter()
        .map(|line| run_csv_row(path, line, genome_len))
        .collect()
}

/// One line of the run CSV at `path` as a row, checked: `3 + genome_len` fields, a whole
/// generation and numbers elsewhere. An error names the file and the line.
pub(crate) fn run_csv_row(
    path: &Path,
    line: &Line,
    genome_len: usize,
) -> Result<RunCsvRow, RunError> {
    let bad = |what: String| RunError::corrupt(path, format!("line {}: {what}", line.number));
    if line.record.len() != 3 + genome_len {
        return Err(bad(format!(
            "{} fields, expected {} (generation, best_fitness, best_so_far and \
             {genome_len} genes)",
            line.record.len(),
            3 + genome_len
        )));
    }
    let number = |i: usize| {
        line.record[i]
            .parse::<f64>()
            .map_err(|_| bad(format!("{:?} is not a number", &line.record[i])))
    };
    Ok(RunCsvRow {
        generation: generation_of(path, line)?,
        best_fitness: number(1)?,
        best_so_far: number(2)?,
        genome: (3..line.record.len())
            .map(number)
            .collect::<Result<_, _>>()?,
    })
}

/// A CSV file that grows by whole, synced blocks of rows. It holds no file open between
/// appends, so a run of many populations needs no file descriptor per population.
#[derive(Debug)]
pub(crate) struct CsvAppender {
    path: PathBuf,
}

impl CsvAppender {
    /// Creates (or empties) `path` and writes `header`.
    pub(crate) fn create(path: &Path, header: &str) -> Result<Self, RunError> {
        write_atomic(path, format!("{header}\n").as_bytes())?;
        Self::open(path)
    }

    /// An existing file to append to.
    pub(crate) fn open(path: &Path) -> Result<Self, RunError> {
        if !path.is_file() {
            return Err(RunError::io(path)(std::io::Error::new(
                std::io::ErrorKind::NotFound,
                "no such file",
            )));
        }
        Ok(Self {
            path: path.to_path_buf(),
        })
    }

    /// Appends `rows` (each ending in a newline) and syncs them.
    pub(crate) fn append(&mut self, rows: &str) -> Result<(), RunError> {
        let mut file = OpenOptions::new()
            .append(true)
            .open(&self.path)
            .map_err(RunError::io(&self.path))?;
        file.write_all(rows.as_bytes())
            .map_err(RunError::io(&self.path))?;
        file.sync_data().map_err(RunError::io(&self.path))
    }
}

/// Keeps the header of the CSV at `path` and the complete rows whose generation is below
/// `generations`, dropping the rest (rows written after the last checkpoint, or a row cut
/// short by a kill). The file must start with `header`.
pub(crate) fn truncate_csv(path: &Path, header: &str, generations: usize) -> Result<(), RunError> {
    let text = std::fs::read_to_string(path).map_err(RunError::io(path))?;
    let mut kept = format!("{header}\n");
    for line in read_lines(path, header)? {
        if generation_of(path, &line)? < generations {
            kept.push_str(&line.text);
        }
    }
    if kept.len() != text.len() {
        write_atomic(path, kept.as_bytes())?;
    }
    Ok(())
}

/// The key of a row of a run CSV: its generation, and for `summary.csv` its population.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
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
/// committed ones, `expected`, in order. A missing, repeated, foreign or out-of-order row is
/// an error that names it.
pub(crate) fn check_committed_rows(
    path: &Path,
    header: &str,
    expected: &[RowKey],
    with_population: bool,
) -> Result<Vec<Line>, RunError> {
    let lines = read_lines(path, header)?;
    check_rows(
        path,
        &lines,
        expected,
        with_population,
        "resume refused (restore the file, or start the run again)",
    )?;
    Ok(lines)
}

/// Checks that `lines` of `path` are exactly the rows `expected`, in order (see
/// [`check_committed_rows`]); `refused` says what is refused and how to mend it.
pub(crate) fn check_rows(
    path: &Path,
    lines: &[Line],
    expected: &[RowKey],
    with_population: bool,
    refused: &str,
) -> Result<(), RunError> {
    let mut keys = Vec::with_capacity(lines.len());
    for line in lines {
        let population = if with_population {
            let field = line.record.get(1).unwrap_or_default();
            Some(field.parse::<usize>().map_err(|_| {
                RunError::corrupt(
                    path,
                    format!("line {}: {field:?} is not a population number", line.number),
                )
            })?)
        } else {
            None
        };
        keys.push(RowKey {
            generation: generation_of(path, line)?,
            population,
        });
    }
    if keys == expected {
        return Ok(());
    }
    // Sets, so that checking a long run's rows stays linear in their number.
    let wanted: HashSet<&RowKey> = expected.iter().collect();
    let present: HashSet<&RowKey> = keys.iter().collect();
    let missing: Vec<&RowKey> = expected.iter().filter(|k| !present.contains(k)).collect();
    let mut seen = HashSet::with_capacity(keys.len());
    let what = if !missing.is_empty() {
        format!(
            "lacks {} of the {} rows the checkpoint commits: {}",
            missing.len(),
            expected.len(),
            list_keys(&missing)
        )
    } else if let Some((line, extra)) = lines.iter().zip(&keys).find(|(_, k)| !wanted.contains(k)) {
        format!(
            "line {} holds a row that this run never committed ({extra})",
            line.number
        )
    } else if let Some((line, twice)) = lines.iter().zip(&keys).find(|(_, k)| !seen.insert(*k)) {
        format!("line {} holds {twice} a second time", line.number)
    } else {
        "holds its rows out of order".to_owned()
    };
    Err(RunError::corrupt(path, format!("{what}; {refused}")))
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

#[cfg(test)]
mod tests {
    use super::*;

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
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("rows.csv");
        std::fs::write(&path, "generation,x\n0,a\n1,b\n2,c\n3,partial").unwrap();
        truncate_csv(&path, "generation,x", 2).unwrap();
        assert_eq!(
            std::fs::read_to_string(&path).unwrap(),
            "generation,x\n0,a\n1,b\n"
        );
        assert!(matches!(
            truncate_csv(&path, "other,header", 2),
            Err(RunError::Corrupt { .. })
        ));
    }

    #[test]
    fn summary_rows_read_back_what_they_write_and_bad_ones_name_their_line() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("summary.csv");
        let row = SummaryRow {
            generation: 3,
            population: 1,
            best: 12.5,
            mean: 50.0,
            median: 48.25,
            worst: f64::INFINITY,
            best_so_far: 12.5,
            sigma: None,
        };
        std::fs::write(&path, format!("{SUMMARY_HEADER}\n{}", row.to_line())).unwrap();
        assert_eq!(read_summary(&path).unwrap(), std::slice::from_ref(&row));
        let bad = format!(
            "{SUMMARY_HEADER}\n{}0,0,90.0,95.0,95.0,99.0,x,1.0\n",
            row.to_line()
        );
        std::fs::write(&path, bad).unwrap();
        let error = read_summary(&path).unwrap_err().to_string();
        assert!(
            error.contains("line 3") && error.contains("best_so_far"),
            "{error}"
        );
    }
}
