//! A bounding-sphere tree over a point cloud or a triangle mesh, and the two queries the fast
//! engine asks of two such trees placed relative to each other: "how do the bodies' distance
//! and two thresholds compare?" and "is some pair within delta, decided exactly as the
//! reference decides?".
//!
//! Written here rather than taken from parry's `Bvh` or kiddo: both hold boxes or split
//! planes in one frame, and these queries walk two trees at once with one of them moved by a
//! rigid transform, where spheres stay exact (a moved sphere is a sphere).

use crate::geometry::Aabb;
use glam::{DAffine3, DVec3};

/// Node pairs still to visit. Trees are balanced, so a depth-first walk of two of them holds
/// at most one pending pair per level of each: a fixed array, no allocation per query.
struct Stack {
    items: [(u32, u32); 128],
    len: usize,
}

impl Stack {
    fn new() -> Self {
        Stack {
            items: [(0, 0); 128],
            len: 1,
        }
    }

    fn pop(&mut self) -> Option<(u32, u32)> {
        self.len = self.len.checked_sub(1)?;
        Some(self.items[self.len])
    }

    /// Pushes both, `later` below `first`, so that `first` is visited next.
    fn push_two(&mut self, first: (u32, u32), later: (u32, u32)) {
        self.items[self.len] = later;
        self.items[self.len + 1] = first;
        self.len += 2;
    }
}

/// A node's sphere and either its two children or its range of points.
#[derive(Debug, Clone, Copy)]
struct Node {
    centre: DVec3,
    radius: f64,
    /// Children (`left`, `right`) for inner nodes; point range (`start`, `end`) for leaves.
    first: u32,
    second: u32,
    leaf: bool,
}

/// What a tree holds: points (the point-cloud method) or triangles (the surface method).
pub trait Primitive: Copy + Send + Sync {
    /// Primitives per leaf: small enough to prune well, large enough to amortise a node
    /// (measured: 8 for points, 2 for triangles, whose distance costs far more).
    const LEAF: usize;
    /// Whether the primitive lies in a plane worth bounding by (triangles: yes).
    const PLANAR: bool;
    /// The corners whose convex hull is the primitive.
    fn corners(&self) -> &[DVec3];
    /// The primitive moved by `pose`, computed as the reference places it.
    fn placed(&self, pose: &DAffine3) -> Self;
    /// Squared distance to another primitive: the formula decisions are made with.
    fn squared_distance(&self, other: &Self) -> f64;
    /// The squared distance when it is at most `limit2`, else any value above `limit2` and
    /// not above the squared distance: enough for searches that only need the close pairs.
    fn squared_distance_below(&self, other: &Self, limit2: f64) -> f64 {
        let _ = limit2;
        self.squared_distance(other)
    }
}

impl Primitive for DVec3 {
    const LEAF: usize = 8;
    const PLANAR: bool = false;
    fn corners(&self) -> &[DVec3] {
        std::slice::from_ref(self)
    }
    fn placed(&self, pose: &DAffine3) -> Self {
        pose.transform_point3(*self)
    }
    fn squared_distance(&self, other: &Self) -> f64 {
        super::squared_distance(*self, *other)
    }
}

impl Primitive for [DVec3; 3] {
    const LEAF: usize = 4;
    const PLANAR: bool = true;
    fn corners(&self) -> &[DVec3] {
        self
    }
    fn placed(&self, pose: &DAffine3) -> Self {
        self.map(|v| pose.transform_point3(v))
    }
    fn squared_distance(&self, other: &Self) -> f64 {
        super::triangle_squared_distance(self, other)
    }
    fn squared_distance_below(&self, other: &Self, limit2: f64) -> f64 {
        super::triangle::triangle_squared_distance_below(self, other, limit2)
    }
}

/// Primitives, reordered so that each node's are contiguous, under a tree of bounding
/// spheres.
#[derive(Debug, Clone)]
pub struct SphereTree<P> {
    items: Vec<P>,
    /// Each item's own bounds, in item order: a cheap test before the exact distance,
    /// which for triangles costs a hundred times more.
    spheres: Vec<ItemBound>,
    nodes: Vec<Node>,
}

