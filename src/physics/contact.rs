//! Object–object contact (docs/physics.md §6): bounding-box trees, the point-in-voxel test,
//! and the penalty, damping and friction forces, summed in EvoGym's order so they round
//! alike.
//!
//! EvoGym finds contacts by descending two bounding-box trees and applies each contact's
//! forces as it meets it. A contact's forces depend only on the positions and velocities
//! of the substep, never on the forces summed so far, so the order matters only for the
//! rounding of the sums. This pass therefore *finds* contacts the cheap way — every leaf
//! pair of moving objects checked in lockstep across lanes, static terrain queried through
//! its tree — and then applies them in the order EvoGym's descent would have met them
//! (`visit_order`). [`reference`](mod@reference) keeps the descent itself, to test against.

use std::cmp::Ordering;

use super::aligned::AlignedF64s;
use super::integrate::DT;
use super::{lanes, Lanes};
use crate::world::bbtree::{BoundingBox, TreeNode};
use crate::world::build::{corner, side, Model, ObjectModel, Voxel};

/// Penalty stiffness between objects.
const PENALTY_K: f64 = 300000.0 * 7.0;
/// Constant added to the penetration depth.
const PENALTY_OFFSET: f64 = 0.005;
/// Normal velocity damping.
const NORMAL_DAMPING: f64 = 140.0;
/// `dynamic_friction_const`.
const DYNAMIC_FRICTION: f64 = 0.2;
/// `friction_const`.
const FRICTION_GAIN: f64 = 150.0 * 8.0;
/// Segments whose cross product is below this count as parallel.
const PARALLEL_DET: f64 = 0.0001;
/// Edges shorter than this are degenerate for the distance test.
const DEGENERATE_LENGTH: f64 = 0.000001;

/// Bounding boxes of one tree node in every lane. Aligned to a cache line, as the lane
/// arrays are (see [`super::aligned`]): with 8 lanes each bound is one AVX-512 register.
#[derive(Debug, Clone, Copy)]
#[repr(C, align(64))]
pub struct LaneBox<const L: usize> {
    /// Lower x.
    pub min_x: Lanes<L>,
    /// Lower y.
    pub min_y: Lanes<L>,
    /// Upper x.
    pub max_x: Lanes<L>,
    /// Upper y.
    pub max_y: Lanes<L>,
}

impl<const L: usize> LaneBox<L> {
    /// The box of lane `lane`.
    pub fn lane(&self, lane: usize) -> BoundingBox {
        BoundingBox {
            min_x: self.min_x[lane],
            min_y: self.min_y[lane],
            max_x: self.max_x[lane],
            max_y: self.max_y[lane],
        }
    }

    /// Whether lane `l` of the two boxes is apart (touching is not).
    #[inline(always)]
    fn apart(&self, other: &Self, l: usize) -> bool {
        // `|`, not `||`: all four comparisons in every lane, which vectorizes.
        (self.min_x[l] > other.max_x[l])
            | (self.max_x[l] < other.min_x[l])
            | (self.min_y[l] > other.max_y[l])
            | (self.max_y[l] < other.min_y[l])
    }

    /// Whether some lane overlaps `other` (touching counts): the common question, answered
    /// with one reduction before any lane mask is made.
    #[inline(always)]
    fn overlaps_some(&self, other: &Self) -> bool {
        let mut some = false;
        for l in 0..L {
            some |= !self.apart(other, l);
        }
        some
    }

    /// Bit `l` set where lane `l` overlaps `other` (touching counts).
    #[inline(always)]
    fn overlap_mask(&self, other: &Self) -> u64 {
        let apart: [bool; L] = lanes(|l| self.apart(other, l));
        mask(&apart) ^ lane_bits::<L>()
    }
}

/// The lanes where `flags` is set, as bits.
#[inline(always)]
fn mask<const L: usize>(flags: &[bool; L]) -> u64 {
    let mut bits = 0u64;
    for (l, &flag) in flags.iter().enumerate() {
        bits |= u64::from(flag) << l;
    }
    bits
}

/// All `L` lane bits.
#[inline(always)]
fn lane_bits<const L: usize>() -> u64 {
    if L >= 64 {
        u64::MAX
    } else {
        (1u64 << L) - 1
    }
}

/// `std::min` / `std::max` as Eigen's coefficient-wise min and max evaluate them.
#[inline(always)]
fn min(a: f64, b: f64) -> f64 {
    if b < a {
        b
    } else {
        a
    }
}

#[inline(always)]
fn max(a: f64, b: f64) -> f64 {
    if a < b {
        b
    } else {
        a
    }
}

/// Boxes for every node of `object`'s tree in every lane.
#[inline(always)]
fn compute_object_boxes<const L: usize>(
    object: &ObjectModel,
    x: &[Lanes<L>],
    y: &[Lanes<L>],
    boxes: &mut [LaneBox<L>],
) {
    for (i, node) in object.tree.nodes.iter().enumerate() {
        boxes[i] = match *node {
            TreeNode::Leaf(v) => {
                let [p0, p1, p2, p3] = object.voxels[v].points;
                let mut b = LaneBox {
                    min_x: x[p0],
                    min_y: y[p0],
                    max_x: x[p0],
                    max_y: y[p0],
                };
                for p in [p1, p2, p3] {
                    for l in 0..L {
                        b.min_x[l] = min(b.min_x[l], x[p][l]);
                        b.min_y[l] = min(b.min_y[l], y[p][l]);
                        b.max_x[l] = max(b.max_x[l], x[p][l]);
                        b.max_y[l] = max(b.max_y[l], y[p][l]);
                    }
                }
                b
            }
            TreeNode::Branch(a, c) => {
                let (a, c) = (&boxes[a], &boxes[c]);
                LaneBox {
                    min_x: lanes(|l| min(a.min_x[l], c.min_x[l])),
                    min_y: lanes(|l| min(a.min_y[l], c.min_y[l])),
                    max_x: lanes(|l| max(a.max_x[l], c.max_x[l])),
                    max_y: lanes(|l| max(a.max_y[l], c.max_y[l])),
                }
            }
        };
    }
}

