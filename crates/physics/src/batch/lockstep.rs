//! [`Lockstep`]: a [`Batch`] whose width is chosen at run time. Everything that steps many
//! copies of a world (the engine's evaluations and episodes, the Python `SimBatch`) picks
//! its widths here, once: [`Lockstep::plan`] cuts the copies into the widest batches that
//! fit, so that every width a caller meets is one of [`Lockstep::WIDTHS`].

use std::ops::Range;
use std::sync::Arc;

use super::{Batch, Simd};
use crate::world::Model;
use crate::Actuator;

/// One lockstep batch of 1, 2, 4, 8 or 16 lanes, its width chosen at run time. Every lane is
/// bit for bit the lone world it would be in a [`crate::Simulation`].
#[derive(Debug, Clone)]
pub enum Lockstep {
    /// One lane.
    W1(Batch<1>),
    /// Two lanes.
    W2(Batch<2>),
    /// Four lanes.
    W4(Batch<4>),
    /// Eight lanes.
    W8(Batch<8>),
    /// Sixteen lanes.
    W16(Batch<16>),
}

/// Calls `$body` with `$batch` bound to the `Batch<L>` inside `$self`, whatever `L`.
macro_rules! each_width {
    ($self:expr, $batch:ident => $body:expr) => {
        match $self {
            Lockstep::W1($batch) => $body,
            Lockstep::W2($batch) => $body,
            Lockstep::W4($batch) => $body,
            Lockstep::W8($batch) => $body,
            Lockstep::W16($batch) => $body,
        }
    };
}

impl Lockstep {
    /// The widths a batch can have, widest first. Sixteen lanes are two AVX-512 registers per
    /// value: while one half waits on the divider the other has work (docs/performance.md).
    pub const WIDTHS: [usize; 5] = [16, 8, 4, 2, 1];

    /// The widest batch.
    pub const MAX_WIDTH: usize = 16;

    /// The widest width that fits `remaining` copies (1 for none).
    pub fn width_for(remaining: usize) -> usize {
        Self::WIDTHS
            .into_iter()
            .find(|&width| width <= remaining)
            .unwrap_or(1)
    }

    /// Copies `0..count` cut into batches for `threads` threads: one nearly equal share per
    /// thread, in copy order, each share cut into the widest batches that fit, so that the
    /// threads finish together. Returns each batch's range of copies, in order.
    pub fn plan(count: usize, threads: usize) -> Vec<Range<usize>> {
        let threads = threads.max(1);
        let mut batches = Vec::new();
        let mut start = 0;
        for share in 0..threads {
            let end = count * (share + 1) / threads;
            let mut first = start;
            while first < end {
                let width = Self::width_for(end - first);
                batches.push(first..first + width);
                first += width;
            }
            start = end;
        }
        batches
    }

    /// `width` copies of `model` at time 0 (`width` must be one of [`Self::WIDTHS`]).
    pub fn new(model: Arc<Model>, width: usize) -> Self {
        match width {
            16 => Lockstep::W16(Batch::new(model)),
            8 => Lockstep::W8(Batch::new(model)),
            4 => Lockstep::W4(Batch::new(model)),
            2 => Lockstep::W2(Batch::new(model)),
            1 => Lockstep::W1(Batch::new(model)),
            _ => panic!("a lockstep batch is 1, 2, 4, 8 or 16 lanes wide, not {width}"),
        }
    }

    /// Lanes stepped together.
    pub fn width(&self) -> usize {
        each_width!(self, batch => batch.width())
    }

    /// Uses `simd` for the substeps (it must be available: see [`Simd::is_available`]).
    pub fn set_simd(&mut self, simd: Simd) {
        each_width!(self, batch => batch.set_simd(simd))
    }

    /// The static world description.
    pub fn model(&self) -> &Model {
        each_width!(self, batch => batch.model())
    }

    /// The shared model.
    pub fn shared_model(&self) -> Arc<Model> {
        each_width!(self, batch => batch.shared_model())
    }

    /// The robot's actuators in action order (empty without a robot).
    pub fn actuators(&self) -> &[Actuator] {
        each_width!(self, batch => batch.actuators())
    }

