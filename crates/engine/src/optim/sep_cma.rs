//! Separable CMA-ES: a diagonal covariance with its own learning rates, as the Python
//! `cmaes` library's `SepCMA` (v0.13) runs it (docs/optimizer.md §3).

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use super::strategy::{chi_n, CmaOptions, EsCore, EsVariant, StrategyParameters, EPS};
use super::termination::StopReason;
use super::{OptimError, Optimizer, OptimizerState};

/// Estimated peak memory of one separable CMA-ES on `dim` coordinates with
/// `population_size` candidates, in bytes: its vectors (mean, paths, diagonal, steps) and
/// the candidates with their ranked copies. Saturates.
pub fn memory_estimate(dim: usize, population_size: usize) -> u64 {
    let (n, lambda) = (dim as u64, population_size as u64);
    lambda
        .saturating_mul(2)
        .saturating_add(8)
        .saturating_mul(n)
        .saturating_add(lambda.saturating_mul(2))
        .saturating_mul(8)
}

/// The constants of separable CMA-ES (docs/optimizer.md §3.1): μ positive weights only, and
/// a rank-μ rate scaled up by (n + 2)/3 because a diagonal has only n entries to learn.
pub fn parameters(dim: usize, population_size: usize) -> Result<StrategyParameters, OptimError> {
    if dim < 2 {
        return Err(OptimError::DimensionTooSmall {
            optimizer: "sep_cma",
            min: 2,
            found: dim,
        });
    }
    if population_size < 2 {
        return Err(OptimError::PopulationTooSmall {
            found: population_size,
        });
    }
    let n = dim as f64;
    let mu = population_size / 2;
    let raw: Vec<f64> = (0..mu)
        .map(|i| ((mu + 1) as f64).ln() - ((i + 1) as f64).ln())
        .collect();
    let raw_sum: f64 = raw.iter().sum();
    let weights: Vec<f64> = raw.iter().map(|w| w / raw_sum).collect();
    let mu_eff = 1.0 / weights.iter().map(|w| w * w).sum::<f64>();

    let c1 = 2.0 / ((n + 1.3).powi(2) + mu_eff);
    let c_mu_full = 2.0 / mu_eff / (n + 2f64.sqrt()).powi(2)
        + (1.0 - 1.0 / mu_eff) * (1f64).min((2.0 * mu_eff - 1.0) / ((n + 2.0).powi(2) + mu_eff));
    let c_mu = (n + 2.0) / 3.0 * c_mu_full;
    let c_sigma = (mu_eff + 2.0) / (n + mu_eff + 3.0);
    let d_sigma = 1.0 + 2.0 * (((mu_eff - 1.0) / (n + 1.0)).sqrt() - 1.0).max(0.0) + c_sigma;
    let sum_weights = weights.iter().sum();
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
        c_c: 4.0 / (n + 4.0),
        chi_n: chi_n(dim),
    })
}

/// Separable CMA-ES. Build with [`SepCma::new`], drive through [`Optimizer`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SepCma {
    core: EsCore,
    /// The diagonal of C; the off-diagonal entries are zero by construction.
    #[serde(with = "super::serde_f64::dvector")]
    c: DVector<f64>,
    /// D = √c, cached until the next `tell`.
    d: Option<CachedD>,
}

/// A serializable wrapper for the cached D.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct CachedD(#[serde(with = "super::serde_f64::dvector")] DVector<f64>);

impl SepCma {
    /// A new instance at `mean` with step size `sigma`, owning a generator seeded with `seed`.
    /// Needs n ≥ 2, σ > 0, |mean_i| < 1e32 and, with bounds, the mean inside them.
    pub fn new(
        mean: &[f64],
        sigma: f64,
        seed: u64,
        options: CmaOptions,
    ) -> Result<Self, OptimError> {
        let variant = EsVariant {
            optimizer: "sep_cma",
            min_dim: 2,
            parameters,
            memory: memory_estimate,
        };
        let core = EsCore::new(variant, mean, sigma, seed, options)?;
        let n = core.dim();
        Ok(Self {
            core,
            c: DVector::from_element(n, 1.0),
            d: None,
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

    /// The diagonal of C.
    pub fn covariance_diagonal(&self) -> &[f64] {
        self.c.as_slice()
    }

    /// C as a full matrix (diagonal), for comparison with [`super::Cma::covariance`].
    pub fn covariance(&self) -> DMatrix<f64> {
        DMatrix::from_diagonal(&self.c)
    }

    /// The evolution path of σ.
    pub fn p_sigma(&self) -> &[f64] {
        self.core.p_sigma.as_slice()
    }

    /// The evolution path of C.
    pub fn p_c(&self) -> &[f64] {
        self.core.p_c.as_slice()
    }

    fn d(&mut self) -> &DVector<f64> {
        if self.d.is_none() {
            self.d = Some(CachedD(
                self.c.map(|c| if c < 0.0 { EPS } else { c }.sqrt()),
            ));
        }
        &self.d.as_ref().expect("just filled").0
    }

    pub(crate) fn validate(&self) -> Result<(), OptimError> {
        self.core.validate()?;
        let n = self.core.dim();
        let d_ok = self.d.as_ref().is_none_or(|d| d.0.len() == n);
        if n < 2
            || self.c.len() != n
            || !d_ok
            || self.core.params.weights.len() != self.core.params.mu
        {
            return Err(OptimError::InvalidState {
                what: format!("sep_cma covariance, D or weights do not match dimension {n}"),
            });
        }
        Ok(())
    }
}

impl Optimizer for SepCma {
    fn dim(&self) -> usize {
        self.core.dim()
    }

    fn population_size(&self) -> usize {
        self.core.params.population_size
    }

    fn generation(&self) -> u64 {
        self.core.generation
    }

    /// x = m + σ·(D ⊙ z), resampled or clipped under bounds (docs/optimizer.md §3.2).
    fn ask(&mut self) -> Vec<f64> {
        self.d();
        let Self { core, d, .. } = self;
        let d = &d.as_ref().expect("computed above").0;
        core.ask_with(|rng| d.component_mul(&EsCore::normals(rng, d.len())))
    }

    /// docs/optimizer.md §2.4 steps 1–5 and 7–9 with the separable σ-path and diagonal
    /// update (docs/optimizer.md §3.2).
    fn tell(&mut self, solutions: &[(Vec<f64>, f64)]) -> Result<(), OptimError> {
        let ys = self.core.rank(solutions)?;
        self.d();
        let d = self.d.take().expect("computed above").0;

        let y_w = self.core.recombine(&ys);
        let h_sigma = self.core.cumulate(&y_w, &y_w.component_div(&d));

        let p = &self.core.params;
        let mut rank_mu = DVector::zeros(p.dim);
        for (y, &w) in ys.iter().zip(&p.weights) {
            rank_mu += y.component_mul(y) * w;
        }
        let rank_one = self.core.p_c.component_mul(&self.core.p_c);
        let decay = self.core.covariance_decay(h_sigma);
        self.c = &self.c * decay + rank_one * p.c1 + rank_mu * p.c_mu;
        Ok(())
    }

    /// The criteria of docs/optimizer.md §4; the principal axes are the coordinate axes,
    /// scaled by D_i.
    fn stop_reason(&mut self) -> Option<StopReason> {
        self.d();
        let d = &self.d.as_ref().expect("computed above").0;
        self.core
            .stop_reason(self.c.as_slice(), d.as_slice(), &|_, _| 1.0)
    }

    fn state(&self) -> OptimizerState {
        OptimizerState::SepCma(self.clone())
    }
}