/// Recomputes the tree nodes' boxes from the positions (`recompute_bbs`). Objects that
/// cannot move keep their boxes unless `include_static` asks for them too (the first time).
#[inline(always)]
pub fn recompute_boxes<const L: usize>(
    model: &Model,
    x: &[Lanes<L>],
    y: &[Lanes<L>],
    boxes: &mut [Vec<LaneBox<L>>],
    include_static: bool,
) {
    for (object, boxes) in model.objects.iter().zip(boxes.iter_mut()) {
        if include_static || !object.is_static {
            compute_object_boxes(object, x, y, boxes);
        }
    }
}

/// Fresh boxes for every object's tree, computed from positions.
pub fn initial_boxes<const L: usize>(
    model: &Model,
    x: &[Lanes<L>],
    y: &[Lanes<L>],
) -> Vec<Vec<LaneBox<L>>> {
    let empty = LaneBox {
        min_x: [0.0; L],
        min_y: [0.0; L],
        max_x: [0.0; L],
        max_y: [0.0; L],
    };
    let mut boxes: Vec<Vec<LaneBox<L>>> = model
        .objects
        .iter()
        .map(|o| vec![empty; o.tree.nodes.len()])
        .collect();
    recompute_boxes(model, x, y, &mut boxes, true);
    boxes
}

/// What EvoGym's tree descent needs to know about one object's tree.
#[derive(Debug, Clone)]
struct TreeIndex {
    /// Root node.
    root: usize,
    /// For each leaf (= surface voxel slot), the nodes from the root down to it.
    paths: Vec<Vec<usize>>,
}

impl TreeIndex {
    fn of(object: &ObjectModel) -> Self {
        let nodes = &object.tree.nodes;
        let mut parent = vec![usize::MAX; nodes.len()];
        for (n, node) in nodes.iter().enumerate() {
            if let TreeNode::Branch(a, b) = *node {
                parent[a] = n;
                parent[b] = n;
            }
        }
        let leaves = object.surface_voxels.len();
        let paths = (0..leaves)
            .map(|leaf| {
                let mut path = vec![leaf];
                while let Some(&up) = path.last().map(|&n| &parent[n]) {
                    if up == usize::MAX {
                        break;
                    }
                    path.push(up);
                }
                path.reverse();
                path
            })
            .collect();
        TreeIndex {
            root: object.tree.root(),
            paths,
        }
    }
}

/// How the contacts of one pair of objects are found.
#[derive(Debug, Clone)]
enum PairSearch {
    /// Both objects move: every leaf pair is checked (for an object against itself, each
    /// unordered pair of distinct leaves once). Pairs whose voxels share a point always
    /// overlap (both boxes hold that point), so their tests are listed flat.
    Moving {
        touching: Vec<LeafTest>,
        apart: Vec<LeafPairTests>,
        /// For a robot against itself, the self-collision test's limit
        /// (docs/physics.md §7): the search also counts the overlapping distant pairs,
        /// which are all among `apart`.
        self_collision_limit: Option<u64>,
    },
    /// `a` moves and `b` never does: each of `a`'s leaves queries `b`'s tree.
    StaticB,
    /// `a` never moves and `b` does.
    StaticA,
}

/// A leaf pair of two moving objects and the corner tests its visit makes, without the
/// corners the two voxels share.
#[derive(Debug, Clone)]
struct LeafPairTests {
    leaves: (u32, u32),
    tests: Vec<LeafTest>,
    /// The voxels are not 8-neighbours in the grid: the self-collision test counts the
    /// pair when its boxes overlap.
    distant: bool,
}

/// One corner test of a leaf pair's visit: `point` of call `call`'s main voxel, corner
/// `slot`, against the reference voxel's `corners` (TL, TR, BR, BL).
#[derive(Debug, Clone, Copy)]
struct LeafTest {
    leaves: (u32, u32),
    call: u8,
    slot: u8,
    point: usize,
    corners: [usize; 4],
}

/// One pair of objects in EvoGym's loop order (`i ≤ j`).
#[derive(Debug, Clone)]
struct ObjectPairPlan {
    a: usize,
    b: usize,
    search: PairSearch,
}

/// Everything about contact that follows from the world alone, computed once.
#[derive(Debug, Clone)]
pub struct ContactPlan {
    trees: Vec<TreeIndex>,
    pairs: Vec<ObjectPairPlan>,
    /// Points of the objects that can move, as ranges: the forces the search resets.
    moving_points: Vec<std::ops::Range<usize>>,
    /// Whether each point belongs to an object that cannot move.
    static_point: Vec<bool>,
    /// Robots (object index) whose self-collision test the contact search does not make
    /// (robots that cannot move), with their distant leaf pairs, each unordered pair once.
    uncounted_robots: Vec<(usize, Vec<(u32, u32)>)>,
}