/// An item's bounding sphere and, for planar items, its plane, on which
/// `normal . (x - centre) = shift`. Two close, nearly parallel triangles have spheres that
/// overlap by their size, while their planes bound the gap tightly.
#[derive(Debug, Clone, Copy)]
struct ItemBound {
    centre: DVec3,
    radius: f64,
    normal: DVec3,
    shift: f64,
}

impl ItemBound {
    fn of(corners: &[DVec3]) -> Self {
        let b = Aabb::from_points(corners).expect("items have corners");
        let centre = (b.min + b.max) / 2.0;
        let radius = corners
            .iter()
            .map(|c| (*c - centre).length())
            .fold(0.0, f64::max);
        let normal = match corners {
            [a, b, c] => (*b - *a).cross(*c - *a).normalize_or_zero(),
            _ => DVec3::ZERO,
        };
        ItemBound {
            centre,
            radius,
            normal,
            shift: normal.dot(corners[0] - centre),
        }
    }

    fn moved(&self, pose: &DAffine3) -> Self {
        ItemBound {
            centre: pose.transform_point3(self.centre),
            normal: pose.transform_vector3(self.normal),
            ..*self
        }
    }

    /// A lower bound on the distance between the two items (both in one frame): the
    /// spheres' gap, and each sphere's distance from the other's plane.
    #[inline]
    fn gap<P: Primitive>(&self, other: &ItemBound) -> f64 {
        let spheres = (self.centre - other.centre).length() - self.radius - other.radius;
        if !P::PLANAR {
            return spheres;
        }
        let off = |plane: &ItemBound, sphere: &ItemBound| {
            (plane.normal.dot(sphere.centre - plane.centre) - plane.shift).abs() - sphere.radius
        };
        spheres.max(off(self, other)).max(off(other, self))
    }
}

/// A tree over a point cloud.
pub type PointTree = SphereTree<DVec3>;
/// A tree over a triangle mesh's triangles.
pub type TriangleTree = SphereTree<[DVec3; 3]>;

/// How two clouds' minimum distance compares with a pair of thresholds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Proximity {
    /// Every pair of points is farther apart than the upper threshold.
    Apart,
    /// Some pair of points is closer than the lower threshold.
    Within,
    /// Neither could be shown.
    Between,
}

impl<P: Primitive> SphereTree<P> {
    /// Builds the tree (deterministically: median splits of the primitives' first corners
    /// along the longest box side).
    pub fn new(items: &[P]) -> Self {
        let mut tree = SphereTree {
            items: items.to_vec(),
            spheres: Vec::new(),
            nodes: Vec::with_capacity(2 * items.len() / P::LEAF + 1),
        };
        if !items.is_empty() {
            tree.build(0, items.len());
        }
        tree.spheres = tree
            .items
            .iter()
            .map(|p| ItemBound::of(p.corners()))
            .collect();
        tree
    }

    fn build(&mut self, start: usize, end: usize) -> u32 {
        let slice = &mut self.items[start..end];
        let corners: Vec<DVec3> = slice
            .iter()
            .flat_map(|p| p.corners().iter().copied())
            .collect();
        let bounds = Aabb::from_points(&corners).expect("nodes hold primitives");
        let centre = (bounds.min + bounds.max) / 2.0;
        let radius = corners
            .iter()
            .map(|p| (*p - centre).length())
            .fold(0.0, f64::max);
        let index = self.nodes.len();
        self.nodes.push(Node {
            centre,
            radius,
            first: start as u32,
            second: end as u32,
            leaf: true,
        });
        if end - start > P::LEAF {
            let extent = bounds.max - bounds.min;
            let axis = if extent.x >= extent.y && extent.x >= extent.z {
                0
            } else if extent.y >= extent.z {
                1
            } else {
                2
            };
            let mid = (end - start) / 2;
            slice.select_nth_unstable_by(mid, |p, q| {
                p.corners()[0][axis].total_cmp(&q.corners()[0][axis])
            });
            let left = self.build(start, start + mid);
            let right = self.build(start + mid, end);
            self.nodes[index] = Node {
                centre,
                radius,
                first: left,
                second: right,
                leaf: false,
            };
        }
        index as u32
    }

