//! Full CMA-ES with active covariance update, formula for formula as the Python `cmaes`
//! library (v0.13) runs it with its defaults (docs/optimizer.md §2).

use nalgebra::{DMatrix, DVector, SymmetricEigen};
use serde::{Deserialize, Serialize};

use super::strategy::{chi_n, CmaOptions, EsCore, EsVariant, StrategyParameters, EPS};
use super::termination::StopReason;
use super::{OptimError, Optimizer, OptimizerState};

/// Estimated peak memory of one full CMA-ES on `dim` coordinates with `population_size`
/// candidates, in bytes: C, its eigenvectors B and the n x n temporaries of an update and a
/// decomposition (five n x n matrices), plus the vectors and the candidates. Saturates.
pub fn memory_estimate(dim: usize, population_size: usize) -> u64 {
    let n = dim as u64;
    n.saturating_mul(n)
        .saturating_mul(5 * 8)
        .saturating_add(super::sep_cma::memory_estimate(dim, population_size))
}

/// The constants of full CMA-ES for dimension `dim` and population `population_size`
/// (docs/optimizer.md §2.1, the positive weights summing to 1 and the negative ones scaled
/// by α⁻).
pub fn parameters(dim: usize, population_size: usize) -> Result<StrategyParameters, OptimError> {
    if dim < 1 {
        return Err(OptimError::DimensionTooSmall {
            optimizer: "cma",
            min: 1,
            found: dim,
        });
    }
    if population_size < 2 {
        return Err(OptimError::PopulationTooSmall {
            found: population_size,
        });
    }
    let n = dim as f64;
    let lambda = population_size as f64;
    let mu = population_size / 2;
    let raw: Vec<f64> = (0..population_size)
        .map(|i| ((lambda + 1.0) / 2.0).ln() - ((i + 1) as f64).ln())
        .collect();
    let effective = |w: &[f64]| {
        let sum: f64 = w.iter().sum();
        let sum_sq: f64 = w.iter().map(|v| v * v).sum();
        sum * sum / sum_sq
    };
    let mu_eff = effective(&raw[..mu]);
    let mu_eff_minus = effective(&raw[mu..]);

    let c1 = 2.0 / ((n + 1.3).powi(2) + mu_eff);
    let c_mu =
        (1.0 - c1 - 1e-8).min(2.0 * (mu_eff - 2.0 + 1.0 / mu_eff) / ((n + 2.0).powi(2) + mu_eff));
    let alpha_minus = (1.0 + c1 / c_mu)
        .min(1.0 + (2.0 * mu_eff_minus) / (mu_eff + 2.0))
        .min((1.0 - c1 - c_mu) / (n * c_mu));

    let positive_sum: f64 = raw.iter().filter(|&&w| w > 0.0).sum();
    let negative_sum: f64 = raw.iter().filter(|&&w| w < 0.0).map(|w| w.abs()).sum();
    // Same association as the reference: (1/Σ⁺)·w' and (α⁻/Σ⁻)·w'.
    let weights: Vec<f64> = raw
        .iter()
        .map(|&w| {
            if w >= 0.0 {
                1.0 / positive_sum * w
            } else {
                alpha_minus / negative_sum * w
            }
        })
        .collect();
    let sum_weights = weights.iter().sum();

    let c_sigma = (mu_eff + 2.0) / (n + mu_eff + 5.0);
    let d_sigma = 1.0 + 2.0 * (((mu_eff - 1.0) / (n + 1.0)).sqrt() - 1.0).max(0.0) + c_sigma;
    let c_c = (4.0 + mu_eff / n) / (n + 4.0 + 2.0 * mu_eff / n);
    Ok(StrategyParameters {
        dim,
        population_size,
        mu,
        weights,
        sum_weights,
        mu_eff,
        c1,
        c_mu,
        c_m: 1.0,
        c_sigma,
        d_sigma,
        c_c,
        chi_n: chi_n(dim),
    })
}

