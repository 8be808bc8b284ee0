//! A world given from Python (EvoGym's `EvoWorld`: objects as structure grids, connection
//! pairs and positions) turned into the engine's [`Scene`] and built [`Model`], with the
//! names the user gave.

use std::path::PathBuf;
use std::sync::Arc;

use numpy::PyReadonlyArray2;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use spikewalk_engine::limits::MAX_WORLD_SIDE;
use spikewalk_engine::world::{Model, ObjectShape, PlacedObject, Scene, VoxelType, ROBOT_NAME};

/// One object as the Python side passes it: name, bottom-left voxel (x, y), structure
/// (row 0 at the top, EvoGym's codes) and connections (2 x k flat indices into the
/// flattened structure).
pub type ObjectSpec<'py> = (
    String,
    i64,
    i64,
    PyReadonlyArray2<'py, f64>,
    PyReadonlyArray2<'py, f64>,
);

/// A built world and how the user's object names map onto it.
#[derive(Debug, Clone)]
pub struct BuiltWorld {
    /// The engine's static world.
    pub model: Arc<Model>,
    /// The user's name of every model object, in load order (the robot is called
    /// [`ROBOT_NAME`] inside the engine whatever its name here).
    pub names: Vec<String>,
    /// Load-order index of the robot (the object with actuators), if any.
    pub robot: Option<usize>,
}

impl BuiltWorld {
    /// Load-order index of the object called `name`, or EvoGym's error.
    pub fn object(&self, name: &str) -> PyResult<usize> {
        self.names
            .iter()
            .position(|n| n == name)
            .ok_or_else(|| PyValueError::new_err(format!("{name} is not a valid object name")))
    }

    /// Number of actuators of the robot (0 without one).
    pub fn actuator_count(&self) -> usize {
        self.robot
            .map(|r| self.model.objects[r].actuators.len())
            .unwrap_or(0)
    }

    /// Checks that `name` is the robot, with EvoGym's error otherwise.
    pub fn robot_named(&self, name: &str) -> PyResult<usize> {
        match self.robot {
            Some(r) if self.names[r] == name => Ok(r),
            _ => Err(PyValueError::new_err(format!(
                "{name} is not a valid robot name"
            ))),
        }
    }

    /// A world the engine built (a preset's), its objects under their engine names.
    pub fn from_model(model: Arc<Model>) -> Self {
        let names = model.objects.iter().map(|o| o.name.clone()).collect();
        let robot = model.object_index(ROBOT_NAME);
        BuiltWorld {
            model,
            names,
            robot,
        }
    }

    /// Builds the world from the objects the Python side passes.
    pub fn from_specs(specs: Vec<ObjectSpec<'_>>) -> PyResult<Self> {
        let mut shapes = Vec::with_capacity(specs.len());
        for (name, x, y, structure, connections) in &specs {
            let shape = object_shape(name, (*x, *y), structure, connections)
                .map_err(|message| PyValueError::new_err(format!("object {name:?}: {message}")))?;
            shapes.push(shape);
        }
        let robots: Vec<&str> = shapes
            .iter()
            .filter(|s| s.has_actuators())
            .map(|s| s.name.as_str())
            .collect();
        if robots.len() > 1 {
            return Err(PyValueError::new_err(format!(
                "spikewalk simulates at most one robot (object with actuators) per world; \
                 {} have actuators: {}",
                robots.len(),
                robots.join(", ")
            )));
        }
        let robot_name = robots.first().map(|s| s.to_string());
        if let Some(robot_name) = &robot_name {
            if robot_name != ROBOT_NAME && shapes.iter().any(|s| s.name == ROBOT_NAME) {
                return Err(PyValueError::new_err(format!(
                    "the object named {ROBOT_NAME:?} has no actuators while {robot_name:?} has: \
                     spikewalk needs the robot to be the object called {ROBOT_NAME:?} or no \
                     object to be called so"
                )));
            }
        }
        let mut objects = Vec::with_capacity(shapes.len());
        for mut shape in shapes {
            if shape.has_actuators() {
                // The engine drives the object named "robot". With one robot, its name
                // does not change the load order: robots come first.
                shape.name = ROBOT_NAME.to_owned();
            }
            let pos = shape.pos;
            objects.push(PlacedObject { shape, pos });
        }
        let scene = Scene { objects };
        scene
            .validate()
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        let model = Model::build(&scene);
        let names = model
            .objects
            .iter()
            .map(|o| {
                if o.is_robot {
                    robot_name.clone().unwrap_or_else(|| o.name.clone())
                } else {
                    o.name.clone()
                }
            })
            .collect();
        let robot = model.objects.iter().position(|o| o.is_robot);
        Ok(BuiltWorld {
            model: Arc::new(model),
            names,
            robot,
        })
    }
}

