//! The derivative function and the classical RK4 step (docs/physics.md §5.1–§5.2), for `L`
//! worlds in lockstep: every per-point value is an array with one entry per world ("lane"),
//! and every lane sees exactly the operations, in exactly the order, that a single world
//! would.

use std::ops::Range;

use super::aligned::LaneVec;
use super::constants::{DRAG, DT, GRAVITY, POINT_MASS};
use super::contact::ground;
use super::springs;
use super::{lanes, Lanes};
use crate::world::Model;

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

/// Lanes from which a stage finishes each point as soon as its spring force is summed,
/// inside the pass over the springs, so that the per-point work overlaps the springs'
/// square roots and divisions. With fewer lanes a point's values fill less than a vector:
/// the points are finished after the pass, in flat loops over points × lanes, which
/// vectorize across points. 16 lanes is where the per-point stages win
/// (docs/performance.md §6).
const PER_POINT_LANES: usize = 16;

/// Scratch space for one RK4 step, allocated once per simulation.
#[derive(Debug, Clone)]
pub struct Rk4Scratch<const L: usize> {
    /// The increments of the first three stages.
    k: [Phase<L>; 3],
    /// The stages' states, alternately: a stage reads one while the next is written.
    stages: [Phase<L>; 2],
    forces: Forces<L>,
}

/// Buffers of one pass over the springs.
#[derive(Debug, Clone)]
struct Forces<const L: usize> {
    edge_fx: LaneVec<L>,
    edge_fy: LaneVec<L>,
    /// What only the flat loops use: the points' spring forces and ground friction, and
    /// the last stage's increments.
    fx: LaneVec<L>,
    fy: LaneVec<L>,
    slip: LaneVec<L>,
    k4: Phase<L>,
}

