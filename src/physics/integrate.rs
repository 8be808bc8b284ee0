//! The derivative function and the classical RK4 step (spec §5.1–§5.2).

use std::ops::Range;

use super::springs;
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
#[derive(Debug, Clone, Default)]
pub struct Phase {
    /// x.
    pub x: Vec<f64>,
    /// y.
    pub y: Vec<f64>,
    /// Velocity x.
    pub vx: Vec<f64>,
    /// Velocity y.
    pub vy: Vec<f64>,
}

impl Phase {
    /// A zero phase for `n` points.
    pub fn zeros(n: usize) -> Self {
        Phase {
            x: vec![0.0; n],
            y: vec![0.0; n],
            vx: vec![0.0; n],
            vy: vec![0.0; n],
        }
    }
}

/// Scratch space for one RK4 step, allocated once per simulation.
#[derive(Debug, Clone)]
pub struct Rk4Scratch {
    k: [Phase; 4],
    stage: Phase,
    fx: Vec<f64>,
    fy: Vec<f64>,
    edge_fx: Vec<f64>,
    edge_fy: Vec<f64>,
}

impl Rk4Scratch {
    /// Scratch for `points` points and `edges` edges.
    pub fn new(points: usize, edges: usize) -> Self {
        Rk4Scratch {
            k: std::array::from_fn(|_| Phase::zeros(points)),
            stage: Phase::zeros(points),
            fx: vec![0.0; points],
            fy: vec![0.0; points],
            edge_fx: vec![0.0; edges],
            edge_fy: vec![0.0; edges],
        }
    }
}

/// Per-substep inputs that stay constant across the four stages.
pub struct Frozen<'a> {
    /// The world.
    pub model: &'a Model,
    /// Points that can move; the others are fixed and influence nothing else.
    pub points: &'a [Range<usize>],
    /// Edges that join movable points.
    pub edges: &'a [Range<usize>],
    /// Rest lengths of this substep.
    pub rest: &'a [f64],
    /// Contact forces of this substep.
    pub cx: &'a [f64],
    /// Contact forces of this substep.
    pub cy: &'a [f64],
}

/// `get_pos_vel_slope(...) * dt`: writes the increment for state `s` into `k`.
fn slope_times_dt(
    frozen: &Frozen<'_>,
    s: &Phase,
    k: &mut Phase,
    fx: &mut [f64],
    fy: &mut [f64],
    edge_fx: &mut [f64],
    edge_fy: &mut [f64],
) {
    fx.fill(0.0);
    fy.fill(0.0);
    springs::add_spring_forces(
        frozen.model,
        frozen.edges,
        &s.x,
        &s.y,
        frozen.rest,
        edge_fx,
        edge_fy,
        fx,
        fy,
    );
    for i in frozen.points.iter().cloned().flatten() {
        let mut force_x = fx[i] + s.vx[i] * -DRAG;
        let mut force_y = fy[i] + s.vy[i] * -DRAG;
        force_y += super::POINT_MASS * -GRAVITY;
        force_x += frozen.cx[i];
        force_y += frozen.cy[i];
        let below = s.y[i] < 0.0;
        let normal = if below { s.y[i] } else { 0.0 } * -GROUND_K;
        force_y += normal;
        let slip = if below {
            (s.vx[i] * normal * DYNAMIC_FRICTION).tanh()
        } else {
            0.0
        };
        force_x += (-10.0 * DYNAMIC_FRICTION) * (normal * slip);
        k.x[i] = s.vx[i] * DT;
        k.y[i] = s.vy[i] * DT;
        k.vx[i] = force_x / super::POINT_MASS * DT;
        k.vy[i] = force_y / super::POINT_MASS * DT;
    }
}

/// `stage = base + k * factor`, coordinate by coordinate.
fn offset(
    points: &[Range<usize>],
    base: &Phase,
    k: &Phase,
    factor: Option<f64>,
    stage: &mut Phase,
) {
    let pairs = [
        (&base.x, &k.x, &mut stage.x),
        (&base.y, &k.y, &mut stage.y),
        (&base.vx, &k.vx, &mut stage.vx),
        (&base.vy, &k.vy, &mut stage.vy),
    ];
    for (base, k, out) in pairs {
        for i in points.iter().cloned().flatten() {
            out[i] = match factor {
                Some(f) => base[i] + k[i] * f,
                None => base[i] + k[i],
            };
        }
    }
}

/// `step_rk4(dt)`: advances `state` by one substep; fixed points keep their state.
pub fn rk4(frozen: &Frozen<'_>, state: &mut Phase, fixed: &[bool], scratch: &mut Rk4Scratch) {
    let Rk4Scratch {
        k,
        stage,
        fx,
        fy,
        edge_fx,
        edge_fy,
    } = scratch;
    let [k1, k2, k3, k4] = k;
    slope_times_dt(frozen, state, k1, fx, fy, edge_fx, edge_fy);
    offset(frozen.points, state, k1, Some(0.5), stage);
    slope_times_dt(frozen, stage, k2, fx, fy, edge_fx, edge_fy);
    offset(frozen.points, state, k2, Some(0.5), stage);
    slope_times_dt(frozen, stage, k3, fx, fy, edge_fx, edge_fy);
    offset(frozen.points, state, k3, None, stage);
    slope_times_dt(frozen, stage, k4, fx, fy, edge_fx, edge_fy);
    let combine = |a: f64, b: f64, c: f64, d: f64| (a + 2.0 * b + 2.0 * c + d) / 6.0;
    for i in frozen.points.iter().cloned().flatten() {
        if fixed[i] {
            continue;
        }
        state.x[i] += combine(k1.x[i], k2.x[i], k3.x[i], k4.x[i]);
        state.y[i] += combine(k1.y[i], k2.y[i], k3.y[i], k4.y[i]);
        state.vx[i] += combine(k1.vx[i], k2.vx[i], k3.vx[i], k4.vx[i]);
        state.vy[i] += combine(k1.vy[i], k2.vy[i], k3.vy[i], k4.vy[i]);
    }
}