impl ContactPlan {
    /// The plan for `model`.
    pub fn new(model: &Model) -> Self {
        let objects = &model.objects;
        let trees = objects.iter().map(TreeIndex::of).collect();
        let mut pairs = Vec::new();
        for i in 0..objects.len() {
            for j in i..objects.len() {
                let search = match (objects[i].is_static, objects[j].is_static) {
                    // Forces between two objects that can never move land on fixed points.
                    (true, true) => continue,
                    (false, true) => PairSearch::StaticB,
                    (true, false) => PairSearch::StaticA,
                    (false, false) => {
                        let (na, nb) = (
                            objects[i].surface_voxels.len() as u32,
                            objects[j].surface_voxels.len() as u32,
                        );
                        let mut touching = Vec::new();
                        let mut apart = Vec::new();
                        let leaf_pairs = (0..na)
                            .flat_map(|a| (0..nb).map(move |b| (a, b)))
                            .filter(|&(a, b)| i != j || a < b);
                        for (la, lb) in leaf_pairs {
                            let va = leaf_voxel(&objects[i], la as usize);
                            let vb = leaf_voxel(&objects[j], lb as usize);
                            let mut tests = Vec::new();
                            for (call, main, reference) in [(0, va, vb), (1, vb, va)] {
                                for (slot, &p) in main.points.iter().enumerate() {
                                    if i == j && reference.points.contains(&p) {
                                        continue;
                                    }
                                    tests.push(LeafTest {
                                        leaves: (la, lb),
                                        call,
                                        slot: slot as u8,
                                        point: p,
                                        corners: reference.points,
                                    });
                                }
                            }
                            if va.points.iter().any(|p| vb.points.contains(p)) {
                                touching.extend(tests);
                            } else {
                                let distant = i == j
                                    && objects[i]
                                        .distant_leaf_pairs
                                        .contains(&(la as usize, lb as usize));
                                apart.push(LeafPairTests {
                                    leaves: (la, lb),
                                    tests,
                                    distant,
                                });
                            }
                        }
                        let self_collision_limit = (i == j && objects[i].is_robot)
                            .then(|| objects[i].surface_voxels.len() as u64);
                        if self_collision_limit.is_some() {
                            let counted = apart.iter().filter(|p| p.distant).count();
                            let distant = objects[i].distant_leaf_pairs.len() / 2;
                            assert_eq!(counted, distant, "distant voxels share no point");
                        }
                        PairSearch::Moving {
                            touching,
                            apart,
                            self_collision_limit,
                        }
                    }
                };
                pairs.push(ObjectPairPlan { a: i, b: j, search });
            }
        }
        let uncounted_robots = (0..objects.len())
            .filter(|&o| objects[o].is_robot && objects[o].is_static)
            .map(|o| {
                let pairs = objects[o]
                    .distant_leaf_pairs
                    .iter()
                    .filter(|(a, b)| a < b)
                    .map(|&(a, b)| (a as u32, b as u32))
                    .collect();
                (o, pairs)
            })
            .collect();
        let (moving_points, _) = model.dynamic_ranges();
        let mut static_point = vec![false; model.point_count()];
        for object in objects.iter().filter(|o| o.is_static) {
            static_point[object.points.clone()].fill(true);
        }
        ContactPlan {
            trees,
            pairs,
            moving_points,
            static_point,
            uncounted_robots,
        }
    }
}

/// One contact EvoGym's descent would meet: at the visit of leaf pair (`leaf_a` of the
/// pair's first object, `leaf_b` of its second), call `call` of `resolve_boxel_collisions`
/// (0: the first object's voxel is the main one, 1: the second's), corner `slot`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Hit {
    pair: u32,
    leaf_a: u32,
    leaf_b: u32,
    call: u8,
    slot: u8,
}

/// Reusable per-lane buffers of the contact pass.
#[derive(Debug, Clone)]
pub struct ContactScratch {
    hits: Vec<Vec<Hit>>,
    stack: Vec<usize>,
    batch: TestBatch,
    /// Lanes where the last contact search found a robot colliding with itself
    /// (docs/physics.md §7).
    self_colliding: u64,
    /// Points of objects that cannot move which the last search gave forces to.
    touched_static: Vec<usize>,
}

/// Corner positions relative to the point of up to [`TEST_BATCH`] leaf tests, TL, TR, BR,
/// BL, x then y, test-major with one value per lane; and the tests' verdicts. Gathered
/// test by test, then judged in one flat loop over tests × lanes, which vectorizes.
#[derive(Debug, Clone)]
struct TestBatch {
    rel: [AlignedF64s; 8],
    inside: Vec<bool>,
}

/// Tests judged per flat loop (their corners stay in the L1 cache).
const TEST_BATCH: usize = 32;

impl ContactScratch {
    /// Buffers for `lanes` lanes.
    pub fn new(lanes: usize) -> Self {
        ContactScratch {
            hits: (0..lanes).map(|_| Vec::with_capacity(64)).collect(),
            stack: Vec::with_capacity(64),
            batch: TestBatch {
                rel: std::array::from_fn(|_| AlignedF64s::zeros(TEST_BATCH * lanes)),
                inside: vec![false; TEST_BATCH * lanes],
            },
            self_colliding: 0,
            touched_static: Vec::with_capacity(256),
        }
    }
}

/// Read-only inputs of one contact pass.
pub struct ContactInput<'a, const L: usize> {
    /// The world.
    pub model: &'a Model,
    /// Current x (internal units).
    pub x: &'a [Lanes<L>],
    /// Current y.
    pub y: &'a [Lanes<L>],
    /// x at the start of the previous substep. EvoGym's finite-difference velocity
    /// `vel_true` is `(x − last_x) / dt`; it is worked out only where a contact needs it.
    pub last_x: &'a [Lanes<L>],
    /// y at the start of the previous substep.
    pub last_y: &'a [Lanes<L>],
}

