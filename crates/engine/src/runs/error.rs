//! Why a run directory's files could not be created, read, written, locked or merged.

use std::io;
use std::path::{Path, PathBuf};

use crate::runs::genome_file::GenomeError;

/// Errors of the run directory: its files, its locks, resume's checks and `merge`.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// A file could not be read or written.
    #[error("{}: {}", path.display(), io_message(source))]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// Why.
        source: io::Error,
    },
    /// A run file is not what this version writes.
    #[error("{}: {what}", path.display())]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        what: String,
    },
    /// Another process holds the run directory's lock.
    #[error("{}: {message}", dir.display())]
    Locked {
        /// The run directory.
        dir: PathBuf,
        /// What this process wanted and who holds the lock.
        message: String,
    },
    /// A directory that cannot be used as asked.
    #[error("{what}")]
    Invalid {
        /// What is wrong.
        what: String,
    },
    /// A new run would overwrite an existing one.
    #[error("{} already holds {what}; continue it with --resume or choose another --out", dir.display())]
    AlreadyARun {
        /// The run directory.
        dir: PathBuf,
        /// What was found there.
        what: String,
    },
    /// `--resume` of a directory without a checkpoint.
    #[error("cannot resume {}: no checkpoint at {}", dir.display(), checkpoint.display())]
    NoCheckpoint {
        /// The run directory.
        dir: PathBuf,
        /// Where the checkpoint was expected.
        checkpoint: PathBuf,
    },
    /// `--resume` with a configuration other than the checkpoint's.
    #[error(
        "cannot resume {}: the requested config differs from the checkpoint's in {differences}",
        dir.display()
    )]
    ConfigMismatch {
        /// The run directory.
        dir: PathBuf,
        /// The differing keys, with both values.
        differences: String,
    },
    /// A genome file or published-layout CSV of the run is unusable.
    #[error(transparent)]
    Genome(#[from] GenomeError),
}

/// An I/O error as a message, saying "no space left" in those words for a full disk.
fn io_message(error: &io::Error) -> String {
    match error.kind() {
        io::ErrorKind::StorageFull => format!("no space left on the device ({error})"),
        _ => error.to_string(),
    }
}

impl RunError {
    /// An I/O error on `path`.
    pub fn io(path: &Path) -> impl FnOnce(io::Error) -> RunError + '_ {
        move |source| RunError::Io {
            path: path.to_path_buf(),
            source,
        }
    }

    /// `path` is not what this version writes: `what`.
    pub fn corrupt(path: &Path, what: impl Into<String>) -> RunError {
        RunError::Corrupt {
            path: path.to_path_buf(),
            what: what.into(),
        }
    }
}
