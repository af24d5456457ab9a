//! Mesh files: binary and ASCII STL (stl_io) and Wavefront OBJ (tobj).

use crate::geometry::TriangleMesh;
use crate::{Error, Result};
use glam::DVec3;
use std::path::Path;

/// Reads an STL or OBJ file into a mesh, scaled per axis.
pub fn load_mesh(path: &Path, scale: DVec3) -> Result<TriangleMesh> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let mesh = match ext.as_deref() {
        Some("stl") => load_stl(path)?,
        Some("obj") => load_obj(path)?,
        other => {
            return Err(Error::Mesh {
                path: path.into(),
                message: format!(
                    "unsupported mesh format {}: use STL or OBJ",
                    other.map_or("(no extension)".to_string(), |e| format!("`.{e}`"))
                ),
            })
        }
    };
    if mesh.triangles.is_empty() {
        return Err(Error::Mesh {
            path: path.into(),
            message: "the mesh has no triangles".into(),
        });
    }
    if let Some(bad) = mesh.vertices.iter().find(|v| !v.is_finite()) {
        return Err(Error::Mesh {
            path: path.into(),
            message: format!("vertex {bad} is not finite"),
        });
    }
    Ok(mesh.transformed(|v| v * scale))
}

fn load_stl(path: &Path) -> Result<TriangleMesh> {
    let mut file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let stl = stl_io::read_stl(&mut file).map_err(|e| Error::Mesh {
        path: path.into(),
        message: format!("not a readable STL file: {e}"),
    })?;
    let vertices = stl
        .vertices
        .iter()
        .map(|v| DVec3::new(f64::from(v[0]), f64::from(v[1]), f64::from(v[2])))
        .collect();
    let triangles = stl
        .faces
        .iter()
        .map(|f| f.vertices.map(|i| i as u32))
        .collect();
    Ok(TriangleMesh::new(vertices, triangles))
}

fn load_obj(path: &Path) -> Result<TriangleMesh> {
    if !path.exists() {
        return Err(Error::io(
            path,
            std::io::Error::from(std::io::ErrorKind::NotFound),
        ));
    }
    let options = tobj::LoadOptions {
        triangulate: true,
        ignore_points: true,
        ignore_lines: true,
        ..Default::default()
    };
    // Materials are irrelevant to collision; a missing .mtl file only fails that part.
    let (models, _materials) = tobj::load_obj(path, &options).map_err(|e| Error::Mesh {
        path: path.into(),
        message: format!("not a readable OBJ file: {e}"),
    })?;
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    for model in &models {
        let base = vertices.len() as u32;
        vertices.extend(
            model
                .mesh
                .positions
                .chunks_exact(3)
                .map(|p| DVec3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2]))),
        );
        triangles.extend(
            model
                .mesh
                .indices
                .chunks_exact(3)
                .map(|t| [base + t[0], base + t[1], base + t[2]]),
        );
    }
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
        let dae = dir.path().join("m.dae");
        std::fs::write(&dae, "<COLLADA/>").unwrap();
        let err = load_mesh(&dae, DVec3::ONE).unwrap_err().to_string();
        assert!(err.contains("unsupported mesh format"), "{err}");
        let bad = dir.path().join("bad.stl");
        std::fs::write(&bad, [1u8, 2, 3]).unwrap();
        assert!(load_mesh(&bad, DVec3::ONE).is_err());
    }
}
