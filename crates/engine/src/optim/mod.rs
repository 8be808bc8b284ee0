//! Optimizers behind the evolution driver (`docs/optimizer.md`): full CMA-ES, separable
//! CMA-ES, IPOP restarts and a random-mutation hill climber, all minimising, all behind
//! one ask/tell trait so the driver never knows which one it runs.
//!
//! Driving any of them:
//!
//! ```
//! use spikewalk_engine::optim::{functions::sphere, Cma, CmaOptions, Optimizer};
//!
//! let mut opt = Cma::new(&[1.0, -2.0, 0.5], 0.5, 7, CmaOptions::default()).unwrap();
//! for _ in 0..10 {
//!     let xs = opt.ask_population();
//!     let told: Vec<(Vec<f64>, f64)> = xs.into_iter().map(|x| { let f = sphere(&x); (x, f) }).collect();
//!     opt.tell(&told).unwrap();
//!     if opt.should_stop() { break; }
//! }
//! // Checkpoint: the whole state, generator included, as JSON; restoring continues bit for bit.
//! let json = serde_json::to_string(&opt.state()).unwrap();
//! let restored = serde_json::from_str::<spikewalk_engine::optim::OptimizerState>(&json).unwrap().into_optimizer().unwrap();
//! assert_eq!(restored.generation(), 10);
//! ```

pub mod bench;
mod bounds;
pub mod cma;
mod error;
pub mod functions;
mod init;
pub mod ipop;
pub mod rmhc;
pub mod rng;
pub mod sep_cma;
pub(crate) mod serde_f64;
mod strategy;
mod termination;

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

pub use bounds::Bounds;
pub use cma::Cma;
pub use error::OptimError;
pub use init::Initializer;
pub use ipop::{Ipop, IpopConfig};
pub use rmhc::{Rmhc, RmhcOptions};
pub use rng::RngMode;
pub use sep_cma::SepCma;
pub use strategy::{default_population_size, CmaOptions, StrategyParameters};
pub use termination::StopReason;

/// An ask/tell minimiser with a serializable state.
///
/// Per generation: call [`ask`](Optimizer::ask) `population_size()` times (or
/// [`ask_population`](Optimizer::ask_population)), evaluate, and [`tell`](Optimizer::tell)
/// all pairs at once in ask order (the ranking is stable, so ties keep that order). The
/// x values told are the ones learnt from. NaN fitness is ranked as +inf.
pub trait Optimizer: Send + fmt::Debug {
    /// Number of coordinates of a candidate.
    fn dim(&self) -> usize;

    /// λ: how many pairs the next `tell` needs. May change between generations (IPOP).
    fn population_size(&self) -> usize;

    /// Number of completed `tell`s.
    fn generation(&self) -> u64;

    /// One candidate.
    fn ask(&mut self) -> Vec<f64>;

    /// `population_size()` candidates, in ask order.
    fn ask_population(&mut self) -> Vec<Vec<f64>> {
        (0..self.population_size()).map(|_| self.ask()).collect()
    }

    /// Learns from exactly `population_size()` (x, f) pairs.
    fn tell(&mut self, solutions: &[(Vec<f64>, f64)]) -> Result<(), OptimError>;

    /// The termination criterion that holds now, if any. Budgets and f-targets are the
    /// caller's. Takes `&mut self` because it may compute (and cache) a decomposition.
    fn stop_reason(&mut self) -> Option<StopReason>;

    /// Whether any termination criterion holds.
    fn should_stop(&mut self) -> bool {
        self.stop_reason().is_some()
    }

    /// A copy of the full state, generator included, for checkpoints.
    fn state(&self) -> OptimizerState;
}

/// The full state of any optimizer: serialize it to checkpoint, and turn it back into a
/// running optimizer with [`into_optimizer`](OptimizerState::into_optimizer); the restored
/// optimizer continues bit for bit as the original would have.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OptimizerState {
    Cma(Cma),
    SepCma(SepCma),
    Rmhc(Rmhc),
    /// Boxed: it holds a whole CMA-ES instance besides its own fields.
    Ipop(Box<Ipop>),
}

