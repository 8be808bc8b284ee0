//! Shared helpers of the control tests: reference data, the Ubot's initial geometry, and a
//! small deterministic mock body for the episode runner.

// Each test binary uses a different subset of these helpers.
#![allow(dead_code)]

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use serde_json::Value;
use spikewalk_engine::control::snn::Homeostasis;
use spikewalk_engine::control::telemetry::ActuatorAxis;
use spikewalk_engine::control::{SnnInput, SnnSettings};
use std::sync::Arc;

use spikewalk_engine::control::Controller;
use spikewalk_engine::episode::{
    run_lanes, Bodies, EpisodeError, EpisodeOutcome, EpisodeSettings, FallPenalty,
};
use spikewalk_engine::task::{PlatformTask, Task};

/// A reference file from `tests/reference/`.
pub fn reference(name: &str) -> Value {
    let path = super::files::root().join("tests/reference").join(name);
    let text = std::fs::read_to_string(&path)
        .unwrap_or_else(|err| panic!("cannot read {}: {err}", path.display()));
    serde_json::from_str(&text).expect("reference file is JSON")
}

pub fn f64s(value: &Value) -> Vec<f64> {
    value
        .as_array()
        .expect("array")
        .iter()
        .map(|v| v.as_f64().expect("number"))
        .collect()
}

pub fn usizes(value: &Value) -> Vec<usize> {
    value
        .as_array()
        .expect("array")
        .iter()
        .map(|v| v.as_u64().expect("index") as usize)
        .collect()
}

pub fn corners_of(value: &Value) -> [usize; 4] {
    usizes(value).try_into().expect("four corners")
}

/// The Ubot's initial state as docs/control.md §5.1 describes it.
pub struct Ubot {
    pub xs: Vec<f64>,
    pub ys: Vec<f64>,
    pub actuator_corners: Vec<[usize; 4]>,
    pub geometry: Value,
}

/// Builds the Ubot's 32 initial positions from the docs/control.md §5.1 corner table and
/// the placement rule: a voxel (row r, col c) has its TL corner on grid point (c, r), TR (c
/// + 1, r), BL (c, r + 1), BR (c + 1, r + 1); grid point (c, r) starts at (3 + c, 6 − r).
pub fn ubot() -> Ubot {
    let geometry = reference("control_ubot_geometry.json");
    let point_count = geometry["point_count"].as_u64().unwrap() as usize;
    let at = usizes(&geometry["at"]);
    let rows = geometry["grid_rows"].as_u64().unwrap() as f64;
    let mut grid: Vec<Option<(usize, usize)>> = vec![None; point_count];
    for voxel in geometry["voxel_corners"].as_array().unwrap() {
        let rc = usizes(&voxel["voxel"]);
        let (row, col) = (rc[0], rc[1]);
        let corners = corners_of(&voxel["corners"]);
        let grid_points = [
            (col, row),
            (col + 1, row),
            (col, row + 1),
            (col + 1, row + 1),
        ];
        for (point, grid_point) in corners.into_iter().zip(grid_points) {
            match grid[point] {
                None => grid[point] = Some(grid_point),
                Some(existing) => assert_eq!(
                    existing, grid_point,
                    "corner table places point {point} on two grid points"
                ),
            }
        }
    }
    let mut xs = Vec::with_capacity(point_count);
    let mut ys = Vec::with_capacity(point_count);
    for (point, grid_point) in grid.iter().enumerate() {
        let (col, row) = grid_point.unwrap_or_else(|| panic!("point {point} is in no voxel"));
        xs.push(at[0] as f64 + col as f64);
        ys.push(at[1] as f64 + rows - row as f64);
    }
    let actuator_corners = geometry["actuators"]
        .as_array()
        .unwrap()
        .iter()
        .map(|actuator| corners_of(&actuator["corners"]))
        .collect();
    Ubot {
        xs,
        ys,
        actuator_corners,
        geometry,
    }
}

/// SNN settings with the paper's network (hidden [2], decay 0.1, no homeostasis).
pub fn snn_settings(input: SnnInput, scale_inputs: bool) -> SnnSettings {
    SnnSettings {
        input,
        scale_inputs,
        hidden_sizes: vec![2],
        hidden_decay: 0.1,
        output_decay: 0.1,
        homeostasis: Homeostasis::default(),
    }
}

/// A genome of `len` genes uniform in [−1, 1), reproducible from `seed`.
pub fn seeded_genome(len: usize, seed: u64) -> Vec<f64> {
    let mut rng = StdRng::seed_from_u64(seed);
    (0..len).map(|_| rng.random_range(-1.0..1.0)).collect()
}

/// A mock robot: one row of horizontal actuator voxels, an "inchworm". Each step every voxel
/// width relaxes 20 % toward its target; when the row grows its left end stays put, when it
/// shrinks its right end does, so alternating targets move it to the right.
///
/// Points: the top row 0..=n, then the bottom row n+1..=2n+1; voxel v has corners
/// `[v, v + 1, n + 1 + v, n + 2 + v]`. The bottom row starts at y = 1, the top at y = 2.
pub struct InchwormBody {
    voxels: usize,
    widths: Vec<f64>,
    targets: Vec<f64>,
    left_x: f64,
    lift: f64,
    /// Added to every y once per step (to test the fall penalty).
    pub lift_per_step: f64,
    /// Added to the bottom row's y once per step.
    pub feet_lift_per_step: f64,
    /// After this many steps every position reads NaN.
    pub nan_after: Option<usize>,
    /// Steps (0-based) in which `step` reports the self-collision abort.
    pub self_collision_at: Vec<usize>,
    steps: usize,
    /// Whether to log calls (off for the allocation test).
    pub log_calls: bool,
    /// Step count at each `set_action` call.
    pub set_action_at: Vec<usize>,
    /// Every action set, in order.
    pub actions_set: Vec<Vec<f64>>,
}

