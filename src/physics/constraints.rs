//! Position-based edge-length limits (spec §5.3), for `L` worlds in lockstep.

use std::ops::Range;

use super::Lanes;
use crate::world::{Model, VoxelType};

/// Pass A limit: every edge within ±25 % of its initial length.
const SOFT_LIMIT: f64 = 0.25;
/// Pass A correction gain.
const SOFT_GAIN: f64 = 0.8;
/// Pass B limit: sides of rigid voxels within ±3 %.
const RIGID_LIMIT: f64 = 0.03;
/// Pass B correction gain.
const RIGID_GAIN: f64 = 0.5;

/// The edges pass B visits, in its order: each rigid voxel's four sides, voxel by voxel
/// over all objects (a side shared by two rigid voxels is visited twice, as in EvoGym).
pub fn rigid_sides(model: &Model) -> Vec<usize> {
    model
        .objects
        .iter()
        .flat_map(|object| &object.voxels)
        .filter(|voxel| voxel.kind == VoxelType::Rigid)
        .flat_map(|voxel| voxel.edges)
        .collect()
}

/// `resolve_edge_constraints`: pass A on all edges from the positions before the pass,
/// then pass B sequentially on `rigid_sides` (ignoring the fixed flags). `edges` are the
/// edges that can move; the others join fixed points only.
#[inline(always)]
pub fn constrain_edges<const L: usize>(
    model: &Model,
    edges: &[Range<usize>],
    rigid_sides: &[usize],
    (x, y): (&mut [Lanes<L>], &mut [Lanes<L>]),
    (correction_x, correction_y): (&mut [Lanes<L>], &mut [Lanes<L>]),
) {
    let upper = 1.0 + SOFT_LIMIT;
    let lower = 1.0 - SOFT_LIMIT;
    for e in edges.iter().flat_map(Clone::clone) {
        let (a, b) = (model.edge_a[e], model.edge_b[e]);
        let init = model.init_length[e];
        for l in 0..L {
            let (qx, qy) = (x[a][l] - x[b][l], y[a][l] - y[b][l]);
            let dist = (qx * qx + qy * qy).sqrt();
            let stress = dist / init;
            let (over, under) = (stress > upper, stress < lower);
            let limit = if over { upper } else { lower };
            let magnitude = (dist - init * limit) / (dist * 2.0);
            let inside = !over && !under;
            correction_x[e][l] = if inside {
                0.0
            } else {
                qx * magnitude * SOFT_GAIN
            };
            correction_y[e][l] = if inside {
                0.0
            } else {
                qy * magnitude * SOFT_GAIN
            };
        }
    }
    for e in edges.iter().flat_map(Clone::clone) {
        let a = model.edge_a[e];
        if !model.fixed[a] {
            for l in 0..L {
                x[a][l] -= correction_x[e][l];
                y[a][l] -= correction_y[e][l];
            }
        }
    }
    for e in edges.iter().flat_map(Clone::clone) {
        let b = model.edge_b[e];
        if !model.fixed[b] {
            for l in 0..L {
                x[b][l] += correction_x[e][l];
                y[b][l] += correction_y[e][l];
            }
        }
    }

    let upper = 1.0 + RIGID_LIMIT;
    let lower = 1.0 - RIGID_LIMIT;
    for &e in rigid_sides {
        let (a, b) = (model.edge_a[e], model.edge_b[e]);
        let init = model.init_length[e];
        let (xa, xb, ya, yb) = (x[a], x[b], y[a], y[b]);
        let qx: Lanes<L> = std::array::from_fn(|l| xa[l] - xb[l]);
        let qy: Lanes<L> = std::array::from_fn(|l| ya[l] - yb[l]);
        let dist: Lanes<L> = std::array::from_fn(|l| (qx[l] * qx[l] + qy[l] * qy[l]).sqrt());
        let stress: Lanes<L> = std::array::from_fn(|l| dist[l] / init);
        let over: [bool; L] = std::array::from_fn(|l| stress[l] >= upper);
        let under: [bool; L] = std::array::from_fn(|l| stress[l] <= lower);
        if !over.iter().chain(&under).any(|&o| o) {
            continue;
        }
        let magnitude: Lanes<L> = std::array::from_fn(|l| {
            let limit = if over[l] { upper } else { lower };
            (dist[l] - init * limit) / (dist[l] * 2.0)
        });
        let cx: Lanes<L> = std::array::from_fn(|l| qx[l] * magnitude[l] * RIGID_GAIN);
        let cy: Lanes<L> = std::array::from_fn(|l| qy[l] * magnitude[l] * RIGID_GAIN);
        // Lanes within the limits keep their values untouched (adding a zero would turn a
        // -0.0 into +0.0).
        let apply = |value: Lanes<L>, c: Lanes<L>, sign: f64| -> Lanes<L> {
            std::array::from_fn(|l| {
                if over[l] || under[l] {
                    if sign < 0.0 {
                        value[l] - c[l]
                    } else {
                        value[l] + c[l]
                    }
                } else {
                    value[l]
                }
            })
        };
        x[a] = apply(xa, cx, -1.0);
        y[a] = apply(ya, cy, -1.0);
        let (xb, yb) = (x[b], y[b]);
        x[b] = apply(xb, cx, 1.0);
        y[b] = apply(yb, cy, 1.0);
    }
}
