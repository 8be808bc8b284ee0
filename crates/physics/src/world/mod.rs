//! Worlds and robots: EvoGym JSON files (`json`), their placement into one world, and the
//! construction of points, springs, surfaces and bounding-box trees exactly as EvoGym
//! builds them (`build`, `bbtree`, `uset`; docs/physics.md §2).

pub mod bbtree;
pub mod build;
pub mod json;
pub mod uset;

use std::collections::HashMap;
use std::path::{Path, PathBuf};

pub use build::{Model, ObjectModel, Voxel};

use crate::limits::{MAX_MOVING_OBJECT_VOXELS, MAX_WORLD_SIDE};
pub use json::ObjectShape;

/// The name EvoGym's paper code gives the robot object (`add_from_array("robot", ...)`).
pub const ROBOT_NAME: &str = "robot";

/// Voxel material, with EvoGym's numeric codes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum VoxelType {
    /// 0: no voxel.
    Empty,
    /// 1: stiff material.
    Rigid,
    /// 2: soft material.
    Soft,
    /// 3: actuator that changes its horizontal (top and bottom) edges.
    HorizontalActuator,
    /// 4: actuator that changes its vertical (left and right) edges.
    VerticalActuator,
    /// 5: rigid material whose corners never move (terrain).
    Fixed,
}

impl VoxelType {
    /// The type for an EvoGym code, or `None` for an unknown code.
    pub fn from_code(code: i64) -> Option<Self> {
        Some(match code {
            0 => Self::Empty,
            1 => Self::Rigid,
            2 => Self::Soft,
            3 => Self::HorizontalActuator,
            4 => Self::VerticalActuator,
            5 => Self::Fixed,
            _ => return None,
        })
    }

    /// EvoGym's numeric code.
    pub fn code(self) -> u8 {
        match self {
            Self::Empty => 0,
            Self::Rigid => 1,
            Self::Soft => 2,
            Self::HorizontalActuator => 3,
            Self::VerticalActuator => 4,
            Self::Fixed => 5,
        }
    }

    /// True for types 3 and 4.
    pub fn is_actuator(self) -> bool {
        matches!(self, Self::HorizontalActuator | Self::VerticalActuator)
    }
}

/// What can be wrong with a world or robot description.
#[derive(Debug, thiserror::Error)]
pub enum WorldError {
    /// The file could not be read.
    #[error("cannot read {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The file is not valid JSON of EvoGym's layout.
    #[error("{}: not a valid EvoGym JSON file: {message}", path.display())]
    Json {
        /// The file.
        path: PathBuf,
        /// What the parser said.
        message: String,
    },
    /// The JSON is well formed but describes an impossible object.
    #[error("{}: {}{message}", path.display(), object.as_ref().map(|o| format!("object {o:?}: ")).unwrap_or_default())]
    Invalid {
        /// The file.
        path: PathBuf,
        /// The object, when the problem is inside one.
        object: Option<String>,
        /// What is wrong, naming the voxel or field.
        message: String,
    },
    /// The objects cannot be put together into one world.
    #[error("{0}")]
    Placement(String),
}

/// One object with its position in the world grid (voxels; bottom-left of its bounding box).
#[derive(Debug, Clone, PartialEq)]
pub struct PlacedObject {
    /// Shape, materials and connections.
    pub shape: ObjectShape,
    /// World voxel of the bounding box's bottom-left cell.
    pub pos: (i64, i64),
}

/// A validated set of objects ready to be built into a simulation.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// Every object, in no particular order (the build sorts them as EvoGym does).
    pub objects: Vec<PlacedObject>,
}

