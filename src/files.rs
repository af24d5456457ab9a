//! How cspace touches the file system: inputs are opened only when they are regular files of
//! a bounded size (a FIFO would hang the read, `/dev/zero` would fill memory); outputs are
//! written to a temporary beside the target and renamed, never onto one of the command's
//! inputs, into a directory checked before the work starts. Temporaries are registered so
//! that an interrupted process can remove them ([`remove_temporaries`]), and a write removes
//! those left behind by processes that no longer exist.

use crate::{Error, Result};
use std::fs::File;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Largest input file read whole (task, URDF, SRDF, CSV, mesh): 1 GiB.
pub const MAX_INPUT_BYTES: u64 = 1 << 30;

/// Bytes the machine can give us now, from `/proc/meminfo` where there is one.
pub fn available_memory() -> Option<u64> {
    let info = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = info.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

/// Bytes free for an unprivileged writer on the file system that holds `path`'s directory.
pub fn free_disk_space(path: &Path) -> Option<u64> {
    #[cfg(unix)]
    {
        use std::os::unix::ffi::OsStrExt;
        let dir = parent_dir(path);
        let c = std::ffi::CString::new(dir.as_os_str().as_bytes()).ok()?;
        // SAFETY: `c` is a NUL-terminated path and `stat` a zeroed out-parameter that
        // statvfs fills; nothing is kept past the call.
        let mut stat: libc::statvfs = unsafe { std::mem::zeroed() };
        if unsafe { libc::statvfs(c.as_ptr(), &mut stat) } != 0 {
            return None;
        }
        #[allow(clippy::useless_conversion)]
        Some(u64::from(stat.f_bavail).saturating_mul(u64::from(stat.f_frsize)))
    }
    #[cfg(not(unix))]
    {
        let _ = path;
        None
    }
}

static TEMPORARIES: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Opens `path` for reading if it is a regular file of at most `max_bytes`; returns the file
/// and its size.
pub fn open_input(path: &Path, max_bytes: u64) -> Result<(File, u64)> {
    let meta = std::fs::metadata(path).map_err(|e| Error::io(path, e))?;
    if meta.is_dir() {
        return Err(Error::io(
            path,
            std::io::Error::other("is a directory, not a file"),
        ));
    }
    if !meta.is_file() {
        return Err(Error::io(
            path,
            std::io::Error::other(
                "is not a regular file (a pipe, socket or device): give a file's path",
            ),
        ));
    }
    if meta.len() > max_bytes {
        return Err(Error::io(
            path,
            std::io::Error::other(format!(
                "is {} bytes, more than the {max_bytes} bytes an input may have",
                meta.len()
            )),
        ));
    }
    let file = File::open(path).map_err(|e| Error::io(path, e))?;
    Ok((file, meta.len()))
}

/// Reads a regular file of at most [`MAX_INPUT_BYTES`] whole.
pub fn read_input(path: &Path) -> Result<Vec<u8>> {
    let (file, len) = open_input(path, MAX_INPUT_BYTES)?;
    let mut bytes = Vec::with_capacity(len as usize);
    file.take(MAX_INPUT_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| Error::io(path, e))?;
    Ok(bytes)
}

/// Reads a regular file of at most [`MAX_INPUT_BYTES`] as UTF-8 text.
pub fn read_text(path: &Path) -> Result<String> {
    let bytes = read_input(path)?;
    String::from_utf8(bytes).map_err(|e| {
        Error::io(
            path,
            std::io::Error::other(format!(
                "is not UTF-8 text (invalid byte at offset {})",
                e.utf8_error().valid_up_to()
            )),
        )
    })
}

/// Whether two paths name the same file (the same inode, or the same canonical path).
fn same_file(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if let (Ok(x), Ok(y)) = (std::fs::metadata(a), std::fs::metadata(b)) {
            return x.dev() == y.dev() && x.ino() == y.ino();
        }
    }
    match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
        (Ok(x), Ok(y)) => x == y,
        _ => false,
    }
}

