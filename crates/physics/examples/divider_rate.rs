//! The divider's floor under an episode:
//! `cargo run --release -p spikewalk-physics --example divider_rate [-- WORLD.json ROBOT.json X,Y]`
//! (the Ubot on the paper's platform by default).
//!
//! Measures how fast this processor's divider does AVX-512 double-precision divisions and
//! square roots (eight independent chains, so the rate is throughput, not latency), counts
//! the exactly rounded ones a substep of the world needs (springs: one square root and
//! one division per movable edge and RK4 stage; RK4's combine: a division by 6 per
//! coordinate of every movable point), and prints the time they take in a 1000-step
//! episode: no schedule of the remaining work can bring an episode below it.

use std::path::Path;
use std::time::Instant;

use spikewalk_physics::constants::SUBSTEPS_PER_STEP;
use spikewalk_physics::world::{Model, Scene};

/// Vectors per timed run, per chain.
const ROUNDS: usize = 2_000_000;

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (world, robot, at) = match &args[..] {
        [] => ("robots/platform.json", "robots/ubot.json", (3, 1)),
        [world, robot, at] => {
            let at = at
                .split_once(',')
                .and_then(|(x, y)| Some((x.parse().ok()?, y.parse().ok()?)))
                .ok_or_else(|| anyhow::anyhow!("X,Y: expected two grid coordinates, got {at:?}"))?;
            (world.as_str(), robot.as_str(), at)
        }
        _ => anyhow::bail!("usage: divider_rate [WORLD.json ROBOT.json X,Y]"),
    };
    let scene = Scene::load(Path::new(world), Path::new(robot), at)?;
    let model = Model::build(&scene);
    let (points, edges) = model.dynamic_ranges();
    let edges: usize = edges.iter().map(|r| r.len()).sum();
    let unfixed = points
        .iter()
        .cloned()
        .flatten()
        .filter(|&p| !model.fixed[p])
        .count();
    let (roots, divisions) = (4 * edges, 4 * edges + 4 * unfixed);
    println!(
        "{world}, substep: {roots} square roots and {divisions} divisions \
         ({edges} movable edges x 4 stages; {unfixed} movable points x 4 coordinates)"
    );
    let Some((division_ns, root_ns)) = rates() else {
        anyhow::bail!("this processor has no AVX-512F: nothing to measure");
    };
    println!("divider: {division_ns:.3} ns per division, {root_ns:.3} ns per square root");
    let substep_ns = roots as f64 * root_ns + divisions as f64 * division_ns;
    let episode_ms = substep_ns * (1000 * SUBSTEPS_PER_STEP) as f64 * 1e-6;
    println!(
        "floor: {substep_ns:.0} ns per world-substep, {episode_ms:.1} ms per 1000-step episode"
    );
    Ok(())
}

/// Nanoseconds per double-precision division and per square root: the best of three runs.
#[cfg(target_arch = "x86_64")]
fn rates() -> Option<(f64, f64)> {
    if !std::arch::is_x86_feature_detected!("avx512f") {
        return None;
    }
    let values = (ROUNDS * 8 * 8) as f64;
    let best = |run: &dyn Fn() -> f64| (0..3).map(|_| run()).fold(f64::INFINITY, f64::min);
    // SAFETY: AVX-512F is available (checked above).
    let division = best(&|| unsafe { avx512::time(avx512::Op::Divide) });
    let root = best(&|| unsafe { avx512::time(avx512::Op::Root) });
    Some((division * 1e9 / values, root * 1e9 / values))
}

#[cfg(not(target_arch = "x86_64"))]
fn rates() -> Option<(f64, f64)> {
    None
}

#[cfg(target_arch = "x86_64")]
mod avx512 {
    use std::arch::x86_64::*;

    use super::{Instant, ROUNDS};

    pub enum Op {
        Divide,
        Root,
    }

    /// Seconds for `ROUNDS` rounds of eight independent chains of `op` on eight doubles.
    /// The root's chain adds 0.3 each time so that it does not settle on 1.0, whose
    /// significand is trivial; the divisions' operands stay ordinary.
    #[target_feature(enable = "avx512f")]
    pub fn time(op: Op) -> f64 {
        let mut chains: [__m512d; 8] = std::array::from_fn(|i| _mm512_set1_pd(1e300 + i as f64));
        let divisor = _mm512_set1_pd(1.000_000_1);
        let offset = _mm512_set1_pd(0.3);
        let start = Instant::now();
        for _ in 0..ROUNDS {
            for chain in &mut chains {
                *chain = match op {
                    Op::Divide => _mm512_div_pd(*chain, divisor),
                    Op::Root => _mm512_add_pd(_mm512_sqrt_pd(*chain), offset),
                };
            }
        }
        let seconds = start.elapsed().as_secs_f64();
        let sum = chains.iter().fold(0.0, |s, c| s + _mm512_reduce_add_pd(*c));
        std::hint::black_box(sum);
        seconds
    }
}