/// One lane's view of the positions and velocities.
struct Lane<'a, const L: usize> {
    input: &'a ContactInput<'a, L>,
    lane: usize,
}

impl<const L: usize> Lane<'_, L> {
    #[inline(always)]
    fn x(&self, p: usize) -> f64 {
        self.input.x[p][self.lane]
    }
    #[inline(always)]
    fn y(&self, p: usize) -> f64 {
        self.input.y[p][self.lane]
    }
    /// `vel_true` x, as `update_true_vel` computes it.
    #[inline(always)]
    fn vx(&self, p: usize) -> f64 {
        (self.x(p) - self.input.last_x[p][self.lane]) / DT
    }
    #[inline(always)]
    fn vy(&self, p: usize) -> f64 {
        (self.y(p) - self.input.last_y[p][self.lane]) / DT
    }
}

/// The voxel of leaf `leaf` of `object`.
#[inline(always)]
fn leaf_voxel(object: &ObjectModel, leaf: usize) -> &Voxel {
    &object.voxels[object.surface_voxels[leaf]]
}

/// `resolve_collisions`: fills `cx, cy` with this substep's contact forces, lane by lane.
///
/// Most points of a world usually belong to terrain that cannot move, and only a few of
/// them ever get a force, so the search resets the moving objects' entries and the
/// terrain entries it gave forces to last time, not every entry: `cx, cy` must be zero at
/// the terrain's points when they are first passed in, and then passed in again as this
/// call leaves them (or zero there again).
#[inline(always)]
pub fn collide<const L: usize>(
    input: &ContactInput<'_, L>,
    plan: &ContactPlan,
    boxes: &[Vec<LaneBox<L>>],
    scratch: &mut ContactScratch,
    (cx, cy): (&mut [Lanes<L>], &mut [Lanes<L>]),
) {
    for range in &plan.moving_points {
        cx[range.clone()].fill([0.0; L]);
        cy[range.clone()].fill([0.0; L]);
    }
    for &p in &scratch.touched_static {
        cx[p] = [0.0; L];
        cy[p] = [0.0; L];
    }
    scratch.touched_static.clear();
    for hits in &mut scratch.hits {
        hits.clear();
    }
    scratch.self_colliding = 0;
    let objects = &input.model.objects;
    for (rank, pair) in plan.pairs.iter().enumerate() {
        let rank = rank as u32;
        match &pair.search {
            PairSearch::Moving {
                touching,
                apart,
                self_collision_limit,
            } => find_moving(
                input,
                (&boxes[pair.a], &boxes[pair.b]),
                (touching, apart),
                (rank, pair.a == pair.b, *self_collision_limit),
                scratch,
            ),
            PairSearch::StaticB | PairSearch::StaticA => {
                let static_b = matches!(pair.search, PairSearch::StaticB);
                let (moving, fixed) = if static_b {
                    (pair.a, pair.b)
                } else {
                    (pair.b, pair.a)
                };
                find_against_static(
                    input,
                    (&objects[moving], &objects[fixed]),
                    (&boxes[moving], &boxes[fixed]),
                    plan.trees[fixed].root,
                    rank,
                    static_b,
                    scratch,
                );
            }
        }
    }
    for (lane, hits) in scratch.hits.iter_mut().enumerate() {
        if hits.len() > 1 {
            hits.sort_unstable_by(|h, k| visit_order(input.model, plan, boxes, lane, h, k));
        }
        let view = Lane { input, lane };
        for hit in hits.iter() {
            let pair = &plan.pairs[hit.pair as usize];
            let (a, b) = (&objects[pair.a], &objects[pair.b]);
            let (voxel_a, voxel_b) = (
                leaf_voxel(a, hit.leaf_a as usize),
                leaf_voxel(b, hit.leaf_b as usize),
            );
            let (main, reference) = if hit.call == 0 {
                (voxel_a, voxel_b)
            } else {
                (voxel_b, voxel_a)
            };
            let slot = hit.slot as usize;
            point_response(&view, main.points[slot], slot, main, reference, cx, cy);
            // The response reaches the point and two corners of the reference voxel.
            let reached = main.points.iter().chain(&reference.points);
            let touched = reached.filter(|&&q| plan.static_point[q]);
            scratch.touched_static.extend(touched);
        }
    }
}

/// Contacts between two moving objects (or one against itself), leaf pair by leaf pair
/// in lockstep across lanes. For one object, the visit of the swapped leaf pair meets each
/// contact again as the other call.
#[inline(always)]
fn find_moving<const L: usize>(
    input: &ContactInput<'_, L>,
    (a_boxes, b_boxes): (&[LaneBox<L>], &[LaneBox<L>]),
    (touching, apart): (&[LeafTest], &[LeafPairTests]),
    (rank, same_object, self_collision_limit): (u32, bool, Option<u64>),
    scratch: &mut ContactScratch,
) {
    let ContactScratch {
        hits,
        batch,
        self_colliding,
        ..
    } = scratch;
    let found = (rank, same_object);
    judge(input, touching, lane_bits::<L>(), found, batch, hits);
    // Overlapping distant pairs, each unordered pair counting twice (docs/physics.md §7).
    let mut count = [0u64; L];
    for pair in apart {
        let (la, lb) = pair.leaves;
        let (a, b) = (&a_boxes[la as usize], &b_boxes[lb as usize]);
        if a.overlaps_some(b) {
            let overlap = a.overlap_mask(b);
            judge(input, &pair.tests, overlap, found, batch, hits);
            if pair.distant {
                count_pair(&mut count, overlap);
            }
        }
    }
    if let Some(limit) = self_collision_limit {
        let over: [bool; L] = lanes(|l| count[l] > limit);
        *self_colliding |= mask(&over);
    }
}

