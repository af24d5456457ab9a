//! The surface method, the paper's second way: a pair collides when the minimum distance
//! between the two bodies' collision geometry is at most delta. A mesh is a surface (its
//! triangles), so a mesh body is hollow, as the paper's clearance measures it; a box,
//! cylinder or sphere is a solid, measured exactly ([`Piece`]), as coal and FCL measure
//! primitives. With `solid`, a body's shape lying wholly inside another body's closed mesh
//! also collides (a point-in-mesh test), which matters only when a shape can be swallowed
//! by a mesh without their surfaces ever coming within delta.
//!
//! [`SurfaceReference`] decides by brute force over all pairs of pieces; the fast engine's
//! surface mode must give its answers.

use super::{CollisionEngine, PairReport, QueryReport};
use crate::geometry::{Piece, PieceTree, TriangleMesh};
use crate::scene::{Body, Scene};
use glam::{DAffine3, DVec3};
use parry3d_f64::query::PointQuery;
use rayon::prelude::*;
use std::sync::Arc;

/// A body's collision surface as triangles in its link's frame, curved primitives by meshes
/// that hold them: for pictures.
pub fn body_triangles(body: &Body) -> Vec<[DVec3; 3]> {
    body.shapes
        .iter()
        .flat_map(|s| {
            s.shape
                .surface_triangles()
                .into_iter()
                .map(|t| t.map(|v| s.origin.transform_point3(v)))
        })
        .collect()
}

/// A body's pieces in its link's frame: what the surface method measures. (Bisecting long
/// triangles so that the trees prune better was measured on the example and made it
/// slower: more triangle pairs near contact cost more than the looser spheres.)
pub fn body_pieces(body: &Body) -> Vec<Piece> {
    body.shapes
        .iter()
        .flat_map(|s| s.shape.pieces().into_iter().map(|p| p.placed(&s.origin)))
        .collect()
}

/// Point-in-mesh tests for bodies whose mesh triangles close up, and one point of each
/// shape of every body.
pub struct Solids {
    meshes: Vec<Option<parry3d_f64::shape::TriMesh>>,
    anchors: Vec<Vec<DVec3>>,
}

