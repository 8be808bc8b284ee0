//! Shared helpers for the integration tests: reference files live in `tests/reference/`
//! (copied from EvoGym measurements) and small worlds in `tests/data/`; optimizer helpers.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use spikewalk::optim::Optimizer;
use spikewalk::physics::Simulation;
use spikewalk::world::Scene;

/// A file under `tests/reference/`.
pub fn reference(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/reference")
        .join(name)
}

/// A file under `tests/data/`.
pub fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

/// A file under `robots/`.
pub fn robot_file(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("robots")
        .join(name)
}

/// The paper's world: the 100-voxel platform with the Ubot at (3, 1).
pub fn ubot_scene() -> Scene {
    Scene::load(
        &robot_file("platform.json"),
        &robot_file("ubot.json"),
        (3, 1),
    )
    .expect("the shipped Ubot world loads")
}

/// A fresh simulation of the paper's world.
pub fn ubot_sim() -> Simulation {
    Simulation::from_scene(&ubot_scene())
}

/// A CSV file as its header and rows of numbers (an empty cell reads as NaN).
pub fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut reader = csv::Reader::from_path(path).expect("reference CSV opens");
    let header = reader
        .headers()
        .expect("header")
        .iter()
        .map(str::to_owned)
        .collect();
    let rows = reader
        .records()
        .map(|r| {
            r.expect("record")
                .iter()
                .map(|v| {
                    if v.is_empty() {
                        f64::NAN
                    } else {
                        v.parse::<f64>().expect("number")
                    }
                })
                .collect()
        })
        .collect();
    (header, rows)
}

/// A JSON file.
pub fn read_json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).expect("reference JSON opens"))
        .expect("reference JSON parses")
}

// Optimizer test helpers.

/// Asks a whole population, evaluates it with `f`, tells it, and returns the told pairs.
pub fn generation(opt: &mut dyn Optimizer, f: impl Fn(&[f64]) -> f64) -> Vec<(Vec<f64>, f64)> {
    let told: Vec<(Vec<f64>, f64)> = opt
        .ask_population()
        .into_iter()
        .map(|x| {
            let fx = f(&x);
            (x, fx)
        })
        .collect();
    opt.tell(&told)
        .expect("a full population is always accepted");
    told
}

/// Bit patterns, so that comparisons are exact (and NaN-safe).
pub fn bits(values: &[f64]) -> Vec<u64> {
    values.iter().map(|v| v.to_bits()).collect()
}

/// Asserts |actual − expected| <= tol for every entry, naming the quantity.
pub fn assert_close(what: &str, actual: &[f64], expected: &[f64], tol: f64) {
    assert_eq!(actual.len(), expected.len(), "{what}: length");
    for (i, (a, e)) in actual.iter().zip(expected).enumerate() {
        assert!(
            (a - e).abs() <= tol,
            "{what}[{i}]: {a} vs expected {e} (tolerance {tol})"
        );
    }
}

/// Asserts a relative error of at most `rel`.
pub fn assert_rel(what: &str, actual: f64, expected: f64, rel: f64) {
    assert!(
        (actual - expected).abs() <= rel * expected.abs(),
        "{what}: {actual} vs expected {expected} (relative tolerance {rel})"
    );
}
