//! The derivative function and the classical RK4 step (spec §5.1–§5.2), for `L` worlds in
//! lockstep: every per-point value is an array with one entry per world ("lane"), and every
//! lane sees exactly the operations, in exactly the order, that a single world would.

use std::ops::Range;

use super::aligned::LaneVec;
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
    pub x: LaneVec<L>,
    /// y.
    pub y: LaneVec<L>,
    /// Velocity x.
    pub vx: LaneVec<L>,
    /// Velocity y.
    pub vy: LaneVec<L>,
}

impl<const L: usize> Phase<L> {
    /// A zero phase for `n` points.
    pub fn zeros(n: usize) -> Self {
        Phase {
            x: LaneVec::zeros(n),
            y: LaneVec::zeros(n),
            vx: LaneVec::zeros(n),
            vy: LaneVec::zeros(n),
        }
    }
}

/// Scratch space for one RK4 step, allocated once per simulation.
#[derive(Debug, Clone)]
pub struct Rk4Scratch<const L: usize> {
    k: [Phase<L>; 4],
    stage: Phase<L>,
    forces: Forces<L>,
}

/// Buffers of one derivative evaluation.
#[derive(Debug, Clone)]
struct Forces<const L: usize> {
    fx: LaneVec<L>,
    fy: LaneVec<L>,
    edge_fx: LaneVec<L>,
    edge_fy: LaneVec<L>,
    slip: LaneVec<L>,
}

impl<const L: usize> Rk4Scratch<L> {
    /// Scratch for `points` points and `edges` edges.
    pub fn new(points: usize, edges: usize) -> Self {
        Rk4Scratch {
            k: std::array::from_fn(|_| Phase::zeros(points)),
            stage: Phase::zeros(points),
            forces: Forces {
                fx: LaneVec::zeros(points),
                fy: LaneVec::zeros(points),
                edge_fx: LaneVec::zeros(edges),
                edge_fy: LaneVec::zeros(edges),
                slip: LaneVec::zeros(points),
            },
        }
    }
}

/// Per-substep inputs that stay constant across the four stages.
pub struct Frozen<'a, const L: usize> {
    /// The world.
    pub model: &'a Model,
    /// Points that can move; the others are fixed and influence nothing else.
    pub points: &'a [Range<usize>],
    /// The movable edges at each movable point, in chunks (see [`springs::spring_forces`]).
    pub incidence: &'a springs::Incidence,
    /// Goal length of every edge (the rest lengths move toward them, §4.2).
    pub goal: &'a [Lanes<L>],
    /// Spring constant of every edge, repeated per lane.
    pub stiffness: &'a [Lanes<L>],
    /// Movable points that are not fixed: the ones the step advances.
    pub unfixed: &'a [Range<usize>],
    /// Contact forces of this substep.
    pub cx: &'a [Lanes<L>],
    /// Contact forces of this substep.
    pub cy: &'a [Lanes<L>],
}

