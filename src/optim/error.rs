//! The optimizer library's error type.

use thiserror::Error;

/// Everything that can go wrong when building, driving or restoring an optimizer.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum OptimError {
    #[error("sigma must be a finite number > 0, found {sigma}")]
    InvalidSigma { sigma: f64 },

    #[error("{optimizer} needs a dimension of at least {min}, found {found}")]
    DimensionTooSmall {
        optimizer: &'static str,
        min: usize,
        found: usize,
    },

    #[error("population size must be at least 2, found {found}")]
    PopulationTooSmall { found: usize },

    #[error("mean[{index}] = {value}: every |mean_i| must be < 1e32")]
    MeanOutOfRange { index: usize, value: f64 },

    #[error("bounds have {found} coordinates, the mean has {expected}")]
    BoundsDimension { expected: usize, found: usize },

    #[error("bounds of coordinate {index} are invalid: lower {lower}, upper {upper} (need lower <= upper, no NaN)")]
    InvalidBounds {
        index: usize,
        lower: f64,
        upper: f64,
    },

    #[error("mean[{index}] = {value} lies outside its bounds [{lower}, {upper}]")]
    MeanOutsideBounds {
        index: usize,
        value: f64,
        lower: f64,
        upper: f64,
    },

    #[error("tell needs exactly {expected} solutions (the population size), found {found}")]
    WrongSolutionCount { expected: usize, found: usize },

    #[error("solution {index} has {found} coordinates, expected {expected}")]
    SolutionDimension {
        index: usize,
        expected: usize,
        found: usize,
    },

    #[error("solution {index}, coordinate {coordinate} = {value}: every |x_i| must be < 1e32")]
    SolutionOutOfRange {
        index: usize,
        coordinate: usize,
        value: f64,
    },

    #[error("numpy-mode seeds must fit in 32 bits (as in NumPy), found {seed}")]
    NumpySeedTooLarge { seed: u64 },

    #[error(
        "unknown test function \"{name}\" (expected sphere, ellipsoid, rosenbrock or rastrigin)"
    )]
    UnknownFunction { name: String },

    #[error("unknown optimizer \"{name}\" (expected cma or sep-cma)")]
    UnknownOptimizer { name: String },

    #[error("invalid configuration: {what}")]
    InvalidConfig { what: String },

    #[error("invalid optimizer state: {what}")]
    InvalidState { what: String },
}
