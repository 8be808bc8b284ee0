//! Benchmarks of the simulator and the evaluation pipeline (`spikewalk bench`): every figure
//! is the median of several timed runs, measured in the same process so ratios are fair.

use std::sync::Arc;
use std::time::Instant;

use rand::rngs::StdRng;
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use rayon::prelude::*;
use serde::Serialize;

use crate::evaluate::{lockstep_chunks, EvaluateError, Evaluator, Job};
use crate::physics::constants::SUBSTEPS_PER_STEP;
use crate::physics::{Batch, Lockstep, Simd, Simulation};
use crate::world::Model;

/// One benchmark figure: the median of `runs` and the runs themselves.
#[derive(Debug, Clone, Serialize)]
pub struct Figure {
    /// What was measured.
    pub name: String,
    /// Unit of `median` and `runs`.
    pub unit: &'static str,
    /// Median over the runs.
    pub median: f64,
    /// Every run's value.
    pub runs: Vec<f64>,
}

impl Figure {
    /// A figure of `runs`, with their median.
    pub fn new(name: impl Into<String>, unit: &'static str, runs: Vec<f64>) -> Self {
        Figure {
            name: name.into(),
            unit,
            median: median(&runs),
            runs,
        }
    }
}

/// Median of a non-empty list (mean of the middle two for even lengths).
pub fn median(values: &[f64]) -> f64 {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let n = sorted.len();
    if n == 0 {
        return f64::NAN;
    }
    if n % 2 == 1 {
        sorted[n / 2]
    } else {
        (sorted[n / 2 - 1] + sorted[n / 2]) / 2.0
    }
}

/// EvoGym's square schedule: 1.6 for 12 steps, 0.6 for 12, repeated.
fn square_action(step: usize) -> f64 {
    if (step / 12).is_multiple_of(2) {
        1.6
    } else {
        0.6
    }
}

/// Wall time (s) of `steps` physics steps of the square schedule on a fresh simulation.
pub fn time_square_schedule(model: &Arc<Model>, steps: usize) -> f64 {
    let mut sim = Simulation::new(Arc::clone(model));
    let mut action = vec![0.0; sim.actuators().len()];
    let start = Instant::now();
    for t in 0..steps {
        action.fill(square_action(t));
        // The action always has one value per actuator.
        let _ = sim.set_action(&action);
        sim.step();
    }
    start.elapsed().as_secs_f64()
}

/// Wall time (s) of `steps` physics steps of the square schedule in `L` lanes in lockstep
/// (lane `l` runs the schedule `l` steps late, so the lanes differ).
pub fn time_square_schedule_batch<const L: usize>(model: &Arc<Model>, steps: usize) -> f64 {
    time_square_schedule_batch_with::<L>(model, steps, Simd::detect())
}

/// As [`time_square_schedule_batch`], with the substeps compiled for `simd`.
pub fn time_square_schedule_batch_with<const L: usize>(
    model: &Arc<Model>,
    steps: usize,
    simd: Simd,
) -> f64 {
    let mut batch: Batch<L> = Batch::new(Arc::clone(model));
    batch.set_simd(simd);
    let mut action = vec![0.0; batch.actuators().len()];
    let start = Instant::now();
    for t in 0..steps {
        for lane in 0..L {
            action.fill(square_action(t + lane));
            batch.set_lane_action(lane, &action);
        }
        batch.step();
    }
    start.elapsed().as_secs_f64()
}

/// Substeps/s and steps/s of the square schedule on `model`, `runs` runs of `steps` steps.
pub fn physics_rates(label: &str, model: &Arc<Model>, steps: usize, runs: usize) -> Vec<Figure> {
    let times: Vec<f64> = (0..runs)
        .map(|_| time_square_schedule(model, steps))
        .collect();
    vec![
        Figure::new(
            format!("{label}: substeps per second"),
            "1/s",
            times
                .iter()
                .map(|t| (steps * SUBSTEPS_PER_STEP) as f64 / t)
                .collect(),
        ),
        Figure::new(
            format!("{label}: steps per second"),
            "1/s",
            times.iter().map(|t| steps as f64 / t).collect(),
        ),
    ]
}

