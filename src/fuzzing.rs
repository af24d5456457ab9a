//! Entry points for the fuzz targets in `fuzz/` and for the test that replays their corpus on
//! the stable toolchain: each feeds arbitrary bytes to one reader, which must answer with a
//! value or an error and never panic, hang or allocate without bound. Where a reader accepts
//! the input, what it returns is checked too. Not part of the API a user calls.

use crate::scene::{parse_obj, parse_path, parse_stl, LoadOptions, Scene};
use std::path::Path;

/// A `.npz` C-space file.
pub fn npz(data: &[u8]) {
    if let Ok(c) = crate::cspace::read_npz_bytes(data, Path::new("fuzz.npz")) {
        let cells: usize = c.shape().iter().product();
        assert_eq!(c.occupancy().len(), cells);
        assert!(c.occupancy().iter().all(|&v| v <= 1));
    }
}

/// An STL mesh, binary or ASCII.
pub fn stl(data: &[u8]) {
    if let Ok(m) = parse_stl(data) {
        check_mesh(&m);
    }
}

/// A Collada mesh.
pub fn collada(data: &[u8]) {
    if let Ok(m) = crate::scene::parse_collada(data) {
        check_mesh(&m);
    }
}

/// A Wavefront OBJ mesh.
pub fn obj(data: &[u8]) {
    if let Ok(m) = parse_obj(data) {
        check_mesh(&m);
    }
}

fn check_mesh(m: &crate::geometry::TriangleMesh) {
    assert!(m.vertices.iter().all(|v| v.is_finite()));
    let n = m.vertices.len() as u32;
    assert!(m.triangles.iter().flatten().all(|&i| i < n));
}

/// A path CSV over three axes named `a`, `b`, `c`.
pub fn path_csv(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(p) = parse_path(text, "fuzz.csv", &["a", "b", "c"]) {
        assert!(p.configs.iter().all(|c| c.len() == 3));
        assert!(p.configs.iter().flatten().all(|v| v.is_finite()));
        if let Some(t) = &p.times {
            assert_eq!(t.len(), p.configs.len());
        }
    }
}

/// Marks where a scene input's task file ends and its URDF begins.
pub const SCENE_SEPARATOR: &[u8] = b"\n@@@@ robot.urdf\n";

/// A task file and a URDF (`robot.urdf`), separated by [`SCENE_SEPARATOR`], loaded as a scene
/// with clouds of at most 20,000 points.
pub fn scene(data: &[u8]) {
    let Some(at) = data
        .windows(SCENE_SEPARATOR.len())
        .position(|w| w == SCENE_SEPARATOR)
    else {
        return;
    };
    let dir = scratch_dir("scene");
    if std::fs::create_dir_all(&dir).is_err() {
        return;
    }
    let task = dir.join("task.toml");
    let written = std::fs::write(&task, &data[..at])
        .and_then(|_| std::fs::write(dir.join("robot.urdf"), &data[at + SCENE_SEPARATOR.len()..]));
    if written.is_err() {
        return;
    }
    let options = LoadOptions {
        max_points: Some(20_000),
        ..Default::default()
    };
    if let Ok(scene) = Scene::load(&task, &options) {
        assert!(scene.safe_distance().is_finite() && scene.safe_distance() > 0.0);
        for body in scene.bodies() {
            assert!(body.points.iter().all(|p| p.is_finite()));
        }
        let mut config = vec![0.0; scene.axes().len()];
        scene.cell_config(0, &mut config);
        for pose in scene.link_poses(&config) {
            assert!(pose.is_finite());
        }
    }
}

/// Where the target `target` writes the files its input holds: one directory per process,
/// reused from input to input, since a fuzzer runs millions of them.
fn scratch_dir(target: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("cspace-fuzz-{target}-{}", std::process::id()))
}

/// Separates a xacro document from the YAML file (`c.yaml`) it may load, in [`xacro`] inputs.
pub const XACRO_SEPARATOR: &[u8] = b"\n@@@@ c.yaml\n";

/// A xacro document (`r.xacro`), optionally followed by [`XACRO_SEPARATOR`] and a YAML file
/// it may load, expanded with no packages. What it expands to must be well-formed XML.
pub fn xacro(data: &[u8]) {
    let (document, yaml) = match data
        .windows(XACRO_SEPARATOR.len())
        .position(|w| w == XACRO_SEPARATOR)
    {
        Some(at) => (&data[..at], &data[at + XACRO_SEPARATOR.len()..]),
        None => (data, &b""[..]),
    };
    let dir = scratch_dir("xacro");
    if std::fs::create_dir_all(&dir).is_err() {
        return;
    }
    let file = dir.join("r.xacro");
    if std::fs::write(&file, document)
        .and_then(|_| std::fs::write(dir.join("c.yaml"), yaml))
        .is_err()
    {
        return;
    }
    let packages = crate::scene::packages::PackageIndex::new(&[]);
    if let Ok(text) = crate::scene::xacro::expand(&file, &[], &packages) {
        assert!(roxmltree::Document::parse(&text).is_ok(), "{text}");
    }
}

