//! Quick timing of the physics alone (the square schedule on the Ubot), for profiling work:
//! `cargo run --example physics_timing [STEPS] [RUNS]`. `spikewalk bench` is the full report.

use std::path::Path;
use std::sync::Arc;

use spikewalk::bench::{median, time_square_schedule};
use spikewalk::world::{Model, Scene};

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let steps: usize = args.next().map(|s| s.parse()).transpose()?.unwrap_or(1000);
    let runs: usize = args.next().map(|s| s.parse()).transpose()?.unwrap_or(7);
    let scene = Scene::load(
        Path::new("robots/platform.json"),
        Path::new("robots/ubot.json"),
        (3, 1),
    )?;
    let model = Arc::new(Model::build(&scene));
    let times: Vec<f64> = (0..runs)
        .map(|_| time_square_schedule(&model, steps) * 1e3)
        .collect();
    println!(
        "{steps} steps: median {:.2} ms over {runs} runs ({:.1} us per step)",
        median(&times),
        median(&times) * 1e3 / steps as f64
    );
    Ok(())
}