/// Refuses an output directory that is a file, whose parent does not exist, or that holds
/// one of the command's `inputs` under a name in `writes` (the files the command writes
/// there); every file it writes is then checked as [`check_output`] checks one.
pub fn check_output_dir(
    dir: &Path,
    flag: &str,
    inputs: &[PathBuf],
    writes: &[String],
) -> Result<()> {
    if dir.exists() && !dir.is_dir() {
        return Err(Error::Output {
            path: dir.into(),
            flag: flag.into(),
            message: "is a file: give a directory".into(),
        });
    }
    if dir.is_dir() {
        for name in writes {
            check_output(&dir.join(name), flag, inputs)?;
        }
        Ok(())
    } else {
        check_output(dir, flag, inputs)
    }
}

/// Refuses an output path that is one of the command's `inputs`, or whose directory does not
/// exist or cannot be written; checked before the work starts, so that a bad `--out` loses
/// nothing. `flag` names the output in the message.
pub fn check_output(path: &Path, flag: &str, inputs: &[PathBuf]) -> Result<()> {
    let refuse = |message: String| Error::Output {
        path: path.into(),
        flag: flag.into(),
        message,
    };
    if let Some(input) = inputs.iter().find(|i| same_file(path, i)) {
        return Err(refuse(format!(
            "is an input of this command ({}): writing it would destroy it; choose another path",
            input.display()
        )));
    }
    // A Zarr store is a directory that a computation resumes into.
    let store = path.extension().is_some_and(|e| e == "zarr");
    if store {
        if let Some(input) = inputs.iter().find(|i| i.starts_with(path)) {
            return Err(refuse(format!(
                "holds an input of this command ({}); choose another store",
                input.display()
            )));
        }
    } else if path.is_dir() {
        return Err(refuse("is a directory: give a file name".into()));
    }
    let dir = parent_dir(path);
    if !dir.is_dir() {
        return Err(refuse(format!(
            "directory `{}` does not exist",
            dir.display()
        )));
    }
    let probe = temporary_name(&dir, "cspace-write-probe");
    match File::create(&probe) {
        Ok(_) => {
            let _ = std::fs::remove_file(&probe);
            Ok(())
        }
        Err(e) => Err(refuse(format!(
            "directory `{}` cannot be written: {e}",
            dir.display()
        ))),
    }
}

