//! EvoGym's self-collision abort in a batch (docs/physics.md §8): a lane whose test fires
//! ends its step at that substep, while the other lanes compute on. Its state is held aside
//! at once and put back when the step ends, so that it ends exactly where a lone world
//! would.

use super::super::aligned::LaneVec;
use super::Batch;

impl<const L: usize> Batch<L> {
    /// The per-lane arrays a step changes, in a fixed order.
    fn lane_arrays(&mut self) -> [&mut LaneVec<L>; 7] {
        [
            &mut self.state.x,
            &mut self.state.y,
            &mut self.state.vx,
            &mut self.state.vy,
            &mut self.last_x,
            &mut self.last_y,
            &mut self.rest,
        ]
    }

    /// Copies lane `lane`'s state aside: the rest of this step must not change it.
    pub(super) fn hold(&mut self, lane: usize) {
        let mut held = std::mem::take(&mut self.held[lane]);
        held.clear();
        for array in self.lane_arrays() {
            held.extend(array.iter().map(|v| v[lane]));
        }
        self.held[lane] = held;
    }

    /// Puts back what [`Self::hold`] kept.
    pub(super) fn release(&mut self, lane: usize) {
        let held = std::mem::take(&mut self.held[lane]);
        let mut values = held.iter();
        for array in self.lane_arrays() {
            for v in array.iter_mut() {
                v[lane] = *values
                    .next()
                    .expect("held as many values as the arrays have");
            }
        }
        self.held[lane] = held;
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use super::super::Batch;
    use crate::world::{Model, Scene};

    fn ubot_batch() -> Batch<4> {
        // The shipped robots load by these names from anywhere (`world::read_text`).
        let scene = Scene::load(
            std::path::Path::new("robots/platform.json"),
            std::path::Path::new("robots/ubot.json"),
            (3, 1),
        )
        .expect("the shipped Ubot world loads");
        Batch::new(Arc::new(Model::build(&scene)))
    }

    fn lane_state(batch: &mut Batch<4>, lane: usize) -> Vec<u64> {
        batch
            .lane_arrays()
            .iter()
            .flat_map(|array| array.iter().map(|v| v[lane].to_bits()))
            .collect()
    }

    /// The self-collision abort is rare in real runs (no reference run triggers it), so the
    /// mechanism that freezes an aborted lane for the rest of the step is checked directly:
    /// a held lane comes back exactly as it was, the others keep moving.
    #[test]
    fn a_held_lane_is_restored_exactly_while_the_others_move_on() {
        let mut batch = ubot_batch();
        for lane in 0..4 {
            batch.set_lane_action(lane, &[1.6 - 0.2 * lane as f64; 8]);
        }
        for _ in 0..40 {
            batch.substep();
        }
        let held = lane_state(&mut batch, 2);
        let other = lane_state(&mut batch, 1);
        batch.hold(2);
        for _ in 0..7 {
            batch.substep();
        }
        assert_ne!(
            lane_state(&mut batch, 2),
            held,
            "the held lane computed on meanwhile"
        );
        batch.release(2);
        assert_eq!(lane_state(&mut batch, 2), held, "and came back exactly");
        assert_ne!(lane_state(&mut batch, 1), other, "the other lanes moved on");
    }
}
