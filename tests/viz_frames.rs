//! Turning the physics and the controller's state into frames: geometry, lengths, samples.

mod viz_support;

use spikewalk::viz::messages::MAX_NEURONS;
use spikewalk::viz::{
    platform, robot_topology, ControllerSample, Recorder, RecorderOptions, ReplayRecorder, Sink,
};
use spikewalk::world::VoxelType;
use viz_support::ubot_sim;

#[test]
fn the_ubot_topology_has_17_voxels_32_points_and_8_actuators_in_action_order() {
    let sim = ubot_sim();
    let topology = robot_topology(&sim, 2).unwrap();
    assert_eq!(topology.points, 32);
    assert_eq!(topology.voxels.len(), 17);
    assert_eq!(topology.actuators, 8);
    for (a, actuator) in sim.actuators().iter().enumerate() {
        let voxel = topology
            .voxels
            .iter()
            .find(|v| v.actuator == Some(a as u8))
            .expect("every actuator has its voxel");
        // Both in the physics order TL, TR, BL, BR.
        assert_eq!(voxel.corners.map(usize::from), actuator.corners, "a{a}");
        assert_eq!(voxel.kind, actuator.kind);
    }
    let passive = topology.voxels.iter().filter(|v| v.actuator.is_none());
    assert!(passive.clone().all(|v| !v.kind.is_actuator()));
    assert_eq!(
        passive.filter(|v| v.kind == VoxelType::Soft).count(),
        3,
        "row 1 of the Ubot: S . S . S"
    );
}

#[test]
fn the_platform_is_one_box_whose_top_is_the_robots_floor() {
    let rects = platform(&ubot_sim());
    assert_eq!(rects.len(), 1);
    let r = rects[0];
    assert_eq!((r.x, r.w), (0.0, 100.0));
    assert_eq!(r.y + r.h, 1.0, "the Ubot stands at y = 1");
}

#[test]
fn an_undeformed_actuator_has_length_one_and_a_driven_one_grows() {
    let recorder = Recorder::start(Sink::Memory, RecorderOptions::new("lengths", false)).unwrap();
    let viz = recorder.sender();
    let mut sim = ubot_sim();
    let mut replay = ReplayRecorder::start(&viz, "replay/genome", 0, 1, &sim, 2).unwrap();
    let sample = ControllerSample::default();
    let first = replay.frame(&sim, 0, &sample, 100.0);
    assert!(
        first.length[..8].iter().all(|&l| (l - 1.0).abs() < 1e-6),
        "{:?}",
        first.length
    );
    assert_eq!(first.pos[0], [3.0, 6.0]);
    for _ in 0..60 {
        sim.set_action(&[1.6; 8]).unwrap();
        sim.step();
    }
    let driven = replay.frame(&sim, 60, &sample, 100.0);
    assert!(
        driven.length[..8].iter().all(|&l| l > 1.1),
        "{:?}",
        driven.length
    );
    drop(viz);
    recorder.finish().unwrap();
}

#[test]
fn a_sample_scales_membranes_by_threshold_and_sets_spike_bits() {
    let mut sample = ControllerSample::default();
    sample.set_neuron(0, 0.5, 2.0, false);
    sample.set_neuron(23, 3.0, 2.0, true);
    sample.set_neuron(5, 1.0, 0.0, true);
    assert_eq!(sample.membrane[0], 0.25);
    assert_eq!(sample.membrane[23], 1.5);
    assert!(
        sample.membrane[5].is_nan(),
        "no scale without a positive threshold"
    );
    assert_eq!(sample.spikes, (1 << 23) | (1 << 5));
    sample.set_neuron(5, 0.0, 1.0, false);
    assert_eq!(sample.spikes, 1 << 23);
    sample.set_neuron(MAX_NEURONS, 1.0, 1.0, true);
    assert_eq!(sample.spikes, 1 << 23, "out-of-range neurons are ignored");
    sample.set_inputs(3, &[1.5, 2.5]);
    let inputs = sample.inputs.expect("inputs set");
    assert_eq!(inputs[3][..2], [1.5, 2.5]);
    assert_eq!(inputs[0][..2], [0.0, 0.0]);
    sample.set_targets(&[0.6, 1.6]);
    assert_eq!(sample.target[..3], [0.6, 1.6, 1.0]);
}
