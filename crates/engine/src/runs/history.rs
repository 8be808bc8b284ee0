//! A run's fitness over generations, read back from its `summary.csv`: every population's
//! best so far per generation, the run's best so far, and the spread of the populations'
//! best so far (minimum, quartiles, median, maximum) that the figures draw and the study
//! table reports.
//!
//! A population whose optimizer stopped early has no rows after it stopped; its best so
//! far stays what it was (the best so far never gets worse), so it still counts in the
//! later generations' spread. Quantiles interpolate linearly between the sorted values
//! (numpy's default, `quantile(method="linear")`): the median of 4 values is the mean of
//! the middle two.

use std::path::{Path, PathBuf};

use super::error::RunError;
use super::layout::SUMMARY_FILE;
use super::rows::{parse_summary, read_summary, SummaryRow};
use crate::limits::MAX_HISTORY_CELLS;
use crate::numeric::quantile_sorted;

/// Why a run's history could not be read.
#[derive(Debug, thiserror::Error)]
pub enum HistoryError {
    /// The file could not be read.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The run has no complete generation yet (a header and no rows).
    #[error("{}: no generation is complete yet", path.display())]
    Empty {
        /// The file.
        path: PathBuf,
    },
    /// The file is not a `summary.csv` as `spikewalk evolve` writes it.
    #[error("{}: {what}", path.display())]
    Malformed {
        /// The file.
        path: PathBuf,
        /// What is wrong, with the line.
        what: String,
    },
}

/// The minimum, quartiles, median and maximum of some values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spread {
    /// The smallest value.
    pub min: f64,
    /// The 25 % quantile.
    pub q25: f64,
    /// The median.
    pub median: f64,
    /// The 75 % quantile.
    pub q75: f64,
    /// The largest value.
    pub max: f64,
}

impl Spread {
    /// The spread of `values` (quantiles interpolated linearly); `None` when there are no
    /// values. NaN values are left out.
    pub fn of(values: &[f64]) -> Option<Self> {
        let mut sorted: Vec<f64> = values.iter().copied().filter(|v| !v.is_nan()).collect();
        if sorted.is_empty() {
            return None;
        }
        sorted.sort_by(f64::total_cmp);
        Some(Self {
            min: sorted[0],
            q25: quantile_sorted(&sorted, 0.25),
            median: quantile_sorted(&sorted, 0.5),
            q75: quantile_sorted(&sorted, 0.75),
            max: sorted[sorted.len() - 1],
        })
    }
}

/// One generation of a run: the run's best so far and the spread of the populations'.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GenerationSpread {
    /// The generation, from 0.
    pub generation: usize,
    /// The lowest best so far of any population (the run's best so far).
    pub best_so_far: f64,
    /// The spread of the populations' best so far.
    pub populations: Spread,
    /// How many populations it is taken over.
    pub count: usize,
}

/// The best fitness of a run: its value, and where it was first reached.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BestCell {
    /// The fitness.
    pub fitness: f64,
    /// The generation that first reached it.
    pub generation: usize,
    /// The population (the lowest index among equal ones of that generation).
    pub population: usize,
}

/// A run's `summary.csv`, read back.
#[derive(Debug, Clone, PartialEq)]
pub struct FitnessHistory {
    /// The rows, in file order (generation by generation).
    pub rows: Vec<SummaryRow>,
    /// The populations that have rows, ascending.
    pub populations: Vec<usize>,
    /// Generations with rows: one more than the last row's generation.
    pub generations: usize,
}

impl FitnessHistory {
    /// Reads `DIR/summary.csv` of the run directory `dir` (or, after `spikewalk merge`, of
    /// a `--population-index` run). A last line without its line end (a generation being
    /// written right now) is left out.
    pub fn read(dir: &Path) -> Result<Self, HistoryError> {
        Self::read_file(&dir.join(SUMMARY_FILE))
    }

    /// Reads a `summary.csv` file.
    pub fn read_file(path: &Path) -> Result<Self, HistoryError> {
        let malformed = |what| HistoryError::Malformed {
            path: path.to_path_buf(),
            what,
        };
        let rows = read_summary(path).map_err(|error| match error {
            RunError::Io { path, source } => HistoryError::Io { path, source },
            RunError::Corrupt { what, .. } => malformed(what),
            other => malformed(other.to_string()),
        })?;
        if rows.is_empty() {
            return Err(HistoryError::Empty {
                path: path.to_path_buf(),
            });
        }
        Self::from_rows(rows).map_err(malformed)
    }

    /// Parses the text of a `summary.csv`; the error says what is wrong and on which line.
    pub fn parse(text: &str) -> Result<Self, String> {
        let rows = parse_summary(text, Path::new(SUMMARY_FILE)).map_err(|error| match error {
            RunError::Corrupt { what, .. } => what,
            other => other.to_string(),
        })?;
        Self::from_rows(rows)
    }

    /// A history from rows in generation order (a population at most once per
    /// generation).
    pub fn from_rows(rows: Vec<SummaryRow>) -> Result<Self, String> {
        if rows.is_empty() {
            return Err("no generation is complete yet (no rows after the header)".into());
        }
        for pair in rows.windows(2) {
            let (a, b) = (&pair[0], &pair[1]);
            if b.generation < a.generation
                || (b.generation == a.generation && b.population <= a.population)
            {
                return Err(format!(
                    "rows out of order: generation {} population {} after generation {} \
                     population {}",
                    b.generation, b.population, a.generation, a.population
                ));
            }
        }
        let mut populations: Vec<usize> = rows.iter().map(|row| row.population).collect();
        populations.sort_unstable();
        populations.dedup();
        let generations = rows.last().map_or(0, |row| row.generation + 1);
        // The best-so-far table holds a cell per population and generation.
        let cells = populations.len().saturating_mul(generations);
        if cells > MAX_HISTORY_CELLS {
            return Err(format!(
                "{} populations over {generations} generations are {cells} cells of best so \
                 far, more than the limit of {MAX_HISTORY_CELLS} (limits::MAX_HISTORY_CELLS)",
                populations.len()
            ));
        }
        Ok(Self {
            rows,
            populations,
            generations,
        })
    }

