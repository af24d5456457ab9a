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

use crate::geometry::hull::{Closest, Hull};
use crate::geometry::triangle::{segment_segment_squared, triangle_closest_points};
use crate::geometry::{Aabb, Piece};
use glam::{DAffine3, DVec3};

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

/// A lower bound on two bodies' distance from their hulls, and GJK's closest points on the
/// hulls (in the second body's frame), near which the closest pieces are when it is tight.
#[derive(Debug, Clone, Copy)]
struct Floor {
    bound: f64,
    closest: Closest,
}

/// Node pairs still to visit, each with the lower bound on its distance found when it was
/// queued. Trees are balanced, so a depth-first walk of two of them holds at most one pending
/// pair per level of each: a fixed array, no allocation per query.
struct Stack {
    items: [(u32, u32, f64); 128],
    len: usize,
}

impl Stack {
    /// A stack holding the two roots, whose bound is not known yet.
    fn new() -> Self {
        Stack {
            items: [(0, 0, f64::NEG_INFINITY); 128],
            len: 1,
        }
    }

    fn pop(&mut self) -> Option<(u32, u32, f64)> {
        self.len = self.len.checked_sub(1)?;
        Some(self.items[self.len])
    }

    fn push(&mut self, item: (u32, u32, f64)) {
        self.items[self.len] = item;
        self.len += 1;
    }
}

/// How far (m) a node's contents may reach past a [`WitnessPlane`] and still count as on
/// its side: far above the rounding of products of coordinates of a few metres (1e-15),
/// far below what the distances are compared to.
const PLANE_SLACK: f64 = 2.5e-13;

/// The planes through the closest pair of items [`SphereTree::min_distance`] has found, both
/// normal to the line between its two points. Where a node of the first body lies wholly
/// beyond its point's plane and a node of the second wholly behind its own, no pair of
/// theirs is closer than the planes are apart: between two nearly parallel surfaces
/// (a UR5's upper arm and wrist, 0.3 m apart), hundreds of node pairs whose boxes reach
/// within the best distance lie there, and are pruned without their boxes.
struct WitnessPlane {
    /// Unit, in the second body's frame, from its point towards the first's.
    normal: DVec3,
    /// `-normal` in the first body's own frame, and the level along it that none of the
    /// first body's items exceed when the node lies beyond its plane.
    self_way: DVec3,
    self_level: f64,
    /// The level along `normal` that none of the second body's items exceed when the node
    /// lies behind its plane.
    other_level: f64,
    /// How far apart the two levels are: no pair of a pruned node pair comes closer.
    floor: f64,
}

impl WitnessPlane {
    /// The planes through `on_self` and `on_other` (in the second body's frame), the first
    /// body placed there by `self_to_other`; `None` when the points meet.
    fn new((on_self, on_other): (DVec3, DVec3), self_to_other: &DAffine3) -> Option<Self> {
        let normal = (on_self - on_other).try_normalize()?;
        let (beyond, behind) = (
            normal.dot(on_self) - PLANE_SLACK,
            normal.dot(on_other) + PLANE_SLACK,
        );
        // x (own frame) beyond the plane: normal . (R x + t) >= beyond, that is
        // (-R^T normal) . x <= normal . t - beyond.
        Some(WitnessPlane {
            normal,
            self_way: self_to_other.matrix3.transpose() * -normal,
            self_level: normal.dot(self_to_other.translation) - beyond,
            other_level: behind,
            floor: beyond - behind,
        })
    }
}

/// A node's bounds and either its two children or its range of items. Three bounds: a
/// sphere (cheap, and the only one that bounds the farthest pair from above), a capsule
/// along the node's principal axis, which holds a long link or a long thin triangle far
/// more tightly (a 1 m gun barrel's node sphere is 0.5 m, its capsule 2 cm), and a box
/// along its principal axes, which holds a curved patch tightly along its normal.
#[derive(Debug, Clone, Copy)]
struct Node {
    centre: DVec3,
    radius: f64,
    /// The capsule's segment and radius.
    ends: [DVec3; 2],
    thickness: f64,
    /// An oriented box along the principal axes: its centre and its three half axes
    /// (directions scaled by the half extents), widest first. A flat patch facing another
    /// body is thin along the line between them, where a sphere or capsule is as thick as
    /// it is wide.
    box_centre: DVec3,
    half_axes: [DVec3; 3],
    /// `1 / |h|^2` for the two widest half axes `h` (0 for a zero one): the box's middle
    /// rectangle, onto which [`Node::gap`] projects points.
    rect_inverse: [f64; 2],
    /// Children (`left`, `right`) for inner nodes; item range (`start`, `end`) for leaves.
    first: u32,
    second: u32,
    leaf: bool,
}

/// Where a node's geometry goes before two nodes are compared: a rigid transform, or
/// nowhere (a node already moved into the other's frame).
trait Placement {
    fn point(&self, p: DVec3) -> DVec3;
    fn vector(&self, v: DVec3) -> DVec3;
}

impl Placement for DAffine3 {
    #[inline]
    fn point(&self, p: DVec3) -> DVec3 {
        self.transform_point3(p)
    }
    #[inline]
    fn vector(&self, v: DVec3) -> DVec3 {
        self.transform_vector3(v)
    }
}

/// The identity placement.
struct InPlace;

impl Placement for InPlace {
    #[inline]
    fn point(&self, p: DVec3) -> DVec3 {
        p
    }
    #[inline]
    fn vector(&self, v: DVec3) -> DVec3 {
        v
    }
}

impl Node {
    /// The node moved by `pose`.
    fn placed(&self, pose: &DAffine3) -> Node {
        Node {
            centre: pose.transform_point3(self.centre),
            ends: self.ends.map(|e| pose.transform_point3(e)),
            box_centre: pose.transform_point3(self.box_centre),
            half_axes: self.half_axes.map(|h| pose.transform_vector3(h)),
            ..*self
        }
    }

    /// A lower bound on the distance between the contents of `self`, moved by
    /// `self_to_other`, and of `other`. Each bound is measured only when the ones before it
    /// do not already exceed `threshold`: spheres, boxes, capsules (boxes before capsules:
    /// 5% faster on `bench/fcl_compare.py`'s hole scene, the same elsewhere).
    #[inline]
    fn gap<P: Primitive>(
        &self,
        other: &Node,
        self_to_other: &impl Placement,
        threshold: f64,
    ) -> f64 {
        let spheres =
            (self_to_other.point(self.centre) - other.centre).length() - self.radius - other.radius;
        if spheres > threshold || !P::CAPSULES {
            return spheres;
        }
        // Any direction separates the boxes by at least the gap between their projections
        // on it. The direction taken is the one between the boxes' middle rectangles where
        // they come closest, found by projecting onto each in turn three times (alternating
        // projections converge to the closest points of two convex sets): close to the
        // boxes' own distance for two patches side by side, where the line between their
        // centres and their normals bound it poorly. On bench/fcl_compare.py's hole scene
        // it visits 35% fewer node pairs than those three directions did (the in-hole
        // distance 0.55 -> 0.44 ms), and they prune almost nothing once it is measured (16
        // of 1,800 node pairs per pose), so they are no longer tried.
        let moved_axes = self.half_axes.map(|h| self_to_other.vector(h));
        let extent = |half_axes: &[DVec3; 3], u: DVec3| -> f64 {
            half_axes.iter().map(|h| h.dot(u).abs()).sum()
        };
        let mine = self_to_other.point(self.box_centre);
        let onto = |centre: DVec3, axes: &[DVec3; 3], inverse: &[f64; 2], x: DVec3| {
            let d = x - centre;
            centre
                + axes[0] * (d.dot(axes[0]) * inverse[0]).clamp(-1.0, 1.0)
                + axes[1] * (d.dot(axes[1]) * inverse[1]).clamp(-1.0, 1.0)
        };
        let near_mine = onto(mine, &moved_axes, &self.rect_inverse, other.box_centre);
        let near_theirs = onto(
            other.box_centre,
            &other.half_axes,
            &other.rect_inverse,
            near_mine,
        );
        let near_mine = onto(mine, &moved_axes, &self.rect_inverse, near_theirs);
        let mut bound = spheres;
        let way = near_theirs - near_mine;
        let length = way.length();
        if length > 0.0 {
            let u = way / length;
            bound = bound.max(
                (other.box_centre - mine).dot(u)
                    - extent(&moved_axes, u)
                    - extent(&other.half_axes, u),
            );
        }
        // Capsules pay where the nodes are slender (the example's gun barrels: without them
        // its surface C-space takes 2.0 s instead of 1.5); about patches they are as thick
        // as the patch is wide and only cost time (the hole scene's distance in 16% less time
        // without them; factors 0.3 and 0.5 alike, 0.7 10% slower).
        if bound > threshold
            || self.thickness + other.thickness >= 0.5 * (self.radius + other.radius)
        {
            return bound;
        }
        let capsules = segment_segment_squared(
            self_to_other.point(self.ends[0]),
            self_to_other.point(self.ends[1]),
            other.ends[0],
            other.ends[1],
        )
        .sqrt()
            - self.thickness
            - other.thickness;
        bound.max(capsules)
    }
}