/// A xacro expression, evaluated within its bounds: it ends (the fuzzer's time limit), within
/// the fuzzer's memory limit, with a value no larger than a value may be, or an error.
pub fn xacro_expression(data: &[u8]) {
    let Ok(source) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(repr) = ::xacro::fuzz_expression(source) {
        // A value's repr: its strings of at most 4 MiB and lists of at most 2^20 items, each
        // item's repr bounded the same way one level down.
        assert!(repr.len() < 1 << 30, "a value of {} bytes", repr.len());
    }
}

/// A checkpoint piece: the first two bytes the cell count it is asked for, the rest the
/// piece's file for the key `k`. A piece taken back must be one that `save` writes: saved
/// again and read again it gives the same cells and work.
pub fn checkpoint(data: &[u8]) {
    let Some((count, file)) = data.split_first_chunk::<2>() else {
        return;
    };
    let cells = usize::from(u16::from_le_bytes(*count));
    let dir = scratch_dir("checkpoint");
    let Ok(checkpoint) = crate::checkpoint::Checkpoint::open(&dir, "point-cloud") else {
        return;
    };
    if std::fs::write(checkpoint.piece_path("k"), file).is_err() {
        return;
    }
    if let Some((piece, work)) = checkpoint.load("k", cells) {
        assert_eq!(piece.len(), cells);
        assert!(piece.iter().all(|&c| c <= 1));
        checkpoint.save("k", &piece, work).unwrap();
        assert_eq!(checkpoint.load("k", cells), Some((piece, work)));
        assert_eq!(
            checkpoint.load("another", cells),
            None,
            "a piece is found by its key"
        );
    }
}

/// A store to alter: its directory, its files in order, and its occupancy.
#[cfg(feature = "zarr")]
type StoreTemplate = (std::path::PathBuf, Vec<std::path::PathBuf>, Vec<u8>);

/// A computed store of the example (coarse, in small chunks) to alter; built once per
/// process.
#[cfg(feature = "zarr")]
fn store_template() -> Option<&'static StoreTemplate> {
    use std::sync::OnceLock;
    static TEMPLATE: OnceLock<Option<StoreTemplate>> = OnceLock::new();
    TEMPLATE
        .get_or_init(|| {
            let dir = scratch_dir("store-template");
            let _ = std::fs::remove_dir_all(&dir);
            // The templates of processes that have ended: each process keeps its own to
            // its end (tests beside each other read it), so the next one clears them.
            let prefix = "cspace-fuzz-store-template-";
            for entry in std::fs::read_dir(std::env::temp_dir())
                .into_iter()
                .flatten()
                .flatten()
            {
                let name = entry.file_name().to_string_lossy().into_owned();
                let ended = name
                    .strip_prefix(prefix)
                    .is_some_and(|pid| !std::path::Path::new("/proc").join(pid).exists());
                if ended && std::path::Path::new("/proc/self").exists() {
                    let _ = std::fs::remove_dir_all(entry.path());
                }
            }
            let files = crate::scene::example::write_double_turret(&dir.join("dt")).ok()?;
            let task = std::fs::read_to_string(&files.task).ok()?;
            let task = task
                .replace("step = 2\n", "step = 30\n")
                .replace("end = 60\n", "end = 50\n")
                .replace("point_spacing = 0.005", "point_spacing = 0.02")
                .replace("safe_distance = 0.005", "safe_distance = 0.02");
            std::fs::write(&files.task, task).ok()?;
            let scene =
                std::sync::Arc::new(Scene::load(&files.task, &LoadOptions::default()).ok()?);
            let counts: Vec<usize> = scene.axes().iter().map(|a| a.count).collect();
            let chunks = vec![1, counts[1].div_ceil(2), counts[2], counts[3]];
            let path = dir.join("s.zarr");
            let store = crate::store::Store::open(
                &path,
                scene,
                crate::Method::PointCloud,
                crate::store::StoreOptions::default(),
                Some(chunks),
            )
            .ok()?;
            let oracle = store.oracle();
            for unit in store.units() {
                store.run(&oracle, unit).ok()?;
            }
            store.finish().ok()?;
            let occupancy = crate::store::read(&path).ok()?.occupancy().to_vec();
            let mut listed = Vec::new();
            let mut dirs = vec![path.clone()];
            while let Some(d) = dirs.pop() {
                for entry in std::fs::read_dir(&d).ok()?.flatten() {
                    let p = entry.path();
                    if p.is_dir() {
                        dirs.push(p);
                    } else {
                        listed.push(p.strip_prefix(&path).ok()?.to_path_buf());
                    }
                }
            }
            listed.sort();
            Some((path, listed, occupancy))
        })
        .as_ref()
}

