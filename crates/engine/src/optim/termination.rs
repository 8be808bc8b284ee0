//! Termination criteria shared by both CMA-ES variants (docs/optimizer.md §4).

use std::fmt;

use serde::{Deserialize, Serialize};

/// Range of recent best/worst fitness values below which TolFun fires.
const TOLFUN: f64 = 1e-12;
/// Absolute limit on σ·max(D) (TolXUp).
const TOLXUP: f64 = 1e4;
/// Limit on max(D)/min(D) (ConditionCov).
const TOL_CONDITION_COV: f64 = 1e14;
/// TolX is this fraction of the initial σ.
pub(crate) const TOLX_FACTOR: f64 = 1e-12;

/// Why `should_stop` fired: the first criterion of docs/optimizer.md §4 that holds, in its
/// order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// Not in the Python library: σ, the mean or the decomposition became non-finite (or
    /// the eigensolver failed), so no further sample would mean anything.
    NumericalFailure,
    TolFun,
    TolX,
    TolXUp,
    NoEffectCoord,
    NoEffectAxis,
    ConditionCov,
}

impl fmt::Display for StopReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            StopReason::NumericalFailure => "numerical failure",
            StopReason::TolFun => "TolFun",
            StopReason::TolX => "TolX",
            StopReason::TolXUp => "TolXUp",
            StopReason::NoEffectCoord => "NoEffectCoord",
            StopReason::NoEffectAxis => "NoEffectAxis",
            StopReason::ConditionCov => "ConditionCov",
        })
    }
}

/// The TolFun history: best and worst fitness of the last T generations.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct FunHistory {
    /// T = 10 + ⌈30n/λ⌉.
    term: usize,
    /// 2T slots; slot 2(g mod T) holds the best, the next one the worst.
    #[serde(with = "super::serde_f64::vec")]
    values: Vec<f64>,
}

impl FunHistory {
    pub(crate) fn new(dim: usize, population_size: usize) -> Self {
        let term = 10 + (30 * dim).div_ceil(population_size);
        // The reference starts from uninitialised memory; every slot is written before
        // TolFun can read it (it needs g > T), so the start value does not matter.
        Self {
            term,
            values: vec![0.0; 2 * term],
        }
    }

    pub(crate) fn record(&mut self, generation: u64, best: f64, worst: f64) {
        let slot = 2 * (generation % self.term as u64) as usize;
        self.values[slot] = best;
        self.values[slot + 1] = worst;
    }

    fn range_below_tolfun(&self, generation: u64) -> bool {
        if generation <= self.term as u64 {
            return false;
        }
        let max = self
            .values
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max);
        let min = self.values.iter().copied().fold(f64::INFINITY, f64::min);
        max - min < TOLFUN
    }

    pub(crate) fn is_valid(&self) -> bool {
        self.term > 0 && self.values.len() == 2 * self.term
    }
}

/// What the criteria look at, borrowed from either variant after its decomposition is fresh.
pub(crate) struct Snapshot<'a> {
    pub generation: u64,
    pub funhist: &'a FunHistory,
    pub sigma: f64,
    pub tolx: f64,
    pub mean: &'a [f64],
    /// The diagonal of C (variances).
    pub cov_diagonal: &'a [f64],
    pub p_c: &'a [f64],
    /// Square roots of the eigenvalues.
    pub d: &'a [f64],
    /// Coordinate k of the principal axis i = g mod n (B[k, i], or 1 for `sep_cma`).
    pub axis: &'a dyn Fn(usize, usize) -> f64,
}

/// The first criterion of docs/optimizer.md §4 that holds, if any.
pub(crate) fn check(s: &Snapshot<'_>) -> Option<StopReason> {
    let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
    if !s.sigma.is_finite() || !finite(s.mean) || !finite(s.d) || !finite(s.cov_diagonal) {
        return Some(StopReason::NumericalFailure);
    }
    if s.funhist.range_below_tolfun(s.generation) {
        return Some(StopReason::TolFun);
    }
    // The reference compares the variance σ·C_ii (not √C_ii) and the signed p_c.
    if s.cov_diagonal.iter().all(|&c| s.sigma * c < s.tolx)
        && s.p_c.iter().all(|&p| s.sigma * p < s.tolx)
    {
        return Some(StopReason::TolX);
    }
    let d_max = s.d.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let d_min = s.d.iter().copied().fold(f64::INFINITY, f64::min);
    if s.sigma * d_max > TOLXUP {
        return Some(StopReason::TolXUp);
    }
    if s.mean
        .iter()
        .zip(s.cov_diagonal)
        .any(|(&m, &c)| m == m + 0.2 * s.sigma * c.sqrt())
    {
        return Some(StopReason::NoEffectCoord);
    }
    let n = s.mean.len();
    let i = (s.generation % n as u64) as usize;
    let step = 0.1 * s.sigma * s.d[i];
    if s.mean
        .iter()
        .enumerate()
        .all(|(k, &m)| m == m + step * (s.axis)(k, i))
    {
        return Some(StopReason::NoEffectAxis);
    }
    if d_max / d_min > TOL_CONDITION_COV {
        return Some(StopReason::ConditionCov);
    }
    None
}
