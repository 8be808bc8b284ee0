//! EvoGym's environments that the engine runs, by name: for each, its world (EvoGym's world
//! file, by its file name), where the robot goes on it, gymnasium's step limit and the task
//! itself, built for the world's model (the robot named `robot`; a task that looks at terrain
//! reads the terrain's points there). The Python environments and the tests look tasks up
//! here, so that a task's world, placement and length are written once.

use std::path::Path;
use std::sync::Arc;

use crate::physics::constants::VOXEL_SIZE;
use crate::world::{read_objects, Model, ObjectShape, Scene, WorldError};

use super::balancer::{BalancerTask, BALANCER_JUMP_TASK, BALANCER_TASK};
use super::beam::{BeamTask, CATCHER_TASK};
use super::evogym::TerrainSight;
use super::flipper::{FlipperTask, FLIPPER_TASK};
use super::goals::{GoalDraw, GoalsError, WalkGoalsTask, BIDIRECTIONAL_WALKER_TASK};
use super::jumper::{JumperTask, JUMPER_SIGHT, JUMPER_TASK};
use super::package::{PackageKind, PackageTask};
use super::pipe::{PipeClimberTask, CLIMBER_PIPE_TASK, PIPE_SIGHT};
use super::shape::{
    ShapeTask, AREA_MAXIMIZER_TASK, AREA_MINIMIZER_TASK, HEIGHT_MAXIMIZER_TASK,
    WINGSPAN_MAXIMIZER_TASK,
};
use super::traverse::{Traverse, TraverseTask, TRAVERSE_SIGHT};
use super::walker::{
    WalkerTask, BRIDGE_WALKER_TASK, CAVE_CRAWLER_TASK, CLIMBER_SOFT_TASK, CLIMBER_TASK, WALKER_TASK,
};
use super::Task;

/// Where EvoGym's world files are shipped: `worlds/evogym/` at the repository's root, also
/// built into the binary, so that a path under it reads from any directory
/// ([`crate::world::read_text`]).
pub const EVOGYM_WORLDS: &str = "worlds/evogym";

/// One of EvoGym's environments (see the [module](self) documentation).
#[derive(Debug, Clone, Copy)]
pub struct EvoGymEnv {
    /// EvoGym's environment id (`Walker-v0`).
    pub name: &'static str,
    /// The file name of the environment's world in EvoGym's `envs/sim_files/`.
    pub world: &'static str,
    /// The voxel (x from the left, y from the bottom) where the robot's bottom-left corner goes.
    pub at: (i64, i64),
    /// gymnasium's `max_episode_steps` for the environment (truncated from there on).
    pub max_episode_steps: usize,
    /// The objects the environment adds to its world in code, after the robot (EvoGym's
    /// `world.add_object`), in that order.
    pub added: &'static [Added],
    /// What the environment draws from Python's `random` at `gym.make` and at every
    /// `reset`, if anything.
    pub draws: Option<Draws>,
    build: Build,
}

/// What an environment draws from Python's `random` for each episode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Draws {
    /// An offset of the added objects (Catcher-v0's package and pegs).
    AddedOffset(RandomOffset),
    /// The goals walked to (BidirectionalWalker-v0's): a task is built for them,
    /// [`EvoGymEnv::task_with_goals`].
    Goals(GoalDraw),
}

/// A random offset of an environment's added objects, voxels: EvoGym draws
/// `random.randint(x.0, x.1)`, then `random.randint(y.0, y.1)` (both ends included) from
/// Python's `random`, and adds it to every added object's place.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RandomOffset {
    /// The range of x, both ends included.
    pub x: (i64, i64),
    /// The range of y, both ends included.
    pub y: (i64, i64),
}

/// An object an environment adds to its world in code: EvoGym's
/// `WorldObject.from_json(file)`, `set_pos(at)`, `rename(name)`, `world.add_object(...)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Added {
    /// The object's file name in EvoGym's `envs/sim_files/`.
    pub file: &'static str,
    /// Where its bottom-left corner goes (voxels).
    pub at: (i64, i64),
    /// Its name in the world.
    pub name: &'static str,
}

