//! What a tree holds: points or pieces ([`Primitive`]), with their bounds, their exact
//! distances and, for pieces, the body's outline (its convex hull).

use super::*;
use crate::geometry::hull::Hull;
use crate::geometry::triangle::triangle_closest_points;
use crate::geometry::Piece;
use glam::{DAffine3, DVec3};

/// What a tree holds: points (the point-cloud method) or pieces (the surface method).
pub trait Primitive: Copy + Send + Sync {
    /// Primitives per leaf: small enough to prune well, large enough to amortise a node
    /// (measured: 8 for points, 4 for pieces, whose distance costs far more).
    const LEAF: usize;
    /// Items an exact distance search compares at once, a subtree of leaves for points:
    /// their distances are cheap and their nodes' bounds many (the example's point-cloud
    /// query 1.75 -> 1.12 ms per configuration with 32; 16: 1.29, 64: 1.41), while a
    /// C-space's thresholds are decided higher in the trees, where the leaves of 8 pay
    /// (its point-cloud C-space at step 2 in 1.09 s, against 1.71 s with leaves of 32).
    const DISTANCE_LEAF: usize;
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
    const DISTANCE_LEAF: usize = 32;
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
        crate::geometry::squared_distance(*self, *other)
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
    const DISTANCE_LEAF: usize = 4;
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
pub(super) fn outline<P: Primitive>(items: &[P]) -> Option<Hull> {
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
