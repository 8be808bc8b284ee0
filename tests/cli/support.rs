//! What the command-line tests share: the repository's folders and reference readers,
//! evolution helpers, and the refusal (`cli`), lesion, figure (`plot`) and recording
//! (`viz`) helpers, from `tests/common/`.

#![allow(dead_code)]

#[path = "../common/files.rs"]
pub mod files;
pub use files::*;
#[path = "../common/runs.rs"]
pub mod runs;
pub use runs::*;
#[path = "../common/cli.rs"]
pub mod cli;
#[path = "../common/lesion.rs"]
pub mod lesion;
#[path = "../common/plot.rs"]
pub mod plot;
#[path = "../common/viz.rs"]
pub mod viz;
