//! Shared helpers of the lesion tests: short-episode configurations of the shipped Ubot
//! world and seeded genomes whose networks are neither silent nor always on.

// Each test binary uses a different subset of these helpers.
#![allow(dead_code)]

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use spikewalk_engine::config::{Config, ControllerKind};
use spikewalk_engine::evaluate::Evaluator;

/// Steps of the tests' episodes: short, but long enough for the body to carry a disturbance.
pub const STEPS: usize = 240;

/// The Ubot's actuators.
pub const UBOT_ACTUATORS: usize = 8;

/// Genes per network of the default SNN (2 inputs, hidden [2]): three neurons of
/// `[w0, w1, theta]`.
pub const GENES_PER_NETWORK: usize = 9;

/// Offset of the output neuron's threshold within a network's genes.
pub const OUTPUT_THRESHOLD: usize = 8;

/// A built-in preset with `STEPS`-step episodes.
pub fn config(preset: &str) -> Config {
    let mut config = Config::builtin(preset).expect("built-in preset");
    config.steps = STEPS;
    config
}

/// The `paper` preset driven by open-loop sine waves centred in the action range.
pub fn sine_config() -> Config {
    let mut config = config("paper");
    config.controller = ControllerKind::Sine;
    config.sine_offset = 1.1;
    config
}

pub fn evaluator(config: &Config) -> Evaluator {
    Evaluator::new(config).expect("the shipped Ubot world loads")
}

/// An SNN genome with weights from N(0, 1)-like draws and thresholds in [0.5, 3], so the
/// networks fire sometimes (a threshold ≤ 0 would fire at every update).
pub fn snn_genome(seed: u64) -> Vec<f64> {
    let mut rng = StdRng::seed_from_u64(seed);
    (0..UBOT_ACTUATORS * 3)
        .flat_map(|_| {
            let w0 = rng.random_range(-1.5..1.5);
            let w1 = rng.random_range(-1.5..1.5);
            let theta = rng.random_range(0.5..3.0);
            [w0, w1, theta]
        })
        .collect()
}

/// A sine genome: per actuator a frequency in [0.5, 3], an amplitude in [0.3, 0.5] and a
/// phase in [0, 2π), so every wave moves inside the action range around 1.1.
pub fn sine_genome(seed: u64) -> Vec<f64> {
    let mut rng = StdRng::seed_from_u64(seed);
    (0..UBOT_ACTUATORS)
        .flat_map(|_| {
            [
                rng.random_range(0.5..3.0),
                rng.random_range(0.3..0.5),
                rng.random_range(0.0..std::f64::consts::TAU),
            ]
        })
        .collect()
}
