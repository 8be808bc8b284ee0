//! Helpers every test binary shares: the repository's folders (`tests/reference/` holds
//! data measured with EvoGym, `tests/data/` small worlds, `robots/` the shipped robots,
//! `worlds/evogym/` EvoGym's task worlds),
//! readers of reference files, exact comparisons and a small deterministic generator.
#![allow(dead_code)]

use std::ops::Deref;
use std::path::{Path, PathBuf};

use spikewalk_physics::world::Scene;
use spikewalk_physics::Simulation;

/// The repository's root (the folder holding `Cargo.lock`), whichever crate's tests run.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .ancestors()
        .find(|dir| dir.join("Cargo.lock").is_file())
        .expect("the tests run inside the repository")
        .to_path_buf()
}

/// A file under `tests/reference/`.
pub fn reference(name: &str) -> PathBuf {
    root().join("tests/reference").join(name)
}

/// `worlds/evogym/`: EvoGym's task worlds, shipped with the engine.
pub fn evogym_worlds() -> PathBuf {
    root().join("worlds/evogym")
}

/// A file under `tests/data/`.
pub fn data(name: &str) -> PathBuf {
    root().join("tests/data").join(name)
}

/// A file under `robots/`.
pub fn robot_file(name: &str) -> PathBuf {
    root().join("robots").join(name)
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

/// A small deterministic generator (Knuth's MMIX LCG), so the tests need no dependencies.
pub struct Lcg(pub u64);

impl Lcg {
    /// A uniform value in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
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

/// A fresh, empty directory for one test, from `tempfile`: unique, and removed when dropped.
/// It reads as the [`Path`] it is.
#[derive(Debug)]
pub struct TestDir(tempfile::TempDir);

impl Deref for TestDir {
    type Target = Path;

    fn deref(&self) -> &Path {
        self.0.path()
    }
}

impl AsRef<Path> for TestDir {
    fn as_ref(&self) -> &Path {
        self.0.path()
    }
}

/// So that a command takes it as an argument (`.arg(&dir)`).
impl AsRef<std::ffi::OsStr> for TestDir {
    fn as_ref(&self) -> &std::ffi::OsStr {
        self.0.path().as_os_str()
    }
}

/// A fresh, empty directory for one test, its name starting `spikewalk-<name>-`.
pub fn fresh_dir(name: &str) -> TestDir {
    TestDir(
        tempfile::Builder::new()
            .prefix(&format!("spikewalk-{name}-"))
            .tempdir()
            .expect("a temporary directory"),
    )
}

/// A path `name` in a fresh directory of its own ([`fresh_dir`]), which goes when this is
/// dropped. It reads as the [`Path`] it is.
#[derive(Debug)]
pub struct TestFile {
    _dir: TestDir,
    path: PathBuf,
}

impl Deref for TestFile {
    type Target = Path;

    fn deref(&self) -> &Path {
        &self.path
    }
}

impl AsRef<Path> for TestFile {
    fn as_ref(&self) -> &Path {
        &self.path
    }
}

/// The path `name` in a fresh directory; nothing is written there yet.
pub fn test_path(name: &str) -> TestFile {
    let dir = fresh_dir("file");
    TestFile {
        path: dir.join(name),
        _dir: dir,
    }
}

/// A file `name` holding `text` in a fresh directory.
pub fn test_file(name: &str, text: &str) -> TestFile {
    let file = test_path(name);
    std::fs::write(&*file, text).expect("a test file is written");
    file
}
