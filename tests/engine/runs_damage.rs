//! Run files that are old, damaged or hostile are either used correctly or refused naming the
//! file and the line: a run written at 5f515d9 resumes and its pruned best genome loads;
//! `merge` and `replay`'s best-of-generation never skip or trust a damaged row; a manifest
//! with an absurd population count, a preset with a duplicate key or a NaN, a CSV generation
//! of 1e300, or a population count of 2^64-1 are refused before any work or allocation.

use std::fs;
use std::path::Path;
use std::sync::atomic::AtomicBool;

use crate::support::{data, evolution_settings, fresh_dir, small_evolution_config};
use spikewalk_engine::config::{Config, ConfigError, PruningConfig};
use spikewalk_engine::evaluate::Job;
use spikewalk_engine::evolve::{Evolution, EvolutionSettings, NoObserver, RunStatus};
use spikewalk_engine::optim::OptimizerKind;
use spikewalk_engine::runs::genome_source::{best_of_generation, GenomeSource};
use spikewalk_engine::runs::{merge, Manifest, RunError};

fn copy_dir(from: &Path, to: &Path) {
    fs::create_dir_all(to).unwrap();
    for entry in fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        if entry.file_type().unwrap().is_file() {
            fs::copy(entry.path(), to.join(entry.file_name())).unwrap();
        }
    }
}

fn run_to_end(settings: EvolutionSettings) {
    Evolution::create(settings)
        .unwrap()
        .run(&mut NoObserver, &AtomicBool::new(false))
        .unwrap();
}

#[test]
fn a_pruned_run_written_at_5f515d9_resumes_to_the_files_it_would_have_written() {
    let fixture = data("run-5f515d9");
    let dir = fresh_dir("damage-old-run");
    copy_dir(&fixture, &dir);
    let mut config = Evolution::stored_config(&dir, None).unwrap();
    assert!(
        config.optimizer.pruning.is_some(),
        "the fixture is a pruned run"
    );
    config.optimizer.generations = 3;
    let outcome = Evolution::resume(evolution_settings(&config, &dir, 2))
        .unwrap()
        .run(&mut NoObserver, &AtomicBool::new(false))
        .unwrap();
    assert_eq!(outcome.status, RunStatus::Complete);
    for name in ["summary.csv", "run_0.csv", "run_1.csv", "best.json"] {
        assert_eq!(
            fs::read_to_string(dir.join(name)).unwrap(),
            fs::read_to_string(fixture.join("resumed-to-3").join(name)).unwrap(),
            "{name} differs from the one 5f515d9 wrote for 3 generations"
        );
    }
}

