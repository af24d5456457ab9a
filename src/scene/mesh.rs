//! Mesh files: binary and ASCII STL and Wavefront OBJ, read by hand. stl_io decides
//! binary against ASCII by the header's first word, so a binary file whose 80-byte header
//! starts with `solid` was refused, and it allocates whatever triangle count a header
//! declares; neither it nor tobj gives the line of a parse error. Here a binary STL is known
//! by its size (84 + 50 bytes a triangle), the declared count is checked against the file
//! before anything is allocated, and every error names its line.

use super::sane::MAX_LENGTH;
use crate::geometry::TriangleMesh;
use crate::{Error, Result};
use glam::DVec3;
use std::path::Path;

/// Most triangles a mesh may have: 50 million, some 3 GiB once sampled and indexed.
pub const MAX_TRIANGLES: usize = 50_000_000;

/// Reads an STL, OBJ or Collada file into a mesh, scaled per axis (a negative component
/// mirrors it, faces kept outward).
pub fn load_mesh(path: &Path, scale: DVec3) -> Result<TriangleMesh> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let bad = |message: String| Error::Mesh {
        path: path.into(),
        message,
    };
    let parse = match ext.as_deref() {
        Some("stl") => parse_stl,
        Some("obj") => parse_obj,
        Some("dae") => parse_collada,
        other => {
            return Err(bad(format!(
                "unsupported mesh format {}: use STL, OBJ or Collada (.dae)",
                other.map_or("(no extension)".to_string(), |e| format!("`.{e}`"))
            )))
        }
    };
    let bytes = crate::files::read_input(path)?;
    let mesh = parse(&bytes).map_err(bad)?;
    if mesh.triangles.is_empty() {
        return Err(bad("the mesh has no triangles".into()));
    }
    let mut mesh = mesh.transformed(|v| v * scale);
    // A mirror (an odd number of negative components) turns every face inside out: reverse
    // each triangle's winding so that the mirrored mesh's faces face outward, as a mirrored
    // copy of the file's would.
    if scale.x * scale.y * scale.z < 0.0 {
        for t in &mut mesh.triangles {
            t.swap(1, 2);
        }
    }
    if let Some(v) = mesh
        .vertices
        .iter()
        .find(|v| v.abs().max_element() > MAX_LENGTH)
    {
        return Err(bad(format!(
            "vertex {v} (after scaling by {scale}) is farther than {MAX_LENGTH} m from the \
             mesh's origin: is the scale or the unit wrong?"
        )));
    }
    Ok(mesh)
}

/// Parses binary or ASCII STL. Binary is recognised by its size, whatever its header says.
pub(crate) fn parse_stl(bytes: &[u8]) -> Result<TriangleMesh, String> {
    if bytes.len() >= 84 {
        let declared = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as u64;
        let expected = 84 + 50 * declared;
        if expected == bytes.len() as u64 {
            return parse_binary_stl(&bytes[84..], declared as usize);
        }
        let ascii = bytes.trim_ascii_start().starts_with(b"solid");
        if !ascii {
            return Err(format!(
                "binary STL declares {declared} triangles, which take {expected} bytes; the file \
                 has {} (truncated, or not an STL file)",
                bytes.len()
            ));
        }
    }
    if !bytes.trim_ascii_start().starts_with(b"solid") {
        return Err(format!(
            "{} bytes: too short for a binary STL (84 bytes at least) and not ASCII STL (which \
             starts with `solid`)",
            bytes.len()
        ));
    }
    let text = std::str::from_utf8(bytes).map_err(|e| {
        let line = bytes[..e.valid_up_to()]
            .iter()
            .filter(|&&b| b == b'\n')
            .count()
            + 1;
        format!(
            "line {line}: not text, and its size fits no binary STL either (a binary STL is \
             84 bytes plus 50 a triangle)"
        )
    })?;
    parse_ascii_stl(text)
}

