//! Turning a replayed episode into messages: the geometry from the world's [`Model`], and
//! [`ReplayRecorder`], which announces a replay and sends its frames in reused blocks (the
//! frames themselves are filled by `replay`, from an episode record).

use std::sync::Arc;

use spikewalk_engine::physics::constants::VOXEL_SIZE;
use spikewalk_engine::world::{Model, ROBOT_NAME};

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
    model: &Model,
    inputs_per_network: usize,
    neurons_per_network: usize,
) -> Result<RobotTopology, VizError> {
    let robot = model.object_index(ROBOT_NAME).ok_or(VizError::NoRobot)?;
    let object = &model.objects[robot];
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
pub fn world_voxels(model: &Model) -> Vec<WorldVoxel> {
    let robot = model.object_index(ROBOT_NAME);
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
pub fn platform(model: &Model) -> Vec<Rect> {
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
    block: Option<Box<FrameBlock>>,
}

impl ReplayRecorder {
    /// Announces a replay under `prefix` (see [`super::paths`]) of the genome of
    /// `generation`, with the robot and world of `model`, whose networks read
    /// `inputs_per_network` inputs and have `neurons_per_network` neurons.
    pub fn start(
        sender: &VizSender,
        prefix: impl Into<String>,
        generation: u64,
        every: u32,
        model: &Model,
        inputs_per_network: usize,
        neurons_per_network: usize,
    ) -> Result<Self, VizError> {
        let topology = robot_topology(model, inputs_per_network, neurons_per_network)?;
        let replay = sender.next_replay_id();
        let layout = topology.layout();
        sender.send(VizMsg::ReplayStart {
            replay,
            prefix: prefix.into(),
            generation,
            every,
            topology: Arc::new(topology),
            world: Arc::new(world_voxels(model)),
        })?;
        Ok(ReplayRecorder {
            sender: sender.clone(),
            replay,
            layout,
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
