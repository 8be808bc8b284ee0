//! Building points, springs, voxels, surfaces and trees from a [`Scene`], in EvoGym's order
//! (docs/physics.md §2.3–§2.4): every index and every rounding here is what EvoGym
//! produces.

use std::ops::Range;

use super::bbtree::{self, BbTree, BoundingBox};
use super::uset::UnorderedSet;
use super::{PlacedObject, Scene, VoxelType};
use crate::constants::{
    ACTUATOR_DIAGONAL_K, ACTUATOR_MAIN_K, RIGID_DIAGONAL_K, RIGID_MAIN_K, SOFT_DIAGONAL_K,
    SOFT_MAIN_K, VOXEL_SIZE,
};

/// Neighbour directions, indices into [`Voxel::neighbors`] (EvoGym's `direction` enum).
pub mod dir {
    /// Above.
    pub const TOP: usize = 0;
    /// Below.
    pub const BOT: usize = 1;
    /// To the left.
    pub const LEFT: usize = 2;
    /// To the right.
    pub const RIGHT: usize = 3;
    /// Diagonal up-left.
    pub const TOP_LEFT: usize = 4;
    /// Diagonal up-right.
    pub const TOP_RIGHT: usize = 5;
    /// Diagonal down-left.
    pub const BOT_LEFT: usize = 6;
    /// Diagonal down-right.
    pub const BOT_RIGHT: usize = 7;
}

/// Corner slots of [`Voxel::points`]: EvoGym stores them TL, TR, BR, BL.
pub mod corner {
    /// Top left.
    pub const TL: usize = 0;
    /// Top right.
    pub const TR: usize = 1;
    /// Bottom right.
    pub const BR: usize = 2;
    /// Bottom left.
    pub const BL: usize = 3;
}

/// Side slots of [`Voxel::edges`]: EvoGym stores them top, right, bottom, left.
pub mod side {
    /// Top edge.
    pub const TOP: usize = 0;
    /// Right edge.
    pub const RIGHT: usize = 1;
    /// Bottom edge.
    pub const BOTTOM: usize = 2;
    /// Left edge.
    pub const LEFT: usize = 3;
}

/// One voxel as EvoGym holds it after loading.
#[derive(Debug, Clone, PartialEq)]
pub struct Voxel {
    /// Local flat index, row-major with row 0 at the top (`r * width + c`).
    pub grid_index: usize,
    /// Material.
    pub kind: VoxelType,
    /// Connection flags, indexed by [`dir`].
    pub neighbors: [bool; 8],
    /// Global point indices, TL, TR, BR, BL.
    pub points: [usize; 4],
    /// Global edge indices, top, right, bottom, left.
    pub edges: [usize; 4],
}

/// One object of the built world.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectModel {
    /// Object name (`"robot"` for the robot).
    pub name: String,
    /// True when the object has actuators (EvoGym's robots).
    pub is_robot: bool,
    /// Its contiguous range of global point indices.
    pub points: Range<usize>,
    /// Its contiguous range of global edge indices.
    pub edges: Range<usize>,
    /// Its bounding-box width in voxels.
    pub width: usize,
    /// Its bounding-box height in voxels.
    pub height: usize,
    /// World voxel of its bottom-left cell.
    pub pos: (i64, i64),
    /// Its voxels in row-major order, top row first.
    pub voxels: Vec<Voxel>,
    /// Surface voxels (indices into `voxels`) in EvoGym's order: the tree's leaf order.
    pub surface_voxels: Vec<usize>,
    /// Surface point indices in EvoGym's order (informational).
    pub surface_points: Vec<usize>,
    /// Surface edge indices in EvoGym's order (informational).
    pub surface_edges: Vec<usize>,
    /// Actuator voxels (indices into `voxels`), in action order.
    pub actuators: Vec<usize>,
    /// The collision tree over the surface voxels.
    pub tree: BbTree,
    /// True when every point of the object is fixed: it can never move.
    pub is_static: bool,
    /// Ordered pairs of tree leaves whose voxels are neither the same nor 8-neighbours in
    /// the grid: the pairs the self-collision test counts when their boxes overlap
    /// (docs/physics.md §7).
    pub distant_leaf_pairs: Vec<(usize, usize)>,
}

/// Whether the grid cells `a` and `b` of an object `width` cells wide are neither the same
/// nor 8-neighbours.
fn grid_cells_distant(a: usize, b: usize, width: usize) -> bool {
    let dx = (a % width).abs_diff(b % width);
    let dy = (a / width).abs_diff(b / width);
    dx > 1 || dy > 1
}

