//! Presets and config files (docs/control.md §12).

use std::path::PathBuf;

use spikewalk_engine::config::{
    BoundsRule, Config, ConfigError, ControllerKind, InitialMean, OptimizerKind, OutputSpikeDecay,
    PUBLISHED_GENE_BOUND, PUBLISHED_THRESHOLD_BOUND,
};
use spikewalk_engine::control::snn::HomeostasisMode;
use spikewalk_engine::control::SnnInput;
use spikewalk_engine::episode::FallPenalty;

const UBOT_ACTUATORS: usize = 8;

fn preset_file(name: &str) -> PathBuf {
    crate::support::root().join(format!("assets/presets/{name}.json"))
}

#[test]
fn paper_preset_has_the_spec_values() {
    let config = Config::builtin("paper").unwrap();
    assert_eq!(config.preset, "paper");
    assert_eq!(config.robot, PathBuf::from("robots/ubot.json"));
    assert_eq!(config.world, PathBuf::from("robots/platform.json"));
    assert_eq!(config.at, [3, 1]);
    assert_eq!(config.steps, 1000);
    assert_eq!(config.controller, ControllerKind::Snn);
    assert_eq!(config.snn_input, SnnInput::Corners);
    assert!(config.scale_inputs);
    assert_eq!(config.hidden_sizes, vec![2]);
    assert_eq!(config.control_every, 12);
    assert_eq!(config.spike_decay, 0.1);
    assert!(matches!(
        config.output_spike_decay,
        OutputSpikeDecay::Same(_)
    ));
    assert_eq!(config.output_decay(), 0.1);
    assert_eq!(config.fall_penalty, FallPenalty::None);
    assert!(!config.homeostasis.enabled);
    assert_eq!(config.optimizer.kind, OptimizerKind::Cma);
    assert_eq!(config.optimizer.popsize, 12);
    assert_eq!(config.optimizer.sigma, 1.0);
    assert_eq!(config.optimizer.initial_mean, InitialMean::Uniform(0.0));
    assert_eq!(config.optimizer.bounds, BoundsRule::None);
    assert_eq!(config.optimizer.populations, 30);
    assert_eq!(config.optimizer.generations, 100);
    assert_eq!(config.genome_len(UBOT_ACTUATORS).unwrap(), 72);
}

#[test]
fn exp_framework_preset_has_the_spec_values() {
    let config = Config::builtin("exp-framework").unwrap();
    assert_eq!(config.preset, "exp-framework");
    assert_eq!(config.snn_input, SnnInput::Corners);
    assert!(config.scale_inputs);
    assert_eq!(config.hidden_sizes, vec![2]);
    assert_eq!(config.control_every, 1);
    assert_eq!(config.steps, 1000);
    assert_eq!(config.spike_decay, 0.01);
    assert_eq!(config.output_spike_decay, OutputSpikeDecay::Fixed(0.01));
    assert_eq!(config.fall_penalty, FallPenalty::None);
    assert!(!config.homeostasis.enabled);
    assert_eq!(config.optimizer.kind, OptimizerKind::SepCma);
    assert_eq!(config.optimizer.popsize, 12);
    assert_eq!(config.optimizer.sigma, 1.0);
    assert_eq!(config.optimizer.bounds, BoundsRule::PublishedMod3);
    assert_eq!(config.optimizer.populations, 1);
    assert_eq!(config.optimizer.generations, 100);
    assert_eq!(config.genome_len(UBOT_ACTUATORS).unwrap(), 72);
}

