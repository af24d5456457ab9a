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

#[cfg(test)]
mod tests {
    /// Replays every input of the fuzz targets' corpus (the seeds and what fuzzing kept,
    /// crashes it found included) on the stable toolchain.
    #[test]
    fn the_fuzz_corpus_replays_without_a_panic() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus");
        type Target = fn(&[u8]);
        let targets: [(&str, Target); 7] = [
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
        for target in ["scene", "xacro"] {
            let dir = super::scratch_dir(target);
            if dir.exists() {
                std::fs::remove_dir_all(&dir).unwrap();
            }
        }
    }
}