    /// Splits the larger of two nodes (a leaf cannot be split) and queues both halves, the
    /// closer one to be visited first: close pairs found early answer sooner.
    fn descend(
        &self,
        other: &SphereTree<P>,
        self_to_other: &DAffine3,
        i: u32,
        j: u32,
        stack: &mut Stack,
    ) {
        let (a, b) = (&self.nodes[i as usize], &other.nodes[j as usize]);
        let split_self = !a.leaf && (b.leaf || a.radius >= b.radius);
        let (x, y) = if split_self {
            ((a.first, j), (a.second, j))
        } else {
            ((i, b.first), (i, b.second))
        };
        let gap = |(i, j): (u32, u32)| {
            let (a, b) = (&self.nodes[i as usize], &other.nodes[j as usize]);
            (self_to_other.transform_point3(a.centre) - b.centre).length() - a.radius - b.radius
        };
        if gap(x) <= gap(y) {
            stack.push_two(x, y);
        } else {
            stack.push_two(y, x);
        }
    }

    fn leaf_items(&self, node: &Node) -> impl Iterator<Item = (&P, &ItemBound)> {
        let range = node.first as usize..node.second as usize;
        self.items[range.clone()].iter().zip(&self.spheres[range])
    }

    /// Compares the minimum distance between `self` placed by `self_to_other` (in `other`'s
    /// frame) and `other` with `lower <= upper`.
    pub fn proximity(
        &self,
        other: &SphereTree<P>,
        self_to_other: &DAffine3,
        lower: f64,
        mut upper: f64,
    ) -> Proximity {
        if self.nodes.is_empty() || other.nodes.is_empty() {
            return Proximity::Apart;
        }
        let mut between = false;
        let mut stack = Stack::new();
        while let Some((i, j)) = stack.pop() {
            let (a, b) = (&self.nodes[i as usize], &other.nodes[j as usize]);
            let gap = (self_to_other.transform_point3(a.centre) - b.centre).length();
            if gap - a.radius - b.radius > upper {
                continue;
            }
            if gap + a.radius + b.radius < lower {
                return Proximity::Within;
            }
            if a.leaf && b.leaf {
                for (p, pb) in self.leaf_items(a) {
                    let pb = pb.moved(self_to_other);
                    let mut moved = None;
                    for (q, qb) in other.leaf_items(b) {
                        if pb.gap::<P>(qb) > upper {
                            continue;
                        }
                        if (pb.centre - qb.centre).length() + pb.radius + qb.radius < lower {
                            return Proximity::Within;
                        }
                        let p = moved.get_or_insert_with(|| p.placed(self_to_other));
                        let d = p.squared_distance_below(q, upper * upper).sqrt();
                        if d < lower {
                            return Proximity::Within;
                        }
                        if d <= upper {
                            if lower <= 0.0 {
                                return Proximity::Between;
                            }
                            // Apart is ruled out; only a pair below `lower` still changes
                            // the answer.
                            between = true;
                            upper = lower;
                        }
                    }
                }
            } else {
                self.descend(other, self_to_other, i, j, &mut stack);
            }
        }
        if between {
            Proximity::Between
        } else {
            Proximity::Apart
        }
    }