impl ObjectModel {
    /// Whether tree leaves `a` and `b` are a distant pair (one of
    /// [`distant_leaf_pairs`](Self::distant_leaf_pairs)), in constant time.
    pub fn leaves_distant(&self, a: usize, b: usize) -> bool {
        let grid = |leaf: usize| self.voxels[self.surface_voxels[leaf]].grid_index;
        grid_cells_distant(grid(a), grid(b), self.width)
    }
}

/// The static description of a world: everything that does not change while simulating.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// Initial x of every point (internal units).
    pub initial_x: Vec<f64>,
    /// Initial y of every point (internal units).
    pub initial_y: Vec<f64>,
    /// Fixed flag of every point.
    pub fixed: Vec<bool>,
    /// First endpoint of every edge (after the surface orientation swap).
    pub edge_a: Vec<usize>,
    /// Second endpoint of every edge.
    pub edge_b: Vec<usize>,
    /// Initial (and reference) rest length of every edge.
    pub init_length: Vec<f64>,
    /// Spring constant of every edge.
    pub stiffness: Vec<f64>,
    /// True for edges on an object's surface (contact candidates).
    pub on_surface: Vec<bool>,
    /// Objects in EvoGym's load order: robots first, then by name.
    pub objects: Vec<ObjectModel>,
}

impl Model {
    /// Builds the world as `EvoSim(world)` would.
    pub fn build(scene: &Scene) -> Self {
        let mut order: Vec<&PlacedObject> = scene.objects.iter().collect();
        order.sort_by(|a, b| {
            let key = |o: &PlacedObject| (!o.shape.has_actuators(), o.shape.name.clone());
            key(a).cmp(&key(b))
        });
        let mut model = Model {
            initial_x: Vec::new(),
            initial_y: Vec::new(),
            fixed: Vec::new(),
            edge_a: Vec::new(),
            edge_b: Vec::new(),
            init_length: Vec::new(),
            stiffness: Vec::new(),
            on_surface: Vec::new(),
            objects: Vec::new(),
        };
        for object in order {
            let built = model.add_object(object);
            model.objects.push(built);
        }
        model
    }

    /// Number of points.
    pub fn point_count(&self) -> usize {
        self.initial_x.len()
    }

    /// Number of edges.
    pub fn edge_count(&self) -> usize {
        self.edge_a.len()
    }

    /// Point and edge ranges of the objects that can move, merged where adjacent. Objects
    /// whose points are all fixed never move and their springs act only on their own
    /// fixed points, so the integrator and the constraints may leave them out
    /// (docs/physics.md §5.2).
    pub fn dynamic_ranges(&self) -> (Vec<Range<usize>>, Vec<Range<usize>>) {
        let mut points: Vec<Range<usize>> = Vec::new();
        let mut edges: Vec<Range<usize>> = Vec::new();
        let push = |list: &mut Vec<Range<usize>>, range: Range<usize>| match list.last_mut() {
            Some(last) if last.end == range.start => last.end = range.end,
            _ => list.push(range),
        };
        for object in self.objects.iter().filter(|o| !o.is_static) {
            push(&mut points, object.points.clone());
            push(&mut edges, object.edges.clone());
        }
        (points, edges)
    }

    /// Index of the object called `name`.
    pub fn object_index(&self, name: &str) -> Option<usize> {
        self.objects.iter().position(|o| o.name == name)
    }

    fn new_point(&mut self, x: f64, y: f64) -> usize {
        self.initial_x.push(x);
        self.initial_y.push(y);
        self.fixed.push(false);
        self.initial_x.len() - 1
    }

    fn new_edge(&mut self, a: usize, b: usize, length: f64, stiffness: f64) -> usize {
        self.edge_a.push(a);
        self.edge_b.push(b);
        self.init_length.push(length);
        self.stiffness.push(stiffness);
        self.on_surface.push(false);
        self.edge_a.len() - 1
    }

