//! Run-directory locks: every process that writes a run directory holds an OS file lock
//! (`flock`) for its whole life, so two processes can never write one run at once (an
//! overlapping requeue of a job, a second `--resume` typed by hand). The operating system
//! drops the lock when the process ends, however it ends, so a lock cannot go stale.
//!
//! - A process running all populations (`evolve`, `evolve --resume`) holds `DIR/.lock`
//!   exclusively.
//! - A one-population task (`--population-index I`) holds `DIR/.lock` shared, so that the
//!   tasks of one job array can run side by side, and `DIR/population_I/.lock` exclusively.
//! - `merge` holds `DIR/.lock` exclusively, so it never reads files a task is writing.
//!
//! A holder writes who it is (pid, host, start time, command) into the lock file it holds
//! exclusively, so that a refused process can name it; the file is emptied when the lock is
//! released, so finished run directories hold the same bytes whoever wrote them.

use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};
use std::time::SystemTime;

use serde::{Deserialize, Serialize};

use super::error::RunError;
use super::layout::task_dir_name;
use super::time::utc_timestamp;

/// The lock file's name, in the run directory and in each task directory.
pub const LOCK_FILE: &str = ".lock";

/// What a process locks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LockScope {
    /// A process running every population of the run.
    WholeRun,
    /// A `--population-index` task running one population.
    Task(usize),
    /// `merge`, rebuilding the run-level files from the tasks'.
    Merge,
    /// `study`, writing a study directory (each seed's run takes its own lock).
    Study,
}

/// Who holds a lock, as written into the lock file.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct LockHolder {
    /// Process id.
    pub pid: u32,
    /// Host name.
    pub host: String,
    /// When the process took the lock (UTC).
    pub started: String,
    /// What it does (`evolve`, `evolve --population-index 3`, `merge`).
    pub command: String,
}

impl LockHolder {
    fn of_this_process(scope: LockScope) -> Self {
        LockHolder {
            pid: std::process::id(),
            host: gethostname::gethostname().to_string_lossy().into_owned(),
            started: utc_timestamp(SystemTime::now()),
            command: match scope {
                LockScope::WholeRun => "evolve".to_owned(),
                LockScope::Task(index) => format!("evolve --population-index {index}"),
                LockScope::Merge => "merge".to_owned(),
                LockScope::Study => "study".to_owned(),
            },
        }
    }

    fn describe(holder: Option<&LockHolder>) -> String {
        match holder {
            Some(h) => format!(
                "spikewalk {} (pid {} on {}, started {})",
                h.command, h.pid, h.host, h.started
            ),
            None => "another spikewalk process".to_owned(),
        }
    }
}

/// Locks held for the life of a run, merge or task; released (and emptied) on drop.
#[derive(Debug)]
pub struct RunLock {
    /// The lock this process holds exclusively, and the other (shared) one, if any.
    exclusive: File,
    shared: Option<File>,
}

impl RunLock {
    /// Takes the locks of `scope` on the run directory `dir` (which must exist, as must
    /// `DIR/population_I/` for a task), or says who holds them.
    pub fn acquire(dir: &Path, scope: LockScope) -> Result<Self, RunError> {
        let run_lock = dir.join(LOCK_FILE);
        match scope {
            LockScope::WholeRun | LockScope::Merge | LockScope::Study => {
                let (file, taken) = try_lock(&run_lock, false)?;
                if !taken {
                    return Err(refused(dir, scope, &holders_of_run(dir, &file)?));
                }
                write_holder(&file, &run_lock, scope)?;
                Ok(RunLock {
                    exclusive: file,
                    shared: None,
                })
            }
            LockScope::Task(index) => {
                let (shared, taken) = try_lock(&run_lock, true)?;
                if !taken {
                    return Err(refused(dir, scope, &holder_of(&run_lock)));
                }
                let task_lock = dir.join(task_dir_name(index)).join(LOCK_FILE);
                let (file, taken) = try_lock(&task_lock, false)?;
                if !taken {
                    return Err(refused(dir, scope, &holder_of(&task_lock)));
                }
                write_holder(&file, &task_lock, scope)?;
                Ok(RunLock {
                    exclusive: file,
                    shared: Some(shared),
                })
            }
        }
    }
}

/// Opens the lock file at `path` and tries to lock it, `shared` or exclusively, without
/// waiting: the file, and whether this process now holds the lock.
fn try_lock(path: &Path, shared: bool) -> Result<(File, bool), RunError> {
    let file = open_lock_file(path)?;
    let attempt = if shared {
        file.try_lock_shared()
    } else {
        file.try_lock()
    };
    match attempt {
        Ok(()) => Ok((file, true)),
        Err(TryLockError::WouldBlock) => Ok((file, false)),
        Err(TryLockError::Error(error)) => Err(unsupported(path, error)),
    }
}

/// Who holds the lock file at `path`, as its record says.
fn holder_of(path: &Path) -> String {
    LockHolder::describe(read_holder(path).as_ref())
}

