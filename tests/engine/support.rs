//! What the engine tests share: the repository's folders and reference readers, evolution
//! helpers, the counting allocator (`alloc`: this binary runs on it; it counts each
//! thread's allocations on its own), and the control and lesion tests' helpers, all from
//! `tests/common/`.

#![allow(dead_code)]

#[path = "../common/files.rs"]
pub mod files;
pub use files::*;
#[path = "../common/runs.rs"]
pub mod runs;
pub use runs::*;
#[path = "../common/alloc.rs"]
pub mod alloc;
#[path = "../common/control.rs"]
pub mod control;
#[path = "../common/lesion.rs"]
pub mod lesion;

use spikewalk_engine::optim::Optimizer;

/// Asks a whole population, evaluates it with `f`, tells it, and returns the told pairs.
pub fn generation(opt: &mut dyn Optimizer, f: impl Fn(&[f64]) -> f64) -> Vec<(Vec<f64>, f64)> {
    let told: Vec<(Vec<f64>, f64)> = opt
        .ask_population()
        .into_iter()
        .map(|x| {
            let fx = f(&x);
            (x, fx)
        })
        .collect();
    opt.tell(&told)
        .expect("a full population is always accepted");
    told
}