/// Counts an unordered leaf pair, twice, in the lanes of `overlap` (docs/physics.md §7).
#[inline(always)]
fn count_pair<const L: usize>(count: &mut [u64; L], overlap: u64) {
    if overlap != 0 {
        for (l, count) in count.iter_mut().enumerate() {
            *count += 2 * ((overlap >> l) & 1);
        }
    }
}

/// `point_in_boxel` of leaf tests in every lane; records a hit in the lanes of `overlap`
/// where the point is inside (and, for one object against itself, the swapped visit's
/// hit). `(rank, same_object)` says which object pair the tests belong to. The corners are
/// gathered test by test, then judged in one flat loop over tests × lanes.
#[inline(always)]
fn judge<const L: usize>(
    input: &ContactInput<'_, L>,
    tests: &[LeafTest],
    overlap: u64,
    (rank, same_object): (u32, bool),
    batch: &mut TestBatch,
    hits: &mut [Vec<Hit>],
) {
    for tests in tests.chunks(TEST_BATCH) {
        let [tlx, tly, trx, tr_y, brx, bry, blx, bly] = &mut batch.rel;
        for (k, (rx, ry)) in [(tlx, tly), (trx, tr_y), (brx, bry), (blx, bly)]
            .into_iter()
            .enumerate()
        {
            let (rx, ry) = (rx.as_chunks_mut::<L>().0, ry.as_chunks_mut::<L>().0);
            for ((rx, ry), test) in rx.iter_mut().zip(ry.iter_mut()).zip(tests) {
                let (px, py) = (&input.x[test.point], &input.y[test.point]);
                let (qx, qy) = (&input.x[test.corners[k]], &input.y[test.corners[k]]);
                *rx = lanes(|l| qx[l] - px[l]);
                *ry = lanes(|l| qy[l] - py[l]);
            }
        }
        let used = tests.len() * L;
        let [tlx, tly, trx, tr_y, brx, bry, blx, bly] = &batch.rel;
        let (tlx, tly, trx, tr_y) = (&tlx[..used], &tly[..used], &trx[..used], &tr_y[..used]);
        let (brx, bry, blx, bly) = (&brx[..used], &bry[..used], &blx[..used], &bly[..used]);
        let inside = &mut batch.inside[..used];
        let mut some = false;
        for j in 0..used {
            inside[j] = contains_origin([
                (tlx[j], tly[j]),
                (trx[j], tr_y[j]),
                (brx[j], bry[j]),
                (blx[j], bly[j]),
            ]);
            some |= inside[j];
        }
        if !some {
            continue;
        }
        for (test, inside) in tests.iter().zip(inside.as_chunks::<L>().0) {
            record_hits(test, mask(inside) & overlap, rank, same_object, hits);
        }
    }
}

/// Records `test`'s contact in the lanes of `found` (and, for one object, the swapped
/// visit's).
#[inline(always)]
fn record_hits(
    test: &LeafTest,
    mut found: u64,
    rank: u32,
    same_object: bool,
    hits: &mut [Vec<Hit>],
) {
    let hit = Hit {
        pair: rank,
        leaf_a: test.leaves.0,
        leaf_b: test.leaves.1,
        call: test.call,
        slot: test.slot,
    };
    while found != 0 {
        let lane = found.trailing_zeros() as usize;
        found &= found - 1;
        hits[lane].push(hit);
        if same_object {
            hits[lane].push(Hit {
                leaf_a: hit.leaf_b,
                leaf_b: hit.leaf_a,
                call: 1 - hit.call,
                ..hit
            });
        }
    }
}

/// Contacts between a moving object and one that never moves: each moving leaf whose box
/// meets the static tree's root queries that tree lane by lane. `static_b` tells whether
/// the static object is the pair's second object.
#[inline(always)]
fn find_against_static<const L: usize>(
    input: &ContactInput<'_, L>,
    (moving, fixed): (&ObjectModel, &ObjectModel),
    (moving_boxes, fixed_boxes): (&[LaneBox<L>], &[LaneBox<L>]),
    fixed_root: usize,
    rank: u32,
    static_b: bool,
    scratch: &mut ContactScratch,
) {
    for leaf in 0..moving.surface_voxels.len() {
        let near = moving_boxes[leaf].overlap_mask(&fixed_boxes[fixed_root]);
        if near == 0 {
            continue;
        }
        let voxel = leaf_voxel(moving, leaf);
        for lane in (0..L).filter(|&l| near >> l & 1 == 1) {
            let view = Lane { input, lane };
            let own = moving_boxes[leaf].lane(lane);
            scratch.stack.clear();
            scratch.stack.push(fixed_root);
            while let Some(node) = scratch.stack.pop() {
                if !own.overlaps(&fixed_boxes[node].lane(lane)) {
                    continue;
                }
                let other = match fixed.tree.nodes[node] {
                    TreeNode::Branch(c1, c2) => {
                        scratch.stack.push(c1);
                        scratch.stack.push(c2);
                        continue;
                    }
                    TreeNode::Leaf(_) => node,
                };
                let other_voxel = leaf_voxel(fixed, other);
                let (leaf_a, leaf_b) = if static_b {
                    (leaf as u32, other as u32)
                } else {
                    (other as u32, leaf as u32)
                };
                let moving_call = if static_b { 0 } else { 1 };
                for (main, reference, call) in [
                    (voxel, other_voxel, moving_call),
                    (other_voxel, voxel, 1 - moving_call),
                ] {
                    for slot in 0..4 {
                        if point_in_voxel(&view, main.points[slot], reference) {
                            scratch.hits[lane].push(Hit {
                                pair: rank,
                                leaf_a,
                                leaf_b,
                                call,
                                slot: slot as u8,
                            });
                        }
                    }
                }
            }
        }
    }
}

