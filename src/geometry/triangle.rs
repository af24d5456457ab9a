//! Exact distance between two triangles: zero when they cross, else the least of the six
//! vertex-to-triangle and nine edge-to-edge distances (Ericson, *Real-Time Collision
//! Detection*, 5.1.5, 5.1.9 and 5.2.9). A few dozen lines that run in the innermost loop of
//! the surface method; parry's general GJK distance is far slower for this one pair of shapes.

use glam::DVec3;

/// The point of triangle `t` closest to `p`.
pub fn closest_point_on_triangle(p: DVec3, t: &[DVec3; 3]) -> DVec3 {
    let [a, b, c] = *t;
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = va + vb + vc;
    if denom.abs() < f64::MIN_POSITIVE {
        // A degenerate triangle: the closest of its edges.
        return [(a, b), (b, c), (c, a)]
            .into_iter()
            .map(|(s, e)| closest_on_segment(p, s, e))
            .min_by(|x, y| {
                (*x - p)
                    .length_squared()
                    .total_cmp(&(*y - p).length_squared())
            })
            .expect("three edges");
    }
    let (v, w) = (vb / denom, vc / denom);
    a + ab * v + ac * w
}

fn closest_on_segment(p: DVec3, a: DVec3, b: DVec3) -> DVec3 {
    let ab = b - a;
    let len2 = ab.length_squared();
    if len2 <= 0.0 {
        return a;
    }
    a + ab * ((p - a).dot(ab) / len2).clamp(0.0, 1.0)
}

/// Squared distance between segments `p1 q1` and `p2 q2`.
pub fn segment_segment_squared(p1: DVec3, q1: DVec3, p2: DVec3, q2: DVec3) -> f64 {
    let (x, y) = segment_segment_closest(p1, q1, p2, q2);
    (x - y).length_squared()
}

