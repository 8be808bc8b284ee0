//! The optimizer library's error type.

use thiserror::Error;

use crate::limits::{MAX_GENE_SCALE, MAX_OPTIMIZER_MEMORY};
use crate::numeric::{bytes, Readable};

/// Everything that can go wrong when building, driving or restoring an optimizer.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum OptimError {
    #[error(
        "sigma must be a number > 0 and at most {} (limits::MAX_GENE_SCALE), found {}",
        Readable(MAX_GENE_SCALE),
        Readable(*.sigma)
    )]
    InvalidSigma { sigma: f64 },

    #[error("{optimizer} needs a dimension of at least {min}, found {found}")]
    DimensionTooSmall {
        optimizer: &'static str,
        min: usize,
        found: usize,
    },

    #[error("population size must be at least 2, found {found}")]
    PopulationTooSmall { found: usize },

    #[error("mean[{index}] = {}: every |mean_i| must be < 1e32", Readable(*.value))]
    MeanOutOfRange { index: usize, value: f64 },

    #[error("bounds have {found} coordinates, the mean has {expected}")]
    BoundsDimension { expected: usize, found: usize },

    #[error(
        "bounds of coordinate {index} are invalid: lower {}, upper {} (need lower <= upper, \
         no NaN)",
        Readable(*.lower),
        Readable(*.upper)
    )]
    InvalidBounds {
        index: usize,
        lower: f64,
        upper: f64,
    },

    #[error(
        "mean[{index}] = {} lies outside its bounds [{}, {}]",
        Readable(*.value),
        Readable(*.lower),
        Readable(*.upper)
    )]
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

    #[error(
        "solution {index}, coordinate {coordinate} = {}: every |x_i| must be < 1e32",
        Readable(*.value)
    )]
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

    #[error("{}", too_large_message(.optimizer, *.dim, *.population_size, *.bytes))]
    TooLarge {
        optimizer: &'static str,
        dim: usize,
        population_size: usize,
        bytes: u64,
    },

    #[error("invalid configuration: {what}")]
    InvalidConfig { what: String },

    #[error("invalid optimizer state: {what}")]
    InvalidState { what: String },
}

fn too_large_message(optimizer: &str, dim: usize, population_size: usize, needed: u64) -> String {
    let hint = if optimizer == "cma" {
        format!(
            "; sep-cma keeps no n x n matrix and would need about {}",
            bytes(super::sep_cma::memory_estimate(dim, population_size))
        )
    } else {
        String::new()
    };
    format!(
        "{optimizer} on {dim} coordinates with population {population_size} would need about \
         {}, more than the limit of {} (limits::MAX_OPTIMIZER_MEMORY){hint}",
        bytes(needed),
        bytes(MAX_OPTIMIZER_MEMORY)
    )
}