    /// `read_object_from_array` (docs/physics.md §2.4) for one placed object.
    fn add_object(&mut self, object: &PlacedObject) -> ObjectModel {
        let shape = &object.shape;
        let (w, h) = (shape.width, shape.height);
        // Structure top row first, as EvoGym passes `flipud(grid)` to C++.
        let kind_at = |g: usize| shape.cell(g % w, h - 1 - g / w);

        let mut flags = vec![[false; 8]; w * h];
        for &((x, y), ref listed) in &shape.neighbors {
            for &(nx, ny) in listed {
                let i = (h - 1 - y) * w + x;
                let j = (h - 1 - ny) * w + nx;
                let (i1, i2) = if i <= j { (i, j) } else { (j, i) };
                if i2 - i1 == 1 && w != 1 {
                    flags[i1][dir::RIGHT] = true;
                    flags[i2][dir::LEFT] = true;
                }
                if i2 - i1 == w {
                    flags[i1][dir::BOT] = true;
                    flags[i2][dir::TOP] = true;
                }
            }
        }
        let side_flags = flags.clone();
        for g in 0..w * h {
            let f = side_flags[g];
            let has = |cond: bool, other: Option<usize>, d: usize| {
                cond && other.is_some_and(|o| side_flags[o][d])
            };
            let top = g.checked_sub(w);
            let bot = (g + w < w * h).then_some(g + w);
            let left = g.checked_sub(1);
            let right = (g + 1 < w * h).then_some(g + 1);
            flags[g][dir::TOP_LEFT] =
                has(f[dir::TOP], top, dir::LEFT) || has(f[dir::LEFT], left, dir::TOP);
            flags[g][dir::TOP_RIGHT] =
                has(f[dir::TOP], top, dir::RIGHT) || has(f[dir::RIGHT], right, dir::TOP);
            flags[g][dir::BOT_LEFT] =
                has(f[dir::BOT], bot, dir::LEFT) || has(f[dir::LEFT], left, dir::BOT);
            flags[g][dir::BOT_RIGHT] =
                has(f[dir::BOT], bot, dir::RIGHT) || has(f[dir::RIGHT], right, dir::BOT);
        }

        let start_x = object.pos.0 as f64 * VOXEL_SIZE;
        let start_y = object.pos.1 as f64 * VOXEL_SIZE;
        let max_y = start_y + h as f64 * VOXEL_SIZE;
        let first_point = self.point_count();
        let first_edge = self.edge_count();

        // Creation-time corners (TL, TR, BL, BR) and sides (top, bottom, left, right).
        let mut corners: Vec<[usize; 4]> = vec![[0; 4]; w * h];
        let mut sides: Vec<[usize; 4]> = vec![[0; 4]; w * h];
        let mut voxels = Vec::new();
        for g in 0..w * h {
            let kind = kind_at(g);
            if kind == VoxelType::Empty {
                continue;
            }
            let (r, c) = (g / w, g % w);
            let f = flags[g];
            let x0 = start_x + c as f64 * VOXEL_SIZE;
            let x1 = start_x + (c + 1) as f64 * VOXEL_SIZE;
            let y0 = max_y - r as f64 * VOXEL_SIZE;
            let y1 = max_y - (r + 1) as f64 * VOXEL_SIZE;
            let tl = if f[dir::TOP] {
                corners[g - w][2]
            } else if f[dir::LEFT] {
                corners[g - 1][1]
            } else if f[dir::TOP_LEFT] {
                corners[g - w - 1][3]
            } else {
                self.new_point(x0, y0)
            };
            let tr = if f[dir::TOP] {
                corners[g - w][3]
            } else if f[dir::TOP_RIGHT] {
                corners[g - w + 1][2]
            } else {
                self.new_point(x1, y0)
            };
            let bl = if f[dir::LEFT] {
                corners[g - 1][3]
            } else {
                self.new_point(x0, y1)
            };
            let br = self.new_point(x1, y1);
            corners[g] = [tl, tr, bl, br];

            let main = VOXEL_SIZE.abs();
            let top = if f[dir::TOP] {
                sides[g - w][1]
            } else {
                self.new_edge(tl, tr, main, RIGID_MAIN_K)
            };
            let bottom = self.new_edge(bl, br, main, RIGID_MAIN_K);
            let left = if f[dir::LEFT] {
                sides[g - 1][3]
            } else {
                self.new_edge(tl, bl, main, RIGID_MAIN_K)
            };
            let right = self.new_edge(tr, br, main, RIGID_MAIN_K);
            sides[g] = [top, bottom, left, right];
            voxels.push(Voxel {
                grid_index: g,
                kind,
                neighbors: f,
                points: [tl, tr, br, bl],
                edges: [top, right, bottom, left],
            });
        }

        // Second pass: diagonals and the per-material stiffness ("CUSTOMIZE EDGES").
        let diagonal = (VOXEL_SIZE * VOXEL_SIZE + VOXEL_SIZE * VOXEL_SIZE).sqrt();
        for voxel in &voxels {
            let [tl, tr, br, bl] = voxel.points;
            let (main_k, diagonal_k) = match voxel.kind {
                VoxelType::Soft => (Some(SOFT_MAIN_K), SOFT_DIAGONAL_K),
                VoxelType::HorizontalActuator | VoxelType::VerticalActuator => {
                    (Some(ACTUATOR_MAIN_K), ACTUATOR_DIAGONAL_K)
                }
                _ => (None, RIGID_DIAGONAL_K),
            };
            self.new_edge(tr, bl, diagonal, diagonal_k);
            self.new_edge(tl, br, diagonal, diagonal_k);
            if let Some(k) = main_k {
                for &e in &voxel.edges {
                    self.stiffness[e] = k;
                }
            }
        }
        for voxel in &voxels {
            if voxel.kind == VoxelType::Fixed {
                for &p in &voxel.points {
                    self.fixed[p] = true;
                }
            }
        }
        let points = first_point..self.point_count();
        let edges = first_edge..self.edge_count();

        // Surface (compute_surface): three sets filled in one pass.
        let mut surface_point_set = UnorderedSet::new();
        let mut surface_edge_set = UnorderedSet::new();
        let mut surface_voxel_set = UnorderedSet::new();
        let mut outward: Vec<(usize, (f64, f64))> = Vec::new();
        for (i, voxel) in voxels.iter().enumerate() {
            let [tl, tr, br, bl] = voxel.points;
            let open_sides = [
                (dir::TOP, [tl, tr], side::TOP, (0.0, 1.0)),
                (dir::BOT, [bl, br], side::BOTTOM, (0.0, -1.0)),
                (dir::LEFT, [tl, bl], side::LEFT, (-1.0, 0.0)),
                (dir::RIGHT, [tr, br], side::RIGHT, (1.0, 0.0)),
            ];
            for (direction, side_points, slot, out) in open_sides {
                if voxel.neighbors[direction] {
                    continue;
                }
                surface_point_set.insert(side_points[0] as i64);
                surface_point_set.insert(side_points[1] as i64);
                surface_edge_set.insert(voxel.edges[slot] as i64);
                surface_voxel_set.insert(i as i64);
                outward.push((voxel.edges[slot], out));
            }
        }
        let surface_edges: Vec<usize> = surface_edge_set.iter().map(|e| e as usize).collect();
        for &(edge, (ox, oy)) in &outward {
            let (a, b) = (self.edge_a[edge], self.edge_b[edge]);
            let slope_x = self.initial_x[b] - self.initial_x[a];
            let slope_y = self.initial_y[b] - self.initial_y[a];
            // The normal (-slope.y, slope.x); normalising it does not change the sign test.
            if -slope_y * ox + slope_x * oy < 0.0 {
                self.edge_a[edge] = b;
                self.edge_b[edge] = a;
            }
        }
        for &edge in &surface_edges {
            self.on_surface[edge] = true;
        }
        let surface_voxels: Vec<usize> = surface_voxel_set.iter().map(|v| v as usize).collect();
        let leaf_boxes: Vec<BoundingBox> = surface_voxels
            .iter()
            .map(|&v| BoundingBox::of_points(&voxels[v].points, &self.initial_x, &self.initial_y))
            .collect();
        let tree = bbtree::build(&voxels, &surface_voxels, leaf_boxes, w);
        let actuators = (0..voxels.len())
            .filter(|&i| voxels[i].kind.is_actuator())
            .collect();
        let is_static = points.clone().all(|p| self.fixed[p]);
        let leaf_grid = |leaf: usize| voxels[surface_voxels[leaf]].grid_index;
        let distant_leaf_pairs = (0..surface_voxels.len())
            .flat_map(|a| (0..surface_voxels.len()).map(move |b| (a, b)))
            .filter(|&(a, b)| grid_cells_distant(leaf_grid(a), leaf_grid(b), w))
            .collect();
        ObjectModel {
            name: shape.name.clone(),
            is_robot: shape.has_actuators(),
            points,
            edges,
            width: w,
            height: h,
            pos: object.pos,
            voxels,
            surface_voxels,
            surface_points: surface_point_set.iter().map(|p| p as usize).collect(),
            surface_edges,
            actuators,
            tree,
            is_static,
            distant_leaf_pairs,
        }
    }
}
