//! Box constraints for the CMA-ES variants (docs/optimizer.md §2.3).

use serde::{Deserialize, Serialize};

use super::OptimError;

/// Inclusive per-coordinate bounds `lower_i <= x_i <= upper_i` (the Python library takes
/// them as an n × 2 array).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Bounds {
    #[serde(with = "super::serde_f64::vec")]
    lower: Vec<f64>,
    #[serde(with = "super::serde_f64::vec")]
    upper: Vec<f64>,
}

impl Bounds {
    /// Bounds from the two columns; they must have equal length, no NaN, and lower <= upper.
    pub fn new(lower: Vec<f64>, upper: Vec<f64>) -> Result<Self, OptimError> {
        if lower.len() != upper.len() {
            return Err(OptimError::BoundsDimension {
                expected: lower.len(),
                found: upper.len(),
            });
        }
        for (index, (&lo, &hi)) in lower.iter().zip(&upper).enumerate() {
            if lo.is_nan() || hi.is_nan() || lo > hi {
                return Err(OptimError::InvalidBounds {
                    index,
                    lower: lo,
                    upper: hi,
                });
            }
        }
        Ok(Self { lower, upper })
    }

    /// Bounds from rows `[lower, upper]`, the layout the Python library takes.
    pub fn from_rows(rows: &[[f64; 2]]) -> Result<Self, OptimError> {
        Self::new(
            rows.iter().map(|r| r[0]).collect(),
            rows.iter().map(|r| r[1]).collect(),
        )
    }

    /// The same interval for every one of `dim` coordinates.
    pub fn uniform(dim: usize, lower: f64, upper: f64) -> Result<Self, OptimError> {
        Self::new(vec![lower; dim], vec![upper; dim])
    }

    /// Number of coordinates.
    pub fn dim(&self) -> usize {
        self.lower.len()
    }

    /// Lower bounds.
    pub fn lower(&self) -> &[f64] {
        &self.lower
    }

    /// Upper bounds.
    pub fn upper(&self) -> &[f64] {
        &self.upper
    }

    /// Whether every coordinate lies within its bounds (inclusive).
    pub fn contains(&self, x: &[f64]) -> bool {
        x.iter()
            .zip(self.lower.iter().zip(&self.upper))
            .all(|(&v, (&lo, &hi))| v >= lo && v <= hi)
    }

    /// Clips every coordinate to its bounds, lower first, as the reference does.
    pub fn clip(&self, x: &mut [f64]) {
        for (v, (&lo, &hi)) in x.iter_mut().zip(self.lower.iter().zip(&self.upper)) {
            if *v < lo {
                *v = lo;
            }
            if *v > hi {
                *v = hi;
            }
        }
    }

    /// Checks that `mean` has the bounds' dimension and lies within them.
    pub(crate) fn check_mean(&self, mean: &[f64]) -> Result<(), OptimError> {
        if self.dim() != mean.len() {
            return Err(OptimError::BoundsDimension {
                expected: mean.len(),
                found: self.dim(),
            });
        }
        for (index, (&value, (&lower, &upper))) in mean
            .iter()
            .zip(self.lower.iter().zip(&self.upper))
            .enumerate()
        {
            if !(value >= lower && value <= upper) {
                return Err(OptimError::MeanOutsideBounds {
                    index,
                    value,
                    lower,
                    upper,
                });
            }
        }
        Ok(())
    }
}
