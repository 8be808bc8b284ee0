//! Turning a replayed episode into messages: geometry from the physics, frames per step.
//!
//! The controller side fills a [`ControllerSample`] (targets, membrane levels, spikes,
//! inputs) at each step; [`ReplayRecorder`] adds the positions and actuator lengths read from
//! the [`Simulation`] and sends the frames in reused blocks.

use std::sync::Arc;

use spikewalk_engine::physics::constants::VOXEL_SIZE;
use spikewalk_engine::physics::Simulation;

use super::messages::{
    FrameBlock, FrameLayout, FrameMut, Rect, ReplayId, RobotTopology, VizMsg, VoxelQuad, WorldVoxel,
};
use super::recorder::VizSender;
use super::VizError;

/// The robot's voxels as point-index quads, from the physics model.
///
/// `inputs_per_network` is how many inputs each network reads (2 for `corners`),
/// `neurons_per_network` how many neurons each network has (0 without networks).
pub fn robot_topology(
    sim: &Simulation,
    inputs_per_network: usize,
    neurons_per_network: usize,
) -> Result<RobotTopology, VizError> {
    let robot = sim.robot_index().ok_or(VizError::NoRobot)?;
    let object = &sim.model().objects[robot];
    let first = object.points.start;
    let local = |p: usize| u32::try_from(p - first).unwrap_or(u32::MAX);
    let voxels = object
        .voxels
        .iter()
        .enumerate()
        .map(|(v, voxel)| {
            // The model keeps corners TL, TR, BR, BL; quads use the physics order TL, TR, BL, BR.
            let [tl, tr, br, bl] = voxel.points;
            VoxelQuad {
                corners: [local(tl), local(tr), local(bl), local(br)],
                kind: voxel.kind,
                actuator: object
                    .actuators
                    .iter()
                    .position(|&a| a == v)
                    .map(|a| u32::try_from(a).unwrap_or(u32::MAX)),
            }
        })
        .collect();
    let topology = RobotTopology {
        points: object.points.len(),
        voxels,
        actuators: object.actuators.len(),
        inputs_per_network,
        neurons_per_network,
    };
    topology.validate()?;
    Ok(topology)
}

/// Every voxel of the world outside the robot, at its initial corners, in voxels.
pub fn world_voxels(sim: &Simulation) -> Vec<WorldVoxel> {
    let model = sim.model();
    let robot = sim.robot_index();
    let corner = |p: usize| {
        [
            (model.initial_x[p] / VOXEL_SIZE) as f32,
            (model.initial_y[p] / VOXEL_SIZE) as f32,
        ]
    };
    model
        .objects
        .iter()
        .enumerate()
        .filter(|&(i, _)| Some(i) != robot)
        .flat_map(|(_, o)| o.voxels.iter())
        .map(|voxel| {
            let [tl, tr, br, bl] = voxel.points;
            WorldVoxel {
                corners: [corner(tl), corner(tr), corner(bl), corner(br)],
                kind: voxel.kind,
            }
        })
        .collect()
}

/// Every fixed object of the world as one box (its points' bounding box), in voxels.
pub fn platform(sim: &Simulation) -> Vec<Rect> {
    let model = sim.model();
    model
        .objects
        .iter()
        .filter(|o| o.is_static && !o.points.is_empty())
        .map(|o| {
            let xs = o.points.clone().map(|p| model.initial_x[p] / VOXEL_SIZE);
            let ys = o.points.clone().map(|p| model.initial_y[p] / VOXEL_SIZE);
            let (x0, x1) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
                (lo.min(x), hi.max(x))
            });
            let (y0, y1) = ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), y| {
                (lo.min(y), hi.max(y))
            });
            Rect {
                x: x0 as f32,
                y: y0 as f32,
                w: (x1 - x0) as f32,
                h: (y1 - y0) as f32,
            }
        })
        .collect()
}

/// What the controller contributes to one frame, sized once for a robot and reused.
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerSample {
    /// Target of each actuator in force for the coming step.
    pub target: Vec<f32>,
    /// Membrane level ÷ threshold per global neuron.
    pub membrane: Vec<f32>,
    /// Whether each global neuron spiked at this step.
    pub spikes: Vec<bool>,
    /// Inputs of every network (network-major), meaningful when `sampled`.
    pub inputs: Vec<f32>,
    /// The controller sampled its inputs at this step.
    pub sampled: bool,
    inputs_per_network: usize,
}

