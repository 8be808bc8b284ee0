//! What the two CMA-ES variants share: options, learning rates, and the parts of the
//! state and of `tell` that do not depend on the shape of the covariance
//! (docs/optimizer.md §2, §3).

use nalgebra::DVector;
use serde::{Deserialize, Serialize};

use super::bounds::Bounds;
use super::rng::{OptimRng, RngMode};
use super::termination::{self, FunHistory, Snapshot, StopReason, TOLX_FACTOR};
use super::OptimError;
use crate::limits::{MAX_GENE_SCALE, MAX_OPTIMIZER_MEMORY};

/// Means and told solutions must stay below this in absolute value.
pub(crate) const MEAN_MAX: f64 = 1e32;
/// σ is capped here after every update.
const SIGMA_MAX: f64 = 1e32;
/// Floor for negative eigenvalues and the guard in the active-weight denominator.
pub(crate) const EPS: f64 = 1e-8;

/// Construction options of `cma` and `sep_cma`, with the Python library's defaults.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CmaOptions {
    /// Box constraints; `None` samples unconstrained.
    pub bounds: Option<Bounds>,
    /// Infeasible samples drawn before the next one is clipped (default 100).
    pub n_max_resampling: usize,
    /// λ; `None` uses 4 + ⌊3 ln n⌋.
    pub population_size: Option<usize>,
    /// The generator the instance owns.
    pub rng: RngMode,
}

impl Default for CmaOptions {
    fn default() -> Self {
        Self {
            bounds: None,
            n_max_resampling: 100,
            population_size: None,
            rng: RngMode::default(),
        }
    }
}

/// The default population size 4 + ⌊3 ln n⌋.
pub fn default_population_size(dim: usize) -> usize {
    4 + (3.0 * (dim as f64).ln()).floor() as usize
}

/// χₙ = E‖N(0, I)‖ by the usual series.
pub(crate) fn chi_n(dim: usize) -> f64 {
    let n = dim as f64;
    n.sqrt() * (1.0 - (1.0 / (4.0 * n)) + 1.0 / (21.0 * (n * n)))
}

/// The constants of one (variant, n, λ) (tables of docs/optimizer.md §2.1 and §3.1).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StrategyParameters {
    pub dim: usize,
    pub population_size: usize,
    /// μ = ⌊λ/2⌋.
    pub mu: usize,
    /// Recombination weights by rank: λ of them for `cma` (the negative ones are the active
    /// weights), μ for `sep_cma`.
    pub weights: Vec<f64>,
    /// Σ of all `weights`.
    pub sum_weights: f64,
    pub mu_eff: f64,
    pub c1: f64,
    pub c_mu: f64,
    pub c_m: f64,
    pub c_sigma: f64,
    pub d_sigma: f64,
    pub c_c: f64,
    pub chi_n: f64,
}

/// The state both variants carry besides the covariance.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct EsCore {
    pub params: StrategyParameters,
    #[serde(with = "super::serde_f64::dvector")]
    pub mean: DVector<f64>,
    #[serde(with = "super::serde_f64::scalar")]
    pub sigma: f64,
    #[serde(with = "super::serde_f64::dvector")]
    pub p_sigma: DVector<f64>,
    #[serde(with = "super::serde_f64::dvector")]
    pub p_c: DVector<f64>,
    /// Number of completed `tell`s.
    pub generation: u64,
    pub funhist: FunHistory,
    /// 1e-12·σ₀.
    pub tolx: f64,
    pub bounds: Option<Bounds>,
    pub n_max_resampling: usize,
    pub rng: OptimRng,
}

/// What distinguishes one evolution strategy built on [`EsCore`] from another.
pub(crate) struct EsVariant {
    /// Its name in errors.
    pub optimizer: &'static str,
    /// The fewest coordinates it works on.
    pub min_dim: usize,
    /// Its constants for `n` coordinates and `λ` candidates.
    pub parameters: fn(usize, usize) -> Result<StrategyParameters, OptimError>,
    /// Its estimated peak memory in bytes for `n` coordinates and `λ` candidates.
    pub memory: fn(usize, usize) -> u64,
}

