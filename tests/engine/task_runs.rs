//! Runs on EvoGym's tasks (`Config::task`, `spikewalk evolve --task`): a task sets the
//! world, the placement, the episode length and the fitness (minus the episode's return), and
//! what cannot be evolved on is refused by name.

use spikewalk_engine::config::{Config, ConfigError};
use spikewalk_engine::evaluate::{Evaluator, Job};

use crate::support::lesion::snn_genome;

/// The paper's preset on the task `name`.
fn on_task(name: &str) -> Config {
    let mut config = Config::builtin("paper").unwrap();
    config.set_task(name, "test").unwrap();
    config
}

/// The error of the config text `text`, as one line.
fn refusal(text: &str) -> String {
    let error: ConfigError = Config::from_json_str(text, "task.json").unwrap_err();
    error.to_string()
}

#[test]
fn a_task_sets_its_world_placement_and_episode_length() {
    let config = on_task("Walker-v0");
    assert_eq!(config.task.as_deref(), Some("Walker-v0"));
    assert_eq!(config.world.to_str(), Some("worlds/evogym/Walker-v0.json"));
    assert_eq!(config.at, [1, 1]);
    assert_eq!(config.steps, 500);
    config.validate("test").unwrap();

    let from_file = Config::from_json_str(r#"{"task": "Walker-v0", "steps": 40}"#, "t").unwrap();
    assert_eq!(from_file.world, config.world);
    assert_eq!(
        from_file.steps, 40,
        "a file's own steps shorten the episode"
    );
    let stored = Config::from_json_str(&from_file.to_json_pretty(), "stored").unwrap();
    assert_eq!(
        stored, from_file,
        "a stored task config reads back as it was"
    );
}

#[test]
fn the_platform_task_by_name_is_the_presets_own_run() {
    let mut config = Config::builtin("paper").unwrap();
    config.world = "elsewhere.json".into();
    config.set_task("UbotPlatform-v0", "test").unwrap();
    assert_eq!(config, Config::builtin("paper").unwrap());
}

#[test]
fn a_task_with_its_own_world_placement_or_longer_episodes_is_refused() {
    let error = refusal(r#"{"task": "Walker-v0", "world": "robots/platform.json"}"#);
    assert!(
        error.contains("with a task, leave the world out"),
        "{error}"
    );
    let error = refusal(r#"{"task": "Walker-v0", "at": [3, 1]}"#);
    assert!(
        error.contains("with a task, leave the placement out"),
        "{error}"
    );
    let error = refusal(r#"{"task": "Walker-v0", "steps": 501}"#);
    assert!(error.contains("more than the 500 steps"), "{error}");

    let mut config = on_task("Jumper-v0");
    config.world = "robots/platform.json".into();
    let error = config.validate("command line").unwrap_err().to_string();
    assert!(error.contains("runs on its own world"), "{error}");
}

#[test]
fn pruning_on_a_task_needs_its_own_threshold() {
    let error = refusal(r#"{"task": "Walker-v0", "optimizer": {"pruning": {"after": 5}}}"#);
    assert!(error.contains("optimizer.pruning.threshold"), "{error}");
    assert!(
        error.contains("the default 50 is a fitness of the platform"),
        "{error}"
    );
    let given = r#"{"task": "Walker-v0", "optimizer": {"pruning": {"threshold": -0.5}}}"#;
    let config = Config::from_json_str(given, "t").unwrap();
    assert_eq!(config.optimizer.pruning.unwrap().threshold, -0.5);
}

#[test]
fn unknown_tasks_and_those_drawn_per_episode_are_refused_by_name() {
    let error = refusal(r#"{"task": "Walker-v9"}"#);
    assert!(error.contains("unknown task \"Walker-v9\""), "{error}");
    assert!(
        error.contains("Climber-v2"),
        "the known ones are listed: {error}"
    );
    for name in ["Catcher-v0", "BidirectionalWalker-v0"] {
        let error = refusal(&format!(r#"{{"task": "{name}"}}"#));
        assert!(error.contains(name), "{error}");
        assert!(error.contains("not supported yet"), "{error}");
    }
}

/// numpy's `mean(x * 0.1)` over a point array: scaled, then added in order.
fn mean_scaled(xs: &[f64]) -> f64 {
    let mut scaled = xs.iter().map(|x| x * 0.1);
    let first = scaled.next().unwrap();
    scaled.fold(first, |sum, x| sum + x) / xs.len() as f64
}

#[test]
fn an_episode_on_walker_v0_scores_minus_its_return() {
    let mut config = on_task("Walker-v0");
    config.steps = 60;
    let evaluator = Evaluator::new(&config).unwrap();
    let genome = snn_genome(3);
    let outcome = evaluator.run(Job::one(&genome).record()).unwrap().remove(0);
    let record = outcome.record.as_ref().unwrap();
    // Walker-v0's reward, from the positions the episode went through: the step's gain of
    // the robot's mean x in EvoGym's units, less 3 where the self-collision test fired.
    let mut total = 0.0;
    for t in 0..outcome.steps_taken {
        let gain = mean_scaled(record.positions(t + 1).0) - mean_scaled(record.positions(t).0);
        total += if record.self_collision[t] {
            gain - 3.0
        } else {
            gain
        };
    }
    assert_eq!(outcome.fitness.to_bits(), (-total).to_bits());
    assert!(total != 0.0, "the robot moved");
}

#[test]
fn a_task_that_adds_objects_in_code_builds_them_into_the_world() {
    let evaluator = Evaluator::new(&on_task("Traverser-v0")).unwrap();
    let names: Vec<&str> = evaluator
        .model()
        .objects
        .iter()
        .map(|object| object.name.as_str())
        .collect();
    assert!(names.contains(&"robot"), "{names:?}");
    assert_eq!(
        names.iter().filter(|n| n.starts_with("block_")).count(),
        27,
        "Traverser-v0's blocks: {names:?}"
    );
}
