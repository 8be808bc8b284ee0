//! The ground plane y = 0 (docs/physics.md §6.4): a penalty force and a Coulomb-like
//! friction on every point below it. Unlike the contacts between objects it acts inside
//! the derivative, in every RK4 stage (docs/physics.md §5.1), so the integrator calls these
//! per point and lane; they are written to vectorize.

use super::super::constants::{DYNAMIC_FRICTION, GROUND_FRICTION, GROUND_K};

/// Whether some of these heights are below the ground (then [`slip`] is worth evaluating:
/// tanh has no vector form).
#[inline(always)]
pub(crate) fn any_below(heights: &[f64]) -> bool {
    heights.iter().any(|&y| y < 0.0)
}

/// The ground's normal force on a point at height `y`: `−GROUND_K · y` below the ground,
/// 0 above.
#[inline(always)]
pub(crate) fn normal(y: f64) -> f64 {
    (if y < 0.0 { y } else { 0.0 }) * -GROUND_K
}

/// The ground's friction factor `tanh(vx · normal · μ)` of a point at height `y` moving at
/// `vx`, 0 above the ground.
#[inline(always)]
pub(crate) fn slip(y: f64, vx: f64) -> f64 {
    if y < 0.0 {
        let normal = y * -GROUND_K;
        (vx * normal * DYNAMIC_FRICTION).tanh()
    } else {
        0.0
    }
}

/// The ground's friction force (x) from the point's [`normal`] force and [`slip`] factor.
#[inline(always)]
pub(crate) fn friction(normal: f64, slip: f64) -> f64 {
    GROUND_FRICTION * (normal * slip)
}
