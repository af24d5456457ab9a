//! The surface method's pieces: the triangles of meshes, and URDF's primitives kept whole.
//!
//! A mesh is a surface (its triangles); a box, cylinder or sphere is a solid, measured by its
//! exact distance, as coal and FCL measure primitives. Meshing a primitive instead cost tens
//! of thousands of triangle pairs per query, and an inscribed mesh read a free cell where
//! the solids were 0.1 mm closer than delta.
//!
//! Distances with a sphere (point against triangle, sphere, cylinder or box) have closed
//! forms. The others (cylinder or box against triangle, cylinder or box) are convex
//! distances from parry's GJK, taken from below: the gap along the line between its closest
//! points, refined, never above the true distance and within [`GJK_TOLERANCE`] of it.

use super::triangle::{
    closest_point_on_triangle, segment_segment_squared, segment_triangle_squared,
    triangle_squared_distance_below,
};
use glam::{DAffine3, DMat3, DQuat, DVec3};
use parry3d_f64::math::Pose;
use parry3d_f64::query::gjk::{self, CsoPoint, GJKResult, VoronoiSimplex};
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::{Cuboid, Cylinder, SupportMap, Triangle};

/// How far (m) a distance between convex pieces found by GJK may read below the true
/// distance, for scenes of a few metres; it never reads above it (`convex_distance`).
/// Tests hold it against closed forms and against alternating projections (at most 2e-8 m
/// short on random boxes, cylinders and triangles).
pub const GJK_TOLERANCE: f64 = 1e-6;

/// One item of a body's collision geometry, in some frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Piece {
    /// A triangle of a mesh's surface.
    Triangle([DVec3; 3]),
    /// A solid ball.
    Sphere {
        /// Centre.
        centre: DVec3,
        /// Radius (m).
        radius: f64,
    },
    /// A solid cylinder.
    Cylinder {
        /// The centres of its two end discs.
        ends: [DVec3; 2],
        /// Radius (m).
        radius: f64,
    },
    /// A solid box.
    Cuboid {
        /// Centre.
        centre: DVec3,
        /// Three orthogonal vectors from the centre to the middles of three faces, forming a
        /// right-handed frame.
        half_axes: [DVec3; 3],
    },
}

impl Piece {
    /// The piece moved by `pose` (a rigid motion).
    pub fn placed(&self, pose: &DAffine3) -> Piece {
        match *self {
            Piece::Triangle(t) => Piece::Triangle(t.map(|v| pose.transform_point3(v))),
            Piece::Sphere { centre, radius } => Piece::Sphere {
                centre: pose.transform_point3(centre),
                radius,
            },
            Piece::Cylinder { ends, radius } => Piece::Cylinder {
                ends: ends.map(|v| pose.transform_point3(v)),
                radius,
            },
            Piece::Cuboid { centre, half_axes } => Piece::Cuboid {
                centre: pose.transform_point3(centre),
                half_axes: half_axes.map(|v| pose.transform_vector3(v)),
            },
        }
    }

    /// Points whose convex hull, grown by [`Piece::inflation`], holds the piece.
    pub fn hull_points(&self, out: &mut Vec<DVec3>) {
        match *self {
            Piece::Triangle(t) => out.extend(t),
            Piece::Sphere { centre, .. } => out.push(centre),
            Piece::Cylinder { ends, .. } => out.extend(ends),
            Piece::Cuboid { centre, half_axes } => {
                let [u, v, w] = half_axes;
                for k in 0..8 {
                    let sign = |bit: usize| if k & bit == 0 { -1.0 } else { 1.0 };
                    out.push(centre + u * sign(1) + v * sign(2) + w * sign(4));
                }
            }
        }
    }

    /// How far the piece reaches beyond the hull of [`Piece::hull_points`].
    pub fn inflation(&self) -> f64 {
        match *self {
            Piece::Triangle(_) | Piece::Cuboid { .. } => 0.0,
            Piece::Sphere { radius, .. } | Piece::Cylinder { radius, .. } => radius,
        }
    }

