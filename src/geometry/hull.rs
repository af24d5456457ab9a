//! A body's convex hull, for the certificate that ends the search for two bodies' exact
//! distance.
//!
//! A body lies inside its convex hull, so the distance between two hulls bounds the bodies'
//! distance from below. When the closest features of two bodies lie on their hulls (bodies
//! far apart, convex parts facing each other: most pairs of an arm's C-space), the two agree,
//! and a branch-and-bound search for the exact distance may stop as soon as it finds a pair
//! of pieces that close, instead of proving the minimum over every node pair near it (which
//! is most of the work: far pairs have many node pairs within millimetres of their minimum).
//!
//! This module finds the direction: parry's GJK between the hulls, whose support function
//! climbs the hull's vertex graph. The bound itself is measured along that direction by the
//! trees ([`super::SphereTree`]), over every piece, so it depends neither on GJK's tolerance
//! nor on the hull being computed exactly: projections on a unit vector never lengthen a
//! distance.

use super::Piece;
use glam::{DAffine3, DVec3};
use parry3d_f64::math::Pose;
use parry3d_f64::query::details::closest_points_support_map_support_map_with_params;
use parry3d_f64::query::gjk::{GJKResult, VoronoiSimplex};
use parry3d_f64::shape::SupportMap;
use std::cell::Cell;

/// Below this many hull vertices a linear scan beats climbing the vertex graph.
const CLIMB_FROM: usize = 32;

/// The vertices and edges of the convex hull of a body's corners (triangle and box
/// corners), and its round pieces (spheres and cylinders), for GJK's support function.
#[derive(Debug, Clone)]
pub struct Hull {
    round: Vec<Piece>,
    vertices: Vec<DVec3>,
    /// `neighbours[offsets[i]..offsets[i + 1]]` are the vertices joined to vertex `i`;
    /// empty when the vertices are scanned instead.
    offsets: Vec<u32>,
    neighbours: Vec<u32>,
    /// The mean of the vertices and of the round pieces' centres: GJK starts along the line
    /// between two hulls' centres.
    centre: DVec3,
}

/// Where GJK finds two hulls closest: a point on each (in the second body's frame) and the
/// unit direction from the second towards the first.
#[derive(Debug, Clone, Copy)]
pub struct Closest {
    /// On the first body's hull.
    pub on_self: DVec3,
    /// On the second body's hull.
    pub on_other: DVec3,
    /// From `on_other` towards `on_self`.
    pub direction: DVec3,
}

impl Hull {
    /// The hull of `pieces` (in the body's frame).
    pub fn new(pieces: &[Piece]) -> Self {
        let mut corners = Vec::new();
        let mut round = Vec::new();
        for piece in pieces {
            match piece {
                Piece::Triangle(_) | Piece::Cuboid { .. } => piece.hull_points(&mut corners),
                Piece::Sphere { .. } | Piece::Cylinder { .. } => round.push(*piece),
            }
        }
        Self::of(corners, round)
    }

    /// The hull of a point cloud (in the body's frame).
    pub fn of_points(points: &[DVec3]) -> Self {
        Self::of(points.to_vec(), Vec::new())
    }

    fn of(mut corners: Vec<DVec3>, round: Vec<Piece>) -> Self {
        let key = |p: &DVec3| p.to_array().map(f64::to_bits);
        corners.sort_unstable_by_key(key);
        corners.dedup_by_key(|p| key(p));
        let (vertices, offsets, neighbours) = match (corners.len() >= CLIMB_FROM)
            .then(|| parry3d_f64::transformation::try_convex_hull(&corners).ok())
            .flatten()
        {
            Some((vertices, triangles)) => {
                let mut edges: Vec<(u32, u32)> = triangles
                    .iter()
                    .flat_map(|[a, b, c]| [(*a, *b), (*b, *c), (*c, *a)])
                    .flat_map(|(a, b)| [(a, b), (b, a)])
                    .collect();
                edges.sort_unstable();
                edges.dedup();
                let mut offsets = vec![0u32; vertices.len() + 1];
                for (a, _) in &edges {
                    offsets[*a as usize + 1] += 1;
                }
                for i in 0..vertices.len() {
                    offsets[i + 1] += offsets[i];
                }
                let neighbours = edges.into_iter().map(|(_, b)| b).collect();
                (vertices, offsets, neighbours)
            }
            None => (corners, Vec::new(), Vec::new()),
        };
        let anchors = vertices
            .iter()
            .copied()
            .chain(round.iter().map(Piece::anchor));
        let count = vertices.len() + round.len();
        let centre = anchors.sum::<DVec3>() / count.max(1) as f64;
        Hull {
            round,
            vertices,
            offsets,
            neighbours,
            centre,
        }
    }