impl EsCore {
    /// Validates the start point (docs/optimizer.md §1) and builds the state with
    /// `variant.parameters(n, λ)`.
    pub(crate) fn new(
        variant: EsVariant,
        mean: &[f64],
        sigma: f64,
        seed: u64,
        options: CmaOptions,
    ) -> Result<Self, OptimError> {
        let EsVariant {
            optimizer,
            min_dim,
            parameters,
            memory,
        } = variant;
        let dim = mean.len();
        if dim < min_dim {
            return Err(OptimError::DimensionTooSmall {
                optimizer,
                min: min_dim,
                found: dim,
            });
        }
        if !(sigma > 0.0 && sigma <= MAX_GENE_SCALE) {
            return Err(OptimError::InvalidSigma { sigma });
        }
        if let Some((index, &value)) = mean.iter().enumerate().find(|(_, v)| !below_mean_max(**v)) {
            return Err(OptimError::MeanOutOfRange { index, value });
        }
        if let Some(bounds) = &options.bounds {
            bounds.check_mean(mean)?;
        }
        let population_size = options
            .population_size
            .unwrap_or_else(|| default_population_size(dim));
        // Before anything of that size is allocated.
        let bytes = memory(dim, population_size);
        if bytes > MAX_OPTIMIZER_MEMORY {
            return Err(OptimError::TooLarge {
                optimizer,
                dim,
                population_size,
                bytes,
            });
        }
        let params = parameters(dim, population_size)?;
        Ok(Self {
            params,
            mean: DVector::from_column_slice(mean),
            sigma,
            p_sigma: DVector::zeros(dim),
            p_c: DVector::zeros(dim),
            generation: 0,
            funhist: FunHistory::new(dim, population_size),
            tolx: TOLX_FACTOR * sigma,
            bounds: options.bounds,
            n_max_resampling: options.n_max_resampling,
            rng: OptimRng::new(options.rng, seed)?,
        })
    }

    pub(crate) fn dim(&self) -> usize {
        self.params.dim
    }

    /// One candidate x = m + σy with y from `direction` (~N(0, C)); with bounds, the first
    /// feasible of `n_max_resampling` samples, else one more sample clipped
    /// (docs/optimizer.md §2.3).
    pub(crate) fn ask_with(
        &mut self,
        mut direction: impl FnMut(&mut OptimRng) -> DVector<f64>,
    ) -> Vec<f64> {
        let Self {
            mean,
            sigma,
            rng,
            bounds,
            n_max_resampling,
            ..
        } = self;
        let mut sample = || -> Vec<f64> { (&*mean + direction(rng) * *sigma).as_slice().to_vec() };
        let Some(bounds) = bounds.as_ref() else {
            return sample();
        };
        for _ in 0..*n_max_resampling {
            let x = sample();
            if bounds.contains(&x) {
                return x;
            }
        }
        let mut x = sample();
        bounds.clip(&mut x);
        x
    }

    /// Standard normals z, one per coordinate, in draw order.
    pub(crate) fn normals(rng: &mut OptimRng, dim: usize) -> DVector<f64> {
        DVector::from_fn(dim, |_, _| rng.standard_normal())
    }

    /// `tell` steps 1, 2 and 4: checks the pairs, counts the generation, ranks them (stable,
    /// NaN as +inf), records TolFun's history, and returns yᵢ = (xᵢ − m)/σ by rank.
    pub(crate) fn rank(
        &mut self,
        solutions: &[(Vec<f64>, f64)],
    ) -> Result<Vec<DVector<f64>>, OptimError> {
        let dim = self.dim();
        let expected = self.params.population_size;
        if solutions.len() != expected {
            return Err(OptimError::WrongSolutionCount {
                expected,
                found: solutions.len(),
            });
        }
        for (index, (x, _)) in solutions.iter().enumerate() {
            if x.len() != dim {
                return Err(OptimError::SolutionDimension {
                    index,
                    expected: dim,
                    found: x.len(),
                });
            }
            if let Some((coordinate, &value)) =
                x.iter().enumerate().find(|(_, v)| !below_mean_max(**v))
            {
                return Err(OptimError::SolutionOutOfRange {
                    index,
                    coordinate,
                    value,
                });
            }
        }
        let mut ranked: Vec<(&[f64], f64)> = solutions
            .iter()
            .map(|(x, f)| (x.as_slice(), nan_as_infinity(*f)))
            .collect();
        // Stable: ties keep ask order, as Python's list.sort does.
        ranked.sort_by(|a, b| a.1.partial_cmp(&b.1).expect("NaN was mapped to +inf"));
        self.generation += 1;
        self.funhist
            .record(self.generation, ranked[0].1, ranked[ranked.len() - 1].1);
        Ok(ranked
            .iter()
            .map(|(x, _)| (DVector::from_column_slice(x) - &self.mean) / self.sigma)
            .collect())
    }