    /// A slab that holds the piece, as a unit normal, a point of its middle plane and its
    /// half thickness: a triangle's plane, a box's thinnest direction. Thin pieces (a
    /// table top, a long triangle) are bounded far more tightly by it than by a sphere.
    pub fn slab(&self) -> Option<(DVec3, DVec3, f64)> {
        match *self {
            Piece::Triangle([a, b, c]) => {
                let n = (b - a).cross(c - a).normalize_or_zero();
                (n != DVec3::ZERO).then_some((n, a, 0.0))
            }
            Piece::Cuboid { centre, half_axes } => {
                let thinnest = half_axes
                    .into_iter()
                    .min_by(|x, y| x.length_squared().total_cmp(&y.length_squared()))
                    .expect("three half axes");
                let n = thinnest.normalize_or_zero();
                (n != DVec3::ZERO).then_some((n, centre, thinnest.length()))
            }
            Piece::Sphere { .. } | Piece::Cylinder { .. } => None,
        }
    }

    /// A point of the piece (its centroid), for splitting trees and for inside tests.
    pub fn anchor(&self) -> DVec3 {
        match *self {
            Piece::Triangle([a, b, c]) => (a + b + c) / 3.0,
            Piece::Sphere { centre, .. } | Piece::Cuboid { centre, .. } => centre,
            Piece::Cylinder { ends, .. } => (ends[0] + ends[1]) / 2.0,
        }
    }

    /// The squared distance between the two pieces (0 when they touch or overlap; solids
    /// overlap when one holds a point of the other).
    pub fn squared_distance(&self, other: &Piece) -> f64 {
        self.squared_distance_below(other, f64::INFINITY)
    }

    /// The squared distance when it is at most `limit2`, else some value above `limit2` and
    /// not above the squared distance.
    pub fn squared_distance_below(&self, other: &Piece, limit2: f64) -> f64 {
        use Piece::*;
        match (self, other) {
            (Triangle(s), Triangle(t)) => triangle_squared_distance_below(s, t, limit2),
            (Sphere { centre, radius }, p) | (p, Sphere { centre, radius }) => {
                let gap = p.point_distance(*centre) - radius;
                gap.max(0.0).powi(2)
            }
            // GJK itself: parry's dispatcher sends two boxes to a closed form that read
            // 0.043 m for two boxes 0.0007 m apart (coplanar faces, turned 145 degrees).
            (a, b) => {
                let (pose_a, shape_a) = a.convex();
                let (pose_b, shape_b) = b.convex();
                convex_distance(&pose_a.inv_mul(&pose_b), &shape_a, &shape_b).powi(2)
            }
        }
    }

    /// A segment (a point when both ends agree) and a radius such that the piece holds every
    /// point within the radius of the segment: a sphere's centre; a cylinder's axis shortened
    /// at each end by the radius, or its middle point with half its length when it is
    /// shorter than it is wide. Triangles and boxes have none.
    fn core(&self) -> Option<(DVec3, DVec3, f64)> {
        match *self {
            Piece::Sphere { centre, radius } => Some((centre, centre, radius)),
            Piece::Cylinder { ends, radius } => {
                let axis = ends[1] - ends[0];
                let length = axis.length();
                (length > 0.0).then(|| {
                    let inner = radius.min(length / 2.0);
                    let step = axis * (inner / length);
                    (ends[0] + step, ends[1] - step, inner)
                })
            }
            Piece::Triangle(_) | Piece::Cuboid { .. } => None,
        }
    }

