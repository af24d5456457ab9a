//! A bounding-sphere tree over a point cloud or a triangle mesh, and the two queries the fast
//! engine asks of two such trees placed relative to each other: "how do the bodies' distance
//! and two thresholds compare?" and "is some pair within delta, decided exactly as the
//! reference decides?".
//!
//! Written here rather than taken from parry's `Bvh` or kiddo: both hold boxes or split
//! planes in one frame, and these queries walk two trees at once with one of them moved by a
//! rigid transform, where spheres stay exact (a moved sphere is a sphere).
//!
//! Trees of pieces also hold their body's convex hull ([`super::hull`]): the hulls' distance
//! bounds the bodies' from below, ends the exact distance search at the first pair that
//! reaches it, and proves bodies apart before any node pair is visited.

mod node;
mod plane;
mod primitive;
mod query;
#[cfg(test)]
mod tests;

use crate::geometry::hull::Hull;
use crate::geometry::triangle::segment_segment_squared;
use crate::geometry::{Aabb, Piece};
use glam::{DAffine3, DVec3};
use node::{capsule, oriented_box, InPlace, Node};
use plane::WitnessPlane;
use primitive::outline;
pub use primitive::Primitive;
use query::{Floor, Stack};

/// How far (m) below the exact distance [`SphereTree::min_distance`] may answer when the
/// hulls prove a pair closest: far below what a C-space resolves, and a tenth of what
/// primitives' GJK distances carry ([`crate::geometry::GJK_TOLERANCE`]).
pub const HULL_TOLERANCE: f64 = 1e-7;

/// Bodies of fewer pieces have no hull: a few primitives' branch and bound costs less than
/// GJK between hulls (measured: 8, 16 and 64 pieces alike; without it, the scene of primitives
/// took 1.1 s instead of 0.7).
const HULL_FROM: usize = 16;

/// What [`SphereTree::floor`] gives up (m) so that rounding never lifts the bound above the
/// distance: sums of products of coordinates of a few metres are off by about 1e-15.
const ROUNDING: f64 = 1e-12;

/// How far (m) below GJK's closest point on a hull [`SphereTree::floor`] starts its support
/// searches: GJK's points are convex combinations of a body's corners up to rounding, so
/// the exact support lies above the start and the searches return it.
const SUPPORT_MARGIN: f64 = 1e-9;

/// Primitives, reordered so that each node's are contiguous, under a tree of bounding
/// spheres.
#[derive(Debug, Clone)]
pub struct SphereTree<P> {
    items: Vec<P>,
    /// Each item's own bounds, in item order: a cheap test before the exact distance,
    /// which for triangles costs a hundred times more.
    spheres: Vec<ItemBound>,
    nodes: Vec<Node>,
    hull: Option<Hull>,
    /// The body's farthest points along a few fixed directions, for
    /// [`SphereTree::plane_gap`]'s direction.
    outline: Option<Hull>,
    /// The largest [`Primitive::core_radius`] of the items.
    core_reach: f64,
}

/// An item's bounding sphere and, for items in a slab (triangles, boxes), the slab, on which
/// `|normal . (x - centre) - shift| <= thickness`. Two close, nearly parallel triangles have
/// spheres that overlap by their size, while their planes bound the gap tightly.
#[derive(Debug, Clone, Copy)]
struct ItemBound {
    centre: DVec3,
    radius: f64,
    normal: DVec3,
    shift: f64,
    thickness: f64,
    /// A capsule holding the item: a sliver triangle's sphere and slab are loose along it.
    ends: [DVec3; 2],
    capsule_radius: f64,
}

impl ItemBound {
    fn of<P: Primitive>(item: &P) -> Self {
        let mut hull = Vec::new();
        item.hull_points(&mut hull);
        let b = Aabb::from_points(&hull).expect("items have hull points");
        let centre = (b.min + b.max) / 2.0;
        let radius = hull
            .iter()
            .map(|c| (*c - centre).length())
            .fold(0.0, f64::max)
            + item.inflation();
        let (normal, shift, thickness) = match item.slab() {
            Some((normal, point, thickness)) => (normal, normal.dot(point - centre), thickness),
            None => (DVec3::ZERO, 0.0, f64::INFINITY),
        };
        let inflation = vec![item.inflation(); hull.len()];
        let (ends, capsule_radius) = capsule(&hull, &inflation, DVec3::X);
        ItemBound {
            centre,
            radius,
            normal,
            shift,
            thickness,
            ends,
            capsule_radius,
        }
    }

