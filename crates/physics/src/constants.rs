//! Every constant of EvoGym's model, in one place (the table of docs/physics.md §0): what a
//! world is built from, the substep, the forces and the limits. The values are EvoGym's;
//! several are written as EvoGym writes them (`300000.0 * 7.0`), which evaluates to the
//! same double.
//!
//! Tuning constants of this implementation that change no result (batch sizes, lane
//! thresholds, the margin of a shortcut) stay beside the code they tune.

// Building a world (docs/physics.md §2.4).

/// Side length of a voxel in internal units.
pub const VOXEL_SIZE: f64 = 0.1;
/// Point mass of every point.
pub const POINT_MASS: f64 = 1.0;
/// Side spring of rigid and fixed voxels (also the placeholder every side starts with).
pub const RIGID_MAIN_K: f64 = 3e8 / 3.5;
/// Diagonal spring of rigid and fixed voxels.
pub const RIGID_DIAGONAL_K: f64 = RIGID_MAIN_K / 2.0;
/// Side spring of actuator voxels.
pub const ACTUATOR_MAIN_K: f64 = 3e8 / 5.0;
/// Diagonal spring of actuator voxels.
pub const ACTUATOR_DIAGONAL_K: f64 = ACTUATOR_MAIN_K / 2.0;
/// Side spring of soft voxels.
pub const SOFT_MAIN_K: f64 = 3e8 / 6.0;
/// Diagonal spring of soft voxels.
pub const SOFT_DIAGONAL_K: f64 = SOFT_MAIN_K / 4.0;

// Time (docs/physics.md §5, §8).

/// Substep length (s).
pub const DT: f64 = 0.0001;
/// Substeps per step (`sim.step()`).
pub const SUBSTEPS_PER_STEP: usize = 30;

// The derivative (docs/physics.md §5.1).

/// Gravitational acceleration (−y).
pub const GRAVITY: f64 = 110.0;
/// Viscous drag coefficient on every point (force −c·v).
pub const DRAG: f64 = 0.1;
/// Fraction of the way from the current length to the goal that a rest length moves per
/// substep (docs/physics.md §4.2).
pub const CONVERGENCE: f64 = 0.006;

// Contacts (docs/physics.md §6.3, §6.4).

/// `dynamic_friction_const`: in the ground's friction and in the contact friction
/// between objects.
pub const DYNAMIC_FRICTION: f64 = 0.2;
/// Ground penalty stiffness (points below y = 0).
pub const GROUND_K: f64 = 2000000.0 * 7.0;
/// The ground friction's factor, `−10 · dynamic_friction_const`.
pub const GROUND_FRICTION: f64 = -10.0 * DYNAMIC_FRICTION;
/// Penalty stiffness between objects.
pub const PENALTY_K: f64 = 300000.0 * 7.0;
/// Constant added to the penetration depth.
pub const PENALTY_OFFSET: f64 = 0.005;
/// Normal velocity damping of a contact.
pub const NORMAL_DAMPING: f64 = 140.0;
/// `friction_const`: the contact friction's gain.
pub const FRICTION_GAIN: f64 = 150.0 * 8.0;
/// Segments whose cross product is below this count as parallel (the segment test).
pub const PARALLEL_DET: f64 = 0.0001;
/// Edges shorter than this are degenerate for the point–edge distance (which is then 1000).
pub const DEGENERATE_LENGTH: f64 = 0.000001;

// Edge-length constraints (docs/physics.md §5.3).

/// Pass A limit: every edge within ±25 % of its initial length.
pub const SOFT_LIMIT: f64 = 0.25;
/// Pass A correction gain.
pub const SOFT_GAIN: f64 = 0.8;
/// Pass B limit: sides of rigid voxels within ±3 %.
pub const RIGID_LIMIT: f64 = 0.03;
/// Pass B correction gain.
pub const RIGID_GAIN: f64 = 0.5;