#[test]
fn a_pruned_runs_best_genome_loads_and_reproduces_its_fitness() {
    let path = data("run-5f515d9/best.json");
    let source = GenomeSource::load(&path, None, None).unwrap();
    assert!(source.config.optimizer.pruning.is_some());
    let evaluator = source.evaluator().unwrap().evaluator;
    let outcome = evaluator.run(Job::one(&source.genome)).unwrap().remove(0);
    let stored: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(&path).unwrap()).unwrap();
    assert_eq!(outcome.fitness, stored["fitness"].as_f64().unwrap());

    // The documented preset form of pruning is a preset like any other.
    let preset = r#"{"optimizer": {"pruning": {"after": 30, "threshold": 50}}}"#;
    let config = Config::from_json_str(preset, "pruning.json").unwrap();
    let pruning = config.optimizer.pruning.unwrap();
    assert_eq!((pruning.after, pruning.threshold), (30, 50.0));
    // Given in part, or empty, it is on, with the defaults for what it leaves out.
    let partial =
        Config::from_json_str(r#"{"optimizer": {"pruning": {"after": 5}}}"#, "part.json").unwrap();
    let pruning = partial.optimizer.pruning.unwrap();
    assert_eq!((pruning.after, pruning.threshold), (5, 50.0));
    let empty = Config::from_json_str(r#"{"optimizer": {"pruning": {}}}"#, "empty.json").unwrap();
    assert_eq!(empty.optimizer.pruning, Some(PruningConfig::DEFAULT));
    // An optional section given as null means its default, none.
    let config = Config::from_json_str(r#"{"optimizer": {"pruning": null}}"#, "null.json").unwrap();
    assert!(config.optimizer.pruning.is_none());
    // Inside it, unknown keys are still refused by name.
    let error = Config::from_json_str(r#"{"optimizer": {"pruning": {"afterr": 3}}}"#, "typo.json")
        .unwrap_err();
    assert!(
        error.to_string().contains("optimizer.pruning.afterr"),
        "{error}"
    );
}

#[test]
fn a_preset_with_a_duplicate_key_or_a_nan_is_refused_naming_it() {
    let duplicate =
        Config::from_json_str(r#"{"steps": 100, "steps": 200}"#, "dup.json").unwrap_err();
    assert!(
        duplicate
            .to_string()
            .contains("the key `steps` appears twice"),
        "{duplicate}"
    );
    let nested = Config::from_json_str(r#"{"optimizer": {"sigma": 1, "sigma": 2}}"#, "dup.json")
        .unwrap_err();
    assert!(
        nested.to_string().contains("the key `sigma` appears twice"),
        "{nested}"
    );
    let nan = Config::from_json_str(r#"{"spike_decay": NaN}"#, "nan.json").unwrap_err();
    assert!(
        matches!(nan, ConfigError::NonFinite { .. })
            && nan
                .to_string()
                .contains("NaN at line 1 column 17 (`spike_decay`)"),
        "{nan}"
    );
    let infinite =
        Config::from_json_str(r#"{"optimizer": {"sigma": -Infinity}}"#, "inf.json").unwrap_err();
    assert!(
        infinite.to_string().contains("(`optimizer.sigma`)"),
        "{infinite}"
    );
}

#[test]
fn a_genome_file_with_a_nan_setting_names_the_setting_not_the_fitness() {
    let text = fs::read_to_string(data("run-5f515d9/best.json"))
        .unwrap()
        .replace("\"spike_decay\": 0.1", "\"spike_decay\": NaN");
    assert!(text.contains("NaN"));
    let file = fresh_dir("damage-nan-genome");
    let path = file.join("best.json");
    fs::write(&path, text).unwrap();
    let error = GenomeSource::load(&path, None, None)
        .unwrap_err()
        .to_string();
    assert!(error.contains("(`config.spike_decay`)"), "{error}");
    assert!(!error.contains("fitness"), "{error}");
}

#[test]
fn a_csv_generation_beyond_the_limit_is_refused_not_saturated() {
    let dir = fresh_dir("damage-csv-generation");
    let genes = vec!["0.5"; 72].join(",");
    let header: String = (0..72).map(|i| format!(",weight{i}")).collect();
    let path = dir.join("genome.csv");
    fs::write(
        &path,
        format!("generation,best_fitness,best_so_far{header}\n1e300,50,50,{genes}\n"),
    )
    .unwrap();
    let error = GenomeSource::load(&path, None, None)
        .unwrap_err()
        .to_string();
    assert!(error.contains("1e300"), "{error}");
}

/// A run of two `--population-index` tasks of 2 generations, in `dir`.
fn two_tasks(dir: &Path) {
    let config = small_evolution_config(2, 2);
    for index in [0, 1] {
        run_to_end(EvolutionSettings {
            population_index: Some(index),
            ..evolution_settings(&config, dir, 1)
        });
    }
}

fn assert_merge_refused(dir: &Path, file: &str, needle: &str) {
    let error = merge(dir).unwrap_err().to_string();
    assert!(error.contains(file) && error.contains(needle), "{error}");
}

#[test]
fn merge_refuses_a_truncated_summary_a_repeated_row_or_an_empty_run_csv() {
    let tasks = fresh_dir("damage-merge");
    two_tasks(&tasks);
    let whole = merge(&tasks).unwrap();
    assert!(whole.is_complete());

    let edit = |name: &str, change: &dyn Fn(&str) -> String| {
        let dir = fresh_dir(&format!("damage-merge-{}", name.replace('/', "-")));
        copy_dir(&tasks, &dir);
        for index in [0, 1] {
            copy_dir(
                &tasks.join(format!("population_{index}")),
                &dir.join(format!("population_{index}")),
            );
        }
        let path = dir.join(name);
        let text = fs::read_to_string(&path).unwrap();
        fs::write(&path, change(&text)).unwrap();
        dir
    };
    // The last row cut off (a truncated file), then a row written twice.
    let truncated = edit("population_0/summary.csv", &|text| {
        let mut lines: Vec<&str> = text.lines().collect();
        lines.pop();
        lines.join("\n") + "\n"
    });
    assert_merge_refused(&truncated, "population_0/summary.csv", "generation 1");
    let repeated = edit("population_1/summary.csv", &|text| {
        let last = text.lines().last().unwrap();
        format!("{text}{last}\n")
    });
    assert_merge_refused(&repeated, "population_1/summary.csv", "line 4 holds");
    let empty = edit("run_0.csv", &|_| String::new());
    assert_merge_refused(&empty, "run_0.csv", "is empty");
    let header_only = edit("run_1.csv", &|text| {
        text.lines().next().unwrap().to_owned() + "\n"
    });
    assert_merge_refused(&header_only, "run_1.csv", "lacks 2 of the 2 rows");
}

#[test]
fn the_best_of_a_generation_names_a_damaged_row_instead_of_skipping_it() {
    let dir = fresh_dir("damage-best-of-generation");
    run_to_end(evolution_settings(&small_evolution_config(2, 2), &dir, 2));
    let manifest = Manifest::read(&dir.join("manifest.json")).unwrap();
    let best = best_of_generation(&dir, &manifest, 1).unwrap().unwrap();
    assert_eq!(best.generation, 1);

    let path = dir.join(format!("run_{}.csv", 1 - best.population));
    let text = fs::read_to_string(&path).unwrap();
    let damaged: Vec<String> = text
        .lines()
        .enumerate()
        .map(|(i, line)| match i {
            2 => line.replacen(',', ",x", 2).replacen(",x", ",", 1),
            _ => line.to_owned(),
        })
        .collect();
    fs::write(&path, damaged.join("\n") + "\n").unwrap();
    let error = best_of_generation(&dir, &manifest, 1)
        .unwrap_err()
        .to_string();
    assert!(
        error.contains(&path.display().to_string()) && error.contains("line 3"),
        "{error}"
    );
    // Every CSV damaged: the message still names the cause, not a missing genome.
    fs::write(dir.join("run_0.csv"), "generation\n").unwrap();
    fs::write(dir.join("run_1.csv"), "generation\n").unwrap();
    let error = best_of_generation(&dir, &manifest, 1)
        .unwrap_err()
        .to_string();
    assert!(error.contains("run_0.csv"), "{error}");
}

#[test]
fn a_manifest_with_an_absurd_population_count_is_refused_when_read() {
    let dir = fresh_dir("damage-manifest-count");
    run_to_end(evolution_settings(&small_evolution_config(1, 1), &dir, 1));
    let path = dir.join("manifest.json");
    let mut manifest: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(&path).unwrap()).unwrap();
    for (count, needle) in [
        (
            serde_json::json!(1_000_000_000_000u64),
            "population_count 1000000000000",
        ),
        (serde_json::json!(0), "population_count 0"),
    ] {
        manifest["population_count"] = count;
        fs::write(&path, serde_json::to_string(&manifest).unwrap()).unwrap();
        let error = Manifest::read(&path).unwrap_err();
        assert!(
            matches!(error, RunError::Corrupt { .. }) && error.to_string().contains(needle),
            "{error}"
        );
        // merge reads task manifests the same way; replay reads this one.
        assert!(merge(&dir).is_err());
    }
}

#[test]
fn a_population_count_of_2_pow_64_minus_1_is_refused_before_any_allocation() {
    for populations in [usize::MAX, 1_000_000_000_000, 100_001, 0] {
        let mut config = small_evolution_config(1, 1);
        config.optimizer.populations = populations;
        let error = config.validate("test").unwrap_err().to_string();
        assert!(
            error.contains("optimizer.populations") && error.contains("at most 100000"),
            "{populations}: {error}"
        );
        let dir = fresh_dir("damage-populations");
        let run = dir.join("run");
        assert!(Evolution::create(evolution_settings(&config, &run, 1)).is_err());
        assert!(!run.exists(), "a refused run wrote {}", run.display());
    }
}

#[test]
fn the_optimizer_memory_refusal_suggests_sep_cma_exactly_when_it_would_fit() {
    let mut suggested = 0;
    let mut not_suggested = 0;
    for genome_len in [72, 5_000, 200_000, 2_000_000] {
        for populations in [1, 100, 100_000] {
            let mut config = small_evolution_config(populations, 1);
            config.optimizer.kind = OptimizerKind::Cma;
            let Err(error) = config.check_optimizer_memory(genome_len, populations) else {
                continue;
            };
            config.optimizer.kind = OptimizerKind::SepCma;
            let separable_fits = config
                .check_optimizer_memory(genome_len, populations)
                .is_ok();
            let text = error.to_string();
            assert_eq!(
                text.contains("--optimizer sep-cma"),
                separable_fits,
                "{genome_len} genes, {populations} populations: {text}"
            );
            if separable_fits {
                suggested += 1;
            } else {
                not_suggested += 1;
            }
        }
    }
    assert!(suggested > 0 && not_suggested > 0, "both cases are tried");
}

#[test]
fn resume_refuses_a_committed_row_whose_value_is_not_a_number() {
    let fixture = data("run-5f515d9");
    for (file, from, to) in [
        ("summary.csv", "0,1,100.01357974664116", "0,1,abc"),
        (
            "run_0.csv",
            "0,99.95822541556976,99.95822541556976,1.2599538845672238",
            "0,99.95822541556976,99.95822541556976,x",
        ),
    ] {
        let dir = fresh_dir("damage-value");
        copy_dir(&fixture, &dir);
        let text = fs::read_to_string(dir.join(file)).unwrap();
        assert!(text.contains(from), "{file} lost the row the test edits");
        fs::write(dir.join(file), text.replacen(from, to, 1)).unwrap();
        let mut config = Evolution::stored_config(&dir, None).unwrap();
        config.optimizer.generations = 3;
        let error = Evolution::resume(evolution_settings(&config, &dir, 1))
            .err()
            .unwrap_or_else(|| panic!("resume took a {file} with a non-numeric value"))
            .to_string();
        assert!(
            error.contains(file) && error.contains("is not a"),
            "{file}: {error}"
        );
    }
}