/// A cached eigendecomposition C = B·diag(D²)·Bᵀ, valid until the next `tell`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct Decomposition {
    /// Orthonormal eigenvectors, one per column, eigenvalues ascending.
    #[serde(with = "super::serde_f64::dmatrix")]
    b: DMatrix<f64>,
    /// Square roots of the eigenvalues (negative ones floored at 1e-8 first).
    #[serde(with = "super::serde_f64::dvector")]
    d: DVector<f64>,
}

/// Full CMA-ES. Build with [`Cma::new`], drive through [`Optimizer`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Cma {
    core: EsCore,
    /// The covariance C.
    #[serde(with = "super::serde_f64::dmatrix")]
    c: DMatrix<f64>,
    /// Part of the state: computing it also rebuilds C, so a restored instance must not
    /// recompute a decomposition the original had already made.
    decomposition: Option<Decomposition>,
}

impl Cma {
    /// A new instance at `mean` with step size `sigma`, owning a generator seeded with `seed`.
    /// Needs n ≥ 1, σ > 0, |mean_i| < 1e32 and, with bounds, the mean inside them.
    pub fn new(
        mean: &[f64],
        sigma: f64,
        seed: u64,
        options: CmaOptions,
    ) -> Result<Self, OptimError> {
        let variant = EsVariant {
            optimizer: "cma",
            min_dim: 1,
            parameters,
            memory: memory_estimate,
        };
        let core = EsCore::new(variant, mean, sigma, seed, options)?;
        let n = core.dim();
        Ok(Self {
            core,
            c: DMatrix::identity(n, n),
            decomposition: None,
        })
    }

    /// The learning rates and weights in use.
    pub fn parameters(&self) -> &StrategyParameters {
        &self.core.params
    }

    /// The mean m.
    pub fn mean(&self) -> &[f64] {
        self.core.mean.as_slice()
    }

    /// The step size σ.
    pub fn sigma(&self) -> f64 {
        self.core.sigma
    }

    /// Continues under a fresh random stream: the generator is replaced by a new one of the
    /// same mode seeded with `seed` (pruning's copies, docs/optimizer.md §8.3); the rest of
    /// the state is kept.
    pub fn reseed(&mut self, seed: u64) -> Result<(), OptimError> {
        self.core.rng = self.core.rng.reseeded(seed)?;
        Ok(())
    }

    /// The covariance C (as rebuilt by the last decomposition, if one is cached).
    pub fn covariance(&self) -> &DMatrix<f64> {
        &self.c
    }

    /// The evolution path of σ.
    pub fn p_sigma(&self) -> &[f64] {
        self.core.p_sigma.as_slice()
    }

    /// The evolution path of C.
    pub fn p_c(&self) -> &[f64] {
        self.core.p_c.as_slice()
    }

    /// The cached (B, D), computing it first if needed (docs/optimizer.md §2.2).
    fn decomposition(&mut self) -> &Decomposition {
        if self.decomposition.is_none() {
            self.decomposition = Some(self.decompose());
        }
        self.decomposition.as_ref().expect("just filled")
    }

    fn decompose(&mut self) -> Decomposition {
        let n = self.core.dim();
        if self.c == DMatrix::identity(n, n) {
            // What LAPACK gives for I; keeps first-generation samples exactly m + σz.
            return Decomposition {
                b: DMatrix::identity(n, n),
                d: DVector::from_element(n, 1.0),
            };
        }
        self.c = (&self.c + self.c.transpose()) / 2.0;
        let failed = || Decomposition {
            b: DMatrix::identity(n, n),
            d: DVector::from_element(n, f64::NAN),
        };
        if self.c.iter().any(|v| !v.is_finite()) {
            return failed();
        }
        let Some(eigen) = SymmetricEigen::try_new(self.c.clone(), f64::EPSILON, 100_000) else {
            return failed();
        };
        // nalgebra does not sort; the reference (LAPACK) returns eigenvalues ascending.
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&i, &j| eigen.eigenvalues[i].total_cmp(&eigen.eigenvalues[j]));
        let b = DMatrix::from_fn(n, n, |row, col| eigen.eigenvectors[(row, order[col])]);
        let d = DVector::from_fn(n, |i, _| {
            let e = eigen.eigenvalues[order[i]];
            if e < 0.0 {
                EPS.sqrt()
            } else {
                e.sqrt()
            }
        });
        // Later updates start from the rebuilt C, as in the reference.
        let d2 = DMatrix::from_diagonal(&d.map(|v| v * v));
        self.c = &b * d2 * b.transpose();
        Decomposition { b, d }
    }
}

