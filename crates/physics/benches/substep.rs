//! Micro benchmark of the substep, so that regressions show: `cargo bench --bench substep`.
//! One world alone and eight in lockstep (per world), on the Ubot world under EvoGym's
//! square schedule; each figure is the median of 15 samples of 3000 substeps.

use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

use spikewalk_physics::world::{Model, Scene};
use spikewalk_physics::{Batch, Simd, Simulation};

const SAMPLES: usize = 15;
const SUBSTEPS: usize = 3000;

fn time_substeps(mut substep: impl FnMut(usize)) -> f64 {
    for i in 0..SUBSTEPS {
        substep(i);
    }
    let samples: Vec<f64> = (0..SAMPLES)
        .map(|_| {
            let start = Instant::now();
            for i in 0..SUBSTEPS {
                substep(i);
            }
            start.elapsed().as_secs_f64() * 1e9 / SUBSTEPS as f64
        })
        .collect();
    // SAMPLES is odd: the middle value is the median.
    let mut samples = samples;
    samples.sort_by(f64::total_cmp);
    samples[SAMPLES / 2]
}

fn action(substep: usize, lane: usize) -> f64 {
    // The square schedule, 12 steps (360 substeps) per half period, lanes shifted.
    if ((substep / 30 + lane) / 12).is_multiple_of(2) {
        1.6
    } else {
        0.6
    }
}

fn main() {
    let scene = Scene::load(
        Path::new("robots/platform.json"),
        Path::new("robots/ubot.json"),
        (3, 1),
    )
    .expect("the shipped Ubot world loads");
    let model = Arc::new(Model::build(&scene));

    let mut sim = Simulation::new(Arc::clone(&model));
    let alone = time_substeps(|i| {
        if i % 30 == 0 {
            sim.set_action(&[action(i, 0); 8]).expect("8 actuators");
        }
        sim.substep();
    });
    println!("{:<44} {alone:7.0} ns", "substep, one world:");

    for simd in [Simd::Portable, Simd::Avx2, Simd::Avx512] {
        if !simd.is_available() {
            continue;
        }
        let mut batch: Batch<8> = Batch::new(Arc::clone(&model));
        batch.set_simd(simd);
        let per_batch = time_substeps(|i| {
            if i % 30 == 0 {
                for lane in 0..8 {
                    batch.set_lane_action(lane, &[action(i, lane); 8]);
                }
            }
            batch.substep();
        });
        let per_world = per_batch / 8.0;
        let label = format!("substep, 8 worlds in lockstep ({simd:?}):");
        println!(
            "{label:<44} {per_world:7.0} ns per world ({:.2}x one world)",
            alone / per_world
        );
    }
}
