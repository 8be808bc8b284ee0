//! The engine's port of CPython's `random` (`task::python_random`) against numbers CPython
//! printed (3.10.13, 3.11.7 and 3.13.0 printed the same), and against the draws EvoGym 2.0.0's
//! recorded Catcher-v0 and BidirectionalWalker-v0 episodes were made with
//! (`tests/reference/<prefix>_bodies.json`: the package's offset and the goals after
//! `random.seed(python_random_seed)`, `gym.make` and `reset`).
//!
//! The CPython numbers: for each seed, `r = random.Random(seed)`, three `r.random()`, eight
//! `r.randrange(20, 50)`, four `r.randint(-6, 4)`, `r.getrandbits(40)`; then from a fresh
//! `random.Random(seed)`, two `randrange(0, 10**12)`.

use spikewalk_engine::task::python_random::{EmptyRange, PythonRandom};
use spikewalk_engine::task::{suite, Draws};

use crate::support::{read_json, reference};

/// (seed, random(), randrange(20, 50), randint(-6, 4), getrandbits(40), randrange(0, 10**12)).
type Printed = (i64, [f64; 3], [i64; 8], [i64; 4], u64, [i64; 2]);

const CPYTHON: [Printed; 6] = [
    (
        0,
        [0.8444218515250481, 0.7579544029403025, 0.420571580830845],
        [28, 36, 35, 32, 49, 45, 46, 29],
        [1, -1, 3, -3],
        152491468918,
        [424533559245, 978212965548],
    ),
    (
        1,
        [0.13436424411240122, 0.8474337369372327, 0.763774618976614],
        [28, 23, 35, 44, 34, 35, 40, 32],
        [-3, -5, 1, -6],
        918664801510,
        [623347347957, 884107995871],
    ),
    (
        7,
        [0.32383276483316237, 0.15084917392450192, 0.6509344730398537],
        [22, 46, 37, 23, 31, 38, 21, 49],
        [2, -3, -6, -5],
        461423994714,
        [434439589175, 54335349840],
    ),
    (
        42,
        [
            0.6394267984578837,
            0.025010755222666936,
            0.27502931836911926,
        ],
        [27, 24, 43, 23, 41, 43, 48, 37],
        [-5, 3, 0, -6],
        98912225902,
        [123005401501, 811856239313],
    ),
    (
        4294967301,
        [0.15727238718789782, 0.2824866316461999, 0.6044540318498407],
        [20, 31, 40, 25, 44, 49, 46, 41],
        [1, -1, -3, -1],
        741882701954,
        [533251424467, 976170847029],
    ),
    (
        -3,
        [0.23796462709189137, 0.5442292252959519, 0.36995516654807925],
        [39, 35, 40, 38, 22, 39, 20, 49],
        [1, -2, 2, -3],
        1091745227815,
        [649562111997, 144071367498],
    ),
];

#[test]
fn the_port_draws_the_numbers_cpython_draws_after_the_same_seed() {
    for (seed, randoms, ranges, ints, bits, big) in CPYTHON {
        let mut r = PythonRandom::new(seed);
        for expected in randoms {
            assert_eq!(
                r.random().to_bits(),
                expected.to_bits(),
                "seed {seed}: random()"
            );
        }
        for expected in ranges {
            assert_eq!(
                r.randrange(20, 50).unwrap(),
                expected,
                "seed {seed}: randrange"
            );
        }
        for expected in ints {
            assert_eq!(r.randint(-6, 4).unwrap(), expected, "seed {seed}: randint");
        }
        assert_eq!(r.getrandbits(40), bits, "seed {seed}: getrandbits(40)");
        let mut fresh = PythonRandom::new(seed);
        for expected in big {
            assert_eq!(
                fresh.randrange(0, 1_000_000_000_000).unwrap(),
                expected,
                "seed {seed}"
            );
        }
    }
}

#[test]
fn an_empty_range_is_refused() {
    let mut r = PythonRandom::new(1);
    assert_eq!(
        r.randrange(5, 5).unwrap_err(),
        EmptyRange { start: 5, stop: 5 }
    );
    assert_eq!(
        r.randrange(5, 5).unwrap_err().to_string(),
        "empty range for randrange(5, 5)"
    );
    assert!(r.randint(3, 2).is_err());
}

#[test]
fn seeded_as_evogyms_recorded_episodes_the_port_draws_their_package_place_and_goals() {
    for (name, prefix) in [
        ("Catcher-v0", "catcher_v0"),
        ("BidirectionalWalker-v0", "bidirectional_walker_v0"),
    ] {
        let env = suite::find(name).unwrap();
        let bodies = read_json(&reference(&format!("{prefix}_bodies.json")));
        for body in ["ubot", "sampled"] {
            let spec = &bodies["bodies"][body];
            let mut r = PythonRandom::new(spec["python_random_seed"].as_i64().unwrap());
            // gym.make draws once, reset again: the episode has the second draw.
            for make_then_reset in 0..2 {
                match env.draws.unwrap() {
                    Draws::AddedOffset(offset) => {
                        let x = r.randint(offset.x.0, offset.x.1).unwrap();
                        let y = r.randint(offset.y.0, offset.y.1).unwrap();
                        if make_then_reset == 1 {
                            let recorded = &spec["package_offset"];
                            assert_eq!(
                                [x, y],
                                [recorded[0].as_i64().unwrap(), recorded[1].as_i64().unwrap()],
                                "{name} {body}"
                            );
                        }
                    }
                    Draws::Goals(draw) => {
                        let goals = draw.goals(|low, high| r.randrange(low, high).unwrap());
                        if make_then_reset == 1 {
                            let recorded: Vec<i64> = spec["goals"]
                                .as_array()
                                .unwrap()
                                .iter()
                                .map(|g| g.as_i64().unwrap())
                                .collect();
                            assert_eq!(goals, recorded, "{name} {body}");
                        }
                    }
                }
            }
        }
    }
}