impl<const L: usize> Rk4Scratch<L> {
    /// Scratch for `points` points and `edges` edges.
    pub fn new(points: usize, edges: usize) -> Self {
        // Empty where stages finish each point inside the spring pass.
        let flat = if L >= PER_POINT_LANES { 0 } else { points };
        Rk4Scratch {
            k: std::array::from_fn(|_| Phase::zeros(points)),
            stages: std::array::from_fn(|_| Phase::zeros(points)),
            forces: Forces {
                edge_fx: LaneVec::zeros(edges),
                edge_fy: LaneVec::zeros(edges),
                fx: LaneVec::zeros(flat),
                fy: LaneVec::zeros(flat),
                slip: LaneVec::zeros(flat),
                k4: Phase::zeros(flat),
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
    /// Goal length of every edge (the rest lengths move toward them, docs/physics.md §4.2).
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
    let Rk4Scratch {
        k: [k1, k2, k3],
        stages: [a, b],
        forces,
    } = scratch;
    let update = Update {
        goal: frozen.goal,
        rest: &mut *rest,
    };
    let half = Some(0.5);
    let then = Then::offset(state, half, k1, a);
    stage(frozen, state, update, then, forces);
    let then = Then::offset(state, half, k2, b);
    stage(frozen, a, Fixed(rest), then, forces);
    let then = Then::offset(state, None, k3, a);
    stage(frozen, b, Fixed(rest), then, forces);
    let then = Then::Combine {
        k: [k1, k2, k3],
        state,
    };
    stage(frozen, a, Fixed(rest), then, forces);
}

/// What a stage does with the increments `k = get_pos_vel_slope(s) * dt` it makes.
enum Then<'a, const L: usize> {
    /// Keeps them in `k` and sets the next stage's state, `next = base + k * factor`
    /// (`None`: `+ k`), coordinate by coordinate.
    Offset {
        base: &'a Phase<L>,
        factor: Option<f64>,
        k: &'a mut Phase<L>,
        next: &'a mut Phase<L>,
    },
    /// The last stage: `state += (k1 + 2 k2 + 2 k3 + k4) / 6` where the point is not
    /// fixed (fixed points keep their state).
    Combine {
        k: [&'a Phase<L>; 3],
        state: &'a mut Phase<L>,
    },
}

impl<'a, const L: usize> Then<'a, L> {
    /// [`Then::Offset`]: keep the increments in `k`, `next = base + k * factor`.
    fn offset(
        base: &'a Phase<L>,
        factor: Option<f64>,
        k: &'a mut Phase<L>,
        next: &'a mut Phase<L>,
    ) -> Self {
        Then::Offset {
            base,
            factor,
            k,
            next,
        }
    }
}

/// One RK4 stage at state `s`: the pass over the springs with the rest lengths `rest`,
/// then each point's increments, used as `then` says: per point inside the pass, or in
/// flat loops after it (see [`PER_POINT_LANES`]).
#[inline(always)]
fn stage<const L: usize>(
    frozen: &Frozen<'_, L>,
    s: &Phase<L>,
    rest: springs::RestLengths<'_, L>,
    then: Then<'_, L>,
    forces: &mut Forces<L>,
) {
    let Forces {
        edge_fx,
        edge_fy,
        fx,
        fy,
        slip,
        k4,
    } = forces;
    if L >= PER_POINT_LANES {
        let sink = &mut PerPoint { frozen, s, then };
        spring_pass(frozen, s, rest, (edge_fx, edge_fy), sink);
    } else {
        spring_pass(frozen, s, rest, (edge_fx, edge_fy), &mut Keep { fx, fy });
        finish_flat(frozen, s, (fx, fy), (slip, k4), then);
    }
}

/// The pass over the springs at state `s`, each point's force handed to `sink`.
#[inline(always)]
fn spring_pass<const L: usize>(
    frozen: &Frozen<'_, L>,
    s: &Phase<L>,
    rest: springs::RestLengths<'_, L>,
    edges: (&mut [Lanes<L>], &mut [Lanes<L>]),
    sink: &mut impl springs::ForceSink<L>,
) {
    let (model, incidence, stiffness) = (frozen.model, frozen.incidence, frozen.stiffness);
    springs::spring_forces(model, incidence, (&s.x, &s.y), rest, stiffness, edges, sink);
}

/// A [`springs::ForceSink`] that keeps the forces for the flat loops.
struct Keep<'a, const L: usize> {
    fx: &'a mut [Lanes<L>],
    fy: &'a mut [Lanes<L>],
}

impl<const L: usize> springs::ForceSink<L> for Keep<'_, L> {
    #[inline(always)]
    fn take(&mut self, p: usize, (fx, fy): (Lanes<L>, Lanes<L>)) {
        (self.fx[p], self.fy[p]) = (fx, fy);
    }
}

/// A [`springs::ForceSink`] that finishes each point at once: its increments at state
/// `s`, used as `then` says.
struct PerPoint<'a, const L: usize> {
    frozen: &'a Frozen<'a, L>,
    s: &'a Phase<L>,
    then: Then<'a, L>,
}

impl<const L: usize> springs::ForceSink<L> for PerPoint<'_, L> {
    #[inline(always)]
    fn take(&mut self, p: usize, (fx, fy): (Lanes<L>, Lanes<L>)) {
        let frozen = self.frozen;
        let k = increment(frozen, self.s, p, (fx, fy));
        match &mut self.then {
            Then::Offset {
                base,
                factor,
                k: kept,
                next,
            } => {
                let factor = *factor;
                let coordinates = [
                    (&base.x, &mut kept.x, &mut next.x),
                    (&base.y, &mut kept.y, &mut next.y),
                    (&base.vx, &mut kept.vx, &mut next.vx),
                    (&base.vy, &mut kept.vy, &mut next.vy),
                ];
                for ((base, kept, next), k) in coordinates.into_iter().zip(k) {
                    let base = base[p];
                    kept[p] = k;
                    next[p] = match factor {
                        Some(f) => lanes(|l| base[l] + k[l] * f),
                        None => lanes(|l| base[l] + k[l]),
                    };
                }
            }
            Then::Combine {
                k: [k1, k2, k3],
                state,
            } => {
                if frozen.model.fixed[p] {
                    return;
                }
                let coordinates = [
                    (&mut state.x, [&k1.x, &k2.x, &k3.x]),
                    (&mut state.y, [&k1.y, &k2.y, &k3.y]),
                    (&mut state.vx, [&k1.vx, &k2.vx, &k3.vx]),
                    (&mut state.vy, [&k1.vy, &k2.vy, &k3.vy]),
                ];
                for ((value, [k1, k2, k3]), k4) in coordinates.into_iter().zip(k) {
                    let (v, a, b, c) = (value[p], k1[p], k2[p], k3[p]);
                    value[p] = lanes(|l| combine(v[l], [a[l], b[l], c[l], k4[l]]));
                }
            }
        }
    }
}

