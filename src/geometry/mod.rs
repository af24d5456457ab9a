//! Geometry: the shapes a link is made of, the point clouds sampled from them, and axis-aligned
//! boxes. Everything here lives in one frame and knows nothing of joints or grids.

mod aabb;
mod hull;
mod mesh;
mod piece;
mod sampling;
mod tree;
mod triangle;

pub use aabb::Aabb;
pub use mesh::TriangleMesh;
pub use piece::{Piece, GJK_TOLERANCE};
pub(crate) use sampling::sample;
pub use sampling::{covering_radius_bound, estimate_points, Sampling};
pub use tree::{PieceTree, PointTree, Primitive, Proximity, SphereTree, HULL_TOLERANCE};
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

/// Sides of a regular polygon circumscribed about a circle of `radius` whose corners stay
/// within [`PRIMITIVE_CHORD_ERROR`] of the circle: `r (1 / cos(pi / n) - 1) <= e`.
fn segments(radius: f64) -> u32 {
    let half_angle = (radius / (radius + PRIMITIVE_CHORD_ERROR))
        .clamp(-1.0, 1.0)
        .acos();
    ((std::f64::consts::PI / half_angle).ceil() as u32).clamp(8, 4096)
}

/// Meridians of a UV sphere whose circumscribed version reaches at most twice
/// [`PRIMITIVE_CHORD_ERROR`] outside the sphere: a facet's corners and its plane differ by
/// about the chord error of its wider side and its ring spacing together.
fn sphere_segments(radius: f64) -> u32 {
    let half_angle = (radius / (radius + PRIMITIVE_CHORD_ERROR / 2.0))
        .clamp(-1.0, 1.0)
        .acos();
    ((std::f64::consts::PI / half_angle).ceil() as u32).clamp(8, 4096)
}

/// A mesh whose facets all lie at least `radius` from the origin: `mesh` scaled about the
/// origin until its nearest facet plane is `radius` away. For a convex mesh around the
/// origin that makes it hold the ball of `radius`.
fn circumscribed(mesh: TriangleMesh, radius: f64) -> TriangleMesh {
    let nearest_plane = mesh
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = mesh.corners(*t);
            let normal = (b - a).cross(c - a).normalize_or_zero();
            normal.dot(a).abs()
        })
        .filter(|h| *h > 0.0)
        .fold(f64::INFINITY, f64::min);
    let scale = if nearest_plane.is_finite() {
        radius / nearest_plane
    } else {
        1.0
    };
    mesh.transformed(|v| v * scale.max(1.0))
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

/// How far (m) the meshes of curved primitives ([`Shape::surface_triangles`], for pictures
/// and for tests against exact distances) reach outside the true surface: they circumscribe
/// it (cylinders by prisms whose sides are tangent to it, spheres by polyhedra whose facets
/// are), so a distance measured to them is never longer than the true one, and at most this
/// much shorter for a cylinder, twice this for a sphere.
pub const PRIMITIVE_CHORD_ERROR: f64 = 5e-5;

impl Shape {
    /// The shape's surface as triangles, for pictures: meshes as they are, boxes exactly,
    /// cylinders and spheres by meshes that hold them and reach at most [`PRIMITIVE_CHORD_ERROR`] (twice
    /// that for a sphere) outside them.
    pub fn surface_triangles(&self) -> Vec<[DVec3; 3]> {
        let mesh = match self {
            Shape::Mesh(m) => return m.triangles.iter().map(|t| m.corners(*t)).collect(),
            Shape::Cuboid { half_extents } => TriangleMesh::cuboid(*half_extents),
            Shape::Cylinder {
                radius,
                half_length,
            } => {
                let n = segments(*radius);
                // Corners at r / cos(pi / n): the sides touch the cylinder.
                let corner = radius / (std::f64::consts::PI / f64::from(n)).cos();
                TriangleMesh::cylinder(corner, *half_length, n)
            }
            Shape::Sphere { radius } => circumscribed(
                TriangleMesh::sphere(*radius, sphere_segments(*radius)),
                *radius,
            ),
        };
        mesh.triangles.iter().map(|t| mesh.corners(*t)).collect()
    }

