//! The fast contact passes against EvoGym's own tree descents (`descent`), bit for bit:
//! forces, their order, and the self-collision count and verdict.

use std::path::{Path, PathBuf};

use super::plan::PairSearch;
use super::*;
use crate::world::bbtree::{BoundingBox, TreeNode};
use crate::world::json::parse_str;
use crate::world::{Model, Scene};

/// A file under `robots/`.
fn robot_file(name: &str) -> PathBuf {
    // The shipped robots load by these names from anywhere (`world::read_text`).
    Path::new("robots").join(name)
}

/// The paper's world: the 100-voxel platform with the Ubot at (3, 1).
fn ubot_scene() -> Scene {
    Scene::load(
        &robot_file("platform.json"),
        &robot_file("ubot.json"),
        (3, 1),
    )
    .expect("the shipped Ubot world loads")
}

/// A small deterministic generator (Knuth's MMIX LCG), as the integration tests use.
struct Lcg(u64);

impl Lcg {
    /// A uniform value in [0, 1).
    fn uniform(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Bit patterns, so that comparisons are exact (and NaN-safe).
fn bits(values: &[f64]) -> Vec<u64> {
    values.iter().map(|v| v.to_bits()).collect()
}

/// A world with a fixed floor loaded before a loose soft block (so the static object comes
/// first in some pairs and second in others), with the Ubot beside the block.
fn crowded_scene() -> Scene {
    let world = parse_str(
        r#"{"grid_width": 12, "grid_height": 4, "objects": {
            "a_floor": {"indices": [0,1,2,3,4,5,6,7,8,9,10,11], "types": [5,5,5,5,5,5,5,5,5,5,5,5],
              "neighbors": {"0":[1],"1":[0,2],"2":[1,3],"3":[2,4],"4":[3,5],"5":[4,6],
                "6":[5,7],"7":[6,8],"8":[7,9],"9":[8,10],"10":[9,11],"11":[10]}},
            "b_block": {"indices": [20, 21, 32, 33], "types": [2, 1, 2, 2],
              "neighbors": {"20":[21,32],"21":[20,33],"32":[20,33],"33":[21,32]}}}}"#,
        Path::new("crowded.json"),
    )
    .unwrap();
    let robot = crate::world::read_objects(&robot_file("ubot.json")).unwrap();
    Scene::assemble(
        Path::new("crowded.json"),
        world,
        &robot_file("ubot.json"),
        robot,
        (3, 1),
    )
    .unwrap()
}

/// A soft bridge whose two ends are fixed (one object that moves, with frozen leaves), a
/// pillar whose fixed column abuts the bridge's fixed end (two objects whose frozen voxels
/// touch), and the Ubot standing on the bridge.
fn bridge_scene() -> Scene {
    let world = parse_str(
        r#"{"grid_width":20,"grid_height":8,"objects":{"bridge":{"indices":[2,3,4,5,6,7,8,9,
        10,11,12,13,14,15,22,23,24,25,26,27,28,29,30,31,32,33,34,35],"types":[5,5,2,2,2,2,2,2,
        2,2,2,2,5,5,5,5,2,2,2,2,2,2,2,2,2,2,5,5],"neighbors":{"2":[3,22],"3":[2,4,23],
        "4":[3,5,24],"5":[4,6,25],"6":[5,7,26],"7":[6,8,27],"8":[7,9,28],"9":[8,10,29],
        "10":[9,11,30],"11":[10,12,31],"12":[11,13,32],"13":[12,14,33],"14":[13,15,34],
        "15":[14,35],"22":[23,2],"23":[22,24,3],"24":[23,25,4],"25":[24,26,5],"26":[25,27,6],
        "27":[26,28,7],"28":[27,29,8],"29":[28,30,9],"30":[29,31,10],"31":[30,32,11],
        "32":[31,33,12],"33":[32,34,13],"34":[33,35,14],"35":[34,15]}},
        "pillar":{"indices":[0,1,20,21],"types":[2,5,2,5],
        "neighbors":{"0":[1,20],"1":[0,21],"20":[21,0],"21":[20,1]}}}}"#,
        Path::new("bridge.json"),
    )
    .unwrap();
    let robot = crate::world::read_objects(&robot_file("ubot.json")).unwrap();
    Scene::assemble(
        Path::new("bridge.json"),
        world,
        &robot_file("ubot.json"),
        robot,
        (4, 2),
    )
    .unwrap()
}

