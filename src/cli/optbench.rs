//! `spikewalk optbench`: the optimizer acceptance protocol (docs/optimizer.md §9) on one
//! test function, printing each seed's evaluations to f < 1e-8 and the median.

use anyhow::Context;
use clap::ValueEnum;

use spikewalk_engine::limits::MAX_SEEDS;
use spikewalk_engine::numeric::Readable;
use spikewalk_engine::optim::bench::{self, BenchConfig, BenchReport, RunEnd};
use spikewalk_engine::optim::functions::TestFunction;
use spikewalk_engine::optim::EsKind;

/// Arguments of `optbench`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Test function to minimise (each has minimum 0).
    #[arg(long, value_enum)]
    pub function: FunctionArg,

    /// Problem dimension n (at least 1; at least 2 for sep-cma). Full CMA-ES keeps n x n
    /// matrices: a dimension whose optimizer would need more than 4 GiB is refused.
    #[arg(long)]
    pub dim: usize,

    /// Population size λ, at least 2 (default 4 + floor(3 ln n); with --ipop, the first instance's).
    #[arg(long)]
    pub popsize: Option<usize>,

    /// Initial step size σ₀ (> 0, at most 1e30).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub sigma: f64,

    /// Optimizer: full CMA-ES or separable CMA-ES.
    #[arg(long, value_enum, default_value_t = OptimizerArg::Cma)]
    pub optimizer: OptimizerArg,

    /// Restart with doubled λ and a fresh mean whenever should_stop() holds (IPOP), until the
    /// target or the budget.
    #[arg(long)]
    pub ipop: bool,

    /// Number of seeds K; runs use seeds 1..=K.
    #[arg(long, default_value_t = 11)]
    pub seeds: u64,

    /// Evaluation budget per seed.
    #[arg(long, default_value_t = 100_000)]
    pub budget: u64,

    /// Print the full report as JSON (failures' medians are null) instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// `--function` values.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum FunctionArg {
    Sphere,
    Ellipsoid,
    Rosenbrock,
    Rastrigin,
}

impl From<FunctionArg> for TestFunction {
    fn from(arg: FunctionArg) -> Self {
        match arg {
            FunctionArg::Sphere => TestFunction::Sphere,
            FunctionArg::Ellipsoid => TestFunction::Ellipsoid,
            FunctionArg::Rosenbrock => TestFunction::Rosenbrock,
            FunctionArg::Rastrigin => TestFunction::Rastrigin,
        }
    }
}

/// `--optimizer` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum OptimizerArg {
    Cma,
    SepCma,
}

impl From<OptimizerArg> for EsKind {
    fn from(arg: OptimizerArg) -> Self {
        match arg {
            OptimizerArg::Cma => EsKind::Cma,
            OptimizerArg::SepCma => EsKind::SepCma,
        }
    }
}

/// Runs the protocol and prints the report.
pub fn run(args: Args) -> anyhow::Result<()> {
    if args.seeds == 0 || args.seeds > MAX_SEEDS as u64 {
        anyhow::bail!(
            "--seeds must be at least 1 and at most {MAX_SEEDS} (limits::MAX_SEEDS), found {}",
            args.seeds
        );
    }
    let config = BenchConfig {
        function: args.function.into(),
        dim: args.dim,
        population_size: args.popsize,
        sigma: args.sigma,
        optimizer: args.optimizer.into(),
        ipop: args.ipop,
        seeds: (1..=args.seeds).collect(),
        budget: args.budget,
        ..BenchConfig::acceptance(args.function.into(), args.popsize)
    };
    let report = bench::run_protocol(&config).context("optbench")?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_table(&report);
    }
    Ok(())
}

fn print_table(report: &BenchReport) {
    let c = &report.config;
    println!(
        "{} on {} (n = {}, sigma0 = {}{}), budget {}, target {:e}",
        c.optimizer,
        c.function,
        c.dim,
        Readable(c.sigma),
        if c.ipop { ", IPOP" } else { "" },
        c.budget,
        c.target
    );
    println!(
        "{:>6} {:>12} {:>14} {:>12} {:>8}  end / population sizes",
        "seed", "evals_to_tgt", "best_f", "evaluations", "gens"
    );
    for run in &report.runs {
        let to_target = run
            .evaluations_to_target
            .map_or_else(|| "-".to_string(), |e| e.to_string());
        let end = match run.end {
            RunEnd::Target => "target".to_string(),
            RunEnd::Stopped(reason) => format!("stopped ({reason})"),
            RunEnd::Budget => "budget".to_string(),
        };
        println!(
            "{:>6} {:>12} {:>14.6e} {:>12} {:>8}  {end} / {:?}",
            run.seed,
            to_target,
            run.best_fitness,
            run.evaluations,
            run.generations,
            run.population_sizes
        );
    }
    let s = &report.summary;
    let show = |v: Option<f64>| v.map_or_else(|| "inf".to_string(), |v| Readable(v).to_string());
    println!(
        "median evaluations to target: {} [p25 {}, p75 {}], successes {}/{}, median of successes {}",
        show(s.median_evaluations),
        show(s.p25_evaluations),
        show(s.p75_evaluations),
        s.successes,
        s.runs,
        show(s.median_successful_evaluations)
    );
    println!("median best f: {:e}", s.median_best_fitness);
}
