//! Two trees compared across a plane: the bodies' extents along a normal, the gap between
//! their projections, and the planes through a closest pair that prune node pairs.

use super::*;
use crate::geometry::hull::Closest;
use glam::{DAffine3, DVec3};

/// How far (m) a node's contents may reach past a [`WitnessPlane`] and still count as on
/// its side: far above the rounding of products of coordinates of a few metres (1e-15),
/// far below what the distances are compared to.
pub(super) const PLANE_SLACK: f64 = 2.5e-13;

/// The planes through the closest pair of items [`SphereTree::min_distance`] has found, both
/// normal to the line between its two points. Where a node of the first body lies wholly
/// beyond its point's plane and a node of the second wholly behind its own, no pair of
/// theirs is closer than the planes are apart: between two nearly parallel surfaces
/// (a UR5's upper arm and wrist, 0.3 m apart), hundreds of node pairs whose boxes reach
/// within the best distance lie there, and are pruned without their boxes.
pub(super) struct WitnessPlane {
    /// Unit, in the second body's frame, from its point towards the first's.
    pub(super) normal: DVec3,
    /// `-normal` in the first body's own frame, and the level along it that none of the
    /// first body's items exceed when the node lies beyond its plane.
    pub(super) self_way: DVec3,
    pub(super) self_level: f64,
    /// The level along `normal` that none of the second body's items exceed when the node
    /// lies behind its plane.
    pub(super) other_level: f64,
    /// How far apart the two levels are: no pair of a pruned node pair comes closer.
    pub(super) floor: f64,
}

impl WitnessPlane {
    /// The planes through `on_self` and `on_other` (in the second body's frame), the first
    /// body placed there by `self_to_other`; `None` when the points meet.
    pub(super) fn new(
        (on_self, on_other): (DVec3, DVec3),
        self_to_other: &DAffine3,
    ) -> Option<Self> {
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

impl<P: Primitive> SphereTree<P> {
    /// `max u . x` over every item, exactly (the items' own supports), by branch and bound
    /// on the nodes' boxes; or `at_least` when no item reaches it. A height some point of
    /// the body is known to reach, given as `at_least`, prunes every node below it from the
    /// start, and the answer stays the exact one.
    pub(super) fn support(&self, u: DVec3, at_least: f64) -> f64 {
        self.highest(u, at_least, 0.0)
    }

    /// The hulls' lower bound on the distance between `self` placed by `self_to_other` (in
    /// `other`'s frame) and `other`: the gap between the bodies' projections on the
    /// direction GJK finds between their hulls. `None` without hulls, or when they overlap.
    pub(super) fn floor(&self, other: &SphereTree<P>, self_to_other: &DAffine3) -> Option<Floor> {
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
    pub(super) fn gap_along(
        &self,
        other: &SphereTree<P>,
        self_to_other: &DAffine3,
        closest: &Closest,
    ) -> f64 {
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

    pub(super) fn box_height(&self, index: u32, u: DVec3, levels: u32) -> f64 {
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
    pub(super) fn extent_above(&self, u: DVec3, reached: f64, tolerance: f64) -> f64 {
        if self.nodes.is_empty() {
            return f64::NEG_INFINITY;
        }
        self.highest(u, reached, tolerance) + ROUNDING
    }

    /// The branch and bound behind [`SphereTree::support`] (`tolerance` 0) and
    /// [`SphereTree::extent_above`].
    pub(super) fn highest(&self, u: DVec3, at_least: f64, tolerance: f64) -> f64 {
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
    pub(super) fn apart_beyond(
        &self,
        other: &SphereTree<P>,
        self_to_other: &DAffine3,
        threshold: f64,
    ) -> bool {
        self.nodes[0].gap::<P>(&other.nodes[0], self_to_other, threshold, false) > threshold
            || self
                .floor(other, self_to_other)
                .is_some_and(|f| f.bound > threshold)
    }

    /// Whether some item under node `k` reaches above `level` along `u` (own frame), by the
    /// nodes' boxes; answers are kept in `memo` ([`WitnessPlane`]) for the node and the
    /// nodes below it that were decided.
    pub(super) fn reaches_beyond(&self, k: u32, u: DVec3, level: f64, memo: &mut [u8]) -> bool {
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
}
