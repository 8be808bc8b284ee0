//! Position-based edge-length limits (spec §5.3).

use std::ops::Range;

use crate::world::{Model, VoxelType};

/// Pass A limit: every edge within ±25 % of its initial length.
const SOFT_LIMIT: f64 = 0.25;
/// Pass A correction gain.
const SOFT_GAIN: f64 = 0.8;
/// Pass B limit: sides of rigid voxels within ±3 %.
const RIGID_LIMIT: f64 = 0.03;
/// Pass B correction gain.
const RIGID_GAIN: f64 = 0.5;

/// `resolve_edge_constraints`: pass A on all edges from the positions before the pass,
/// then pass B sequentially on the sides of rigid voxels (ignoring the fixed flags).
/// `edges` are the edges that can move; the others join fixed points only.
pub fn constrain_edges(
    model: &Model,
    edges: &[Range<usize>],
    x: &mut [f64],
    y: &mut [f64],
    correction_x: &mut [f64],
    correction_y: &mut [f64],
) {
    let upper = 1.0 + SOFT_LIMIT;
    let lower = 1.0 - SOFT_LIMIT;
    for e in edges.iter().flat_map(Clone::clone) {
        let (a, b) = (model.edge_a[e], model.edge_b[e]);
        let (qx, qy) = (x[a] - x[b], y[a] - y[b]);
        let dist = (qx * qx + qy * qy).sqrt();
        let init = model.init_length[e];
        let stress = dist / init;
        let magnitude = if stress > upper {
            (dist - init * upper) / (dist * 2.0)
        } else if stress < lower {
            (dist - init * lower) / (dist * 2.0)
        } else {
            correction_x[e] = 0.0;
            correction_y[e] = 0.0;
            continue;
        };
        correction_x[e] = qx * magnitude * SOFT_GAIN;
        correction_y[e] = qy * magnitude * SOFT_GAIN;
    }
    for e in edges.iter().flat_map(Clone::clone) {
        let a = model.edge_a[e];
        if !model.fixed[a] {
            x[a] -= correction_x[e];
            y[a] -= correction_y[e];
        }
    }
    for e in edges.iter().flat_map(Clone::clone) {
        let b = model.edge_b[e];
        if !model.fixed[b] {
            x[b] += correction_x[e];
            y[b] += correction_y[e];
        }
    }

    let upper = 1.0 + RIGID_LIMIT;
    let lower = 1.0 - RIGID_LIMIT;
    for object in &model.objects {
        for voxel in object.voxels.iter().filter(|v| v.kind == VoxelType::Rigid) {
            for &e in &voxel.edges {
                let (a, b) = (model.edge_a[e], model.edge_b[e]);
                let (qx, qy) = (x[a] - x[b], y[a] - y[b]);
                let dist = (qx * qx + qy * qy).sqrt();
                let init = model.init_length[e];
                let stress = dist / init;
                let magnitude = if stress >= upper {
                    (dist - init * upper) / (dist * 2.0)
                } else if stress <= lower {
                    (dist - init * lower) / (dist * 2.0)
                } else {
                    continue;
                };
                let (cx, cy) = (qx * magnitude * RIGID_GAIN, qy * magnitude * RIGID_GAIN);
                x[a] -= cx;
                y[a] -= cy;
                x[b] += cx;
                y[b] += cy;
            }
        }
    }
}
