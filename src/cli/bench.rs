//! `spikewalk bench`: how fast the simulator and the evaluation pipeline run on this machine.

use std::path::Path;
use std::sync::Arc;

use anyhow::Context;
use clap::Args;
use serde::Serialize;

use spikewalk_engine::bench::{
    episode_latency, evaluation_throughput, lockstep_episode_time, lockstep_physics_rates,
    physics_rates, Figure,
};
use spikewalk_engine::config::Config;
use spikewalk_engine::evaluate::Evaluator;
use spikewalk_engine::physics::Lockstep;
use spikewalk_engine::world::{Model, Scene};
use spikewalk_viz::bench::replay_wall_times;

/// Arguments of `spikewalk bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Print the figures as JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Timed runs per figure (the median is reported).
    #[arg(long, default_value_t = 5, value_name = "N")]
    pub runs: usize,
    /// Preset whose episodes are timed.
    #[arg(long, default_value = "paper", value_name = "NAME|FILE")]
    pub preset: String,
    /// Larger robot for the physics figures ("large robot"), placed at (3, 1) on the
    /// preset's world.
    #[arg(
        long,
        default_value = "assets/bench/large_robot.json",
        value_name = "FILE"
    )]
    pub large_robot: std::path::PathBuf,
}

#[derive(Debug, Serialize)]
struct Report {
    spikewalk_version: &'static str,
    threads_available: usize,
    figures: Vec<Figure>,
    peak_memory_kib: Option<u64>,
}

/// Peak resident memory of this process (Linux `VmHWM`), if the system reports it.
fn peak_memory_kib() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// Runs the command.
pub fn run(args: BenchArgs) -> anyhow::Result<()> {
    anyhow::ensure!(args.runs > 0, "--runs must be at least 1");
    let config = Config::from_preset_arg(&args.preset)?;
    let evaluator = Evaluator::new(&config)?;
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let large_scene = Scene::load(&config.world, Path::new(&args.large_robot), (3, 1))
        .with_context(|| "the larger robot for the physics figures")?;
    let large = Arc::new(Model::build(&large_scene));

    let mut figures = Vec::new();
    let progress = |what: &str| {
        if !args.json {
            eprintln!("measuring {what} ...");
        }
    };
    progress("physics");
    let large_label = "large robot";
    figures.extend(physics_rates("Ubot", evaluator.model(), 1000, args.runs));
    figures.extend(lockstep_physics_rates(
        "Ubot",
        evaluator.model(),
        1000,
        args.runs,
    ));
    figures.extend(physics_rates(large_label, &large, 1000, args.runs));
    figures.extend(lockstep_physics_rates(large_label, &large, 1000, args.runs));
    progress("episodes");
    figures.push(episode_latency(&evaluator, args.runs)?);
    figures.push(lockstep_episode_time(&evaluator, args.runs)?);
    // Whole lockstep batches of the widest width per thread for every thread count
    // measured, so that the speed-up compares like with like.
    let batch = Lockstep::MAX_WIDTH * threads.max(2);
    progress("evaluation throughput");
    figures.push(evaluation_throughput(&evaluator, 1, batch, args.runs)?);
    if threads > 1 {
        figures.push(evaluation_throughput(
            &evaluator, threads, batch, args.runs,
        )?);
    }
    progress("replay with and without recording");
    let rrd = std::env::temp_dir().join(format!("spikewalk-bench-{}.rrd", std::process::id()));
    let replays = replay_wall_times(&evaluator, &rrd, args.runs);
    let _ = std::fs::remove_file(&rrd);
    figures.extend(replays?);
    let report = Report {
        spikewalk_version: env!("CARGO_PKG_VERSION"),
        threads_available: threads,
        figures,
        peak_memory_kib: peak_memory_kib(),
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(());
    }
    println!(
        "spikewalk {} on {} thread(s); medians of {} runs (preset {})",
        report.spikewalk_version, threads, args.runs, args.preset
    );
    for figure in &report.figures {
        println!(
            "{:<68} {:>12.1} {}",
            figure.name, figure.median, figure.unit
        );
    }
    let throughput = |threads: usize| {
        report
            .figures
            .iter()
            .find(|f| f.name == format!("evaluations per second, {threads} thread(s)"))
            .map(|f| f.median)
    };
    if let (Some(one), Some(all)) = (throughput(1), throughput(threads)) {
        if threads > 1 {
            println!(
                "{:<68} {:>12.2} x",
                "parallel speed-up (all threads / one thread)",
                all / one
            );
        }
    }
    let median = |name: &str| {
        report
            .figures
            .iter()
            .find(|f| f.name.starts_with(name))
            .map(|f| f.median)
    };
    if let (Some(alone), Some(lockstep)) = (
        median("episode latency, one thread"),
        median("episode time, one thread, amortized over"),
    ) {
        println!(
            "{:<68} {:>12.2} x",
            "lockstep speed-up (one at a time / amortized)",
            alone / lockstep
        );
    }
    if let Some(rate) = throughput(threads) {
        let episodes = 30.0 * 100.0 * 12.0;
        println!(
            "{:<68} {:>12.1} min",
            "paper experiment (30 x 100 x 12 episodes) at that rate",
            episodes / rate / 60.0
        );
    }
    if let Some(kib) = report.peak_memory_kib {
        println!("{:<68} {:>12.1} MiB", "peak memory", kib as f64 / 1024.0);
    }
    Ok(())
}
