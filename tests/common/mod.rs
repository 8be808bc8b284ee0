//! Helpers shared by the optimizer integration tests.
#![allow(dead_code)]

use spikewalk::optim::Optimizer;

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
