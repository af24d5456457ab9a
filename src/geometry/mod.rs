//! Geometry: the shapes a link is made of, the point clouds sampled from them, and axis-aligned
//! boxes. Everything here lives in one frame and knows nothing of joints or grids.

mod aabb;
mod mesh;
mod sampling;
mod tree;
mod triangle;

pub use aabb::Aabb;
pub use mesh::TriangleMesh;
pub use sampling::{covering_radius_bound, estimate_points, sample, Sampling};
pub use tree::{PointTree, Primitive, Proximity, SphereTree, TriangleTree};
pub use triangle::triangle_squared_distance;

use glam::DVec3;
use std::sync::Arc;

/// Squared distance between two points: the one formula every engine decides with, so that
/// all make the same decision at the boundary.
#[inline]
pub fn squared_distance(p: DVec3, q: DVec3) -> f64 {
    let d = p - q;
    d.x * d.x + d.y * d.y + d.z * d.z
}

/// Sides of a regular polygon inscribed in a circle of `radius` whose edges stay within
/// [`PRIMITIVE_CHORD_ERROR`] of the circle: `r (1 - cos(pi / n)) <= e`.
fn segments(radius: f64) -> u32 {
    let half_angle = (1.0 - PRIMITIVE_CHORD_ERROR / radius)
        .clamp(-1.0, 1.0)
        .acos();
    ((std::f64::consts::PI / half_angle).ceil() as u32).clamp(8, 4096)
}

/// A collision shape in its own frame, as URDF describes it.
#[derive(Debug, Clone)]
pub enum Shape {
    /// A box centred on the origin, given by its half extents.
    Cuboid {
        /// Half extents along x, y and z (m).
        half_extents: DVec3,
    },
    /// A cylinder centred on the origin with its axis along z.
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Half of the length along z (m).
        half_length: f64,
    },
    /// A sphere centred on the origin.
    Sphere {
        /// Radius (m).
        radius: f64,
    },
    /// A triangle mesh, already scaled.
    Mesh(Arc<TriangleMesh>),
}

/// Chordal error (m) of the meshes the surface method uses for curved primitives: vertices
/// lie on the true surface, cylinder facets at most this far inside it, sphere facets at most
/// twice this.
pub const PRIMITIVE_CHORD_ERROR: f64 = 5e-5;

impl Shape {
    /// The shape's surface as triangles: meshes as they are, boxes exactly, cylinders and
    /// spheres with facets within [`PRIMITIVE_CHORD_ERROR`] of the true surface.
    pub fn surface_triangles(&self) -> Vec<[DVec3; 3]> {
        let mesh = match self {
            Shape::Mesh(m) => return m.triangles.iter().map(|t| m.corners(*t)).collect(),
            Shape::Cuboid { half_extents } => TriangleMesh::cuboid(*half_extents),
            Shape::Cylinder {
                radius,
                half_length,
            } => TriangleMesh::cylinder(*radius, *half_length, segments(*radius)),
            Shape::Sphere { radius } => TriangleMesh::sphere(*radius, segments(*radius)),
        };
        mesh.triangles.iter().map(|t| mesh.corners(*t)).collect()
    }

    /// The axis-aligned box that holds the shape.
    pub fn aabb(&self) -> Aabb {
        match self {
            Shape::Cuboid { half_extents } => Aabb::new(-*half_extents, *half_extents),
            Shape::Cylinder {
                radius,
                half_length,
            } => {
                let h = DVec3::new(*radius, *radius, *half_length);
                Aabb::new(-h, h)
            }
            Shape::Sphere { radius } => Aabb::new(DVec3::splat(-radius), DVec3::splat(*radius)),
            Shape::Mesh(mesh) => Aabb::from_points(&mesh.vertices).expect("meshes have vertices"),
        }
    }
}
