//! Turning the physics and the controller's state into frames: geometry, lengths, samples.

use crate::support::viz::ubot_sim;
use spikewalk_engine::world::VoxelType;
use spikewalk_viz::{
    platform, robot_topology, world_voxels, ControllerSample, FrameBlock, FrameLayout, Recorder,
    RecorderOptions, ReplayId, ReplayRecorder, Sink,
};

#[test]
fn the_ubot_topology_has_17_voxels_32_points_and_8_actuators_in_action_order() {
    let sim = ubot_sim();
    let topology = robot_topology(&sim, 2, 3).unwrap();
    assert_eq!(topology.points, 32);
    assert_eq!(topology.voxels.len(), 17);
    assert_eq!(topology.actuators, 8);
    for (a, actuator) in sim.actuators().iter().enumerate() {
        let voxel = topology
            .voxels
            .iter()
            .find(|v| v.actuator == Some(a as u32))
            .expect("every actuator has its voxel");
        // Both in the physics order TL, TR, BL, BR.
        assert_eq!(voxel.corners.map(|c| c as usize), actuator.corners, "a{a}");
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
fn the_world_outside_the_robot_is_every_platform_voxel_at_its_corners() {
    let world = world_voxels(&ubot_sim());
    assert_eq!(world.len(), 100);
    for voxel in &world {
        assert_eq!(voxel.kind, VoxelType::Fixed);
        let [tl, tr, bl, br] = voxel.corners;
        assert_eq!(
            (tl[1], tr[1], bl[1], br[1]),
            (1.0, 1.0, 0.0, 0.0),
            "{voxel:?}"
        );
        assert_eq!((tr[0] - tl[0], br[0] - bl[0]), (1.0, 1.0));
    }
}

#[test]
fn a_frame_block_holds_frames_of_any_layout_and_reads_back_what_was_written() {
    let layout = FrameLayout {
        points: 121,
        actuators: 20,
        neurons_per_network: 5,
        inputs_per_network: 7,
    };
    let mut block = FrameBlock::new(ReplayId(3), layout, 2);
    {
        let mut frame = block.push(10);
        frame.set_pos(120, [4.5, -1.25]);
        frame.target_mut()[19] = 1.6;
        frame.length_mut()[0] = 0.75;
        frame.membrane_mut()[99] = 0.5;
        frame.set_spiked(99, true);
        frame.set_spiked(100, true);
        frame.set_fitness(97.0);
    }
    {
        let mut frame = block.push(11);
        frame.inputs_mut()[139] = 2.0;
    }
    assert!(block.is_full());
    let first = block.frame(0);
    assert_eq!((first.step(), first.fitness()), (10, 97.0));
    assert_eq!(first.pos(120), [4.5, -1.25]);
    assert_eq!(first.target().len(), 20);
    assert_eq!(
        (first.target()[19], first.target()[0]),
        (1.6, 1.0),
        "targets start at rest"
    );
    assert_eq!(first.length()[0], 0.75);
    assert_eq!(first.membrane().len(), 100);
    assert!(first.spiked(99) && !first.spiked(98) && !first.spiked(100));
    assert!(first.inputs().is_none(), "not a sample step");
    let second = block.frame(1);
    assert_eq!(second.inputs().map(<[f32]>::len), Some(140));
    assert_eq!(second.inputs().unwrap()[139], 2.0);
    assert_eq!(second.membrane()[99], 0.0, "frames do not share values");
    block.reset(ReplayId(4), layout, 2);
    assert!(block.is_empty());
    assert_eq!(block.replay(), ReplayId(4));
}

#[test]
fn an_undeformed_actuator_has_length_one_and_a_driven_one_grows() {
    let recorder = Recorder::start(Sink::Memory, RecorderOptions::new("lengths", false)).unwrap();
    let viz = recorder.sender();
    let mut sim = ubot_sim();
    let mut replay = ReplayRecorder::start(&viz, "replay/genome", 0, 1, &sim, 2, 3).unwrap();
    let sample = ControllerSample::new(replay.layout());
    let first = replay.frame(&sim, 0, &sample, 100.0);
    let first = first.frame(0);
    assert_eq!(first.length().len(), 8);
    assert!(
        first.length().iter().all(|&l| (l - 1.0).abs() < 1e-6),
        "{:?}",
        first.length()
    );
    assert_eq!(first.pos(0), [3.0, 6.0]);
    for _ in 0..60 {
        sim.set_action(&[1.6; 8]).unwrap();
        sim.step();
    }
    let driven = replay.frame(&sim, 60, &sample, 100.0);
    let driven = driven.frame(0);
    assert!(
        driven.length().iter().all(|&l| l > 1.1),
        "{:?}",
        driven.length()
    );
    drop(viz);
    recorder.finish().unwrap();
}

#[test]
fn a_sample_scales_membranes_by_threshold_and_marks_spikes() {
    let layout = FrameLayout {
        points: 32,
        actuators: 8,
        neurons_per_network: 3,
        inputs_per_network: 2,
    };
    let mut sample = ControllerSample::new(layout);
    sample.set_neuron(0, 0.5, 2.0, false);
    sample.set_neuron(23, 3.0, 2.0, true);
    sample.set_neuron(5, 1.0, 0.0, true);
    assert_eq!(sample.membrane[0], 0.25);
    assert_eq!(sample.membrane[23], 1.5);
    assert!(
        sample.membrane[5].is_nan(),
        "no scale without a positive threshold"
    );
    let spiking = |sample: &ControllerSample| -> Vec<usize> {
        (0..24).filter(|&n| sample.spikes[n]).collect()
    };
    assert_eq!(spiking(&sample), [5, 23]);
    sample.set_neuron(5, 0.0, 1.0, false);
    assert_eq!(spiking(&sample), [23]);
    sample.set_neuron(24, 1.0, 1.0, true);
    assert_eq!(spiking(&sample), [23], "out-of-range neurons are ignored");
    sample.set_inputs(3, &[1.5, 2.5]);
    assert!(sample.sampled);
    assert_eq!(sample.inputs[6..8], [1.5, 2.5]);
    assert_eq!(sample.inputs[0..2], [0.0, 0.0]);
    sample.set_targets(&[0.6, 1.6]);
    assert_eq!(sample.target[..3], [0.6, 1.6, 1.0]);
    sample.clear();
    assert!(!sample.sampled && spiking(&sample).is_empty());
}
