//! Turning a replayed episode into messages: geometry from the physics, one [`Frame`] per step.
//!
//! The controller side fills a [`ControllerSample`] (targets, membrane levels, spikes,
//! inputs) at each step; [`ReplayRecorder`] adds the positions and actuator lengths read from
//! the [`Simulation`] and sends the frame.

use std::sync::Arc;

use crate::physics::Simulation;
use crate::world::build::VOXEL_SIZE;

use super::messages::{
    Frame, Rect, ReplayId, RobotTopology, VizMsg, VoxelQuad, MAX_ACTUATORS, MAX_INPUTS, MAX_NEURONS,
};
use super::recorder::VizSender;
use super::VizError;

/// The robot's voxels as point-index quads, from the physics model.
///
/// `inputs_per_network` is how many inputs each network reads (2 for `corners`).
pub fn robot_topology(
    sim: &Simulation,
    inputs_per_network: usize,
) -> Result<RobotTopology, VizError> {
    let robot = sim.robot_index().ok_or(VizError::NoRobot)?;
    let object = &sim.model().objects[robot];
    let first = object.points.start;
    let local = |p: usize| u16::try_from(p - first).unwrap_or(u16::MAX);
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
                    .map(|a| u8::try_from(a).unwrap_or(u8::MAX)),
            }
        })
        .collect();
    let topology = RobotTopology {
        points: object.points.len(),
        voxels,
        actuators: object.actuators.len(),
        inputs_per_network,
    };
    topology.validate()?;
    Ok(topology)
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

/// What the controller contributes to one frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControllerSample {
    /// Target of each actuator in force for the coming step.
    pub target: [f32; MAX_ACTUATORS],
    /// Membrane level ÷ threshold per global neuron.
    pub membrane: [f32; MAX_NEURONS],
    /// Bit `n`: global neuron `n` spiked at this step.
    pub spikes: u32,
    /// Inputs per network, at sample steps only.
    pub inputs: Option<[[f32; MAX_INPUTS]; MAX_ACTUATORS]>,
}

impl Default for ControllerSample {
    fn default() -> Self {
        ControllerSample {
            target: [1.0; MAX_ACTUATORS],
            membrane: [0.0; MAX_NEURONS],
            spikes: 0,
            inputs: None,
        }
    }
}

impl ControllerSample {
    /// Sets the targets from an action vector (extra values are ignored).
    pub fn set_targets(&mut self, action: &[f64]) {
        for (t, &a) in self.target.iter_mut().zip(action) {
            *t = a as f32;
        }
    }

    /// Records neuron `n`'s pre-reset membrane `level` against its `threshold`, and whether
    /// it spiked. The plotted value is `level / threshold` (1 at the firing point); a
    /// threshold ≤ 0 has no such scale and is plotted as a gap (NaN).
    pub fn set_neuron(&mut self, n: usize, level: f64, threshold: f64, spiked: bool) {
        if n >= MAX_NEURONS {
            return;
        }
        self.membrane[n] = if threshold > 0.0 {
            (level / threshold) as f32
        } else {
            f32::NAN
        };
        if spiked {
            self.spikes |= 1 << n;
        } else {
            self.spikes &= !(1 << n);
        }
    }

    /// Records the inputs network `actuator` read at this step.
    pub fn set_inputs(&mut self, actuator: usize, values: &[f64]) {
        if actuator >= MAX_ACTUATORS {
            return;
        }
        let inputs = self
            .inputs
            .get_or_insert([[0.0; MAX_INPUTS]; MAX_ACTUATORS]);
        for (slot, &v) in inputs[actuator].iter_mut().zip(values) {
            *slot = v as f32;
        }
    }
}

/// Sends one replay: its start, a frame per step, its end.
///
/// Replay messages wait for room in the channel (never dropped), so the replay runs at the
/// logger's speed at worst.
pub struct ReplayRecorder {
    sender: VizSender,
    replay: ReplayId,
    /// Per actuator: the two actuated edges as robot-local point pairs, and the rest length
    /// of the pair, in voxels.
    edges: Vec<([(usize, usize); 2], f32)>,
    xs: Vec<f64>,
    ys: Vec<f64>,
}

impl ReplayRecorder {
    /// Announces a replay under `prefix` (see [`super::paths`]) of the genome of
    /// `generation`, with the robot and platform of `sim`.
    pub fn start(
        sender: &VizSender,
        prefix: impl Into<String>,
        generation: u64,
        every: u32,
        sim: &Simulation,
        inputs_per_network: usize,
    ) -> Result<Self, VizError> {
        let topology = robot_topology(sim, inputs_per_network)?;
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
        let n = topology.points;
        sender.send(VizMsg::ReplayStart {
            replay,
            prefix: prefix.into(),
            generation,
            every,
            topology: Arc::new(topology),
            platform: Arc::new(platform(sim)),
        })?;
        Ok(ReplayRecorder {
            sender: sender.clone(),
            replay,
            edges,
            xs: vec![0.0; n],
            ys: vec![0.0; n],
        })
    }

    /// The id this replay's frames carry.
    pub fn id(&self) -> ReplayId {
        self.replay
    }

    /// The frame of `step`: positions and actuator lengths as `sim` reports them now (after
    /// `step` steps), plus the controller's `sample` and the `fitness` so far.
    pub fn frame(
        &mut self,
        sim: &Simulation,
        step: u64,
        sample: &ControllerSample,
        fitness: f64,
    ) -> Box<Frame> {
        sim.robot_positions(&mut self.xs, &mut self.ys);
        let mut frame = Box::new(Frame::new(self.replay, step));
        for ((p, &x), &y) in frame.pos.iter_mut().zip(&self.xs).zip(&self.ys) {
            *p = [x as f32, y as f32];
        }
        let length = |(a, b): (usize, usize)| {
            let dx = self.xs[a] - self.xs[b];
            let dy = self.ys[a] - self.ys[b];
            (dx * dx + dy * dy).sqrt()
        };
        for (slot, &(pair, rest)) in frame.length.iter_mut().zip(&self.edges) {
            let mean = (length(pair[0]) + length(pair[1])) / 2.0;
            *slot = mean as f32 / rest;
        }
        frame.target = sample.target;
        frame.membrane = sample.membrane;
        frame.spikes = sample.spikes;
        frame.inputs = sample.inputs;
        frame.fitness = fitness;
        frame
    }

    /// Builds the frame of `step` (see [`Self::frame`]) and sends it.
    pub fn record(
        &mut self,
        sim: &Simulation,
        step: u64,
        sample: &ControllerSample,
        fitness: f64,
    ) -> Result<(), VizError> {
        let frame = self.frame(sim, step, sample, fitness);
        self.sender.send(VizMsg::Frame(frame))
    }

    /// Ends the replay with its results; `evaluated_fitness` is the fitness the genome had
    /// when it was evaluated (a WARN event is logged if the replay differs).
    pub fn end(
        self,
        fitness: f64,
        displacement: f64,
        steps: u64,
        evaluated_fitness: Option<f64>,
    ) -> Result<(), VizError> {
        self.sender.send(VizMsg::ReplayEnd {
            replay: self.replay,
            fitness,
            displacement,
            steps,
            evaluated_fitness,
        })
    }
}