/// `get_pos_vel_slope(...) * dt`: writes the increment for state `s` into `k`, with the
/// rest lengths `rest` says.
#[inline(always)]
fn slope_times_dt<const L: usize>(
    frozen: &Frozen<'_, L>,
    s: &Phase<L>,
    rest: springs::RestLengths<'_, L>,
    k: &mut Phase<L>,
    scratch: &mut Forces<L>,
) {
    let Forces {
        fx,
        fy,
        edge_fx,
        edge_fy,
        slip,
    } = scratch;
    springs::spring_forces(
        frozen.model,
        frozen.incidence,
        (&s.x, &s.y),
        rest,
        frozen.stiffness,
        (edge_fx, edge_fy),
        (fx, fy),
    );
    for range in frozen.points {
        let flat = |v| flat(v, range);
        let (y, vx, vy) = (flat(&s.y), flat(&s.vx), flat(&s.vy));
        let slip = slip[range.clone()].as_flattened_mut();
        // tanh has no vector form: it is evaluated only where a point is below the ground.
        slip.fill(0.0);
        if y.iter().any(|&y| y < 0.0) {
            for ((slip, &y), &vx) in slip.iter_mut().zip(y).zip(vx) {
                if y < 0.0 {
                    let normal = y * -GROUND_K;
                    *slip = (vx * normal * DYNAMIC_FRICTION).tanh();
                }
            }
        }
        let (fx, fy) = (flat(fx), flat(fy));
        let (cx, cy) = (flat(frozen.cx), flat(frozen.cy));
        let kx = k.x[range.clone()].as_flattened_mut();
        for (kx, &vx) in kx.iter_mut().zip(vx) {
            *kx = vx * DT;
        }
        let ky = k.y[range.clone()].as_flattened_mut();
        for (ky, &vy) in ky.iter_mut().zip(vy) {
            *ky = vy * DT;
        }
        let kvx = k.vx[range.clone()].as_flattened_mut();
        for ((((kvx, &fx), &vx), &cx), (&y, &slip)) in kvx
            .iter_mut()
            .zip(fx)
            .zip(vx)
            .zip(cx)
            .zip(y.iter().zip(slip.iter()))
        {
            let normal = if y < 0.0 { y } else { 0.0 } * -GROUND_K;
            let mut force_x = fx + vx * -DRAG;
            force_x += cx;
            force_x += (-10.0 * DYNAMIC_FRICTION) * (normal * slip);
            *kvx = force_x / super::POINT_MASS * DT;
        }
        let kvy = k.vy[range.clone()].as_flattened_mut();
        for (((kvy, &fy), &vy), (&cy, &y)) in kvy.iter_mut().zip(fy).zip(vy).zip(cy.iter().zip(y)) {
            let normal = if y < 0.0 { y } else { 0.0 } * -GROUND_K;
            let mut force_y = fy + vy * -DRAG;
            force_y += super::POINT_MASS * -GRAVITY;
            force_y += cy;
            force_y += normal;
            *kvy = force_y / super::POINT_MASS * DT;
        }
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
        for range in points {
            let base = base[range.clone()].as_flattened();
            let k = k[range.clone()].as_flattened();
            let out = out[range.clone()].as_flattened_mut();
            match factor {
                Some(f) => {
                    for ((out, &base), &k) in out.iter_mut().zip(base).zip(k) {
                        *out = base + k * f;
                    }
                }
                None => {
                    for ((out, &base), &k) in out.iter_mut().zip(base).zip(k) {
                        *out = base + k;
                    }
                }
            }
        }
    }
}

/// `update_actuators` then `step_rk4(dt)`: moves the rest lengths `rest` toward their
/// goals (in the first stage's pass over the springs, which measures the same lengths),
/// then advances `state` by one substep; fixed points keep their state.
#[inline(always)]
pub fn rk4<const L: usize>(
    frozen: &Frozen<'_, L>,
    rest: &mut [Lanes<L>],
    state: &mut Phase<L>,
    scratch: &mut Rk4Scratch<L>,
) {
    use springs::RestLengths::{Fixed, Update};
    let Rk4Scratch { k, stage, forces } = scratch;
    let [k1, k2, k3, k4] = k;
    let goal = frozen.goal;
    slope_times_dt(frozen, state, Update { goal, rest }, k1, forces);
    offset(frozen.points, state, k1, Some(0.5), stage);
    slope_times_dt(frozen, stage, Fixed(rest), k2, forces);
    offset(frozen.points, state, k2, Some(0.5), stage);
    slope_times_dt(frozen, stage, Fixed(rest), k3, forces);
    offset(frozen.points, state, k3, None, stage);
    slope_times_dt(frozen, stage, Fixed(rest), k4, forces);
    let coordinates = [
        (&mut state.x, [&k1.x, &k2.x, &k3.x, &k4.x]),
        (&mut state.y, [&k1.y, &k2.y, &k3.y, &k4.y]),
        (&mut state.vx, [&k1.vx, &k2.vx, &k3.vx, &k4.vx]),
        (&mut state.vy, [&k1.vy, &k2.vy, &k3.vy, &k4.vy]),
    ];
    for (value, [k1, k2, k3, k4]) in coordinates {
        for range in frozen.unfixed {
            let flat = |v| flat(v, range);
            let (a, b, c, d) = (flat(k1), flat(k2), flat(k3), flat(k4));
            let value = value[range.clone()].as_flattened_mut();
            for ((value, (&a, &b)), (&c, &d)) in
                value.iter_mut().zip(a.iter().zip(b)).zip(c.iter().zip(d))
            {
                // Summed left to right, then divided, as Eigen evaluates it.
                *value += (a + 2.0 * b + 2.0 * c + d) / 6.0;
            }
        }
    }
}

/// The values of points `range`, all lanes, as one flat slice.
#[inline(always)]
fn flat<'a, const L: usize>(values: &'a [Lanes<L>], range: &Range<usize>) -> &'a [f64] {
    values[range.clone()].as_flattened()
}
