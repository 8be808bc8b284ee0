//! Bounding-box trees over an object's surface voxels (docs/physics.md §6.1): EvoGym's
//! bottom-up construction, reproduced with its tie-breaking, so that contacts are visited
//! in its order.

use super::build::{dir, Voxel};
use super::uset::UnorderedSet;

/// Axis-aligned box (internal units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoundingBox {
    /// Lower x.
    pub min_x: f64,
    /// Lower y.
    pub min_y: f64,
    /// Upper x.
    pub max_x: f64,
    /// Upper y.
    pub max_y: f64,
}

/// `std::min` / `std::max` as Eigen's coefficient-wise min and max evaluate them.
#[inline]
fn min(a: f64, b: f64) -> f64 {
    if b < a {
        b
    } else {
        a
    }
}

#[inline]
fn max(a: f64, b: f64) -> f64 {
    if a < b {
        b
    } else {
        a
    }
}

impl BoundingBox {
    /// The box around four points, visited in the order given.
    #[inline]
    pub fn of_points(points: &[usize; 4], xs: &[f64], ys: &[f64]) -> Self {
        let mut b = BoundingBox {
            min_x: xs[points[0]],
            min_y: ys[points[0]],
            max_x: xs[points[0]],
            max_y: ys[points[0]],
        };
        for &p in &points[1..] {
            b.min_x = min(b.min_x, xs[p]);
            b.min_y = min(b.min_y, ys[p]);
            b.max_x = max(b.max_x, xs[p]);
            b.max_y = max(b.max_y, ys[p]);
        }
        b
    }

    /// The smallest box containing both.
    #[inline]
    pub fn union(&self, other: &Self) -> Self {
        BoundingBox {
            min_x: min(self.min_x, other.min_x),
            min_y: min(self.min_y, other.min_y),
            max_x: max(self.max_x, other.max_x),
            max_y: max(self.max_y, other.max_y),
        }
    }

    /// Width times height.
    #[inline]
    pub fn area(&self) -> f64 {
        (self.max_x - self.min_x) * (self.max_y - self.min_y)
    }

    /// True when the boxes overlap; touching counts.
    #[inline]
    pub fn overlaps(&self, other: &Self) -> bool {
        !(self.min_x > other.max_x
            || self.max_x < other.min_x
            || self.min_y > other.max_y
            || self.max_y < other.min_y)
    }
}

/// A node: a leaf for one surface voxel or the parent of two nodes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TreeNode {
    /// A surface voxel (index into the object's voxel list).
    Leaf(usize),
    /// Two children, in EvoGym's order (a, b).
    Branch(usize, usize),
}

/// The tree: nodes with children before parents, the root last.
#[derive(Debug, Clone, PartialEq)]
pub struct BbTree {
    /// All nodes: leaves first (in surface-voxel order), then merges in creation order.
    pub nodes: Vec<TreeNode>,
    /// Each node's neighbour set in iteration order when construction finished.
    pub final_neighbors: Vec<Vec<usize>>,
}

impl BbTree {
    /// Index of the root node.
    pub fn root(&self) -> usize {
        self.nodes.len() - 1
    }
}

/// EvoGym's `compute_bb_tree`, with `leaf_boxes[k]` the box of surface voxel k.
pub fn build(
    voxels: &[Voxel],
    surface_voxels: &[usize],
    leaf_boxes: Vec<BoundingBox>,
    width: usize,
) -> BbTree {
    let leaf_count = surface_voxels.len();
    let mut nodes: Vec<TreeNode> = surface_voxels.iter().map(|&v| TreeNode::Leaf(v)).collect();
    let mut boxes = leaf_boxes;
    let mut neighbors: Vec<UnorderedSet> = vec![UnorderedSet::new(); leaf_count];
    let mut finished = vec![false; leaf_count];

    let node_of: std::collections::HashMap<i64, usize> = surface_voxels
        .iter()
        .enumerate()
        .map(|(k, &v)| (voxels[v].grid_index as i64, k))
        .collect();
    let w = width as i64;
    for (k, &v) in surface_voxels.iter().enumerate() {
        let g = voxels[v].grid_index as i64;
        let flags = voxels[v].neighbors;
        let sides = [
            (dir::TOP, g - w),
            (dir::BOT, g + w),
            (dir::LEFT, g - 1),
            (dir::RIGHT, g + 1),
        ];
        let diagonals = [
            (dir::TOP_LEFT, g - w - 1),
            (dir::TOP_RIGHT, g - w + 1),
            (dir::BOT_LEFT, g + w - 1),
            (dir::BOT_RIGHT, g + w + 1),
        ];
        let link = |candidates: &[(usize, i64)], set: &mut UnorderedSet| {
            for &(d, other) in candidates {
                if flags[d] {
                    if let Some(&node) = node_of.get(&other) {
                        set.insert(node as i64);
                    }
                }
            }
        };
        link(&sides, &mut neighbors[k]);
        if neighbors[k].is_empty() {
            link(&diagonals, &mut neighbors[k]);
        }
    }

    loop {
        let mut best: Option<(usize, usize)> = None;
        let mut min_area = f64::MAX;
        for i in 0..nodes.len() {
            if finished[i] {
                continue;
            }
            for j in neighbors[i].iter() {
                let j = j as usize;
                if finished[j] {
                    continue;
                }
                let area = boxes[i].union(&boxes[j]).area();
                if area < min_area {
                    min_area = area;
                    best = Some((i, j));
                }
            }
        }
        if best.is_none() {
            for i in 0..nodes.len() {
                if finished[i] {
                    continue;
                }
                for j in 0..nodes.len() {
                    if finished[j] || i == j {
                        continue;
                    }
                    let area = boxes[i].union(&boxes[j]).area();
                    if area < min_area {
                        min_area = area;
                        best = Some((i, j));
                    }
                }
            }
        }
        let Some((a, b)) = best else { break };
        let m = nodes.len();
        nodes.push(TreeNode::Branch(a, b));
        boxes.push(boxes[a].union(&boxes[b]));
        let mut merged = UnorderedSet::new();
        for x in neighbors[a].iter().chain(neighbors[b].iter()) {
            merged.insert(x);
        }
        finished[a] = true;
        finished[b] = true;
        finished.push(false);
        merged.erase(a as i64);
        merged.erase(b as i64);
        for x in merged.iter() {
            let set = &mut neighbors[x as usize];
            set.erase(a as i64);
            set.erase(b as i64);
            set.insert(m as i64);
        }
        neighbors.push(merged);
    }
    let final_neighbors = neighbors
        .iter()
        .map(|s| s.iter().map(|x| x as usize).collect())
        .collect();
    BbTree {
        nodes,
        final_neighbors,
    }
}
