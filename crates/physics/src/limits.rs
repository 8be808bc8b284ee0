//! The limits the physics puts on its input. Each is far above what EvoGym's tasks need
//! and below what would overflow a counter or exhaust a machine; a value beyond one is
//! refused before any work, with a message that names the limit. The engine's
//! `spikewalk_engine::limits` lists these together with its own.

/// Most physics steps of one episode, trace or replay (1e9: about 35 days of simulated
/// time, a day or more of computing for the Ubot, docs/performance.md §6; step counts stay
/// far from overflow).
pub const MAX_STEPS: usize = 1_000_000_000;

/// Largest world: `grid_width`, `grid_height` and the robot's placement, in voxels.
pub const MAX_WORLD_SIDE: i64 = 10_000;

/// Most separate runs of self-collision steps an episode lists (the rest are counted).
pub const MAX_LISTED_STEP_RANGES: usize = 16;

/// Most voxels of one object that can move (a robot, a box): the contact search of moving
/// objects lists every pair of their surface voxels, so its memory and its time per step
/// grow with the square of this (docs/performance.md §7 gives the setup time and memory at
/// the limit). Static objects (the ground, walls) have no such limit.
pub const MAX_MOVING_OBJECT_VOXELS: usize = 5_000;
