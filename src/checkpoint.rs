//! Checkpoints of a long compute: each pair factor the fast engine finishes (each block of
//! cells the reference engine finishes) is saved at once to a directory beside the output,
//! and a later run of the same command takes it back instead of computing it again. A piece
//! is found by a key over everything its cells depend on (the pair's or the scene's input
//! hash, the engine, the method, motion certification), so a changed input never resumes a
//! stale piece; a file that is damaged, truncated or from another version
//! is ignored and computed again. Each file carries its own identity (its key and method) as
//! well as its content's hash, so a piece copied or renamed over another's file is refused
//! rather than taken for it. Files are written atomically, so a kill at any moment leaves
//! either a whole factor or none.

use crate::collision::Work;
use crate::cspace::sha256_hex;
use crate::files::Temporary;
use crate::{Error, Result};
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Version 2 pieces name their key and method; version 1 pieces (without them) are ignored.
const MAGIC: &[u8] = b"cspace-factor 2\n";

#[derive(Serialize, Deserialize)]
struct Header {
    /// What the piece is: the key it was saved under (a pair's input hash, a block of a
    /// scene's cells) and the method that computed it.
    key: String,
    method: String,
    cells: usize,
    sha256: String,
    work: Work,
}

/// A checkpoint directory for one method.
#[derive(Debug, Clone)]
pub struct Checkpoint {
    dir: PathBuf,
    method: String,
}

impl Checkpoint {
    /// Opens (creating it if needed) the checkpoint directory `dir` for factors computed by
    /// `method` (its name, with motion certification marked).
    pub fn open(dir: &Path, method: &str) -> Result<Checkpoint> {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        Ok(Checkpoint {
            dir: dir.into(),
            method: method.into(),
        })
    }

    /// The file a piece saved under `key` is in (the fuzz target writes its inputs there).
    pub(crate) fn piece_path(&self, key: &str) -> PathBuf {
        self.file(key)
    }

    fn file(&self, key: &str) -> PathBuf {
        let key = sha256_hex(format!("{key}\0{}", self.method).as_bytes());
        self.dir.join(format!("{}.factor", &key[..32]))
    }

    /// The saved piece with `key` (a pair's input hash, say), if there is a whole one of
    /// `cells` cells.
    pub fn load(&self, key: &str, cells: usize) -> Option<(Vec<u8>, Work)> {
        let path = self.file(key);
        let bytes = std::fs::read(&path).ok()?;
        let parsed = (|| {
            let rest = bytes.strip_prefix(MAGIC)?;
            let end = rest.iter().position(|&b| b == b'\n')?;
            let header: Header = serde_json::from_slice(&rest[..end]).ok()?;
            let data = &rest[end + 1..];
            let whole = header.key == key
                && header.method == self.method
                && header.cells == cells
                && data.len() == cells
                && data.iter().all(|&v| v <= 1)
                && sha256_hex(data) == header.sha256;
            whole.then(|| (data.to_vec(), header.work))
        })();
        if parsed.is_none() {
            let _ = std::fs::remove_file(&path);
        }
        parsed
    }

    /// Saves a finished piece under `key`.
    pub fn save(&self, key: &str, cells: &[u8], work: Work) -> Result<()> {
        let header = Header {
            key: key.into(),
            method: self.method.clone(),
            cells: cells.len(),
            sha256: sha256_hex(cells),
            work,
        };
        let header = serde_json::to_vec(&header).expect("a header serialises");
        // Not synced to disk: a piece is checked whole when read back, and waiting for the
        // disk per piece cost a quarter of a 2.5 s compute.
        let path = self.file(key);
        let mut tmp = Temporary::create(&path, "tmp")?;
        let f = tmp.file();
        f.write_all(MAGIC)
            .and_then(|_| f.write_all(&header))
            .and_then(|_| f.write_all(b"\n"))
            .and_then(|_| f.write_all(cells))
            .map_err(|e| Error::io(&path, e))?;
        tmp.commit_unsynced()
    }

    /// Whether `name` is a file a checkpoint writes: a piece, or a piece's temporary.
    fn is_piece(name: &str) -> bool {
        name.ends_with(".factor") || (name.starts_with('.') && name.contains(".factor."))
    }

    /// The files in `dir` that are not a checkpoint's (a directory given as `--checkpoint`
    /// that holds other files must not be used: it is removed once the output is written).
    pub fn foreign_files(dir: &Path) -> Vec<PathBuf> {
        let Ok(entries) = std::fs::read_dir(dir) else {
            return Vec::new();
        };
        entries
            .flatten()
            .filter(|e| !e.file_name().to_str().is_some_and(Self::is_piece))
            .map(|e| e.path())
            .collect()
    }

