//! What contact needs to know about a world, worked out once (docs/physics.md §6.1, §7):
//! which object pairs are searched and how, each leaf pair's corner tests, the paths down
//! the trees that EvoGym's visit order is decided on, and the robots whose self-collision
//! test the search cannot count.

use super::leaf_voxel;
use super::search::contains_origin;
use crate::world::bbtree::{BoundingBox, TreeNode};
use crate::world::build::{Model, ObjectModel};

/// What EvoGym's tree descent needs to know about one object's tree.
#[derive(Debug, Clone)]
pub(super) struct TreeIndex {
    /// Root node.
    pub(super) root: usize,
    /// For each leaf (= surface voxel slot), the nodes from the root down to it.
    pub(super) paths: Vec<Vec<usize>>,
    /// For each node, whether every point of every voxel under it is fixed: such a node's
    /// boxes never change, and neither do the corner tests between two of them.
    pub(super) frozen: Vec<bool>,
}

impl TreeIndex {
    fn of(object: &ObjectModel, fixed: &[bool]) -> Self {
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
        // Children come before their parents.
        let mut frozen = vec![false; nodes.len()];
        for (n, node) in nodes.iter().enumerate() {
            frozen[n] = match *node {
                TreeNode::Leaf(v) => object.voxels[v].points.iter().all(|&p| fixed[p]),
                TreeNode::Branch(a, b) => frozen[a] && frozen[b],
            };
        }
        TreeIndex {
            root: object.tree.root(),
            paths,
            frozen,
        }
    }
}

/// How the contacts of one pair of objects are found.
#[derive(Debug, Clone)]
pub(super) enum PairSearch {
    /// Both objects move. Leaf pairs whose voxels share a point always overlap (both
    /// boxes hold that point), so their tests are listed flat; the other leaf pairs are
    /// checked as [`Apart`] says (for an object against itself, each unordered pair of
    /// distinct leaves once). Pairs of two frozen leaves ([`TreeIndex::frozen`]) give the
    /// same answers at every substep: they are judged here, once, and never searched.
    Moving {
        /// The tests of touching leaf pairs with a leaf that can move, and the tests of
        /// frozen leaf pairs that hold (with their boxes overlapping, in every lane).
        touching: Vec<LeafTest>,
        /// Twice the overlapping distant pairs of frozen leaves, for the self-collision
        /// count (docs/physics.md §7).
        frozen_count: u64,
        /// How the leaf pairs whose voxels share no point are checked.
        apart: Apart,
        /// For a robot against itself, the self-collision test's limit
        /// (docs/physics.md §7): the search also counts the overlapping distant pairs,
        /// which it meets on the descent.
        self_collision_limit: Option<u64>,
    },
    /// `a` moves and `b` never does: each of `a`'s leaves queries `b`'s tree.
    StaticB,
    /// `a` never moves and `b` does.
    StaticA,
}

/// How the leaf pairs of two moving objects whose voxels share no point (and that are
/// not both frozen) are checked for overlapping boxes.
#[derive(Debug, Clone)]
pub(super) enum Apart {
    /// Few pairs: each is checked, in one flat loop, which beats a descent on a small
    /// robot (whose node boxes mostly overlap one another).
    Listed(Vec<LeafPair>),
    /// Many: a descent of both trees from the roots reaches only the node pairs whose
    /// boxes overlap, so its work grows with what is near, not with the pair count.
    Descent,
}

/// Pair counts up to which [`Apart::Listed`] is chosen.
const LISTED_PAIRS: usize = 1024;

/// A leaf pair of two moving objects whose voxels share no point, checked flat.
#[derive(Debug, Clone, Copy)]
pub(super) struct LeafPair {
    pub(super) leaves: (u32, u32),
    /// The voxels are not 8-neighbours in the grid: the self-collision test counts the
    /// pair when its boxes overlap.
    pub(super) distant: bool,
}

