//! A run's identity, and its populations' seeds: a digest of everything that determines its results, kept in the
//! manifest and the checkpoint, so that a checkpoint, manifest or CSV file of another run
//! is never continued by mistake (a file copied from another directory, a mixed-up task).
//!
//! The digest covers the resolved configuration without `optimizer.generations` (a resumed
//! run may be given more), every population's seed and the robot and world files' content.
//! It holds no time, host or random id: the tasks of a job array and a single process
//! running all populations of the same configuration have the same identity, so a merged
//! run stays byte-identical to a single one.

use serde::Serialize;
use serde_json::Value;

use crate::config::Config;
use crate::optim::RngMode;
use crate::stored_scene::{sha256_hex, StoredScene};

/// The optimizer seed of population `index` in a run with base seed `base_seed`.
pub fn population_seed(base_seed: u64, index: usize) -> u64 {
    RngMode::default().derive_seed(base_seed, index as u64)
}

/// What the identity digest is taken over, in a fixed field order.
#[derive(Serialize)]
struct IdentityInput<'a> {
    config: Value,
    population_seeds: Vec<u64>,
    world_sha256: &'a str,
    robot_sha256: &'a str,
}

/// The identity of the run of `config` over the files `scene`: 64 hex digits (SHA-256).
pub fn run_identity(config: &Config, scene: &StoredScene) -> String {
    let mut config_value = serde_json::to_value(config).expect("a Config always serialises");
    if let Some(optimizer) = config_value
        .get_mut("optimizer")
        .and_then(Value::as_object_mut)
    {
        optimizer.remove("generations");
    }
    let input = IdentityInput {
        config: config_value,
        population_seeds: (0..config.optimizer.populations)
            .map(|index| population_seed(config.optimizer.seed, index))
            .collect(),
        world_sha256: &scene.world.sha256,
        robot_sha256: &scene.robot.sha256,
    };
    let bytes = serde_json::to_vec(&input).expect("the identity input always serialises");
    sha256_hex(&bytes)
}

/// A short form of an identity for messages (its first 12 digits).
pub fn short(identity: &str) -> &str {
    identity.get(..12).unwrap_or(identity)
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;

    fn paper_scene() -> (Config, StoredScene) {
        let config = Config::builtin("paper").unwrap();
        let scene = StoredScene::read(&config.world, &config.robot).unwrap();
        (config, scene)
    }

    #[test]
    fn the_identity_is_deterministic_and_ignores_the_generation_count() {
        let (config, scene) = paper_scene();
        let id = run_identity(&config, &scene);
        assert_eq!(id.len(), 64);
        assert_eq!(id, run_identity(&config.clone(), &scene.clone()));
        let mut longer = config.clone();
        longer.optimizer.generations = 500;
        assert_eq!(run_identity(&longer, &scene), id);
    }

    #[test]
    fn seed_popsize_steps_and_robot_content_change_the_identity() {
        let (config, scene) = paper_scene();
        let id = run_identity(&config, &scene);
        let mut other = config.clone();
        other.optimizer.seed += 1;
        assert_ne!(run_identity(&other, &scene), id);
        let mut other = config.clone();
        other.optimizer.popsize += 1;
        assert_ne!(run_identity(&other, &scene), id);
        let mut other = config.clone();
        other.steps += 1;
        assert_ne!(run_identity(&other, &scene), id);
        let mut edited = scene.clone();
        edited.robot = crate::stored_scene::StoredFile::from_text(
            Path::new("robots/ubot.json"),
            format!("{} ", scene.robot.text),
        );
        assert_ne!(run_identity(&config, &edited), id);
    }
}
