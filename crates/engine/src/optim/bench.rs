//! The acceptance protocol of docs/optimizer.md §9 as a library function: run a CMA-ES
//! variant on a test function for a set of seeds, count evaluations to a target, and
//! summarise.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::functions::TestFunction;
use super::init::Initializer;
use super::ipop::{Ipop, IpopConfig};
use super::rng::RngMode;
use super::strategy::CmaOptions;
use super::termination::StopReason;
use super::{EsKind, OptimError, Optimizer};

/// One benchmark: which function, optimizer, seeds and budget.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BenchConfig {
    pub function: TestFunction,
    pub dim: usize,
    /// λ (of the first instance, with IPOP); `None` is the default 4 + ⌊3 ln n⌋.
    pub population_size: Option<usize>,
    pub sigma: f64,
    pub optimizer: EsKind,
    /// Restart with doubled λ on `should_stop` (docs/optimizer.md §6) instead of ending the
    /// run.
    pub ipop: bool,
    pub seeds: Vec<u64>,
    /// Evaluations per seed, counted one by one in ask order.
    pub budget: u64,
    /// A run succeeds at its first evaluation with f < target.
    pub target: f64,
    pub rng: RngMode,
}

impl BenchConfig {
    /// One row of the docs/optimizer.md §9 table: full CMA-ES, n = 10, σ₀ = 1, no bounds,
    /// seeds 1..=11, 100,000 evaluations, target 1e-8.
    pub fn acceptance(function: TestFunction, population_size: Option<usize>) -> Self {
        Self {
            function,
            dim: 10,
            population_size,
            sigma: 1.0,
            optimizer: EsKind::Cma,
            ipop: false,
            seeds: (1..=11).collect(),
            budget: 100_000,
            target: 1e-8,
            rng: RngMode::default(),
        }
    }

    /// The protocol's start: rosenbrock from 0, the others uniform in [−3, 3]ⁿ.
    pub fn initializer(&self) -> Initializer {
        match self.function {
            TestFunction::Rosenbrock => Initializer::Constant {
                values: vec![0.0; self.dim],
            },
            _ => Initializer::uniform_box(self.dim, -3.0, 3.0),
        }
    }

    fn ipop_config(&self) -> IpopConfig {
        IpopConfig {
            kind: self.optimizer,
            sigma0: self.sigma,
            options: CmaOptions {
                population_size: self.population_size,
                rng: self.rng,
                ..CmaOptions::default()
            },
            initializer: self.initializer(),
        }
    }

    fn validate(&self) -> Result<(), OptimError> {
        let bad = |what: &str| Err(OptimError::InvalidConfig { what: what.into() });
        if self.seeds.is_empty() {
            return bad("at least one seed is needed");
        }
        if self.budget == 0 {
            return bad("the evaluation budget must be at least 1");
        }
        if self.target.is_nan() {
            return bad("the target must be a number");
        }
        // Builds (and drops) the first instance so that a bad dimension, σ or λ is
        // reported once, before any run starts.
        self.ipop_config().first_instance(self.seeds[0]).map(drop)
    }
}

/// Why a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RunEnd {
    /// f < target was reached (the generation in progress was finished and told).
    Target,
    /// `should_stop()` held (runs without IPOP only).
    Stopped(StopReason),
    /// The evaluation budget ran out.
    Budget,
}

/// The result of one seed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SeedOutcome {
    pub seed: u64,
    /// 1-based index of the first evaluation with f < target.
    pub evaluations_to_target: Option<u64>,
    /// Lowest f evaluated (NaN counted as +inf).
    #[serde(with = "super::serde_f64::scalar")]
    pub best_fitness: f64,
    pub evaluations: u64,
    pub generations: u64,
    pub end: RunEnd,
    /// λ of each instance run (one entry without IPOP).
    pub population_sizes: Vec<usize>,
}

/// Medians and quartiles over seeds; failures count as +inf, written as `None`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BenchSummary {
    pub runs: usize,
    pub successes: usize,
    pub median_evaluations: Option<f64>,
    pub p25_evaluations: Option<f64>,
    pub p75_evaluations: Option<f64>,
    /// Median over the successful runs only.
    pub median_successful_evaluations: Option<f64>,
    #[serde(with = "super::serde_f64::scalar")]
    pub median_best_fitness: f64,
}

/// A whole benchmark: its configuration, every seed's outcome, and the summary.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BenchReport {
    pub config: BenchConfig,
    pub runs: Vec<SeedOutcome>,
    pub summary: BenchSummary,
}

/// Runs every seed of `config` (in parallel; results do not depend on scheduling) and
/// summarises them.
pub fn run_protocol(config: &BenchConfig) -> Result<BenchReport, OptimError> {
    config.validate()?;
    let runs = config
        .seeds
        .par_iter()
        .map(|&seed| run_seed(config, seed))
        .collect::<Result<Vec<_>, _>>()?;
    let summary = summarise(&runs);
    Ok(BenchReport {
        config: config.clone(),
        runs,
        summary,
    })
}

