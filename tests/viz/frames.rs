//! Turning the physics and an episode record into frames: geometry, lengths, membranes and
//! spikes, through the one replay path.

use crate::support::viz::{recording_chunks, replay_with, scalars_of, ubot_sim, Constant};
use spikewalk_engine::control::{ControlError, ControlProbe, Controller};
use spikewalk_engine::world::VoxelType;
use spikewalk_viz::{
    platform, robot_topology, world_voxels, FrameBlock, FrameLayout, Recorder, RecorderOptions,
    ReplayId, Sink,
};

#[test]
fn the_ubot_topology_has_17_voxels_32_points_and_8_actuators_in_action_order() {
    let sim = ubot_sim();
    let topology = robot_topology(sim.model(), 2, 3).unwrap();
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
    let rects = platform(ubot_sim().model());
    assert_eq!(rects.len(), 1);
    let r = rects[0];
    assert_eq!((r.x, r.w), (0.0, 100.0));
    assert_eq!(r.y + r.h, 1.0, "the Ubot stands at y = 1");
}

#[test]
fn the_world_outside_the_robot_is_every_platform_voxel_at_its_corners() {
    let world = world_voxels(ubot_sim().model());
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

/// What a memory recording of `body` holds.
fn recorded(body: impl FnOnce(&spikewalk_viz::VizSender)) -> Vec<rerun::log::LogMsg> {
    let recorder = Recorder::start(Sink::Memory, RecorderOptions::new("frames", false)).unwrap();
    body(&recorder.sender());
    recorder.finish().unwrap().memory.unwrap().take()
}

#[test]
fn an_undeformed_actuator_has_length_one_and_a_driven_one_grows() {
    let mut outcome = None;
    let msgs = recorded(|viz| {
        outcome = Some(replay_with(viz, "replay/genome", 0, 60, 1, &mut Constant(1.6)).unwrap());
    });
    let record = outcome.unwrap().record.unwrap();
    // Frames hold positions as f32.
    assert_eq!(
        (
            record.positions(0).0[0] as f32,
            record.positions(0).1[0] as f32
        ),
        (3.0, 6.0),
        "point 0 of the first frame"
    );
    let chunks = recording_chunks(&msgs);
    for a in 0..8 {
        let length = scalars_of(
            &chunks,
            &format!("replay/genome/actuators/a{a}/length"),
            "step",
        );
        let at = |step: i64| length.iter().find(|&&(t, _)| t == step).unwrap().1;
        assert!((at(0) - 1.0).abs() < 1e-6, "a{a} at rest: {}", at(0));
        assert!(at(60) > 1.1, "a{a} driven: {}", at(60));
    }
}

/// A controller whose one update shows fixed neuron levels, thresholds and spikes.
struct FixedProbe {
    levels: [f64; 24],
    thresholds: [f64; 24],
    spikes: [f64; 24],
    inputs: [f64; 16],
}

impl Controller for FixedProbe {
    fn actuator_count(&self) -> usize {
        8
    }
    fn genome_len(&self) -> usize {
        0
    }
    fn reset(&mut self, _: &[f64], _: &[f64], _: &[f64]) -> Result<(), ControlError> {
        Ok(())
    }
    fn act(&mut self, _: usize, _: &[f64], _: &[f64], a: &mut [f64]) -> Result<(), ControlError> {
        a.fill(1.0);
        Ok(())
    }
    fn probe(&self) -> ControlProbe<'_> {
        ControlProbe {
            raw_inputs: &self.inputs,
            fed_inputs: &self.inputs,
            inputs_per_actuator: 2,
            spikes: &self.spikes,
            levels: &self.levels,
            thresholds: &self.thresholds,
            neurons_per_actuator: 3,
        }
    }
}

#[test]
fn a_replay_scales_membranes_by_threshold_and_marks_spikes() {
    let mut probe = FixedProbe {
        levels: [0.0; 24],
        thresholds: [1.0; 24],
        spikes: [0.0; 24],
        inputs: [0.0; 16],
    };
    (probe.levels[0], probe.thresholds[0]) = (0.5, 2.0);
    (probe.levels[23], probe.thresholds[23], probe.spikes[23]) = (3.0, 2.0, 1.0);
    (probe.levels[5], probe.thresholds[5], probe.spikes[5]) = (1.0, 0.0, 1.0);
    probe.inputs[6..8].copy_from_slice(&[1.5, 2.5]);
    let msgs = recorded(|viz| {
        replay_with(viz, "replay/genome", 0, 1, 1, &mut probe).unwrap();
    });
    let chunks = recording_chunks(&msgs);
    let rows = |path: &str| scalars_of(&chunks, &format!("replay/genome/{path}"), "step");
    let first = |path: &str| rows(path)[0];
    assert_eq!(first("membrane/a0/h0"), (0, 0.25));
    assert_eq!(first("membrane/a7/out"), (0, 1.5));
    assert!(
        first("membrane/a1/out").1.is_nan(),
        "no scale without a positive threshold"
    );
    let spiked_at_0 = |path: &str| rows(path).iter().any(|&(t, _)| t == 0);
    assert!(spiked_at_0("snn/a1/out") && spiked_at_0("snn/a7/out"));
    assert!(!spiked_at_0("snn/a0/h0") && !spiked_at_0("snn/a7/h1"));
    assert_eq!(first("inputs/a3/d0"), (0, 1.5));
    assert_eq!(first("inputs/a3/d1"), (0, 2.5));
    assert_eq!(first("inputs/a0/d0"), (0, 0.0));
}