    /// `tell` step 5: y_w over the μ best and the mean update; returns y_w.
    pub(crate) fn recombine(&mut self, ranked_y: &[DVector<f64>]) -> DVector<f64> {
        let mut y_w = DVector::zeros(self.dim());
        for (y, &w) in ranked_y
            .iter()
            .zip(&self.params.weights)
            .take(self.params.mu)
        {
            y_w += y * w;
        }
        self.mean += &y_w * (self.params.c_m * self.sigma);
        y_w
    }

    /// `tell` steps 6–9 given y_w and its whitened form (C^{-1/2} y_w, or y_w / D):
    /// σ-path, step size, h_σ and c-path. Returns h_σ.
    pub(crate) fn cumulate(&mut self, y_w: &DVector<f64>, whitened_y_w: &DVector<f64>) -> f64 {
        let p = &self.params;
        let c_sigma = p.c_sigma;
        self.p_sigma = &self.p_sigma * (1.0 - c_sigma)
            + whitened_y_w * (c_sigma * (2.0 - c_sigma) * p.mu_eff).sqrt();
        let norm_p_sigma = self.p_sigma.norm();
        self.sigma *= ((c_sigma / p.d_sigma) * (norm_p_sigma / p.chi_n - 1.0)).exp();
        self.sigma = self.sigma.min(SIGMA_MAX);

        // g was already incremented, so the exponent is 4 at the first tell.
        let exponent = 2.0 * (self.generation + 1) as f64;
        let left = norm_p_sigma / (1.0 - (1.0 - c_sigma).powf(exponent)).sqrt();
        let right = (1.4 + 2.0 / (p.dim as f64 + 1.0)) * p.chi_n;
        let h_sigma = if left < right { 1.0 } else { 0.0 };

        let c_c = p.c_c;
        self.p_c =
            &self.p_c * (1.0 - c_c) + y_w * (h_sigma * (c_c * (2.0 - c_c) * p.mu_eff).sqrt());
        h_sigma
    }

    /// `tell` steps 11–12: the factor 1 + c₁δ(h_σ) − c₁ − c_μ Σw that multiplies the old C.
    pub(crate) fn covariance_decay(&self, h_sigma: f64) -> f64 {
        let p = &self.params;
        let delta = (1.0 - h_sigma) * p.c_c * (2.0 - p.c_c);
        1.0 + p.c1 * delta - p.c1 - p.c_mu * p.sum_weights
    }

    /// The criteria of docs/optimizer.md §4 given the variant's view of C: its diagonal, D,
    /// and coordinate k of principal axis i as `axis(k, i)`.
    pub(crate) fn stop_reason(
        &self,
        cov_diagonal: &[f64],
        d: &[f64],
        axis: &dyn Fn(usize, usize) -> f64,
    ) -> Option<StopReason> {
        termination::check(&Snapshot {
            generation: self.generation,
            funhist: &self.funhist,
            sigma: self.sigma,
            tolx: self.tolx,
            mean: self.mean.as_slice(),
            cov_diagonal,
            p_c: self.p_c.as_slice(),
            d,
            axis,
        })
    }

    /// Checks that a deserialized core is consistent with its own dimension.
    pub(crate) fn validate(&self) -> Result<(), OptimError> {
        let n = self.dim();
        let p = &self.params;
        let bad = |what: String| Err(OptimError::InvalidState { what });
        if n == 0 || p.population_size < 2 || p.mu != p.population_size / 2 {
            return bad(format!(
                "dimension {n}, population size {}, mu {}",
                p.population_size, p.mu
            ));
        }
        for (name, len) in [
            ("mean", self.mean.len()),
            ("p_sigma", self.p_sigma.len()),
            ("p_c", self.p_c.len()),
        ] {
            if len != n {
                return bad(format!("{name} has {len} entries, dimension is {n}"));
            }
        }
        if p.weights.len() < p.mu {
            return bad(format!("{} weights for mu = {}", p.weights.len(), p.mu));
        }
        if !self.funhist.is_valid() {
            return bad("TolFun history has the wrong length".into());
        }
        if let Some(bounds) = &self.bounds {
            if bounds.dim() != n {
                return bad(format!(
                    "bounds have {} coordinates, dimension is {n}",
                    bounds.dim()
                ));
            }
        }
        self.rng.validate()
    }
}

/// |v| < 1e32, false for NaN.
fn below_mean_max(v: f64) -> bool {
    v.abs() < MEAN_MAX
}

/// The library does not define NaN fitness; we rank it as +inf (worst).
pub(crate) fn nan_as_infinity(f: f64) -> f64 {
    if f.is_nan() {
        f64::INFINITY
    } else {
        f
    }
}
