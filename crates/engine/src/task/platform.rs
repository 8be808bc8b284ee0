//! The paper's task (docs/control.md §6, §9): a robot walks along its world, the Ubot on
//! the 100-voxel platform in the paper. Fitness 100 − dx, dx the displacement of the mean x
//! of the robot's points, with the optional fall penalty of docs/control.md §9.1.
//!
//! Its observation is the raw telemetry the spiking controllers read (docs/control.md §5:
//! per actuator, in action order, the `corners` or `all_dist` distances); its reward the
//! step's change of the mean x, in voxels, so that the rewards of an episode add up to dx
//! (up to rounding: the fitness is computed from the positions, not from the sum).

use crate::control::telemetry::{self, RobotCorners};
use crate::control::SnnInput;
use crate::episode::{score, FallPenalty, Score};
use crate::numeric::numpy_mean;

use super::{LaneView, Reward, StepView, Task};

/// The name the Python package registers the paper's task under.
pub const PLATFORM_TASK: &str = "UbotPlatform-v0";

/// The paper's task for one robot. See the [module](self) documentation.
#[derive(Debug, Clone)]
pub struct PlatformTask {
    input: SnnInput,
    fall_penalty: FallPenalty,
    actuator_corners: Vec<[usize; 4]>,
    robot_corners: Option<RobotCorners>,
    /// The bottom-row points at time 0, which the fall penalty looks at.
    feet: Vec<usize>,
}

impl PlatformTask {
    /// The task for a robot with these actuators (`[TL, TR, BL, BR]` corner points, in
    /// action order) whose points start at `initial` (voxel units): its observations are
    /// the `input` telemetry, its fitness is voided by `fall_penalty` when that applies.
    pub fn new(
        input: SnnInput,
        fall_penalty: FallPenalty,
        actuator_corners: Vec<[usize; 4]>,
        initial: (&[f64], &[f64]),
    ) -> Self {
        PlatformTask {
            input,
            fall_penalty,
            robot_corners: telemetry::robot_corners(initial.0, initial.1),
            feet: telemetry::bottom_row_points(initial.1),
            actuator_corners,
        }
    }
}

impl Task for PlatformTask {
    fn name(&self) -> &str {
        PLATFORM_TASK
    }

    fn observation_len(&self) -> usize {
        let actuators = self.actuator_corners.len();
        self.input.input_count(actuators) * actuators
    }

    fn observe(&self, lane: &LaneView<'_>, out: &mut [f64]) {
        let mut centres = vec![[0.0; 2]; self.actuator_corners.len()];
        telemetry::actuator_centres(lane.xs, lane.ys, &self.actuator_corners, &mut centres);
        match (self.input, self.robot_corners) {
            (SnnInput::Corners, Some(corners)) => {
                telemetry::corner_inputs(lane.xs, lane.ys, &centres, corners, out)
            }
            (SnnInput::Corners, None) => out.fill(f64::NAN),
            (SnnInput::AllDist, _) => telemetry::all_dist_inputs(&centres, out),
        }
    }

    fn reward(&self, step: &StepView<'_>, _state: &mut [f64]) -> Reward {
        Reward {
            value: numpy_mean(step.after.xs) - numpy_mean(step.xs_before),
            terminated: false,
        }
    }

    fn score(&self, lane: &LaneView<'_>, _episode_return: f64) -> Score {
        score(
            (lane.initial_xs, lane.initial_ys),
            (lane.xs, lane.ys),
            &self.feet,
            self.fall_penalty,
        )
    }
}