    /// The minimum distance between `self` placed by `self_to_other` (in `other`'s frame)
    /// and `other`, by branch and bound: node pairs whose spheres are farther apart than the
    /// best distance so far are skipped.
    pub fn min_distance(&self, other: &SphereTree<P>, self_to_other: &DAffine3) -> f64 {
        if self.nodes.is_empty() || other.nodes.is_empty() {
            return f64::INFINITY;
        }
        let mut best = f64::INFINITY;
        let mut stack = Stack::new();
        while let Some((i, j)) = stack.pop() {
            let (a, b) = (&self.nodes[i as usize], &other.nodes[j as usize]);
            let gap = (self_to_other.transform_point3(a.centre) - b.centre).length();
            if gap - a.radius - b.radius >= best {
                continue;
            }
            if a.leaf && b.leaf {
                for (p, pb) in self.leaf_items(a) {
                    let pb = pb.moved(self_to_other);
                    let mut moved = None;
                    for (q, qb) in other.leaf_items(b) {
                        if pb.gap::<P>(qb) >= best {
                            continue;
                        }
                        let p = moved.get_or_insert_with(|| p.placed(self_to_other));
                        best = best.min(p.squared_distance_below(q, best * best).sqrt());
                    }
                }
                // Touching: nothing is closer, and intersecting meshes would otherwise
                // visit every pair of nodes along the intersection.
                if best == 0.0 {
                    return 0.0;
                }
            } else {
                self.descend(other, self_to_other, i, j, &mut stack);
            }
        }
        best
    }