/// [`Apart`] for moving objects `i` and `j` (`i ≤ j`).
fn apart_pairs(model: &Model, trees: &[TreeIndex], (i, j): (usize, usize), listed: usize) -> Apart {
    let (a, b) = (&model.objects[i], &model.objects[j]);
    let (na, nb) = (a.surface_voxels.len(), b.surface_voxels.len());
    let candidates = if i == j {
        na * na.saturating_sub(1) / 2
    } else {
        na * nb
    };
    if candidates > listed {
        return Apart::Descent;
    }
    let (na, nb) = (na as u32, nb as u32);
    let pairs = (0..na)
        .flat_map(|la| (0..nb).map(move |lb| (la, lb)))
        .filter(|&(la, lb)| i != j || la < lb)
        .filter(|&(la, lb)| !(trees[i].frozen[la as usize] && trees[j].frozen[lb as usize]))
        .filter(|&(la, lb)| i != j || !voxels_share_point(a, la, lb))
        .map(|(la, lb)| LeafPair {
            leaves: (la, lb),
            distant: i == j && a.leaves_distant(la as usize, lb as usize),
        })
        .collect();
    Apart::Listed(pairs)
}

/// The flat tests of moving objects `i` and `j` (`i ≤ j`): every test of a touching leaf
/// pair (only an object against itself has them: points of two objects are never shared)
/// with a leaf that can move, and the tests of frozen leaf pairs that hold at the initial
/// positions, where fixed points stay; with twice the frozen distant pairs whose boxes
/// overlap.
fn moving_pair_tests(
    model: &Model,
    trees: &[TreeIndex],
    i: usize,
    j: usize,
) -> (Vec<LeafTest>, u64) {
    let (a, b) = (&model.objects[i], &model.objects[j]);
    let mut touching = Vec::new();
    if i == j {
        let n = a.surface_voxels.len() as u32;
        for la in 0..n {
            for lb in la + 1..n {
                let frozen = trees[i].frozen[la as usize] && trees[i].frozen[lb as usize];
                if !frozen && voxels_share_point(a, la, lb) {
                    leaf_pair_tests((a, a), (la, lb), true, &mut touching);
                }
            }
        }
    }
    let frozen_leaves = |o: usize| -> Vec<u32> {
        let leaves = model.objects[o].surface_voxels.len();
        (0..leaves as u32)
            .filter(|&l| trees[o].frozen[l as usize])
            .collect()
    };
    let (frozen_a, frozen_b) = (frozen_leaves(i), frozen_leaves(j));
    let initial_box = |object: &ObjectModel, leaf: u32| {
        let points = &leaf_voxel(object, leaf as usize).points;
        BoundingBox::of_points(points, &model.initial_x, &model.initial_y)
    };
    let mut frozen_count = 0;
    let mut tests = Vec::new();
    for &la in &frozen_a {
        for &lb in frozen_b.iter().filter(|&&lb| i != j || la < lb) {
            let shares = i == j && voxels_share_point(a, la, lb);
            if !shares && !initial_box(a, la).overlaps(&initial_box(b, lb)) {
                continue;
            }
            if !shares && i == j && a.leaves_distant(la as usize, lb as usize) {
                frozen_count += 2;
            }
            tests.clear();
            leaf_pair_tests((a, b), (la, lb), i == j, &mut tests);
            touching.extend(tests.iter().filter(|t| holds_initially(model, t)));
        }
    }
    (touching, frozen_count)
}

/// Whether a corner test holds at the model's initial positions.
fn holds_initially(model: &Model, test: &LeafTest) -> bool {
    let (x, y) = (&model.initial_x, &model.initial_y);
    let rel = |q: usize| (x[q] - x[test.point], y[q] - y[test.point]);
    contains_origin(test.corners.map(rel))
}

