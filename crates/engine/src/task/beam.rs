//! EvoGym 2.0's beam tasks (`evogym.envs.manipulate`), to the bit: `BeamToppler-v0`
//! (`ToppleBeam`: knock over a beam standing on pegs) and `BeamSlider-v0` (`SlideBeam`: slide
//! it to the left), the robot at voxel (1, 1) of each world; and `Catcher-v0`
//! (`CatchSmallRect`: catch a package that falls from above onto two pegs, the robot at
//! (22, 1) on Walker-v0's ground), whose observation is theirs with the package for the beam.
//! tests/reference/README.md
//! describes the measured episodes they are checked against. In EvoGym's arithmetic
//! ([`super::evogym`]), with the means before (1) and after (2) the step of the beam (b) and
//! the robot (r), from positions times 0.1 summed in order:
//!
//! - observation: the beam's mean position minus the robot's (x, y), the robot's mean
//!   velocity (x, y) times 0.1, the beam's the same way, the beam's orientation (radians),
//!   then every robot point's position minus the robot's mean (all x then all y) times 0.1:
//!   `7 + 2 n` values;
//! - reward: `|bx1 − rx1| − |bx2 − rx2|` (the robot coming closer to the beam), then for the
//!   toppler `+ |bx2 − bx1| + 3 |by2 − by1| + 10 (by1 − by2)`, for the slider `+ (bx2 − bx1)`;
//!   minus 3 when the self-collision test fired; plus 1 once the beam's mean x is below 0.2,
//!   which ends the episode, as the self-collision test does;
//! - the catcher's reward: `|rx1 − px1| − |rx2 − px2|` (the robot keeping under the package
//!   p), plus `10 (py2 − py1)` while the package's mean height `py2` is below 0.5 (5 voxels),
//!   minus 3 when the self-collision test fired, which alone ends its episode.

use crate::episode::Score;

use super::evogym::{
    mean_of_scaled, mean_velocity, relative_positions, return_score, unless_unstable,
    BENCHMARK_UNIT,
};
use super::{LaneView, Reward, StepView, Task};

/// EvoGym's environment id of the toppling.
pub const BEAM_TOPPLER_TASK: &str = "BeamToppler-v0";
/// EvoGym's environment id of the sliding.
pub const BEAM_SLIDER_TASK: &str = "BeamSlider-v0";
/// EvoGym's environment id of the catch.
pub const CATCHER_TASK: &str = "Catcher-v0";

/// The bonus for getting the beam there.
const DONE_BONUS: f64 = 1.0;
/// Below this height (voxels; EvoGym's `thresh_height = 5.0*self.VOXEL_SIZE`) the catcher
/// pays for the package's fall.
const CATCH_HEIGHT: f64 = 5.0;

/// One of EvoGym's beam tasks for one robot (see the [module](self) documentation).
#[derive(Debug, Clone)]
pub struct BeamTask {
    name: &'static str,
    points: usize,
    /// The beam's (the package's) load-order index in the world's model.
    beam: usize,
    /// Which reward.
    kind: BeamKind,
}

/// The reward of a [`BeamTask`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum BeamKind {
    /// The toppler's: the beam's every move and fall count.
    Topple,
    /// The slider's: the beam's move left counts.
    Slide,
    /// The catcher's: staying under the package, and its fall near the ground.
    Catch,
}

impl BeamTask {
    /// `BeamToppler-v0` for a robot of `points` point masses and the beam, object `beam`.
    pub fn toppler(points: usize, beam: usize) -> Self {
        BeamTask {
            name: BEAM_TOPPLER_TASK,
            points,
            beam,
            kind: BeamKind::Topple,
        }
    }

    /// `BeamSlider-v0` for a robot of `points` point masses and the beam, object `beam`.
    pub fn slider(points: usize, beam: usize) -> Self {
        BeamTask {
            name: BEAM_SLIDER_TASK,
            points,
            beam,
            kind: BeamKind::Slide,
        }
    }

    /// `Catcher-v0` for a robot of `points` point masses and the package, object `package`.
    pub fn catcher(points: usize, package: usize) -> Self {
        BeamTask {
            name: CATCHER_TASK,
            points,
            beam: package,
            kind: BeamKind::Catch,
        }
    }
}

impl Task for BeamTask {
    fn name(&self) -> &str {
        self.name
    }

    fn reads_velocities(&self) -> bool {
        true
    }

    fn reads_orientation(&self) -> bool {
        true
    }

    fn watched_object(&self) -> Option<usize> {
        Some(self.beam)
    }

    fn ends_on_non_finite(&self) -> bool {
        false
    }

    fn observation_len(&self) -> usize {
        7 + 2 * self.points
    }

    fn observe(&self, lane: &LaneView<'_>, out: &mut [f64]) {
        let beam = &lane.object;
        out[0] = mean_of_scaled(beam.xs) - mean_of_scaled(lane.xs);
        out[1] = mean_of_scaled(beam.ys) - mean_of_scaled(lane.ys);
        out[2..4].copy_from_slice(&mean_velocity(lane.vxs, lane.vys));
        out[4..6].copy_from_slice(&mean_velocity(beam.vxs, beam.vys));
        out[6] = beam.internal.orientation();
        relative_positions(lane, &mut out[7..7 + 2 * lane.xs.len()]);
    }

    fn reward(&self, step: &StepView<'_>, _state: &mut [f64]) -> Reward {
        let beam = &step.after.object;
        let (bx1, by1) = (
            mean_of_scaled(step.object_xs_before),
            mean_of_scaled(step.object_ys_before),
        );
        let (bx2, by2) = (mean_of_scaled(beam.xs), mean_of_scaled(beam.ys));
        let rx1 = mean_of_scaled(step.xs_before);
        let rx2 = mean_of_scaled(step.after.xs);
        if self.kind == BeamKind::Catch {
            // EvoGym writes |r − p|; a difference's absolute value does not depend on the
            // order, to the bit.
            let mut value = (rx1 - bx1).abs() - (rx2 - bx2).abs();
            if by2 < CATCH_HEIGHT * BENCHMARK_UNIT {
                value += 10.0 * (by2 - by1);
            }
            return unless_unstable(value, step.self_collision);
        }
        let mut value = (bx1 - rx1).abs() - (bx2 - rx2).abs();
        if self.kind == BeamKind::Topple {
            value += (bx2 - bx1).abs() * 1.0;
            value += (by2 - by1).abs() * 3.0;
            value += (by1 - by2) * 10.0;
        } else {
            value += (bx2 - bx1) * 1.0;
        }
        let mut reward = unless_unstable(value, step.self_collision);
        if bx2 < 2.0 * BENCHMARK_UNIT {
            reward.value += DONE_BONUS;
            reward.terminated = true;
        }
        reward
    }

    fn score(&self, lane: &LaneView<'_>, episode_return: f64) -> Score {
        return_score(lane, episode_return)
    }
}