/// The order in which EvoGym's descent (`resolve_object_collisions` from the two roots)
/// meets two contacts of one lane: by object pair, then by the descent, which at each node
/// pair splits the node with the larger box (the first on ties) and visits its first
/// child's subtree before its second's, then by call and corner.
fn visit_order<const L: usize>(
    model: &Model,
    plan: &ContactPlan,
    boxes: &[Vec<LaneBox<L>>],
    lane: usize,
    h: &Hit,
    k: &Hit,
) -> Ordering {
    if h.pair != k.pair {
        return h.pair.cmp(&k.pair);
    }
    if (h.leaf_a, h.leaf_b) != (k.leaf_a, k.leaf_b) {
        let pair = &plan.pairs[h.pair as usize];
        let (tree_a, tree_b) = (&plan.trees[pair.a], &plan.trees[pair.b]);
        let (nodes_a, nodes_b) = (
            &model.objects[pair.a].tree.nodes,
            &model.objects[pair.b].tree.nodes,
        );
        let (ha, hb) = (
            &tree_a.paths[h.leaf_a as usize],
            &tree_b.paths[h.leaf_b as usize],
        );
        let (ka, kb) = (
            &tree_a.paths[k.leaf_a as usize],
            &tree_b.paths[k.leaf_b as usize],
        );
        let (mut da, mut db) = (0, 0);
        loop {
            // Both contacts sit under the same node pair (ha[da], hb[db]) here.
            let (na, nb) = (ha[da], hb[db]);
            let split_b = match (nodes_a[na], nodes_b[nb]) {
                (TreeNode::Leaf(_), TreeNode::Leaf(_)) => {
                    unreachable!("distinct leaf pairs part before both paths end")
                }
                (TreeNode::Leaf(_), TreeNode::Branch(..)) => true,
                (TreeNode::Branch(..), TreeNode::Leaf(_)) => false,
                (TreeNode::Branch(..), TreeNode::Branch(..)) => {
                    let area = |b: &LaneBox<L>| b.lane(lane).area();
                    area(&boxes[pair.a][na]) < area(&boxes[pair.b][nb])
                }
            };
            let (node, next_h, next_k, nodes) = if split_b {
                db += 1;
                (nb, hb[db], kb[db], nodes_b)
            } else {
                da += 1;
                (na, ha[da], ka[da], nodes_a)
            };
            if next_h != next_k {
                let TreeNode::Branch(first, _) = nodes[node] else {
                    unreachable!("only branches are split")
                };
                return if next_h == first {
                    Ordering::Less
                } else {
                    Ordering::Greater
                };
            }
        }
    }
    (h.call, h.slot).cmp(&(k.call, k.slot))
}

/// The self-collision test (docs/physics.md §7) in every lane: the lanes where some robot
/// has more overlapping non-adjacent leaf pairs than surface voxels (each unordered pair
/// counting twice). [`collide`] counts them while it searches, so call this after it, with
/// the same boxes; robots that cannot move are counted here.
#[inline(always)]
pub fn self_colliding<const L: usize>(
    model: &Model,
    plan: &ContactPlan,
    boxes: &[Vec<LaneBox<L>>],
    scratch: &ContactScratch,
) -> [bool; L] {
    let mut colliding: [bool; L] = lanes(|l| scratch.self_colliding >> l & 1 == 1);
    for (r, pairs) in &plan.uncounted_robots {
        let boxes = &boxes[*r];
        let mut count = [0u64; L];
        for &(a, b) in pairs {
            count_pair(
                &mut count,
                boxes[a as usize].overlap_mask(&boxes[b as usize]),
            );
        }
        let limit = model.objects[*r].surface_voxels.len() as u64;
        for l in 0..L {
            colliding[l] |= count[l] > limit;
        }
    }
    colliding
}

/// Counts the robot's non-adjacent overlapping leaf pairs (docs/physics.md §7). EvoGym
/// descends the tree, which reaches every ordered pair of overlapping leaves exactly once;
/// the count does not depend on the order, so a flat scan of the candidate pairs gives the
/// same number with less work.
pub fn count_self_collisions(object: &ObjectModel, boxes: &[BoundingBox]) -> usize {
    object
        .distant_leaf_pairs
        .iter()
        .filter(|&&(a, b)| boxes[a].overlaps(&boxes[b]))
        .count()
}

#[inline(always)]
fn cross(ax: f64, ay: f64, bx: f64, by: f64) -> f64 {
    ax * by - ay * bx
}

/// `Boxel::point_in_boxel`: two triangle tests with the boundary counted inside.
#[inline(always)]
fn point_in_voxel<const L: usize>(view: &Lane<'_, L>, p: usize, voxel: &Voxel) -> bool {
    let (px, py) = (view.x(p), view.y(p));
    let rel = |q: usize| (view.x(q) - px, view.y(q) - py);
    let [tl, tr, br, bl] = voxel.points;
    contains_origin([rel(tl), rel(tr), rel(br), rel(bl)])
}