fn parse_binary_stl(data: &[u8], count: usize) -> Result<TriangleMesh, String> {
    if count > MAX_TRIANGLES {
        return Err(format!(
            "{count} triangles, more than the {MAX_TRIANGLES} a mesh may have"
        ));
    }
    let mut vertices = Vec::with_capacity(3 * count);
    for (t, record) in data.chunks_exact(50).enumerate() {
        for k in 0..3 {
            let at = 12 + 12 * k;
            let c = |i: usize| {
                let b = &record[at + 4 * i..at + 4 * i + 4];
                f64::from(f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
            };
            let v = DVec3::new(c(0), c(1), c(2));
            if !v.is_finite() {
                return Err(format!("triangle {t}: vertex {v} is not finite"));
            }
            vertices.push(v);
        }
    }
    let triangles = (0..count as u32)
        .map(|t| [3 * t, 3 * t + 1, 3 * t + 2])
        .collect();
    Ok(TriangleMesh::new(vertices, triangles))
}

fn parse_ascii_stl(text: &str) -> Result<TriangleMesh, String> {
    let mut vertices = Vec::new();
    let mut in_facet = 0;
    let mut facet_line = 0;
    for (n, line) in text.lines().enumerate() {
        let n = n + 1;
        let mut words = line.split_whitespace();
        match words.next() {
            Some("vertex") => {
                if facet_line == 0 {
                    return Err(format!("line {n}: `vertex` outside a facet"));
                }
                let v = three_numbers(&mut words).map_err(|e| format!("line {n}: {e}"))?;
                vertices.push(v);
                in_facet += 1;
            }
            Some("facet") => {
                if facet_line != 0 {
                    return Err(format!(
                        "line {n}: a facet starts before the one at line {facet_line} ends"
                    ));
                }
                facet_line = n;
                in_facet = 0;
            }
            Some("endfacet") => {
                if in_facet != 3 {
                    return Err(format!(
                        "line {n}: the facet from line {facet_line} has {in_facet} vertices, not 3"
                    ));
                }
                facet_line = 0;
                if vertices.len() / 3 > MAX_TRIANGLES {
                    return Err(format!(
                        "line {n}: more than the {MAX_TRIANGLES} triangles a mesh may have"
                    ));
                }
            }
            Some("solid" | "endsolid" | "outer" | "endloop") | None => {}
            Some(other) => return Err(format!("line {n}: `{other}` is not an ASCII STL keyword")),
        }
    }
    if facet_line != 0 {
        return Err(format!(
            "the facet from line {facet_line} has no `endfacet` (truncated file?)"
        ));
    }
    let triangles = (0..(vertices.len() / 3) as u32)
        .map(|t| [3 * t, 3 * t + 1, 3 * t + 2])
        .collect();
    Ok(TriangleMesh::new(vertices, triangles))
}

fn three_numbers<'a>(words: &mut impl Iterator<Item = &'a str>) -> Result<DVec3, String> {
    let mut c = [0.0; 3];
    for x in &mut c {
        let w = words.next().ok_or("three coordinates expected")?;
        *x = w
            .parse::<f64>()
            .map_err(|_| format!("`{w}` is not a number"))?;
        if !x.is_finite() {
            return Err(format!("coordinate {w} is not finite"));
        }
    }
    Ok(DVec3::from(c))
}

/// Runs `f`, turning a panic into `None` without printing it. mesh-loader's Collada reader
/// panics on some malformed files (fuzzing found a `todo!()` for vertices that name another
/// mesh's source), and user data must never end a command with a panic. The panic hook is
/// global, so calls are serialised; meshes are read while a scene loads, before any work
/// starts on other threads.
fn without_panics<T>(f: impl FnOnce() -> T + std::panic::UnwindSafe) -> Option<T> {
    static HOOK: std::sync::Mutex<()> = std::sync::Mutex::new(());
    let _guard = HOOK
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    let previous = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let result = std::panic::catch_unwind(f);
    std::panic::set_hook(previous);
    result.ok()
}