fn parent_dir(path: &Path) -> PathBuf {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

fn temporary_name(dir: &Path, name: &str) -> PathBuf {
    dir.join(format!(".{name}.{}.tmp", std::process::id()))
}

/// Registers a temporary file so that [`remove_temporaries`] removes it.
pub fn register_temporary(path: &Path) {
    if let Ok(mut t) = TEMPORARIES.lock() {
        t.push(path.into());
    }
}

/// Forgets a temporary that was renamed into place or removed.
pub fn forget_temporary(path: &Path) {
    if let Ok(mut t) = TEMPORARIES.lock() {
        t.retain(|p| p != path);
    }
}

/// Removes every temporary still being written: what a handler for SIGINT or SIGTERM calls
/// before the process exits.
pub fn remove_temporaries() {
    // try_lock: a signal can arrive while a writer holds the lock; the writer's own error
    // path then removes its file.
    if let Ok(t) = TEMPORARIES.try_lock() {
        for p in t.iter() {
            let _ = std::fs::remove_file(p);
        }
    }
}

/// Removes temporaries of `name` in `dir` (`.NAME.PID.tmp`, `.NAME.PID.partial`) whose
/// process no longer runs. Only where `/proc` says which processes run.
fn remove_stale_temporaries(dir: &Path, name: &str) {
    if !Path::new("/proc/self").exists() {
        return;
    }
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let prefix = format!(".{name}.");
    for entry in entries.flatten() {
        let file = entry.file_name();
        let Some(rest) = file.to_str().and_then(|f| f.strip_prefix(&prefix)) else {
            continue;
        };
        let Some((pid, suffix)) = rest.split_once('.') else {
            continue;
        };
        let alive = Path::new("/proc").join(pid).exists();
        if matches!(suffix, "tmp" | "partial") && pid.parse::<u32>().is_ok() && !alive {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

/// A file being written beside its target, renamed into place by [`Temporary::commit`] and
/// removed if dropped before.
pub struct Temporary {
    path: PathBuf,
    target: PathBuf,
    file: Option<File>,
}

impl Temporary {
    /// Creates `.NAME.PID.suffix` beside `target`, first removing ones left by dead processes.
    pub fn create(target: &Path, suffix: &str) -> Result<Temporary> {
        let dir = parent_dir(target);
        let name = target
            .file_name()
            .ok_or_else(|| Error::io(target, std::io::Error::other("not a file name")))?
            .to_string_lossy()
            .into_owned();
        remove_stale_temporaries(&dir, &name);
        let path = dir.join(format!(".{name}.{}.{suffix}", std::process::id()));
        register_temporary(&path);
        let file = File::create(&path).map_err(|e| {
            forget_temporary(&path);
            Error::io(target, e)
        })?;
        Ok(Temporary {
            path,
            target: target.into(),
            file: Some(file),
        })
    }

    /// The open file.
    pub fn file(&mut self) -> &mut File {
        self.file.as_mut().expect("open until committed")
    }

    /// Flushes, syncs and renames the file into place.
    pub fn commit(self) -> Result<()> {
        self.finish(true)
    }

    /// Flushes and renames the file into place without waiting for the disk: for pieces
    /// that are checked when read back (checkpoints), where a power cut may lose one but a
    /// killed process never leaves half of one.
    pub fn commit_unsynced(self) -> Result<()> {
        self.finish(false)
    }

    fn finish(mut self, sync: bool) -> Result<()> {
        let mut file = self.file.take().expect("open until committed");
        let result = file
            .flush()
            .and_then(|_| if sync { file.sync_all() } else { Ok(()) })
            .and_then(|_| std::fs::rename(&self.path, &self.target));
        drop(file);
        result.map_err(|e| Error::io(&self.target, e))?;
        forget_temporary(&self.path);
        Ok(())
    }
}

impl Drop for Temporary {
    fn drop(&mut self) {
        if self.file.take().is_some() {
            let _ = std::fs::remove_file(&self.path);
            forget_temporary(&self.path);
        }
    }
}

/// Runs `write` on a temporary file beside `path`, then renames it into place.
pub fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut File) -> std::io::Result<()>,
) -> Result<()> {
    let mut tmp = Temporary::create(path, "tmp")?;
    write(tmp.file()).map_err(|e| Error::io(path, e))?;
    tmp.commit()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn outputs_that_are_inputs_or_unwritable_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let input = dir.path().join("task.toml");
        std::fs::write(&input, "x").unwrap();
        let aliased = dir.path().join(".").join("task.toml");
        let e = check_output(&aliased, "--out", std::slice::from_ref(&input)).unwrap_err();
        assert!(e.to_string().contains("is an input"), "{e}");
        let e = check_output(&dir.path().join("nope/out.npz"), "--out", &[]).unwrap_err();
        assert!(e.to_string().contains("does not exist"), "{e}");
        let e = check_output(dir.path(), "--out", &[]).unwrap_err();
        assert!(e.to_string().contains("is a directory"), "{e}");
        check_output(&dir.path().join("out.npz"), "--out", &[input]).unwrap();
    }

    #[test]
    fn stale_temporaries_of_dead_processes_are_removed() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("out.npz");
        // PID 4194304 is above Linux's largest PID, so no process has it.
        let stale = dir.path().join(".out.npz.4194304.tmp");
        let other = dir.path().join(".other.npz.4194304.tmp");
        std::fs::write(&stale, "x").unwrap();
        std::fs::write(&other, "x").unwrap();
        write_atomically(&target, |f| f.write_all(b"done")).unwrap();
        assert_eq!(std::fs::read(&target).unwrap(), b"done");
        if Path::new("/proc/self").exists() {
            assert!(!stale.exists());
        }
        assert!(other.exists());
        let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().flatten().collect();
        assert_eq!(names.len(), 2);
    }

    #[test]
    fn special_files_and_directories_are_not_read() {
        let dir = tempfile::tempdir().unwrap();
        let e = read_input(dir.path()).unwrap_err().to_string();
        assert!(e.contains("is a directory"), "{e}");
        if Path::new("/dev/zero").exists() {
            let e = read_input(Path::new("/dev/zero")).unwrap_err().to_string();
            assert!(e.contains("not a regular file"), "{e}");
        }
    }
}