#[test]
fn head_output_decay_stays_fixed_when_spike_decay_changes() {
    let config =
        Config::from_json_str(r#"{"preset": "exp-framework", "spike_decay": 0.1}"#, "test")
            .unwrap();
    let settings = config.snn_settings();
    assert_eq!((settings.hidden_decay, settings.output_decay), (0.1, 0.01));
    let paper = Config::from_json_str(r#"{"spike_decay": 0.2}"#, "test").unwrap();
    assert_eq!(paper.output_decay(), 0.2, "`same` follows spike_decay");
}

#[test]
fn preset_argument_resolves_names_and_files_alike() {
    for name in ["paper", "exp-framework"] {
        let by_name = Config::from_preset_arg(name).unwrap();
        let path = preset_file(name);
        let by_file = Config::from_preset_arg(path.to_str().unwrap()).unwrap();
        assert_eq!(by_name, by_file, "{name}");
    }
}

#[test]
fn missing_keys_take_the_paper_defaults() {
    let config = Config::from_json_str(r#"{"control_every": 1}"#, "test").unwrap();
    let paper = Config::builtin("paper").unwrap();
    assert_eq!(config.control_every, 1);
    assert_eq!(
        Config {
            control_every: paper.control_every,
            ..config
        },
        paper
    );
}

#[test]
fn nested_sections_merge_key_by_key() {
    let text = r#"{
        "preset": "exp-framework",
        "optimizer": {"popsize": 20},
        "homeostasis": {"enabled": true, "mode": "paper_literal"}
    }"#;
    let config = Config::from_json_str(text, "test").unwrap();
    let base = Config::builtin("exp-framework").unwrap();
    assert_eq!(config.optimizer.popsize, 20);
    assert_eq!(config.optimizer.kind, base.optimizer.kind);
    assert_eq!(config.optimizer.bounds, base.optimizer.bounds);
    assert!(config.homeostasis.enabled);
    assert_eq!(config.homeostasis.mode, HomeostasisMode::PaperLiteral);
    assert_eq!(config.homeostasis.window, base.homeostasis.window);
    assert_eq!(config.spike_decay, base.spike_decay);
}

#[test]
fn unknown_key_is_an_error_naming_the_key() {
    for (text, key) in [
        (r#"{"control_evry": 2}"#, "control_evry"),
        (r#"{"optimizer": {"popsiz": 2}}"#, "optimizer.popsiz"),
        (
            r#"{"homeostasis": {"enabled": true, "windw": 3}}"#,
            "homeostasis.windw",
        ),
    ] {
        let err = Config::from_json_str(text, "my.json").unwrap_err();
        let ConfigError::UnknownKey { key: found, .. } = &err else {
            panic!("expected an unknown-key error for {text}, got {err}");
        };
        assert_eq!(found, key);
        let message = err.to_string();
        assert!(
            message.contains("my.json") && message.contains(key),
            "{message}"
        );
    }
}

#[test]
fn builtin_preset_files_reject_unknown_keys_too() {
    // The structs themselves deny unknown fields, so a stored config with an extra key fails
    // even without the merge step's check.
    let mut value: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(preset_file("paper")).unwrap()).unwrap();
    value["extra"] = serde_json::json!(1);
    assert!(serde_json::from_value::<Config>(value).is_err());
}

#[test]
fn wrong_value_type_names_the_key() {
    let err = Config::from_json_str(r#"{"optimizer": {"popsize": "12"}}"#, "test").unwrap_err();
    let ConfigError::Value { key, .. } = &err else {
        panic!("expected a value error, got {err}");
    };
    assert_eq!(key, "optimizer.popsize");
    let err = Config::from_json_str(r#"{"snn_input": "four_corners"}"#, "test").unwrap_err();
    assert!(err.to_string().contains("snn_input"), "{err}");
}

#[test]
fn unknown_base_preset_and_invalid_values_are_rejected() {
    assert!(matches!(
        Config::from_json_str(r#"{"preset": "nature"}"#, "test"),
        Err(ConfigError::UnknownPreset { .. })
    ));
    for text in [
        r#"{"control_every": 0}"#,
        r#"{"hidden_sizes": [2, 0]}"#,
        r#"{"spike_decay": 1.5}"#,
        r#"{"homeostasis": {"band": [0.6, 0.2]}}"#,
        r#"{"optimizer": {"sigma": 0}}"#,
    ] {
        let err = Config::from_json_str(text, "test").unwrap_err();
        assert!(matches!(err, ConfigError::Invalid { .. }), "{text}: {err}");
    }
}

#[test]
fn resolved_config_round_trips_through_json() {
    let text = r#"{"preset": "exp-framework", "snn_input": "all_dist", "hidden_sizes": [3, 2],
                   "output_spike_decay": "same", "optimizer": {"initial_mean": [0.5, 1.0]}}"#;
    let config = Config::from_json_str(text, "test").unwrap();
    let again = Config::from_json_str(&config.to_json_pretty(), "round trip").unwrap();
    assert_eq!(config, again);
}

#[test]
fn genome_length_follows_input_kind_and_hidden_sizes() {
    // (overrides, Ubot genome length) from G = 8 · P.
    for (text, expected) in [
        (r#"{}"#, 72),
        (r#"{"snn_input": "all_dist"}"#, 152),
        (r#"{"hidden_sizes": []}"#, 24),
        (r#"{"hidden_sizes": [3]}"#, 8 * 13),
        (
            r#"{"snn_input": "all_dist", "hidden_sizes": [4, 2]}"#,
            8 * (32 + 10 + 3),
        ),
        (r#"{"controller": "sine"}"#, 24),
    ] {
        let config = Config::from_json_str(text, "test").unwrap();
        assert_eq!(
            config.genome_len(UBOT_ACTUATORS).unwrap(),
            expected,
            "{text}"
        );
    }
}

#[test]
fn published_bounds_hit_exactly_the_thresholds_of_the_nine_gene_layout() {
    let config = Config::builtin("exp-framework").unwrap();
    let bounds = config.gene_bounds(UBOT_ACTUATORS).unwrap().unwrap();
    assert_eq!(bounds.len(), 72);
    let shape = config.network_shape(UBOT_ACTUATORS).unwrap();
    let thresholds = shape.threshold_gene_indices(UBOT_ACTUATORS);
    for (gene, bound) in bounds.iter().enumerate() {
        let expected = if thresholds.contains(&gene) {
            PUBLISHED_THRESHOLD_BOUND
        } else {
            PUBLISHED_GENE_BOUND
        };
        assert_eq!(*bound, expected, "gene {gene}");
    }
}

#[test]
fn bounds_cover_the_actual_genome_and_aligned_follows_the_layout() {
    // HEAD sized the bounds for hidden [2] whatever the layout; ours follow the config.
    let text = r#"{"preset": "exp-framework", "hidden_sizes": [3]}"#;
    let mod3 = Config::from_json_str(text, "test").unwrap();
    let bounds = mod3.gene_bounds(UBOT_ACTUATORS).unwrap().unwrap();
    assert_eq!(bounds.len(), 8 * 13);
    let shape = mod3.network_shape(UBOT_ACTUATORS).unwrap();
    let thresholds = shape.threshold_gene_indices(UBOT_ACTUATORS);
    let misaligned = thresholds
        .iter()
        .filter(|&&gene| bounds[gene] != PUBLISHED_THRESHOLD_BOUND)
        .count();
    assert!(
        misaligned > 0,
        "the published rule misses thresholds of other layouts"
    );

    let aligned = Config::from_json_str(
        r#"{"preset": "exp-framework", "hidden_sizes": [3], "optimizer": {"bounds": "aligned"}}"#,
        "test",
    )
    .unwrap();
    let bounds = aligned.gene_bounds(UBOT_ACTUATORS).unwrap().unwrap();
    for (gene, bound) in bounds.iter().enumerate() {
        assert_eq!(bound[0] == 0.0, thresholds.contains(&gene), "gene {gene}");
    }
    assert_eq!(
        Config::builtin("paper").unwrap().gene_bounds(8).unwrap(),
        None
    );
}

#[test]
fn initial_mean_expands_to_the_genome_or_checks_its_length() {
    let uniform = Config::from_json_str(r#"{"optimizer": {"initial_mean": 0.5}}"#, "t").unwrap();
    assert_eq!(uniform.initial_mean(UBOT_ACTUATORS).unwrap(), vec![0.5; 72]);
    let short = Config::from_json_str(r#"{"optimizer": {"initial_mean": [1, 2]}}"#, "t").unwrap();
    let err = short.initial_mean(UBOT_ACTUATORS).unwrap_err();
    assert!(matches!(
        err,
        ConfigError::InitialMeanLength {
            expected: 72,
            found: 2,
            ..
        }
    ));
}