/// One seed of the protocol. Without IPOP the optimizer is IPOP's first instance for this
/// seed (same mean, same generator), so the two modes differ only after the first stop.
pub fn run_seed(config: &BenchConfig, seed: u64) -> Result<SeedOutcome, OptimError> {
    let ipop_config = config.ipop_config();
    if config.ipop {
        let mut ipop = Ipop::new(ipop_config, seed)?;
        let outcome = drive(&mut ipop, config, seed)?;
        let population_sizes = ipop.instances().iter().map(|r| r.population_size).collect();
        Ok(SeedOutcome {
            population_sizes,
            ..outcome
        })
    } else {
        let mut es = ipop_config.first_instance(seed)?;
        drive(&mut es, config, seed)
    }
}

/// The protocol's loop, for any optimizer: evaluate in ask order, stop at the budget
/// (mid-generation if need be), finish and tell the generation that hit the target.
fn drive(
    opt: &mut dyn Optimizer,
    config: &BenchConfig,
    seed: u64,
) -> Result<SeedOutcome, OptimError> {
    let mut evaluations = 0u64;
    let mut evaluations_to_target = None;
    let mut best_fitness = f64::INFINITY;
    let end = loop {
        if let Some(reason) = opt.stop_reason() {
            break RunEnd::Stopped(reason);
        }
        let lambda = opt.population_size();
        let mut told = Vec::with_capacity(lambda);
        for _ in 0..lambda {
            if evaluations == config.budget {
                break;
            }
            let x = opt.ask();
            let f = config.function.evaluate(&x);
            evaluations += 1;
            if f < best_fitness {
                best_fitness = f;
            }
            if evaluations_to_target.is_none() && f < config.target {
                evaluations_to_target = Some(evaluations);
            }
            told.push((x, f));
        }
        if told.len() < lambda {
            break RunEnd::Budget;
        }
        opt.tell(&told)?;
        if evaluations_to_target.is_some() {
            break RunEnd::Target;
        }
        if evaluations == config.budget {
            break RunEnd::Budget;
        }
    };
    Ok(SeedOutcome {
        seed,
        evaluations_to_target,
        best_fitness,
        evaluations,
        generations: opt.generation(),
        end,
        population_sizes: vec![opt.population_size()],
    })
}

fn summarise(runs: &[SeedOutcome]) -> BenchSummary {
    let mut evaluations: Vec<f64> = runs
        .iter()
        .map(|r| r.evaluations_to_target.map_or(f64::INFINITY, |e| e as f64))
        .collect();
    evaluations.sort_by(f64::total_cmp);
    let mut successful: Vec<f64> = evaluations
        .iter()
        .copied()
        .filter(|e| e.is_finite())
        .collect();
    successful.sort_by(f64::total_cmp);
    let mut best: Vec<f64> = runs.iter().map(|r| r.best_fitness).collect();
    best.sort_by(f64::total_cmp);
    let finite = |v: f64| v.is_finite().then_some(v);
    BenchSummary {
        runs: runs.len(),
        successes: successful.len(),
        median_evaluations: finite(percentile(&evaluations, 50.0)),
        p25_evaluations: finite(percentile(&evaluations, 25.0)),
        p75_evaluations: finite(percentile(&evaluations, 75.0)),
        median_successful_evaluations: finite(percentile(&successful, 50.0)),
        median_best_fitness: percentile(&best, 50.0),
    }
}

/// The q-th percentile of ascending `sorted` values with linear interpolation (NumPy's
/// default, so the 50th is the usual median); +inf entries propagate. NaN for no values.
pub fn percentile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let position = q / 100.0 * (sorted.len() - 1) as f64;
    let lower = position.floor() as usize;
    let upper = position.ceil() as usize;
    let fraction = position - lower as f64;
    let (a, b) = (sorted[lower], sorted[upper]);
    if fraction == 0.0 || a == b {
        a
    } else if a.is_infinite() || b.is_infinite() {
        f64::INFINITY
    } else {
        a + (b - a) * fraction
    }
}

#[cfg(test)]
mod tests {
    use super::percentile;

    #[test]
    fn percentile_interpolates_like_numpy_and_propagates_infinity() {
        let v = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(percentile(&v, 50.0), 2.5);
        assert_eq!(percentile(&v, 25.0), 1.75);
        assert_eq!(percentile(&[1.0, 2.0, 3.0], 50.0), 2.0);
        assert_eq!(
            percentile(&[1.0, 2.0, f64::INFINITY, f64::INFINITY], 50.0),
            f64::INFINITY
        );
        assert_eq!(percentile(&[1.0, 2.0, 3.0, f64::INFINITY], 50.0), 2.5);
    }
}
