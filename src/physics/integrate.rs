//! The derivative function and the classical RK4 step (spec §5.1–§5.2), for `L` worlds in
//! lockstep: every per-point value is an array with one entry per world ("lane"), and every
//! lane sees exactly the operations, in exactly the order, that a single world would.

use std::ops::Range;

use super::springs;
use super::Lanes;
use crate::world::Model;

/// Substep length (s).
pub const DT: f64 = 0.0001;
/// Viscous drag coefficient on every point.
const DRAG: f64 = 0.1;
/// Gravitational acceleration.
const GRAVITY: f64 = 110.0;
/// Ground penalty stiffness.
const GROUND_K: f64 = 2000000.0 * 7.0;
/// `dynamic_friction_const`, used in the ground friction.
const DYNAMIC_FRICTION: f64 = 0.2;

/// Positions and velocities of every point: one RK4 state or one increment.
#[derive(Debug, Clone)]
pub struct Phase<const L: usize> {
    /// x.
    pub x: Vec<Lanes<L>>,
    /// y.
    pub y: Vec<Lanes<L>>,
    /// Velocity x.
    pub vx: Vec<Lanes<L>>,
    /// Velocity y.
    pub vy: Vec<Lanes<L>>,
}

impl<const L: usize> Phase<L> {
    /// A zero phase for `n` points.
    pub fn zeros(n: usize) -> Self {
        Phase {
            x: vec![[0.0; L]; n],
            y: vec![[0.0; L]; n],
            vx: vec![[0.0; L]; n],
            vy: vec![[0.0; L]; n],
        }
    }
}

/// Scratch space for one RK4 step, allocated once per simulation.
#[derive(Debug, Clone)]
pub struct Rk4Scratch<const L: usize> {
    k: [Phase<L>; 4],
    stage: Phase<L>,
    fx: Vec<Lanes<L>>,
    fy: Vec<Lanes<L>>,
    edge_fx: Vec<Lanes<L>>,
    edge_fy: Vec<Lanes<L>>,
}

impl<const L: usize> Rk4Scratch<L> {
    /// Scratch for `points` points and `edges` edges.
    pub fn new(points: usize, edges: usize) -> Self {
        Rk4Scratch {
            k: std::array::from_fn(|_| Phase::zeros(points)),
            stage: Phase::zeros(points),
            fx: vec![[0.0; L]; points],
            fy: vec![[0.0; L]; points],
            edge_fx: vec![[0.0; L]; edges],
            edge_fy: vec![[0.0; L]; edges],
        }
    }
}

/// Per-substep inputs that stay constant across the four stages.
pub struct Frozen<'a, const L: usize> {
    /// The world.
    pub model: &'a Model,
    /// Points that can move; the others are fixed and influence nothing else.
    pub points: &'a [Range<usize>],
    /// Edges that join movable points.
    pub edges: &'a [Range<usize>],
    /// Rest lengths of this substep.
    pub rest: &'a [Lanes<L>],
    /// Each edge's length at the substep's start, which the first stage reuses.
    pub start_length: &'a [Lanes<L>],
    /// Contact forces of this substep.
    pub cx: &'a [Lanes<L>],
    /// Contact forces of this substep.
    pub cy: &'a [Lanes<L>],
}

