use glam::DVec3;
use std::collections::HashMap;

/// A triangle mesh with shared vertices, in metres.
#[derive(Debug, Clone)]
pub struct TriangleMesh {
    /// Vertex positions.
    pub vertices: Vec<DVec3>,
    /// Triangles as indices into `vertices`, counter-clockwise seen from outside for closed meshes.
    pub triangles: Vec<[u32; 3]>,
}

impl TriangleMesh {
    /// A mesh from triangle soup or indexed data. Vertices with bit-identical coordinates are
    /// merged (STL repeats every vertex per triangle), so that closedness can be judged.
    pub fn new(vertices: Vec<DVec3>, triangles: Vec<[u32; 3]>) -> Self {
        let mut index_of: HashMap<[u64; 3], u32> = HashMap::new();
        let mut merged = Vec::new();
        let remap: Vec<u32> = vertices
            .iter()
            .map(|v| {
                let key = [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()];
                *index_of.entry(key).or_insert_with(|| {
                    merged.push(*v);
                    (merged.len() - 1) as u32
                })
            })
            .collect();
        let triangles = triangles
            .into_iter()
            .map(|t| t.map(|i| remap[i as usize]))
            .collect();
        TriangleMesh {
            vertices: merged,
            triangles,
        }
    }

    /// The three corners of triangle `t`.
    pub fn corners(&self, t: [u32; 3]) -> [DVec3; 3] {
        t.map(|i| self.vertices[i as usize])
    }

    /// Whether every edge is shared by exactly two triangles, i.e. the mesh bounds a solid.
    pub fn is_closed(&self) -> bool {
        let mut uses: HashMap<(u32, u32), u32> = HashMap::new();
        for t in &self.triangles {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                *uses.entry((a.min(b), a.max(b))).or_default() += 1;
            }
        }
        !uses.is_empty() && uses.values().all(|&n| n == 2)
    }

    /// Signed enclosed volume: positive when the triangles face outwards.
    pub fn signed_volume(&self) -> f64 {
        self.triangles
            .iter()
            .map(|t| {
                let [a, b, c] = self.corners(*t);
                a.dot(b.cross(c)) / 6.0
            })
            .sum()
    }

    /// The same mesh with every triangle turned round.
    pub fn flipped(&self) -> Self {
        TriangleMesh {
            vertices: self.vertices.clone(),
            triangles: self.triangles.iter().map(|t| [t[0], t[2], t[1]]).collect(),
        }
    }

    /// A closed box mesh with the given half extents, two triangles per face.
    pub fn cuboid(half: DVec3) -> Self {
        let v: Vec<DVec3> = (0..8)
            .map(|i| {
                DVec3::new(
                    if i & 1 == 0 { -half.x } else { half.x },
                    if i & 2 == 0 { -half.y } else { half.y },
                    if i & 4 == 0 { -half.z } else { half.z },
                )
            })
            .collect();
        let quads = [
            [0, 2, 3, 1], // -z
            [4, 5, 7, 6], // +z
            [0, 1, 5, 4], // -y
            [2, 6, 7, 3], // +y
            [0, 4, 6, 2], // -x
            [1, 3, 7, 5], // +x
        ];
        let triangles = quads
            .iter()
            .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
            .collect();
        TriangleMesh::new(v, triangles)
    }

    /// A closed prism approximating a cylinder along z, with `segments` sides.
    pub fn cylinder(radius: f64, half_length: f64, segments: u32) -> Self {
        let mut v = Vec::new();
        for k in 0..segments {
            let a = std::f64::consts::TAU * f64::from(k) / f64::from(segments);
            let (s, c) = a.sin_cos();
            v.push(DVec3::new(radius * c, radius * s, -half_length));
            v.push(DVec3::new(radius * c, radius * s, half_length));
        }
        let bottom = v.len() as u32;
        v.push(DVec3::new(0.0, 0.0, -half_length));
        v.push(DVec3::new(0.0, 0.0, half_length));
        let top = bottom + 1;
        let mut t = Vec::new();
        for k in 0..segments {
            let (b0, t0) = (2 * k, 2 * k + 1);
            let (b1, t1) = (2 * ((k + 1) % segments), 2 * ((k + 1) % segments) + 1);
            t.push([b0, b1, t1]);
            t.push([b0, t1, t0]);
            t.push([bottom, b1, b0]);
            t.push([top, t0, t1]);
        }
        TriangleMesh::new(v, t)
    }

    /// A closed UV sphere with `segments` meridians and `segments / 2` rings of facets, its
    /// vertices on the sphere.
    pub fn sphere(radius: f64, segments: u32) -> Self {
        let rings = (segments / 2).max(2);
        let mut v = vec![DVec3::new(0.0, 0.0, radius)];
        for i in 1..rings {
            let phi = std::f64::consts::PI * f64::from(i) / f64::from(rings);
            for k in 0..segments {
                let a = std::f64::consts::TAU * f64::from(k) / f64::from(segments);
                v.push(radius * DVec3::new(phi.sin() * a.cos(), phi.sin() * a.sin(), phi.cos()));
            }
        }
        v.push(DVec3::new(0.0, 0.0, -radius));
        let south = v.len() as u32 - 1;
        let at = |ring: u32, k: u32| 1 + (ring - 1) * segments + k % segments;
        let mut t = Vec::new();
        for k in 0..segments {
            t.push([0, at(1, k), at(1, k + 1)]);
            for ring in 1..rings - 1 {
                let (a, b, c, d) = (
                    at(ring, k),
                    at(ring + 1, k),
                    at(ring + 1, k + 1),
                    at(ring, k + 1),
                );
                t.push([a, b, c]);
                t.push([a, c, d]);
            }
            t.push([south, at(rings - 1, k + 1), at(rings - 1, k)]);
        }
        TriangleMesh::new(v, t)
    }

    /// The mesh with every vertex moved by `f`.
    pub fn transformed(&self, f: impl Fn(DVec3) -> DVec3) -> Self {
        TriangleMesh {
            vertices: self.vertices.iter().map(|v| f(*v)).collect(),
            triangles: self.triangles.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn generated_solids_are_closed_and_outward() {
        let b = TriangleMesh::cuboid(DVec3::new(1.0, 2.0, 3.0));
        assert!(b.is_closed());
        assert!((b.signed_volume() - 48.0).abs() < 1e-12);
        let c = TriangleMesh::cylinder(1.0, 1.0, 64);
        assert!(c.is_closed());
        let prism_area = 0.5 * 64.0 * (std::f64::consts::TAU / 64.0).sin();
        assert!((c.signed_volume() - 2.0 * prism_area).abs() < 1e-9);
        assert!(b.flipped().signed_volume() < 0.0);
    }

    #[test]
    fn uv_sphere_is_closed_outward_and_on_the_sphere() {
        let s = TriangleMesh::sphere(0.5, 24);
        assert!(s.is_closed());
        assert!(s.signed_volume() > 0.0);
        assert!(s.vertices.iter().all(|v| (v.length() - 0.5).abs() < 1e-12));
    }

    #[test]
    fn an_open_mesh_is_not_closed() {
        let mut b = TriangleMesh::cuboid(DVec3::ONE);
        b.triangles.pop();
        assert!(!b.is_closed());
    }
}