/// How a trial moves the world's movable points: every coordinate by up to ±shake/2 and
/// every y by the same offset (down into the floor, or up clear of it).
struct Disturbance {
    shake: f64,
    offset: f64,
}

/// What the trials met: forces that are not zero, and lanes without and with a robot
/// colliding with itself.
struct Tally {
    contacts: usize,
    verdicts: [usize; 2],
}

/// Disturbs every movable point in `L` lanes (`disturb` chooses how, per trial), gives
/// them random velocities, then checks each lane's contact forces against EvoGym's tree
/// descent for that lane alone, and its self-collision verdict (docs/physics.md §7, counted
/// during the search) against EvoGym's count. The force arrays are reused from trial to
/// trial, as a simulation reuses them from substep to substep.
fn check_contacts_against_the_descent<const L: usize>(
    scene: &Scene,
    trials: usize,
    seed: u64,
    mut disturb: impl FnMut(&mut Lcg, usize) -> Disturbance,
) -> Tally {
    let model = Model::build(scene);
    let plan = ContactPlan::new(&model);
    check_plan_against_the_descent::<L>(&model, &plan, trials, seed, &mut disturb)
}

/// The check above for both ways of searching the leaf pairs of two moving objects
/// (`plan::Apart`): every pair listed, and every pair descended.
fn check_both_searches_against_the_descent<const L: usize>(
    scene: &Scene,
    trials: usize,
    seed: u64,
    mut disturb: impl FnMut(&mut Lcg, usize) -> Disturbance,
) -> [Tally; 2] {
    let model = Model::build(scene);
    [usize::MAX, 0].map(|listed| {
        let plan = ContactPlan::with_listed_pairs(&model, listed);
        check_plan_against_the_descent::<L>(&model, &plan, trials, seed, &mut disturb)
    })
}

fn check_plan_against_the_descent<const L: usize>(
    model: &Model,
    plan: &ContactPlan,
    trials: usize,
    seed: u64,
    disturb: &mut impl FnMut(&mut Lcg, usize) -> Disturbance,
) -> Tally {
    let mut scratch = ContactScratch::new(L);
    let mut forces = ContactForces::<L>::new(model.point_count());
    let mut rng = Lcg(seed);
    let robot = model.objects.iter().position(|o| o.is_robot).unwrap();
    let limit = model.objects[robot].surface_voxels.len();
    let mut tally = Tally {
        contacts: 0,
        verdicts: [0; 2],
    };
    let n = model.point_count();
    for trial in 0..trials {
        let Disturbance { shake, offset } = disturb(&mut rng, trial);
        // Fixed points stay where they are, as in a simulation.
        let mut x: Vec<[f64; L]> = model.initial_x.iter().map(|&v| [v; L]).collect();
        let mut y: Vec<[f64; L]> = model.initial_y.iter().map(|&v| [v; L]).collect();
        // Where the points were a substep ago: velocities of up to ±2 in each direction.
        let (mut last_x, mut last_y) = (x.clone(), y.clone());
        for object in model.objects.iter().filter(|o| !o.is_static) {
            for p in object.points.clone().filter(|&p| !model.fixed[p]) {
                for l in 0..L {
                    x[p][l] += (rng.uniform() - 0.5) * shake;
                    y[p][l] += (rng.uniform() - 0.5) * shake + offset;
                    last_x[p][l] = x[p][l] - (rng.uniform() - 0.5) * 4.0 * DT;
                    last_y[p][l] = y[p][l] - (rng.uniform() - 0.5) * 4.0 * DT;
                }
            }
        }
        let input = ContactInput {
            model,
            x: &x,
            y: &y,
            last_x: &last_x,
            last_y: &last_y,
        };
        let boxes = initial_boxes(model, &x, &y);
        let contacts = collide(&input, plan, &boxes, &mut scratch, &mut forces);
        let colliding = self_colliding(model, plan, &boxes, &contacts);
        for l in 0..L {
            let lane = |v: &[[f64; L]]| v.iter().map(|p| [p[l]]).collect::<Vec<[f64; 1]>>();
            let (lx, ly, last_lx, last_ly) = (lane(&x), lane(&y), lane(&last_x), lane(&last_y));
            let lone = ContactInput {
                model,
                x: &lx,
                y: &ly,
                last_x: &last_lx,
                last_y: &last_ly,
            };
            let plain: Vec<Vec<_>> = boxes
                .iter()
                .map(|nodes| nodes.iter().map(|b| b.lane(l)).collect())
                .collect();
            let (mut slow_x, mut slow_y) = (vec![[0.0]; n], vec![[0.0]; n]);
            descent::collide(&lone, &plain, &mut slow_x, &mut slow_y);
            let fast = |f: &[[f64; L]]| f.iter().map(|p| p[l].to_bits()).collect::<Vec<_>>();
            assert_eq!(
                fast(contacts.x),
                bits(slow_x.as_flattened()),
                "trial {trial} lane {l}: x forces"
            );
            assert_eq!(
                fast(contacts.y),
                bits(slow_y.as_flattened()),
                "trial {trial} lane {l}: y forces"
            );
            tally.contacts += slow_x.iter().filter(|f| f[0] != 0.0).count();
            let count = count_self_collisions(&model.objects[robot], &plain[robot]);
            assert_eq!(
                colliding[l],
                count > limit,
                "trial {trial} lane {l}: {count} distant overlaps"
            );
            tally.verdicts[usize::from(colliding[l])] += 1;
        }
    }
    tally
}

