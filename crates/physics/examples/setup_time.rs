//! How long a world takes to set up (model, contact plan, first step), for large robots:
//! `cargo run --release -p spikewalk-physics --example setup_time -- WORLD.json ROBOT.json X,Y`.
//! Prints the time of each stage; the setup time of docs/performance.md's large robots.

use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

use spikewalk_physics::world::{Model, Scene};
use spikewalk_physics::Simulation;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [world, robot, at] = &args[..] else {
        eprintln!("usage: setup_time WORLD.json ROBOT.json X,Y");
        std::process::exit(2);
    };
    let (x, y) = at.split_once(',').expect("X,Y");
    let at = (x.parse().expect("X"), y.parse().expect("Y"));
    let start = Instant::now();
    let scene = Scene::load(Path::new(world), Path::new(robot), at).unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(1);
    });
    let loaded = start.elapsed();
    let model = Arc::new(Model::build(&scene));
    let built = start.elapsed();
    let mut sim = Simulation::new(Arc::clone(&model));
    let planned = start.elapsed();
    sim.substep();
    let stepped = start.elapsed();
    println!(
        "{} points: load {:.3} s, model {:.3} s, simulation (contact plan) {:.3} s, \
         first substep {:.3} s",
        model.point_count(),
        loaded.as_secs_f64(),
        (built - loaded).as_secs_f64(),
        (planned - built).as_secs_f64(),
        (stepped - planned).as_secs_f64()
    );
}