    /// The unit vector from this item's sphere centre to `other`'s, `apart` away (zero when
    /// the centres meet): the separation bound's direction, without a second square root.
    fn towards(&self, other: &ItemBound, apart: f64) -> DVec3 {
        if apart > 0.0 {
            (other.centre - self.centre) / apart
        } else {
            DVec3::ZERO
        }
    }

    fn moved(&self, pose: &DAffine3) -> Self {
        ItemBound {
            centre: pose.transform_point3(self.centre),
            normal: pose.transform_vector3(self.normal),
            ends: self.ends.map(|e| pose.transform_point3(e)),
            ..*self
        }
    }

    /// A lower bound on the distance between the two items (both in one frame), and on
    /// their core gap ([`Primitive::core_gap`]) when it is negative: the spheres' gap, and
    /// each sphere's distance from the other's slab. (An item without a slab has a zero
    /// normal and an infinite thickness: its slab's bound is minus infinity, which never
    /// wins.)
    #[inline]
    fn gap<P: Primitive>(&self, other: &ItemBound, threshold: f64) -> f64 {
        let spheres = (self.centre - other.centre).length() - self.radius - other.radius;
        if !P::PLANAR || spheres > threshold {
            return spheres;
        }
        let off = |slab: &ItemBound, sphere: &ItemBound| {
            (slab.normal.dot(sphere.centre - slab.centre) - slab.shift).abs()
                - slab.thickness
                - sphere.radius
        };
        let planes = spheres.max(off(self, other)).max(off(other, self));
        if planes > threshold || !P::CAPSULES {
            return planes;
        }
        let capsules =
            segment_segment_squared(self.ends[0], self.ends[1], other.ends[0], other.ends[1])
                .sqrt()
                - self.capsule_radius
                - other.capsule_radius;
        planes.max(capsules)
    }
}

/// A tree over a point cloud.
pub type PointTree = SphereTree<DVec3>;
/// A tree over a body's pieces: mesh triangles and whole primitives.
pub type PieceTree = SphereTree<Piece>;

/// How two clouds' minimum distance compares with a pair of thresholds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Proximity {
    /// Every pair of points is farther apart than the upper threshold.
    Apart,
    /// Some pair of points is closer than the lower threshold.
    Within,
    /// Neither could be shown; the distance of the closest pair found, at most the upper
    /// threshold (an upper bound on the minimum distance).
    Between(f64),
}

/// Whether a walk stops splitting `node` and compares its items: at leaves, or, in an exact
/// distance search (`exact`), at [`Primitive::DISTANCE_LEAF`] items.
#[inline]
fn ends_walk<P: Primitive>(node: &Node, exact: bool) -> bool {
    node.leaf || (exact && node.items[1] - node.items[0] <= P::DISTANCE_LEAF as u32)
}

impl<P: Primitive> SphereTree<P> {
    /// Builds the tree (deterministically: median splits of the primitives' anchors
    /// along the longest box side).
    pub fn new(items: &[P]) -> Self {
        let mut tree = SphereTree {
            items: items.to_vec(),
            spheres: Vec::new(),
            nodes: Vec::with_capacity(2 * items.len() / P::LEAF + 1),
            hull: (!items.is_empty()).then(|| P::hull(items)).flatten(),
            outline: P::PLANE_BOXES.then(|| outline(items)).flatten(),
            core_reach: items.iter().map(P::core_radius).fold(0.0, f64::max),
        };
        if !items.is_empty() {
            tree.build(0, items.len());
        }
        tree.spheres = tree.items.iter().map(ItemBound::of).collect();
        tree
    }