/// Which optimizer evolves a run's genomes (docs/optimizer.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OptimizerKind {
    /// Full CMA-ES.
    Cma,
    /// Separable (diagonal) CMA-ES.
    SepCma,
    /// Random-mutation hill climber.
    Rmhc,
}

impl OptimizerState {
    /// A new optimizer of `kind` at `mean` with step size `sigma`, `popsize` candidates per
    /// generation (CMA-ES's lambda; the hill climber evaluates one mutant) and optional
    /// box `bounds` (the CMA-ES variants resample within them; the climber's caller clips),
    /// its generator seeded with `seed`. For SNN genomes the climber starts from
    /// N(mean, sigma² I) and resamples mutated genes from the same distribution
    /// (docs/optimizer.md §7).
    pub fn new(
        kind: OptimizerKind,
        mean: Vec<f64>,
        sigma: f64,
        popsize: usize,
        bounds: Option<Bounds>,
        seed: u64,
    ) -> Result<Self, OptimError> {
        let options = CmaOptions {
            bounds,
            population_size: Some(popsize),
            ..CmaOptions::default()
        };
        Ok(match kind {
            OptimizerKind::Cma => Self::Cma(Cma::new(&mean, sigma, seed, options)?),
            OptimizerKind::SepCma => Self::SepCma(SepCma::new(&mean, sigma, seed, options)?),
            OptimizerKind::Rmhc => Self::Rmhc(Rmhc::new(
                Initializer::Gaussian { mean, sigma },
                RmhcOptions::default(),
                seed,
            )?),
        })
    }

    /// The kind of a running optimizer (`None` for IPOP, which an evolution run does not
    /// run).
    pub fn kind(&self) -> Option<OptimizerKind> {
        match self {
            Self::Cma(_) => Some(OptimizerKind::Cma),
            Self::SepCma(_) => Some(OptimizerKind::SepCma),
            Self::Rmhc(_) => Some(OptimizerKind::Rmhc),
            Self::Ipop(_) => None,
        }
    }

    /// Checks the shapes of a (possibly hand-edited) state.
    pub fn validate(&self) -> Result<(), OptimError> {
        match self {
            Self::Cma(o) => o.validate(),
            Self::SepCma(o) => o.validate(),
            Self::Rmhc(o) => o.validate(),
            Self::Ipop(o) => o.validate(),
        }
    }

    /// The step size σ the next generation is sampled with (none for the hill climber).
    pub fn sigma(&self) -> Option<f64> {
        match self {
            Self::Cma(o) => Some(o.sigma()),
            Self::SepCma(o) => Some(o.sigma()),
            Self::Rmhc(_) | Self::Ipop(_) => None,
        }
    }

    /// A copy of this optimizer continuing under a generator seeded with `seed` (what the
    /// paper's pruning hands a pruned population, docs/optimizer.md §8.3).
    pub fn copy_reseeded(&self, seed: u64) -> Result<Self, OptimError> {
        let mut copy = self.clone();
        match &mut copy {
            Self::Cma(o) => o.reseed(seed)?,
            Self::SepCma(o) => o.reseed(seed)?,
            Self::Rmhc(o) => o.reseed(seed)?,
            Self::Ipop(_) => {
                return Err(OptimError::InvalidState {
                    what: "an IPOP state cannot be copied under a new generator".into(),
                })
            }
        }
        Ok(copy)
    }

    fn as_dyn(&self) -> &dyn Optimizer {
        match self {
            Self::Cma(o) => o,
            Self::SepCma(o) => o,
            Self::Rmhc(o) => o,
            Self::Ipop(o) => o.as_ref(),
        }
    }

    fn as_dyn_mut(&mut self) -> &mut dyn Optimizer {
        match self {
            Self::Cma(o) => o,
            Self::SepCma(o) => o,
            Self::Rmhc(o) => o,
            Self::Ipop(o) => o.as_mut(),
        }
    }

