//! What the episode loop steps: [`Bodies`], worlds stepped together ("lanes"), all holding
//! the same robot. The lockstep batch of the physics ([`Lockstep`]) is the one
//! implementation; a test can stand in its own.

use crate::control::telemetry::ActuatorAxis;
use crate::physics::Lockstep;
use crate::world::VoxelType;

/// Worlds stepped together, all holding the same robot. Points are the robot's own point
/// masses (robot-local indices); positions are in voxel units, velocities in voxel units
/// per second, both as EvoGym reports them after the last completed step.
pub trait Bodies {
    /// Number of worlds stepped together.
    fn lanes(&self) -> usize;
    /// Number of robot point masses (the same in every lane).
    fn point_count(&self) -> usize;
    /// Number of actuators (the action length).
    fn actuator_count(&self) -> usize;
    /// Per actuator, in action order, its corner point indices `[TL, TR, BL, BR]`.
    fn actuator_corners(&self) -> Vec<[usize; 4]>;
    /// Per actuator, in action order, which edge pair it drives (for recorded lengths).
    fn actuator_axes(&self) -> Vec<ActuatorAxis>;
    /// Writes lane `lane`'s robot positions into `xs`, `ys`.
    fn read_positions(&self, lane: usize, xs: &mut [f64], ys: &mut [f64]);
    /// Writes lane `lane`'s robot positions in internal units (a voxel is 0.1 wide) into
    /// `xs`, `ys`: what EvoGym's simulator computes orientations from.
    fn read_internal_positions(&self, lane: usize, xs: &mut [f64], ys: &mut [f64]);
    /// Writes lane `lane`'s robot velocities into `vxs`, `vys`.
    fn read_velocities(&self, lane: usize, vxs: &mut [f64], vys: &mut [f64]);
    /// Number of points of object `object` (load order), 0 if the world has no such object
    /// (the default: bodies of a robot alone).
    fn object_point_count(&self, object: usize) -> usize {
        let _ = object;
        0
    }
    /// Writes lane `lane`'s positions (voxel units) and velocities (x, y, vx, vy) of object
    /// `object` ([`Bodies::object_point_count`] values each; none by default).
    fn read_object(&self, lane: usize, object: usize, points: [&mut [f64]; 4]) {
        let _ = (lane, object, points);
    }
    /// Writes lane `lane`'s positions (voxel units) of object `object`
    /// ([`Bodies::object_point_count`] values each; none by default).
    fn read_object_positions(&self, lane: usize, object: usize, xs: &mut [f64], ys: &mut [f64]) {
        let _ = (lane, object, xs, ys);
    }
    /// Writes lane `lane`'s positions of object `object` in internal units (none by
    /// default).
    fn read_object_internal(&self, lane: usize, object: usize, xs: &mut [f64], ys: &mut [f64]) {
        let _ = (lane, object, xs, ys);
    }
    /// Sets lane `lane`'s actuator targets until the next call (no clipping).
    fn set_action(&mut self, lane: usize, action: &[f64]);
    /// One physics step of every lane; `self_collided[lane]` says whether EvoGym's
    /// self-collision abort fired in it.
    fn step(&mut self, self_collided: &mut [bool]);
    /// Lane `lane` back at time 0, at rest (actuator targets stay, as EvoGym's `reset`).
    fn reset(&mut self, lane: usize);
}

/// The lockstep batch as the episode loop sees it: lane by lane, the robot's points as
/// EvoGym's `object_pos_at_time(get_time())` and `object_vel_at_time(get_time())` report
/// them.
impl Bodies for Lockstep {
    fn lanes(&self) -> usize {
        self.width()
    }

    fn point_count(&self) -> usize {
        self.robot_point_count()
    }

    fn actuator_count(&self) -> usize {
        self.actuators().len()
    }

    fn actuator_corners(&self) -> Vec<[usize; 4]> {
        self.actuators().iter().map(|a| a.corners).collect()
    }

    fn actuator_axes(&self) -> Vec<ActuatorAxis> {
        self.actuators()
            .iter()
            .map(|actuator| match actuator.kind {
                VoxelType::HorizontalActuator => ActuatorAxis::Horizontal,
                _ => ActuatorAxis::Vertical,
            })
            .collect()
    }

    fn read_positions(&self, lane: usize, xs: &mut [f64], ys: &mut [f64]) {
        self.robot_positions(lane, xs, ys);
    }

    fn read_internal_positions(&self, lane: usize, xs: &mut [f64], ys: &mut [f64]) {
        if let Some(robot) = self.robot_index() {
            self.object_internal_positions(lane, robot, xs, ys);
        }
    }

    fn read_velocities(&self, lane: usize, vxs: &mut [f64], vys: &mut [f64]) {
        if let Some(robot) = self.robot_index() {
            self.object_velocities(lane, robot, vxs, vys);
        }
    }

    fn set_action(&mut self, lane: usize, action: &[f64]) {
        self.set_lane_action(lane, action);
    }

    fn object_point_count(&self, object: usize) -> usize {
        self.model()
            .objects
            .get(object)
            .map_or(0, |object| object.points.len())
    }

    fn read_object(&self, lane: usize, object: usize, [xs, ys, vxs, vys]: [&mut [f64]; 4]) {
        self.object_positions(lane, object, xs, ys);
        self.object_velocities(lane, object, vxs, vys);
    }

    fn read_object_positions(&self, lane: usize, object: usize, xs: &mut [f64], ys: &mut [f64]) {
        self.object_positions(lane, object, xs, ys);
    }

    fn read_object_internal(&self, lane: usize, object: usize, xs: &mut [f64], ys: &mut [f64]) {
        self.object_internal_positions(lane, object, xs, ys);
    }

    fn step(&mut self, self_collided: &mut [bool]) {
        Lockstep::step(self, self_collided);
    }

    fn reset(&mut self, lane: usize) {
        self.reset_lane(lane);
    }
}
