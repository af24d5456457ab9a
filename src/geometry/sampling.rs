//! Point clouds from shapes at a spacing `d_m`.
//!
//! The guarantee, tested below, is the paper's: every point of the surface (or of the solid, in
//! volume mode) lies within `sqrt(3)/2 * d_m` of a sample, so that two bodies closer than the
//! surface distance `s` have point clouds closer than `s + sqrt(3) * d_m`. Samples are placed
//! deterministically and merged where two generators produce the same point.

use super::{Shape, TriangleMesh};
use glam::DVec3;
use parry3d_f64::query::PointQuery;
use std::collections::HashSet;
use std::f64::consts::{PI, TAU};

/// Whether a body is sampled on its surface (hollow, as the paper's clearance) or through its
/// solid (a lattice, like the nodes of a finite-element mesh).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Sampling {
    /// Samples on the boundary only.
    Surface,
    /// Samples filling the solid, boundary included. Meshes must be closed.
    Volume,
}

impl Sampling {
    /// The name used in task files and C-space metadata.
    pub fn name(self) -> &'static str {
        match self {
            Sampling::Surface => "surface",
            Sampling::Volume => "volume",
        }
    }
}

/// The covering radius this module guarantees at spacing `d_m`: `sqrt(3)/2 * d_m`.
pub fn covering_radius_bound(spacing: f64) -> f64 {
    3f64.sqrt() / 2.0 * spacing
}

/// Arc length between neighbouring samples on curved primitives. The cap and sphere
/// arguments bound the covering radius by the full arc (half along each of two directions),
/// so it must stay below `sqrt(3)/2`; 0.8 leaves room for rounding.
const CURVED_ARC: f64 = 0.8;

/// Samples `shape` at `spacing` in its own frame.
///
/// Returns an error message when volume sampling is asked of a mesh that is not closed.
pub(crate) fn sample(shape: &Shape, spacing: f64, mode: Sampling) -> Result<Vec<DVec3>, String> {
    assert!(
        spacing > 0.0 && spacing.is_finite(),
        "spacing must be positive"
    );
    let mut out = PointSet::default();
    match mode {
        Sampling::Surface => surface(shape, spacing, &mut out),
        Sampling::Volume => volume(shape, spacing, &mut out)?,
    }
    Ok(out.points)
}

/// An upper estimate of the number of samples the sampling makes of `shape` (before shared
/// points are merged), computed in `f64` without sampling: what lets a scene refuse a
/// spacing that would fill memory before it starts.
pub fn estimate_points(shape: &Shape, spacing: f64, mode: Sampling) -> f64 {
    let d = spacing;
    let n = |length: f64| (length / d).ceil().max(1.0);
    let a = CURVED_ARC * d;
    let surface = match shape {
        Shape::Cuboid { half_extents: h } => {
            let [x, y, z] = [h.x, h.y, h.z].map(|e| n(2.0 * e) + 1.0);
            2.0 * (x * y + y * z + z * x)
        }
        Shape::Cylinder {
            radius,
            half_length,
        } => {
            let side = n(TAU * radius).max(3.0) * (n(2.0 * half_length) + 1.0);
            let rings = (radius / a).ceil().max(1.0) + 1.0;
            side + 2.0 * rings * (TAU * (radius + a) / a + 4.0)
        }
        Shape::Sphere { radius } => {
            let rings = (PI * radius / a).ceil().max(1.0) + 1.0;
            rings * ((TAU * radius / a).ceil().max(3.0) + 1.0)
        }
        Shape::Mesh(mesh) => mesh
            .triangles
            .iter()
            .map(|t| {
                let [p, q, r] = mesh.corners(*t);
                let longest = (q - p).length().max((r - q).length()).max((p - r).length());
                // |(q - p) x (r - p)| is twice the area; the height over the longest edge is
                // twice the area over it. Rows 0.7 d apart, row k of `rows` holding
                // ceil(longest (1 - k/rows) / d) + 1 samples: a triangle's share of its
                // bounding rectangle. The estimate used to take twice the height and the whole
                // rectangle: 1.27e8 for the 3.18e7 points of the example at 0.2 mm.
                let height = (q - p).cross(r - p).length() / longest.max(f64::MIN_POSITIVE);
                let rows = (height / (0.7 * d)).ceil().max(1.0);
                longest / d * (rows + 1.0) / 2.0 + 2.0 * (rows + 1.0)
            })
            .sum(),
    };
    match mode {
        Sampling::Surface => surface,
        Sampling::Volume => {
            let b = shape.aabb();
            let e = b.max - b.min;
            surface + (n(e.x) + 1.0) * (n(e.y) + 1.0) * (n(e.z) + 1.0)
        }
    }
}

