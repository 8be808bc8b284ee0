//! Generated input for every parser: random mutations of valid world and robot files, actions
//! tables, genome files (JSON and CSV) and preset files must give `Ok` or an `Err` with a
//! message, never a panic or an abort. A parsed world is also built and stepped, and a parsed
//! config sized and turned into a controller, since that is where sizes first bite.
//!
//! Each parser gets a few thousand cases from a fixed seed, so a failure reproduces; proptest
//! shrinks it to a small mutation list and prints it.

use std::path::Path;

use proptest::prelude::*;
use proptest::test_runner::{Config as ProptestConfig, RngSeed, TestCaseError, TestRunner};

use spikewalk_engine::config::{Config, EXP_FRAMEWORK_PRESET_JSON, PAPER_PRESET_JSON};
use spikewalk_engine::limits::MAX_GENOME_LEN;
use spikewalk_engine::physics::Simulation;
use spikewalk_engine::runs::genome_file::{parse_published_csv, CsvRow, GenomeFile};
use spikewalk_engine::trace::parse_actions;
use spikewalk_engine::world::json::parse_str;
use spikewalk_engine::world::Scene;

/// Cases per parser: enough to reach the deeper checks, a few seconds each.
const CASES: u32 = 3000;

/// Text that breaks parsers: numbers at the edges of every integer and float type, JSON
/// punctuation, the keys the files use, control characters and non-ASCII.
const TOKENS: &[&str] = &[
    "-1",
    "0",
    "1",
    "2",
    "3",
    "5",
    "-0",
    "0.5",
    "1e308",
    "-1e308",
    "1e400",
    "1e-320",
    "NaN",
    "Infinity",
    "nan",
    "inf",
    "100000",
    "4294967296",
    "9223372036854775807",
    "-9223372036854775808",
    "18446744073709551615",
    "18446744073709551616",
    "\"\"",
    "\"x\"",
    "null",
    "true",
    "[]",
    "{}",
    "[",
    "]",
    "{",
    "}",
    ",",
    ":",
    "\"",
    "\\",
    "\u{0}",
    "\n",
    "\r\n",
    "é",
    "\"preset\"",
    "\"paper\"",
    "\"hidden_sizes\"",
    "\"optimizer\"",
    "\"objects\"",
    "\"indices\"",
    "\"types\"",
    "\"neighbors\"",
    "\"genome\"",
    "t",
    "weight0",
    "generation",
];

/// One edit of a file; positions and choices are taken modulo what the text offers.
#[derive(Debug, Clone)]
pub enum Mutation {
    /// Replace the n-th number in the text by a token.
    Number { which: usize, token: usize },
    /// Insert a token at a position.
    Insert { at: usize, token: usize },
    /// Overwrite one byte.
    Byte { at: usize, byte: u8 },
    /// Delete up to `len` bytes.
    Delete { at: usize, len: usize },
    /// Copy a stretch of the text elsewhere (repeats keys, rows, objects).
    Duplicate { from: usize, len: usize, to: usize },
    /// Cut the text short.
    Truncate { at: usize },
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        4 => (any::<usize>(), any::<usize>()).prop_map(|(which, token)| Mutation::Number { which, token }),
        2 => (any::<usize>(), any::<usize>()).prop_map(|(at, token)| Mutation::Insert { at, token }),
        2 => (any::<usize>(), any::<u8>()).prop_map(|(at, byte)| Mutation::Byte { at, byte }),
        1 => (any::<usize>(), 1..64usize).prop_map(|(at, len)| Mutation::Delete { at, len }),
        1 => (any::<usize>(), 1..256usize, any::<usize>())
            .prop_map(|(from, len, to)| Mutation::Duplicate { from, len, to }),
        1 => any::<usize>().prop_map(|at| Mutation::Truncate { at }),
    ]
}

pub fn mutations() -> impl Strategy<Value = Vec<Mutation>> {
    prop::collection::vec(mutation(), 1..6)
}