/// Parses Collada (`.dae`) through the `mesh-loader` crate: every mesh of the file's visual
/// scene, placed by its nodes, in metres by the file's `<unit>`. `<up_axis>` is not applied,
/// as ROS's own loaders (MoveIt's geometric_shapes, RViz) do not apply it: descriptions are
/// drawn and checked in the coordinates the file holds.
pub(crate) fn parse_collada(bytes: &[u8]) -> Result<TriangleMesh, String> {
    // mesh-loader parses with roxmltree, whose recursion a deeply nested file overflows.
    ::xacro::check_xml_nesting(&String::from_utf8_lossy(bytes))?;
    let scene = without_panics(|| mesh_loader::collada::from_slice(bytes))
        .ok_or(
            "the Collada reader (mesh-loader) stopped at a construct it does not handle \
             (`todo!`, an unchecked index): convert the mesh to STL or OBJ",
        )?
        .map_err(|e| format!("not a readable Collada file: {e}"))?;
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    for mesh in &scene.meshes {
        let base = vertices.len();
        vertices.extend(
            mesh.vertices
                .iter()
                .map(|v| DVec3::new(f64::from(v[0]), f64::from(v[1]), f64::from(v[2]))),
        );
        for face in &mesh.faces {
            if let Some(&i) = face.iter().find(|&&i| i as usize >= mesh.vertices.len()) {
                return Err(format!(
                    "mesh `{}`: vertex {i} does not exist ({} vertices)",
                    mesh.name,
                    mesh.vertices.len()
                ));
            }
            triangles.push(face.map(|i| (base + i as usize) as u32));
        }
        if triangles.len() > MAX_TRIANGLES {
            return Err(format!(
                "more than the {MAX_TRIANGLES} triangles a mesh may have"
            ));
        }
    }
    if let Some(v) = vertices.iter().find(|v| !v.is_finite()) {
        return Err(format!("vertex {v} is not finite"));
    }
    Ok(TriangleMesh::new(vertices, triangles))
}

/// Parses Wavefront OBJ: `v` positions and `f` faces (`i`, `i/t`, `i//n`, `i/t/n`; negative
/// indices count back from the last vertex; polygons become fans). Other records (normals,
/// texture coordinates, groups, materials, lines, points) do not bear on collision.
pub(crate) fn parse_obj(bytes: &[u8]) -> Result<TriangleMesh, String> {
    // Comments and names may be in any encoding; the records that matter are ASCII.
    let text = String::from_utf8_lossy(bytes);
    let mut vertices = Vec::new();
    let mut faces: Vec<(usize, [i64; 3])> = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let n = n + 1;
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => {
                vertices.push(three_numbers(&mut words).map_err(|e| format!("line {n}: {e}"))?)
            }
            Some("f") => {
                let corners = words
                    .map(|w| {
                        let i = w.split('/').next().unwrap_or_default();
                        match i.parse::<i64>() {
                            Ok(0) | Err(_) => Err(format!(
                                "line {n}: `{w}` is not a vertex index (1-based, or negative)"
                            )),
                            // Relative to the vertices read so far: one before the first
                            // is refused here, as written (`-7`), not as what it resolves to.
                            Ok(i) if i < 0 && vertices.len() as i64 + i + 1 < 1 => Err(format!(
                                "line {n}: vertex index `{w}` reaches before the first vertex \
                                 ({} are read by this line)",
                                vertices.len()
                            )),
                            Ok(i) if i < 0 => Ok(vertices.len() as i64 + i + 1),
                            Ok(i) => Ok(i),
                        }
                    })
                    .collect::<Result<Vec<i64>, String>>()?;
                if corners.len() < 3 {
                    return Err(format!(
                        "line {n}: a face needs 3 vertices, this one has {}",
                        corners.len()
                    ));
                }
                for k in 1..corners.len() - 1 {
                    faces.push((n, [corners[0], corners[k], corners[k + 1]]));
                }
                if faces.len() > MAX_TRIANGLES {
                    return Err(format!(
                        "line {n}: more than the {MAX_TRIANGLES} triangles a mesh may have"
                    ));
                }
            }
            _ => {}
        }
    }
    let count = vertices.len() as i64;
    let triangles = faces
        .into_iter()
        .map(|(n, f)| {
            if let Some(i) = f.iter().find(|&&i| i < 1 || i > count) {
                return Err(format!(
                    "line {n}: vertex {i} does not exist (the file has {count} vertices)"
                ));
            }
            Ok(f.map(|i| (i - 1) as u32))
        })
        .collect::<Result<Vec<_>, String>>()?;
    Ok(TriangleMesh::new(vertices, triangles))
}