impl InchwormBody {
    pub fn new(voxels: usize) -> Self {
        Self {
            voxels,
            widths: vec![1.0; voxels],
            targets: vec![1.0; voxels],
            left_x: 3.0,
            lift: 0.0,
            lift_per_step: 0.0,
            feet_lift_per_step: 0.0,
            nan_after: None,
            self_collision_at: Vec::new(),
            steps: 0,
            log_calls: true,
            set_action_at: Vec::new(),
            actions_set: Vec::new(),
        }
    }

    pub fn steps_taken(&self) -> usize {
        self.steps
    }

    fn feet_lift(&self) -> f64 {
        self.feet_lift_per_step * self.steps as f64
    }
}

impl Bodies for InchwormBody {
    fn lanes(&self) -> usize {
        1
    }

    fn point_count(&self) -> usize {
        2 * (self.voxels + 1)
    }

    fn actuator_count(&self) -> usize {
        self.voxels
    }

    fn actuator_corners(&self) -> Vec<[usize; 4]> {
        let n = self.voxels;
        (0..n).map(|v| [v, v + 1, n + 1 + v, n + 2 + v]).collect()
    }

    fn actuator_axes(&self) -> Vec<ActuatorAxis> {
        vec![ActuatorAxis::Horizontal; self.voxels]
    }

    fn read_positions(&self, _lane: usize, xs: &mut [f64], ys: &mut [f64]) {
        if self.nan_after.is_some_and(|after| self.steps >= after) {
            xs.fill(f64::NAN);
            ys.fill(f64::NAN);
            return;
        }
        let columns = self.voxels + 1;
        let mut x = self.left_x;
        for column in 0..columns {
            xs[column] = x;
            xs[columns + column] = x;
            ys[column] = 2.0 + self.lift;
            ys[columns + column] = 1.0 + self.lift + self.feet_lift();
            if column < self.voxels {
                x += self.widths[column];
            }
        }
    }

    fn read_internal_positions(&self, lane: usize, xs: &mut [f64], ys: &mut [f64]) {
        self.read_positions(lane, xs, ys);
        for v in xs.iter_mut().chain(ys.iter_mut()) {
            *v *= spikewalk_engine::physics::constants::VOXEL_SIZE;
        }
    }

    fn read_velocities(&self, _lane: usize, vxs: &mut [f64], vys: &mut [f64]) {
        vxs.fill(0.0);
        vys.fill(0.0);
    }

    fn set_action(&mut self, _lane: usize, action: &[f64]) {
        self.targets.copy_from_slice(action);
        if self.log_calls {
            self.set_action_at.push(self.steps);
            self.actions_set.push(action.to_vec());
        }
    }

    fn reset(&mut self, _lane: usize) {
        *self = InchwormBody {
            nan_after: self.nan_after,
            self_collision_at: std::mem::take(&mut self.self_collision_at),
            log_calls: self.log_calls,
            lift_per_step: self.lift_per_step,
            feet_lift_per_step: self.feet_lift_per_step,
            ..InchwormBody::new(self.voxels)
        };
    }

    fn step(&mut self, self_collided: &mut [bool]) {
        let before: f64 = self.widths.iter().sum();
        for (width, target) in self.widths.iter_mut().zip(&self.targets) {
            *width += 0.2 * (target - *width);
        }
        let after: f64 = self.widths.iter().sum();
        if after < before {
            self.left_x += before - after;
        }
        self.lift += self.lift_per_step;
        self_collided[0] = self.self_collision_at.contains(&self.steps);
        self.steps += 1;
    }
}

/// One episode of `body` under the paper's task with fall penalty `penalty`, as the library
/// runs a lone world: `run_lanes` over its one lane.
pub fn run_penalised(
    body: &mut InchwormBody,
    controller: &mut dyn Controller,
    genome: &[f64],
    settings: &EpisodeSettings,
    penalty: FallPenalty,
) -> Result<EpisodeOutcome, EpisodeError> {
    let n = body.point_count();
    let (mut xs, mut ys) = (vec![0.0; n], vec![0.0; n]);
    body.read_positions(0, &mut xs, &mut ys);
    let task: Arc<dyn Task> = Arc::new(PlatformTask::new(
        SnnInput::Corners,
        penalty,
        body.actuator_corners(),
        (&xs, &ys),
    ));
    let outcomes = run_lanes(
        body,
        &task,
        &mut [controller],
        &[genome],
        settings,
        &mut |_, _, _| {},
        None,
    )?;
    Ok(outcomes.expect("no cancel flag").remove(0))
}

/// [`run_penalised`] without a fall penalty.
pub fn run_episode(
    body: &mut InchwormBody,
    controller: &mut dyn Controller,
    genome: &[f64],
    settings: &EpisodeSettings,
) -> Result<EpisodeOutcome, EpisodeError> {
    run_penalised(body, controller, genome, settings, FallPenalty::None)
}