/// The robots and worlds shipped in `robots/` (and the bench's large robot), and EvoGym
/// 2.0.0's own task worlds in `worlds/evogym/` (copied from its `envs/sim_files/`, MIT
/// licence, `worlds/evogym/LICENSE-EvoGym`), built into the binary so that presets and
/// tasks that name them work from any directory.
const SHIPPED: &[(&str, &str)] = &[
    (
        "robots/ubot.json",
        include_str!("../../../../robots/ubot.json"),
    ),
    (
        "robots/platform.json",
        include_str!("../../../../robots/platform.json"),
    ),
    (
        "robots/small_bot.json",
        include_str!("../../../../robots/small_bot.json"),
    ),
    (
        "assets/bench/large_robot.json",
        include_str!("../../../../assets/bench/large_robot.json"),
    ),
    (
        "worlds/evogym/Balancer-v0.json",
        include_str!("../../../../worlds/evogym/Balancer-v0.json"),
    ),
    (
        "worlds/evogym/Balancer-v1.json",
        include_str!("../../../../worlds/evogym/Balancer-v1.json"),
    ),
    (
        "worlds/evogym/BeamSlider-v0.json",
        include_str!("../../../../worlds/evogym/BeamSlider-v0.json"),
    ),
    (
        "worlds/evogym/BeamToppler-v0.json",
        include_str!("../../../../worlds/evogym/BeamToppler-v0.json"),
    ),
    (
        "worlds/evogym/BidirectionalWalker-v0.json",
        include_str!("../../../../worlds/evogym/BidirectionalWalker-v0.json"),
    ),
    (
        "worlds/evogym/BridgeWalker-v0.json",
        include_str!("../../../../worlds/evogym/BridgeWalker-v0.json"),
    ),
    (
        "worlds/evogym/Carrier-v0.json",
        include_str!("../../../../worlds/evogym/Carrier-v0.json"),
    ),
    (
        "worlds/evogym/Carrier-v1.json",
        include_str!("../../../../worlds/evogym/Carrier-v1.json"),
    ),
    (
        "worlds/evogym/CaveCrawler-v0.json",
        include_str!("../../../../worlds/evogym/CaveCrawler-v0.json"),
    ),
    (
        "worlds/evogym/Climber-v0.json",
        include_str!("../../../../worlds/evogym/Climber-v0.json"),
    ),
    (
        "worlds/evogym/Climber-v1.json",
        include_str!("../../../../worlds/evogym/Climber-v1.json"),
    ),
    (
        "worlds/evogym/Climber-v2.json",
        include_str!("../../../../worlds/evogym/Climber-v2.json"),
    ),
    (
        "worlds/evogym/DownStepper-v0.json",
        include_str!("../../../../worlds/evogym/DownStepper-v0.json"),
    ),
    (
        "worlds/evogym/Flipper-v0.json",
        include_str!("../../../../worlds/evogym/Flipper-v0.json"),
    ),
    (
        "worlds/evogym/GapJumper-v0.json",
        include_str!("../../../../worlds/evogym/GapJumper-v0.json"),
    ),
    (
        "worlds/evogym/Hurdler-v0.json",
        include_str!("../../../../worlds/evogym/Hurdler-v0.json"),
    ),
    (
        "worlds/evogym/Jumper-v0.json",
        include_str!("../../../../worlds/evogym/Jumper-v0.json"),
    ),
    (
        "worlds/evogym/Lifter-v0.json",
        include_str!("../../../../worlds/evogym/Lifter-v0.json"),
    ),
    (
        "worlds/evogym/ObstacleTraverser-v0.json",
        include_str!("../../../../worlds/evogym/ObstacleTraverser-v0.json"),
    ),
    (
        "worlds/evogym/ObstacleTraverser-v1.json",
        include_str!("../../../../worlds/evogym/ObstacleTraverser-v1.json"),
    ),
    (
        "worlds/evogym/PlatformJumper-v0.json",
        include_str!("../../../../worlds/evogym/PlatformJumper-v0.json"),
    ),
    (
        "worlds/evogym/Pusher-v0.json",
        include_str!("../../../../worlds/evogym/Pusher-v0.json"),
    ),
    (
        "worlds/evogym/Pusher-v1.json",
        include_str!("../../../../worlds/evogym/Pusher-v1.json"),
    ),
    (
        "worlds/evogym/ShapeChange.json",
        include_str!("../../../../worlds/evogym/ShapeChange.json"),
    ),
    (
        "worlds/evogym/Thrower-v0.json",
        include_str!("../../../../worlds/evogym/Thrower-v0.json"),
    ),
    (
        "worlds/evogym/Traverser-v0.json",
        include_str!("../../../../worlds/evogym/Traverser-v0.json"),
    ),
    (
        "worlds/evogym/UpStepper-v0.json",
        include_str!("../../../../worlds/evogym/UpStepper-v0.json"),
    ),
    (
        "worlds/evogym/Walker-v0.json",
        include_str!("../../../../worlds/evogym/Walker-v0.json"),
    ),
    (
        "worlds/evogym/package.json",
        include_str!("../../../../worlds/evogym/package.json"),
    ),
    (
        "worlds/evogym/peg.json",
        include_str!("../../../../worlds/evogym/peg.json"),
    ),
    (
        "worlds/evogym/rigid_1x1.json",
        include_str!("../../../../worlds/evogym/rigid_1x1.json"),
    ),
    (
        "worlds/evogym/rigid_2x2.json",
        include_str!("../../../../worlds/evogym/rigid_2x2.json"),
    ),
    (
        "worlds/evogym/rigid_3x3.json",
        include_str!("../../../../worlds/evogym/rigid_3x3.json"),
    ),
];