    /// Whether some primitive of `self` placed by `self_pose` and some of `other` placed by
    /// `other_pose` are within `delta`, decided with the reference's formula on the placed
    /// primitives (`squared_distance <= delta^2`), so that the answer is the reference's to
    /// the last bit. The trees only propose candidates: in `other`'s frame, with `slack` (far
    /// above rounding) added to delta so that no candidate is lost.
    pub fn any_within(
        &self,
        self_pose: &DAffine3,
        other: &SphereTree<P>,
        other_pose: &DAffine3,
        delta: f64,
        slack: f64,
    ) -> bool {
        if self.nodes.is_empty() || other.nodes.is_empty() {
            return false;
        }
        let self_to_other = other_pose.inverse() * *self_pose;
        let reach = delta + slack;
        let (reach2, delta2) = (reach * reach, delta * delta);
        let mut stack = Stack::new();
        while let Some((i, j)) = stack.pop() {
            let (a, b) = (&self.nodes[i as usize], &other.nodes[j as usize]);
            let gap = (self_to_other.transform_point3(a.centre) - b.centre).length();
            if gap - a.radius - b.radius > reach {
                continue;
            }
            if a.leaf && b.leaf {
                for (p, pb) in self.leaf_items(a) {
                    let pb = pb.moved(&self_to_other);
                    let mut moved = None;
                    for (q, qb) in other.leaf_items(b) {
                        if pb.gap::<P>(qb) > reach {
                            continue;
                        }
                        let moved = moved.get_or_insert_with(|| p.placed(&self_to_other));
                        if moved.squared_distance_below(q, reach2) <= reach2
                            && p.placed(self_pose).squared_distance(&q.placed(other_pose)) <= delta2
                        {
                            return true;
                        }
                    }
                }
            } else {
                self.descend(other, &self_to_other, i, j, &mut stack);
            }
        }
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::TriangleTree;
    use crate::testutil::Rng;

    fn brute_min(a: &[DVec3], pose_a: &DAffine3, b: &[DVec3], pose_b: &DAffine3) -> f64 {
        let mut best = f64::INFINITY;
        for p in a {
            for q in b {
                best =
                    best.min((pose_a.transform_point3(*p) - pose_b.transform_point3(*q)).length());
            }
        }
        best
    }

    /// Triangle trees against brute force over all triangle pairs, on random small meshes
    /// (triangle soups) placed near, apart and crossing.
    #[test]
    fn triangle_queries_agree_with_brute_force() {
        let mut rng = Rng(0x7E57_7E57_0000_0001);
        let soup = |rng: &mut Rng, n: usize| -> Vec<[DVec3; 3]> {
            (0..n)
                .map(|_| {
                    let c = (rng.point() - DVec3::splat(0.5)) * 0.3;
                    [0, 1, 2].map(|_| c + (rng.point() - DVec3::splat(0.5)) * 0.05)
                })
                .collect()
        };
        let (mut within, mut apart) = (0, 0);
        for _ in 0..150 {
            let (a, b) = (soup(&mut rng, 40), soup(&mut rng, 30));
            let (ta, tb) = (TriangleTree::new(&a), TriangleTree::new(&b));
            let pose_a = DAffine3::from_translation((rng.point() - DVec3::splat(0.5)) * 0.6)
                * DAffine3::from_axis_angle(
                    DVec3::new(1.0, 0.2, -0.4).normalize(),
                    rng.next() * 6.0,
                );
            let pose_b = DAffine3::from_axis_angle(DVec3::Y, rng.next() * 6.0);
            let (pa, pb): (Vec<_>, Vec<_>) = (
                a.iter().map(|t| t.placed(&pose_a)).collect(),
                b.iter().map(|t| t.placed(&pose_b)).collect(),
            );
            let truth2 = pa
                .iter()
                .flat_map(|s| pb.iter().map(move |t| s.squared_distance(t)))
                .fold(f64::INFINITY, f64::min);
            let truth = truth2.sqrt();
            let a_to_b = pose_b.inverse() * pose_a;
            assert!((ta.min_distance(&tb, &a_to_b) - truth).abs() < 1e-12);
            let delta = 0.005 + 0.03 * rng.next();
            assert_eq!(
                ta.any_within(&pose_a, &tb, &pose_b, delta, 1e-9),
                truth2 <= delta * delta
            );
            if truth > 0.011 {
                assert_eq!(
                    ta.proximity(&tb, &a_to_b, truth - 0.01, truth + 0.01),
                    Proximity::Between
                );
                assert_eq!(
                    ta.proximity(&tb, &a_to_b, truth - 0.011, truth - 0.001),
                    Proximity::Apart
                );
            }
            assert_eq!(
                ta.proximity(&tb, &a_to_b, truth + 0.001, truth + 0.01),
                Proximity::Within
            );
            within += usize::from(truth2 <= delta * delta);
            apart += usize::from(truth2 > delta * delta);
        }
        assert!(within > 10 && apart > 10, "{within} within, {apart} apart");
    }

    #[test]
    fn queries_agree_with_brute_force() {
        let mut rng = Rng(0xC0FF_EE00_1234_5678);
        let cloud = |rng: &mut Rng, n: usize| -> Vec<DVec3> {
            (0..n)
                .map(|_| (rng.point() - DVec3::splat(0.5)) * 0.3)
                .collect()
        };
        let (mut within, mut apart) = (0, 0);
        for _ in 0..300 {
            let (a, b) = (cloud(&mut rng, 150), cloud(&mut rng, 120));
            let (ta, tb) = (PointTree::new(&a), PointTree::new(&b));
            let pose_a = DAffine3::from_translation((rng.point() - DVec3::splat(0.5)) * 0.8)
                * DAffine3::from_axis_angle(
                    DVec3::new(0.3, -1.0, 0.5).normalize(),
                    rng.next() * 6.0,
                );
            let pose_b = DAffine3::from_axis_angle(DVec3::Z, rng.next() * 6.0);
            let truth = brute_min(&a, &pose_a, &b, &pose_b);
            let delta = 0.01 + 0.05 * rng.next();
            assert_eq!(
                ta.any_within(&pose_a, &tb, &pose_b, delta, 1e-9),
                truth <= delta
            );
            let a_to_b = pose_b.inverse() * pose_a;
            assert!((ta.min_distance(&tb, &a_to_b) - truth).abs() < 1e-12);
            let a_to_b = pose_b.inverse() * pose_a;
            let (lo, hi) = (truth - 0.01, truth + 0.01);
            assert_eq!(ta.proximity(&tb, &a_to_b, lo, hi), Proximity::Between);
            assert_eq!(
                ta.proximity(&tb, &a_to_b, truth + 0.01, truth + 0.02),
                Proximity::Within
            );
            assert_eq!(
                ta.proximity(&tb, &a_to_b, truth - 0.02, truth - 0.01),
                Proximity::Apart
            );
            within += usize::from(truth <= delta);
            apart += usize::from(truth > delta);
        }
        assert!(within > 20 && apart > 20, "{within} within, {apart} apart");
    }
}