/// Writes a mesh as binary STL.
pub fn write_stl(path: &Path, mesh: &TriangleMesh) -> Result<()> {
    let triangles: Vec<stl_io::Triangle> = mesh
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = mesh.corners(*t);
            let n = (b - a).cross(c - a).normalize_or_zero();
            let v = |p: DVec3| stl_io::Vertex::new([p.x as f32, p.y as f32, p.z as f32]);
            stl_io::Triangle {
                normal: stl_io::Normal::new([n.x as f32, n.y as f32, n.z as f32]),
                vertices: [v(a), v(b), v(c)],
            }
        })
        .collect();
    let mut file = std::fs::File::create(path).map_err(|e| Error::io(path, e))?;
    stl_io::write_stl(&mut file, triangles.iter()).map_err(|e| Error::io(path, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `scale="1 -1 1"` reads as a mirrored copy of the file would: the same vertices, the
    /// faces reversed so that they face outward (a positive volume), for one mirror and for
    /// three; two mirrors are a rotation and keep the winding.
    #[test]
    fn a_negative_scale_mirrors_the_mesh_with_its_faces_outward() {
        let dir = tempfile::tempdir().unwrap();
        // An asymmetric, closed mesh: a box off its origin.
        let shape = TriangleMesh::cuboid(DVec3::new(0.5, 0.25, 1.0))
            .transformed(|v| v + DVec3::new(0.3, 0.7, -0.2));
        let file = dir.path().join("part.stl");
        write_stl(&file, &shape).unwrap();
        for scale in [
            DVec3::new(1.0, -1.0, 1.0),
            DVec3::new(-2.0, -1.0, -0.5),
            DVec3::new(-1.0, -1.0, 1.0),
        ] {
            let mirrored = load_mesh(&file, scale).unwrap();
            let mut copy = shape.transformed(|v| v * scale);
            if scale.x * scale.y * scale.z < 0.0 {
                for t in &mut copy.triangles {
                    t.swap(1, 2);
                }
            }
            let copy_file = dir.path().join("copy.stl");
            write_stl(&copy_file, &copy).unwrap();
            let from_copy = load_mesh(&copy_file, DVec3::ONE).unwrap();
            // The same faces with the same winding, whatever order the reader numbers the
            // vertices in: each face's corners (rounded to µm) from its least, in order.
            let faces = |m: &TriangleMesh| {
                let mut faces: Vec<Vec<[i64; 3]>> = m
                    .triangles
                    .iter()
                    .map(|t| {
                        let c: Vec<[i64; 3]> = m
                            .corners(*t)
                            .iter()
                            .map(|v| (*v * 1e6).round().to_array().map(|x| x as i64))
                            .collect();
                        let least = (0..3).min_by_key(|&i| c[i]).unwrap();
                        (0..3).map(|i| c[(least + i) % 3]).collect()
                    })
                    .collect();
                faces.sort();
                faces
            };
            assert_eq!(faces(&mirrored), faces(&from_copy), "{scale}");
            assert!(mirrored.is_closed());
            let volume = 8.0 * 0.5 * 0.25 * 1.0 * (scale.x * scale.y * scale.z).abs();
            assert!(
                (mirrored.signed_volume() - volume).abs() < 1e-6,
                "{scale}: {}",
                mirrored.signed_volume()
            );
        }
    }

    #[test]
    fn stl_binary_ascii_and_obj_read_the_same_closed_box() {
        let dir = tempfile::tempdir().unwrap();
        let cube = TriangleMesh::cuboid(DVec3::new(0.5, 0.25, 1.0));
        let bin = dir.path().join("box.stl");
        write_stl(&bin, &cube).unwrap();
        let ascii = dir.path().join("box_ascii.STL");
        let mut text = String::from("solid box\n");
        for t in &cube.triangles {
            text += "facet normal 0 0 0\nouter loop\n";
            for v in cube.corners(*t) {
                text += &format!("vertex {} {} {}\n", v.x, v.y, v.z);
            }
            text += "endloop\nendfacet\n";
        }
        text += "endsolid box\n";
        std::fs::write(&ascii, text).unwrap();
        let obj = dir.path().join("box.obj");
        let mut text = String::from("mtllib missing.mtl\no cube\n");
        for v in &cube.vertices {
            text += &format!("v {} {} {}\nvn 0 0 1\n", v.x, v.y, v.z);
        }
        text += "usemtl steel\n";
        for t in &cube.triangles {
            text += &format!("f {0}//1 {1}//1 {2}//1\n", t[0] + 1, t[1] + 1, t[2] + 1);
        }
        text += "l 1 2\n";
        std::fs::write(&obj, text).unwrap();
        for path in [&bin, &ascii, &obj] {
            let m = load_mesh(path, DVec3::new(2.0, 2.0, 2.0)).unwrap();
            assert_eq!(m.triangles.len(), 12, "{}", path.display());
            assert!(m.is_closed(), "{}", path.display());
            assert!((m.signed_volume() - 8.0).abs() < 1e-6, "{}", path.display());
        }
    }

    #[test]
    fn unknown_formats_and_garbage_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let ply = dir.path().join("m.ply");
        std::fs::write(&ply, "ply\n").unwrap();
        let err = load_mesh(&ply, DVec3::ONE).unwrap_err().to_string();
        assert!(err.contains("unsupported mesh format"), "{err}");
        let dae = dir.path().join("m.dae");
        std::fs::write(&dae, "<COLLADA/>").unwrap();
        assert!(load_mesh(&dae, DVec3::ONE).is_err());
        let bad = dir.path().join("bad.stl");
        std::fs::write(&bad, [1u8, 2, 3]).unwrap();
        assert!(load_mesh(&bad, DVec3::ONE).is_err());
    }

    #[test]
    fn binary_stl_is_known_by_its_size_whatever_its_header_says() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("box.stl");
        write_stl(&path, &TriangleMesh::cuboid(DVec3::ONE)).unwrap();
        let mut bytes = std::fs::read(&path).unwrap();
        bytes[..12].copy_from_slice(b"solid part\n ");
        assert_eq!(parse_stl(&bytes).unwrap().triangles.len(), 12);
        let e = parse_stl(&bytes[..bytes.len() - 7]).unwrap_err();
        assert!(
            e.contains("declares 12 triangles") || e.contains("not text"),
            "{e}"
        );
        bytes[..12].copy_from_slice(b"binary part ");
        let e = parse_stl(&bytes[..bytes.len() - 7]).unwrap_err();
        assert!(e.contains("684 bytes") && e.contains("677"), "{e}");
        let mut huge = vec![0u8; 84];
        huge[80..84].copy_from_slice(&u32::MAX.to_le_bytes());
        let e = parse_stl(&huge).unwrap_err();
        assert!(e.contains("declares 4294967295 triangles"), "{e}");
    }

    #[test]
    fn text_mesh_errors_name_their_line() {
        let stl = "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 x 0\n";
        let e = parse_stl(stl.as_bytes()).unwrap_err();
        assert!(e.starts_with("line 5") && e.contains("`x`"), "{e}");
        let stl = "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nendloop\nendfacet\n";
        let e = parse_stl(stl.as_bytes()).unwrap_err();
        assert!(e.starts_with("line 6") && e.contains("1 vertices"), "{e}");
        let stl = "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n";
        assert!(parse_stl(stl.as_bytes()).unwrap_err().contains("truncated"));
        let e = parse_obj(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n").unwrap_err();
        assert!(
            e.starts_with("line 4") && e.contains("vertex 4 does not exist"),
            "{e}"
        );
        let e = parse_obj(b"v 0 0 0\nv 1 nan 0\n").unwrap_err();
        assert!(e.starts_with("line 2"), "{e}");
        let e = parse_obj(b"v 0 0 0\nf 1 1\n").unwrap_err();
        assert!(e.starts_with("line 2") && e.contains("needs 3"), "{e}");
        let quad = parse_obj(b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf -4/1/1 -3 -2//3 -1\n");
        assert_eq!(quad.unwrap().triangles.len(), 2);
    }

    /// A cube of edge 100 in centimetres (`<unit meter="0.01">`), Y up, as Collada.
    pub(crate) fn collada_cube() -> String {
        let cube = TriangleMesh::cuboid(DVec3::splat(50.0));
        let positions: Vec<String> = cube
            .vertices
            .iter()
            .map(|v| format!("{} {} {}", v.x, v.y, v.z))
            .collect();
        let indices: Vec<String> = cube
            .triangles
            .iter()
            .map(|t| format!("{} {} {}", t[0], t[1], t[2]))
            .collect();
        format!(
            r##"<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="centimeter" meter="0.01"/><up_axis>Y_UP</up_axis></asset>
  <library_geometries>
    <geometry id="cube" name="cube"><mesh>
      <source id="cube-pos"><float_array id="cube-pos-array" count="{n3}">{pos}</float_array>
        <technique_common><accessor source="#cube-pos-array" count="{n}" stride="3">
          <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
        </accessor></technique_common></source>
      <vertices id="cube-vtx"><input semantic="POSITION" source="#cube-pos"/></vertices>
      <triangles count="{t}"><input semantic="VERTEX" source="#cube-vtx" offset="0"/><p>{idx}</p></triangles>
    </mesh></geometry>
  </library_geometries>
  <library_visual_scenes><visual_scene id="scene"><node id="n"><instance_geometry url="#cube"/></node></visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#scene"/></scene>
</COLLADA>
"##,
            n = cube.vertices.len(),
            n3 = 3 * cube.vertices.len(),
            pos = positions.join(" "),
            t = cube.triangles.len(),
            idx = indices.join(" "),
        )
    }

    #[test]
    fn collada_is_read_in_metres_by_its_unit_and_without_its_up_axis() {
        let dir = tempfile::tempdir().unwrap();
        let dae = dir.path().join("cube.dae");
        std::fs::write(&dae, collada_cube()).unwrap();
        let m = load_mesh(&dae, DVec3::ONE).unwrap();
        assert_eq!(m.triangles.len(), 12);
        assert!(m.is_closed());
        let max = m.vertices.iter().fold(DVec3::ZERO, |a, v| a.max(*v));
        assert!(
            (max - DVec3::splat(0.5)).abs().max_element() < 1e-6,
            "{max}"
        );
        assert!((m.signed_volume() - 1.0).abs() < 1e-6);
        // Found by fuzzing: vertices naming a source that is not theirs made mesh-loader
        // reach a `todo!()`; it must be an error.
        let bad = collada_cube().replace("source=\"#cube-vtx\"", "source=\"#other\"");
        let e = parse_collada(bad.as_bytes()).unwrap_err();
        assert!(e.contains("does not handle"), "{e}");
    }
}