/// The text of a shipped file named by `path` (`robots/ubot.json`, `./robots/ubot.json`).
pub fn shipped_text(path: &Path) -> Option<&'static str> {
    let normal: PathBuf = path
        .components()
        .filter(|part| !matches!(part, std::path::Component::CurDir))
        .collect();
    SHIPPED
        .iter()
        .find(|(name, _)| Path::new(name) == normal)
        .map(|(_, text)| *text)
}

/// The text of an EvoGym JSON file; a shipped file (`robots/ubot.json`, ...) that is not
/// found relative to the working directory is read from the copy built into the binary.
pub fn read_text(path: &Path) -> Result<String, WorldError> {
    if !path.exists() {
        if let Some(text) = shipped_text(path) {
            return Ok(text.to_owned());
        }
    }
    std::fs::read_to_string(path).map_err(|source| WorldError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Reads an EvoGym JSON file (or a shipped copy, as [`read_text`]).
pub fn read_objects(path: &Path) -> Result<Vec<ObjectShape>, WorldError> {
    json::parse_str(&read_text(path)?, path)
}

impl Scene {
    /// Loads a world file and a robot file, placing the robot's bounding box with its
    /// bottom-left cell at `at`, as the paper's `add_from_array("robot", ..., x, y)` does.
    pub fn load(world: &Path, robot: &Path, at: (i64, i64)) -> Result<Self, WorldError> {
        let world_objects = read_objects(world)?;
        let robot_objects = read_objects(robot)?;
        Self::assemble(world, world_objects, robot, robot_objects, at)
    }

    /// Puts parsed objects together: the world's at their file positions, the robot file's
    /// single object renamed [`ROBOT_NAME`] at `at`. Validates placement and connectivity.
    pub fn assemble(
        world_path: &Path,
        world_objects: Vec<ObjectShape>,
        robot_path: &Path,
        mut robot_objects: Vec<ObjectShape>,
        at: (i64, i64),
    ) -> Result<Self, WorldError> {
        if robot_objects.len() != 1 {
            return Err(WorldError::Invalid {
                path: robot_path.to_path_buf(),
                object: None,
                message: format!(
                    "a robot file must hold exactly one object, this one holds {}",
                    robot_objects.len()
                ),
            });
        }
        let mut robot = robot_objects.remove(0);
        robot.name = ROBOT_NAME.to_owned();
        if let Some(clash) = world_objects.iter().find(|o| o.name == ROBOT_NAME) {
            return Err(WorldError::Invalid {
                path: world_path.to_path_buf(),
                object: Some(clash.name.clone()),
                message: format!("the name {ROBOT_NAME:?} is reserved for the robot"),
            });
        }
        if at.0 < 0 || at.1 < 0 {
            return Err(WorldError::Placement(format!(
                "the robot placed at ({}, {}) is outside the world: positions start at (0, 0)",
                at.0, at.1
            )));
        }
        if at.0 > MAX_WORLD_SIDE || at.1 > MAX_WORLD_SIDE {
            return Err(WorldError::Placement(format!(
                "the robot placed at ({}, {}) is too far out: positions go up to \
                 {MAX_WORLD_SIDE} (limits::MAX_WORLD_SIDE)",
                at.0, at.1
            )));
        }
        let mut objects: Vec<PlacedObject> = world_objects
            .into_iter()
            .map(|shape| {
                let pos = shape.pos;
                PlacedObject { shape, pos }
            })
            .collect();
        objects.push(PlacedObject {
            shape: robot,
            pos: at,
        });
        let scene = Scene { objects };
        scene.validate()?;
        Ok(scene)
    }

    /// Checks that objects do not overlap and that each object is connected.
    pub fn validate(&self) -> Result<(), WorldError> {
        let mut occupied: HashMap<(i64, i64), &str> = HashMap::new();
        let describe = |shape: &ObjectShape| describe_object(shape);
        for object in &self.objects {
            check_connected(object)?;
            let shape = &object.shape;
            let cells = || (0..shape.height).flat_map(|y| (0..shape.width).map(move |x| (x, y)));
            let filled = cells()
                .filter(|&(x, y)| shape.cell(x, y) != VoxelType::Empty)
                .count();
            let moves = cells()
                .any(|(x, y)| !matches!(shape.cell(x, y), VoxelType::Empty | VoxelType::Fixed));
            if moves && filled > MAX_MOVING_OBJECT_VOXELS {
                return Err(WorldError::Placement(format!(
                    "{} has {filled} voxels; an object that can move has at most \
                     {MAX_MOVING_OBJECT_VOXELS} (limits::MAX_MOVING_OBJECT_VOXELS: its contact \
                     search grows with their square)",
                    describe(shape)
                )));
            }
            for y in 0..shape.height {
                for x in 0..shape.width {
                    if shape.cell(x, y) == VoxelType::Empty {
                        continue;
                    }
                    let cell = (object.pos.0 + x as i64, object.pos.1 + y as i64);
                    if let Some(other) = occupied.insert(cell, &shape.name) {
                        let other = self
                            .objects
                            .iter()
                            .find(|o| o.shape.name == *other)
                            .map(|o| &o.shape)
                            .unwrap_or(shape);
                        return Err(WorldError::Placement(format!(
                            "{} overlaps {} at world voxel ({}, {})",
                            describe(shape),
                            describe(other),
                            cell.0,
                            cell.1
                        )));
                    }
                }
            }
        }
        Ok(())
    }

    /// The object named [`ROBOT_NAME`], if any.
    pub fn robot(&self) -> Option<&PlacedObject> {
        self.objects.iter().find(|o| o.shape.name == ROBOT_NAME)
    }
}

/// EvoGym refuses objects whose voxels are not all joined through `neighbors`.
fn check_connected(object: &PlacedObject) -> Result<(), WorldError> {
    let shape = &object.shape;
    let filled: Vec<(usize, usize)> = (0..shape.height)
        .flat_map(|y| (0..shape.width).map(move |x| (x, y)))
        .filter(|&(x, y)| shape.cell(x, y) != VoxelType::Empty)
        .collect();
    let Some(&start) = filled.first() else {
        return Ok(());
    };
    let mut links: HashMap<(usize, usize), Vec<(usize, usize)>> = HashMap::new();
    for (voxel, listed) in &shape.neighbors {
        for &other in listed {
            links.entry(*voxel).or_default().push(other);
            links.entry(other).or_default().push(*voxel);
        }
    }
    let mut seen = std::collections::HashSet::from([start]);
    let mut stack = vec![start];
    while let Some(voxel) = stack.pop() {
        for &next in links.get(&voxel).map(Vec::as_slice).unwrap_or(&[]) {
            if seen.insert(next) {
                stack.push(next);
            }
        }
    }
    if let Some(&(x, y)) = filled.iter().find(|v| !seen.contains(v)) {
        return Err(WorldError::Placement(format!(
            "{} is not connected: its voxel at local (x {x}, y {y}) is not joined through \
             `neighbors` to its voxel at (x {}, y {})",
            describe_object(shape),
            start.0,
            start.1
        )));
    }
    Ok(())
}

/// "the robot (from FILE)" or "object NAME (from FILE)", for placement errors.
fn describe_object(shape: &ObjectShape) -> String {
    let what = if shape.name == ROBOT_NAME {
        "the robot".to_owned()
    } else {
        format!("object {:?}", shape.name)
    };
    format!("{what} (from {})", shape.source.display())
}