    /// Every population's best so far after each generation, `[population slot][generation]`
    /// in the order of [`populations`](Self::populations); `None` before its first row,
    /// carried over after its last.
    pub fn best_so_far_by_population(&self) -> Vec<Vec<Option<f64>>> {
        let mut table = vec![vec![None; self.generations]; self.populations.len()];
        for row in &self.rows {
            let slot = self
                .populations
                .binary_search(&row.population)
                .expect("every row's population is listed");
            table[slot][row.generation] = Some(row.best_so_far);
        }
        for series in &mut table {
            let mut last = None;
            for value in series.iter_mut() {
                match value {
                    Some(_) => last = *value,
                    None => *value = last,
                }
            }
        }
        table
    }

    /// The populations' best so far at generation `generation` (those that have one).
    pub fn best_so_far_at(&self, generation: usize) -> Vec<f64> {
        self.best_so_far_by_population()
            .iter()
            .filter_map(|series| series.get(generation).copied().flatten())
            .collect()
    }

    /// The populations' best so far after the last generation.
    pub fn final_best_so_far(&self) -> Vec<f64> {
        self.best_so_far_at(self.generations - 1)
    }

    /// Per generation, the run's best so far and the spread of the populations' best so far.
    pub fn spread(&self) -> Vec<GenerationSpread> {
        pooled_spread(std::slice::from_ref(self))
    }

    /// The run's best fitness: the lowest `best` of any row, the first in file order among
    /// equals (the earliest generation, then the lowest population), as `best.json` keeps it.
    pub fn best(&self) -> BestCell {
        let best = self
            .rows
            .iter()
            .fold(None::<&SummaryRow>, |best, row| match best {
                Some(best) if best.best <= row.best || row.best.is_nan() => Some(best),
                _ => Some(row),
            })
            .expect("a history has rows");
        BestCell {
            fitness: best.best,
            generation: best.generation,
            population: best.population,
        }
    }

    /// The first generation whose run best so far is below `threshold`, if any.
    pub fn first_generation_below(&self, threshold: f64) -> Option<usize> {
        self.rows
            .iter()
            .find(|row| row.best_so_far < threshold)
            .map(|row| row.generation)
    }
}

/// Per generation, the spread of the best so far of all populations of all `histories`
/// together (those that reached the generation), and the lowest best so far among them.
pub fn pooled_spread(histories: &[FitnessHistory]) -> Vec<GenerationSpread> {
    let tables: Vec<Vec<Vec<Option<f64>>>> = histories
        .iter()
        .map(FitnessHistory::best_so_far_by_population)
        .collect();
    let generations = histories.iter().map(|h| h.generations).max().unwrap_or(0);
    (0..generations)
        .filter_map(|generation| {
            let values: Vec<f64> = tables
                .iter()
                .flatten()
                .filter_map(|series| series.get(generation).copied().flatten())
                .collect();
            let populations = Spread::of(&values)?;
            Some(GenerationSpread {
                generation,
                best_so_far: populations.min,
                populations,
                count: values.len(),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::runs::rows::SUMMARY_HEADER;

    #[test]
    fn quantiles_interpolate_between_ranks_like_numpy() {
        // numpy.quantile([1, 2, 4, 10], [0.25, 0.5, 0.75]) = [1.75, 3.0, 5.5]
        let spread = Spread::of(&[10.0, 1.0, 4.0, 2.0]).unwrap();
        assert_eq!(
            (
                spread.min,
                spread.q25,
                spread.median,
                spread.q75,
                spread.max
            ),
            (1.0, 1.75, 3.0, 5.5, 10.0)
        );
        let one = Spread::of(&[7.0]).unwrap();
        assert_eq!((one.q25, one.median, one.q75), (7.0, 7.0, 7.0));
        assert_eq!(Spread::of(&[]), None);
    }

    #[test]
    fn a_partly_written_last_line_is_left_out() {
        let text = format!("{SUMMARY_HEADER}\n0,0,90.0,95.0,95.0,99.0,90.0,1.0\n1,0,80.0,9");
        let history = FitnessHistory::parse(&text).unwrap();
        assert_eq!(history.rows.len(), 1);
        assert_eq!(history.generations, 1);
    }

    #[test]
    fn malformed_summaries_name_the_line() {
        let wrong_header = FitnessHistory::parse("a,b\n1,2\n").unwrap_err();
        assert!(wrong_header.contains("header"), "{wrong_header}");
        let text = format!("{SUMMARY_HEADER}\n0,0,90.0,95.0,95.0,99.0,x,1.0\n");
        let bad_number = FitnessHistory::parse(&text).unwrap_err();
        assert!(bad_number.starts_with("line 2: \"x\""), "{bad_number}");
        let empty = FitnessHistory::parse(&format!("{SUMMARY_HEADER}\n")).unwrap_err();
        assert!(empty.contains("no generation"), "{empty}");
    }
}