/// Byte ranges of the numbers in `text` (runs of digits, signs, points and exponents).
fn numbers(text: &[u8]) -> Vec<(usize, usize)> {
    let mut found = Vec::new();
    let mut start = None;
    for (i, &b) in text.iter().enumerate() {
        let numeric = b.is_ascii_digit() || (start.is_some() && b"+-.eE".contains(&b));
        match (numeric, start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                found.push((s, i));
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        found.push((s, text.len()));
    }
    found
}

/// `seed` with the mutations applied, as text (invalid UTF-8 replaced, as a file read
/// with `read_to_string` would have failed on it anyway).
pub fn mutate(seed: &str, edits: &[Mutation]) -> String {
    let mut text = seed.as_bytes().to_vec();
    for edit in edits {
        let len = text.len();
        let at = |position: usize| if len == 0 { 0 } else { position % (len + 1) };
        match *edit {
            Mutation::Number { which, token } => {
                let found = numbers(&text);
                if let Some(&(start, end)) = found.get(which % found.len().max(1)) {
                    text.splice(start..end, TOKENS[token % TOKENS.len()].bytes());
                }
            }
            Mutation::Insert {
                at: position,
                token,
            } => {
                let position = at(position);
                text.splice(position..position, TOKENS[token % TOKENS.len()].bytes());
            }
            Mutation::Byte { at: position, byte } => {
                if len > 0 {
                    text[position % len] = byte;
                }
            }
            Mutation::Delete {
                at: position,
                len: count,
            } => {
                let start = at(position);
                text.drain(start..(start + count).min(len));
            }
            Mutation::Duplicate {
                from,
                len: count,
                to,
            } => {
                let start = at(from);
                let piece = text[start..(start + count).min(len)].to_vec();
                let to = at(to);
                text.splice(to..to, piece);
            }
            Mutation::Truncate { at: position } => text.truncate(at(position)),
        }
    }
    String::from_utf8_lossy(&text).into_owned()
}

fn runner(seed: u64) -> TestRunner {
    TestRunner::new(ProptestConfig {
        cases: CASES,
        rng_seed: RngSeed::Fixed(seed),
        failure_persistence: None,
        ..ProptestConfig::default()
    })
}

/// Runs `check` on `CASES` mutations of the seeds (each case picks one), failing on a panic
/// or on an error without a message.
fn fuzz(seed: u64, seeds: &[String], check: impl Fn(&str) -> Result<(), String>) {
    let strategy = (0..seeds.len(), mutations());
    let result = runner(seed).run(&strategy, |(which, edits)| {
        let text = mutate(&seeds[which], &edits);
        match check(&text) {
            Err(message) if message.trim().is_empty() => Err(TestCaseError::fail(format!(
                "an error without a message for {text:?}"
            ))),
            _ => Ok(()),
        }
    });
    if let Err(failure) = result {
        panic!("{failure}");
    }
}

fn file(name: &str) -> String {
    std::fs::read_to_string(crate::support::root().join(name)).unwrap()
}

#[test]
fn mutated_world_and_robot_files_load_or_fail_with_a_message() {
    let seeds = [
        "robots/ubot.json",
        "robots/small_bot.json",
        "robots/platform.json",
        "tests/data/floor5.json",
        "tests/data/single_h_actuator.json",
    ]
    .map(file);
    let platform = parse_str(&seeds[2], Path::new("platform.json")).unwrap();
    let small_bot = parse_str(&seeds[1], Path::new("small_bot.json")).unwrap();
    fuzz(8, &seeds, |text| {
        let objects = parse_str(text, Path::new("mutated.json")).map_err(|e| e.to_string())?;
        // As a robot on the platform, and as a world under the small robot.
        let scenes = [
            Scene::assemble(
                Path::new("platform.json"),
                platform.clone(),
                Path::new("mutated.json"),
                objects.clone(),
                (3, 1),
            ),
            Scene::assemble(
                Path::new("mutated.json"),
                objects,
                Path::new("small_bot.json"),
                small_bot.clone(),
                (3, 6),
            ),
        ];
        for scene in scenes {
            let scene = scene.map_err(|e| e.to_string())?;
            let mut sim = Simulation::from_scene(&scene);
            sim.step();
        }
        Ok(())
    });
}

#[test]
fn mutated_actions_tables_parse_or_fail_with_a_message() {
    let table = |rows: usize, actuators: usize| {
        let mut text = String::from("t");
        for a in 0..actuators {
            text.push_str(&format!(",a{a}"));
        }
        text.push('\n');
        for t in 0..rows {
            text.push_str(&t.to_string());
            for a in 0..actuators {
                text.push_str(&format!(",{}", 1.0 + 0.05 * ((t + a) % 7) as f64));
            }
            text.push('\n');
        }
        text
    };
    let seeds = [table(6, 8), table(3, 1)];
    fuzz(9, &seeds, |text| {
        for actuators in [8, 1] {
            if let Err(error) = parse_actions(text, Path::new("actions.csv"), actuators) {
                let message = error.to_string();
                if message.trim().is_empty() {
                    return Err(message);
                }
            }
        }
        Ok(())
    });
}

#[test]
fn mutated_genome_files_parse_or_fail_with_a_message() {
    let mut config = Config::builtin("paper").unwrap();
    config.steps = 240;
    let genes: Vec<f64> = (0..72).map(|i| (i as f64 * 0.37).sin() * 2.0).collect();
    let mut genome = GenomeFile::new(config, genes);
    genome.fitness = Some(68.14);
    genome.generation = Some(5);
    genome.seed = Some(42);
    let seeds = [genome.to_json_string()];
    fuzz(10, &seeds, |text| {
        let file =
            GenomeFile::from_json_str(text, Path::new("best.json")).map_err(|e| e.to_string())?;
        file.check_length(8).map_err(|e| e.to_string())
    });
}

#[test]
fn mutated_published_genome_csvs_parse_or_fail_with_a_message() {
    let mut text = String::from(",generation,best_fitness,best_so_far");
    for i in 0..12 {
        text.push_str(&format!(",weight{i}"));
    }
    text.push('\n');
    for generation in 0..3 {
        text.push_str(&format!(
            "{generation},{generation},{0}.5,{0}.5",
            90 - generation
        ));
        for i in 0..12 {
            text.push_str(&format!(",{}", (i as f64 * 0.3 - 1.0) * generation as f64));
        }
        text.push('\n');
    }
    fuzz(11, &[text], |text| {
        for row in [CsvRow::Best, CsvRow::Generation(1)] {
            parse_published_csv(text.as_bytes(), Path::new("run_0.csv"), row)
                .map_err(|e| e.to_string())?;
        }
        Ok(())
    });
}

#[test]
fn mutated_preset_files_resolve_or_fail_with_a_message() {
    let seeds = [
        PAPER_PRESET_JSON.to_owned(),
        EXP_FRAMEWORK_PRESET_JSON.to_owned(),
        r#"{"preset": "exp-framework", "hidden_sizes": [3, 2], "steps": 300,
            "optimizer": {"popsize": 6, "initial_mean": [0.5, 1, 2]},
            "homeostasis": {"window": 4}}"#
            .to_owned(),
    ];
    let ubot = crate::support::ubot_sim();
    let corners: Vec<[usize; 4]> = ubot.actuators().iter().map(|a| a.corners).collect();
    let points = ubot.robot_point_count();
    fuzz(12, &seeds, |text| {
        let config = Config::from_json_str(text, "preset.json").map_err(|e| e.to_string())?;
        // What a run does with it next, for the Ubot's 8 actuators.
        let genes = config.genome_len(8).map_err(|e| e.to_string())?;
        if genes > MAX_GENOME_LEN {
            return Ok(());
        }
        config.gene_bounds(8).map_err(|e| e.to_string())?;
        config.initial_mean(8).map_err(|e| e.to_string())?;
        config
            .check_optimizer_memory(genes, config.optimizer.populations)
            .map_err(|e| e.to_string())?;
        config
            .build_controller(&corners, points)
            .map_err(|e| e.to_string())?;
        Ok(())
    });
}