    /// Checks the shapes of a (possibly hand-edited) state and boxes it as an optimizer.
    pub fn into_optimizer(self) -> Result<Box<dyn Optimizer>, OptimError> {
        Ok(match self {
            OptimizerState::Cma(o) => {
                o.validate()?;
                Box::new(o)
            }
            OptimizerState::SepCma(o) => {
                o.validate()?;
                Box::new(o)
            }
            OptimizerState::Rmhc(o) => {
                o.validate()?;
                Box::new(o)
            }
            OptimizerState::Ipop(o) => {
                o.validate()?;
                o
            }
        })
    }
}

/// A state is a running optimizer too: an evolution run keeps its populations' optimizers
/// as states, which checkpoint as they are.
impl Optimizer for OptimizerState {
    fn dim(&self) -> usize {
        self.as_dyn().dim()
    }

    fn population_size(&self) -> usize {
        self.as_dyn().population_size()
    }

    fn generation(&self) -> u64 {
        self.as_dyn().generation()
    }

    fn ask(&mut self) -> Vec<f64> {
        self.as_dyn_mut().ask()
    }

    fn tell(&mut self, solutions: &[(Vec<f64>, f64)]) -> Result<(), OptimError> {
        self.as_dyn_mut().tell(solutions)
    }

    fn stop_reason(&mut self) -> Option<StopReason> {
        self.as_dyn_mut().stop_reason()
    }

    fn state(&self) -> OptimizerState {
        self.clone()
    }
}

/// Which CMA-ES variant to build.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EsKind {
    Cma,
    SepCma,
}

impl EsKind {
    /// A new instance of this variant (see [`Cma::new`], [`SepCma::new`]).
    pub fn build(
        self,
        mean: &[f64],
        sigma: f64,
        seed: u64,
        options: CmaOptions,
    ) -> Result<Es, OptimError> {
        Ok(match self {
            EsKind::Cma => Es::Cma(Cma::new(mean, sigma, seed, options)?),
            EsKind::SepCma => Es::SepCma(SepCma::new(mean, sigma, seed, options)?),
        })
    }

    /// The name used on the command line.
    pub fn name(self) -> &'static str {
        match self {
            EsKind::Cma => "cma",
            EsKind::SepCma => "sep-cma",
        }
    }
}

impl fmt::Display for EsKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for EsKind {
    type Err = OptimError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "cma" => Ok(EsKind::Cma),
            "sep-cma" | "sep_cma" => Ok(EsKind::SepCma),
            _ => Err(OptimError::UnknownOptimizer {
                name: s.to_string(),
            }),
        }
    }
}

/// An instance of either CMA-ES variant (what IPOP restarts).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Es {
    Cma(Cma),
    SepCma(SepCma),
}

impl Es {
    fn as_dyn(&self) -> &dyn Optimizer {
        match self {
            Es::Cma(o) => o,
            Es::SepCma(o) => o,
        }
    }

    fn as_dyn_mut(&mut self) -> &mut dyn Optimizer {
        match self {
            Es::Cma(o) => o,
            Es::SepCma(o) => o,
        }
    }

    /// The mean m.
    pub fn mean(&self) -> &[f64] {
        match self {
            Es::Cma(o) => o.mean(),
            Es::SepCma(o) => o.mean(),
        }
    }

    /// The step size σ.
    pub fn sigma(&self) -> f64 {
        match self {
            Es::Cma(o) => o.sigma(),
            Es::SepCma(o) => o.sigma(),
        }
    }

    pub(crate) fn validate(&self) -> Result<(), OptimError> {
        match self {
            Es::Cma(o) => o.validate(),
            Es::SepCma(o) => o.validate(),
        }
    }
}

impl Optimizer for Es {
    fn dim(&self) -> usize {
        self.as_dyn().dim()
    }

    fn population_size(&self) -> usize {
        self.as_dyn().population_size()
    }

    fn generation(&self) -> u64 {
        self.as_dyn().generation()
    }

    fn ask(&mut self) -> Vec<f64> {
        self.as_dyn_mut().ask()
    }

    fn tell(&mut self, solutions: &[(Vec<f64>, f64)]) -> Result<(), OptimError> {
        self.as_dyn_mut().tell(solutions)
    }

    fn stop_reason(&mut self) -> Option<StopReason> {
        self.as_dyn_mut().stop_reason()
    }

    fn state(&self) -> OptimizerState {
        self.as_dyn().state()
    }
}