    /// A bound that, unlike a distance, goes below zero as solids sink into each other:
    /// the distance between the pieces' cores (a sphere's centre, a cylinder's axis
    /// shortened at each end by its radius; a triangle, or a box against a sphere, counts
    /// whole) less the cores' radii. The pieces' distance is at most
    /// `max(0, core_gap)`, and a motion that moves no point more than `m` changes it by at
    /// most `m`, so a pair whose core gap stays below delta minus a box's bound collides
    /// over the whole box even when the bound exceeds delta. Infinite for the pairs without a
    /// closed form (no cores, or a cylinder's core against a box).
    pub fn core_gap(&self, other: &Piece) -> f64 {
        let against_whole = |(p, q, r): (DVec3, DVec3, f64), whole: &Piece| match *whole {
            Piece::Triangle(t) => segment_triangle_squared(p, q, &t).sqrt() - r,
            Piece::Cuboid { .. } if p == q => whole.point_distance(p) - r,
            _ => f64::INFINITY,
        };
        match (self.core(), other.core()) {
            (Some((p1, q1, r1)), Some((p2, q2, r2))) => {
                segment_segment_squared(p1, q1, p2, q2).sqrt() - r1 - r2
            }
            (Some(core), None) => against_whole(core, other),
            (None, Some(core)) => against_whole(core, self),
            (None, None) => f64::INFINITY,
        }
    }

    /// The radius of the piece's core (0 for triangles and boxes): how far below zero its
    /// core gaps ([`Piece::core_gap`]) can go.
    pub fn core_radius(&self) -> f64 {
        self.core().map_or(0.0, |(_, _, r)| r)
    }

    /// A point of the piece farthest along `u` (any, for ties): what GJK asks of a shape.
    pub(crate) fn support_point(&self, u: DVec3) -> DVec3 {
        let highest = |points: &[DVec3]| {
            points
                .iter()
                .copied()
                .max_by(|a, b| a.dot(u).total_cmp(&b.dot(u)))
                .expect("pieces have points")
        };
        match *self {
            Piece::Triangle(t) => highest(&t),
            Piece::Sphere { centre, radius } => centre + u.normalize_or_zero() * radius,
            Piece::Cylinder { ends, radius } => {
                let axis = (ends[1] - ends[0]).normalize();
                let across = (u - axis * u.dot(axis)).normalize_or_zero();
                highest(&ends) + across * radius
            }
            Piece::Cuboid { .. } => {
                let mut corners = Vec::with_capacity(8);
                self.hull_points(&mut corners);
                highest(&corners)
            }
        }
    }

    /// The largest extent of the piece along `u`: `max u . x` over its points.
    #[inline]
    pub(crate) fn support(&self, u: DVec3) -> f64 {
        match *self {
            Piece::Triangle([a, b, c]) => u.dot(a).max(u.dot(b)).max(u.dot(c)),
            Piece::Sphere { centre, radius } => u.dot(centre) + radius,
            Piece::Cylinder { ends, radius } => u.dot(ends[0]).max(u.dot(ends[1])) + radius,
            Piece::Cuboid { centre, half_axes } => {
                u.dot(centre) + half_axes.iter().map(|h| h.dot(u).abs()).sum::<f64>()
            }
        }
    }

    /// A lower bound on the distance to `other`, far cheaper than it: the gap between the
    /// two pieces' projections on the unit vector `u` (or zero), from `self` towards `other`
    /// (any line separates them by at least that much). Along the line between the pieces
    /// it is tight for small pieces far apart, where spheres are loose by their radii.
    #[inline]
    pub fn separation(&self, other: &Piece, u: DVec3) -> f64 {
        -other.support(-u) - self.support(u)
    }

    /// The distance from `p` to the piece (0 inside a solid).
    pub(crate) fn point_distance(&self, p: DVec3) -> f64 {
        match *self {
            Piece::Triangle(t) => (closest_point_on_triangle(p, &t) - p).length(),
            Piece::Sphere { centre, radius } => ((p - centre).length() - radius).max(0.0),
            Piece::Cylinder { ends, radius } => {
                let axis = ends[1] - ends[0];
                let length = axis.length();
                let u = axis / length;
                let along = (p - ends[0]).dot(u);
                let radial = ((p - ends[0]) - u * along).length();
                let outside_axially = (-along).max(along - length).max(0.0);
                let outside_radially = (radial - radius).max(0.0);
                outside_axially.hypot(outside_radially)
            }
            Piece::Cuboid { centre, half_axes } => {
                let d = p - centre;
                half_axes
                    .iter()
                    .map(|h| {
                        let extent = h.length();
                        let coordinate = d.dot(*h) / extent;
                        (coordinate.abs() - extent).max(0.0).powi(2)
                    })
                    .sum::<f64>()
                    .sqrt()
            }
        }
    }

