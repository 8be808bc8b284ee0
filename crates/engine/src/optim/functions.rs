//! Benchmark functions of the acceptance protocol (docs/optimizer.md §9); all have minimum
//! 0.

use std::f64::consts::PI;
use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use super::OptimError;

/// Σ xᵢ².
pub fn sphere(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum()
}

/// Σ 10^{6(i−1)/(n−1)} xᵢ² (i = 1..n), condition number 1e6. For n = 1 the single
/// coefficient is 1 (the exponent of docs/optimizer.md §9 is 0/0 there).
pub fn ellipsoid(x: &[f64]) -> f64 {
    let n = x.len();
    if n == 1 {
        return x[0] * x[0];
    }
    x.iter()
        .enumerate()
        .map(|(i, v)| 10f64.powf(6.0 * i as f64 / (n - 1) as f64) * v * v)
        .sum()
}

/// Σ_{i<n} 100(x_{i+1} − xᵢ²)² + (1 − xᵢ)², minimum at (1, …, 1).
pub fn rosenbrock(x: &[f64]) -> f64 {
    x.windows(2)
        .map(|w| 100.0 * (w[1] - w[0] * w[0]).powi(2) + (1.0 - w[0]).powi(2))
        .sum()
}

/// 10n + Σ (xᵢ² − 10 cos 2πxᵢ), highly multimodal (the IPOP check).
pub fn rastrigin(x: &[f64]) -> f64 {
    10.0 * x.len() as f64
        + x.iter()
            .map(|v| v * v - 10.0 * (2.0 * PI * v).cos())
            .sum::<f64>()
}

/// One of the test functions, by name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TestFunction {
    Sphere,
    Ellipsoid,
    Rosenbrock,
    Rastrigin,
}

impl TestFunction {
    /// All of them, in the order of docs/optimizer.md §9.
    pub const ALL: [TestFunction; 4] = [
        TestFunction::Sphere,
        TestFunction::Ellipsoid,
        TestFunction::Rosenbrock,
        TestFunction::Rastrigin,
    ];

    /// f(x).
    pub fn evaluate(self, x: &[f64]) -> f64 {
        match self {
            TestFunction::Sphere => sphere(x),
            TestFunction::Ellipsoid => ellipsoid(x),
            TestFunction::Rosenbrock => rosenbrock(x),
            TestFunction::Rastrigin => rastrigin(x),
        }
    }

    /// The lowercase name used on the command line.
    pub fn name(self) -> &'static str {
        match self {
            TestFunction::Sphere => "sphere",
            TestFunction::Ellipsoid => "ellipsoid",
            TestFunction::Rosenbrock => "rosenbrock",
            TestFunction::Rastrigin => "rastrigin",
        }
    }
}

impl fmt::Display for TestFunction {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for TestFunction {
    type Err = OptimError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        TestFunction::ALL
            .into_iter()
            .find(|f| f.name() == s)
            .ok_or_else(|| OptimError::UnknownFunction {
                name: s.to_string(),
            })
    }
}
