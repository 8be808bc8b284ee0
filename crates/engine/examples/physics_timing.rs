//! Quick timing of the physics alone (the square schedule on the Ubot), for profiling work:
//! `cargo run --example physics_timing [STEPS] [RUNS] [LANES]`, LANES one of 1, 2, 4, 8, 16
//! (worlds stepped in lockstep). `spikewalk bench` is the full report.

use std::path::Path;
use std::sync::Arc;

use spikewalk_engine::bench::{median, time_square_schedule, time_square_schedule_batch};
use spikewalk_engine::world::{Model, Scene};

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let steps: usize = args.next().map(|s| s.parse()).transpose()?.unwrap_or(1000);
    let runs: usize = args.next().map(|s| s.parse()).transpose()?.unwrap_or(7);
    let lanes: usize = args.next().map(|s| s.parse()).transpose()?.unwrap_or(1);
    let scene = Scene::load(
        Path::new("robots/platform.json"),
        Path::new("robots/ubot.json"),
        (3, 1),
    )?;
    let model = Arc::new(Model::build(&scene));
    let time = |model: &Arc<Model>| match lanes {
        1 => time_square_schedule(model, steps),
        2 => time_square_schedule_batch::<2>(model, steps),
        4 => time_square_schedule_batch::<4>(model, steps),
        8 => time_square_schedule_batch::<8>(model, steps),
        16 => time_square_schedule_batch::<16>(model, steps),
        _ => f64::NAN,
    };
    anyhow::ensure!(time(&model).is_finite(), "LANES must be 1, 2, 4, 8 or 16");
    let times: Vec<f64> = (0..runs).map(|_| time(&model) * 1e3).collect();
    let per_world = median(&times) / lanes as f64;
    println!(
        "{steps} steps x {lanes} worlds: median {:.2} ms over {runs} runs, {per_world:.2} ms \
         per world ({:.1} us per world-step)",
        median(&times),
        per_world * 1e3 / steps as f64
    );
    Ok(())
}