    /// The piece as a parry shape and its pose, for GJK.
    fn convex(&self) -> (Pose, Convex) {
        match *self {
            Piece::Triangle([a, b, c]) => {
                (Pose::IDENTITY, Convex::Triangle(Triangle::new(a, b, c)))
            }
            Piece::Sphere { centre, radius } => (
                Pose::from_translation(centre),
                Convex::Ball(parry3d_f64::shape::Ball::new(radius)),
            ),
            Piece::Cylinder { ends, radius } => {
                let axis = ends[1] - ends[0];
                let rotation = DQuat::from_rotation_arc(DVec3::Y, axis.normalize());
                (
                    Pose::from_parts((ends[0] + ends[1]) / 2.0, rotation),
                    Convex::Cylinder(Cylinder::new(axis.length() / 2.0, radius)),
                )
            }
            Piece::Cuboid { centre, half_axes } => {
                let [u, v, w] = half_axes;
                let frame = DMat3::from_cols(u.normalize(), v.normalize(), w.normalize());
                (
                    Pose::from_parts(centre, DQuat::from_mat3(&frame)),
                    Convex::Cuboid(Cuboid::new(DVec3::new(u.length(), v.length(), w.length()))),
                )
            }
        }
    }
}

/// How many alternating projections [`convex_distance`] may take from GJK's closest points.
const REFINE_STEPS: usize = 64;

/// The distance between two convex shapes (the second placed by `pos12` in the first's
/// frame), never above the true distance and within [`GJK_TOLERANCE`] of it: the gap between
/// their projections on the line between two points of theirs, a separating-axis bound that
/// holds for any line. The points are GJK's closest points, then each projected onto the
/// other shape in turn (alternating projections converge to the closest pair of two convex
/// sets) until the gap and the points' distance agree. parry's GJK alone answers with its
/// closest points, which on a box against a cylinder it left up to 14 um farther apart than
/// the true distance when it stalled on the cylinder's rim: the upper bound, on the unsafe
/// side.
fn convex_distance(pos12: &Pose, a: &Convex, b: &Convex) -> f64 {
    let (g1, g2) = (a.support_map(), b.support_map());
    let dir = (-pos12.translation).try_normalize().unwrap_or(DVec3::X);
    let mut simplex = VoronoiSimplex::new();
    simplex.reset(CsoPoint::from_shapes(pos12, g1, g2, dir));
    let GJKResult::ClosestPoints(mut x, mut y, _) =
        gjk::closest_points(pos12, g1, g2, f64::MAX, true, &mut simplex)
    else {
        // Overlapping, or not converged (parry's distance reads 0 then too).
        return 0.0;
    };
    let (mut lower, mut upper) = (0.0f64, (x - y).length());
    for _ in 0..REFINE_STEPS {
        let Some(n) = (y - x).try_normalize() else {
            return 0.0;
        };
        lower = lower.max(-n.dot(CsoPoint::from_shapes(pos12, g1, g2, n).point));
        if upper - lower <= GJK_TOLERANCE * 1e-3 {
            break;
        }
        y = b.project(pos12, x);
        x = a.project(&Pose::IDENTITY, y);
        upper = upper.min((x - y).length());
    }
    lower
}

/// A piece as a parry support map.
enum Convex {
    Triangle(Triangle),
    Cylinder(Cylinder),
    Cuboid(Cuboid),
    Ball(parry3d_f64::shape::Ball),
}