impl Solids {
    /// Inside tests for every body whose mesh triangles close up (others never contain
    /// anything but what their solid primitives hold, which distances already see).
    pub fn new(bodies: &[Body]) -> Self {
        let meshes = bodies
            .iter()
            .map(|body| {
                let triangles: Vec<[DVec3; 3]> = body_pieces(body)
                    .into_iter()
                    .filter_map(|p| match p {
                        Piece::Triangle(t) => Some(t),
                        _ => None,
                    })
                    .collect();
                if triangles.is_empty() {
                    return None;
                }
                let vertices: Vec<DVec3> = triangles.iter().flatten().copied().collect();
                let indices = (0..triangles.len() as u32)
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
        let anchors = bodies
            .iter()
            .map(|body| {
                body.shapes
                    .iter()
                    .filter_map(|s| {
                        s.shape
                            .pieces()
                            .first()
                            .map(|p| s.origin.transform_point3(p.anchor()))
                    })
                    .collect()
            })
            .collect();
        Solids { meshes, anchors }
    }

    /// Whether a shape of body `a` (placed by `pose_a`) lies inside body `b`'s closed mesh
    /// (placed by `pose_b`), or the other way round. Meaningful when the bodies do not meet:
    /// then one point of a shape tells for the whole shape.
    pub fn either_inside(
        &self,
        (a, pose_a): (usize, &DAffine3),
        (b, pose_b): (usize, &DAffine3),
    ) -> bool {
        let inside = |body: usize, other: usize, from: &DAffine3, to: &DAffine3| {
            self.meshes[body].as_ref().is_some_and(|m| {
                let to_body = to.inverse() * *from;
                self.anchors[other]
                    .iter()
                    .any(|p| m.contains_local_point(to_body.transform_point3(*p)))
            })
        };
        inside(b, a, pose_a, pose_b) || inside(a, b, pose_b, pose_a)
    }
}

/// Brute force over all pairs of pieces.
pub struct SurfaceReference {
    scene: Arc<Scene>,
    pieces: Vec<Vec<Piece>>,
    solids: Option<Solids>,
    /// For queries: brute force over 6,400 x 6,400 triangles takes seconds.
    trees: Vec<PieceTree>,
}

impl SurfaceReference {
    /// An engine for `scene`; `solid` counts a body inside another as a collision.
    pub fn new(scene: Arc<Scene>, solid: bool) -> Self {
        let pieces: Vec<_> = scene.bodies().iter().map(body_pieces).collect();
        let solids = solid.then(|| Solids::new(scene.bodies()));
        let trees = pieces.iter().map(|t| PieceTree::new(t)).collect();
        SurfaceReference {
            scene,
            pieces,
            solids,
            trees,
        }
    }

    fn poses(&self, pair: usize, q: &[f64]) -> (DAffine3, DAffine3) {
        let p = &self.scene.pairs()[pair];
        let tree = self.scene.tree();
        (tree.pose_along(&p.path_a, q), tree.pose_along(&p.path_b, q))
    }

    /// Whether pair `pair` collides at these poses: some pair of placed pieces within
    /// delta, or (solid) a shape of one body inside the other.
    fn collides_pair(&self, pair: usize, pose_a: &DAffine3, pose_b: &DAffine3) -> bool {
        let p = &self.scene.pairs()[pair];
        let (pose_a, pose_b) = (*pose_a, *pose_b);
        let placed = |body: usize, pose: &DAffine3| -> Vec<Piece> {
            self.pieces[body].iter().map(|t| t.placed(pose)).collect()
        };
        let (ta, tb) = (placed(p.a, &pose_a), placed(p.b, &pose_b));
        let delta2 = self.scene.safe_distance() * self.scene.safe_distance();
        let best = ta
            .iter()
            .flat_map(|s| tb.iter().map(move |t| s.squared_distance(t)))
            .fold(f64::INFINITY, f64::min);
        best <= delta2 || self.one_inside_the_other(pair, &pose_a, &pose_b)
    }

    /// With `--solid`: whether a shape of one body of pair `pair` lies inside the other.
    fn one_inside_the_other(&self, pair: usize, pose_a: &DAffine3, pose_b: &DAffine3) -> bool {
        let p = &self.scene.pairs()[pair];
        self.solids
            .as_ref()
            .is_some_and(|solids| solids.either_inside((p.a, pose_a), (p.b, pose_b)))
    }

    /// Whether pair `pair` collides at these poses, decided on the triangle trees: they
    /// propose candidate pairs of pieces and each is decided with the brute force's formula
    /// on the placed triangles, so the answer is [`Self::collides_pair`]'s (a test holds
    /// them equal) at a tree search's cost instead of every pair's.
    fn collides_pair_by_trees(&self, pair: usize, pose_a: &DAffine3, pose_b: &DAffine3) -> bool {
        let p = &self.scene.pairs()[pair];
        self.trees[p.a].any_within(
            pose_a,
            &self.trees[p.b],
            pose_b,
            self.scene.safe_distance(),
            super::SLACK,
        ) || self.one_inside_the_other(pair, pose_a, pose_b)
    }

    /// Every checked pair's surface distance and collision flag at `config` (task units).
    /// Distances come from the trees (exact, computed in the second body's frame),
    /// and so do the flags (`collides_pair_by_trees`).
    pub fn query(&self, config: &[f64]) -> QueryReport {
        self.query_with(config, true)
    }

    /// [`SurfaceReference::query`], its pairs in parallel or, with `parallel` false, all on
    /// the calling thread.
    pub fn query_with(&self, config: &[f64], parallel: bool) -> QueryReport {
        let mut q = Vec::new();
        self.scene.joint_values(config, &mut q);
        // Pairs in parallel: one configuration's answer in a fraction of its CPU time (a CSV
        // of many also runs configurations in parallel).
        let report = |k: usize| {
            let p = &self.scene.pairs()[k];
            let (pose_a, pose_b) = self.poses(k, &q);
            let distance =
                self.trees[p.a].min_distance(&self.trees[p.b], &(pose_b.inverse() * pose_a));
            PairReport {
                a: self.scene.bodies()[p.a].name.clone(),
                b: self.scene.bodies()[p.b].name.clone(),
                distance,
                collision: self.collides_pair_by_trees(k, &pose_a, &pose_b),
            }
        };
        let pairs: Vec<PairReport> = if parallel {
            (0..self.scene.pairs().len())
                .into_par_iter()
                .map(report)
                .collect()
        } else {
            (0..self.scene.pairs().len()).map(report).collect()
        };
        QueryReport {
            config: config.to_vec(),
            collision: pairs.iter().any(|p| p.collision),
            pairs,
        }
    }
}

impl CollisionEngine for SurfaceReference {
    type Scratch = Vec<f64>;

    fn scratch(&self) -> Vec<f64> {
        Vec::new()
    }

    fn collides(&self, config: &[f64], q: &mut Vec<f64>) -> bool {
        self.scene.joint_values(config, q);
        (0..self.scene.pairs().len()).any(|k| {
            let (pose_a, pose_b) = self.poses(k, q);
            self.collides_pair(k, &pose_a, &pose_b)
        })
    }

    fn name(&self) -> &'static str {
        "surface-reference"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The query's tree-decided flags equal the brute force's on a sphere and a cylinder
    /// sliding past each other and a box (contacts, near misses and clear cells), with and
    /// without `--solid`.
    #[test]
    fn query_flags_from_the_trees_equal_the_brute_force() {
        let dir = tempfile::tempdir().unwrap();
        let limit = r#"<limit lower="-0.1" upper="0.1" effort="1" velocity="1"/>"#;
        std::fs::write(
            dir.path().join("r.urdf"),
            format!(
                r#"<robot name="r"><link name="world"/>
  <link name="block"><collision><origin xyz="0 0 0.05"/><geometry><box size="0.1 0.04 0.02"/></geometry></collision></link>
  <joint name="fix" type="fixed"><parent link="world"/><child link="block"/></joint>
  <link name="ball"><collision><geometry><sphere radius="0.005"/></geometry></collision></link>
  <joint name="x" type="prismatic"><parent link="world"/><child link="ball"/><axis xyz="1 0 0"/>{limit}</joint>
  <link name="slide"/><link name="rod"><collision><origin xyz="0 0 0.02" rpy="1.5707963 0 0"/><geometry><cylinder radius="0.01" length="0.05"/></geometry></collision></link>
  <joint name="z" type="prismatic"><parent link="world"/><child link="slide"/><axis xyz="0 0 1"/>{limit}</joint>
  <joint name="y" type="prismatic"><parent link="slide"/><child link="rod"/><axis xyz="1 0 0"/>{limit}</joint>
</robot>"#
            ),
        )
        .unwrap();
        let task = dir.path().join("task.toml");
        let mut text =
            String::from("robot = \"r.urdf\"\nsafe_distance = 0.005\npoint_spacing = 0.005\n");
        for joint in ["x", "z", "y"] {
            text.push_str(&format!(
                "[[axis]]\njoint = \"{joint}\"\nstart = -0.1\nend = 0.1\nstep = 0.025\n"
            ));
        }
        std::fs::write(&task, text).unwrap();
        let scene = std::sync::Arc::new(Scene::load(&task, &Default::default()).unwrap());
        let (mut colliding, mut free) = (0, 0);
        for solid in [false, true] {
            let engine = SurfaceReference::new(scene.clone(), solid);
            let mut config = vec![0.0; scene.axes().len()];
            for cell in (0..scene.cell_count() as usize).step_by(5) {
                scene.cell_config(cell, &mut config);
                let report = engine.query(&config);
                let mut q = Vec::new();
                scene.joint_values(&config, &mut q);
                for (k, pair) in report.pairs.iter().enumerate() {
                    let (pose_a, pose_b) = engine.poses(k, &q);
                    assert_eq!(
                        pair.collision,
                        engine.collides_pair(k, &pose_a, &pose_b),
                        "cell {cell} pair {k}"
                    );
                    if pair.collision {
                        colliding += 1
                    } else {
                        free += 1
                    }
                }
            }
        }
        assert!(
            colliding > 10 && free > 10,
            "{colliding} colliding, {free} free"
        );
    }
}