/// How an entry builds its task: from the world's model and the robot's point count.
type Build = fn(&Model, usize) -> Result<Arc<dyn Task>, SuiteError>;

impl EvoGymEnv {
    /// The environment's world with `robot` (a robot file) placed as the environment places
    /// it: the world file and the files of the objects it adds, found in `worlds` (EvoGym's
    /// `envs/sim_files/`, or a copy of it).
    pub fn scene(&self, worlds: &Path, robot: &Path) -> Result<Scene, WorldError> {
        self.scene_at_offset(worlds, robot, (0, 0))
    }

    /// [`EvoGymEnv::scene`] with the added objects moved by `offset` (voxels), as an
    /// environment that draws a [`Draws::AddedOffset`] moves them.
    pub fn scene_at_offset(
        &self,
        worlds: &Path,
        robot: &Path,
        offset: (i64, i64),
    ) -> Result<Scene, WorldError> {
        let world = worlds.join(self.world);
        let objects = read_objects(&world)?;
        self.assemble(
            worlds,
            (&world, objects),
            (robot, read_objects(robot)?),
            offset,
        )
    }

    /// The environment's world from its world file's objects, as read from `world.0`, with
    /// the robot file's (`robot`) placed as the environment places it and the objects it
    /// adds, found in `worlds`, moved by `offset`.
    pub fn assemble(
        &self,
        worlds: &Path,
        world: (&Path, Vec<ObjectShape>),
        robot: (&Path, Vec<ObjectShape>),
        offset: (i64, i64),
    ) -> Result<Scene, WorldError> {
        let (world, mut objects) = world;
        for added in self.added {
            let path = worlds.join(added.file);
            let mut shapes = read_objects(&path)?;
            if shapes.len() != 1 {
                return Err(WorldError::Invalid {
                    path,
                    object: None,
                    message: format!(
                        "an added object's file must hold exactly one object, this one holds {}",
                        shapes.len()
                    ),
                });
            }
            let mut shape = shapes.remove(0);
            shape.name = added.name.to_owned();
            shape.pos = (added.at.0 + offset.0, added.at.1 + offset.1);
            objects.push(shape);
        }
        Scene::assemble(world, objects, robot.0, robot.1, self.at)
    }

    /// The task for the robot of `model` (the object named `robot`, with an actuator), a
    /// world built from [`EvoGymEnv::world`] with the robot at [`EvoGymEnv::at`].
    pub fn task(&self, model: &Model) -> Result<Arc<dyn Task>, SuiteError> {
        (self.build)(model, self.robot_points(model)?)
    }

    /// The task of an environment that draws its goals ([`Draws::Goals`]) for one episode's
    /// `goals` (voxels, in order), for the robot of `model`.
    pub fn task_with_goals(
        &self,
        model: &Model,
        goals: Vec<i64>,
    ) -> Result<Arc<dyn Task>, SuiteError> {
        if !matches!(self.draws, Some(Draws::Goals(_))) {
            return Err(SuiteError::NoGoals { task: self.name });
        }
        let task = WalkGoalsTask::new(self.robot_points(model)?, goals)?;
        Ok(Arc::new(task))
    }

    /// The number of points of the robot of `model` (the object named `robot`, with an
    /// actuator).
    fn robot_points(&self, model: &Model) -> Result<usize, SuiteError> {
        model
            .objects
            .iter()
            .find(|object| object.name == "robot" && object.is_robot)
            .map(|robot| robot.points.len())
            .ok_or(SuiteError::NoRobot { task: self.name })
    }
}

