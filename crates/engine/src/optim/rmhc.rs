//! Random-mutation hill climber (docs/optimizer.md §7): one genome, one mutant per
//! iteration, kept only if strictly better. It exposes ask/tell with λ = 1 so the driver
//! can run it in place of CMA-ES.

use serde::{Deserialize, Serialize};

use super::init::Initializer;
use super::rng::{OptimRng, RngMode};
use super::strategy::nan_as_infinity;
use super::termination::StopReason;
use super::{OptimError, Optimizer, OptimizerState};

/// How a chosen gene changes.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Mutation {
    /// Replace the gene by a fresh draw from the initialiser (the published mutation).
    Resample,
    /// Add σ_m·N(0, 1).
    Gaussian { sigma: f64 },
}

/// RMHC settings; the defaults are the published ones.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RmhcOptions {
    /// Probability p_m that each gene mutates (default 0.1).
    pub mutation_probability: f64,
    pub mutation: Mutation,
    /// Mutate one random gene when none was chosen (default false: the mutant may equal
    /// its parent, as published).
    pub force_one: bool,
    pub rng: RngMode,
}

impl Default for RmhcOptions {
    fn default() -> Self {
        Self {
            mutation_probability: 0.1,
            mutation: Mutation::Resample,
            force_one: false,
            rng: RngMode::default(),
        }
    }
}

/// One accepted genome, for the log kept of every acceptance (docs/optimizer.md §7).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Acceptance {
    /// 0-based evaluation index: 0 is the initial genome, k the k-th mutant.
    pub iteration: u64,
    #[serde(with = "super::serde_f64::scalar")]
    pub fitness: f64,
    #[serde(with = "super::serde_f64::vec")]
    pub genome: Vec<f64>,
}

/// The hill climber.
///
/// The first `ask` returns the initial genome itself, so its fitness is known; every later
/// `ask` returns a mutant of the current genome. `tell` takes exactly one pair and accepts it
/// if its fitness is strictly lower (NaN counts as +inf, so it is never accepted).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Rmhc {
    initializer: Initializer,
    options: RmhcOptions,
    #[serde(with = "super::serde_f64::vec")]
    genome: Vec<f64>,
    /// `None` until the initial genome has been told.
    #[serde(with = "super::serde_f64::option")]
    fitness: Option<f64>,
    evaluations: u64,
    acceptances: Vec<Acceptance>,
    rng: OptimRng,
}

impl Rmhc {
    /// Continues under a fresh random stream: the generator is replaced by a new one of the
    /// same mode seeded with `seed` (pruning's copies, docs/optimizer.md §8.3); the rest of
    /// the state is kept.
    pub fn reseed(&mut self, seed: u64) -> Result<(), OptimError> {
        self.rng = self.rng.reseeded(seed)?;
        Ok(())
    }

    /// A climber whose initial genome is drawn from `initializer` with a generator seeded by `seed`.
    pub fn new(
        initializer: Initializer,
        options: RmhcOptions,
        seed: u64,
    ) -> Result<Self, OptimError> {
        initializer.validate()?;
        if initializer.dim() == 0 {
            return Err(OptimError::DimensionTooSmall {
                optimizer: "rmhc",
                min: 1,
                found: 0,
            });
        }
        let p = options.mutation_probability;
        if !(0.0..=1.0).contains(&p) {
            return Err(OptimError::InvalidConfig {
                what: format!("mutation probability must lie in [0, 1], found {p}"),
            });
        }
        if let Mutation::Gaussian { sigma } = options.mutation {
            if !(sigma > 0.0 && sigma <= crate::limits::MAX_GENE_SCALE) {
                return Err(OptimError::InvalidSigma { sigma });
            }
        }
        let mut rng = OptimRng::new(options.rng, seed)?;
        let genome = initializer.draw(&mut rng);
        Ok(Self {
            initializer,
            options,
            genome,
            fitness: None,
            evaluations: 0,
            acceptances: Vec::new(),
            rng,
        })
    }

    /// The current (best) genome.
    pub fn genome(&self) -> &[f64] {
        &self.genome
    }

    /// Its fitness, once told.
    pub fn fitness(&self) -> Option<f64> {
        self.fitness
    }

    /// Every acceptance so far, the initial genome first.
    pub fn acceptances(&self) -> &[Acceptance] {
        &self.acceptances
    }

    fn mutate_gene(&mut self, child: &mut [f64], index: usize) {
        child[index] = match self.options.mutation {
            Mutation::Resample => self.initializer.draw_coordinate(index, &mut self.rng),
            Mutation::Gaussian { sigma } => child[index] + sigma * self.rng.standard_normal(),
        };
    }

    pub(crate) fn validate(&self) -> Result<(), OptimError> {
        self.initializer.validate()?;
        if self.genome.len() != self.initializer.dim() || self.genome.is_empty() {
            return Err(OptimError::InvalidState {
                what: format!(
                    "rmhc genome has {} genes, initialiser {}",
                    self.genome.len(),
                    self.initializer.dim()
                ),
            });
        }
        self.rng.validate()
    }
}

impl Optimizer for Rmhc {
    fn dim(&self) -> usize {
        self.genome.len()
    }

    fn population_size(&self) -> usize {
        1
    }

    fn generation(&self) -> u64 {
        self.evaluations
    }

    fn ask(&mut self) -> Vec<f64> {
        let mut child = self.genome.clone();
        if self.fitness.is_none() {
            return child;
        }
        let mut mutated = false;
        for index in 0..child.len() {
            if self.rng.uniform01() < self.options.mutation_probability {
                self.mutate_gene(&mut child, index);
                mutated = true;
            }
        }
        if !mutated && self.options.force_one {
            let index = self.rng.index_below(child.len());
            self.mutate_gene(&mut child, index);
        }
        child
    }

    fn tell(&mut self, solutions: &[(Vec<f64>, f64)]) -> Result<(), OptimError> {
        let [(x, f)] = solutions else {
            return Err(OptimError::WrongSolutionCount {
                expected: 1,
                found: solutions.len(),
            });
        };
        if x.len() != self.genome.len() {
            return Err(OptimError::SolutionDimension {
                index: 0,
                expected: self.genome.len(),
                found: x.len(),
            });
        }
        let f = nan_as_infinity(*f);
        let iteration = self.evaluations;
        self.evaluations += 1;
        if self.fitness.is_none_or(|current| f < current) {
            self.genome.clone_from(x);
            self.fitness = Some(f);
            self.acceptances.push(Acceptance {
                iteration,
                fitness: f,
                genome: x.clone(),
            });
        }
        Ok(())
    }

    /// Never: a hill climber has no convergence test; budgets are the caller's.
    fn stop_reason(&mut self) -> Option<StopReason> {
        None
    }

    fn state(&self) -> OptimizerState {
        OptimizerState::Rmhc(self.clone())
    }
}
