//! Files replaced atomically: written to a temporary file in the same directory, synced,
//! renamed over the old one, and the directory synced. A crash, a kill or a full disk
//! leaves the old file or the new one, never a part of either. Every file spikewalk keeps
//! (run files, genome files, study, lesion and figure outputs) is written this way.

use std::fs::File;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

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

/// A file that a streaming writer (the Rerun SDK's file sink) writes under a temporary name
/// beside its own, moved to its name only once complete: a writer that fails, or a process
/// that is killed, leaves no file that looks complete under the name the user asked for.
#[derive(Debug)]
pub struct PartialFile {
    partial: PathBuf,
    target: PathBuf,
}

impl PartialFile {
    /// The partial file for `target`: `.STEM.partial-PID.EXT` in the same directory. Refused
    /// at once when `target` is a directory, rather than when the work is done.
    pub fn new(target: &Path) -> Result<Self, RunError> {
        if target.is_dir() {
            return Err(RunError::io(target)(io::Error::new(
                io::ErrorKind::IsADirectory,
                "is a directory, not a file",
            )));
        }
        let dir = parent_dir(target);
        if !dir.is_dir() {
            return Err(RunError::io(target)(io::Error::new(
                io::ErrorKind::NotFound,
                format!("its directory {} does not exist", dir.display()),
            )));
        }
        let name = target.file_name().ok_or_else(|| RunError::Invalid {
            what: format!("{} names no file", target.display()),
        })?;
        // `.NAME.partial-PID.EXT`: hidden, one per process, and with the extension kept so
        // that what a killed process leaves can still be opened (Rerun reads a recording
        // without its footer up to where it stops).
        let target_path = Path::new(name);
        let mut partial_name = std::ffi::OsString::from(".");
        partial_name.push(target_path.file_stem().unwrap_or(name));
        partial_name.push(format!(".partial-{}", std::process::id()));
        if let Some(extension) = target_path.extension() {
            partial_name.push(".");
            partial_name.push(extension);
        }
        Ok(Self {
            partial: parent_dir(target).join(partial_name),
            target: target.to_path_buf(),
        })
    }

    /// Where the writer writes.
    pub fn path(&self) -> &Path {
        &self.partial
    }

    /// The name the file gets once complete.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// The writer has closed the file: it is synced and renamed to its name.
    pub fn commit(self) -> Result<(), RunError> {
        File::open(&self.partial)
            .and_then(|file| file.sync_all())
            .map_err(RunError::io(&self.target))?;
        std::fs::rename(&self.partial, &self.target).map_err(RunError::io(&self.target))?;
        sync_parent(&self.target)
    }

    /// The writer failed, saying `reported`: the partial file is removed, and the cause is
    /// returned, with what the disk says now when the writer's own report does not name it
    /// (a full disk, typically).
    pub fn abandon(self, reported: &str) -> String {
        let cause = match write_probe(parent_dir(&self.target)) {
            Ok(()) => reported.to_owned(),
            Err(error) => format!("{error} ({reported})"),
        };
        let _ = std::fs::remove_file(&self.partial);
        cause
    }
}

/// Whether a small file can be written and synced in `dir` now: the OS's error if not
/// (`No space left on device`, a read-only file system, a lost permission).
pub fn write_probe(dir: &Path) -> io::Result<()> {
    let path = dir.join(format!(".spikewalk-probe-{}", std::process::id()));
    let written = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&path)
        .and_then(|mut file| {
            file.write_all(&[0; 4096])?;
            file.sync_all()
        });
    let _ = std::fs::remove_file(&path);
    written
}