/// A finished store with one file altered: the first byte picks the file (of the template's,
/// in order) and how: below 128 its bytes become the rest of the input; from 128 it is
/// swapped with the file the second byte picks. Whatever the store's readers accept must
/// read as the template's C-space: an altered store is refused or harmless, never read as
/// another C-space.
#[cfg(feature = "zarr")]
pub fn store(data: &[u8]) {
    let Some((path, files, occupancy)) = store_template() else {
        return;
    };
    let Some((&how, rest)) = data.split_first() else {
        return;
    };
    let copy = scratch_dir("store").join("s.zarr");
    let _ = std::fs::remove_dir_all(&copy);
    for file in files {
        let to = copy.join(file);
        let copied = std::fs::create_dir_all(to.parent().expect("a file's directory"))
            .and_then(|_| std::fs::copy(path.join(file), &to));
        if copied.is_err() {
            return;
        }
    }
    let target = copy.join(&files[usize::from(how % 128) % files.len()]);
    let altered = if how < 128 {
        std::fs::write(&target, rest)
    } else {
        let other =
            copy.join(&files[usize::from(rest.first().copied().unwrap_or(0)) % files.len()]);
        std::fs::read(&target).and_then(|a| {
            let b = std::fs::read(&other)?;
            std::fs::write(&target, b)?;
            std::fs::write(&other, a)
        })
    };
    if altered.is_err() {
        return;
    }
    if let Ok(read) = crate::store::read(&copy) {
        assert_eq!(
            read.occupancy(),
            &occupancy[..],
            "an altered store read as another C-space"
        );
    }
    if let Ok(opened) = crate::store::StoredCSpace::open(&copy) {
        use crate::cspace::Regions;
        let all: Vec<std::ops::Range<usize>> =
            opened.meta().axes.iter().map(|a| 0..a.count).collect();
        if let Ok(cells) = opened.occupancy_in(&all) {
            assert_eq!(
                cells, *occupancy,
                "an altered store read as another C-space"
            );
        }
    }
}

#[cfg(test)]
mod tests {
    /// Replays every input of the fuzz targets' corpus (the seeds and what fuzzing kept,
    /// crashes it found included) on the stable toolchain.
    #[test]
    fn the_fuzz_corpus_replays_without_a_panic() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus");
        type Target = fn(&[u8]);
        let targets: [(&str, Target); 10] = [
            ("xacro_expression", super::xacro_expression),
            ("checkpoint", super::checkpoint),
            ("store", super::store),
            ("collada", super::collada),
            ("npz", super::npz),
            ("stl", super::stl),
            ("obj", super::obj),
            ("path_csv", super::path_csv),
            ("scene", super::scene),
            ("xacro", super::xacro),
        ];
        for (name, target) in targets {
            let dir = root.join(name);
            let inputs: Vec<_> = std::fs::read_dir(&dir)
                .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
                .flatten()
                .collect();
            assert!(!inputs.is_empty(), "no corpus for {name}");
            for entry in inputs {
                let bytes = std::fs::read(entry.path()).unwrap();
                target(&bytes);
            }
        }
        // Not the store template: it is the process's, built once and read by other tests
        // running beside this one (removing it here failed them now and then).
        for target in ["scene", "xacro", "checkpoint", "store"] {
            let dir = super::scratch_dir(target);
            if dir.exists() {
                std::fs::remove_dir_all(&dir).unwrap();
            }
        }
    }

    /// The store and checkpoint targets reach their readers: the template store builds and
    /// reads, and the checkpoint seed is a piece the reader takes.
    #[test]
    fn the_store_template_builds_and_the_checkpoint_seed_is_taken() {
        let (path, files, occupancy) = super::store_template().expect("the template builds");
        assert!(files.len() > 10, "{files:?}");
        assert!(occupancy.contains(&1) && occupancy.contains(&0));
        assert_eq!(
            crate::store::read(path).unwrap().occupancy(),
            &occupancy[..]
        );
        let seed = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("fuzz/corpus/checkpoint/piece.bin");
        let bytes = std::fs::read(seed).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let checkpoint = crate::checkpoint::Checkpoint::open(dir.path(), "point-cloud").unwrap();
        std::fs::write(checkpoint.piece_path("k"), &bytes[2..]).unwrap();
        assert!(
            checkpoint.load("k", 6).is_some(),
            "the seed is a whole piece"
        );
    }
}