/// The two triangle tests of `point_in_boxel` on corners relative to the point (TL, TR,
/// BR, BL): (TL, TR, BR) or (TL, BR, BL), boundary included. Both tests are always made
/// (they are pure), so that a loop over lanes vectorizes.
#[inline(always)]
fn contains_origin([tl, tr, br, bl]: [(f64, f64); 4]) -> bool {
    let a = cross(tl.0, tl.1, tr.0, tr.1);
    let b = cross(tr.0, tr.1, br.0, br.1);
    let c = cross(br.0, br.1, tl.0, tl.1);
    let d = cross(tl.0, tl.1, bl.0, bl.1);
    let e = cross(bl.0, bl.1, br.0, br.1);
    (c * a >= 0.0) & (c * b >= 0.0) | (c * d >= 0.0) & (c * e >= 0.0)
}

/// `get_intersecting(edge1, edge2)`: closed segment intersection, parallel edges excluded.
fn edges_intersect<const L: usize>(view: &Lane<'_, L>, edge1: usize, edge2: usize) -> bool {
    let m = view.input.model;
    let (a1, b1) = (m.edge_a[edge1], m.edge_b[edge1]);
    let (a2, b2) = (m.edge_a[edge2], m.edge_b[edge2]);
    let (d1x, d1y) = (view.x(b1) - view.x(a1), view.y(b1) - view.y(a1));
    let (d2x, d2y) = (view.x(b2) - view.x(a2), view.y(b2) - view.y(a2));
    let det = -d1x * d2y + d2x * d1y;
    if det.abs() < PARALLEL_DET {
        return false;
    }
    let dx = view.x(a2) - view.x(a1);
    let dy = view.y(a2) - view.y(a1);
    let t = (-d2y * dx + d2x * dy) / det;
    let s = (-d1y * dx + d1x * dy) / det;
    (0.0..=1.0).contains(&t) && (0.0..=1.0).contains(&s)
}

/// `dist_point_edge`: distance from point `p` to the line through edge `e`.
fn point_edge_distance<const L: usize>(view: &Lane<'_, L>, p: usize, e: usize) -> f64 {
    let m = view.input.model;
    let (a, b) = (m.edge_a[e], m.edge_b[e]);
    let (base_x, base_y) = (view.x(b) - view.x(a), view.y(b) - view.y(a));
    let length = (base_x * base_x + base_y * base_y).sqrt();
    if length < DEGENERATE_LENGTH {
        return 1000.0;
    }
    let (slant_x, slant_y) = (view.x(p) - view.x(a), view.y(p) - view.y(a));
    (base_x * slant_y - slant_x * base_y).abs() / length
}

/// Eigen's `normalized()`: divide by the norm unless it is zero.
#[inline]
fn normalized(vx: f64, vy: f64) -> (f64, f64) {
    let squared = vx * vx + vy * vy;
    if squared > 0.0 {
        let norm = squared.sqrt();
        (vx / norm, vy / norm)
    } else {
        (vx, vy)
    }
}

/// `resolve_point_boxel_collisions`: picks the nearest viable surface edge of `reference`
/// and applies penalty, normal damping and friction to `p` and that edge's endpoints.
#[inline(never)]
fn point_response<const L: usize>(
    view: &Lane<'_, L>,
    p: usize,
    slot: usize,
    main: &Voxel,
    reference: &Voxel,
    cx: &mut [Lanes<L>],
    cy: &mut [Lanes<L>],
) {
    let model = view.input.model;
    let l = view.lane;
    let candidates = match slot {
        corner::TL => [main.edges[side::TOP], main.edges[side::LEFT]],
        corner::TR => [main.edges[side::TOP], main.edges[side::RIGHT]],
        corner::BL => [main.edges[side::BOTTOM], main.edges[side::LEFT]],
        _ => [main.edges[side::BOTTOM], main.edges[side::RIGHT]],
    };
    let mut chosen: Option<(usize, f64)> = None;
    for &e in &reference.edges {
        if !model.on_surface[e] {
            continue;
        }
        if !candidates.iter().any(|&c| edges_intersect(view, c, e)) {
            continue;
        }
        let score = point_edge_distance(view, p, e);
        chosen = match chosen {
            Some((_, best)) if score < best => Some((e, score)),
            None => Some((e, score)),
            kept => kept,
        };
    }
    let Some((edge, depth)) = chosen else {
        return;
    };
    let (a, b) = (model.edge_a[edge], model.edge_b[edge]);
    let (nx, ny) = normalized(-(view.y(b) - view.y(a)), view.x(b) - view.x(a));
    let push = PENALTY_OFFSET + depth;
    let (fnx, fny) = (nx * PENALTY_K * push, ny * PENALTY_K * push);
    let (ux, uy) = normalized(nx, ny);
    let along = |q: usize| ux * view.vx(q) + uy * view.vy(q);
    let (dp, da, db) = (along(p), along(a), along(b));
    let (d1x, d1y) = (-ux * dp * NORMAL_DAMPING, -uy * dp * NORMAL_DAMPING);
    let (d2x, d2y) = (ux * da * NORMAL_DAMPING, uy * da * NORMAL_DAMPING);
    let (d3x, d3y) = (ux * db * NORMAL_DAMPING, uy * db * NORMAL_DAMPING);
    cx[p][l] += fnx + d1x;
    cy[p][l] += fny + d1y;
    cx[a][l] -= fnx / 2.0 + d2x / 2.0;
    cy[a][l] -= fny / 2.0 + d2y / 2.0;
    cx[b][l] -= fnx / 2.0 + d3x / 2.0;
    cy[b][l] -= fny / 2.0 + d3y / 2.0;

    let (mut tx, mut ty) = (-uy, ux);
    let mut tangential = tx * view.vx(p) + ty * view.vy(p);
    let normal_magnitude = (fnx * fnx + fny * fny).sqrt();
    if tangential < 0.0 {
        tangential *= -1.0;
        tx *= -1.0;
        ty *= -1.0;
    }
    let saturation = (tangential / (DYNAMIC_FRICTION * normal_magnitude)).tanh();
    let friction = |t: f64| -(FRICTION_GAIN * t) * DYNAMIC_FRICTION * normal_magnitude * saturation;
    let (ffx, ffy) = (friction(tx), friction(ty));
    cx[p][l] += ffx;
    cy[p][l] += ffy;
    cx[a][l] -= ffx / 2.0;
    cy[a][l] -= ffy / 2.0;
    cx[b][l] -= ffx / 2.0;
    cy[b][l] -= ffy / 2.0;
}

