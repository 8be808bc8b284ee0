//! Time per step of a robot on any world, under random actions:
//! `cargo run --release -p spikewalk-physics --example world_rate -- WORLD.json ROBOT.json X,Y [STEPS] [RUNS]`.
//! Prints the median, min and max over the runs of the wall time per `step` (30 substeps),
//! setup excluded; the actions are uniform in [0.6, 1.6] from a fixed generator, so two
//! builds time the same trajectory.

use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

use spikewalk_physics::world::{Model, Scene};
use spikewalk_physics::Simulation;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() < 3 {
        eprintln!("usage: world_rate WORLD.json ROBOT.json X,Y [STEPS] [RUNS]");
        std::process::exit(2);
    }
    let parse = |i: usize, default: usize| -> usize {
        args.get(i).map_or(default, |s| {
            s.parse().unwrap_or_else(|_| {
                eprintln!("argument {}: expected a count, got {s:?}", i + 1);
                std::process::exit(2)
            })
        })
    };
    let Some((at, steps, runs)) = args[2]
        .split_once(',')
        .and_then(|(x, y)| Some((x.parse().ok()?, y.parse().ok()?)))
        .map(|at| (at, parse(3, 500), parse(4, 5).max(1)))
    else {
        eprintln!("X,Y: expected two grid coordinates, got {:?}", args[2]);
        std::process::exit(2);
    };
    let scene = Scene::load(Path::new(&args[0]), Path::new(&args[1]), at).unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(1);
    });
    let model = Arc::new(Model::build(&scene));
    let mut per_step: Vec<f64> = (0..runs)
        .map(|run| {
            let mut sim = Simulation::new(Arc::clone(&model));
            let n = sim.model().objects.iter().map(|o| o.actuators.len()).sum();
            // xorshift64*: the same actions in every build.
            let mut state = 0x9E37_79B9_7F4A_7C15u64 ^ run as u64;
            let mut uniform = || {
                state ^= state >> 12;
                state ^= state << 25;
                state ^= state >> 27;
                let bits = state.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11;
                0.6 + bits as f64 / (1u64 << 53) as f64
            };
            let actions: Vec<Vec<f64>> = (0..steps)
                .map(|_| (0..n).map(|_| uniform()).collect())
                .collect();
            let start = Instant::now();
            for action in &actions {
                sim.set_action(action).expect("one target per actuator");
                sim.step();
            }
            start.elapsed().as_secs_f64() * 1e3 / steps as f64
        })
        .collect();
    per_step.sort_by(f64::total_cmp);
    println!(
        "{}: {:.4} ms per step (median of {runs}; {:.4}-{:.4}), {} points",
        args[0],
        per_step[runs / 2],
        per_step[0],
        per_step[runs - 1],
        model.point_count()
    );
}
