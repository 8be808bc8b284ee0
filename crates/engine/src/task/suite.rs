//! EvoGym's environments that the engine runs, by name: for each, its world (EvoGym's world
//! file, by its file name), where the robot goes on it, gymnasium's step limit and the task
//! itself, built for the world's model (the robot named `robot`; a task that looks at terrain
//! reads the terrain's points there). The Python environments and the tests look tasks up
//! here, so that a task's world, placement and length are written once.

use std::sync::Arc;

use crate::physics::constants::VOXEL_SIZE;
use crate::world::Model;

use super::balancer::{BalancerTask, BALANCER_JUMP_TASK, BALANCER_TASK};
use super::beam::BeamTask;
use super::evogym::TerrainSight;
use super::flipper::{FlipperTask, FLIPPER_TASK};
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
    build: Build,
}

/// How an entry builds its task: from the world's model and the robot's point count.
type Build = fn(&Model, usize) -> Result<Arc<dyn Task>, SuiteError>;

impl EvoGymEnv {
    /// The task for the robot of `model` (the object named `robot`, with an actuator), a
    /// world built from [`EvoGymEnv::world`] with the robot at [`EvoGymEnv::at`].
    pub fn task(&self, model: &Model) -> Result<Arc<dyn Task>, SuiteError> {
        let robot = model
            .objects
            .iter()
            .find(|object| object.name == "robot" && object.is_robot)
            .ok_or(SuiteError::NoRobot { task: self.name })?;
        (self.build)(model, robot.points.len())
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

/// Every EvoGym environment the engine runs, in EvoGym's registration order.
pub const SUITE: &[EvoGymEnv] = &[
    EvoGymEnv {
        name: WALKER_TASK,
        world: "Walker-v0.json",
        at: (1, 1),
        max_episode_steps: 500,
        build: |_, points| Ok(Arc::new(WalkerTask::new(points))),
    },
    EvoGymEnv {
        name: BRIDGE_WALKER_TASK,
        world: "BridgeWalker-v0.json",
        at: (2, 5),
        max_episode_steps: 500,
        build: |_, points| Ok(Arc::new(WalkerTask::bridge_walker(points))),
    },
    EvoGymEnv {
        name: CAVE_CRAWLER_TASK,
        world: "CaveCrawler-v0.json",
        at: (1, 2),
        max_episode_steps: 1000,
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
        build: |_, points| Ok(Arc::new(FlipperTask::new(points))),
    },
    EvoGymEnv {
        name: BALANCER_TASK,
        world: "Balancer-v0.json",
        at: (15, 3),
        max_episode_steps: 600,
        build: |_, points| Ok(Arc::new(BalancerTask::new(points))),
    },
    EvoGymEnv {
        name: BALANCER_JUMP_TASK,
        world: "Balancer-v1.json",
        at: (10, 1),
        max_episode_steps: 600,
        build: |_, points| Ok(Arc::new(BalancerTask::jump(points))),
    },
    EvoGymEnv {
        name: Traverse::UP_STEPPER.name,
        world: "UpStepper-v0.json",
        at: (1, 1),
        max_episode_steps: 600,
        build: |model, points| traverse(Traverse::UP_STEPPER, model, points, &["ground"]),
    },
    EvoGymEnv {
        name: Traverse::DOWN_STEPPER.name,
        world: "DownStepper-v0.json",
        at: (1, 11),
        max_episode_steps: 500,
        build: |model, points| traverse(Traverse::DOWN_STEPPER, model, points, &["ground"]),
    },
    EvoGymEnv {
        name: Traverse::OBSTACLE_TRAVERSER.name,
        world: "ObstacleTraverser-v0.json",
        at: (2, 1),
        max_episode_steps: 1000,
        build: |model, points| traverse(Traverse::OBSTACLE_TRAVERSER, model, points, &["ground"]),
    },
    EvoGymEnv {
        name: Traverse::OBSTACLE_TRAVERSER_V1.name,
        world: "ObstacleTraverser-v1.json",
        at: (2, 4),
        max_episode_steps: 1000,
        build: |model, points| {
            traverse(Traverse::OBSTACLE_TRAVERSER_V1, model, points, &["ground"])
        },
    },
    EvoGymEnv {
        name: Traverse::HURDLER.name,
        world: "Hurdler-v0.json",
        at: (2, 4),
        max_episode_steps: 1000,
        build: |model, points| traverse(Traverse::HURDLER, model, points, &["ground"]),
    },
    EvoGymEnv {
        name: Traverse::GAP_JUMPER.name,
        world: "GapJumper-v0.json",
        at: (1, 6),
        max_episode_steps: 1000,
        build: |model, points| traverse(Traverse::GAP_JUMPER, model, points, &PLATFORMS[..5]),
    },
    EvoGymEnv {
        name: Traverse::PLATFORM_JUMPER.name,
        world: "PlatformJumper-v0.json",
        at: (1, 6),
        max_episode_steps: 1000,
        build: |model, points| traverse(Traverse::PLATFORM_JUMPER, model, points, &PLATFORMS),
    },
    EvoGymEnv {
        name: "Lifter-v0",
        world: "Lifter-v0.json",
        at: (2, 3),
        max_episode_steps: 300,
        build: |model, points| package(PackageKind::Lift, model, points),
    },
    EvoGymEnv {
        name: "Carrier-v0",
        world: "Carrier-v0.json",
        at: (1, 1),
        max_episode_steps: 500,
        build: |model, points| package(PackageKind::Carry, model, points),
    },
    EvoGymEnv {
        name: "Carrier-v1",
        world: "Carrier-v1.json",
        at: (1, 4),
        max_episode_steps: 1000,
        build: |model, points| package(PackageKind::CarryToTable, model, points),
    },
    EvoGymEnv {
        name: "Pusher-v0",
        world: "Pusher-v0.json",
        at: (1, 1),
        max_episode_steps: 500,
        build: |model, points| package(PackageKind::Push, model, points),
    },
    EvoGymEnv {
        name: "Pusher-v1",
        world: "Pusher-v1.json",
        at: (13, 1),
        max_episode_steps: 600,
        build: |model, points| package(PackageKind::PushFromTheOtherSide, model, points),
    },
    EvoGymEnv {
        name: "BeamToppler-v0",
        world: "BeamToppler-v0.json",
        at: (1, 1),
        max_episode_steps: 1000,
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
        build: |model, points| package(PackageKind::Throw, model, points),
    },
    EvoGymEnv {
        name: AREA_MAXIMIZER_TASK,
        world: "ShapeChange.json",
        at: (7, 1),
        max_episode_steps: 600,
        build: |_, points| Ok(Arc::new(ShapeTask::area_maximizer(points))),
    },
    EvoGymEnv {
        name: AREA_MINIMIZER_TASK,
        world: "ShapeChange.json",
        at: (7, 1),
        max_episode_steps: 600,
        build: |_, points| Ok(Arc::new(ShapeTask::area_minimizer(points))),
    },
    EvoGymEnv {
        name: WINGSPAN_MAXIMIZER_TASK,
        world: "ShapeChange.json",
        at: (7, 1),
        max_episode_steps: 600,
        build: |_, points| Ok(Arc::new(ShapeTask::wingspan_maximizer(points))),
    },
    EvoGymEnv {
        name: HEIGHT_MAXIMIZER_TASK,
        world: "ShapeChange.json",
        at: (7, 1),
        max_episode_steps: 500,
        build: |_, points| Ok(Arc::new(ShapeTask::height_maximizer(points))),
    },
    EvoGymEnv {
        name: CLIMBER_TASK,
        world: "Climber-v0.json",
        at: (1, 1),
        max_episode_steps: 400,
        build: |_, points| Ok(Arc::new(WalkerTask::climber(points))),
    },
    EvoGymEnv {
        name: CLIMBER_SOFT_TASK,
        world: "Climber-v1.json",
        at: (1, 1),
        max_episode_steps: 600,
        build: |_, points| Ok(Arc::new(WalkerTask::soft_climber(points))),
    },
    EvoGymEnv {
        name: CLIMBER_PIPE_TASK,
        world: "Climber-v2.json",
        at: (1, 1),
        max_episode_steps: 1000,
        build: |model, points| {
            let (xs, ys) = fixed_terrain(CLIMBER_PIPE_TASK, model, &["pipe"])?;
            let ceiling = TerrainSight::ceiling(xs, ys, PIPE_SIGHT);
            Ok(Arc::new(PipeClimberTask::new(points, ceiling)))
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
            error.contains("Walker-v0, BridgeWalker-v0, Jumper-v0, Balancer-v0"),
            "{error}"
        );
    }
}
