//! A tree node's bounds: a sphere, a capsule along its principal axis and a box along its
//! principal axes, fitted to its contents and placed by a rigid transform.

use super::*;
use glam::{DAffine3, DVec3};

/// A node's bounds and either its two children or its range of items. Three bounds: a
/// sphere (cheap, and the only one that bounds the farthest pair from above), a capsule
/// along the node's principal axis, which holds a long link or a long thin triangle far
/// more tightly (a 1 m gun barrel's node sphere is 0.5 m, its capsule 2 cm), and a box
/// along its principal axes, which holds a curved patch tightly along its normal.
#[derive(Debug, Clone, Copy)]
pub(super) struct Node {
    pub(super) centre: DVec3,
    pub(super) radius: f64,
    /// The capsule's segment and radius.
    pub(super) ends: [DVec3; 2],
    pub(super) thickness: f64,
    /// An oriented box along the principal axes: its centre and its three half axes
    /// (directions scaled by the half extents), widest first. A flat patch facing another
    /// body is thin along the line between them, where a sphere or capsule is as thick as
    /// it is wide.
    pub(super) box_centre: DVec3,
    pub(super) half_axes: [DVec3; 3],
    /// `1 / |h|^2` for the two widest half axes `h` (0 for a zero one): the box's middle
    /// rectangle, onto which [`Node::gap`] projects points.
    pub(super) rect_inverse: [f64; 2],
    /// Children (`left`, `right`) for inner nodes; item range (`start`, `end`) for leaves.
    pub(super) first: u32,
    pub(super) second: u32,
    pub(super) leaf: bool,
    /// The range of the items under the node, inner or leaf: an exact distance search
    /// compares points a small subtree at a time ([`Primitive::DISTANCE_LEAF`]).
    pub(super) items: [u32; 2],
}

/// Where a node's geometry goes before two nodes are compared: a rigid transform, or
/// nowhere (a node already moved into the other's frame).
pub(super) trait Placement {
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
pub(super) struct InPlace;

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
    pub(super) fn placed(&self, pose: &DAffine3) -> Node {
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
    /// 5% faster on `bench/fcl_compare.py`'s hole scene, the same elsewhere). Points' nodes
    /// are bounded by their spheres alone unless `tight` is asked: a C-space's thresholds
    /// are decided high in the trees, where spheres are cheaper, but an exact distance
    /// between two clouds is proven at their leaves, where the boxes of flat patches of
    /// points prune half the node pairs the spheres leave (the example's point-cloud query
    /// 3.5 -> 1.85 ms per configuration).
    #[inline]
    pub(super) fn gap<P: Primitive>(
        &self,
        other: &Node,
        self_to_other: &impl Placement,
        threshold: f64,
        tight: bool,
    ) -> f64 {
        let spheres =
            (self_to_other.point(self.centre) - other.centre).length() - self.radius - other.radius;
        if spheres > threshold || !(P::CAPSULES || tight) {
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
pub(super) fn covariance(points: &[DVec3]) -> (DVec3, glam::DMat3) {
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
pub(super) fn oriented_box(points: &[DVec3], inflation: &[f64]) -> (DVec3, [DVec3; 3]) {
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
pub(super) fn capsule(points: &[DVec3], inflation: &[f64], longest: DVec3) -> ([DVec3; 2], f64) {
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