/// Whether leaves `la` and `lb` of one object have voxels that share a point (points of
/// two objects are never shared).
pub(super) fn voxels_share_point(object: &ObjectModel, la: u32, lb: u32) -> bool {
    let va = leaf_voxel(object, la as usize);
    let vb = leaf_voxel(object, lb as usize);
    va.points.iter().any(|p| vb.points.contains(p))
}

/// The corner tests of the visit of leaf pair `(la, lb)` of objects `a` and `b`, in the
/// visit's order, into `out`: each voxel's points against the other's corners, without
/// the points the two voxels share when they are of one object.
pub(super) fn leaf_pair_tests(
    (a, b): (&ObjectModel, &ObjectModel),
    (la, lb): (u32, u32),
    same_object: bool,
    out: &mut Vec<LeafTest>,
) {
    let va = leaf_voxel(a, la as usize);
    let vb = leaf_voxel(b, lb as usize);
    for (call, main, reference) in [(0, va, vb), (1, vb, va)] {
        for (slot, &p) in main.points.iter().enumerate() {
            if same_object && reference.points.contains(&p) {
                continue;
            }
            out.push(LeafTest {
                leaves: (la, lb),
                call,
                slot: slot as u8,
                point: p,
                corners: reference.points,
            });
        }
    }
}

/// One corner test of a leaf pair's visit: `point` of call `call`'s main voxel, corner
/// `slot`, against the reference voxel's `corners` (TL, TR, BR, BL).
#[derive(Debug, Clone, Copy)]
pub(super) struct LeafTest {
    pub(super) leaves: (u32, u32),
    pub(super) call: u8,
    pub(super) slot: u8,
    pub(super) point: usize,
    pub(super) corners: [usize; 4],
}

/// One pair of objects in EvoGym's loop order (`i ≤ j`).
#[derive(Debug, Clone)]
pub(super) struct ObjectPairPlan {
    pub(super) a: usize,
    pub(super) b: usize,
    pub(super) search: PairSearch,
}

/// Everything about contact that follows from the world alone, computed once.
#[derive(Debug, Clone)]
pub struct ContactPlan {
    pub(super) trees: Vec<TreeIndex>,
    pub(super) pairs: Vec<ObjectPairPlan>,
    /// Points of the objects that can move, as ranges: the forces the search resets.
    pub(super) moving_points: Vec<std::ops::Range<usize>>,
    /// Whether each point belongs to an object that cannot move.
    pub(super) static_point: Vec<bool>,
    /// Robots (object index) whose self-collision test the contact search does not make
    /// (robots that cannot move), with their distant leaf pairs, each unordered pair once.
    pub(super) uncounted_robots: Vec<(usize, Vec<(u32, u32)>)>,
}

impl ContactPlan {
    /// The plan for `model`.
    pub fn new(model: &Model) -> Self {
        Self::with_listed_pairs(model, LISTED_PAIRS)
    }

    /// The plan for `model`, with [`Apart::Listed`] for pairs of objects with up to
    /// `listed` candidate leaf pairs (the tests check both ways against EvoGym's descent).
    pub(super) fn with_listed_pairs(model: &Model, listed: usize) -> Self {
        let objects = &model.objects;
        let trees: Vec<TreeIndex> = objects
            .iter()
            .map(|o| TreeIndex::of(o, &model.fixed))
            .collect();
        let mut pairs = Vec::new();
        for i in 0..objects.len() {
            for j in i..objects.len() {
                let search = match (objects[i].is_static, objects[j].is_static) {
                    // Forces between two objects that can never move land on fixed points.
                    (true, true) => continue,
                    (false, true) => PairSearch::StaticB,
                    (true, false) => PairSearch::StaticA,
                    (false, false) => {
                        let (touching, frozen_count) = moving_pair_tests(model, &trees, i, j);
                        let apart = apart_pairs(model, &trees, (i, j), listed);
                        let self_collision_limit = (i == j && objects[i].is_robot)
                            .then(|| objects[i].surface_voxels.len() as u64);
                        PairSearch::Moving {
                            touching,
                            frozen_count,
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