impl ControllerSample {
    /// A sample for frames of `layout`: targets at rest (1), no spikes, no inputs.
    pub fn new(layout: FrameLayout) -> Self {
        ControllerSample {
            target: vec![1.0; layout.actuators],
            membrane: vec![0.0; layout.neurons()],
            spikes: vec![false; layout.neurons()],
            inputs: vec![0.0; layout.inputs()],
            sampled: false,
            inputs_per_network: layout.inputs_per_network,
        }
    }

    /// Forgets this step's spikes and inputs (targets and membranes stay), for reuse.
    pub fn clear(&mut self) {
        self.spikes.fill(false);
        self.sampled = false;
    }

    /// Sets the targets from an action vector (extra values are ignored).
    pub fn set_targets(&mut self, action: &[f64]) {
        for (t, &a) in self.target.iter_mut().zip(action) {
            *t = a as f32;
        }
    }

    /// Records neuron `n`'s pre-reset membrane `level` against its `threshold`, and whether
    /// it spiked. The plotted value is `level / threshold` (1 at the firing point); a
    /// threshold ≤ 0 has no such scale and is plotted as a gap (NaN). Neurons beyond the
    /// layout are ignored.
    pub fn set_neuron(&mut self, n: usize, level: f64, threshold: f64, spiked: bool) {
        let (Some(membrane), Some(spike)) = (self.membrane.get_mut(n), self.spikes.get_mut(n))
        else {
            return;
        };
        *membrane = if threshold > 0.0 {
            (level / threshold) as f32
        } else {
            f32::NAN
        };
        *spike = spiked;
    }

    /// Records the inputs network `actuator` read at this step (beyond the layout: ignored).
    pub fn set_inputs(&mut self, actuator: usize, values: &[f64]) {
        let width = self.inputs_per_network;
        let Some(row) = self
            .inputs
            .get_mut(actuator * width..(actuator + 1) * width)
        else {
            return;
        };
        self.sampled = true;
        for (slot, &v) in row.iter_mut().zip(values) {
            *slot = v as f32;
        }
    }
}

/// Frames one [`FrameBlock`] holds: a replay hands its frames to the logging thread in
/// blocks of this many. Sending each frame as it is made would wake the logging thread (a
/// system call) for nearly every frame, since the logger keeps up; in blocks, it wakes
/// about once per block and the simulation thread keeps its pace.
pub const FRAME_BLOCK: usize = 32;

/// Sends one replay: its start, its frames in blocks, its end.
///
/// Replay messages wait for room in the channel (never dropped), so the replay runs at the
/// logger's speed at worst. Blocks come from the recorder's pool and go back to it once
/// logged, so recording allocates nothing per frame.
pub struct ReplayRecorder {
    sender: VizSender,
    replay: ReplayId,
    layout: FrameLayout,
    /// Per actuator: the two actuated edges as robot-local point pairs, and the rest length
    /// of the pair, in voxels.
    edges: Vec<([(usize, usize); 2], f32)>,
    xs: Vec<f64>,
    ys: Vec<f64>,
    block: Option<Box<FrameBlock>>,
}

impl ReplayRecorder {
    /// Announces a replay under `prefix` (see [`super::paths`]) of the genome of
    /// `generation`, with the robot and world of `sim`, whose networks read
    /// `inputs_per_network` inputs and have `neurons_per_network` neurons.
    pub fn start(
        sender: &VizSender,
        prefix: impl Into<String>,
        generation: u64,
        every: u32,
        sim: &Simulation,
        inputs_per_network: usize,
        neurons_per_network: usize,
    ) -> Result<Self, VizError> {
        let topology = robot_topology(sim, inputs_per_network, neurons_per_network)?;
        let robot = sim.robot_index().ok_or(VizError::NoRobot)?;
        let model = sim.model();
        let first = model.objects[robot].points.start;
        let edges = sim
            .actuators()
            .iter()
            .map(|a| {
                let pair = a
                    .edges
                    .map(|e| (model.edge_a[e] - first, model.edge_b[e] - first));
                let rest = (model.init_length[a.edges[0]] + model.init_length[a.edges[1]])
                    / 2.0
                    / VOXEL_SIZE;
                (pair, rest as f32)
            })
            .collect();
        let replay = sender.next_replay_id();
        let layout = topology.layout();
        let n = topology.points;
        sender.send(VizMsg::ReplayStart {
            replay,
            prefix: prefix.into(),
            generation,
            every,
            topology: Arc::new(topology),
            world: Arc::new(world_voxels(sim)),
        })?;
        Ok(ReplayRecorder {
            sender: sender.clone(),
            replay,
            layout,
            edges,
            xs: vec![0.0; n],
            ys: vec![0.0; n],
            block: None,
        })
    }

