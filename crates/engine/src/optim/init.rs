//! Initialisers: where a run's starting points come from (IPOP restart means,
//! docs/optimizer.md §6; RMHC genomes and its `resample` mutation, docs/optimizer.md §7).

use serde::{Deserialize, Serialize};

use super::rng::OptimRng;
use super::OptimError;

/// A per-coordinate distribution of starting values.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Initializer {
    /// Always the same point (the protocol's rosenbrock start at 0).
    Constant {
        #[serde(with = "super::serde_f64::vec")]
        values: Vec<f64>,
    },
    /// Uniform in [lower_i, upper_i) per coordinate (the published RMHC used [0, 1)).
    Uniform {
        #[serde(with = "super::serde_f64::vec")]
        lower: Vec<f64>,
        #[serde(with = "super::serde_f64::vec")]
        upper: Vec<f64>,
    },
    /// N(mean_i, sigma²) per coordinate (an SNN genome around the optimizer's m₀, σ₀).
    Gaussian {
        #[serde(with = "super::serde_f64::vec")]
        mean: Vec<f64>,
        sigma: f64,
    },
}

impl Initializer {
    /// Uniform in [low, high)ⁿ.
    pub fn uniform_box(dim: usize, low: f64, high: f64) -> Self {
        Initializer::Uniform {
            lower: vec![low; dim],
            upper: vec![high; dim],
        }
    }

    /// Number of coordinates.
    pub fn dim(&self) -> usize {
        match self {
            Initializer::Constant { values } => values.len(),
            Initializer::Uniform { lower, .. } => lower.len(),
            Initializer::Gaussian { mean, .. } => mean.len(),
        }
    }

    /// Checks lengths and finiteness.
    pub fn validate(&self) -> Result<(), OptimError> {
        let bad = |what: String| Err(OptimError::InvalidConfig { what });
        match self {
            Initializer::Constant { values } if values.iter().any(|v| !v.is_finite()) => {
                bad("constant initialiser has a non-finite value".into())
            }
            Initializer::Uniform { lower, upper } if lower.len() != upper.len() => bad(format!(
                "uniform initialiser has {} lower and {} upper bounds",
                lower.len(),
                upper.len()
            )),
            Initializer::Uniform { lower, upper }
                if lower
                    .iter()
                    .zip(upper)
                    .any(|(lo, hi)| !(lo.is_finite() && hi.is_finite() && lo <= hi)) =>
            {
                bad("uniform initialiser needs finite lower <= upper".into())
            }
            Initializer::Gaussian { mean, sigma }
                if !(sigma.is_finite() && *sigma >= 0.0) || mean.iter().any(|v| !v.is_finite()) =>
            {
                bad(format!(
                    "gaussian initialiser needs finite mean and sigma >= 0, found sigma {}",
                    crate::numeric::Readable(*sigma)
                ))
            }
            _ => Ok(()),
        }
    }

    /// A fresh value for coordinate `index`.
    pub fn draw_coordinate(&self, index: usize, rng: &mut OptimRng) -> f64 {
        match self {
            Initializer::Constant { values } => values[index],
            Initializer::Uniform { lower, upper } => rng.uniform(lower[index], upper[index]),
            Initializer::Gaussian { mean, sigma } => mean[index] + sigma * rng.standard_normal(),
        }
    }

    /// A fresh point, coordinates drawn in order.
    pub fn draw(&self, rng: &mut OptimRng) -> Vec<f64> {
        (0..self.dim())
            .map(|i| self.draw_coordinate(i, rng))
            .collect()
    }
}