    /// Removes the pieces once the output they served is written, then the directory if
    /// nothing else is in it: only what a checkpoint writes is ever removed (a directory
    /// given by mistake, `--checkpoint .`, loses nothing of its own).
    pub fn remove(self) -> Result<()> {
        let entries = match std::fs::read_dir(&self.dir) {
            Ok(entries) => entries,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
            Err(e) => return Err(Error::io(&self.dir, e)),
        };
        for entry in entries.flatten() {
            if entry.file_name().to_str().is_some_and(Self::is_piece) {
                std::fs::remove_file(entry.path()).map_err(|e| Error::io(entry.path(), e))?;
            }
        }
        // A directory that still holds other files is kept.
        let _ = std::fs::remove_dir(&self.dir);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Removing a checkpoint removes its pieces and nothing else: a directory given by
    /// mistake (`--checkpoint .` emptied the directory of the task before) keeps its files.
    #[test]
    fn removing_a_checkpoint_removes_only_its_pieces() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("task.toml"), "robot = 1").unwrap();
        let c = Checkpoint::open(dir.path(), "m").unwrap();
        c.save("k", &[0, 1], Work::default()).unwrap();
        assert_eq!(
            Checkpoint::foreign_files(dir.path()),
            vec![dir.path().join("task.toml")]
        );
        c.remove().unwrap();
        let left: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .flatten()
            .map(|e| e.file_name())
            .collect();
        assert_eq!(left, vec![std::ffi::OsString::from("task.toml")]);
        let only = dir.path().join("only");
        let c = Checkpoint::open(&only, "m").unwrap();
        c.save("k", &[1], Work::default()).unwrap();
        c.remove().unwrap();
        assert!(!only.exists(), "a directory of pieces alone is removed");
    }

    #[test]
    fn whole_factors_resume_and_damaged_ones_do_not() {
        let dir = tempfile::tempdir().unwrap();
        let c = Checkpoint::open(&dir.path().join("ck"), "point-cloud").unwrap();
        let work = Work {
            exact_checks: 3,
            certified_boxes: 4,
        };
        c.save("abc", &[0, 1, 1, 0], work).unwrap();
        assert_eq!(c.load("abc", 4), Some((vec![0, 1, 1, 0], work)));
        assert_eq!(c.load("abc", 5), None, "another shape");
        c.save("abc", &[0, 1, 1, 0], work).unwrap();
        let other = Checkpoint::open(&dir.path().join("ck"), "surface").unwrap();
        assert_eq!(other.load("abc", 4), None, "another method");
        let file = c.file("abc");
        let mut bytes = std::fs::read(&file).unwrap();
        let last = bytes.len() - 1;
        bytes[last] = 1;
        std::fs::write(&file, &bytes).unwrap();
        assert_eq!(c.load("abc", 4), None, "a changed cell");
        assert!(!file.exists(), "a damaged file is removed");
        // A whole piece of the same size copied over another's file is not taken for it.
        c.save("abc", &[0, 1, 1, 0], work).unwrap();
        c.save("xyz", &[1, 1, 1, 1], work).unwrap();
        std::fs::copy(c.file("abc"), c.file("xyz")).unwrap();
        assert_eq!(c.load("xyz", 4), None, "a piece under another's name");
        assert_eq!(c.load("abc", 4), Some((vec![0, 1, 1, 0], work)));
        c.remove().unwrap();
        assert!(!dir.path().join("ck").exists());
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig { cases: 256, rng_seed: proptest::test_runner::RngSeed::Fixed(41), ..Default::default() })]

        /// A piece altered on disk (a byte changed, the file swapped with another piece's
        /// of the same size, or its cells permuted with the count kept and the header left)
        /// is never taken back as other cells than the ones saved under its key: it is
        /// refused and computed again.
        #[test]
        fn an_altered_piece_is_never_taken_for_other_cells(
            cells in proptest::collection::vec(0u8..=1, 8..64),
            others in proptest::collection::vec(0u8..=1, 64),
            how in 0u8..3,
            at in 0usize..4096,
            mask in 1u8..=255,
            shift in 1usize..63,
        ) {
            let dir = tempfile::tempdir().unwrap();
            let c = Checkpoint::open(dir.path(), "point-cloud").unwrap();
            let n = cells.len();
            let other: Vec<u8> = others[..n].to_vec();
            c.save("a", &cells, Work::default()).unwrap();
            c.save("b", &other, Work::default()).unwrap();
            let (pa, pb) = (c.file("a"), c.file("b"));
            match how {
                0 => {
                    let mut bytes = std::fs::read(&pa).unwrap();
                    let i = at % bytes.len();
                    bytes[i] ^= mask;
                    std::fs::write(&pa, bytes).unwrap();
                }
                1 => std::fs::copy(&pb, &pa).map(|_| ()).unwrap(),
                _ => {
                    let mut bytes = std::fs::read(&pa).unwrap();
                    let start = bytes.len() - n;
                    bytes[start..].rotate_right(shift % n);
                    std::fs::write(&pa, bytes).unwrap();
                }
            }
            if let Some((taken, _)) = c.load("a", n) {
                proptest::prop_assert_eq!(taken, cells, "an altered piece was taken for other cells");
            }
        }
    }
}