    /// The id this replay's frames carry.
    pub fn id(&self) -> ReplayId {
        self.replay
    }

    /// The shape of this replay's frames.
    pub fn layout(&self) -> FrameLayout {
        self.layout
    }

    /// A new all-zero frame of `step` to fill in; a full block is sent first.
    pub fn next_frame(&mut self, step: u64) -> Result<FrameMut<'_>, VizError> {
        if self.block.as_ref().is_some_and(|b| b.is_full()) {
            self.flush()?;
        }
        let block = match self.block.take() {
            Some(block) => block,
            None => self
                .sender
                .frame_block(self.replay, self.layout, FRAME_BLOCK)?,
        };
        Ok(self.block.insert(block).push(step))
    }

    /// Sends the frames made so far.
    pub fn flush(&mut self) -> Result<(), VizError> {
        match self.block.take() {
            Some(block) if !block.is_empty() => self.sender.send(VizMsg::Frames(block)),
            Some(block) => {
                self.block = Some(block);
                Ok(())
            }
            None => Ok(()),
        }
    }

    /// Fills `frame` with the positions and actuator lengths `sim` reports now, the
    /// controller's `sample` and the `fitness` so far.
    fn fill(
        frame: &mut FrameMut<'_>,
        (xs, ys): (&[f64], &[f64]),
        edges: &[([(usize, usize); 2], f32)],
        sample: &ControllerSample,
        fitness: f64,
    ) {
        frame.set_positions(xs, ys);
        let length = |(a, b): (usize, usize)| {
            let dx = xs[a] - xs[b];
            let dy = ys[a] - ys[b];
            (dx * dx + dy * dy).sqrt()
        };
        for (slot, &(pair, rest)) in frame.length_mut().iter_mut().zip(edges) {
            let mean = (length(pair[0]) + length(pair[1])) / 2.0;
            *slot = mean as f32 / rest;
        }
        for (slot, &t) in frame.target_mut().iter_mut().zip(&sample.target) {
            *slot = t;
        }
        for (slot, &m) in frame.membrane_mut().iter_mut().zip(&sample.membrane) {
            *slot = m;
        }
        for (n, &spiked) in sample.spikes.iter().enumerate() {
            frame.set_spiked(n, spiked);
        }
        if sample.sampled {
            for (slot, &v) in frame.inputs_mut().iter_mut().zip(&sample.inputs) {
                *slot = v;
            }
        }
        frame.set_fitness(fitness);
    }

    /// The frame of `step` on its own, for inspection: positions and actuator lengths as
    /// `sim` reports them now (after `step` steps), plus the controller's `sample` and the
    /// `fitness` so far. [`Self::record`] is what sends frames.
    pub fn frame(
        &mut self,
        sim: &Simulation,
        step: u64,
        sample: &ControllerSample,
        fitness: f64,
    ) -> FrameBlock {
        sim.robot_positions(&mut self.xs, &mut self.ys);
        let mut block = FrameBlock::new(self.replay, self.layout, 1);
        Self::fill(
            &mut block.push(step),
            (&self.xs, &self.ys),
            &self.edges,
            sample,
            fitness,
        );
        block
    }

    /// Builds the frame of `step` (see [`Self::frame`]) and queues it; frames go out a
    /// block at a time.
    pub fn record(
        &mut self,
        sim: &Simulation,
        step: u64,
        sample: &ControllerSample,
        fitness: f64,
    ) -> Result<(), VizError> {
        sim.robot_positions(&mut self.xs, &mut self.ys);
        let (xs, ys) = (std::mem::take(&mut self.xs), std::mem::take(&mut self.ys));
        let edges = std::mem::take(&mut self.edges);
        let result = self.next_frame(step).map(|mut frame| {
            Self::fill(&mut frame, (&xs, &ys), &edges, sample, fitness);
        });
        (self.xs, self.ys, self.edges) = (xs, ys, edges);
        result
    }

    /// Sends the frames not sent yet and ends the replay with its results;
    /// `evaluated_fitness` is the fitness the genome had when it was evaluated (a WARN
    /// event is logged if the replay differs).
    pub fn end(
        mut self,
        fitness: f64,
        displacement: f64,
        steps: u64,
        evaluated_fitness: Option<f64>,
    ) -> Result<(), VizError> {
        self.flush()?;
        self.sender.send(VizMsg::ReplayEnd {
            replay: self.replay,
            fitness,
            displacement,
            steps,
            evaluated_fitness,
        })
    }
}
