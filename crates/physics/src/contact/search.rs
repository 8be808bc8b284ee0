//! The lockstep contact search (docs/physics.md §6.1, §6.2): every leaf pair of two moving
//! objects checked in all lanes at once, corner tests gathered and judged in flat loops
//! that vectorize; a moving object against a static one by descending the static tree. It
//! finds contacts, in its own order; `order` puts them into EvoGym's.

use super::super::aligned::AlignedF64s;
use super::super::lanes;
use super::boxes::{lane_bits, mask, LaneBox};
use super::plan::{leaf_pair_tests, voxels_share_point, Apart, ContactPlan, LeafTest, PairSearch};
use super::self_collision::count_pair;
use super::{leaf_voxel, ContactInput, Lane};
use crate::world::bbtree::TreeNode;
use crate::world::build::{ObjectModel, Voxel};

/// One contact EvoGym's descent would meet: at the visit of leaf pair (`leaf_a` of the
/// pair's first object, `leaf_b` of its second), call `call` of `resolve_boxel_collisions`
/// (0: the first object's voxel is the main one, 1: the second's), corner `slot`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct Hit {
    pub(super) pair: u32,
    pub(super) leaf_a: u32,
    pub(super) leaf_b: u32,
    pub(super) call: u8,
    pub(super) slot: u8,
}

/// Reusable buffers of the contact search: what it finds is handed on as [`Found`], and
/// nothing in them carries over from one search to the next.
#[derive(Debug, Clone)]
pub struct ContactScratch {
    /// Each lane's contacts.
    hits: Vec<Vec<Hit>>,
    /// The descent of a static tree.
    stack: Vec<usize>,
    /// The descent of two moving trees: node pairs still to visit.
    node_pairs: Vec<NodePair>,
    batch: TestBatch,
    /// The corner tests of an overlapping leaf pair whose voxels share no point.
    pair_tests: Vec<LeafTest>,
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
            node_pairs: Vec::with_capacity(64),
            batch: TestBatch {
                rel: std::array::from_fn(|_| AlignedF64s::zeros(TEST_BATCH * lanes)),
                inside: vec![false; TEST_BATCH * lanes],
            },
            pair_tests: Vec::with_capacity(8),
        }
    }
}

/// What the search found: each lane's contacts (in the search's order, not yet EvoGym's),
/// borrowed from the scratch buffers, and the lanes where a moving robot collides with
/// itself.
pub(super) struct Found<'s> {
    /// Lane by lane, the contacts met.
    pub(super) hits: &'s mut [Vec<Hit>],
    /// Bit `l` set where the count of docs/physics.md §7 exceeds a moving robot's limit in
    /// lane `l`.
    pub(super) self_colliding: u64,
}