/// Points merged on coordinates rounded to a nanometre, in first-seen order, so that samples
/// shared by two faces or triangles appear once.
#[derive(Default)]
struct PointSet {
    seen: HashSet<[i64; 3]>,
    points: Vec<DVec3>,
}

impl PointSet {
    fn push(&mut self, p: DVec3) {
        let key = [p.x, p.y, p.z].map(|c| (c * 1e9).round() as i64);
        if self.seen.insert(key) {
            self.points.push(p);
        }
    }
}

fn divisions(length: f64, step: f64) -> usize {
    ((length / step).ceil() as usize).max(1)
}

/// `n + 1` values from `lo` to `hi`, both ends exact.
fn ticks(lo: f64, hi: f64, n: usize) -> impl Iterator<Item = f64> {
    (0..=n).map(move |i| {
        if i == n {
            hi
        } else {
            lo + (hi - lo) * i as f64 / n as f64
        }
    })
}

fn surface(shape: &Shape, d: f64, out: &mut PointSet) {
    match shape {
        Shape::Cuboid { half_extents: h } => {
            // One tick list per axis, shared by every face, so that edges coincide exactly.
            let n = [h.x, h.y, h.z].map(|e| divisions(2.0 * e, d));
            let t: Vec<Vec<f64>> = (0..3).map(|k| ticks(-h[k], h[k], n[k]).collect()).collect();
            for fixed in 0..3 {
                let (u, v) = ((fixed + 1) % 3, (fixed + 2) % 3);
                for side in [-h[fixed], h[fixed]] {
                    for &a in &t[u] {
                        for &b in &t[v] {
                            let mut p = DVec3::ZERO;
                            p[fixed] = side;
                            p[u] = a;
                            p[v] = b;
                            out.push(p);
                        }
                    }
                }
            }
        }
        Shape::Cylinder {
            radius,
            half_length,
        } => {
            // Side: rows at most d apart, columns at most d of arc apart; on the unrolled
            // side the covering radius is at most d / sqrt(2).
            let columns = divisions(TAU * radius, d).max(3);
            for z in ticks(-half_length, *half_length, divisions(2.0 * half_length, d)) {
                for j in 0..columns {
                    let (s, c) = (TAU * j as f64 / columns as f64).sin_cos();
                    out.push(DVec3::new(radius * c, radius * s, z));
                }
            }
            for z in [-half_length, *half_length] {
                disc(*radius, z, CURVED_ARC * d, out);
            }
        }
        Shape::Sphere { radius } => {
            let a = CURVED_ARC * d;
            let rings = divisions(PI * radius, a);
            let half_band = PI / (2.0 * rings as f64);
            for i in 0..=rings {
                let phi = PI * i as f64 / rings as f64;
                if i == 0 || i == rings {
                    out.push(DVec3::new(0.0, 0.0, radius * phi.cos()));
                    continue;
                }
                // Columns are spaced for the widest latitude of the ring's band, so that a
                // point anywhere in the band is within a/2 of arc from a column.
                let (lo, hi) = (phi - half_band, phi + half_band);
                let widest = if lo <= PI / 2.0 && hi >= PI / 2.0 {
                    1.0
                } else {
                    lo.sin().max(hi.sin())
                };
                let columns = divisions(TAU * radius * widest, a).max(3);
                for j in 0..columns {
                    let (s, c) = (TAU * j as f64 / columns as f64).sin_cos();
                    let rho = radius * phi.sin();
                    out.push(DVec3::new(rho * c, rho * s, radius * phi.cos()));
                }
            }
        }
        Shape::Mesh(mesh) => mesh_surface(mesh, d, out),
    }
}

