//! Shared helpers of the control tests: reference data and the Ubot's initial geometry.

// Each test binary uses a different subset of these helpers.
#![allow(dead_code)]

use std::path::PathBuf;

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use serde_json::Value;

/// A reference file from `tests/reference/`.
pub fn reference(name: &str) -> Value {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/reference")
        .join(name);
    let text = std::fs::read_to_string(&path)
        .unwrap_or_else(|err| panic!("cannot read {}: {err}", path.display()));
    serde_json::from_str(&text).expect("reference file is JSON")
}

pub fn f64s(value: &Value) -> Vec<f64> {
    value
        .as_array()
        .expect("array")
        .iter()
        .map(|v| v.as_f64().expect("number"))
        .collect()
}

pub fn usizes(value: &Value) -> Vec<usize> {
    value
        .as_array()
        .expect("array")
        .iter()
        .map(|v| v.as_u64().expect("index") as usize)
        .collect()
}

pub fn corners_of(value: &Value) -> [usize; 4] {
    usizes(value).try_into().expect("four corners")
}

/// The Ubot's initial state as the spec describes it.
pub struct Ubot {
    pub xs: Vec<f64>,
    pub ys: Vec<f64>,
    pub actuator_corners: Vec<[usize; 4]>,
    pub geometry: Value,
}

/// Builds the Ubot's 32 initial positions from the §5.1 corner table and the placement rule:
/// a voxel (row r, col c) has its TL corner on grid point (c, r), TR (c + 1, r), BL (c, r + 1),
/// BR (c + 1, r + 1); grid point (c, r) starts at (3 + c, 6 − r).
pub fn ubot() -> Ubot {
    let geometry = reference("control_ubot_geometry.json");
    let point_count = geometry["point_count"].as_u64().unwrap() as usize;
    let at = usizes(&geometry["at"]);
    let rows = geometry["grid_rows"].as_u64().unwrap() as f64;
    let mut grid: Vec<Option<(usize, usize)>> = vec![None; point_count];
    for voxel in geometry["voxel_corners"].as_array().unwrap() {
        let rc = usizes(&voxel["voxel"]);
        let (row, col) = (rc[0], rc[1]);
        let corners = corners_of(&voxel["corners"]);
        let grid_points = [
            (col, row),
            (col + 1, row),
            (col, row + 1),
            (col + 1, row + 1),
        ];
        for (point, grid_point) in corners.into_iter().zip(grid_points) {
            match grid[point] {
                None => grid[point] = Some(grid_point),
                Some(existing) => assert_eq!(
                    existing, grid_point,
                    "corner table places point {point} on two grid points"
                ),
            }
        }
    }
    let mut xs = Vec::with_capacity(point_count);
    let mut ys = Vec::with_capacity(point_count);
    for (point, grid_point) in grid.iter().enumerate() {
        let (col, row) = grid_point.unwrap_or_else(|| panic!("point {point} is in no voxel"));
        xs.push(at[0] as f64 + col as f64);
        ys.push(at[1] as f64 + rows - row as f64);
    }
    let actuator_corners = geometry["actuators"]
        .as_array()
        .unwrap()
        .iter()
        .map(|actuator| corners_of(&actuator["corners"]))
        .collect();
    Ubot {
        xs,
        ys,
        actuator_corners,
        geometry,
    }
}

/// A genome of `len` genes uniform in [−1, 1), reproducible from `seed`.
pub fn seeded_genome(len: usize, seed: u64) -> Vec<f64> {
    let mut rng = StdRng::seed_from_u64(seed);
    (0..len).map(|_| rng.gen_range(-1.0..1.0)).collect()
}