/// Shaken by ±0.005 to ±0.025 and sunk by up to 0.06 into the floor.
fn shaken(rng: &mut Lcg, _trial: usize) -> Disturbance {
    Disturbance {
        shake: 0.01 + 0.04 * rng.uniform(),
        offset: -0.06 * rng.uniform(),
    }
}

#[test]
fn contact_forces_match_evogyms_tree_descent_bit_for_bit_on_the_ubot_world() {
    let touched = check_contacts_against_the_descent::<1>(&ubot_scene(), 400, 11, shaken).contacts;
    assert!(
        touched > 2000,
        "the trials produce many contacts ({touched})"
    );
}

#[test]
fn contact_forces_match_evogyms_tree_descent_with_a_loose_block_and_a_floor() {
    let scene = crowded_scene();
    let model = Model::build(&scene);
    let names: Vec<&str> = model.objects.iter().map(|o| o.name.as_str()).collect();
    assert_eq!(names, ["robot", "a_floor", "b_block"], "load order");
    assert!(model.objects[1].is_static && !model.objects[2].is_static);
    for tally in check_both_searches_against_the_descent::<1>(&scene, 400, 12, shaken) {
        assert!(
            tally.contacts > 2000,
            "the trials produce many contacts ({})",
            tally.contacts
        );
    }
}

/// Objects that move but hold fixed voxels: the search skips pairs of frozen leaves and
/// judges once, in the plan, the tests between them that hold (here between the pillar's
/// and the bridge's fixed voxels, which touch); the forces must still be the descent's,
/// listed or descended, in one lane and in eight.
#[test]
fn contact_forces_match_evogyms_tree_descent_on_a_bridge_with_fixed_ends() {
    let scene = bridge_scene();
    let model = Model::build(&scene);
    let plan = ContactPlan::new(&model);
    for name in ["bridge", "pillar"] {
        let object = model.object_index(name).unwrap();
        assert!(!model.objects[object].is_static, "{name} can move");
        let frozen = &plan.trees[object].frozen;
        assert!(frozen.contains(&true) && frozen.contains(&false), "{name}");
    }
    let constant_hits: usize = plan
        .pairs
        .iter()
        .filter(|pair| pair.a != pair.b)
        .map(|pair| match &pair.search {
            PairSearch::Moving { touching, .. } => touching.len(),
            _ => 0,
        })
        .sum();
    assert!(constant_hits > 0, "the touching fixed voxels' tests hold");
    for tally in check_both_searches_against_the_descent::<1>(&scene, 300, 13, shaken) {
        assert!(
            tally.contacts > 2000,
            "the trials produce many contacts ({})",
            tally.contacts
        );
    }
    let crumpled = |_: &mut Lcg, trial: usize| Disturbance {
        shake: 0.12 + 0.2 * (trial % 5) as f64 / 4.0,
        offset: -0.05,
    };
    for tally in check_both_searches_against_the_descent::<8>(&scene, 60, 14, crumpled) {
        assert!(tally.contacts > 2000, "crumpled: {}", tally.contacts);
    }
}