/// `get_pos_vel_slope(...) * dt` of point `p` at state `s` whose spring force is
/// `(fx, fy)`: the increments of x, y, vx and vy.
#[inline(always)]
fn increment<const L: usize>(
    frozen: &Frozen<'_, L>,
    s: &Phase<L>,
    p: usize,
    (fx, fy): (Lanes<L>, Lanes<L>),
) -> [Lanes<L>; 4] {
    let (y, vx, vy) = (s.y[p], s.vx[p], s.vy[p]);
    let mut slip = [0.0; L];
    if ground::any_below(&y) {
        for ((slip, &y), &vx) in slip.iter_mut().zip(&y).zip(&vx) {
            *slip = ground::slip(y, vx);
        }
    }
    let (cx, cy) = (frozen.cx[p], frozen.cy[p]);
    [
        lanes(|l| vx[l] * DT),
        lanes(|l| vy[l] * DT),
        lanes(|l| vx_increment(fx[l], vx[l], cx[l], y[l], slip[l])),
        lanes(|l| vy_increment(fy[l], vy[l], cy[l], y[l])),
    ]
}

/// Every movable point's increments at state `s` with spring forces `(fx, fy)`, in flat
/// loops over points × lanes, used as `then` says.
#[inline(always)]
fn finish_flat<const L: usize>(
    frozen: &Frozen<'_, L>,
    s: &Phase<L>,
    (fx, fy): (&[Lanes<L>], &[Lanes<L>]),
    (slip, k4): (&mut [Lanes<L>], &mut Phase<L>),
    then: Then<'_, L>,
) {
    match then {
        Then::Offset {
            base,
            factor,
            k,
            next,
        } => {
            increments(frozen, s, (fx, fy), slip, k);
            offsets(frozen.points, base, k, factor, next);
        }
        Then::Combine {
            k: [k1, k2, k3],
            state,
        } => {
            increments(frozen, s, (fx, fy), slip, k4);
            combine_all(frozen.unfixed, [k1, k2, k3, k4], state);
        }
    }
}

/// `state += (k1 + 2 k2 + 2 k3 + k4) / 6` at the points `unfixed`, in flat loops.
#[inline(always)]
fn combine_all<const L: usize>(
    unfixed: &[Range<usize>],
    [k1, k2, k3, k4]: [&Phase<L>; 4],
    state: &mut Phase<L>,
) {
    let coordinates = [
        (&mut state.x, [&k1.x, &k2.x, &k3.x, &k4.x]),
        (&mut state.y, [&k1.y, &k2.y, &k3.y, &k4.y]),
        (&mut state.vx, [&k1.vx, &k2.vx, &k3.vx, &k4.vx]),
        (&mut state.vy, [&k1.vy, &k2.vy, &k3.vy, &k4.vy]),
    ];
    for (value, [k1, k2, k3, k4]) in coordinates {
        for range in unfixed {
            let flat = |v| flat(v, range);
            let (a, b, c, d) = (flat(k1), flat(k2), flat(k3), flat(k4));
            let value = value[range.clone()].as_flattened_mut();
            for ((value, (&a, &b)), (&c, &d)) in
                value.iter_mut().zip(a.iter().zip(b)).zip(c.iter().zip(d))
            {
                *value = combine(*value, [a, b, c, d]);
            }
        }
    }
}