impl Drop for RunLock {
    fn drop(&mut self) {
        // Best effort: a file that keeps its holder's record still unlocks with the process.
        let _ = self.exclusive.set_len(0);
        let _ = self.exclusive.unlock();
        if let Some(shared) = &self.shared {
            let _ = shared.unlock();
        }
    }
}

fn open_lock_file(path: &Path) -> Result<File, RunError> {
    OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(path)
        .map_err(RunError::io(path))
}

fn write_holder(file: &File, path: &Path, scope: LockScope) -> Result<(), RunError> {
    let text = serde_json::to_string(&LockHolder::of_this_process(scope))
        .expect("a lock holder always serialises");
    let mut file = file;
    file.set_len(0)
        .and_then(|()| file.rewind())
        .and_then(|()| file.write_all(format!("{text}\n").as_bytes()))
        .map_err(RunError::io(path))
}

fn read_holder(path: &Path) -> Option<LockHolder> {
    let mut text = String::new();
    File::open(path).ok()?.read_to_string(&mut text).ok()?;
    serde_json::from_str(text.trim()).ok()
}

/// Who keeps `DIR/.lock` from being locked exclusively: its exclusive holder, or the tasks
/// that hold it shared (found by their own task locks).
fn holders_of_run(dir: &Path, run_lock: &File) -> Result<String, RunError> {
    if run_lock.try_lock_shared().is_err() {
        // Held exclusively: by a whole-run process or a merge, which wrote its record.
        return Ok(holder_of(&dir.join(LOCK_FILE)));
    }
    let _ = run_lock.unlock();
    let mut tasks = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(RunError::io(dir))?.flatten() {
        let path: PathBuf = entry.path().join(LOCK_FILE);
        let busy = File::open(&path).is_ok_and(|file| {
            let busy = file.try_lock_shared().is_err();
            let _ = file.unlock();
            busy
        });
        if busy {
            tasks.push(holder_of(&path));
        }
    }
    tasks.sort();
    Ok(match tasks.len() {
        0 => "population tasks (--population-index)".to_owned(),
        _ => tasks.join(", "),
    })
}

fn refused(dir: &Path, scope: LockScope, holder: &str) -> RunError {
    let what = match scope {
        LockScope::WholeRun => "write this run",
        LockScope::Task(_) => "write this population",
        LockScope::Merge => "merge this run",
        LockScope::Study => "write this study",
    };
    RunError::Locked {
        dir: dir.to_path_buf(),
        message: format!("cannot {what}: {holder} is writing it; wait for it to end"),
    }
}

fn unsupported(path: &Path, error: std::io::Error) -> RunError {
    RunError::Io {
        path: path.to_path_buf(),
        source: std::io::Error::new(
            error.kind(),
            format!(
                "cannot lock the run directory ({error}); its file system may not support \
                 file locks"
            ),
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fresh(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("spikewalk-lock-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join(task_dir_name(0))).unwrap();
        std::fs::create_dir_all(dir.join(task_dir_name(1))).unwrap();
        dir
    }

    #[test]
    fn a_second_whole_run_writer_is_refused_with_the_holders_pid_and_host() {
        let dir = fresh("whole");
        let held = RunLock::acquire(&dir, LockScope::WholeRun).unwrap();
        let error = RunLock::acquire(&dir, LockScope::WholeRun).unwrap_err();
        let text = error.to_string();
        assert!(
            text.contains(&format!("pid {}", std::process::id())),
            "{text}"
        );
        assert!(text.contains("spikewalk evolve"), "{text}");
        assert!(RunLock::acquire(&dir, LockScope::Task(0)).is_err());
        assert!(RunLock::acquire(&dir, LockScope::Merge).is_err());
        drop(held);
        assert!(RunLock::acquire(&dir, LockScope::WholeRun).is_ok());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn tasks_of_one_array_share_the_run_but_not_a_population() {
        let dir = fresh("tasks");
        let zero = RunLock::acquire(&dir, LockScope::Task(0)).unwrap();
        let one = RunLock::acquire(&dir, LockScope::Task(1)).unwrap();
        let again = RunLock::acquire(&dir, LockScope::Task(1)).unwrap_err();
        assert!(
            again.to_string().contains("--population-index 1"),
            "{again}"
        );
        let whole = RunLock::acquire(&dir, LockScope::WholeRun).unwrap_err();
        let text = whole.to_string();
        assert!(
            text.contains("--population-index 0") && text.contains("--population-index 1"),
            "{text}"
        );
        assert!(RunLock::acquire(&dir, LockScope::Merge).is_err());
        drop((zero, one));
        let merge = RunLock::acquire(&dir, LockScope::Merge).unwrap();
        assert!(RunLock::acquire(&dir, LockScope::Task(0)).is_err());
        drop(merge);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_released_lock_file_is_empty() {
        let dir = fresh("empty");
        let held = RunLock::acquire(&dir, LockScope::WholeRun).unwrap();
        assert!(std::fs::read_to_string(dir.join(LOCK_FILE))
            .unwrap()
            .contains("\"pid\""));
        drop(held);
        assert_eq!(std::fs::read_to_string(dir.join(LOCK_FILE)).unwrap(), "");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