/// The closest points of segments `p1 q1` and `p2 q2`, on the first and on the second.
fn segment_segment_closest(p1: DVec3, q1: DVec3, p2: DVec3, q2: DVec3) -> (DVec3, DVec3) {
    let (d1, d2, r) = (q1 - p1, q2 - p2, p1 - p2);
    let (a, e, f) = (d1.length_squared(), d2.length_squared(), d2.dot(r));
    let eps = f64::MIN_POSITIVE;
    let (s, t);
    if a <= eps && e <= eps {
        return (p1, p2);
    }
    if a <= eps {
        s = 0.0;
        t = (f / e).clamp(0.0, 1.0);
    } else {
        let c = d1.dot(r);
        if e <= eps {
            t = 0.0;
            s = (-c / a).clamp(0.0, 1.0);
        } else {
            let b = d1.dot(d2);
            let denom = a * e - b * b;
            let mut s0 = if denom > 0.0 {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut t0 = (b * s0 + f) / e;
            if t0 < 0.0 {
                t0 = 0.0;
                s0 = (-c / a).clamp(0.0, 1.0);
            } else if t0 > 1.0 {
                t0 = 1.0;
                s0 = ((b - c) / a).clamp(0.0, 1.0);
            }
            s = s0;
            t = t0;
        }
    }
    (p1 + d1 * s, p2 + d2 * t)
}

/// A point of `s` and a point of `t` as far apart as the triangles' distance, the nearest of
/// the six vertex-to-triangle and nine edge-to-edge pairs (touching triangles give some
/// pair of these, not their meeting point).
pub fn triangle_closest_points(s: &[DVec3; 3], t: &[DVec3; 3]) -> (DVec3, DVec3) {
    let mut best = (f64::INFINITY, s[0], t[0]);
    let mut offer = |x: DVec3, y: DVec3| {
        let d = (x - y).length_squared();
        if d < best.0 {
            best = (d, x, y);
        }
    };
    for p in s {
        offer(*p, closest_point_on_triangle(*p, t));
    }
    for p in t {
        offer(closest_point_on_triangle(*p, s), *p);
    }
    for i in 0..3 {
        for j in 0..3 {
            let (x, y) = segment_segment_closest(s[i], s[(i + 1) % 3], t[j], t[(j + 1) % 3]);
            offer(x, y);
        }
    }
    (best.1, best.2)
}

/// Squared distance between segment `p q` and triangle `t` (0 when it meets the triangle):
/// otherwise the closest points are an end and the triangle, or the segment and an edge.
pub fn segment_triangle_squared(p: DVec3, q: DVec3, t: &[DVec3; 3]) -> f64 {
    if segment_meets_triangle(p, q, t) {
        return 0.0;
    }
    let ends = [p, q].map(|e| (closest_point_on_triangle(e, t) - e).length_squared());
    (0..3).fold(ends[0].min(ends[1]), |best, i| {
        best.min(segment_segment_squared(p, q, t[i], t[(i + 1) % 3]))
    })
}

/// Whether segment `p q` meets triangle `t` (boundary included).
fn segment_meets_triangle(p: DVec3, q: DVec3, t: &[DVec3; 3]) -> bool {
    let [a, b, c] = *t;
    let n = (b - a).cross(c - a);
    let (dp, dq) = ((p - a).dot(n), (q - a).dot(n));
    if (dp > 0.0 && dq > 0.0) || (dp < 0.0 && dq < 0.0) || dp == dq {
        // Both ends on one side, or the segment parallel to the plane: edge-edge and
        // vertex-triangle distances then give the exact answer.
        return false;
    }
    let x = p + (q - p) * (dp / (dp - dq));
    let inside = |u: DVec3, v: DVec3| (v - u).cross(x - u).dot(n) >= 0.0;
    inside(a, b) && inside(b, c) && inside(c, a)
}

/// Squared distance between two triangles (0 when they touch or cross).
pub fn triangle_squared_distance(s: &[DVec3; 3], t: &[DVec3; 3]) -> f64 {
    triangle_squared_distance_below(s, t, f64::INFINITY)
}

/// The squared distance between two triangles when it is at most `limit2`; otherwise any
/// value above `limit2` that is at most the squared distance (to rounding: the bound and the
/// distance are computed by different formulas, so callers keep a slack). A triangle wholly on one side
/// of the other's plane can neither touch nor cross it, and its nearest corner's distance
/// from that plane bounds the distance from below: most pairs near a contact end there.
pub fn triangle_squared_distance_below(s: &[DVec3; 3], t: &[DVec3; 3], limit2: f64) -> f64 {
    let side = |tri: &[DVec3; 3], other: &[DVec3; 3]| -> Option<f64> {
        let n = (tri[1] - tri[0]).cross(tri[2] - tri[0]);
        let len2 = n.length_squared();
        if len2 <= 0.0 {
            return None;
        }
        let d = other.map(|v| n.dot(v - tri[0]));
        let apart =
            (d[0] > 0.0 && d[1] > 0.0 && d[2] > 0.0) || (d[0] < 0.0 && d[1] < 0.0 && d[2] < 0.0);
        apart.then(|| {
            let nearest = d[0].abs().min(d[1].abs()).min(d[2].abs());
            nearest * nearest / len2
        })
    };
    let (t_apart, s_apart) = (side(s, t), side(t, s));
    match (t_apart, s_apart) {
        (None, None) => {
            for k in 0..3 {
                let (e, f) = ((k + 1) % 3, k);
                if segment_meets_triangle(s[f], s[e], t) || segment_meets_triangle(t[f], t[e], s) {
                    return 0.0;
                }
            }
        }
        (a, b) => {
            let bound = a.unwrap_or(0.0).max(b.unwrap_or(0.0));
            if bound > limit2 {
                return bound;
            }
        }
    }
    let mut best = f64::INFINITY;
    for p in s {
        best = best.min((closest_point_on_triangle(*p, t) - *p).length_squared());
    }
    for p in t {
        best = best.min((closest_point_on_triangle(*p, s) - *p).length_squared());
    }
    for i in 0..3 {
        for j in 0..3 {
            best = best.min(segment_segment_squared(
                s[i],
                s[(i + 1) % 3],
                t[j],
                t[(j + 1) % 3],
            ));
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::Rng;

    /// Distance between dense samples of the two triangles: an upper bound within the
    /// sampling step of the truth.
    fn sampled(s: &[DVec3; 3], t: &[DVec3; 3], n: usize) -> f64 {
        let points = |tri: &[DVec3; 3]| -> Vec<DVec3> {
            let mut v = Vec::new();
            for i in 0..=n {
                for j in 0..=(n - i) {
                    let (u, w) = (i as f64 / n as f64, j as f64 / n as f64);
                    v.push(tri[0] + (tri[1] - tri[0]) * u + (tri[2] - tri[0]) * w);
                }
            }
            v
        };
        let (a, b) = (points(s), points(t));
        a.iter()
            .flat_map(|p| b.iter().map(move |q| (*p - *q).length()))
            .fold(f64::INFINITY, f64::min)
    }

    /// Distances and their witnesses against dense sampling.
    #[test]
    fn triangle_distance_matches_dense_sampling() {
        let mut rng = Rng(0xABCD_EF01_2345_6789);
        let (mut touching, mut apart) = (0, 0);
        for _ in 0..400 {
            let tri = |rng: &mut Rng, c: DVec3| {
                [
                    c + rng.point() - 0.5,
                    c + rng.point() - 0.5,
                    c + rng.point() - 0.5,
                ]
            };
            let s = tri(&mut rng, DVec3::ZERO);
            let centre = rng.point() - 0.5;
            let t = tri(&mut rng, centre);
            let squared = triangle_squared_distance(&s, &t);
            let exact = squared.sqrt();
            // Below a limit under the distance, the bounded version answers "farther" with a
            // value between the limit and the distance.
            let limit = 0.5 * squared;
            let below = triangle_squared_distance_below(&s, &t, limit);
            assert!(below > limit || squared == 0.0);
            assert!(below <= squared * (1.0 + 1e-12), "{below} > {squared}");
            assert_eq!(
                triangle_squared_distance_below(&s, &t, 2.0 * squared),
                squared
            );
            // The witnesses lie on their triangles, as far apart as the triangles (touching
            // ones give some pair of vertex-triangle or edge-edge points, no closer).
            let (x, y) = triangle_closest_points(&s, &t);
            assert!((closest_point_on_triangle(x, &s) - x).length() < 1e-12);
            assert!((closest_point_on_triangle(y, &t) - y).length() < 1e-12);
            if squared > 0.0 {
                assert!(((x - y).length() - exact).abs() < 1e-12, "{x} {y} {exact}");
            }
            let approx = sampled(&s, &t, 40);
            // Sampling only overestimates, and by at most the samples' spacing.
            assert!(exact <= approx + 1e-12, "{exact} > {approx}");
            assert!(approx - exact < 0.06, "{exact} vs {approx}: {s:?} {t:?}");
            if exact == 0.0 {
                touching += 1;
            } else {
                apart += 1;
            }
        }
        assert!(
            touching > 10 && apart > 100,
            "{touching} touching, {apart} apart"
        );
    }

    /// Segments against triangles: never above dense sampling, and within its spacing.
    #[test]
    fn segment_triangle_distance_matches_dense_sampling() {
        let mut rng = Rng(0x5E67_0001);
        let (mut touching, mut apart) = (0, 0);
        for _ in 0..400 {
            let t = [0, 1, 2].map(|_| rng.point() - 0.5);
            let (p, q) = (rng.point() - 0.5, rng.point() - 0.5);
            let exact = segment_triangle_squared(p, q, &t).sqrt();
            let sampled = (0..=400)
                .map(|k| {
                    let x = p + (q - p) * (k as f64 / 400.0);
                    (closest_point_on_triangle(x, &t) - x).length()
                })
                .fold(f64::INFINITY, f64::min);
            assert!(exact <= sampled + 1e-12, "{exact} > {sampled}");
            assert!(sampled - exact < (q - p).length() / 400.0 + 1e-12);
            if exact == 0.0 {
                touching += 1;
            } else {
                apart += 1;
            }
        }
        assert!(
            touching > 20 && apart > 100,
            "{touching} touching, {apart} apart"
        );
    }

    #[test]
    fn crossing_parallel_and_degenerate_cases() {
        let s = [DVec3::ZERO, DVec3::X, DVec3::Y];
        let crossing = [
            DVec3::new(0.2, 0.2, -1.0),
            DVec3::new(0.2, 0.2, 1.0),
            DVec3::new(0.3, 0.25, 1.0),
        ];
        assert_eq!(triangle_squared_distance(&s, &crossing), 0.0);
        let above = s.map(|v| v + DVec3::new(0.1, 0.1, 0.5));
        assert!((triangle_squared_distance(&s, &above).sqrt() - 0.5).abs() < 1e-12);
        let sliver = [
            DVec3::new(2.0, 0.0, 0.0),
            DVec3::new(3.0, 0.0, 0.0),
            DVec3::new(4.0, 0.0, 0.0),
        ];
        assert!((triangle_squared_distance(&s, &sliver).sqrt() - 1.0).abs() < 1e-12);
    }
}