/// An integer code or index from a float cell, or why not.
fn integer(value: f64, what: &str) -> Result<i64, String> {
    if !value.is_finite() || value.fract() != 0.0 {
        return Err(format!("{what} must be an integer, found {value}"));
    }
    Ok(value as i64)
}

/// The engine's shape of one object given as EvoGym's arrays.
fn object_shape(
    name: &str,
    pos: (i64, i64),
    structure: &PyReadonlyArray2<'_, f64>,
    connections: &PyReadonlyArray2<'_, f64>,
) -> Result<ObjectShape, String> {
    let structure = structure.as_array();
    let (h, w) = structure.dim();
    if h == 0 || w == 0 {
        return Err(format!("the structure is empty ({h} x {w})"));
    }
    if pos.0 < 0 || pos.1 < 0 {
        return Err(format!(
            "position ({}, {}) is invalid: positions must be non-negative",
            pos.0, pos.1
        ));
    }
    if pos.0 > MAX_WORLD_SIDE || pos.1 > MAX_WORLD_SIDE {
        return Err(format!(
            "position ({}, {}) is beyond the largest world: positions must be at most \
             {MAX_WORLD_SIDE} (limits::MAX_WORLD_SIDE)",
            pos.0, pos.1
        ));
    }
    let mut cells = vec![VoxelType::Empty; w * h];
    for ((r, c), &value) in structure.indexed_iter() {
        let code = integer(value, &format!("structure[{r}, {c}]"))?;
        let kind = VoxelType::from_code(code).ok_or_else(|| {
            format!(
                "structure[{r}, {c}] is {code}; voxel types are 0 empty, 1 rigid, 2 soft, \
                 3 horizontal actuator, 4 vertical actuator, 5 fixed"
            )
        })?;
        // Row 0 is the top; the engine's cells have y = 0 at the bottom.
        cells[(h - 1 - r) * w + c] = kind;
    }
    if cells.iter().all(|&c| c == VoxelType::Empty) {
        return Err("the structure has no voxels".into());
    }
    let connections = connections.as_array();
    let (rows, k) = connections.dim();
    if rows != 2 && k > 0 {
        return Err(format!(
            "connections must be a (2, k) array, found shape ({rows}, {k})"
        ));
    }
    let local = |flat: i64| {
        let flat = flat as usize;
        (flat % w, h - 1 - flat / w)
    };
    let mut neighbors = Vec::with_capacity(k);
    for j in 0..k {
        let a = integer(connections[(0, j)], &format!("connections[0, {j}]"))?;
        let b = integer(connections[(1, j)], &format!("connections[1, {j}]"))?;
        for v in [a, b] {
            if v < 0 || v as usize >= w * h {
                return Err(format!(
                    "connection {j} ({a}, {b}) names voxel {v}, outside the {h} x {w} structure"
                ));
            }
            let (x, y) = local(v);
            if cells[y * w + x] == VoxelType::Empty {
                return Err(format!(
                    "connection {j} ({a}, {b}) names voxel {v}, which is empty"
                ));
            }
        }
        let ((ax, ay), (bx, by)) = (local(a), local(b));
        if ax.abs_diff(bx) + ay.abs_diff(by) != 1 {
            return Err(format!(
                "connection {j} ({a}, {b}) joins voxels that are not side by side"
            ));
        }
        neighbors.push(((ax, ay), vec![(bx, by)]));
    }
    // Every voxel needs an entry for the connectivity check to see it.
    for y in 0..h {
        for x in 0..w {
            if cells[y * w + x] != VoxelType::Empty {
                neighbors.push(((x, y), Vec::new()));
            }
        }
    }
    Ok(ObjectShape {
        name: name.to_owned(),
        source: PathBuf::from("EvoWorld"),
        pos,
        width: w,
        height: h,
        cells,
        neighbors,
    })
}
