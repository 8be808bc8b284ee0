//! What contact needs to know about a world, worked out once (docs/physics.md §6.1, §7):
//! which object pairs are searched and how, each leaf pair's corner tests, the paths down
//! the trees that EvoGym's visit order is decided on, and the robots whose self-collision
//! test the search cannot count.

use super::leaf_voxel;
use crate::world::bbtree::TreeNode;
use crate::world::build::{Model, ObjectModel};

/// What EvoGym's tree descent needs to know about one object's tree.
#[derive(Debug, Clone)]
pub(super) struct TreeIndex {
    /// Root node.
    pub(super) root: usize,
    /// For each leaf (= surface voxel slot), the nodes from the root down to it.
    pub(super) paths: Vec<Vec<usize>>,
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
pub(super) enum PairSearch {
    /// Both objects move: every leaf pair is checked (for an object against itself, each
    /// unordered pair of distinct leaves once). Pairs whose voxels share a point always
    /// overlap (both boxes hold that point), so their tests are listed flat.
    Moving {
        touching: Vec<LeafTest>,
        apart: Vec<LeafPair>,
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

/// A leaf pair of two moving objects whose voxels share no point. Its corner tests
/// ([`leaf_pair_tests`]) are worked out when its boxes overlap, which is rare: listing
/// them for every pair made the plan of a long robot take gigabytes.
#[derive(Debug, Clone, Copy)]
pub(super) struct LeafPair {
    pub(super) leaves: (u32, u32),
    /// The voxels are not 8-neighbours in the grid: the self-collision test counts the
    /// pair when its boxes overlap.
    pub(super) distant: bool,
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
                            if va.points.iter().any(|p| vb.points.contains(p)) {
                                leaf_pair_tests(
                                    (&objects[i], &objects[j]),
                                    (la, lb),
                                    i == j,
                                    &mut touching,
                                );
                            } else {
                                // In constant time: a search of the pair list here made
                                // setting up a long robot take minutes.
                                let distant =
                                    i == j && objects[i].leaves_distant(la as usize, lb as usize);
                                apart.push(LeafPair {
                                    leaves: (la, lb),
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
