//! Files replaced atomically: written to a temporary file in the same directory, synced,
//! renamed over the old one, and the directory synced. A crash, a kill or a full disk
//! leaves the old file or the new one, never a part of either. Every file spikewalk keeps
//! (run files, genome files, study, lesion and figure outputs) is written this way.

use std::fs::File;
use std::io::{self, Write};
use std::path::Path;

use super::error::RunError;

/// Replaces `path` by `contents` atomically: a temporary file in the same directory is
/// written and synced, then renamed over `path`, and the directory entry is synced.
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<(), RunError> {
    write_atomic_with(path, |file| file.write_all(contents))
}

/// Replaces `path` atomically by what `write` writes (a CSV writer, an image encoder): as
/// [`write_atomic`], through a buffered writer. An error of `write` leaves `path` as it was.
pub fn write_atomic_with(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> Result<(), RunError> {
    let dir = parent_dir(path);
    let mut builder = tempfile::Builder::new();
    builder.prefix(".spikewalk-").suffix(".tmp");
    // Run files are as readable as any file the user creates (tempfile's default is 0600).
    #[cfg(unix)]
    builder.permissions(std::os::unix::fs::PermissionsExt::from_mode(0o666));
    let file = builder.tempfile_in(dir).map_err(RunError::io(dir))?;
    let mut writer = io::BufWriter::new(file);
    // Errors name the file the user asked for, not the temporary one.
    write(&mut writer).map_err(RunError::io(path))?;
    let file = writer
        .into_inner()
        .map_err(|error| RunError::io(path)(error.into_error()))?;
    file.as_file().sync_all().map_err(RunError::io(path))?;
    file.persist(path)
        .map_err(|error| RunError::io(path)(error.error))?;
    sync_parent(path)
}

/// The directory holding `path` (`.` for a bare file name).
fn parent_dir(path: &Path) -> &Path {
    match path.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent,
        _ => Path::new("."),
    }
}

/// Syncs the directory holding `path`, so a rename or a new file survives a power loss.
fn sync_parent(path: &Path) -> Result<(), RunError> {
    #[cfg(unix)]
    {
        let parent = parent_dir(path);
        File::open(parent)
            .and_then(|dir| dir.sync_all())
            .map_err(RunError::io(parent))?;
    }
    #[cfg(not(unix))]
    let _ = path;
    Ok(())
}