    /// Index of the robot object in load order, if the world has one.
    pub fn robot_index(&self) -> Option<usize> {
        each_width!(self, batch => batch.robot_index())
    }

    /// Number of points of the robot (0 without a robot).
    pub fn robot_point_count(&self) -> usize {
        each_width!(self, batch => batch.robot_point_count())
    }

    /// Completed steps of lane `lane`.
    pub fn time(&self, lane: usize) -> u64 {
        each_width!(self, batch => batch.time(lane))
    }

    /// Sets lane `lane`'s actuator targets ([`Batch::set_lane_action`]; no clipping).
    pub fn set_lane_action(&mut self, lane: usize, action: &[f64]) {
        each_width!(self, batch => batch.set_lane_action(lane, action))
    }

    /// One step of every lane ([`Batch::step`]); `self_collided[lane]` says whether
    /// EvoGym's self-collision test ended lane `lane`'s step early.
    pub fn step(&mut self, self_collided: &mut [bool]) {
        each_width!(self, batch => self_collided.copy_from_slice(&batch.step()))
    }

    /// Lane `lane`'s positions of object `object`, voxel units, last completed step
    /// ([`Batch::object_positions`]).
    pub fn object_positions(&self, lane: usize, object: usize, xs: &mut [f64], ys: &mut [f64]) {
        each_width!(self, batch => batch.object_positions(lane, object, xs, ys))
    }

    /// Lane `lane`'s positions of object `object`, internal units, last completed step
    /// ([`Batch::object_internal_positions`]).
    pub fn object_internal_positions(
        &self,
        lane: usize,
        object: usize,
        xs: &mut [f64],
        ys: &mut [f64],
    ) {
        each_width!(self, batch => batch.object_internal_positions(lane, object, xs, ys))
    }

    /// Lane `lane`'s velocities of object `object`, voxel units per second, last completed
    /// step ([`Batch::object_velocities`]).
    pub fn object_velocities(&self, lane: usize, object: usize, vxs: &mut [f64], vys: &mut [f64]) {
        each_width!(self, batch => batch.object_velocities(lane, object, vxs, vys))
    }

    /// Lane `lane`'s robot positions ([`Batch::robot_positions`]).
    pub fn robot_positions(&self, lane: usize, xs: &mut [f64], ys: &mut [f64]) {
        each_width!(self, batch => batch.robot_positions(lane, xs, ys))
    }

    /// Lane `lane`'s current state of every point, internal units ([`Batch::lane_state`]).
    pub fn lane_state(
        &self,
        lane: usize,
        positions: (&mut [f64], &mut [f64]),
        velocities: (&mut [f64], &mut [f64]),
    ) {
        each_width!(self, batch => batch.lane_state(lane, positions, velocities))
    }

    /// Puts lane `lane` back into a saved state ([`Batch::restore_lane`]).
    pub fn restore_lane(
        &mut self,
        lane: usize,
        time: u64,
        positions: (&[f64], &[f64]),
        velocities: (&[f64], &[f64]),
    ) {
        each_width!(self, batch => batch.restore_lane(lane, time, positions, velocities))
    }

    /// Lane `lane` back at time 0: the model's initial positions, at rest. Goals stay what
    /// the last action made them, as after EvoGym's `reset`.
    pub fn reset_lane(&mut self, lane: usize) {
        each_width!(self, batch => batch.reset_lane(lane))
    }
}

#[cfg(test)]
mod tests {
    use super::Lockstep;

    #[test]
    fn a_plan_cuts_each_threads_share_into_the_widest_batches() {
        let widths = |count, threads| -> Vec<usize> {
            Lockstep::plan(count, threads)
                .iter()
                .map(|range| range.len())
                .collect()
        };
        assert_eq!(widths(48, 2), [16, 8, 16, 8]);
        assert_eq!(widths(31, 1), [16, 8, 4, 2, 1]);
        assert_eq!(widths(3, 4), [1, 1, 1]);
        assert_eq!(widths(0, 2), Vec::<usize>::new());
        let covered: Vec<usize> = Lockstep::plan(37, 3).into_iter().flatten().collect();
        assert_eq!(
            covered,
            (0..37).collect::<Vec<_>>(),
            "every copy once, in order"
        );
    }
}
