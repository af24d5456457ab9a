//! The surface method, the paper's second way: a pair collides when the minimum distance
//! between the two bodies' collision surfaces is at most delta. Bodies are hollow, as the
//! paper's clearance measures them; with `solid`, a body wholly inside a closed other also
//! collides (a point-in-mesh test), which matters only when one body can be swallowed by
//! another without their surfaces ever coming within delta.
//!
//! [`SurfaceReference`] decides by brute force over all triangle pairs; the fast engine's
//! surface mode must give its answers.

use super::{CollisionEngine, PairReport, QueryReport};
use crate::geometry::{Primitive, TriangleMesh, TriangleTree};
use crate::scene::{Body, Scene};
use glam::{DAffine3, DVec3};
use parry3d_f64::query::PointQuery;

/// A body's collision surface as triangles in its link's frame. (Bisecting long triangles so
/// that the trees prune better was measured on the example and made it slower: more
/// triangle pairs near contact cost more than the looser spheres.)
pub fn body_triangles(body: &Body) -> Vec<[DVec3; 3]> {
    body.shapes
        .iter()
        .flat_map(|s| {
            s.shape
                .surface_triangles()
                .into_iter()
                .map(|t| t.placed(&s.origin))
        })
        .collect()
}

/// Point-in-mesh tests for bodies whose surfaces are closed.
pub struct Solids {
    meshes: Vec<Option<parry3d_f64::shape::TriMesh>>,
}

impl Solids {
    /// Inside tests for every body whose triangles close up (others never contain anything).
    pub fn new(triangles: &[Vec<[DVec3; 3]>]) -> Self {
        let meshes = triangles
            .iter()
            .map(|tris| {
                let vertices: Vec<DVec3> = tris.iter().flatten().copied().collect();
                let indices = (0..tris.len() as u32)
                    .map(|k| [3 * k, 3 * k + 1, 3 * k + 2])
                    .collect();
                let mesh = TriangleMesh::new(vertices, indices);
                if !mesh.is_closed() {
                    return None;
                }
                let mesh = if mesh.signed_volume() < 0.0 {
                    mesh.flipped()
                } else {
                    mesh
                };
                parry3d_f64::shape::TriMesh::with_flags(
                    mesh.vertices,
                    mesh.triangles,
                    parry3d_f64::shape::TriMeshFlags::ORIENTED,
                )
                .ok()
            })
            .collect();
        Solids { meshes }
    }

    /// Whether body `a` (first corner `corner_a`, placed by `pose_a`) lies inside body `b`
    /// (placed by `pose_b`), or the other way round. Meaningful when the surfaces do not meet:
    /// then one corner tells for the whole body.
    pub fn either_inside(
        &self,
        (a, corner_a, pose_a): (usize, DVec3, &DAffine3),
        (b, corner_b, pose_b): (usize, DVec3, &DAffine3),
    ) -> bool {
        let inside = |body: usize, corner: DVec3, from: &DAffine3, to: &DAffine3| {
            self.meshes[body].as_ref().is_some_and(|m| {
                m.contains_local_point((to.inverse() * *from).transform_point3(corner))
            })
        };
        inside(b, corner_a, pose_a, pose_b) || inside(a, corner_b, pose_b, pose_a)
    }
}

/// Brute force over all triangle pairs, in each pair's frame.
pub struct SurfaceReference<'s> {
    scene: &'s Scene,
    triangles: Vec<Vec<[DVec3; 3]>>,
    solids: Option<Solids>,
    /// For queries' distances: brute force over 6,400 x 6,400 triangles takes seconds.
    trees: Vec<TriangleTree>,
}

impl<'s> SurfaceReference<'s> {
    /// An engine for `scene`; `solid` counts a body inside another as a collision.
    pub fn new(scene: &'s Scene, solid: bool) -> Self {
        let triangles: Vec<_> = scene.bodies.iter().map(body_triangles).collect();
        let solids = solid.then(|| Solids::new(&triangles));
        let trees = triangles.iter().map(|t| TriangleTree::new(t)).collect();
        SurfaceReference {
            scene,
            triangles,
            solids,
            trees,
        }
    }

    fn poses(&self, pair: usize, q: &[f64]) -> (DAffine3, DAffine3) {
        let p = &self.scene.pairs[pair];
        let tree = &self.scene.tree;
        (tree.pose_along(&p.path_a, q), tree.pose_along(&p.path_b, q))
    }

    /// Whether pair `pair` collides at these poses: some pair of placed triangles
    /// within delta, or (solid) one body inside the other.
    fn collides_pair(&self, pair: usize, pose_a: &DAffine3, pose_b: &DAffine3) -> bool {
        let p = &self.scene.pairs[pair];
        let (pose_a, pose_b) = (*pose_a, *pose_b);
        let placed = |body: usize, pose: &DAffine3| -> Vec<[DVec3; 3]> {
            self.triangles[body]
                .iter()
                .map(|t| t.placed(pose))
                .collect()
        };
        let (ta, tb) = (placed(p.a, &pose_a), placed(p.b, &pose_b));
        let delta2 = self.scene.safe_distance * self.scene.safe_distance;
        let best = ta
            .iter()
            .flat_map(|s| tb.iter().map(move |t| s.squared_distance(t)))
            .fold(f64::INFINITY, f64::min);
        best <= delta2
            || self.solids.as_ref().is_some_and(|solids| {
                let (Some(ca), Some(cb)) =
                    (self.triangles[p.a].first(), self.triangles[p.b].first())
                else {
                    return false;
                };
                solids.either_inside((p.a, ca[0], &pose_a), (p.b, cb[0], &pose_b))
            })
    }

    /// Every checked pair's surface distance and collision flag at `config` (task units).
    /// Distances come from the triangle trees (exact, computed in the second body's frame);
    /// flags are the brute-force decisions.
    pub fn query(&self, config: &[f64]) -> QueryReport {
        let mut q = Vec::new();
        self.scene.joint_values(config, &mut q);
        let pairs: Vec<PairReport> = (0..self.scene.pairs.len())
            .map(|k| {
                let p = &self.scene.pairs[k];
                let (pose_a, pose_b) = self.poses(k, &q);
                let distance =
                    self.trees[p.a].min_distance(&self.trees[p.b], &(pose_b.inverse() * pose_a));
                PairReport {
                    a: self.scene.bodies[p.a].name.clone(),
                    b: self.scene.bodies[p.b].name.clone(),
                    distance,
                    collision: self.collides_pair(k, &pose_a, &pose_b),
                }
            })
            .collect();
        QueryReport {
            config: config.to_vec(),
            collision: pairs.iter().any(|p| p.collision),
            pairs,
        }
    }
}

impl CollisionEngine for SurfaceReference<'_> {
    type Scratch = Vec<f64>;

    fn scratch(&self) -> Vec<f64> {
        Vec::new()
    }

    fn collides(&self, config: &[f64], q: &mut Vec<f64>) -> bool {
        self.scene.joint_values(config, q);
        (0..self.scene.pairs.len()).any(|k| {
            let (pose_a, pose_b) = self.poses(k, q);
            self.collides_pair(k, &pose_a, &pose_b)
        })
    }

    fn name(&self) -> &'static str {
        "surface-reference"
    }
}
