//! What the recording tests share: the repository's folders, the counting allocator
//! (`alloc`: this binary runs on it) and the recording helpers (`viz`), from
//! `tests/common/`.

#![allow(dead_code)]

#[path = "../common/files.rs"]
pub mod files;
pub use files::*;
#[path = "../common/alloc.rs"]
pub mod alloc;
#[path = "../common/viz.rs"]
pub mod viz;