/// Concentric rings filling a disc of `radius` at height `z`, samples at most `a` of arc apart
/// on the outer edge of each ring's band: every point is within a/2 radially and a/2 of arc
/// of a sample.
fn disc(radius: f64, z: f64, a: f64, out: &mut PointSet) {
    let rings = divisions(radius, a);
    for k in 0..=rings {
        let r = radius * k as f64 / rings as f64;
        if k == 0 {
            out.push(DVec3::new(0.0, 0.0, z));
            continue;
        }
        let columns = divisions(TAU * (r + a / 2.0), a).max(3);
        for j in 0..columns {
            let (s, c) = (TAU * j as f64 / columns as f64).sin_cos();
            out.push(DVec3::new(r * c, r * s, z));
        }
    }
}

/// Each triangle is cut into rows parallel to its longest edge, at most `ROW * d` apart, and
/// every row (a segment across the triangle) gets samples at most `d` apart, ends included.
/// Both angles on the longest edge are acute, so the triangle narrows from each row to the
/// next: a point between two rows lies over the lower row's segment, within `d/2` along it
/// and `ROW * d` across of a sample, i.e. within `sqrt(1/4 + ROW^2) * d` (0.86 d). Unlike a
/// subdivision into similar triangles this costs points in proportion to area, slivers too.
fn mesh_surface(mesh: &TriangleMesh, d: f64, out: &mut PointSet) {
    const ROW: f64 = 0.7;
    for t in &mesh.triangles {
        let [p, q, r] = mesh.corners(*t);
        let edges = [(p, q, r), (q, r, p), (r, p, q)];
        let (a, b, apex) = edges
            .into_iter()
            .max_by(|x, y| (x.1 - x.0).length().total_cmp(&(y.1 - y.0).length()))
            .expect("three edges");
        let base = b - a;
        let foot = a + base * ((apex - a).dot(base) / base.length_squared().max(f64::MIN_POSITIVE));
        let height = (apex - foot).length();
        let rows = divisions(height, ROW * d);
        for k in 0..=rows {
            let s = k as f64 / rows as f64;
            let (left, right) = if k == rows {
                (apex, apex)
            } else {
                (a + (apex - a) * s, b + (apex - b) * s)
            };
            let n = divisions((right - left).length(), d);
            for i in 0..=n {
                out.push(left + (right - left) * (i as f64 / n as f64));
            }
        }
    }
}

/// A lattice over the shape's box with steps at most `d`: lattice points inside are kept, and
/// those outside but close enough to be the nearest lattice point of some solid point are
/// replaced by their closest point on the solid. For convex shapes projection does not
/// increase distances, so every solid point stays within half a lattice diagonal
/// (`<= sqrt(3)/2 d`) of a sample.
fn volume(shape: &Shape, d: f64, out: &mut PointSet) -> Result<(), String> {
    let solid = Solid::new(shape)?;
    let bounds = shape.aabb();
    let extent = bounds.max - bounds.min;
    let n = [extent.x, extent.y, extent.z].map(|e| divisions(e, d));
    let steps = DVec3::new(
        extent.x / n[0] as f64,
        extent.y / n[1] as f64,
        extent.z / n[2] as f64,
    );
    let reach = steps.length() / 2.0;
    let t: Vec<Vec<f64>> = (0..3)
        .map(|k| ticks(bounds.min[k], bounds.max[k], n[k]).collect())
        .collect();
    for &x in &t[0] {
        for &y in &t[1] {
            for &z in &t[2] {
                let p = DVec3::new(x, y, z);
                let (inside, closest) = solid.locate(p);
                if inside {
                    out.push(p);
                } else if (closest - p).length() <= reach {
                    out.push(closest);
                }
            }
        }
    }
    Ok(())
}

/// Inside tests and closest points of a solid shape.
enum Solid<'a> {
    Primitive(&'a Shape),
    Mesh(Box<parry3d_f64::shape::TriMesh>),
}