    /// Where the hull of `self` placed by `self_to_other` (in `other`'s frame) and the hull
    /// of `other` are closest, by GJK; `None` when they overlap.
    pub fn closest(&self, other: &Hull, self_to_other: &DAffine3) -> Option<Closest> {
        let (scale, rotation, translation) = self_to_other.to_scale_rotation_translation();
        debug_assert!((scale - DVec3::ONE).abs().max_element() < 1e-9);
        let pose = Pose::from_parts(translation, rotation);
        let (moving, fixed) = (Climber::new(self), Climber::new(other));
        let GJKResult::ClosestPoints(on_other, on_self, direction) =
            closest_points_support_map_support_map_with_params(
                &pose,
                &fixed,
                &moving,
                f64::MAX,
                &mut VoronoiSimplex::new(),
                // From `other`'s centre towards `self`'s. Parry's default, the way from
                // `self`'s origin to `other`'s, starts GJK at the far side of the bodies'
                // difference: bench/fcl_compare.py's convex distance 0.033 -> 0.027 ms and
                // its decision 0.022 -> 0.017 ms, the hole scene and C-spaces unchanged.
                Some(self_to_other.transform_point3(self.centre) - other.centre),
            )
        else {
            return None;
        };
        Some(Closest {
            on_self,
            on_other,
            direction: direction.try_normalize()?,
        })
    }
}

/// A hull as parry's support map: the vertex farthest along a direction, found by climbing
/// the vertex graph from where the last search ended (GJK asks about nearby directions in
/// turn), and the round pieces' own support points.
struct Climber<'h> {
    hull: &'h Hull,
    start: Cell<u32>,
}

impl<'h> Climber<'h> {
    fn new(hull: &'h Hull) -> Self {
        Climber {
            hull,
            start: Cell::new(0),
        }
    }

    fn farthest_vertex(&self, dir: DVec3) -> Option<DVec3> {
        let hull = self.hull;
        if hull.vertices.is_empty() {
            return None;
        }
        if hull.offsets.is_empty() {
            return hull
                .vertices
                .iter()
                .copied()
                .max_by(|a, b| a.dot(dir).total_cmp(&b.dot(dir)));
        }
        let mut at = self.start.get() as usize;
        let mut best = hull.vertices[at].dot(dir);
        // A convex polytope's vertices above any level are joined by its edges, so a vertex
        // with no higher neighbour is the highest; the step count bounds rounding's ties.
        for _ in 0..hull.vertices.len() {
            let range = hull.offsets[at] as usize..hull.offsets[at + 1] as usize;
            let higher = hull.neighbours[range]
                .iter()
                .map(|&n| (n as usize, hull.vertices[n as usize].dot(dir)))
                .filter(|&(_, d)| d > best)
                .max_by(|a, b| a.1.total_cmp(&b.1));
            match higher {
                Some((n, d)) => (at, best) = (n, d),
                None => break,
            }
        }
        self.start.set(at as u32);
        Some(hull.vertices[at])
    }
}

impl SupportMap for Climber<'_> {
    fn local_support_point(&self, dir: DVec3) -> DVec3 {
        let mut best = self.farthest_vertex(dir);
        let mut height = best.map_or(f64::NEG_INFINITY, |p| p.dot(dir));
        for piece in &self.hull.round {
            let point = piece.support_point(dir);
            if point.dot(dir) > height {
                (best, height) = (Some(point), point.dot(dir));
            }
        }
        best.unwrap_or(DVec3::ZERO)
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::testutil::Rng;

    /// A convex body: the triangles of the convex hull of random points on an ellipsoid
    /// (most of them hull vertices) and inside it.
    pub(crate) fn convex(rng: &mut Rng) -> Vec<Piece> {
        let points: Vec<DVec3> = (0..200)
            .map(|k| {
                let p = (rng.point() - DVec3::splat(0.5)).normalize_or_zero()
                    * DVec3::new(0.2, 0.15, 0.1);
                if k % 4 == 0 {
                    p * rng.next()
                } else {
                    p
                }
            })
            .collect();
        let (vertices, triangles) = parry3d_f64::transformation::convex_hull(&points);
        triangles
            .iter()
            .map(|t| Piece::Triangle(t.map(|i| vertices[i as usize])))
            .collect()
    }

    /// Climbing the vertex graph finds the farthest vertex that a scan finds.
    #[test]
    fn climbing_finds_the_farthest_vertex() {
        let mut rng = Rng(0x000C_113B);
        let hull = Hull::new(&convex(&mut rng));
        assert!(!hull.offsets.is_empty(), "enough vertices to climb");
        let climber = Climber::new(&hull);
        for _ in 0..500 {
            let dir = rng.point() - DVec3::splat(0.5);
            let highest = hull
                .vertices
                .iter()
                .map(|v| v.dot(dir))
                .fold(f64::NEG_INFINITY, f64::max);
            assert_eq!(climber.local_support_point(dir).dot(dir), highest);
        }
    }
}