    /// The shape as the surface method measures it: a mesh's triangles (a surface), a
    /// primitive whole (a solid).
    pub fn pieces(&self) -> Vec<Piece> {
        match self {
            Shape::Mesh(m) => m
                .triangles
                .iter()
                .map(|t| Piece::Triangle(m.corners(*t)))
                .collect(),
            Shape::Cuboid { half_extents: h } => vec![Piece::Cuboid {
                centre: DVec3::ZERO,
                half_axes: [DVec3::X * h.x, DVec3::Y * h.y, DVec3::Z * h.z],
            }],
            Shape::Cylinder {
                radius,
                half_length,
            } => vec![Piece::Cylinder {
                ends: [DVec3::Z * -*half_length, DVec3::Z * *half_length],
                radius: *radius,
            }],
            Shape::Sphere { radius } => vec![Piece::Sphere {
                centre: DVec3::ZERO,
                radius: *radius,
            }],
        }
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Each facet's outward distance from the origin, and whether every vertex lies on the
    /// inner side of every facet plane (the mesh is convex).
    fn facet_planes(triangles: &[[DVec3; 3]], check_convexity: bool) -> (Vec<(DVec3, f64)>, bool) {
        let planes: Vec<(DVec3, f64)> = triangles
            .iter()
            .map(|[a, b, c]| {
                let n = (*b - *a).cross(*c - *a).normalize();
                (n, n.dot(*a))
            })
            .collect();
        let convex = !check_convexity
            || planes
                .iter()
                .all(|(n, h)| triangles.iter().flatten().all(|v| n.dot(*v) <= h + 1e-12));
        (planes, convex)
    }

    #[test]
    fn curved_primitives_are_meshed_around_the_true_surface_within_the_stated_error() {
        // Larger radii need finer meshes, whose all-pairs convexity check is slow: the
        // small ones are checked for convexity, all for containment and reach.
        for radius in [0.002, 0.05, 0.3, 2.0] {
            let small = radius < 0.1;
            let sphere = Shape::Sphere { radius }.surface_triangles();
            let (planes, convex) = facet_planes(&sphere, small);
            assert!(convex, "sphere {radius}");
            // Every facet plane at least `radius` out: the ball is inside.
            assert!(
                planes.iter().all(|(_, h)| *h >= radius * (1.0 - 1e-12)),
                "sphere {radius}"
            );
            let reach = sphere
                .iter()
                .flatten()
                .map(|v| v.length())
                .fold(0.0, f64::max);
            assert!(
                reach - radius <= 2.0 * PRIMITIVE_CHORD_ERROR,
                "sphere {radius}: {reach}"
            );

            let half_length = 0.4;
            let cylinder = Shape::Cylinder {
                radius,
                half_length,
            }
            .surface_triangles();
            let (planes, convex) = facet_planes(&cylinder, small);
            assert!(convex, "cylinder {radius}");
            for (n, h) in planes {
                // Side facets at least `radius` from the axis, caps at the half length.
                let bound = if n.z.abs() > 0.5 { half_length } else { radius };
                assert!(h >= bound * (1.0 - 1e-12), "cylinder {radius}: {n} {h}");
            }
            let reach = cylinder
                .iter()
                .flatten()
                .map(|v| v.truncate().length())
                .fold(0.0, f64::max);
            assert!(
                reach - radius <= PRIMITIVE_CHORD_ERROR * (1.0 + 1e-9),
                "cylinder {radius}: {reach}"
            );
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::test_runner::Config::with_cases(24))]
        /// Exact primitive distances against fine meshes of the primitives, which hold them
        /// and reach at most the stated error outside: the exact distance is never below the
        /// meshes' and above it by at most that reach. Sphere against sphere and cylinder, and
        /// cylinder against cylinder (GJK).
        #[test]
        fn primitive_distances_agree_with_fine_meshes(
            r1 in 0.01f64..0.2, r2 in 0.01f64..0.2, half_length in 0.02f64..0.5,
            x in -1.0f64..1.0, y in -1.0f64..1.0, z in -1.0f64..1.0,
            roll in -3.0f64..3.0, pitch in -3.0f64..3.0,
        ) {
            let offset = DVec3::new(x, y, z);
            let pose = glam::DAffine3::from_rotation_translation(
                glam::DQuat::from_euler(glam::EulerRot::XYZ, roll, pitch, 0.0),
                offset,
            );
            let mesh = |shape: &Shape| {
                let triangles: Vec<Piece> =
                    shape.surface_triangles().into_iter().map(Piece::Triangle).collect();
                PieceTree::new(&triangles)
            };
            let sphere = Shape::Sphere { radius: r1 };
            let other_sphere = Shape::Sphere { radius: r2 };
            let cylinder = Shape::Cylinder { radius: r2, half_length };
            let moved_cylinder = Shape::Cylinder { radius: r1, half_length: half_length / 2.0 };
            let e = PRIMITIVE_CHORD_ERROR;
            for (moved, fixed, reach) in [
                (&sphere, &other_sphere, 4.0 * e),
                (&sphere, &cylinder, 3.0 * e),
                (&moved_cylinder, &cylinder, 2.0 * e),
            ] {
                let exact = PieceTree::new(&moved.pieces()).min_distance(&PieceTree::new(&fixed.pieces()), &pose);
                proptest::prop_assume!(exact > 1e-3);
                let meshed = mesh(moved).min_distance(&mesh(fixed), &pose);
                proptest::prop_assert!(meshed <= exact + GJK_TOLERANCE, "meshes {meshed} > exact {exact}");
                proptest::prop_assert!(meshed >= exact - reach - 1e-12, "meshes {meshed} far below {exact}");
            }
        }
    }
}
