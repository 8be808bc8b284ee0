//! Restoring a saved state (EvoGym's `revert`): stepping on from it repeats the original
//! run bit for bit, in a lone world and in one lane of a batch.

use std::sync::Arc;

use spikewalk_physics::{Batch, PhysicsError, Simulation};

/// The square schedule of `tests/reference/`: 1.6 for 12 steps, 0.6 for 12, ...
fn square(t: usize) -> [f64; 8] {
    [if (t / 12).is_multiple_of(2) { 1.6 } else { 0.6 }; 8]
}

type State = (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>);

fn state(sim: &Simulation) -> State {
    let (x, y) = sim.current_positions();
    let (vx, vy) = sim.current_velocities();
    (x.to_vec(), y.to_vec(), vx.to_vec(), vy.to_vec())
}

fn bits(values: &[f64]) -> Vec<u64> {
    values.iter().map(|v| v.to_bits()).collect()
}

fn robot_positions(sim: &Simulation) -> Vec<u64> {
    let n = sim.robot_point_count();
    let (mut xs, mut ys) = (vec![0.0; n], vec![0.0; n]);
    sim.robot_positions(&mut xs, &mut ys);
    bits(&[xs, ys].concat())
}

#[test]
fn stepping_on_from_a_restored_state_repeats_the_run() {
    let mut sim = crate::support::ubot_sim();
    let mut saved = None;
    let mut first_run = Vec::new();
    for t in 0..120 {
        if t == 60 {
            saved = Some(state(&sim));
        }
        sim.set_action(&square(t)).unwrap();
        assert!(!sim.step().self_collision);
        if t >= 60 {
            first_run.push(robot_positions(&sim));
        }
    }
    let (x, y, vx, vy) = saved.unwrap();
    sim.restore(60, (&x, &y), (&vx, &vy)).unwrap();
    assert_eq!(sim.time(), 60);
    let mut reported = vec![0.0; sim.robot_point_count()];
    let mut reported_y = reported.clone();
    sim.robot_positions(&mut reported, &mut reported_y);
    let n = reported.len();
    let voxels: Vec<f64> = x[..n].iter().map(|v| v / 0.1).collect();
    assert_eq!(
        bits(&reported),
        bits(&voxels),
        "restored positions are reported"
    );
    for t in 60..120 {
        sim.set_action(&square(t)).unwrap();
        sim.step();
        assert_eq!(robot_positions(&sim), first_run[t - 60], "step {t}");
    }
}

#[test]
fn a_restored_batch_lane_repeats_a_lone_world() {
    let mut lone = crate::support::ubot_sim();
    let initial = state(&lone);
    let mut batch: Batch<2> = Batch::new(lone.shared_model());
    for t in 0..40 {
        lone.set_action(&square(t)).unwrap();
        lone.step();
        batch.set_lane_action(0, &square(t));
        batch.set_lane_action(1, &[1.0; 8]);
        batch.step();
    }
    // Lane 1 goes back to time 0 and then follows the lone world's schedule from there.
    let (x, y, vx, vy) = &initial;
    batch.restore_lane(1, 0, (x, y), (vx, vy));
    assert_eq!(batch.time(1), 0);
    let mut fresh = Simulation::new(Arc::clone(&lone.shared_model()));
    for t in 0..40 {
        fresh.set_action(&square(t)).unwrap();
        fresh.step();
        batch.set_lane_action(1, &square(t));
        batch.step();
    }
    let n = fresh.robot_point_count();
    let (mut xs, mut ys) = (vec![0.0; n], vec![0.0; n]);
    batch.robot_positions(1, &mut xs, &mut ys);
    assert_eq!(bits(&[xs, ys].concat()), robot_positions(&fresh));
}

#[test]
fn a_state_of_the_wrong_length_is_an_error() {
    let mut sim = crate::support::ubot_sim();
    let short = vec![0.0; 10];
    let error = sim
        .restore(0, (&short, &short), (&short, &short))
        .unwrap_err();
    assert_eq!(
        error,
        PhysicsError::StateLength {
            expected: 234,
            found: 10
        }
    );
    assert_eq!(sim.time(), 0);
}

#[test]
fn a_state_that_moves_a_fixed_point_is_an_error() {
    let mut sim = crate::support::ubot_sim();
    let (mut x, y, vx, vy) = state(&sim);
    let fixed = (0..x.len())
        .find(|&p| sim.model().fixed[p])
        .expect("the platform's points are fixed");
    let original = x[fixed];
    x[fixed] += 0.01;
    let error = sim.restore(0, (&x, &y), (&vx, &vy)).unwrap_err();
    assert_eq!(error, PhysicsError::FixedPointMoved(fixed));
    assert_eq!(
        error.to_string(),
        format!("the state moves point {fixed}, which is fixed")
    );
    x[fixed] = original;
    sim.restore(0, (&x, &y), (&vx, &vy))
        .expect("a state with the fixed points in place restores");
}