/// `get_pos_vel_slope(...) * dt`: writes the increment for state `s` into `k`.
/// `lengths` are the edge lengths of `s` when the caller already has them.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn slope_times_dt<const L: usize>(
    frozen: &Frozen<'_, L>,
    s: &Phase<L>,
    lengths: Option<&[Lanes<L>]>,
    k: &mut Phase<L>,
    fx: &mut [Lanes<L>],
    fy: &mut [Lanes<L>],
    edge_fx: &mut [Lanes<L>],
    edge_fy: &mut [Lanes<L>],
) {
    for range in frozen.points {
        fx[range.clone()].fill([0.0; L]);
        fy[range.clone()].fill([0.0; L]);
    }
    springs::add_spring_forces(
        frozen.model,
        frozen.edges,
        (&s.x, &s.y),
        lengths,
        frozen.rest,
        (edge_fx, edge_fy),
        (fx, fy),
    );
    for i in frozen.points.iter().cloned().flatten() {
        let (y, vx, vy) = (s.y[i], s.vx[i], s.vy[i]);
        let (spring_x, spring_y, cx, cy) = (fx[i], fy[i], frozen.cx[i], frozen.cy[i]);
        // tanh has no vector form: it is evaluated only for lanes below the ground.
        let mut slip = [0.0; L];
        if y.iter().any(|&y| y < 0.0) {
            for l in 0..L {
                if y[l] < 0.0 {
                    let normal = y[l] * -GROUND_K;
                    slip[l] = (vx[l] * normal * DYNAMIC_FRICTION).tanh();
                }
            }
        }
        let normal: Lanes<L> =
            std::array::from_fn(|l| if y[l] < 0.0 { y[l] } else { 0.0 } * -GROUND_K);
        let force_x: Lanes<L> = std::array::from_fn(|l| {
            let mut force_x = spring_x[l] + vx[l] * -DRAG;
            force_x += cx[l];
            force_x + (-10.0 * DYNAMIC_FRICTION) * (normal[l] * slip[l])
        });
        let force_y: Lanes<L> = std::array::from_fn(|l| {
            let mut force_y = spring_y[l] + vy[l] * -DRAG;
            force_y += super::POINT_MASS * -GRAVITY;
            force_y += cy[l];
            force_y + normal[l]
        });
        k.x[i] = std::array::from_fn(|l| vx[l] * DT);
        k.y[i] = std::array::from_fn(|l| vy[l] * DT);
        k.vx[i] = std::array::from_fn(|l| force_x[l] / super::POINT_MASS * DT);
        k.vy[i] = std::array::from_fn(|l| force_y[l] / super::POINT_MASS * DT);
    }
}

/// `stage = base + k * factor`, coordinate by coordinate.
#[inline(always)]
fn offset<const L: usize>(
    points: &[Range<usize>],
    base: &Phase<L>,
    k: &Phase<L>,
    factor: Option<f64>,
    stage: &mut Phase<L>,
) {
    let pairs = [
        (&base.x, &k.x, &mut stage.x),
        (&base.y, &k.y, &mut stage.y),
        (&base.vx, &k.vx, &mut stage.vx),
        (&base.vy, &k.vy, &mut stage.vy),
    ];
    for (base, k, out) in pairs {
        for i in points.iter().cloned().flatten() {
            let (base, k) = (base[i], k[i]);
            out[i] = match factor {
                Some(f) => std::array::from_fn(|l| base[l] + k[l] * f),
                None => std::array::from_fn(|l| base[l] + k[l]),
            };
        }
    }
}

/// `step_rk4(dt)`: advances `state` by one substep; fixed points keep their state.
#[inline(always)]
pub fn rk4<const L: usize>(
    frozen: &Frozen<'_, L>,
    state: &mut Phase<L>,
    fixed: &[bool],
    scratch: &mut Rk4Scratch<L>,
) {
    let Rk4Scratch {
        k,
        stage,
        fx,
        fy,
        edge_fx,
        edge_fy,
    } = scratch;
    let [k1, k2, k3, k4] = k;
    let start = Some(frozen.start_length);
    slope_times_dt(frozen, state, start, k1, fx, fy, edge_fx, edge_fy);
    offset(frozen.points, state, k1, Some(0.5), stage);
    slope_times_dt(frozen, stage, None, k2, fx, fy, edge_fx, edge_fy);
    offset(frozen.points, state, k2, Some(0.5), stage);
    slope_times_dt(frozen, stage, None, k3, fx, fy, edge_fx, edge_fy);
    offset(frozen.points, state, k3, None, stage);
    slope_times_dt(frozen, stage, None, k4, fx, fy, edge_fx, edge_fy);
    let combine = |a: f64, b: f64, c: f64, d: f64| (a + 2.0 * b + 2.0 * c + d) / 6.0;
    for i in frozen.points.iter().cloned().flatten() {
        if fixed[i] {
            continue;
        }
        let step = |value: Lanes<L>, k: [&Vec<Lanes<L>>; 4]| -> Lanes<L> {
            let [a, b, c, d] = k.map(|k| k[i]);
            std::array::from_fn(|l| value[l] + combine(a[l], b[l], c[l], d[l]))
        };
        state.x[i] = step(state.x[i], [&k1.x, &k2.x, &k3.x, &k4.x]);
        state.y[i] = step(state.y[i], [&k1.y, &k2.y, &k3.y, &k4.y]);
        state.vx[i] = step(state.vx[i], [&k1.vx, &k2.vx, &k3.vx, &k4.vx]);
        state.vy[i] = step(state.vy[i], [&k1.vy, &k2.vy, &k3.vy, &k4.vy]);
    }
}
