//! One writer at a time: `camsim generate` holds an exclusive lock on its shard
//! (`DIR/.generate-shard-I-of-N.lock`) for the whole run, and on each sequence
//! (`DIR/.sequence_NNNNNN.lock`) while it renders or cleans that sequence, so a second run of
//! the same shard, or of an overlapping sharding, into the same folder is refused (exit code
//! 2) instead of writing into the same frame folders at once.
//!
//! The locks are advisory file locks (`flock` on Unix) on files at the top of `DIR`. The
//! kernel releases them when the process ends, even under SIGKILL, so a killed run never
//! blocks the `--resume` that follows; a lock file it leaves behind is unlocked, reused and
//! removed by the next run. Each file holds the process id of its holder, for the message.

use crate::error::{Error, Result};
use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};

/// An exclusive lock held on a lock file; released (and the file removed) on drop.
#[derive(Debug)]
pub struct RunLock {
    file: File,
    path: PathBuf,
}

/// The lock file of shard `index` of `count` in the output folder `out`.
pub fn shard_lock_path(out: &Path, index: u32, count: u32) -> PathBuf {
    out.join(format!(".generate-shard-{index}-of-{count}.lock"))
}

/// The lock file of the sequence folder named `sequence_dir` in the output folder `out`.
pub fn sequence_lock_path(out: &Path, sequence_dir: &str) -> PathBuf {
    out.join(format!(".{sequence_dir}.lock"))
}

/// Whether `file` (open) and `path` are the same file: after a holder removed and released
/// the lock file, a waiter may have locked the removed file; it must try again on the new one.
fn same_file(file: &File, path: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        match (file.metadata(), std::fs::metadata(path)) {
            (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
            _ => false,
        }
    }
    #[cfg(not(unix))]
    {
        let _ = file;
        path.exists()
    }
}

impl RunLock {
    /// Takes the lock at `path` without waiting. `what` names what it guards, for the
    /// message (`"shard 0/1 of the dataset"`). When another process holds it: a usage error
    /// (exit code 2) naming that process and the folder.
    pub fn acquire(path: &Path, what: &str) -> Result<Self> {
        for _ in 0..8 {
            let mut file = OpenOptions::new()
                .read(true)
                .write(true)
                .create(true)
                .truncate(false)
                .open(path)
                .map_err(|e| Error::io(path, e))?;
            match file.try_lock() {
                Ok(()) => {}
                Err(TryLockError::WouldBlock) => {
                    let mut holder = String::new();
                    let _ = file.read_to_string(&mut holder);
                    let holder = holder.trim();
                    let who = if holder.is_empty() {
                        "another camsim generate".to_string()
                    } else {
                        format!("another camsim generate (process {holder})")
                    };
                    let dir = path.parent().unwrap_or(Path::new("."));
                    return Err(Error::Usage(format!(
                        "{who} is writing {what} into {}: two runs at once would write the same frame \
                         folders; wait for it to finish, or stop it and run again with --resume (the \
                         lock {} goes with the process that holds it)",
                        dir.display(),
                        path.display()
                    )));
                }
                Err(TryLockError::Error(e)) if e.kind() == std::io::ErrorKind::Unsupported => {
                    // A file system without locks: run unguarded rather than not at all.
                    eprintln!(
                        "warning: {}: this file system has no file locks; a second run at once would not be refused",
                        path.display()
                    );
                    return Ok(Self {
                        file,
                        path: path.to_path_buf(),
                    });
                }
                Err(TryLockError::Error(e)) => return Err(Error::io(path, e)),
            }
            if !same_file(&file, path) {
                continue;
            }
            let pid = std::process::id();
            let stamp = (|| {
                file.set_len(0)?;
                file.rewind()?;
                writeln!(file, "{pid}")
            })();
            stamp.map_err(|e| Error::io(path, e))?;
            return Ok(Self {
                file,
                path: path.to_path_buf(),
            });
        }
        Err(Error::Dataset {
            path: path.to_path_buf(),
            message: "the lock file keeps being replaced by another process".to_string(),
        })
    }
}

impl Drop for RunLock {
    fn drop(&mut self) {
        // Removed while still locked, so no other process can lock this file and then see
        // it vanish; the lock itself goes with the file handle.
        let _ = std::fs::remove_file(&self.path);
        let _ = self.file.unlock();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_held_lock_refuses_a_second_holder_until_it_is_dropped() {
        let dir = tempfile::tempdir().unwrap();
        let path = shard_lock_path(dir.path(), 0, 1);
        let first = RunLock::acquire(&path, "shard 0/1").unwrap();
        assert_eq!(
            std::fs::read_to_string(&path).unwrap().trim(),
            std::process::id().to_string()
        );
        // flock locks belong to the open file, so a second open in this process is refused
        // as another process would be.
        let e = RunLock::acquire(&path, "shard 0/1").unwrap_err();
        assert!(matches!(e, Error::Usage(_)), "{e}");
        let msg = e.to_string();
        assert!(
            msg.contains(&format!("process {}", std::process::id())) && msg.contains("shard 0/1"),
            "{msg}"
        );
        drop(first);
        assert!(!path.exists(), "the lock file is removed on release");
        let again = RunLock::acquire(&path, "shard 0/1").unwrap();
        drop(again);
    }

    #[test]
    fn a_stale_lock_file_left_by_a_killed_run_is_reused() {
        let dir = tempfile::tempdir().unwrap();
        let path = sequence_lock_path(dir.path(), "sequence_000003");
        assert!(path.ends_with(".sequence_000003.lock"));
        std::fs::write(&path, "12345\n").unwrap();
        let lock = RunLock::acquire(&path, "sequence_000003").unwrap();
        drop(lock);
        assert!(!path.exists());
    }
}
