//! Geometry: the shapes a link is made of, the point clouds sampled from them, and axis-aligned
//! boxes. Everything here lives in one frame and knows nothing of joints or grids.

mod aabb;
mod mesh;
mod sampling;
mod tree;

pub use aabb::Aabb;
pub use mesh::TriangleMesh;
pub use sampling::{covering_radius_bound, sample, Sampling};
pub use tree::{PointTree, Proximity};

use glam::DVec3;
use std::sync::Arc;

/// Squared distance between two points: the one formula every engine decides with, so that
/// all make the same decision at the boundary.
#[inline]
pub fn squared_distance(p: DVec3, q: DVec3) -> f64 {
    let d = p - q;
    d.x * d.x + d.y * d.y + d.z * d.z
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

impl Shape {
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
