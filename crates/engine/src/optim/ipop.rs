//! IPOP restarts (docs/optimizer.md §6): run a CMA-ES instance until `should_stop`, then
//! start a fresh one with twice the population, σ₀, C = I, a new mean from the run's
//! initialiser and a new seed derived from (run seed, restart index). Kept outside the core
//! variants; it is itself an [`Optimizer`], so a driver runs it like any other and only
//! stops on its own budget.

use serde::{Deserialize, Serialize};

use super::init::Initializer;
use super::rng::{OptimRng, RngMode};
use super::strategy::{default_population_size, nan_as_infinity, CmaOptions};
use super::termination::StopReason;
use super::{Es, EsKind, OptimError, Optimizer, OptimizerState};

/// Stream index of the initialiser's generator; restart r uses stream r + 1.
const INITIALIZER_STREAM: u64 = 0;

/// How every instance of an IPOP run is built.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct IpopConfig {
    pub kind: EsKind,
    /// σ₀, reused at every restart.
    pub sigma0: f64,
    /// Options of the first instance; `population_size` is its λ (default 4 + ⌊3 ln n⌋).
    pub options: CmaOptions,
    /// Where each instance's mean comes from (clipped into the bounds, if any).
    pub initializer: Initializer,
}

impl IpopConfig {
    /// The seed of instance `restart` (0 = the first) of a run seeded with `run_seed`.
    pub fn instance_seed(&self, run_seed: u64, restart: u64) -> u64 {
        self.options.rng.derive_seed(run_seed, restart + 1)
    }

    /// The generator that draws the run's means.
    pub fn initializer_rng(&self, run_seed: u64) -> Result<OptimRng, OptimError> {
        let mode: RngMode = self.options.rng;
        OptimRng::new(mode, mode.derive_seed(run_seed, INITIALIZER_STREAM))
    }

    /// The first instance of a run, exactly as [`Ipop::new`] starts it; a run without
    /// restarts uses this alone.
    pub fn first_instance(&self, run_seed: u64) -> Result<Es, OptimError> {
        Ok(self.start(run_seed)?.1)
    }

    /// The initialiser's generator (after drawing the first mean) and the first instance.
    fn start(&self, run_seed: u64) -> Result<(OptimRng, Es, InstanceRecord), OptimError> {
        self.initializer.validate()?;
        let mut rng = self.initializer_rng(run_seed)?;
        let population_size = self
            .options
            .population_size
            .unwrap_or_else(|| default_population_size(self.initializer.dim()));
        let (es, record) = self.spawn(&mut rng, run_seed, 0, population_size)?;
        Ok((rng, es, record))
    }

    fn spawn(
        &self,
        rng: &mut OptimRng,
        run_seed: u64,
        restart: u64,
        population_size: usize,
    ) -> Result<(Es, InstanceRecord), OptimError> {
        let mut mean = self.initializer.draw(rng);
        if let Some(bounds) = &self.options.bounds {
            bounds.clip(&mut mean);
        }
        let seed = self.instance_seed(run_seed, restart);
        let options = CmaOptions {
            population_size: Some(population_size),
            ..self.options.clone()
        };
        let es = self.kind.build(&mean, self.sigma0, seed, options)?;
        let record = InstanceRecord {
            population_size,
            seed,
            generations: 0,
            evaluations: 0,
            stop: None,
        };
        Ok((es, record))
    }
}

/// What one instance of an IPOP run did.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct InstanceRecord {
    pub population_size: usize,
    pub seed: u64,
    pub generations: u64,
    pub evaluations: u64,
    /// The criterion that ended it; `None` while it runs or when the caller restarted it.
    pub stop: Option<StopReason>,
}

/// The best solution told so far.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Best {
    #[serde(with = "super::serde_f64::vec")]
    pub x: Vec<f64>,
    #[serde(with = "super::serde_f64::scalar")]
    pub fitness: f64,
}

/// An IPOP run: the current instance plus what is needed to start the next one.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Ipop {
    config: IpopConfig,
    run_seed: u64,
    initializer_rng: OptimRng,
    current: Es,
    /// One per instance started, the current one last.
    instances: Vec<InstanceRecord>,
    best: Option<Best>,
    generations: u64,
}

impl Ipop {
    /// Starts the first instance of a run seeded with `run_seed`.
    pub fn new(config: IpopConfig, run_seed: u64) -> Result<Self, OptimError> {
        let (initializer_rng, current, record) = config.start(run_seed)?;
        Ok(Self {
            config,
            run_seed,
            initializer_rng,
            current,
            instances: vec![record],
            best: None,
            generations: 0,
        })
    }

    /// Ends the current instance (a caller's criterion) and starts the next with 2λ.
    pub fn restart(&mut self) -> Result<(), OptimError> {
        let population_size = 2 * self.current.population_size();
        let restart = self.instances.len() as u64;
        let (next, record) = self.config.spawn(
            &mut self.initializer_rng,
            self.run_seed,
            restart,
            population_size,
        )?;
        self.current = next;
        self.instances.push(record);
        Ok(())
    }

    /// The instances started so far, the running one last.
    pub fn instances(&self) -> &[InstanceRecord] {
        &self.instances
    }

    /// The running instance.
    pub fn current(&self) -> &Es {
        &self.current
    }

    /// The best solution told over all restarts (NaN fitness counted as +inf).
    pub fn best(&self) -> Option<&Best> {
        self.best.as_ref()
    }

    pub(crate) fn validate(&self) -> Result<(), OptimError> {
        self.config.initializer.validate()?;
        self.current.validate()?;
        self.initializer_rng.validate()?;
        if self.instances.is_empty() || self.config.initializer.dim() != self.current.dim() {
            return Err(OptimError::InvalidState {
                what: "ipop has no instance record, or its initialiser's dimension differs".into(),
            });
        }
        Ok(())
    }
}

impl Optimizer for Ipop {
    fn dim(&self) -> usize {
        self.current.dim()
    }

    /// λ of the running instance: it doubles at each restart, so ask it every generation.
    fn population_size(&self) -> usize {
        self.current.population_size()
    }

    /// Generations over all instances.
    fn generation(&self) -> u64 {
        self.generations
    }

    fn ask(&mut self) -> Vec<f64> {
        self.current.ask()
    }

    /// Tells the running instance, keeps the best, and restarts if the instance stops.
    fn tell(&mut self, solutions: &[(Vec<f64>, f64)]) -> Result<(), OptimError> {
        self.current.tell(solutions)?;
        for (x, f) in solutions {
            let f = nan_as_infinity(*f);
            if self.best.as_ref().is_none_or(|best| f < best.fitness) {
                self.best = Some(Best {
                    x: x.clone(),
                    fitness: f,
                });
            }
        }
        self.generations += 1;
        let record = self.instances.last_mut().expect("an instance always runs");
        record.generations += 1;
        record.evaluations += solutions.len() as u64;
        if let Some(reason) = self.current.stop_reason() {
            record.stop = Some(reason);
            self.restart()?;
        }
        Ok(())
    }

    /// Never: IPOP restarts instead; the total budget is the caller's.
    fn stop_reason(&mut self) -> Option<StopReason> {
        None
    }

    fn state(&self) -> OptimizerState {
        OptimizerState::Ipop(Box::new(self.clone()))
    }
}