/// Finds every lane's contacts, object pair by object pair in EvoGym's loop order, and
/// counts the moving robots' self-collisions on the way.
#[inline(always)]
pub(super) fn find<'s, const L: usize>(
    input: &ContactInput<'_, L>,
    plan: &ContactPlan,
    boxes: &[Vec<LaneBox<L>>],
    scratch: &'s mut ContactScratch,
) -> Found<'s> {
    for hits in &mut scratch.hits {
        hits.clear();
    }
    let mut self_colliding = 0;
    let objects = &input.model.objects;
    for (rank, pair) in plan.pairs.iter().enumerate() {
        let rank = rank as u32;
        match &pair.search {
            PairSearch::Moving {
                touching,
                frozen_count,
                apart,
                self_collision_limit,
            } => {
                self_colliding |= find_moving(
                    input,
                    (&objects[pair.a], &objects[pair.b]),
                    (&boxes[pair.a], &boxes[pair.b]),
                    (&plan.trees[pair.a].frozen, &plan.trees[pair.b].frozen),
                    (touching, apart, *frozen_count),
                    (rank, pair.a == pair.b, *self_collision_limit),
                    scratch,
                )
            }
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
    Found {
        hits: &mut scratch.hits,
        self_colliding,
    }
}

/// A node pair of the descent of two moving trees: `a` of the first object's tree and `b`
/// of the second's, or, for an object against itself, the pairs of distinct leaves under
/// one node (`b == SUBTREE`).
#[derive(Debug, Clone, Copy)]
struct NodePair {
    a: u32,
    b: u32,
}

/// [`NodePair::b`] of the pairs of distinct leaves under one node.
const SUBTREE: u32 = u32::MAX;

/// Contacts between two moving objects (or one against itself) in lockstep across lanes.
/// Leaf pairs whose voxels share a point always overlap: their tests are judged flat. The
/// others are found by descending both trees from the roots, node pair by node pair,
/// leaving a pair as soon as its boxes are apart in every lane, or when both nodes are
/// frozen (the plan judged those pairs once); so the work grows with what is near and can
/// move, not with the product of the objects' sizes. The search's own order does not
/// matter: `order` sorts the contacts into EvoGym's, and the self-collision count is a sum.
/// For one object, the visit of the swapped leaf pair meets each contact again as the other
/// call. Returns the lanes where the pair is a robot against itself whose self-collision
/// count exceeds its limit (docs/physics.md §7).
#[inline(always)]
fn find_moving<const L: usize>(
    input: &ContactInput<'_, L>,
    objects: (&ObjectModel, &ObjectModel),
    (a_boxes, b_boxes): (&[LaneBox<L>], &[LaneBox<L>]),
    (frozen_a, frozen_b): (&[bool], &[bool]),
    (touching, apart, frozen_count): (&[LeafTest], &Apart, u64),
    (rank, same_object, self_collision_limit): (u32, bool, Option<u64>),
    scratch: &mut ContactScratch,
) -> u64 {
    let ContactScratch {
        hits,
        batch,
        pair_tests,
        ..
    } = scratch;
    let found = (rank, same_object);
    judge(input, touching, lane_bits::<L>(), found, batch, hits);
    // Overlapping pairs of distant leaves, each unordered pair counting twice
    // (docs/physics.md §7).
    let mut count = [frozen_count; L];
    let Apart::Listed(listed) = apart else {
        descend(
            input,
            objects,
            (a_boxes, b_boxes),
            (frozen_a, frozen_b),
            found,
            &mut count,
            scratch,
        );
        return over_limit(&count, self_collision_limit);
    };
    // Two objects whose whole boxes are apart in every lane have no leaf pair to check.
    let (root_a, root_b) = (objects.0.tree.root(), objects.1.tree.root());
    if !same_object && !a_boxes[root_a].overlaps_some(&b_boxes[root_b]) {
        return over_limit(&count, self_collision_limit);
    }
    for pair in listed {
        let (la, lb) = pair.leaves;
        let (a, b) = (&a_boxes[la as usize], &b_boxes[lb as usize]);
        if a.overlaps_some(b) {
            let overlap = a.overlap_mask(b);
            pair_tests.clear();
            leaf_pair_tests(objects, pair.leaves, same_object, pair_tests);
            judge(input, pair_tests, overlap, found, batch, hits);
            if pair.distant {
                count_pair(&mut count, overlap);
            }
        }
    }
    over_limit(&count, self_collision_limit)
}

/// The lanes where a self-collision count exceeds the limit, if there is one.
#[inline(always)]
fn over_limit<const L: usize>(count: &[u64; L], limit: Option<u64>) -> u64 {
    match limit {
        Some(limit) => {
            let over: [bool; L] = lanes(|l| count[l] > limit);
            mask(&over)
        }
        None => 0,
    }
}

/// The descent of [`Apart::Descent`]: from the roots, node pair by node pair, leaving a
/// pair as soon as its boxes are apart in every lane or both its nodes are frozen. At each
/// leaf pair whose voxels share no point, judges its tests in the lanes where the boxes
/// overlap and counts it if it is distant.
#[inline(always)]
fn descend<const L: usize>(
    input: &ContactInput<'_, L>,
    objects: (&ObjectModel, &ObjectModel),
    (a_boxes, b_boxes): (&[LaneBox<L>], &[LaneBox<L>]),
    (frozen_a, frozen_b): (&[bool], &[bool]),
    found: (u32, bool),
    count: &mut [u64; L],
    scratch: &mut ContactScratch,
) {
    let ContactScratch {
        hits,
        batch,
        pair_tests,
        node_pairs,
        ..
    } = scratch;
    let same_object = found.1;
    let (nodes_a, nodes_b) = (&objects.0.tree.nodes, &objects.1.tree.nodes);
    let (root_a, root_b) = (objects.0.tree.root() as u32, objects.1.tree.root() as u32);
    node_pairs.clear();
    node_pairs.push(if same_object {
        NodePair {
            a: root_a,
            b: SUBTREE,
        }
    } else {
        NodePair {
            a: root_a,
            b: root_b,
        }
    });
    while let Some(NodePair { a, b }) = node_pairs.pop() {
        if b == SUBTREE {
            if frozen_a[a as usize] {
                continue;
            }
            if let TreeNode::Branch(c1, c2) = nodes_a[a as usize] {
                let (c1, c2) = (c1 as u32, c2 as u32);
                node_pairs.push(NodePair { a: c1, b: SUBTREE });
                node_pairs.push(NodePair { a: c2, b: SUBTREE });
                node_pairs.push(NodePair { a: c1, b: c2 });
            }
            continue;
        }
        if frozen_a[a as usize] && frozen_b[b as usize] {
            continue;
        }
        let (box_a, box_b) = if same_object {
            (&a_boxes[a as usize], &a_boxes[b as usize])
        } else {
            (&a_boxes[a as usize], &b_boxes[b as usize])
        };
        if !box_a.overlaps_some(box_b) {
            continue;
        }
        let node_b = if same_object {
            nodes_a[b as usize]
        } else {
            nodes_b[b as usize]
        };
        match (nodes_a[a as usize], node_b) {
            (TreeNode::Branch(a1, a2), _) => {
                node_pairs.push(NodePair { a: a1 as u32, b });
                node_pairs.push(NodePair { a: a2 as u32, b });
            }
            (TreeNode::Leaf(_), TreeNode::Branch(b1, b2)) => {
                node_pairs.push(NodePair { a, b: b1 as u32 });
                node_pairs.push(NodePair { a, b: b2 as u32 });
            }
            (TreeNode::Leaf(_), TreeNode::Leaf(_)) => {
                // Leaf nodes come first in a tree, in leaf order: the node is the leaf.
                let leaves = if same_object {
                    (a.min(b), a.max(b))
                } else {
                    (a, b)
                };
                if same_object && voxels_share_point(objects.0, leaves.0, leaves.1) {
                    continue;
                }
                let overlap = box_a.overlap_mask(box_b);
                pair_tests.clear();
                leaf_pair_tests(objects, leaves, same_object, pair_tests);
                judge(input, pair_tests, overlap, found, batch, hits);
                if same_object && objects.0.leaves_distant(a as usize, b as usize) {
                    count_pair(count, overlap);
                }
            }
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

#[inline(always)]
fn cross(ax: f64, ay: f64, bx: f64, by: f64) -> f64 {
    ax * by - ay * bx
}

/// `Boxel::point_in_boxel`: two triangle tests with the boundary counted inside.
#[inline(always)]
pub(super) fn point_in_voxel<const L: usize>(view: &Lane<'_, L>, p: usize, voxel: &Voxel) -> bool {
    let (px, py) = (view.x(p), view.y(p));
    let rel = |q: usize| (view.x(q) - px, view.y(q) - py);
    let [tl, tr, br, bl] = voxel.points;
    contains_origin([rel(tl), rel(tr), rel(br), rel(bl)])
}

/// The two triangle tests of `point_in_boxel` on corners relative to the point (TL, TR,
/// BR, BL): (TL, TR, BR) or (TL, BR, BL), boundary included. Both tests are always made
/// (they are pure), so that a loop over lanes vectorizes.
#[inline(always)]
pub(super) fn contains_origin([tl, tr, br, bl]: [(f64, f64); 4]) -> bool {
    let a = cross(tl.0, tl.1, tr.0, tr.1);
    let b = cross(tr.0, tr.1, br.0, br.1);
    let c = cross(br.0, br.1, tl.0, tl.1);
    let d = cross(tl.0, tl.1, bl.0, bl.1);
    let e = cross(bl.0, bl.1, br.0, br.1);
    (c * a >= 0.0) & (c * b >= 0.0) | (c * d >= 0.0) & (c * e >= 0.0)
}