/// Eight lanes of the Ubot lifted clear of the platform and crumpled (every point moved by
/// up to ±0.06 to ±0.16, more than half a voxel), so that neighbouring voxels fold into
/// each other: every force is a self-contact, most of them between voxels that share a
/// corner or a side. Each lane's forces must be the descent's for that lane alone, and its
/// self-collision verdict (docs/physics.md §7), counted during the search, EvoGym's
/// count's.
#[test]
fn self_contacts_of_crumpled_lanes_match_evogyms_tree_descent_bit_for_bit() {
    check_crumpled_lanes(&ubot_scene(), 23);
}

/// As above for a 3 × 3 robot whose centre voxel is joined to its left neighbour only: it
/// shares no point with the voxels above, below and beside it, which are nevertheless its
/// 8-neighbours, so the self-collision test must not count those pairs.
#[test]
fn self_collision_skips_neighbours_that_share_no_point() {
    let world = crate::world::read_objects(&robot_file("platform.json")).unwrap();
    let robot = parse_str(
        r#"{"grid_width": 3, "grid_height": 3, "objects": {"ring": {
            "indices": [0, 1, 2, 3, 4, 5, 6, 7, 8], "types": [3, 2, 3, 4, 2, 4, 3, 1, 3],
            "neighbors": {"0":[1,3],"1":[0,2],"2":[1,5],"3":[0,6,4],"4":[3],"5":[2,8],
              "6":[3,7],"7":[6,8],"8":[7,5]}}}}"#,
        Path::new("ring.json"),
    )
    .unwrap();
    let scene = Scene::assemble(
        &robot_file("platform.json"),
        world,
        Path::new("ring.json"),
        robot,
        (3, 1),
    )
    .unwrap();
    check_crumpled_lanes(&scene, 29);
}

/// Eight lanes lifted clear of the platform and crumpled, each fifth of the trials more.
fn check_crumpled_lanes(scene: &Scene, seed: u64) {
    let crumpled = |_: &mut Lcg, trial: usize| Disturbance {
        shake: 0.12 + 0.2 * (trial % 5) as f64 / 4.0,
        offset: 1.0,
    };
    for tally in check_both_searches_against_the_descent::<8>(scene, 100, seed, crumpled) {
        assert!(
            tally.contacts > 2000,
            "the crumpled lanes touch themselves ({})",
            tally.contacts
        );
        assert!(
            tally.verdicts[0] > 50 && tally.verdicts[1] > 50,
            "lanes without and with self-collision: {:?}",
            tally.verdicts
        );
    }
}

#[test]
fn flat_self_collision_count_equals_evogyms_tree_descent() {
    let model = Model::build(&ubot_scene());
    let object = &model.objects[model.object_index(crate::world::ROBOT_NAME).unwrap()];
    // Random leaf boxes (a small LCG keeps the test free of dependencies), parents as the
    // union of their children, as every substep computes them.
    let mut rng = Lcg(0x2545_f491_4f6c_dd1d);
    let mut uniform = move || rng.uniform();
    let mut seen_positive = 0;
    for _ in 0..2000 {
        let spread = 0.2 + uniform();
        let mut boxes = Vec::with_capacity(object.tree.nodes.len());
        for node in &object.tree.nodes {
            let b = match *node {
                TreeNode::Leaf(_) => {
                    let (x, y) = (uniform() * spread, uniform() * spread);
                    BoundingBox {
                        min_x: x,
                        min_y: y,
                        max_x: x + 0.1,
                        max_y: y + 0.1,
                    }
                }
                TreeNode::Branch(a, b) => BoundingBox::union(&boxes[a], &boxes[b]),
            };
            boxes.push(b);
        }
        let fast = count_self_collisions(object, &boxes);
        assert_eq!(fast, descent::count_self_collisions_by_tree(object, &boxes));
        seen_positive += usize::from(fast > 0);
    }
    assert!(
        seen_positive > 100,
        "the random boxes exercise overlapping distant voxels"
    );
}