    fn build(&mut self, start: usize, end: usize) -> u32 {
        let slice = &mut self.items[start..end];
        let mut hull = Vec::new();
        let mut inflation = Vec::with_capacity(slice.len());
        for p in slice.iter() {
            let before = hull.len();
            p.hull_points(&mut hull);
            inflation.extend(std::iter::repeat_n(p.inflation(), hull.len() - before));
        }
        let bounds = Aabb::from_points(&hull).expect("nodes hold primitives");
        let centre = (bounds.min + bounds.max) / 2.0;
        let radius = hull
            .iter()
            .zip(&inflation)
            .map(|(p, grow)| (*p - centre).length() + grow)
            .fold(0.0, f64::max);
        let longest = |extent: DVec3| {
            if extent.x >= extent.y && extent.x >= extent.z {
                0
            } else if extent.y >= extent.z {
                1
            } else {
                2
            }
        };
        let (ends, thickness) = capsule(
            &hull,
            &inflation,
            DVec3::AXES[longest(bounds.max - bounds.min)],
        );
        let (box_centre, mut half_axes) = oriented_box(&hull, &inflation);
        half_axes.sort_by(|a, b| b.length_squared().total_cmp(&a.length_squared()));
        let rect_inverse = [0, 1].map(|k| {
            let squared = half_axes[k].length_squared();
            if squared > 0.0 {
                1.0 / squared
            } else {
                0.0
            }
        });
        let index = self.nodes.len();
        self.nodes.push(Node {
            centre,
            radius,
            ends,
            thickness,
            box_centre,
            half_axes,
            rect_inverse,
            first: start as u32,
            second: end as u32,
            leaf: true,
            items: [start as u32, end as u32],
        });
        if end - start > P::LEAF {
            let anchors: Vec<DVec3> = slice.iter().map(|p| p.anchor()).collect();
            let spread = Aabb::from_points(&anchors).expect("nodes hold primitives");
            let axis = longest(spread.max - spread.min);
            let mid = (end - start) / 2;
            slice.select_nth_unstable_by(mid, |p, q| p.anchor()[axis].total_cmp(&q.anchor()[axis]));
            let left = self.build(start, start + mid);
            let right = self.build(start + mid, end);
            self.nodes[index] = Node {
                first: left,
                second: right,
                leaf: false,
                ..self.nodes[index]
            };
        }
        index as u32
    }

    /// The sphere (centre, radius) that holds every item, if there are items.
    pub fn bounding_sphere(&self) -> Option<(DVec3, f64)> {
        self.nodes.first().map(|n| (n.centre, n.radius))
    }

    /// Splits the larger of two nodes (a leaf cannot be split) and queues the halves whose
    /// bound does not exceed `threshold`, the closer one to be visited first: close pairs
    /// found early answer sooner. `exact` walks as an exact distance search does: points'
    /// nodes bounded by their boxes and capsules too, as pieces' nodes always are
    /// ([`Node::gap`]), down to [`Primitive::DISTANCE_LEAF`] items ([`ends_walk`]).
    fn descend(
        &self,
        other: &SphereTree<P>,
        self_to_other: &DAffine3,
        (i, j): (u32, u32),
        threshold: f64,
        exact: bool,
        stack: &mut Stack,
    ) {
        let (a, b) = (&self.nodes[i as usize], &other.nodes[j as usize]);
        let (a_ends, b_ends) = (ends_walk::<P>(a, exact), ends_walk::<P>(b, exact));
        let split_self = !a_ends && (b_ends || a.radius >= b.radius);
        let (x, y) = if split_self {
            ((a.first, j), (a.second, j))
        } else {
            ((i, b.first), (i, b.second))
        };
        let (x, y) = if split_self || !P::CAPSULES {
            let bound = |(i, j): (u32, u32)| {
                let (a, b) = (&self.nodes[i as usize], &other.nodes[j as usize]);
                (i, j, a.gap::<P>(b, self_to_other, threshold, exact))
            };
            (bound(x), bound(y))
        } else {
            // One node of pieces against both halves of the other: moved once (9% faster on
            // the hole scene than moving it for each half). Points' nodes are compared by
            // their centres alone, and moving the rest of the node slowed their C-spaces 4%.
            let a = a.placed(self_to_other);
            let bound = |(i, j): (u32, u32)| {
                (
                    i,
                    j,
                    a.gap::<P>(&other.nodes[j as usize], &InPlace, threshold, exact),
                )
            };
            (bound(x), bound(y))
        };
        let (first, later) = if x.2 <= y.2 { (x, y) } else { (y, x) };
        for item in [later, first] {
            if item.2 <= threshold {
                stack.push(item);
            }
        }
    }
}
impl<P: Primitive> SphereTree<P> {
    /// How far below zero the items' core gaps ([`Primitive::core_gap`]) can go: the
    /// largest core radius.
    pub fn core_reach(&self) -> f64 {
        self.core_reach
    }

    /// Whether some item of `self`, placed by `self_to_other` (in `other`'s frame), and some
    /// item of `other` have a core gap below `threshold`. The nodes' and items' bounds hold
    /// each item whole, so their gaps bound the core gaps from below, negative ones too.
    pub fn cores_within(
        &self,
        other: &SphereTree<P>,
        self_to_other: &DAffine3,
        threshold: f64,
    ) -> bool {
        if self.nodes.is_empty()
            || other.nodes.is_empty()
            || threshold <= -(self.core_reach + other.core_reach)
        {
            return false;
        }
        self.any_pair(other, self_to_other, threshold, |_, moved, j| {
            moved.core_gap(&other.items[j]) < threshold
        })
        .is_some()
    }
}
