//! EvoGym design-tool JSON: parsing and validation of one file's objects
//! (docs/physics.md §2.1).

use std::collections::{BTreeMap, HashMap};
use std::path::Path;

use serde::Deserialize;

use super::{VoxelType, WorldError};
use crate::limits::MAX_WORLD_SIDE;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileJson {
    grid_width: i64,
    grid_height: i64,
    objects: BTreeMap<String, ObjectJson>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ObjectJson {
    indices: Vec<i64>,
    types: Vec<i64>,
    neighbors: BTreeMap<String, Vec<i64>>,
}

/// A voxel in an object's local grid: (x, y), y = 0 the bottom row.
pub type LocalVoxel = (usize, usize);

/// One object of a JSON file, in its own bounding box, bottom row first.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectShape {
    /// Object name (the JSON key).
    pub name: String,
    /// The file it came from, for error messages.
    pub source: std::path::PathBuf,
    /// Bounding-box position in the file's grid (voxels, y up).
    pub pos: (i64, i64),
    /// Bounding-box width in voxels.
    pub width: usize,
    /// Bounding-box height in voxels.
    pub height: usize,
    /// `cells[y * width + x]`, y = 0 the bottom row; `Empty` where no voxel is listed.
    pub cells: Vec<VoxelType>,
    /// For each listed voxel (local x, y bottom-up), its listed neighbours, in file order.
    pub neighbors: Vec<(LocalVoxel, Vec<LocalVoxel>)>,
}

impl ObjectShape {
    /// Voxel type at local (x, y), y = 0 the bottom row.
    pub fn cell(&self, x: usize, y: usize) -> VoxelType {
        self.cells[y * self.width + x]
    }

    /// True if any voxel is an actuator: such an object is a robot for EvoGym
    /// (docs/physics.md §2.3).
    pub fn has_actuators(&self) -> bool {
        self.cells.iter().any(|c| c.is_actuator())
    }

    /// Number of actuator voxels.
    pub fn actuator_count(&self) -> usize {
        self.cells.iter().filter(|c| c.is_actuator()).count()
    }
}

