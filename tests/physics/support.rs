//! What the physics tests share: the repository's folders and reference readers
//! (`tests/common/files.rs`).

#![allow(dead_code)]

#[path = "../common/files.rs"]
pub mod files;
pub use files::*;
