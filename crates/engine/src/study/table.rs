//! The study's table: one row per seed, the numbers the paper reports for its experiment,
//! computed from each seed's run directory (`summary.csv`).
//!
//! `study.csv` columns:
//!
//! | column | meaning |
//! |---|---|
//! | `seed` | the run's base seed |
//! | `generations` | generations complete |
//! | `populations` | populations in the run |
//! | `best_fitness` | the lowest fitness any candidate reached (as in `best.json`) |
//! | `best_generation`, `best_population` | where it was first reached |
//! | `first_generation_below_30` | the first generation (from 0) whose run best so far is below 30; empty if none |
//! | `final_q25`, `final_median`, `final_q75` | quartiles of the populations' best so far after the last generation |
//! | `populations_above_90` | populations whose best so far is still above 90 after the last generation (it never gets worse, so they stayed above 90 throughout) |
//!
//! Floats are written so that they read back to the same bits.

use std::fmt::Write as _;
use std::path::Path;

use crate::runs::history::{FitnessHistory, Spread};
use crate::runs::rows::format_float;
use crate::runs::write_atomic;

use super::StudyError;

/// A run counts as having walked once its best so far is below this fitness (70 voxels).
pub const REACHED_FITNESS: f64 = 30.0;
/// A population counts as stuck while its best so far is above this fitness (10 voxels).
pub const STUCK_FITNESS: f64 = 90.0;

/// Header of `study.csv`.
pub const TABLE_HEADER: &str = "seed,generations,populations,best_fitness,best_generation,\
best_population,first_generation_below_30,final_q25,final_median,final_q75,populations_above_90";

/// One seed's row of the table.
#[derive(Debug, Clone, PartialEq)]
pub struct SeedRow {
    /// The run's base seed.
    pub seed: u64,
    /// Generations complete.
    pub generations: usize,
    /// Populations in the run.
    pub populations: usize,
    /// The lowest fitness reached.
    pub best_fitness: f64,
    /// The generation that first reached it.
    pub best_generation: usize,
    /// The population that first reached it.
    pub best_population: usize,
    /// The first generation whose run best so far is below [`REACHED_FITNESS`].
    pub first_generation_below: Option<usize>,
    /// The spread of the populations' best so far after the last generation.
    pub final_spread: Spread,
    /// Populations whose final best so far is above [`STUCK_FITNESS`].
    pub populations_above: usize,
}

impl SeedRow {
    /// The row of the run with base seed `seed` and history `history`.
    pub fn of(seed: u64, history: &FitnessHistory) -> Self {
        let best = history.best();
        let finals = history.final_best_so_far();
        Self {
            seed,
            generations: history.generations,
            populations: history.populations.len(),
            best_fitness: best.fitness,
            best_generation: best.generation,
            best_population: best.population,
            first_generation_below: history.first_generation_below(REACHED_FITNESS),
            final_spread: Spread::of(&finals).expect("a history has populations"),
            populations_above: finals.iter().filter(|&&v| v > STUCK_FITNESS).count(),
        }
    }
}

/// The table of a study: one row per seed, in the study's seed order.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyTable {
    /// The rows.
    pub rows: Vec<SeedRow>,
}

impl StudyTable {
    /// The table of the runs `seeds[i]` → `histories[i]`.
    pub fn of(seeds: &[u64], histories: &[FitnessHistory]) -> Self {
        Self {
            rows: seeds
                .iter()
                .zip(histories)
                .map(|(&seed, history)| SeedRow::of(seed, history))
                .collect(),
        }
    }

    /// The table as `study.csv` holds it.
    pub fn to_csv(&self) -> String {
        let mut text = format!("{TABLE_HEADER}\n");
        for row in &self.rows {
            let spread = &row.final_spread;
            let fields = [
                row.seed.to_string(),
                row.generations.to_string(),
                row.populations.to_string(),
                format_float(row.best_fitness),
                row.best_generation.to_string(),
                row.best_population.to_string(),
                row.first_generation_below
                    .map_or_else(String::new, |g| g.to_string()),
                format_float(spread.q25),
                format_float(spread.median),
                format_float(spread.q75),
                row.populations_above.to_string(),
            ];
            text.push_str(&fields.join(","));
            text.push('\n');
        }
        text
    }