/// The mean of `points` and their covariance matrix.
fn covariance(points: &[DVec3]) -> (DVec3, glam::DMat3) {
    let mean = points.iter().copied().sum::<DVec3>() / points.len() as f64;
    let mut covariance = glam::DMat3::ZERO;
    for p in points {
        let d = *p - mean;
        covariance += glam::DMat3::from_cols(d * d.x, d * d.y, d * d.z);
    }
    (mean, covariance)
}

/// The box holding `points` (each grown by its `inflation`) along the principal axes of
/// their covariance, as its centre and its half axes. Any orthonormal axes give a box that
/// holds the points; degenerate covariances fall back to the coordinate axes.
fn oriented_box(points: &[DVec3], inflation: &[f64]) -> (DVec3, [DVec3; 3]) {
    let (mean, covariance) = covariance(points);
    let vectors = parry3d_f64::math::SymmetricEigen::new(covariance).eigenvectors;
    let first = vectors.x_axis.normalize_or_zero();
    let second = (vectors.y_axis - first * first.dot(vectors.y_axis)).normalize_or_zero();
    let axes = if first == DVec3::ZERO || second == DVec3::ZERO || !first.is_finite() {
        [DVec3::X, DVec3::Y, DVec3::Z]
    } else {
        [first, second, first.cross(second)]
    };
    let mut centre = mean;
    let mut half = [0.0; 3];
    for (k, axis) in axes.iter().enumerate() {
        let (mut low, mut high) = (f64::INFINITY, f64::NEG_INFINITY);
        for (p, grow) in points.iter().zip(inflation) {
            let t = (*p - mean).dot(*axis);
            low = low.min(t - grow);
            high = high.max(t + grow);
        }
        centre += *axis * ((low + high) / 2.0);
        half[k] = (high - low) / 2.0 * (1.0 + 1e-12) + 1e-15;
    }
    (centre, [0, 1, 2].map(|k| axes[k] * half[k]))
}

/// The capsule holding `points` (each grown by its `inflation`): a segment along their
/// principal axis (power iteration on their covariance, from the longest side of their box)
/// spanning their projections, and the largest distance from it.
fn capsule(points: &[DVec3], inflation: &[f64], longest: DVec3) -> ([DVec3; 2], f64) {
    let (mean, covariance) = covariance(points);
    // Power iteration: the eigen decomposition's axis made the example's surface C-space
    // 2.5 times slower (4.7 s against 1.9 s), its long prisms' nodes worse bounded.
    let mut axis = longest;
    for _ in 0..16 {
        let next = covariance * axis;
        if next.length_squared() <= f64::MIN_POSITIVE {
            break;
        }
        axis = next.normalize();
    }
    let (mut low, mut high) = (f64::INFINITY, f64::NEG_INFINITY);
    for p in points {
        let t = (*p - mean).dot(axis);
        low = low.min(t);
        high = high.max(t);
    }
    let ends = [mean + axis * low, mean + axis * high];
    // Every point projects within the segment, so its distance from the segment is its
    // distance from the line.
    let thickness = points
        .iter()
        .zip(inflation)
        .map(|(p, grow)| ((*p - mean) - axis * (*p - mean).dot(axis)).length() + grow)
        .fold(0.0, f64::max);
    (ends, thickness * (1.0 + 1e-12))
}

/// What a tree holds: points (the point-cloud method) or pieces (the surface method).
pub trait Primitive: Copy + Send + Sync {
    /// Primitives per leaf: small enough to prune well, large enough to amortise a node
    /// (measured: 8 for points, 4 for pieces, whose distance costs far more).
    const LEAF: usize;
    /// Whether items may carry a slab worth bounding by (triangles and boxes: yes).
    const PLANAR: bool;
    /// Whether nodes are worth bounding by capsules too: yes for pieces (4-7x faster on the
    /// example and on two arms); no for points, whose clouds' dense sphere trees it slowed.
    const CAPSULES: bool;
    /// Whether a small box of cells is worth trying across a plane before its cells are
    /// checked one by one (`FastEngine::apart_across_plane`): yes for pieces, whose exact
    /// checks cost about what the plane costs; no for points, whose checks cost less (on
    /// two arms, re-measured 2026-12-18, the point clouds took 1.70-1.81 s instead of
    /// 1.28-1.34 s with it for a quarter of the checks, 0.80-0.82 s instead of 0.68-0.70 s
    /// with the occupancy alone; the surfaces the same time with a third of the checks).
    const PLANE_BOXES: bool;
    /// Points whose convex hull, grown by [`Primitive::inflation`], holds the item.
    fn hull_points(&self, out: &mut Vec<DVec3>);
    /// How far the item reaches beyond the hull of its hull points.
    fn inflation(&self) -> f64;
    /// A slab holding the item: unit normal, a point of its middle plane, half thickness.
    fn slab(&self) -> Option<(DVec3, DVec3, f64)>;
    /// A point of the item, the key trees are split by.
    fn anchor(&self) -> DVec3;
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
    /// A lower bound on the distance to `other` (both in one frame), cheaper than the
    /// distance, from the two items' extents along the unit vector `towards` (from `self`
    /// to `other`; any direction gives a bound, the line between them a tight one): for
    /// points the distance itself.
    fn separation(&self, other: &Self, _towards: DVec3) -> f64 {
        self.squared_distance(other).sqrt()
    }
    /// A value the distance to `other` is at most (when positive) that goes below zero as
    /// solids overlap ([`Piece::core_gap`]); infinite where there is none (points).
    fn core_gap(&self, other: &Self) -> f64 {
        let _ = other;
        f64::INFINITY
    }
    /// How far below zero [`Primitive::core_gap`] can go for this item.
    fn core_radius(&self) -> f64 {
        0.0
    }
    /// The distance from `point` to the item.
    fn point_distance(&self, point: DVec3) -> f64;
    /// `max u . x` over the item's points.
    fn support(&self, u: DVec3) -> f64;
    /// A point of each item as far apart as the items' distance, where they are cheap to find
    /// (two triangles): the closest pair's witness, across which
    /// [`SphereTree::min_distance`] prunes (`WitnessPlane`) and answers up to half a
    /// picometre low. Points: none, their distances are the reference's to the last bit.
    fn witness(&self, other: &Self) -> Option<(DVec3, DVec3)> {
        let _ = other;
        None
    }
    /// The convex hull that lets [`SphereTree::min_distance`] stop at a pair it proves
    /// closest, if the items' distances may be rounded by [`HULL_TOLERANCE`]. Points: no,
    /// their distances are the reference's to the last bit.
    fn hull(items: &[Self]) -> Option<Hull> {
        let _ = items;
        None
    }
}