/// EvoGym's own descents, kept as the definition the fast passes are tested against.
pub mod reference {
    use super::*;

    /// `resolve_collisions` exactly as EvoGym runs it: both trees descended from the roots,
    /// each contact's forces added as it is met. One world; `boxes` from its positions.
    pub fn collide(
        input: &ContactInput<'_, 1>,
        boxes: &[Vec<BoundingBox>],
        cx: &mut [Lanes<1>],
        cy: &mut [Lanes<1>],
    ) {
        cx.fill([0.0]);
        cy.fill([0.0]);
        let objects = &input.model.objects;
        let view = Lane { input, lane: 0 };
        for i in 0..objects.len() {
            for j in i..objects.len() {
                if objects[i].is_static && objects[j].is_static {
                    continue;
                }
                let pair = Pair {
                    view: &view,
                    a: &objects[i],
                    b: &objects[j],
                    a_boxes: &boxes[i],
                    b_boxes: &boxes[j],
                };
                pair.traverse(objects[i].tree.root(), objects[j].tree.root(), cx, cy);
            }
        }
    }

    struct Pair<'a> {
        view: &'a Lane<'a, 1>,
        a: &'a ObjectModel,
        b: &'a ObjectModel,
        a_boxes: &'a [BoundingBox],
        b_boxes: &'a [BoundingBox],
    }

    impl Pair<'_> {
        /// `resolve_object_collisions`.
        fn traverse(&self, na: usize, nb: usize, cx: &mut [Lanes<1>], cy: &mut [Lanes<1>]) {
            let (box_a, box_b) = (&self.a_boxes[na], &self.b_boxes[nb]);
            if !box_a.overlaps(box_b) {
                return;
            }
            match (self.a.tree.nodes[na], self.b.tree.nodes[nb]) {
                (TreeNode::Leaf(va), TreeNode::Leaf(vb)) => {
                    let same_object = std::ptr::eq(self.a, self.b);
                    if same_object && va == vb {
                        return;
                    }
                    let (main, other) = (&self.a.voxels[va], &self.b.voxels[vb]);
                    for (main, other) in [(main, other), (other, main)] {
                        for slot in 0..4 {
                            let p = main.points[slot];
                            if same_object && other.points.contains(&p) {
                                continue;
                            }
                            if point_in_voxel(self.view, p, other) {
                                point_response(self.view, p, slot, main, other, cx, cy);
                            }
                        }
                    }
                }
                (TreeNode::Leaf(_), TreeNode::Branch(b1, b2)) => {
                    self.traverse(na, b1, cx, cy);
                    self.traverse(na, b2, cx, cy);
                }
                (TreeNode::Branch(a1, a2), TreeNode::Leaf(_)) => {
                    self.traverse(a1, nb, cx, cy);
                    self.traverse(a2, nb, cx, cy);
                }
                (TreeNode::Branch(a1, a2), TreeNode::Branch(b1, b2)) => {
                    if box_a.area() < box_b.area() {
                        self.traverse(na, b1, cx, cy);
                        self.traverse(na, b2, cx, cy);
                    } else {
                        self.traverse(a1, nb, cx, cy);
                        self.traverse(a2, nb, cx, cy);
                    }
                }
            }
        }
    }

    /// EvoGym's own `count_object_self_collisions`: the tree descent.
    pub fn count_self_collisions_by_tree(object: &ObjectModel, boxes: &[BoundingBox]) -> usize {
        fn count(object: &ObjectModel, boxes: &[BoundingBox], na: usize, nb: usize) -> usize {
            if !boxes[na].overlaps(&boxes[nb]) {
                return 0;
            }
            match (object.tree.nodes[na], object.tree.nodes[nb]) {
                (TreeNode::Leaf(va), TreeNode::Leaf(vb)) => {
                    let (ga, gb) = (object.voxels[va].grid_index, object.voxels[vb].grid_index);
                    if ga == gb {
                        return 0;
                    }
                    let w = object.width;
                    let dx = (ga % w) as i64 - (gb % w) as i64;
                    let dy = (ga / w) as i64 - (gb / w) as i64;
                    usize::from(dx.abs() > 1 || dy.abs() > 1)
                }
                (TreeNode::Leaf(_), TreeNode::Branch(b1, b2)) => {
                    count(object, boxes, na, b1) + count(object, boxes, na, b2)
                }
                (TreeNode::Branch(a1, a2), TreeNode::Leaf(_)) => {
                    count(object, boxes, a1, nb) + count(object, boxes, a2, nb)
                }
                (TreeNode::Branch(a1, a2), TreeNode::Branch(b1, b2)) => {
                    if boxes[na].area() < boxes[nb].area() {
                        count(object, boxes, na, b1) + count(object, boxes, na, b2)
                    } else {
                        count(object, boxes, a1, nb) + count(object, boxes, a2, nb)
                    }
                }
            }
        }
        let root = object.tree.root();
        count(object, boxes, root, root)
    }
}
