//! IPOP restarts (docs/optimizer.md §6): each restart doubles λ, resets σ, draws a fresh
//! mean and seed, and the best over all restarts is kept.

use crate::support::generation;
use spikewalk_engine::optim::functions::rastrigin;
use spikewalk_engine::optim::{
    CmaOptions, EsKind, Initializer, Ipop, IpopConfig, Optimizer, OptimizerState,
};

fn config(kind: EsKind, population_size: Option<usize>) -> IpopConfig {
    IpopConfig {
        kind,
        sigma0: 1.0,
        options: CmaOptions {
            population_size,
            ..CmaOptions::default()
        },
        initializer: Initializer::uniform_box(10, -3.0, 3.0),
    }
}

/// Runs until `evaluations` are spent, returning the lowest fitness told.
fn run(ipop: &mut Ipop, evaluations: u64) -> f64 {
    let mut spent = 0;
    let mut lowest = f64::INFINITY;
    while spent < evaluations {
        let told = generation(ipop, rastrigin);
        spent += told.len() as u64;
        lowest = told.iter().map(|p| p.1).fold(lowest, f64::min);
    }
    lowest
}

#[test]
fn ipop_restarts_double_the_population() {
    for (kind, lambda0) in [(EsKind::Cma, 10), (EsKind::Cma, 12), (EsKind::SepCma, 10)] {
        let mut ipop = Ipop::new(config(kind, Some(lambda0)), 3).unwrap();
        run(&mut ipop, 40_000);
        let instances = ipop.instances();
        assert!(
            instances.len() >= 3,
            "{kind}: only {} instances",
            instances.len()
        );
        for (k, record) in instances.iter().enumerate() {
            assert_eq!(record.population_size, lambda0 << k, "{kind}: instance {k}");
        }
        assert_eq!(ipop.population_size(), lambda0 << (instances.len() - 1));
        for record in &instances[..instances.len() - 1] {
            assert!(
                record.stop.is_some(),
                "{kind}: an instance ended without a stop criterion"
            );
            assert_eq!(
                record.evaluations,
                record.generations * record.population_size as u64
            );
        }
        let generations: u64 = instances.iter().map(|r| r.generations).sum();
        assert_eq!(generations, ipop.generation());
        let mut seeds: Vec<u64> = instances.iter().map(|r| r.seed).collect();
        seeds.sort_unstable();
        seeds.dedup();
        assert_eq!(
            seeds.len(),
            instances.len(),
            "{kind}: restarts reused a seed"
        );
    }
}

#[test]
fn default_first_population_is_the_library_default() {
    let ipop = Ipop::new(config(EsKind::Cma, None), 1).unwrap();
    assert_eq!(ipop.population_size(), 10);
}

#[test]
fn a_restart_resets_sigma_and_draws_a_new_mean_in_the_initial_box() {
    let mut ipop = Ipop::new(config(EsKind::Cma, None), 8).unwrap();
    run(&mut ipop, 2_000);
    let old_mean = ipop.current().mean().to_vec();
    assert_ne!(ipop.current().sigma(), 1.0);
    ipop.restart().unwrap();
    assert_eq!(ipop.current().sigma(), 1.0);
    assert_eq!(ipop.current().generation(), 0);
    let new_mean = ipop.current().mean();
    assert_ne!(new_mean, old_mean.as_slice());
    assert!(new_mean.iter().all(|m| (-3.0..3.0).contains(m)));
    assert_eq!(ipop.instances().last().unwrap().population_size, 20);
    assert_eq!(
        ipop.instances()[0].stop,
        None,
        "a caller's restart records no criterion"
    );
}

#[test]
fn ipop_keeps_the_best_solution_over_all_restarts() {
    let mut ipop = Ipop::new(config(EsKind::Cma, None), 4).unwrap();
    let lowest = run(&mut ipop, 30_000);
    assert!(ipop.instances().len() > 1);
    let best = ipop.best().unwrap();
    assert_eq!(best.fitness, lowest);
    assert_eq!(rastrigin(&best.x), best.fitness);
}

#[test]
fn the_first_instance_is_the_plain_run_for_the_same_seed() {
    let config = config(EsKind::SepCma, Some(12));
    let ipop = Ipop::new(config.clone(), 6).unwrap();
    let plain = config.first_instance(6).unwrap();
    assert_eq!(
        serde_json::to_string(&ipop.current().state()).unwrap(),
        serde_json::to_string(&plain.state()).unwrap()
    );
    assert!(matches!(plain.state(), OptimizerState::SepCma(_)));
}