/// Why a task of the suite cannot be built for a world.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SuiteError {
    /// The world has no object `robot` with an actuator.
    #[error(
        "{task} needs a body with at least one actuator (voxel type 3 or 4); this one has none"
    )]
    NoRobot {
        /// The task's name.
        task: &'static str,
    },
    /// The world lacks an object the task looks at, or it is not fixed terrain.
    #[error("{task} looks at the object {object:?}, which the world {problem}")]
    Terrain {
        /// The task's name.
        task: &'static str,
        /// The object's name.
        object: &'static str,
        /// What is wrong with it.
        problem: &'static str,
    },
    /// The environment draws its goals for each episode: build it with
    /// [`EvoGymEnv::task_with_goals`].
    #[error("{task} walks to goals drawn for each episode: give them (task_with_goals)")]
    NeedsGoals {
        /// The task's name.
        task: &'static str,
    },
    /// Goals given to an environment that has none.
    #[error("{task} does not walk to goals")]
    NoGoals {
        /// The task's name.
        task: &'static str,
    },
    /// The goals cannot make the task.
    #[error(transparent)]
    Goals(#[from] GoalsError),
}

/// The points of the objects `names` of `model`, in that order, as `task` sees them: all
/// fixed (their positions are read once), in EvoSim's voxel units.
fn fixed_terrain(
    task: &'static str,
    model: &Model,
    names: &[&'static str],
) -> Result<(Vec<f64>, Vec<f64>), SuiteError> {
    let (mut xs, mut ys) = (Vec::new(), Vec::new());
    for &name in names {
        let object = model
            .objects
            .iter()
            .find(|object| object.name == name)
            .ok_or(SuiteError::Terrain {
                task,
                object: name,
                problem: "does not have",
            })?;
        if object.points.clone().any(|p| !model.fixed[p]) {
            return Err(SuiteError::Terrain {
                task,
                object: name,
                problem: "lets move (only fixed terrain is seen so far)",
            });
        }
        // EvoSim's voxel units, as `object_pos_at_time` gives them: internal / 0.1.
        xs.extend(
            object
                .points
                .clone()
                .map(|p| model.initial_x[p] / VOXEL_SIZE),
        );
        ys.extend(
            object
                .points
                .clone()
                .map(|p| model.initial_y[p] / VOXEL_SIZE),
        );
    }
    Ok((xs, ys))
}

/// The floor that `task` sees over the fixed objects `names` of `model`.
fn fixed_floor(
    task: &'static str,
    model: &Model,
    names: &[&'static str],
    sight_dist: usize,
) -> Result<TerrainSight, SuiteError> {
    let (xs, ys) = fixed_terrain(task, model, names)?;
    Ok(TerrainSight::floor(xs, ys, sight_dist))
}

/// Traverser-v0's blocks (`BlockSoup.blocks`: x, y and side, the file `rigid_<side>x<side>.json`),
/// named `block_0`, `block_1`, ... in order.
const TRAVERSER_BLOCKS: &[Added] = &[
    Added {
        file: "rigid_3x3.json",
        at: (20, 1),
        name: "block_0",
    },
    Added {
        file: "rigid_3x3.json",
        at: (24, 1),
        name: "block_1",
    },
    Added {
        file: "rigid_2x2.json",
        at: (27, 1),
        name: "block_2",
    },
    Added {
        file: "rigid_3x3.json",
        at: (31, 1),
        name: "block_3",
    },
    Added {
        file: "rigid_3x3.json",
        at: (34, 1),
        name: "block_4",
    },
    Added {
        file: "rigid_2x2.json",
        at: (38, 1),
        name: "block_5",
    },
    Added {
        file: "rigid_3x3.json",
        at: (41, 1),
        name: "block_6",
    },
    Added {
        file: "rigid_3x3.json",
        at: (45, 1),
        name: "block_7",
    },
    Added {
        file: "rigid_3x3.json",
        at: (21, 4),
        name: "block_8",
    },
    Added {
        file: "rigid_2x2.json",
        at: (24, 4),
        name: "block_9",
    },
    Added {
        file: "rigid_1x1.json",
        at: (26, 4),
        name: "block_10",
    },
    Added {
        file: "rigid_2x2.json",
        at: (29, 4),
        name: "block_11",
    },
    Added {
        file: "rigid_3x3.json",
        at: (31, 4),
        name: "block_12",
    },
    Added {
        file: "rigid_2x2.json",
        at: (34, 4),
        name: "block_13",
    },
    Added {
        file: "rigid_2x2.json",
        at: (36, 4),
        name: "block_14",
    },
    Added {
        file: "rigid_3x3.json",
        at: (40, 4),
        name: "block_15",
    },
    Added {
        file: "rigid_2x2.json",
        at: (43, 4),
        name: "block_16",
    },
    Added {
        file: "rigid_3x3.json",
        at: (46, 4),
        name: "block_17",
    },
    Added {
        file: "rigid_2x2.json",
        at: (20, 7),
        name: "block_18",
    },
    Added {
        file: "rigid_2x2.json",
        at: (23, 7),
        name: "block_19",
    },
    Added {
        file: "rigid_2x2.json",
        at: (26, 7),
        name: "block_20",
    },
    Added {
        file: "rigid_2x2.json",
        at: (29, 7),
        name: "block_21",
    },
    Added {
        file: "rigid_2x2.json",
        at: (32, 7),
        name: "block_22",
    },
    Added {
        file: "rigid_2x2.json",
        at: (35, 7),
        name: "block_23",
    },
    Added {
        file: "rigid_2x2.json",
        at: (38, 7),
        name: "block_24",
    },
    Added {
        file: "rigid_2x2.json",
        at: (41, 7),
        name: "block_25",
    },
    Added {
        file: "rigid_2x2.json",
        at: (44, 7),
        name: "block_26",
    },
];

/// Catcher-v0's package and pegs before their random offset (`CatchSmallRect.random_init`).
const CATCHER_OBJECTS: &[Added] = &[
    Added {
        file: "package.json",
        at: (21, 41),
        name: "package",
    },
    Added {
        file: "peg.json",
        at: (17, 39),
        name: "peg1",
    },
    Added {
        file: "peg.json",
        at: (19, 25),
        name: "peg2",
    },
];

/// Every EvoGym environment the engine runs, in EvoGym's registration order.
pub const SUITE: &[EvoGymEnv] = &[
    EvoGymEnv {
        name: WALKER_TASK,
        world: "Walker-v0.json",
        at: (1, 1),
        max_episode_steps: 500,
        added: &[],
        draws: None,
        build: |_, points| Ok(Arc::new(WalkerTask::new(points))),
    },
    EvoGymEnv {
        name: BRIDGE_WALKER_TASK,
        world: "BridgeWalker-v0.json",
        at: (2, 5),
        max_episode_steps: 500,
        added: &[],
        draws: None,
        build: |_, points| Ok(Arc::new(WalkerTask::bridge_walker(points))),
    },
    EvoGymEnv {
        name: CAVE_CRAWLER_TASK,
        world: "CaveCrawler-v0.json",
        at: (1, 2),
        max_episode_steps: 1000,
        added: &[],
        draws: None,
        build: |model, points| {
            let cave = object_index(model, CAVE_CRAWLER_TASK, "terrain")?;
            Ok(Arc::new(WalkerTask::cave_crawler(points, cave)))
        },
    },
    EvoGymEnv {
        name: JUMPER_TASK,
        world: "Jumper-v0.json",
        at: (32, 1),
        max_episode_steps: 500,
        added: &[],
        draws: None,
        build: |model, points| {
            let floor = fixed_floor(JUMPER_TASK, model, &["ground"], JUMPER_SIGHT)?;
            Ok(Arc::new(JumperTask::new(points, floor)))
        },
    },
    EvoGymEnv {
        name: FLIPPER_TASK,
        world: "Flipper-v0.json",
        at: (60, 1),
        max_episode_steps: 600,
        added: &[],
        draws: None,
        build: |_, points| Ok(Arc::new(FlipperTask::new(points))),
    },
    EvoGymEnv {
        name: BALANCER_TASK,
        world: "Balancer-v0.json",
        at: (15, 3),
        max_episode_steps: 600,
        added: &[],
        draws: None,
        build: |_, points| Ok(Arc::new(BalancerTask::new(points))),
    },
    EvoGymEnv {
        name: BALANCER_JUMP_TASK,
        world: "Balancer-v1.json",
        at: (10, 1),
        max_episode_steps: 600,
        added: &[],
        draws: None,
        build: |_, points| Ok(Arc::new(BalancerTask::jump(points))),
    },
    EvoGymEnv {
        name: Traverse::UP_STEPPER.name,
        world: "UpStepper-v0.json",
        at: (1, 1),
        max_episode_steps: 600,
        added: &[],
        draws: None,
        build: |model, points| traverse(Traverse::UP_STEPPER, model, points, &["ground"]),
    },
    EvoGymEnv {
        name: Traverse::DOWN_STEPPER.name,
        world: "DownStepper-v0.json",
        at: (1, 11),
        max_episode_steps: 500,
        added: &[],
        draws: None,
        build: |model, points| traverse(Traverse::DOWN_STEPPER, model, points, &["ground"]),
    },
    EvoGymEnv {
        name: Traverse::OBSTACLE_TRAVERSER.name,
        world: "ObstacleTraverser-v0.json",
        at: (2, 1),
        max_episode_steps: 1000,
        added: &[],
        draws: None,
        build: |model, points| traverse(Traverse::OBSTACLE_TRAVERSER, model, points, &["ground"]),
    },
    EvoGymEnv {
        name: Traverse::OBSTACLE_TRAVERSER_V1.name,
        world: "ObstacleTraverser-v1.json",
        at: (2, 4),
        max_episode_steps: 1000,
        added: &[],
        draws: None,
        build: |model, points| {
            traverse(Traverse::OBSTACLE_TRAVERSER_V1, model, points, &["ground"])
        },
    },
    EvoGymEnv {
        name: Traverse::HURDLER.name,
        world: "Hurdler-v0.json",
        at: (2, 4),
        max_episode_steps: 1000,
        added: &[],
        draws: None,
        build: |model, points| traverse(Traverse::HURDLER, model, points, &["ground"]),
    },
    EvoGymEnv {
        name: Traverse::GAP_JUMPER.name,
        world: "GapJumper-v0.json",
        at: (1, 6),
        max_episode_steps: 1000,
        added: &[],
        draws: None,
        build: |model, points| traverse(Traverse::GAP_JUMPER, model, points, &PLATFORMS[..5]),
    },
    EvoGymEnv {
        name: Traverse::PLATFORM_JUMPER.name,
        world: "PlatformJumper-v0.json",
        at: (1, 6),
        max_episode_steps: 1000,
        added: &[],
        draws: None,
        build: |model, points| traverse(Traverse::PLATFORM_JUMPER, model, points, &PLATFORMS),
    },
    EvoGymEnv {
        name: Traverse::TRAVERSER.name,
        world: "Traverser-v0.json",
        at: (1, 9),
        max_episode_steps: 600,
        added: TRAVERSER_BLOCKS,
        draws: None,
        build: |model, points| {
            let mut terrain = vec![object_index(model, Traverse::TRAVERSER.name, "ground")?];
            for block in TRAVERSER_BLOCKS {
                terrain.push(object_index(model, Traverse::TRAVERSER.name, block.name)?);
            }
            Ok(Arc::new(TraverseTask::over_moving_terrain(
                Traverse::TRAVERSER,
                points,
                terrain,
            )))
        },
    },
    EvoGymEnv {
        name: "Lifter-v0",
        world: "Lifter-v0.json",
        at: (2, 3),
        max_episode_steps: 300,
        added: &[],
        draws: None,
        build: |model, points| package(PackageKind::Lift, model, points),
    },
    EvoGymEnv {
        name: "Carrier-v0",
        world: "Carrier-v0.json",
        at: (1, 1),
        max_episode_steps: 500,
        added: &[],
        draws: None,
        build: |model, points| package(PackageKind::Carry, model, points),
    },
    EvoGymEnv {
        name: "Carrier-v1",
        world: "Carrier-v1.json",
        at: (1, 4),
        max_episode_steps: 1000,
        added: &[],
        draws: None,
        build: |model, points| package(PackageKind::CarryToTable, model, points),
    },
    EvoGymEnv {
        name: "Pusher-v0",
        world: "Pusher-v0.json",
        at: (1, 1),
        max_episode_steps: 500,
        added: &[],
        draws: None,
        build: |model, points| package(PackageKind::Push, model, points),
    },
    EvoGymEnv {
        name: "Pusher-v1",
        world: "Pusher-v1.json",
        at: (13, 1),
        max_episode_steps: 600,
        added: &[],
        draws: None,
        build: |model, points| package(PackageKind::PushFromTheOtherSide, model, points),
    },
    EvoGymEnv {
        name: "BeamToppler-v0",
        world: "BeamToppler-v0.json",
        at: (1, 1),
        max_episode_steps: 1000,
        added: &[],
        draws: None,
        build: |model, points| {
            let beam = object_index(model, "BeamToppler-v0", "beam")?;
            Ok(Arc::new(BeamTask::toppler(points, beam)))
        },
    },
    EvoGymEnv {
        name: "BeamSlider-v0",
        world: "BeamSlider-v0.json",
        at: (1, 1),
        max_episode_steps: 1000,
        added: &[],
        draws: None,
        build: |model, points| {
            let beam = object_index(model, "BeamSlider-v0", "beam")?;
            Ok(Arc::new(BeamTask::slider(points, beam)))
        },
    },
    EvoGymEnv {
        name: "Thrower-v0",
        world: "Thrower-v0.json",
        at: (1, 1),
        max_episode_steps: 300,
        added: &[],
        draws: None,
        build: |model, points| package(PackageKind::Throw, model, points),
    },
    EvoGymEnv {
        name: CATCHER_TASK,
        world: "Walker-v0.json",
        at: (22, 1),
        max_episode_steps: 400,
        added: CATCHER_OBJECTS,
        draws: Some(Draws::AddedOffset(RandomOffset {
            x: (-6, 4),
            y: (0, 5),
        })),
        build: |model, points| {
            let package = object_index(model, CATCHER_TASK, "package")?;
            Ok(Arc::new(BeamTask::catcher(points, package)))
        },
    },
    EvoGymEnv {
        name: AREA_MAXIMIZER_TASK,
        world: "ShapeChange.json",
        at: (7, 1),
        max_episode_steps: 600,
        added: &[],
        draws: None,
        build: |_, points| Ok(Arc::new(ShapeTask::area_maximizer(points))),
    },
    EvoGymEnv {
        name: AREA_MINIMIZER_TASK,
        world: "ShapeChange.json",
        at: (7, 1),
        max_episode_steps: 600,
        added: &[],
        draws: None,
        build: |_, points| Ok(Arc::new(ShapeTask::area_minimizer(points))),
    },
    EvoGymEnv {
        name: WINGSPAN_MAXIMIZER_TASK,
        world: "ShapeChange.json",
        at: (7, 1),
        max_episode_steps: 600,
        added: &[],
        draws: None,
        build: |_, points| Ok(Arc::new(ShapeTask::wingspan_maximizer(points))),
    },
    EvoGymEnv {
        name: HEIGHT_MAXIMIZER_TASK,
        world: "ShapeChange.json",
        at: (7, 1),
        max_episode_steps: 500,
        added: &[],
        draws: None,
        build: |_, points| Ok(Arc::new(ShapeTask::height_maximizer(points))),
    },
    EvoGymEnv {
        name: CLIMBER_TASK,
        world: "Climber-v0.json",
        at: (1, 1),
        max_episode_steps: 400,
        added: &[],
        draws: None,
        build: |_, points| Ok(Arc::new(WalkerTask::climber(points))),
    },
    EvoGymEnv {
        name: CLIMBER_SOFT_TASK,
        world: "Climber-v1.json",
        at: (1, 1),
        max_episode_steps: 600,
        added: &[],
        draws: None,
        build: |_, points| Ok(Arc::new(WalkerTask::soft_climber(points))),
    },
    EvoGymEnv {
        name: CLIMBER_PIPE_TASK,
        world: "Climber-v2.json",
        at: (1, 1),
        max_episode_steps: 1000,
        added: &[],
        draws: None,
        build: |model, points| {
            let (xs, ys) = fixed_terrain(CLIMBER_PIPE_TASK, model, &["pipe"])?;
            let ceiling = TerrainSight::ceiling(xs, ys, PIPE_SIGHT);
            Ok(Arc::new(PipeClimberTask::new(points, ceiling)))
        },
    },
    EvoGymEnv {
        name: BIDIRECTIONAL_WALKER_TASK,
        world: "BidirectionalWalker-v0.json",
        at: (33, 1),
        max_episode_steps: 1000,
        added: &[],
        draws: Some(Draws::Goals(GoalDraw {
            start: 35,
            low: 20,
            high: 50,
            distance: 100,
        })),
        build: |_, _| {
            Err(SuiteError::NeedsGoals {
                task: BIDIRECTIONAL_WALKER_TASK,
            })
        },
    },
];

/// The platforms PlatformJumper-v0 sees (GapJumper-v0: the first five), in EvoGym's order.
const PLATFORMS: [&str; 7] = [
    "platform_1",
    "platform_2",
    "platform_3",
    "platform_4",
    "platform_5",
    "platform_6",
    "platform_7",
];

/// The traversal task `kind` over the fixed terrain `terrain` of `model`.
fn traverse(
    kind: Traverse,
    model: &Model,
    points: usize,
    terrain: &[&'static str],
) -> Result<Arc<dyn Task>, SuiteError> {
    let floor = fixed_floor(kind.name, model, terrain, TRAVERSE_SIGHT)?;
    Ok(Arc::new(TraverseTask::new(kind, points, floor)))
}

/// The package task `kind` in `model`, whose object `package` it watches.
fn package(kind: PackageKind, model: &Model, points: usize) -> Result<Arc<dyn Task>, SuiteError> {
    let package = object_index(model, kind.name(), "package")?;
    Ok(Arc::new(PackageTask::new(kind, points, package)))
}

/// The load-order index of the object `name` of `model`, which `task` watches.
fn object_index(
    model: &Model,
    task: &'static str,
    name: &'static str,
) -> Result<usize, SuiteError> {
    model
        .objects
        .iter()
        .position(|object| object.name == name)
        .ok_or(SuiteError::Terrain {
            task,
            object: name,
            problem: "does not have",
        })
}

/// A task name the suite does not hold.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown task {name:?}; the known ones are {}", known())]
pub struct UnknownTask {
    /// The name asked for.
    pub name: String,
}

fn known() -> String {
    SUITE
        .iter()
        .map(|env| env.name)
        .collect::<Vec<_>>()
        .join(", ")
}

/// The environment called `name` (EvoGym's id, case-sensitive as gymnasium's are).
pub fn find(name: &str) -> Result<&'static EvoGymEnv, UnknownTask> {
    SUITE
        .iter()
        .find(|env| env.name == name)
        .ok_or_else(|| UnknownTask {
            name: name.to_owned(),
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_unknown_name_is_refused_with_the_known_ones_listed() {
        let error = find("Walker-v9").unwrap_err().to_string();
        assert!(error.contains("\"Walker-v9\""), "{error}");
        assert!(
            error.contains("Walker-v0, BridgeWalker-v0, CaveCrawler-v0, Jumper-v0, Flipper-v0"),
            "{error}"
        );
    }
}