/// Per-world substeps/s of the square schedule with 8 worlds in lockstep, for each
/// instruction set this processor has (the portable one always).
pub fn lockstep_physics_rates(
    label: &str,
    model: &Arc<Model>,
    steps: usize,
    runs: usize,
) -> Vec<Figure> {
    [Simd::Portable, Simd::Avx2, Simd::Avx512]
        .into_iter()
        .filter(|simd| simd.is_available())
        .map(|simd| {
            let rates = (0..runs)
                .map(|_| {
                    let time = time_square_schedule_batch_with::<8>(model, steps, simd);
                    (8 * steps * SUBSTEPS_PER_STEP) as f64 / time
                })
                .collect();
            Figure::new(
                format!("{label}: substeps per second per world, 8 in lockstep, {simd:?}"),
                "1/s",
                rates,
            )
        })
        .collect()
}

/// Fixed pseudo-random genomes (standard normal genes), the same on every run.
pub fn sample_genomes(count: usize, len: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = StdRng::seed_from_u64(seed);
    (0..count)
        .map(|_| (0..len).map(|_| StandardNormal.sample(&mut rng)).collect())
        .collect()
}

/// Single-thread episode latency (ms) of the evaluator's configuration, `runs` episodes.
pub fn episode_latency(evaluator: &Evaluator, runs: usize) -> Result<Figure, EvaluateError> {
    let genomes = sample_genomes(runs, evaluator.genome_len(), 7);
    let mut times = Vec::with_capacity(runs);
    for genome in &genomes {
        let start = Instant::now();
        evaluator.run(Job::one(genome))?;
        times.push(start.elapsed().as_secs_f64() * 1e3);
    }
    Ok(Figure::new("episode latency, one thread", "ms", times))
}

/// Single-thread time per episode (ms) when episodes run in lockstep in the widest batch
/// evolution uses ([`Lockstep::MAX_WIDTH`]), `runs` batches.
pub fn lockstep_episode_time(evaluator: &Evaluator, runs: usize) -> Result<Figure, EvaluateError> {
    let width = Lockstep::MAX_WIDTH;
    let genomes = sample_genomes(width, evaluator.genome_len(), 7);
    let refs: Vec<&[f64]> = genomes.iter().map(Vec::as_slice).collect();
    let mut times = Vec::with_capacity(runs);
    for _ in 0..runs {
        let start = Instant::now();
        evaluator.run(Job::many(&refs))?;
        times.push(start.elapsed().as_secs_f64() * 1e3 / width as f64);
    }
    Ok(Figure::new(
        format!("episode time, one thread, amortized over {width} in lockstep"),
        "ms",
        times,
    ))
}

/// Evaluations per second of a batch of `batch` genomes on a pool of `threads` threads,
/// cut into lockstep batches as `spikewalk evolve` cuts a generation.
pub fn evaluation_throughput(
    evaluator: &Evaluator,
    threads: usize,
    batch: usize,
    runs: usize,
) -> Result<Figure, EvaluateError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| EvaluateError::Pool(e.to_string()))?;
    let genomes = sample_genomes(batch, evaluator.genome_len(), 11);
    let refs: Vec<&[f64]> = genomes.iter().map(Vec::as_slice).collect();
    let chunks = lockstep_chunks(&refs, threads);
    let mut rates = Vec::with_capacity(runs);
    for _ in 0..runs {
        let start = Instant::now();
        pool.install(|| {
            chunks
                .par_iter()
                .map(|chunk| evaluator.run(Job::many(chunk)))
                .collect::<Result<Vec<_>, _>>()
        })?;
        rates.push(batch as f64 / start.elapsed().as_secs_f64());
    }
    Ok(Figure::new(
        format!("evaluations per second, {threads} thread(s)"),
        "1/s",
        rates,
    ))
}