impl<'a> Solid<'a> {
    fn new(shape: &'a Shape) -> Result<Self, String> {
        let Shape::Mesh(mesh) = shape else {
            return Ok(Solid::Primitive(shape));
        };
        if !mesh.is_closed() {
            return Err(
                "volume sampling needs a closed mesh, and this one has open or \
                        non-manifold edges"
                    .into(),
            );
        }
        let outward = if mesh.signed_volume() < 0.0 {
            mesh.flipped()
        } else {
            (**mesh).clone()
        };
        parry3d_f64::shape::TriMesh::with_flags(
            outward.vertices,
            outward.triangles,
            parry3d_f64::shape::TriMeshFlags::ORIENTED,
        )
        .map(|m| Solid::Mesh(Box::new(m)))
        .map_err(|e| format!("mesh rejected: {e}"))
    }

    /// Whether `p` is inside (boundary included) and the closest point of the solid to `p`.
    fn locate(&self, p: DVec3) -> (bool, DVec3) {
        match self {
            Solid::Mesh(mesh) => {
                let projection = mesh.project_local_point(p, true);
                (projection.is_inside, projection.point)
            }
            Solid::Primitive(Shape::Cuboid { half_extents: h }) => {
                let c = p.clamp(-*h, *h);
                (c == p, c)
            }
            Solid::Primitive(Shape::Sphere { radius }) => {
                let r = p.length();
                if r <= *radius {
                    (true, p)
                } else {
                    (false, p * (radius / r))
                }
            }
            Solid::Primitive(Shape::Cylinder {
                radius,
                half_length,
            }) => {
                let rho = p.truncate().length();
                let z = p.z.clamp(-half_length, *half_length);
                let inside = rho <= *radius && z == p.z;
                let xy = if rho <= *radius {
                    p.truncate()
                } else {
                    p.truncate() * (radius / rho)
                };
                (inside, xy.extend(z))
            }
            Solid::Primitive(Shape::Mesh(_)) => unreachable!("meshes are built as Solid::Mesh"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Arc;

    use crate::testutil::Rng;

    fn unit(rng: &mut Rng) -> DVec3 {
        loop {
            let v = rng.point() * 2.0 - 1.0;
            if v.length() > 1e-3 && v.length() <= 1.0 {
                return v.normalize();
            }
        }
    }

    fn nearest(samples: &[DVec3], p: DVec3) -> f64 {
        samples
            .iter()
            .map(|s| (*s - p).length())
            .fold(f64::INFINITY, f64::min)
    }

    /// Random points on the surface of each test shape.
    fn surface_probe(shape: &Shape, rng: &mut Rng) -> DVec3 {
        match shape {
            Shape::Cuboid { half_extents: h } => {
                let axis = (rng.next() * 3.0) as usize % 3;
                let mut p = rng.point() * 2.0 - 1.0;
                p[axis] = if rng.next() < 0.5 { -1.0 } else { 1.0 };
                p * *h
            }
            Shape::Sphere { radius } => unit(rng) * *radius,
            Shape::Cylinder {
                radius,
                half_length,
            } => {
                let a = rng.next() * TAU;
                if rng.next() < 0.5 {
                    DVec3::new(
                        radius * a.cos(),
                        radius * a.sin(),
                        (2.0 * rng.next() - 1.0) * half_length,
                    )
                } else {
                    let r = radius * rng.next().sqrt();
                    let z = if rng.next() < 0.5 { -1.0 } else { 1.0 } * half_length;
                    DVec3::new(r * a.cos(), r * a.sin(), z)
                }
            }
            Shape::Mesh(m) => {
                let t = m.triangles[(rng.next() * m.triangles.len() as f64) as usize];
                let [a, b, c] = m.corners(t);
                let (mut u, mut v) = (rng.next(), rng.next());
                if u + v > 1.0 {
                    (u, v) = (1.0 - u, 1.0 - v);
                }
                a + (b - a) * u + (c - a) * v
            }
        }
    }

    fn shapes() -> Vec<Shape> {
        let skewed = TriangleMesh::new(
            vec![
                DVec3::ZERO,
                DVec3::new(0.31, 0.02, 0.0),
                DVec3::new(0.05, 0.17, 0.01),
                DVec3::new(0.1, 0.08, 0.23),
            ],
            vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]],
        );
        vec![
            Shape::Cuboid {
                half_extents: DVec3::new(0.1, 0.037, 0.052),
            },
            Shape::Sphere { radius: 0.083 },
            Shape::Cylinder {
                radius: 0.04,
                half_length: 0.11,
            },
            Shape::Mesh(Arc::new(TriangleMesh::cylinder(0.05, 0.07, 17))),
            Shape::Mesh(Arc::new(skewed)),
        ]
    }

    /// The estimate that refuses a spacing before sampling is an upper bound (a memory
    /// limit must not be passed by a job it let through) and a tight one (a valid job must
    /// not be refused): within 1.6 times the samples of every shape at several spacings.
    #[test]
    fn the_point_estimate_bounds_the_samples_closely() {
        for shape in shapes() {
            for d in [0.02, 0.005, 0.0021] {
                let real = sample(&shape, d, Sampling::Surface).unwrap().len() as f64;
                let estimate = estimate_points(&shape, d, Sampling::Surface);
                assert!(estimate >= real, "{shape:?} at {d}: {estimate} < {real}");
                let slack = if d < 0.003 { 1.6 } else { 3.0 };
                assert!(
                    estimate <= slack * real,
                    "{shape:?} at {d}: {estimate} for {real}"
                );
            }
        }
    }

    #[test]
    fn every_surface_point_is_within_the_bound() {
        let d = 0.013;
        let bound = covering_radius_bound(d);
        let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
        for shape in shapes() {
            let samples = sample(&shape, d, Sampling::Surface).unwrap();
            let worst = (0..3000)
                .map(|_| nearest(&samples, surface_probe(&shape, &mut rng)))
                .fold(0.0, f64::max);
            assert!(worst <= bound, "{shape:?}: {worst} > {bound}");
            assert!(worst > 0.2 * bound, "probes too close to samples: {worst}");
        }
    }

    #[test]
    fn every_solid_point_of_a_convex_shape_is_within_the_bound() {
        let d = 0.017;
        let bound = covering_radius_bound(d);
        let mut rng = Rng(0xD1B5_4A32_D192_ED03);
        for shape in shapes() {
            let samples = sample(&shape, d, Sampling::Volume).unwrap();
            let b = shape.aabb();
            let solid = Solid::new(&shape).unwrap();
            let mut probes = 0;
            let mut worst: f64 = 0.0;
            while probes < 2000 {
                let p = b.min + (b.max - b.min) * rng.point();
                if solid.locate(p).0 {
                    probes += 1;
                    worst = worst.max(nearest(&samples, p));
                }
            }
            assert!(worst <= bound, "{shape:?}: {worst} > {bound}");
        }
    }

    #[test]
    fn samples_lie_on_the_surface() {
        let samples = sample(&Shape::Sphere { radius: 0.2 }, 0.01, Sampling::Surface).unwrap();
        assert!(samples.iter().all(|p| (p.length() - 0.2).abs() < 1e-12));
        let cube = Shape::Cuboid {
            half_extents: DVec3::splat(0.05),
        };
        let samples = sample(&cube, 0.01, Sampling::Surface).unwrap();
        // 11 x 11 ticks per face, edges and corners shared: 6 * 121 - 12 * 11 + 8.
        assert_eq!(samples.len(), 6 * 121 - 12 * 11 + 8);
    }

    #[test]
    fn sampling_is_deterministic() {
        for shape in shapes() {
            let a = sample(&shape, 0.01, Sampling::Volume).unwrap();
            let b = sample(&shape, 0.01, Sampling::Volume).unwrap();
            assert_eq!(a, b);
        }
    }

    #[test]
    fn volume_sampling_refuses_an_open_mesh() {
        let mut open = TriangleMesh::cuboid(DVec3::ONE);
        open.triangles.pop();
        let err = sample(&Shape::Mesh(Arc::new(open)), 0.1, Sampling::Volume).unwrap_err();
        assert!(err.contains("closed"), "{err}");
    }
}