impl Primitive for DVec3 {
    const LEAF: usize = 8;
    const PLANAR: bool = false;
    const CAPSULES: bool = false;
    const PLANE_BOXES: bool = false;
    fn hull_points(&self, out: &mut Vec<DVec3>) {
        out.push(*self)
    }
    fn inflation(&self) -> f64 {
        0.0
    }
    fn slab(&self) -> Option<(DVec3, DVec3, f64)> {
        None
    }
    fn anchor(&self) -> DVec3 {
        *self
    }
    fn placed(&self, pose: &DAffine3) -> Self {
        pose.transform_point3(*self)
    }
    fn squared_distance(&self, other: &Self) -> f64 {
        super::squared_distance(*self, *other)
    }
    fn point_distance(&self, point: DVec3) -> f64 {
        (*self - point).length()
    }
    fn support(&self, u: DVec3) -> f64 {
        self.dot(u)
    }
}

impl Primitive for Piece {
    const LEAF: usize = 4;
    const PLANAR: bool = true;
    const CAPSULES: bool = true;
    const PLANE_BOXES: bool = true;
    fn hull_points(&self, out: &mut Vec<DVec3>) {
        Piece::hull_points(self, out)
    }
    fn inflation(&self) -> f64 {
        Piece::inflation(self)
    }
    fn slab(&self) -> Option<(DVec3, DVec3, f64)> {
        Piece::slab(self)
    }
    fn anchor(&self) -> DVec3 {
        Piece::anchor(self)
    }
    fn placed(&self, pose: &DAffine3) -> Self {
        Piece::placed(self, pose)
    }
    fn squared_distance(&self, other: &Self) -> f64 {
        Piece::squared_distance(self, other)
    }
    fn squared_distance_below(&self, other: &Self, limit2: f64) -> f64 {
        Piece::squared_distance_below(self, other, limit2)
    }
    fn separation(&self, other: &Self, towards: DVec3) -> f64 {
        Piece::separation(self, other, towards)
    }
    fn point_distance(&self, point: DVec3) -> f64 {
        Piece::point_distance(self, point)
    }
    fn core_gap(&self, other: &Self) -> f64 {
        Piece::core_gap(self, other)
    }
    fn core_radius(&self) -> f64 {
        Piece::core_radius(self)
    }
    fn support(&self, u: DVec3) -> f64 {
        Piece::support(self, u)
    }
    fn witness(&self, other: &Self) -> Option<(DVec3, DVec3)> {
        match (self, other) {
            (Piece::Triangle(s), Piece::Triangle(t)) => Some(triangle_closest_points(s, t)),
            _ => None,
        }
    }
    fn hull(items: &[Self]) -> Option<Hull> {
        (items.len() >= HULL_FROM).then(|| Hull::new(items))
    }
}