/// Reads and validates an EvoGym JSON file. Objects come back sorted by name. A file may
/// list no objects (`"objects": {}`): as a world, EvoGym simulates the robot alone above its
/// ground line y = 0, which every world has (`tests/reference/README.md`, bare ground).
pub fn read_file(path: &Path) -> Result<Vec<ObjectShape>, WorldError> {
    let text = std::fs::read_to_string(path).map_err(|source| WorldError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_str(&text, path)
}

/// Parses and validates EvoGym JSON text; `path` names the source in errors.
pub fn parse_str(text: &str, path: &Path) -> Result<Vec<ObjectShape>, WorldError> {
    let file: FileJson = serde_json::from_str(text).map_err(|e| WorldError::Json {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    let bad = |object: Option<&str>, message: String| WorldError::Invalid {
        path: path.to_path_buf(),
        object: object.map(str::to_owned),
        message,
    };
    let side = 1..=MAX_WORLD_SIDE;
    if !side.contains(&file.grid_width) || !side.contains(&file.grid_height) {
        return Err(bad(
            None,
            format!(
                "grid_width and grid_height must be positive and at most {MAX_WORLD_SIDE} \
                 (limits::MAX_WORLD_SIDE), found {} x {}",
                file.grid_width, file.grid_height
            ),
        ));
    }
    file.objects
        .iter()
        .map(|(name, object)| {
            parse_object(name, object, file.grid_width, file.grid_height)
                .map(|shape| ObjectShape {
                    source: path.to_path_buf(),
                    ..shape
                })
                .map_err(|message| bad(Some(name), message))
        })
        .collect()
}

fn parse_object(
    name: &str,
    object: &ObjectJson,
    grid_width: i64,
    grid_height: i64,
) -> Result<ObjectShape, String> {
    if object.indices.len() != object.types.len() {
        return Err(format!(
            "`indices` has {} entries but `types` has {}; they must be the same length",
            object.indices.len(),
            object.types.len()
        ));
    }
    if object.indices.is_empty() {
        return Err("the object has no voxels".into());
    }
    let decode = |index: i64| (index % grid_width, index / grid_width);
    let mut kinds: HashMap<i64, VoxelType> = HashMap::new();
    for (&index, &kind) in object.indices.iter().zip(&object.types) {
        if index < 0 || index >= grid_width * grid_height {
            return Err(format!(
                "voxel index {index} in `indices` is outside the {grid_width} x {grid_height} grid"
            ));
        }
        let (x, y) = decode(index);
        let kind = VoxelType::from_code(kind).ok_or_else(|| {
            format!(
                "voxel {index} (x {x}, y {y}) has unknown type {kind}; \
                 types are 0 empty, 1 rigid, 2 soft, 3 horizontal actuator, \
                 4 vertical actuator, 5 fixed"
            )
        })?;
        if kinds.insert(index, kind).is_some() {
            return Err(format!(
                "voxel {index} (x {x}, y {y}) is listed twice in `indices`"
            ));
        }
    }
    if kinds.values().all(|&kind| kind == VoxelType::Empty) {
        return Err("the object has no voxels: every voxel it lists is empty (type 0)".into());
    }
    let min_x = object
        .indices
        .iter()
        .map(|&i| decode(i).0)
        .min()
        .unwrap_or(0);
    let min_y = object
        .indices
        .iter()
        .map(|&i| decode(i).1)
        .min()
        .unwrap_or(0);
    let max_x = object
        .indices
        .iter()
        .map(|&i| decode(i).0)
        .max()
        .unwrap_or(0);
    let max_y = object
        .indices
        .iter()
        .map(|&i| decode(i).1)
        .max()
        .unwrap_or(0);
    let width = (max_x - min_x + 1) as usize;
    let height = (max_y - min_y + 1) as usize;
    let mut cells = vec![VoxelType::Empty; width * height];
    let local = |index: i64| {
        let (x, y) = decode(index);
        ((x - min_x) as usize, (y - min_y) as usize)
    };
    for (&index, &kind) in &kinds {
        let (x, y) = local(index);
        cells[y * width + x] = kind;
    }

    let mut neighbors = Vec::new();
    let mut has_entry = std::collections::HashSet::new();
    for (key, listed) in &object.neighbors {
        let index: i64 = key
            .trim()
            .parse()
            .map_err(|_| format!("`neighbors` key {key:?} is not a voxel index"))?;
        if !has_entry.insert(index) {
            return Err(format!("`neighbors` lists voxel {index} twice"));
        }
        match kinds.get(&index) {
            None => {
                return Err(format!(
                    "`neighbors` has an entry for voxel {index}, which is not in `indices`"
                ))
            }
            Some(VoxelType::Empty) if !listed.is_empty() => {
                return Err(format!(
                    "`neighbors` connects voxel {index}, which is empty (type 0)"
                ))
            }
            _ => {}
        }
        let (x, y) = decode(index);
        let mut locals = Vec::with_capacity(listed.len());
        for &other in listed {
            match kinds.get(&other) {
                None => {
                    return Err(format!(
                        "`neighbors` of voxel {index} (x {x}, y {y}) names voxel {other}, \
                         which does not exist in this object"
                    ))
                }
                Some(VoxelType::Empty) => {
                    return Err(format!(
                        "`neighbors` of voxel {index} (x {x}, y {y}) names voxel {other}, \
                         which is empty (type 0)"
                    ))
                }
                Some(_) => {}
            }
            let (ox, oy) = decode(other);
            if (ox - x).abs() + (oy - y).abs() != 1 {
                return Err(format!(
                    "`neighbors` of voxel {index} (x {x}, y {y}) names voxel {other} \
                     (x {ox}, y {oy}), which is not adjacent to it"
                ));
            }
            locals.push(local(other));
        }
        neighbors.push((local(index), locals));
    }
    for (&index, &kind) in &kinds {
        if kind != VoxelType::Empty && !has_entry.contains(&index) {
            let (x, y) = decode(index);
            return Err(format!(
                "voxel {index} (x {x}, y {y}) has no entry in `neighbors` (use [] for none)"
            ));
        }
    }
    Ok(ObjectShape {
        name: name.to_owned(),
        source: std::path::PathBuf::new(),
        pos: (min_x, min_y),
        width,
        height,
        cells,
        neighbors,
    })
}