impl Optimizer for Cma {
    fn dim(&self) -> usize {
        self.core.dim()
    }

    fn population_size(&self) -> usize {
        self.core.params.population_size
    }

    fn generation(&self) -> u64 {
        self.core.generation
    }

    /// x = m + σ·B·(D ⊙ z), resampled or clipped under bounds (docs/optimizer.md §2.3).
    fn ask(&mut self) -> Vec<f64> {
        self.decomposition();
        let Self {
            core,
            decomposition,
            ..
        } = self;
        let Decomposition { b, d } = decomposition.as_ref().expect("computed above");
        core.ask_with(|rng| b * d.component_mul(&EsCore::normals(rng, d.len())))
    }

    /// The update of docs/optimizer.md §2.4, in its order. NaN fitness ranks as +inf.
    fn tell(&mut self, solutions: &[(Vec<f64>, f64)]) -> Result<(), OptimError> {
        let ys = self.core.rank(solutions)?;
        self.decomposition();
        let Decomposition { b, d } = self.decomposition.take().expect("computed above");
        let c_inv_sqrt = &b * DMatrix::from_diagonal(&d.map(|v| 1.0 / v)) * b.transpose();

        let y_w = self.core.recombine(&ys);
        let h_sigma = self.core.cumulate(&y_w, &(&c_inv_sqrt * &y_w));

        let p = &self.core.params;
        let n = p.dim as f64;
        let mut rank_mu = DMatrix::zeros(p.dim, p.dim);
        for (y, &w) in ys.iter().zip(&p.weights) {
            // Active weights: the negative ones are rescaled by the Mahalanobis norm.
            let w_active = if w >= 0.0 {
                w
            } else {
                let norm = (&c_inv_sqrt * y).norm();
                w * (n / (norm * norm + EPS))
            };
            rank_mu += (y * y.transpose()) * w_active;
        }
        let rank_one = &self.core.p_c * self.core.p_c.transpose();
        let decay = self.core.covariance_decay(h_sigma);
        self.c = &self.c * decay + rank_one * p.c1 + rank_mu * p.c_mu;
        Ok(())
    }

    /// The criteria of docs/optimizer.md §4, after refreshing the decomposition.
    fn stop_reason(&mut self) -> Option<StopReason> {
        self.decomposition();
        let Self {
            core,
            c,
            decomposition,
        } = &*self;
        let Decomposition { b, d } = decomposition.as_ref().expect("computed above");
        let diagonal: Vec<f64> = c.diagonal().iter().copied().collect();
        core.stop_reason(&diagonal, d.as_slice(), &|k, i| b[(k, i)])
    }

    fn state(&self) -> OptimizerState {
        OptimizerState::Cma(self.clone())
    }
}

impl Cma {
    /// Checks a deserialized instance's shapes (see [`OptimizerState::into_optimizer`]).
    pub(crate) fn validate(&self) -> Result<(), OptimError> {
        self.core.validate()?;
        let n = self.core.dim();
        let square = |m: &DMatrix<f64>| m.nrows() == n && m.ncols() == n;
        let decomposition_ok = self
            .decomposition
            .as_ref()
            .is_none_or(|dec| square(&dec.b) && dec.d.len() == n);
        if !square(&self.c)
            || !decomposition_ok
            || self.core.params.weights.len() != self.core.params.population_size
        {
            return Err(OptimError::InvalidState {
                what: format!(
                    "cma covariance, decomposition or weights do not match dimension {n}"
                ),
            });
        }
        Ok(())
    }
}