/// `get_pos_vel_slope(...) * dt`: writes the increments at state `s`, with spring forces
/// `(fx, fy)`, into `k`, in flat loops.
#[inline(always)]
fn increments<const L: usize>(
    frozen: &Frozen<'_, L>,
    s: &Phase<L>,
    (fx, fy): (&[Lanes<L>], &[Lanes<L>]),
    slip: &mut [Lanes<L>],
    k: &mut Phase<L>,
) {
    for range in frozen.points {
        let flat = |v| flat(v, range);
        let (y, vx, vy) = (flat(&s.y), flat(&s.vx), flat(&s.vy));
        let slip = slip[range.clone()].as_flattened_mut();
        slip.fill(0.0);
        if ground::any_below(y) {
            for ((slip, &y), &vx) in slip.iter_mut().zip(y).zip(vx) {
                *slip = ground::slip(y, vx);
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
            *kvx = vx_increment(fx, vx, cx, y, slip);
        }
        let kvy = k.vy[range.clone()].as_flattened_mut();
        for (((kvy, &fy), &vy), (&cy, &y)) in kvy.iter_mut().zip(fy).zip(vy).zip(cy.iter().zip(y)) {
            *kvy = vy_increment(fy, vy, cy, y);
        }
    }
}

/// `next = base + k * factor`, coordinate by coordinate, in flat loops.
#[inline(always)]
fn offsets<const L: usize>(
    points: &[Range<usize>],
    base: &Phase<L>,
    k: &Phase<L>,
    factor: Option<f64>,
    next: &mut Phase<L>,
) {
    let coordinates = [
        (&base.x, &k.x, &mut next.x),
        (&base.y, &k.y, &mut next.y),
        (&base.vx, &k.vx, &mut next.vx),
        (&base.vy, &k.vy, &mut next.vy),
    ];
    for (base, k, next) in coordinates {
        for range in points {
            let base = flat(base, range);
            let k = flat(k, range);
            let next = next[range.clone()].as_flattened_mut();
            match factor {
                Some(f) => {
                    for ((next, &base), &k) in next.iter_mut().zip(base).zip(k) {
                        *next = base + k * f;
                    }
                }
                None => {
                    for ((next, &base), &k) in next.iter_mut().zip(base).zip(k) {
                        *next = base + k;
                    }
                }
            }
        }
    }
}

/// The increment of velocity x: spring force `fx`, drag, contact force `cx` and the
/// ground's friction (`slip` from [`ground::slip`]), over the mass, times dt.
#[inline(always)]
fn vx_increment(fx: f64, vx: f64, cx: f64, y: f64, slip: f64) -> f64 {
    let mut force_x = fx + vx * -DRAG;
    force_x += cx;
    force_x += ground::friction(ground::normal(y), slip);
    force_x / POINT_MASS * DT
}

/// The increment of velocity y: spring force `fy`, drag, gravity, contact force `cy` and
/// the ground's normal force, over the mass, times dt.
#[inline(always)]
fn vy_increment(fy: f64, vy: f64, cy: f64, y: f64) -> f64 {
    let mut force_y = fy + vy * -DRAG;
    force_y += POINT_MASS * -GRAVITY;
    force_y += cy;
    force_y += ground::normal(y);
    force_y / POINT_MASS * DT
}

/// RK4's step of one value: summed left to right, then divided, as Eigen evaluates it.
#[inline(always)]
fn combine(value: f64, [a, b, c, d]: [f64; 4]) -> f64 {
    value + (a + 2.0 * b + 2.0 * c + d) / 6.0
}

/// The values of points `range`, all lanes, as one flat slice.
#[inline(always)]
fn flat<'a, const L: usize>(values: &'a [Lanes<L>], range: &Range<usize>) -> &'a [f64] {
    values[range.clone()].as_flattened()
}