impl Convex {
    /// The point of the shape placed by `pose` nearest `p` (inside a solid: `p` itself).
    fn project(&self, pose: &Pose, p: DVec3) -> DVec3 {
        let shape: &dyn PointQuery = match self {
            Convex::Triangle(t) => t,
            Convex::Cylinder(c) => c,
            Convex::Cuboid(c) => c,
            Convex::Ball(b) => b,
        };
        shape.project_point(pose, p, true).point
    }

    fn support_map(&self) -> &dyn SupportMap {
        match self {
            Convex::Triangle(t) => t,
            Convex::Cylinder(c) => c,
            Convex::Cuboid(c) => c,
            Convex::Ball(b) => b,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn cuboid(centre: DVec3, rotation: DQuat, half: DVec3) -> Piece {
        Piece::Cuboid {
            centre,
            half_axes: [
                rotation * DVec3::X * half.x,
                rotation * DVec3::Y * half.y,
                rotation * DVec3::Z * half.z,
            ],
        }
    }

    /// Distance between two axis-aligned boxes given by their corners.
    fn boxes_apart(a: (DVec3, DVec3), b: (DVec3, DVec3)) -> f64 {
        let gap = (b.0 - a.1).max(a.0 - b.1).max(DVec3::ZERO);
        gap.length()
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]

        /// Closed forms: spheres against spheres, cylinders and boxes; axis-aligned boxes
        /// against each other (GJK); parallel cylinders side by side (GJK).
        #[test]
        fn piece_distances_match_closed_forms(
            c in proptest::array::uniform3(-1.0f64..1.0),
            h in proptest::array::uniform3(0.01f64..0.5),
            g in proptest::array::uniform3(0.01f64..0.5),
            r in 0.01f64..0.3, s in 0.01f64..0.3, len in 0.02f64..1.0,
            angle in -3.0f64..3.0,
        ) {
            let c = DVec3::from_array(c);
            let (h, g) = (DVec3::from_array(h), DVec3::from_array(g));
            let ball = Piece::Sphere { centre: c, radius: r };

            let other = Piece::Sphere { centre: DVec3::ZERO, radius: s };
            let exact = (c.length() - r - s).max(0.0);
            prop_assert!((ball.squared_distance(&other).sqrt() - exact).abs() < 1e-12);

            // A box turned about z, and the ball measured in the box's frame.
            let turn = DQuat::from_rotation_z(angle);
            let block = cuboid(DVec3::ZERO, turn, h);
            let local = turn.inverse() * c;
            let exact = ((local.abs() - h).max(DVec3::ZERO).length() - r).max(0.0);
            prop_assert!((ball.squared_distance(&block).sqrt() - exact).abs() < 1e-12);

            let rod = Piece::Cylinder { ends: [DVec3::ZERO, turn * DVec3::X * len], radius: s };
            let local = turn.inverse() * c;
            let axial = (-local.x).max(local.x - len).max(0.0);
            let radial = (local.y.hypot(local.z) - s).max(0.0);
            let exact = (axial.hypot(radial) - r).max(0.0);
            prop_assert!((ball.squared_distance(&rod).sqrt() - exact).abs() < 1e-12);

            let a = cuboid(c, DQuat::IDENTITY, h);
            let b = cuboid(DVec3::ZERO, DQuat::IDENTITY, g);
            let exact = boxes_apart((c - h, c + h), (-g, g));
            prop_assert!((a.squared_distance(&b).sqrt() - exact).abs() < GJK_TOLERANCE);

            // Two parallel cylinders along x, overlapping in x, offset in y and z.
            let offset = DVec3::new(0.0, c.y, c.z);
            let x = Piece::Cylinder { ends: [DVec3::ZERO, DVec3::X * len], radius: r };
            let y = Piece::Cylinder { ends: [offset, offset + DVec3::X * len], radius: s };
            let exact = (offset.length() - r - s).max(0.0);
            prop_assert!((x.squared_distance(&y).sqrt() - exact).abs() < GJK_TOLERANCE);
        }
    }

    /// Distances between convex pieces computed by GJK (boxes, cylinders and triangles
    /// against each other) are never above the true distance and within `GJK_TOLERANCE` of
    /// it. The truth: alternating projections onto the two solids, written here apart from
    /// parry, run until the points stop moving. parry's GJK alone read up to 14 um above it
    /// for a box against a cylinder.
    #[test]
    fn convex_distances_never_exceed_the_truth() {
        let mut rng = crate::testutil::Rng(0x1234_5678);
        let mut random = |kind: usize| {
            let mut near = |scale: f64| (rng.point() - DVec3::splat(0.5)) * scale;
            match kind {
                0 => {
                    let turn = DQuat::from_axis_angle(near(1.0).normalize(), near(6.0).x + 3.0);
                    let h = near(0.2).abs() + DVec3::splat(0.01);
                    cuboid(near(0.8), turn, h)
                }
                1 => Piece::Cylinder {
                    ends: [near(0.8), near(0.8)],
                    radius: 0.01 + near(0.2).x.abs(),
                },
                _ => {
                    let c = near(0.8);
                    Piece::Triangle([c + near(0.3), c + near(0.3), c + near(0.3)])
                }
            }
        };
        let nearest = |piece: &Piece, x: DVec3| -> DVec3 {
            match *piece {
                Piece::Triangle(t) => closest_point_on_triangle(x, &t),
                Piece::Cylinder { ends, radius } => {
                    let (axis, d) = (ends[1] - ends[0], x - ends[0]);
                    let u = axis.normalize();
                    let radial = d - u * d.dot(u);
                    let reach = radial.length();
                    ends[0]
                        + u * d.dot(u).clamp(0.0, axis.length())
                        + if reach > radius {
                            radial * (radius / reach)
                        } else {
                            radial
                        }
                }
                Piece::Cuboid { centre, half_axes } => {
                    centre
                        + half_axes
                            .iter()
                            .map(|h| {
                                let (e, u) = (h.length(), h.normalize());
                                u * (x - centre).dot(u).clamp(-e, e)
                            })
                            .sum::<DVec3>()
                }
                Piece::Sphere { .. } => unreachable!("spheres have closed forms"),
            }
        };
        let (mut apart, mut worst) = (0, 0.0f64);
        for round in 0..6000 {
            let (a, b) = (random(round % 3), random(round / 3 % 3));
            let measured = a.squared_distance(&b).sqrt();
            let mut x = a.anchor();
            for _ in 0..100_000 {
                let next = nearest(&a, nearest(&b, x));
                let still = (next - x).length() < 1e-16;
                x = next;
                if still {
                    break;
                }
            }
            let truth = (x - nearest(&b, x)).length();
            if truth < 1e-9 {
                continue;
            }
            assert!(
                measured <= truth + 1e-12,
                "{a:?} {b:?}: {measured} above {truth}"
            );
            assert!(
                truth - measured < GJK_TOLERANCE,
                "{a:?} {b:?}: {measured} against {truth}"
            );
            worst = worst.max(truth - measured);
            apart += 1;
        }
        assert!(apart > 2000, "{apart} pairs apart");
        assert!(worst < 1e-7, "{worst} m below the truth at worst");
    }

    /// The cheap separation bound never exceeds the distance, for every kind of piece.
    #[test]
    fn separation_is_a_lower_bound() {
        use crate::testutil::random_piece;
        let mut rng = crate::testutil::Rng(0x5E9A_0001);
        let mut useful = 0;
        for _ in 0..2000 {
            let (a, b) = (random_piece(&mut rng), random_piece(&mut rng));
            let distance = a.squared_distance(&b).sqrt();
            let between = (b.anchor() - a.anchor()).normalize_or_zero();
            let anywhere = (rng.point() - DVec3::splat(0.5)).normalize_or_zero();
            for u in [between, anywhere, DVec3::ZERO] {
                let bound = a.separation(&b, u);
                assert!(
                    bound <= distance + GJK_TOLERANCE,
                    "{a:?} {b:?} along {u}: {bound} > {distance}"
                );
            }
            let bound = a.separation(&b, between);
            useful += usize::from(bound > 0.5 * distance && distance > 0.0);
        }
        assert!(useful > 200, "{useful} tight bounds");
    }

    /// Two boxes turned about z with coplanar faces, 0.0007 m apart, and random turned boxes:
    /// against the triangles of their surfaces.
    #[test]
    fn turned_boxes_match_their_faces() {
        let faces = |p: &Piece| -> Vec<[DVec3; 3]> {
            let Piece::Cuboid { centre, half_axes } = *p else {
                unreachable!("boxes only")
            };
            let [u, v, w] = half_axes;
            let frame = DAffine3::from_mat3_translation(
                DMat3::from_cols(u.normalize(), v.normalize(), w.normalize()),
                centre,
            );
            crate::geometry::Shape::Cuboid {
                half_extents: DVec3::new(u.length(), v.length(), w.length()),
            }
            .surface_triangles()
            .into_iter()
            .map(|t| t.map(|x| frame.transform_point3(x)))
            .collect()
        };
        let by_faces = |a: &Piece, b: &Piece| {
            let (fa, fb) = (faces(a), faces(b));
            fa.iter()
                .flat_map(|s| {
                    fb.iter()
                        .map(move |t| crate::geometry::triangle_squared_distance(s, t))
                })
                .fold(f64::INFINITY, f64::min)
                .sqrt()
        };
        let half = DVec3::new(0.06, 0.04, 0.015);
        let coplanar = (
            cuboid(
                DVec3::new(0.3464101615, 0.2, 0.24),
                DQuat::from_rotation_z(-std::f64::consts::FRAC_PI_6),
                half,
            ),
            cuboid(
                DVec3::new(0.4684295812, 0.193475812, 0.24),
                DQuat::from_rotation_z(2.0071286398),
                half,
            ),
        );
        let mut rng = crate::testutil::Rng(0xB0C5_0002);
        let mut cases = vec![coplanar];
        for _ in 0..100 {
            let mut turn = || {
                DQuat::from_axis_angle(
                    (rng.point() - DVec3::splat(0.5)).normalize(),
                    rng.next() * 6.0,
                )
            };
            let (qa, qb) = (turn(), turn());
            let centre = (rng.point() - DVec3::splat(0.5)) * 0.6;
            cases.push((cuboid(centre, qa, half), cuboid(DVec3::ZERO, qb, half)));
        }
        for (a, b) in cases {
            // Faces that meet mean boxes that meet: 0 either way.
            let (expected, measured) = (by_faces(&a, &b), a.squared_distance(&b).sqrt());
            assert!(
                (measured - expected).abs() < GJK_TOLERANCE,
                "{measured} {expected}"
            );
        }
    }

    /// A box against a triangle: against the triangles of the box's surface, and 0 for a
    /// triangle wholly inside the box (a solid).
    #[test]
    fn a_box_is_a_solid_against_triangles() {
        let block = cuboid(
            DVec3::ZERO,
            DQuat::from_rotation_y(0.3),
            DVec3::new(0.2, 0.1, 0.05),
        );
        let inside = Piece::Triangle([
            DVec3::new(0.01, 0.0, 0.0),
            DVec3::new(0.0, 0.01, 0.0),
            DVec3::new(0.0, 0.0, 0.01),
        ]);
        assert_eq!(block.squared_distance(&inside), 0.0);
        let mesh = crate::geometry::Shape::Cuboid {
            half_extents: DVec3::new(0.2, 0.1, 0.05),
        }
        .surface_triangles();
        let turn = DAffine3::from_rotation_y(0.3);
        let mut rng = crate::testutil::Rng(0xB0C5_0001);
        let mut outside = 0;
        for _ in 0..200 {
            let c = (rng.point() - DVec3::splat(0.5)) * 1.2;
            let t = [0, 1, 2].map(|_| c + (rng.point() - DVec3::splat(0.5)) * 0.2);
            let by_faces = mesh
                .iter()
                .map(|f| {
                    crate::geometry::triangle_squared_distance(
                        &f.map(|v| turn.transform_point3(v)),
                        &t,
                    )
                })
                .fold(f64::INFINITY, f64::min)
                .sqrt();
            let measured = block.squared_distance(&Piece::Triangle(t)).sqrt();
            let local = turn.inverse().transform_point3(t[0]);
            let inside = local.abs().cmple(DVec3::new(0.2, 0.1, 0.05)).all();
            let expected = if inside { 0.0 } else { by_faces };
            assert!(
                (measured - expected).abs() < GJK_TOLERANCE,
                "{measured} {expected}"
            );
            outside += usize::from(by_faces > 0.0 && !inside);
        }
        assert!(outside > 50, "{outside} triangles apart from the box");
    }

    /// The core gap bounds the distance from above (when positive), goes no lower than
    /// minus the two core radii, changes by no more than the motion of the pieces' points,
    /// and matches the closed forms of spheres and capsules.
    #[test]
    fn core_gap_bounds_the_distance_and_moves_no_faster_than_the_pieces() {
        use crate::testutil::random_piece;
        let mut rng = crate::testutil::Rng(0xC0FE_0001);
        let (mut sunk, mut finite) = (0, 0);
        for _ in 0..4000 {
            let (a, b) = (random_piece(&mut rng), random_piece(&mut rng));
            let gap = a.core_gap(&b);
            let distance = a.squared_distance(&b).sqrt();
            assert!(
                distance <= gap.max(0.0) + GJK_TOLERANCE,
                "{a:?} {b:?}: distance {distance} > core gap {gap}"
            );
            assert!(gap >= -(a.core_radius() + b.core_radius()) - 1e-12);
            if !gap.is_finite() {
                continue;
            }
            finite += 1;
            sunk += usize::from(gap < 0.0);
            // A small rigid motion of `a` about a point within a metre: no point of the
            // pieces' region moves more than `moved`.
            let axis = (rng.point() - DVec3::splat(0.5)).normalize();
            let (turn, shift) = (0.05 * rng.next(), (rng.point() - DVec3::splat(0.5)) * 0.02);
            let pose = DAffine3::from_translation(shift) * DAffine3::from_axis_angle(axis, turn);
            let moved = shift.length() + turn * 1.5;
            let after = a.placed(&pose).core_gap(&b);
            assert!(
                (after - gap).abs() <= moved + 1e-12,
                "{a:?} {b:?}: {gap} -> {after} for a motion of {moved}"
            );
        }
        assert!(finite > 1500 && sunk > 20, "{finite} finite, {sunk} sunk");

        let ball = |x: f64, radius: f64| Piece::Sphere {
            centre: DVec3::X * x,
            radius,
        };
        assert!((ball(0.0, 0.1).core_gap(&ball(0.15, 0.1)) + 0.05).abs() < 1e-15);
        let rod = Piece::Cylinder {
            ends: [DVec3::ZERO, DVec3::Z],
            radius: 0.1,
        };
        // Beside the axis, and below its end: the core is the axis less 0.1 at each end.
        let beside = Piece::Sphere {
            centre: DVec3::new(0.15, 0.0, 0.5),
            radius: 0.1,
        };
        assert!((rod.core_gap(&beside) + 0.05).abs() < 1e-15);
        assert!((rod.core_gap(&ball(0.0, 0.1)) + 0.1).abs() < 1e-15);
        assert_eq!(rod.core_radius(), 0.1);
        let coin = Piece::Cylinder {
            ends: [DVec3::ZERO, DVec3::Z * 0.05],
            radius: 0.1,
        };
        assert_eq!(coin.core_radius(), 0.025);
        let floor = Piece::Triangle([
            DVec3::new(-1.0, -1.0, 0.5),
            DVec3::new(1.0, -1.0, 0.5),
            DVec3::new(0.0, 1.0, 0.5),
        ]);
        assert!(
            (rod.core_gap(&floor) + 0.1).abs() < 1e-15,
            "a triangle across the core"
        );
    }
}