/// The farthest of the items' hull points, each grown by its inflation, along each of 26
/// directions (the faces, edges and corners of a cube): a polytope close to the body's hull,
/// where GJK finds a direction between two bodies in a few dozen products instead of
/// climbing hulls of hundreds of vertices. Only for [`Primitive::PLANE_BOXES`].
fn outline<P: Primitive>(items: &[P]) -> Option<Hull> {
    let mut points = Vec::new();
    let mut grown = Vec::new();
    for item in items {
        let before = points.len();
        item.hull_points(&mut points);
        grown.extend(std::iter::repeat_n(item.inflation(), points.len() - before));
    }
    let mut outline: Vec<DVec3> = (0..27)
        .filter(|&k| k != 13)
        .filter_map(|k| {
            let d = DVec3::new(
                (k / 9) as f64 - 1.0,
                (k / 3 % 3) as f64 - 1.0,
                (k % 3) as f64 - 1.0,
            )
            .normalize();
            points
                .iter()
                .zip(&grown)
                .map(|(p, g)| *p + d * *g)
                .max_by(|a, b| a.dot(d).total_cmp(&b.dot(d)))
        })
        .collect();
    let key = |p: &DVec3| p.to_array().map(f64::to_bits);
    outline.sort_unstable_by_key(key);
    outline.dedup_by_key(|p| key(p));
    (!outline.is_empty()).then(|| Hull::of_points(&outline))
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
    /// found early answer sooner.
    fn descend(
        &self,
        other: &SphereTree<P>,
        self_to_other: &DAffine3,
        (i, j): (u32, u32),
        threshold: f64,
        stack: &mut Stack,
    ) {
        let (a, b) = (&self.nodes[i as usize], &other.nodes[j as usize]);
        let split_self = !a.leaf && (b.leaf || a.radius >= b.radius);
        let (x, y) = if split_self {
            ((a.first, j), (a.second, j))
        } else {
            ((i, b.first), (i, b.second))
        };
        let (x, y) = if split_self || !P::CAPSULES {
            let bound = |(i, j): (u32, u32)| {
                let (a, b) = (&self.nodes[i as usize], &other.nodes[j as usize]);
                (i, j, a.gap::<P>(b, self_to_other, threshold))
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
                    a.gap::<P>(&other.nodes[j as usize], &InPlace, threshold),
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

    /// `max u . x` over every item, exactly (the items' own supports), by branch and bound
    /// on the nodes' boxes; or `at_least` when no item reaches it. A height some point of
    /// the body is known to reach, given as `at_least`, prunes every node below it from the
    /// start, and the answer stays the exact one.
    fn support(&self, u: DVec3, at_least: f64) -> f64 {
        self.highest(u, at_least, 0.0)
    }

    /// The hulls' lower bound on the distance between `self` placed by `self_to_other` (in
    /// `other`'s frame) and `other`: the gap between the bodies' projections on the
    /// direction GJK finds between their hulls. `None` without hulls, or when they overlap.
    fn floor(&self, other: &SphereTree<P>, self_to_other: &DAffine3) -> Option<Floor> {
        let closest = self
            .hull
            .as_ref()?
            .closest(other.hull.as_ref()?, self_to_other)?;
        Some(Floor {
            bound: self.gap_along(other, self_to_other, &closest),
            closest,
        })
    }

    /// The gap between the bodies' projections on a direction (m; a lower bound on their
    /// distance, up to `2 tolerance` below the projections' true gap: see `extent_above`),
    /// and that direction (unit, in `other`'s frame, from `other` towards `self`): a plane
    /// across which [`crate::collision::FastEngine`] bounds each body's motion over a box of
    /// joint values. The direction is `along` where given (a neighbouring box's, which spares
    /// the GJK), else GJK's between the bodies' outlines. `None` without outlines (points
    /// without `along`, empty bodies), or when the outlines overlap.
    pub fn plane_gap(
        &self,
        other: &SphereTree<P>,
        self_to_other: &DAffine3,
        tolerance: f64,
        along: Option<DVec3>,
    ) -> Option<(f64, DVec3)> {
        let (u, from_self, from_other) = match along {
            Some(u) => (u, f64::NEG_INFINITY, f64::NEG_INFINITY),
            None => {
                let closest = self
                    .outline
                    .as_ref()?
                    .closest(other.outline.as_ref()?, self_to_other)?;
                let u = closest.direction;
                // GJK's closest points lie between corners of the bodies, so each body reaches
                // as far as its point (see `floor`): the searches start there.
                let reached = |point: DVec3, along: DVec3| point.dot(along) - SUPPORT_MARGIN;
                (
                    u,
                    reached(closest.on_self - self_to_other.translation, -u),
                    reached(closest.on_other, u),
                )
            }
        };
        let near_self =
            -(self.extent_above(self_to_other.matrix3.transpose() * -u, from_self, tolerance)
                + (-u).dot(self_to_other.translation));
        let far_other = other.extent_above(u, from_other, tolerance);
        Some((near_self - far_other, u))
    }

    /// The gap between the bodies' projections on `closest.direction` (see
    /// [`SphereTree::floor`]), less rounding.
    fn gap_along(&self, other: &SphereTree<P>, self_to_other: &DAffine3, closest: &Closest) -> f64 {
        let u = closest.direction;
        // Along u (from `other` towards `self`): the nearest extent of `self`, moved, minus
        // the farthest of `other`. GJK's closest points lie on the hulls, between corners of
        // the bodies, so each body reaches at least as far as its point does (less a margin
        // far above rounding, so that the exact supports are what the searches return):
        // the searches start there and skip the nodes below (the convex scene of
        // bench/fcl_compare.py's distance 5% faster, C-spaces 0-3%, the same bytes).
        let reached = |point: DVec3, along: DVec3| point.dot(along) - SUPPORT_MARGIN;
        let near_self = -(self.support(
            self_to_other.matrix3.transpose() * -u,
            reached(closest.on_self - self_to_other.translation, -u),
        ) + (-u).dot(self_to_other.translation));
        near_self - other.support(u, reached(closest.on_other, u)) - ROUNDING
    }

    /// A height no item reaches above along `u`, from the boxes of the tree's top `levels`
    /// levels (minus infinity for an empty body): a few products, where an exact extent
    /// walks the tree.
    pub fn box_extent(&self, u: DVec3, levels: u32) -> f64 {
        if self.nodes.is_empty() {
            return f64::NEG_INFINITY;
        }
        self.box_height(0, u, levels) + ROUNDING
    }

    fn box_height(&self, index: u32, u: DVec3, levels: u32) -> f64 {
        let node = &self.nodes[index as usize];
        if node.leaf || levels == 0 {
            let reach: f64 = node.half_axes.iter().map(|h| h.dot(u).abs()).sum();
            return node.box_centre.dot(u) + reach;
        }
        self.box_height(node.first, u, levels - 1)
            .max(self.box_height(node.second, u, levels - 1))
    }

    /// A height no item reaches above along `u`, at most `tolerance` (m) above the highest
    /// item or above `reached`, a height that some point of the body is known to reach
    /// (minus infinity for an empty body). Only nodes reaching above the highest found are
    /// opened, and a node whose box reaches less than `tolerance` above it is taken at its
    /// box's height: the flat faces of real meshes hold hundreds of items within rounding
    /// of their height, which an exact search must each visit.
    fn extent_above(&self, u: DVec3, reached: f64, tolerance: f64) -> f64 {
        if self.nodes.is_empty() {
            return f64::NEG_INFINITY;
        }
        self.highest(u, reached, tolerance) + ROUNDING
    }

    /// The branch and bound behind [`SphereTree::support`] (`tolerance` 0) and
    /// [`SphereTree::extent_above`].
    fn highest(&self, u: DVec3, at_least: f64, tolerance: f64) -> f64 {
        let bound = |k: u32| {
            let n = &self.nodes[k as usize];
            let reach: f64 = n.half_axes.iter().map(|h| h.dot(u).abs()).sum();
            (k, 0, n.box_centre.dot(u) + reach)
        };
        let (mut best, mut above) = (at_least, f64::NEG_INFINITY);
        let mut stack = Stack::new();
        stack.items[0] = bound(0);
        while let Some((i, _, height)) = stack.pop() {
            if height <= best {
                continue;
            }
            if height <= best + tolerance {
                above = above.max(height);
                continue;
            }
            let node = &self.nodes[i as usize];
            if node.leaf {
                for (item, _) in self.leaf_items(node) {
                    best = best.max(item.support(u));
                }
                continue;
            }
            let (x, y) = (bound(node.first), bound(node.second));
            let (first, later) = if x.2 >= y.2 { (x, y) } else { (y, x) };
            stack.push(later);
            stack.push(first);
        }
        best.max(above)
    }

    /// Whether the bodies are proven farther apart than `threshold`: by the roots' bounds,
    /// else by the hulls' floor (GJK costs far more than a node test, so the roots first).
    fn apart_beyond(
        &self,
        other: &SphereTree<P>,
        self_to_other: &DAffine3,
        threshold: f64,
    ) -> bool {
        self.nodes[0].gap::<P>(&other.nodes[0], self_to_other, threshold) > threshold
            || self
                .floor(other, self_to_other)
                .is_some_and(|f| f.bound > threshold)
    }

    /// Whether some item under node `k` reaches above `level` along `u` (own frame), by the
    /// nodes' boxes; answers are kept in `memo` ([`WitnessPlane`]) for the node and the
    /// nodes below it that were decided.
    fn reaches_beyond(&self, k: u32, u: DVec3, level: f64, memo: &mut [u8]) -> bool {
        match memo[k as usize] {
            1 => return true,
            2 => return false,
            _ => {}
        }
        let node = &self.nodes[k as usize];
        let reach: f64 = node.half_axes.iter().map(|h| h.dot(u).abs()).sum();
        let beyond = if node.box_centre.dot(u) + reach <= level {
            false
        } else if node.leaf {
            self.leaf_items(node)
                .any(|(item, _)| item.support(u) > level)
        } else {
            self.reaches_beyond(node.first, u, level, memo)
                || self.reaches_beyond(node.second, u, level, memo)
        };
        memo[k as usize] = if beyond { 1 } else { 2 };
        beyond
    }

    /// The leaf holding the item nearest `point`, by branch and bound on the nodes' spheres.
    fn nearest_leaf(&self, point: DVec3) -> &Node {
        let (mut best, mut nearest) = (f64::INFINITY, 0);
        let mut stack = Stack::new();
        while let Some((i, _, gap)) = stack.pop() {
            let node = &self.nodes[i as usize];
            if gap >= best {
                continue;
            }
            if node.leaf {
                for (item, _) in self.leaf_items(node) {
                    let d = item.point_distance(point);
                    if d < best {
                        (best, nearest) = (d, i);
                    }
                }
                continue;
            }
            let gap = |k: u32| {
                let n = &self.nodes[k as usize];
                (k, 0, (n.centre - point).length() - n.radius)
            };
            let (x, y) = (gap(node.first), gap(node.second));
            let (first, later) = if x.2 <= y.2 { (x, y) } else { (y, x) };
            stack.push(later);
            stack.push(first);
        }
        &self.nodes[nearest as usize]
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
        if self.apart_beyond(other, self_to_other, upper) {
            return Proximity::Apart;
        }
        let mut witness = f64::INFINITY;
        let mut stack = Stack::new();
        while let Some((i, j, gap)) = stack.pop() {
            let (a, b) = (&self.nodes[i as usize], &other.nodes[j as usize]);
            if gap > upper {
                continue;
            }
            let apart = (self_to_other.transform_point3(a.centre) - b.centre).length();
            if apart + a.radius + b.radius < lower {
                return Proximity::Within;
            }
            if a.leaf && b.leaf {
                for (p, pb) in self.leaf_items(a) {
                    let pb = pb.moved(self_to_other);
                    let mut moved = None;
                    for (q, qb) in other.leaf_items(b) {
                        let apart = (pb.centre - qb.centre).length();
                        if apart - pb.radius - qb.radius > upper {
                            continue;
                        }
                        if apart + pb.radius + qb.radius < lower {
                            return Proximity::Within;
                        }
                        let p = moved.get_or_insert_with(|| p.placed(self_to_other));
                        if P::PLANAR && p.separation(q, pb.towards(qb, apart)) > upper {
                            continue;
                        }
                        if pb.gap::<P>(qb, upper) > upper {
                            continue;
                        }
                        let d = p.squared_distance_below(q, upper * upper).sqrt();
                        if d < lower {
                            return Proximity::Within;
                        }
                        if d <= upper {
                            witness = witness.min(d);
                            if lower <= 0.0 {
                                return Proximity::Between(witness);
                            }
                            // Apart is ruled out; only a pair below `lower` still changes
                            // the answer.
                            upper = lower;
                        }
                    }
                }
            } else {
                self.descend(other, self_to_other, (i, j), upper, &mut stack);
            }
        }
        if witness.is_finite() {
            Proximity::Between(witness)
        } else {
            Proximity::Apart
        }
    }

    /// The minimum distance between `self` placed by `self_to_other` (in `other`'s frame)
    /// and `other`, by branch and bound: node pairs whose spheres are farther apart than the
    /// best distance so far are skipped.
    ///
    /// Trees with hulls (pieces) stop as soon as a pair comes within [`HULL_TOLERANCE`] of
    /// the hulls' distance, and return that lower bound: the answer is then at most
    /// `HULL_TOLERANCE` short of the exact distance, never above it. Where the closest pair
    /// so far is two triangles, node pairs lying on their sides of the planes through its
    /// points are skipped (`WitnessPlane`), and the answer may fall short of it by twice
    /// `PLANE_SLACK` (5e-13 m).
    pub fn min_distance(&self, other: &SphereTree<P>, self_to_other: &DAffine3) -> f64 {
        if self.nodes.is_empty() || other.nodes.is_empty() {
            return f64::INFINITY;
        }
        let found = self.floor(other, self_to_other);
        let floor = found.map_or(f64::NEG_INFINITY, |f| f.bound);
        // The pieces under GJK's closest points: when the floor is tight, they are the
        // closest pair (or as close), and the search ends at its first leaf. Without a
        // floor (overlapping hulls: a ball in a torus's hole), the leaves nearest each
        // other's centre give a first distance near the answer: starting from the answer
        // itself would save only 3% more.
        let to_self = self_to_other.inverse();
        let (near_self, near_other) = match found {
            Some(f) => (
                self.nearest_leaf(to_self.transform_point3(f.closest.on_self)),
                other.nearest_leaf(f.closest.on_other),
            ),
            None => {
                let near_other =
                    other.nearest_leaf(self_to_other.transform_point3(self.nodes[0].centre));
                (
                    self.nearest_leaf(to_self.transform_point3(near_other.centre)),
                    near_other,
                )
            }
        };
        let mut best = f64::INFINITY;
        // The pair at `best`, the first of it placed.
        let mut closest: Option<(P, P)> = None;
        for (p, _) in self.leaf_items(near_self) {
            let p = p.placed(self_to_other);
            for (q, _) in other.leaf_items(near_other) {
                let d = p.squared_distance_below(q, best * best).sqrt();
                if d < best {
                    (best, closest) = (d, Some((p, *q)));
                }
            }
        }
        if best <= floor + HULL_TOLERANCE {
            return floor.min(best);
        }
        // The planes through `closest`, drawn again when it changes (`plane_stale`), and
        // which nodes reach past them.
        let mut plane: Option<WitnessPlane> = None;
        let mut plane_stale = true;
        let (mut self_memo, mut other_memo) = (Vec::new(), Vec::new());
        // The least floor of the node pairs pruned across a plane: the answer is at most it.
        let mut pruned = f64::INFINITY;
        // The items of each of `self`'s leaves moved into `other`'s frame once, however many
        // of `other`'s leaves they meet (dozens each, in the hole scene of
        // bench/fcl_compare.py): `first_moved[leaf]` indexes their bounds in `moved`, and
        // their placed pieces, placed when first needed.
        let mut first_moved: Vec<u32> = Vec::new();
        let mut moved: Vec<(ItemBound, Option<P>)> = Vec::new();
        let mut stack = Stack::new();
        while let Some((i, j, gap)) = stack.pop() {
            let (a, b) = (&self.nodes[i as usize], &other.nodes[j as usize]);
            if gap >= best {
                continue;
            }
            if plane_stale {
                plane_stale = false;
                plane = closest
                    .and_then(|(p, q)| p.witness(&q))
                    .and_then(|w| WitnessPlane::new(w, self_to_other));
                if plane.is_some() {
                    self_memo.clear();
                    self_memo.resize(self.nodes.len(), 0);
                    other_memo.clear();
                    other_memo.resize(other.nodes.len(), 0);
                }
            }
            if let Some(w) = &plane {
                if !other.reaches_beyond(j, w.normal, w.other_level, &mut other_memo)
                    && !self.reaches_beyond(i, w.self_way, w.self_level, &mut self_memo)
                {
                    pruned = pruned.min(w.floor);
                    continue;
                }
            }
            if a.leaf && b.leaf {
                if first_moved.is_empty() {
                    first_moved = vec![u32::MAX; self.nodes.len()];
                }
                if first_moved[i as usize] == u32::MAX {
                    first_moved[i as usize] = moved.len() as u32;
                    moved.extend(
                        self.leaf_items(a)
                            .map(|(_, pb)| (pb.moved(self_to_other), None)),
                    );
                }
                let first = first_moved[i as usize] as usize;
                let items = &self.items[a.first as usize..a.second as usize];
                for (p, (pb, placed)) in items.iter().zip(&mut moved[first..]) {
                    for (q, qb) in other.leaf_items(b) {
                        let apart = (qb.centre - pb.centre).length();
                        if apart - pb.radius - qb.radius >= best {
                            continue;
                        }
                        let p = placed.get_or_insert_with(|| p.placed(self_to_other));
                        if P::PLANAR && p.separation(q, pb.towards(qb, apart)) >= best {
                            continue;
                        }
                        // Each item's vertices against the other's slab (for triangles,
                        // the separating-axis test along both faces' normals): on
                        // bench/fcl_compare.py's hole scene it spares 59% of the exact
                        // distances left by the line between the spheres' centres (376 -> 154
                        // per in-hole pose), where the spheres against the slabs spared none;
                        // query on two arms 9% faster.
                        let across = |slab: &ItemBound, item: &P| {
                            let level = slab.normal.dot(slab.centre) + slab.shift;
                            let (high, low) =
                                (item.support(slab.normal), -item.support(-slab.normal));
                            (low - level).max(level - high) - slab.thickness
                        };
                        if P::PLANAR && (across(pb, q) >= best || across(qb, p) >= best) {
                            continue;
                        }
                        let d = p.squared_distance_below(q, best * best).sqrt();
                        if d < best {
                            (best, closest, plane_stale) = (d, Some((*p, *q)), true);
                        }
                    }
                }
                // Touching: nothing is closer, and intersecting meshes would otherwise
                // visit every pair of nodes along the intersection.
                if best == 0.0 {
                    return 0.0;
                }
                if best <= floor + HULL_TOLERANCE {
                    return floor.min(best);
                }
            } else {
                self.descend(other, self_to_other, (i, j), best, &mut stack);
            }
        }
        best.min(pruned)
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
        self.any_within_after(self_pose, other, other_pose, delta, slack, &mut None)
    }

    /// [`SphereTree::any_within`], trying first the pair `witness` found within delta at a
    /// neighbouring cell (item indices of `self` and `other`): neighbouring cells mostly
    /// collide by the same pair, and one pair costs far less than a search. `witness` is
    /// left holding the pair found, or `None` when there is none. The answer is the same
    /// whatever `witness` holds (indices out of range are ignored).
    pub fn any_within_after(
        &self,
        self_pose: &DAffine3,
        other: &SphereTree<P>,
        other_pose: &DAffine3,
        delta: f64,
        slack: f64,
        witness: &mut Option<(u32, u32)>,
    ) -> bool {
        let delta2 = delta * delta;
        let within = |i: usize, j: usize| {
            self.items[i]
                .placed(self_pose)
                .squared_distance(&other.items[j].placed(other_pose))
                <= delta2
        };
        if let Some((i, j)) = *witness {
            if (i as usize) < self.items.len()
                && (j as usize) < other.items.len()
                && within(i as usize, j as usize)
            {
                return true;
            }
        }
        *witness = None;
        if self.nodes.is_empty() || other.nodes.is_empty() {
            return false;
        }
        let self_to_other = other_pose.inverse() * *self_pose;
        let reach = delta + slack;
        let reach2 = reach * reach;
        if self.apart_beyond(other, &self_to_other, reach) {
            return false;
        }
        *witness = self.any_pair(other, &self_to_other, reach, |i, moved, j| {
            let q = &other.items[j];
            !(P::PLANAR
                && moved.separation(q, (q.anchor() - moved.anchor()).normalize_or_zero()) > reach)
                && moved.squared_distance_below(q, reach2) <= reach2
                && within(i, j)
        });
        witness.is_some()
    }

    /// The first pair (item indices) for which `found(index in self, that item placed in
    /// other's frame, index in other)` holds among the pairs whose bounds come within
    /// `threshold`, walking both trees depth first.
    fn any_pair(
        &self,
        other: &SphereTree<P>,
        self_to_other: &DAffine3,
        threshold: f64,
        found: impl Fn(usize, &P, usize) -> bool,
    ) -> Option<(u32, u32)> {
        let mut stack = Stack::new();
        while let Some((i, j, gap)) = stack.pop() {
            let (a, b) = (&self.nodes[i as usize], &other.nodes[j as usize]);
            if gap > threshold {
                continue;
            }
            if a.leaf && b.leaf {
                for ia in a.first as usize..a.second as usize {
                    let pb = self.spheres[ia].moved(self_to_other);
                    let mut moved = None;
                    for ib in b.first as usize..b.second as usize {
                        if pb.gap::<P>(&other.spheres[ib], threshold) > threshold {
                            continue;
                        }
                        let p = moved.get_or_insert_with(|| self.items[ia].placed(self_to_other));
                        if found(ia, p, ib) {
                            return Some((ia as u32, ib as u32));
                        }
                    }
                }
            } else {
                self.descend(other, self_to_other, (i, j), threshold, &mut stack);
            }
        }
        None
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Piece, PieceTree};
    use crate::testutil::Rng;
    use glam::DQuat;
    use proptest::prelude::*;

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

    fn random_pieces(rng: &mut Rng, count: usize) -> Vec<Piece> {
        (0..count)
            .map(|_| crate::testutil::random_piece(rng))
            .collect()
    }

    /// The plane certificate's heights ([`SphereTree::box_extent`],
    /// [`SphereTree::extent_above`]) never fall below the items' highest, the walked one
    /// stays within its tolerance of it, and the gap across the outlines' plane is never
    /// above the bodies' distance.
    #[test]
    fn extents_bound_the_items_and_plane_gaps_bound_the_distance() {
        let mut rng = Rng(0x91A4_E000_0001);
        let mut gaps = 0;
        for _ in 0..200 {
            let (a, b) = (random_pieces(&mut rng, 30), random_pieces(&mut rng, 20));
            let (tree_a, tree_b) = (PieceTree::new(&a), PieceTree::new(&b));
            let u = (rng.point() - DVec3::splat(0.5)).normalize();
            let highest = a.iter().map(|p| p.support(u)).fold(f64::MIN, f64::max);
            for levels in 0..4 {
                assert!(tree_a.box_extent(u, levels) >= highest, "{levels} levels");
            }
            let walked = tree_a.extent_above(u, f64::NEG_INFINITY, 1e-3);
            assert!(walked >= highest && walked <= highest + 1e-3 + 1e-9);
            let axis = (rng.point() - DVec3::splat(0.5)).normalize();
            let offset = (rng.point() - DVec3::splat(0.5)).normalize() * (0.4 + rng.next());
            let pose =
                DAffine3::from_rotation_translation(DQuat::from_axis_angle(axis, 3.0), offset);
            let distance = a
                .iter()
                .flat_map(|p| b.iter().map(move |q| p.placed(&pose).squared_distance(q)))
                .fold(f64::INFINITY, f64::min)
                .sqrt();
            if let Some((gap, towards)) = tree_a.plane_gap(&tree_b, &pose, 1e-3, None) {
                assert!(gap <= distance, "gap {gap} above the distance {distance}");
                assert!((towards.length() - 1.0).abs() < 1e-12);
                // Along a given direction the walks start from nothing known, and land
                // within their tolerance of the same heights.
                let (given, along) = tree_a
                    .plane_gap(&tree_b, &pose, 1e-3, Some(towards))
                    .expect("a direction given");
                assert_eq!(along, towards);
                assert!((given - gap).abs() <= 2e-3 + 1e-9, "{given} against {gap}");
                gaps += 1;
            }
            let (given, _) = tree_a
                .plane_gap(&tree_b, &pose, 1e-3, Some(u))
                .expect("a direction given");
            assert!(
                given <= distance,
                "gap {given} along u above the distance {distance}"
            );
        }
        assert!(gaps > 50, "{gaps} plane gaps");
    }

    /// Trees of mixed pieces find a pair of core gap below a threshold exactly when brute
    /// force over all pairs does, negative thresholds (sunk solids) included.
    #[test]
    fn cores_within_agrees_with_brute_force() {
        let mut rng = Rng(0xC0FE_7E57_0001);
        let (mut found, mut missed) = (0, 0);
        for _ in 0..200 {
            let (a, b) = (random_pieces(&mut rng, 30), random_pieces(&mut rng, 20));
            let (ta, tb) = (PieceTree::new(&a), PieceTree::new(&b));
            let a_to_b = DAffine3::from_translation((rng.point() - DVec3::splat(0.5)) * 0.5)
                * DAffine3::from_axis_angle(
                    DVec3::new(0.3, -1.0, 0.2).normalize(),
                    rng.next() * 6.0,
                );
            let least = a
                .iter()
                .flat_map(|p| {
                    let p = p.placed(&a_to_b);
                    b.iter().map(move |q| p.core_gap(q))
                })
                .fold(f64::INFINITY, f64::min);
            for threshold in [-0.1, -0.03, -0.01, 0.0, 0.02] {
                let truth = least < threshold;
                assert_eq!(
                    ta.cores_within(&tb, &a_to_b, threshold),
                    truth,
                    "{least} against {threshold}"
                );
                if truth {
                    found += 1;
                } else {
                    missed += 1;
                }
            }
        }
        assert!(found > 100 && missed > 100, "{found} found, {missed} not");
    }

    /// `n` random triangles of about `size`, their centres spread over a box of `spread`
    /// about the origin.
    fn triangle_soup(rng: &mut Rng, n: usize, spread: DVec3, size: f64) -> Vec<Piece> {
        (0..n)
            .map(|_| {
                let c = (rng.point() - DVec3::splat(0.5)) * spread;
                Piece::Triangle([0, 1, 2].map(|_| c + (rng.point() - DVec3::splat(0.5)) * size))
            })
            .collect()
    }

    /// Triangle trees against brute force over all triangle pairs, on random small meshes
    /// (triangle soups) placed near, apart and crossing.
    #[test]
    fn triangle_queries_agree_with_brute_force() {
        let mut rng = Rng(0x7E57_7E57_0000_0001);
        let soup = |rng: &mut Rng, n| triangle_soup(rng, n, DVec3::splat(0.3), 0.05);
        let (mut within, mut apart) = (0, 0);
        for _ in 0..150 {
            let (a, b) = (soup(&mut rng, 40), soup(&mut rng, 30));
            let (ta, tb) = (PieceTree::new(&a), PieceTree::new(&b));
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
            let measured = ta.min_distance(&tb, &a_to_b);
            assert!(
                measured <= truth + 1e-12 && measured >= truth - HULL_TOLERANCE - 1e-12,
                "{measured} against {truth}"
            );
            let delta = 0.005 + 0.03 * rng.next();
            assert_eq!(
                ta.any_within(&pose_a, &tb, &pose_b, delta, 1e-9),
                truth2 <= delta * delta
            );
            // Whatever pair is tried first, the same answer, and the pair left behind is
            // within delta.
            let tried = (rng.next() * 40.0) as u32;
            let mut witness = Some((tried, (rng.next() * 30.0) as u32));
            let found = ta.any_within_after(&pose_a, &tb, &pose_b, delta, 1e-9, &mut witness);
            assert_eq!(found, truth2 <= delta * delta);
            assert_eq!(witness.is_some(), found);
            if let Some((i, j)) = witness {
                let (p, q) = (ta.items[i as usize], tb.items[j as usize]);
                assert!(p.placed(&pose_a).squared_distance(&q.placed(&pose_b)) <= delta * delta);
                // Tried first next time, it decides at once.
                let kept = witness;
                assert!(ta.any_within_after(&pose_a, &tb, &pose_b, delta, 1e-9, &mut witness));
                assert_eq!(witness, kept);
            }
            if truth > 0.011 {
                let verdict = ta.proximity(&tb, &a_to_b, truth - 0.01, truth + 0.01);
                assert!(
                    matches!(verdict, Proximity::Between(w) if w >= truth - 1e-12 && w <= truth + 0.01),
                    "{verdict:?}"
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

    /// The pieces under node `k` of `tree`.
    fn items_under(tree: &PieceTree, k: u32) -> Vec<Piece> {
        let mut stack = vec![k];
        let mut found = Vec::new();
        while let Some(k) = stack.pop() {
            let node = &tree.nodes[k as usize];
            if node.leaf {
                found.extend_from_slice(&tree.items[node.first as usize..node.second as usize]);
            } else {
                stack.extend([node.first, node.second]);
            }
        }
        found
    }

    /// Every node pair's gap is at most the distance between the pieces under the two
    /// nodes, at every level: on flat patches side by side, offset and tilted (where the
    /// direction between the boxes' middle rectangles does the work), and on random pieces.
    #[test]
    fn node_gaps_bound_their_contents() {
        let mut rng = Rng(0x6A95_0001);
        let patch = |rng: &mut Rng, n| triangle_soup(rng, n, DVec3::new(0.3, 0.3, 0.004), 0.03);
        let (mut pairs, mut tight) = (0, 0);
        for round in 0..40 {
            let (a, b) = if round % 2 == 0 {
                (patch(&mut rng, 24), patch(&mut rng, 24))
            } else {
                let mut random = |n| {
                    (0..n)
                        .map(|_| crate::testutil::random_piece(&mut rng))
                        .collect::<Vec<_>>()
                };
                (random(12), random(12))
            };
            let (ta, tb) = (PieceTree::new(&a), PieceTree::new(&b));
            let a_to_b = DAffine3::from_translation(DVec3::new(
                0.2 * rng.next(),
                0.2 * rng.next(),
                0.02 + 0.1 * rng.next(),
            )) * DAffine3::from_axis_angle(
                (rng.point() - DVec3::splat(0.5)).normalize(),
                0.5 * rng.next(),
            );
            for i in 0..ta.nodes.len() as u32 {
                let mine: Vec<Piece> = items_under(&ta, i)
                    .iter()
                    .map(|p| p.placed(&a_to_b))
                    .collect();
                for j in 0..tb.nodes.len() as u32 {
                    let theirs = items_under(&tb, j);
                    let truth = mine
                        .iter()
                        .flat_map(|p| theirs.iter().map(move |q| p.squared_distance(q)))
                        .fold(f64::INFINITY, f64::min)
                        .sqrt();
                    let (x, y) = (&ta.nodes[i as usize], &tb.nodes[j as usize]);
                    let gap = x.gap::<Piece>(y, &a_to_b, f64::INFINITY);
                    let moved_first = x.placed(&a_to_b).gap::<Piece>(y, &InPlace, f64::INFINITY);
                    for bound in [gap, moved_first] {
                        assert!(bound <= truth + 1e-12, "nodes {i}, {j}: {bound} > {truth}");
                    }
                    pairs += 1;
                    tight += usize::from(truth > 0.0 && gap > 0.5 * truth);
                }
            }
        }
        assert!(
            tight > pairs / 4,
            "{tight} of {pairs} node gaps within half the distance"
        );
    }

    /// A sheet of `2 n^2` triangles over a square `size` wide, at height `z(x, y)`.
    fn sheet(n: usize, size: f64, z: impl Fn(f64, f64) -> f64) -> Vec<Piece> {
        let at = |i: usize, j: usize| {
            let (x, y) = (
                (i as f64 / n as f64 - 0.5) * size,
                (j as f64 / n as f64 - 0.5) * size,
            );
            DVec3::new(x, y, z(x, y))
        };
        (0..n)
            .flat_map(|i| (0..n).map(move |j| (i, j)))
            .flat_map(|(i, j)| {
                let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
                [Piece::Triangle([a, b, c]), Piece::Triangle([a, c, d])]
            })
            .collect()
    }

    /// Node pairs found wholly on their sides of the planes through a closest pair are no
    /// closer than the planes are apart, and `reaches_beyond` answers as the items do, on two
    /// gently curved sheets facing each other (where the planes prune) and on soups; the
    /// exact search, which prunes across them, agrees with brute force.
    #[test]
    fn witness_planes_bound_the_pairs_they_prune() {
        let mut rng = Rng(0x91A7_0001);
        // Each node's answer, held to its items'.
        let beyond = |tree: &PieceTree, way: DVec3, level: f64| -> Vec<bool> {
            let mut memo = vec![0; tree.nodes.len()];
            (0..tree.nodes.len() as u32)
                .map(|k| {
                    let found = tree.reaches_beyond(k, way, level, &mut memo);
                    let reach = items_under(tree, k).iter().any(|p| p.support(way) > level);
                    assert_eq!(found, reach, "node {k}");
                    found
                })
                .collect()
        };
        let (mut pairs, mut pruned, mut reaching) = (0, 0, [0, 0]);
        for round in 0..24 {
            let bend = 0.2 + 0.4 * rng.next();
            let (a, b) = if round % 3 < 2 {
                (
                    // Bulging towards each other, their corners curling back past the
                    // bulges' tips: not convex, so the hulls' floor falls short, and parts of
                    // each reach past the planes.
                    sheet(8, 0.2, |x, y| {
                        0.05 + bend * (x * x + y * y) - 100.0 * (x * x * y * y)
                    }),
                    sheet(8, 0.2, |x, y| {
                        80.0 * (x * x * y * y) - bend * (x * x + y * y)
                    }),
                )
            } else {
                let soup = |rng: &mut Rng| triangle_soup(rng, 30, DVec3::splat(0.2), 0.04);
                (soup(&mut rng), soup(&mut rng))
            };
            let (ta, tb) = (PieceTree::new(&a), PieceTree::new(&b));
            // Any direction and level: half the items reach past the level.
            let u = (rng.point() - DVec3::splat(0.5)).normalize();
            let mut heights: Vec<f64> = a.iter().map(|p| p.support(u)).collect();
            heights.sort_by(f64::total_cmp);
            let level = heights[heights.len() / 2];
            beyond(&ta, u, level);
            let a_to_b = DAffine3::from_translation(
                DVec3::new(0.02, -0.01, 0.3 * (round % 3 / 2) as f64) * rng.next(),
            ) * DAffine3::from_axis_angle(
                (rng.point() - DVec3::splat(0.5)).normalize(),
                0.2 * rng.next(),
            );
            let placed: Vec<Piece> = a.iter().map(|p| p.placed(&a_to_b)).collect();
            let (p, q) = placed
                .iter()
                .flat_map(|p| b.iter().map(move |q| (p, q)))
                .min_by(|x, y| {
                    x.0.squared_distance(x.1)
                        .total_cmp(&y.0.squared_distance(y.1))
                })
                .expect("pieces");
            let truth = p.squared_distance(q).sqrt();
            let measured = ta.min_distance(&tb, &a_to_b);
            assert!(
                measured <= truth + 1e-12 && measured >= truth - HULL_TOLERANCE - 1e-12,
                "{measured} against {truth}"
            );
            // Touching pieces end the search before any plane is drawn.
            if truth == 0.0 {
                continue;
            }
            let plane =
                WitnessPlane::new(p.witness(q).expect("triangles"), &a_to_b).expect("apart");
            assert!(
                (plane.floor - truth).abs() < 1e-11,
                "{} against {truth}",
                plane.floor
            );
            let (mine, theirs) = (
                beyond(&ta, plane.self_way, plane.self_level),
                beyond(&tb, plane.normal, plane.other_level),
            );
            for (k, (found, tree)) in [(&mine, &ta), (&theirs, &tb)].into_iter().enumerate() {
                reaching[k] += found
                    .iter()
                    .zip(&tree.nodes)
                    .filter(|(b, n)| **b && n.leaf)
                    .count();
            }
            let below: Vec<Vec<Piece>> = (0..tb.nodes.len() as u32)
                .map(|j| items_under(&tb, j))
                .collect();
            for i in (0..ta.nodes.len()).filter(|&i| !mine[i]) {
                let mine: Vec<Piece> = items_under(&ta, i as u32)
                    .iter()
                    .map(|p| p.placed(&a_to_b))
                    .collect();
                for j in (0..tb.nodes.len()).filter(|&j| !theirs[j]) {
                    let closest = mine
                        .iter()
                        .flat_map(|p| below[j].iter().map(move |q| p.squared_distance(q)))
                        .fold(f64::INFINITY, f64::min)
                        .sqrt();
                    assert!(
                        closest >= plane.floor,
                        "nodes {i}, {j}: {closest} < {}",
                        plane.floor
                    );
                    pruned += 1;
                }
            }
            pairs += ta.nodes.len() * tb.nodes.len();
        }
        assert!(
            pruned > pairs / 20,
            "{pruned} of {pairs} node pairs across the planes"
        );
        assert!(
            reaching.iter().all(|&n| n > 20),
            "{reaching:?} leaves reaching past the planes"
        );
    }

    /// A node's capsule and box hold every point of its items, grown by their inflation; the
    /// capsule is far thinner than its sphere for a long set, the box for a flat one.
    #[test]
    fn capsules_hold_their_points() {
        let mut rng = Rng(0xCA95_0001);
        for stretch in [1.0, 10.0, 100.0] {
            let points: Vec<DVec3> = (0..200)
                .map(|_| {
                    let p = rng.point() - DVec3::splat(0.5);
                    DAffine3::from_axis_angle(DVec3::new(1.0, 2.0, 3.0).normalize(), 0.7)
                        .transform_point3(p * DVec3::new(stretch, 1.0, 0.5))
                })
                .collect();
            let inflation: Vec<f64> = (0..points.len()).map(|_| 0.1 * rng.next()).collect();
            let ([a, b], thickness) = capsule(&points, &inflation, DVec3::X);
            for (p, grow) in points.iter().zip(&inflation) {
                let d = segment_segment_squared(*p, *p, a, b).sqrt() + grow;
                assert!(d <= thickness, "{d} > {thickness}");
            }
            if stretch == 100.0 {
                assert!(thickness < 0.05 * (b - a).length(), "{thickness}");
            }
            let (centre, half_axes) = oriented_box(&points, &inflation);
            for (p, grow) in points.iter().zip(&inflation) {
                for h in half_axes {
                    let along = (*p - centre).dot(h.normalize()).abs() + grow;
                    assert!(along <= h.length(), "{along} > {}", h.length());
                }
            }
            // Orthogonal axes: a point is projected onto a node's middle rectangle by clamping
            // its coordinate along each axis on its own, which is the projection only then.
            for (i, j) in [(0, 1), (1, 2), (0, 2)] {
                let cosine = half_axes[i].normalize().dot(half_axes[j].normalize());
                assert!(cosine.abs() < 1e-12, "axes {i} and {j}: cosine {cosine}");
            }
            // The box is flat where the points are: the thinnest half axis is about the
            // points' own half thickness (0.25) plus the largest inflation (0.1).
            let thinnest = half_axes
                .iter()
                .map(|h| h.length())
                .fold(f64::INFINITY, f64::min);
            assert!(thinnest < 0.4, "{thinnest}");
        }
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
            let verdict = ta.proximity(&tb, &a_to_b, lo, hi);
            assert!(
                matches!(verdict, Proximity::Between(w) if w >= truth - 1e-12 && w <= hi),
                "{verdict:?}"
            );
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

    /// A random body: a soup of triangles (not convex), a box, a ball and a rod, around
    /// the origin.
    fn body(rng: &mut Rng, triangles: usize) -> Vec<Piece> {
        let mut near = |scale: f64| (rng.point() - DVec3::splat(0.5)) * scale;
        let mut pieces: Vec<Piece> = (0..triangles)
            .map(|_| {
                let c = near(0.3);
                Piece::Triangle([c + near(0.05), c + near(0.05), c + near(0.05)])
            })
            .collect();
        let turn = DQuat::from_axis_angle(near(1.0).normalize(), near(6.0).x);
        let (h, centre) = (near(0.2).abs() + DVec3::splat(0.01), near(0.3));
        pieces.push(Piece::Cuboid {
            centre,
            half_axes: [
                turn * DVec3::X * h.x,
                turn * DVec3::Y * h.y,
                turn * DVec3::Z * h.z,
            ],
        });
        pieces.push(Piece::Sphere {
            centre: near(0.3),
            radius: 0.02 + near(0.1).x.abs(),
        });
        pieces.push(Piece::Cylinder {
            ends: [near(0.3), near(0.3)],
            radius: 0.03,
        });
        pieces
    }

    /// The exact distance, over every pair of placed pieces.
    fn brute(a: &[Piece], a_to_b: &DAffine3, b: &[Piece]) -> f64 {
        a.iter()
            .flat_map(|p| b.iter().map(move |q| p.placed(a_to_b).squared_distance(q)))
            .fold(f64::INFINITY, f64::min)
            .sqrt()
    }

    fn pose(rng: &mut Rng, reach: f64) -> DAffine3 {
        let axis = (rng.point() - DVec3::splat(0.5)).normalize();
        DAffine3::from_rotation_translation(
            DQuat::from_axis_angle(axis, rng.next() * 6.0),
            (rng.point() - DVec3::splat(0.5)) * reach,
        )
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(300))]

        /// The hulls' floor is a lower bound on every body, convex or not, with primitives;
        /// a tree's support is its items' largest.
        #[test]
        fn the_floor_never_exceeds_the_distance(seed in 1u64.., triangles in 0usize..40, reach in 0.1f64..2.0) {
            let mut rng = Rng(seed);
            let (a, b) = (body(&mut rng, triangles), body(&mut rng, triangles));
            let (ta, tb) = (PieceTree::new(&a), PieceTree::new(&b));
            let u = (rng.point() - DVec3::splat(0.5)).normalize();
            let highest = a.iter().map(|p| p.support(u)).fold(f64::NEG_INFINITY, f64::max);
            prop_assert_eq!(ta.support(u, f64::NEG_INFINITY), highest);
            prop_assert_eq!(ta.support(u, highest - 1e-6), highest);
            prop_assert_eq!(ta.support(u, highest + 1.0), highest + 1.0);
            let a_to_b = pose(&mut rng, reach);
            let truth = brute(&a, &a_to_b, &b);
            if let Some(floor) = ta.floor(&tb, &a_to_b) {
                prop_assert!(floor.bound <= truth, "floor {} above the distance {truth}", floor.bound);
            }
            let measured = ta.min_distance(&tb, &a_to_b);
            prop_assert!(
                measured <= truth + 1e-12 && measured >= truth - HULL_TOLERANCE - 1e-12,
                "{measured} against {truth}"
            );
        }
    }

    proptest! {
        // Brute force over two hulls' triangles is slow in debug builds.
        #![proptest_config(ProptestConfig::with_cases(40))]

        /// On convex bodies apart, the floor is the distance: the certificate the exact
        /// search stops on.
        #[test]
        fn the_floor_is_the_distance_of_convex_bodies(seed in 1u64..) {
            let mut rng = Rng(seed);
            let convex = crate::geometry::hull::tests::convex;
            let (a, b) = (convex(&mut rng), convex(&mut rng));
            let mut a_to_b = pose(&mut rng, 0.1);
            a_to_b.translation += DVec3::new(0.45, 0.0, 0.0);
            let truth = brute(&a, &a_to_b, &b);
            let floor = PieceTree::new(&a).floor(&PieceTree::new(&b), &a_to_b).expect("apart");
            prop_assert!(floor.bound <= truth && truth - floor.bound < 1e-9, "{} against {truth}", floor.bound);
        }
    }
}
