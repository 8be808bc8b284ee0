//! Checkpoints: an optimizer's full state (generator included) survives JSON and the
//! restored optimizer continues bit for bit (docs/optimizer.md §1, §5).

use crate::support::bits;
use spikewalk_engine::optim::functions::{rastrigin, sphere};
use spikewalk_engine::optim::rmhc::Mutation;
use spikewalk_engine::optim::{
    Cma, CmaOptions, EsKind, Initializer, Ipop, IpopConfig, Optimizer, OptimizerState, Rmhc,
    RmhcOptions, RngMode, SepCma,
};

/// Runs `opt` for `generations`, checkpointing through JSON after `stop_after` of them
/// plus `extra_asks` asks of the next, and checks that the original and the restored
/// copy ask the same candidates and end in the same state.
fn assert_bit_identical_continuation(
    mut original: Box<dyn Optimizer>,
    f: fn(&[f64]) -> f64,
    stop_after: usize,
    extra_asks: usize,
    generations: usize,
) {
    let evaluate = |opt: &mut dyn Optimizer, pending: Vec<Vec<f64>>| {
        let mut xs = pending;
        while xs.len() < opt.population_size() {
            xs.push(opt.ask());
        }
        let told: Vec<(Vec<f64>, f64)> = xs.into_iter().map(|x| (x.clone(), f(&x))).collect();
        opt.tell(&told).unwrap();
        told
    };
    for _ in 0..stop_after {
        evaluate(original.as_mut(), Vec::new());
    }
    let pending: Vec<Vec<f64>> = (0..extra_asks).map(|_| original.ask()).collect();

    let json = serde_json::to_string(&original.state()).unwrap();
    let mut restored = serde_json::from_str::<OptimizerState>(&json)
        .unwrap()
        .into_optimizer()
        .unwrap();
    assert_eq!(
        serde_json::to_string(&restored.state()).unwrap(),
        json,
        "state changed in the round trip"
    );

    for g in 0..generations {
        let a = evaluate(
            original.as_mut(),
            if g == 0 { pending.clone() } else { Vec::new() },
        );
        let b = evaluate(
            restored.as_mut(),
            if g == 0 { pending.clone() } else { Vec::new() },
        );
        let flat = |told: &[(Vec<f64>, f64)]| {
            bits(
                &told
                    .iter()
                    .flat_map(|(x, f)| x.iter().chain([f]))
                    .copied()
                    .collect::<Vec<_>>(),
            )
        };
        assert_eq!(
            flat(&a),
            flat(&b),
            "generation {g} after the restore differs"
        );
        assert_eq!(original.should_stop(), restored.should_stop());
    }
    assert_eq!(
        serde_json::to_string(&original.state()).unwrap(),
        serde_json::to_string(&restored.state()).unwrap()
    );
}

fn options(rng: RngMode) -> CmaOptions {
    CmaOptions {
        rng,
        ..CmaOptions::default()
    }
}

#[test]
fn cma_restored_from_json_continues_bit_identically() {
    for rng in [RngMode::Xoshiro256, RngMode::Numpy] {
        // n = 3 draws an odd number of normals per sample: numpy mode's cached normal is
        // part of the checkpoint.
        let opt = Cma::new(&[1.0, -2.0, 0.5], 0.5, 7, options(rng)).unwrap();
        assert_bit_identical_continuation(Box::new(opt), sphere, 5, 3, 20);
    }
}

#[test]
fn cma_restored_between_generations_keeps_its_cached_decomposition() {
    // should_stop() computes (and caches) the decomposition, which rebuilds C; a restored
    // copy must reuse it rather than decompose the rebuilt C again.
    let mut opt = Cma::new(&[1.0; 6], 0.8, 3, CmaOptions::default()).unwrap();
    for _ in 0..8 {
        let told: Vec<(Vec<f64>, f64)> = opt
            .ask_population()
            .into_iter()
            .map(|x| (x.clone(), sphere(&x)))
            .collect();
        opt.tell(&told).unwrap();
    }
    opt.should_stop();
    assert_bit_identical_continuation(Box::new(opt), sphere, 0, 0, 10);
}

#[test]
fn sep_cma_restored_from_json_continues_bit_identically() {
    for rng in [RngMode::Xoshiro256, RngMode::Numpy] {
        let opt = SepCma::new(&[1.0, -2.0, 0.5], 0.5, 7, options(rng)).unwrap();
        assert_bit_identical_continuation(Box::new(opt), sphere, 4, 5, 20);
    }
}

#[test]
fn rmhc_restored_from_json_continues_bit_identically() {
    for mutation in [Mutation::Resample, Mutation::Gaussian { sigma: 0.3 }] {
        let rmhc_options = RmhcOptions {
            mutation,
            force_one: true,
            rng: RngMode::Numpy,
            ..RmhcOptions::default()
        };
        let opt = Rmhc::new(Initializer::uniform_box(7, 0.0, 1.0), rmhc_options, 9).unwrap();
        assert_bit_identical_continuation(Box::new(opt), sphere, 30, 0, 200);
    }
}

#[test]
fn ipop_restored_from_json_continues_bit_identically_across_restarts() {
    let config = IpopConfig {
        kind: EsKind::Cma,
        sigma0: 1.0,
        options: CmaOptions::default(),
        initializer: Initializer::uniform_box(4, -3.0, 3.0),
    };
    let mut probe = Ipop::new(config.clone(), 5).unwrap();
    let mut generations = 0;
    while probe.instances().len() < 3 {
        let told: Vec<(Vec<f64>, f64)> = probe
            .ask_population()
            .into_iter()
            .map(|x| (x.clone(), rastrigin(&x)))
            .collect();
        probe.tell(&told).unwrap();
        generations += 1;
    }
    // Checkpoint in the middle of the run and continue past at least one more restart.
    let opt = Ipop::new(config, 5).unwrap();
    assert_bit_identical_continuation(Box::new(opt), rastrigin, generations / 2, 2, generations);
}

#[test]
fn infinite_fitness_survives_the_json_round_trip() {
    let mut opt = SepCma::new(&[0.0; 2], 1.0, 1, CmaOptions::default()).unwrap();
    let told: Vec<(Vec<f64>, f64)> = opt
        .ask_population()
        .into_iter()
        .enumerate()
        .map(|(i, x)| (x, if i == 0 { f64::NEG_INFINITY } else { f64::NAN }))
        .collect();
    opt.tell(&told).unwrap();
    let json = serde_json::to_string(&opt.state()).unwrap();
    assert!(
        json.contains("\"-inf\"") && json.contains("\"inf\""),
        "{json}"
    );
    let restored = serde_json::from_str::<OptimizerState>(&json).unwrap();
    assert_eq!(serde_json::to_string(&restored).unwrap(), json);
}

#[test]
fn a_state_with_mismatched_shapes_is_rejected_on_restore() {
    let opt = Cma::new(&[0.0; 3], 1.0, 1, CmaOptions::default()).unwrap();
    let mut state = serde_json::to_value(opt.state()).unwrap();
    state["cma"]["core"]["mean"] = vec![0.0; 4].into();
    let restored = serde_json::from_value::<OptimizerState>(state)
        .unwrap()
        .into_optimizer();
    assert!(restored.is_err());
}