    /// Writes [`to_csv`](Self::to_csv) to `path`, atomically.
    pub fn write_csv(&self, path: &Path) -> Result<(), StudyError> {
        Ok(write_atomic(path, self.to_csv().as_bytes())?)
    }

    /// The table for a terminal: aligned columns, fitness to 2 decimals, `-` for a seed
    /// that never got below 30.
    pub fn to_text(&self) -> String {
        let header = [
            "seed",
            "gens",
            "pops",
            "best",
            "(gen, pop)",
            "first < 30",
            "final q25",
            "median",
            "q75",
            "pops > 90",
        ];
        let mut lines: Vec<Vec<String>> = vec![header.iter().map(|s| s.to_string()).collect()];
        for row in &self.rows {
            let spread = &row.final_spread;
            lines.push(vec![
                row.seed.to_string(),
                row.generations.to_string(),
                row.populations.to_string(),
                format!("{:.2}", row.best_fitness),
                format!("({}, {})", row.best_generation, row.best_population),
                row.first_generation_below
                    .map_or_else(|| "-".into(), |g| g.to_string()),
                format!("{:.2}", spread.q25),
                format!("{:.2}", spread.median),
                format!("{:.2}", spread.q75),
                row.populations_above.to_string(),
            ]);
        }
        let widths: Vec<usize> = (0..header.len())
            .map(|column| {
                lines
                    .iter()
                    .map(|line| line[column].len())
                    .max()
                    .unwrap_or(0)
            })
            .collect();
        let mut text = String::new();
        for line in &lines {
            let cells: Vec<String> = line
                .iter()
                .zip(&widths)
                .map(|(cell, &width)| format!("{cell:>width$}"))
                .collect();
            let _ = writeln!(text, "{}", cells.join("  "));
        }
        text
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::runs::rows::SUMMARY_HEADER;

    #[test]
    fn a_seed_row_reports_the_first_generation_below_30_and_the_stuck_populations() {
        // Three populations over three generations; population 2 stays at 95.
        let text = format!(
            "{SUMMARY_HEADER}\n\
             0,0,40.0,60.0,60.0,80.0,40.0,1.0\n\
             0,1,50.0,60.0,60.0,80.0,50.0,1.0\n\
             0,2,95.0,99.0,99.0,120.0,95.0,1.0\n\
             1,0,20.0,50.0,50.0,80.0,20.0,1.0\n\
             1,1,60.0,60.0,60.0,80.0,50.0,1.0\n\
             1,2,97.0,99.0,99.0,120.0,95.0,1.0\n\
             2,0,20.0,50.0,50.0,80.0,20.0,1.0\n\
             2,1,45.0,60.0,60.0,80.0,45.0,1.0\n\
             2,2,96.0,99.0,99.0,120.0,95.0,1.0\n"
        );
        let history = FitnessHistory::parse(&text).unwrap();
        let row = SeedRow::of(7, &history);
        assert_eq!(row.best_fitness, 20.0);
        assert_eq!((row.best_generation, row.best_population), (1, 0));
        assert_eq!(row.first_generation_below, Some(1));
        assert_eq!(row.populations_above, 1);
        assert_eq!(
            (
                row.final_spread.q25,
                row.final_spread.median,
                row.final_spread.q75
            ),
            (32.5, 45.0, 70.0)
        );
        let csv = StudyTable { rows: vec![row] }.to_csv();
        assert_eq!(
            csv.lines().nth(1),
            Some("7,3,3,20.0,1,0,1,32.5,45.0,70.0,1")
        );
    }
}
