//! The reference engine: the paper's Algorithm 2 (CheckLap, RemovePoints, FindDistance) on
//! point clouds placed by forward kinematics, written for clarity. Its answers define what
//! every faster engine must reproduce.
//!
//! One correction to the paper: CheckLap intersects the clouds' boxes *grown by delta*. The
//! literal version misses pairs closer than delta whose boxes do not overlap (two parallel
//! walls 3 mm apart with delta = 5 mm), and RemovePoints can drop the closest points. The
//! literal version stays available as [`Variant::PaperLiteral`].

use super::{CollisionEngine, PairReport, QueryReport};
pub use crate::geometry::squared_distance;
use crate::geometry::Aabb;
use crate::scene::Scene;
use glam::{DAffine3, DVec3};
use std::sync::Arc;

/// Which CheckLap the engine uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variant {
    /// Boxes grown by delta before intersecting: exact for the point-cloud distance.
    Corrected,
    /// The paper's CheckLap as printed.
    PaperLiteral,
}

impl Variant {
    /// The name recorded in C-space files.
    pub fn name(self) -> &'static str {
        match self {
            Variant::Corrected => "corrected",
            Variant::PaperLiteral => "paper-literal",
        }
    }
}

/// A point cloud in world coordinates with its box.
#[derive(Debug, Clone, Default)]
pub struct Cloud {
    /// World points.
    pub points: Vec<DVec3>,
    /// Their bounding box (meaningless when `points` is empty).
    pub aabb: Option<Aabb>,
}

impl Cloud {
    /// Places `local` points by `pose`.
    pub fn place(&mut self, pose: &DAffine3, local: &[DVec3]) {
        self.points.clear();
        self.points
            .extend(local.iter().map(|p| pose.transform_point3(*p)));
        self.aabb = Aabb::from_points(&self.points);
    }
}

/// CheckLap: the intersection box of two boxes, or `None` when they do not overlap.
pub fn check_lap(a: &Aabb, b: &Aabb) -> Option<Aabb> {
    a.intersection(b)
}

/// RemovePoints: the points of `points` inside `ib`, into `out`.
pub fn remove_points(points: &[DVec3], ib: &Aabb, out: &mut Vec<DVec3>) {
    out.clear();
    out.extend(points.iter().filter(|p| ib.contains(**p)));
}

#[cfg(test)]
/// FindDistance followed by `min`: the smallest squared distance over all pairs of points
/// (infinite if either set is empty).
pub fn min_squared_distance(a: &[DVec3], b: &[DVec3]) -> f64 {
    let mut best = f64::INFINITY;
    for p in a {
        for q in b {
            best = best.min(squared_distance(*p, *q));
        }
    }
    best
}

/// Whether some point of `a` and some point of `b` are within `delta` (Algorithm 2's body for
/// one pair). `kept_a` and `kept_b` are working memory.
pub fn pair_collides(
    a: &Cloud,
    b: &Cloud,
    delta: f64,
    variant: Variant,
    kept_a: &mut Vec<DVec3>,
    kept_b: &mut Vec<DVec3>,
) -> bool {
    let (Some(box_a), Some(box_b)) = (a.aabb, b.aabb) else {
        return false;
    };
    let ib = match variant {
        // A point within delta of the other cloud is within delta of its box on every axis.
        // The extra part per billion keeps points whose box test rounds the other way.
        Variant::Corrected => {
            let margin = delta * (1.0 + 1e-9);
            check_lap(&box_a.grown(margin), &box_b.grown(margin))
        }
        Variant::PaperLiteral => check_lap(&box_a, &box_b),
    };
    let Some(ib) = ib else {
        return false;
    };
    remove_points(&a.points, &ib, kept_a);
    remove_points(&b.points, &ib, kept_b);
    let limit = delta * delta;
    kept_a
        .iter()
        .any(|p| kept_b.iter().any(|q| squared_distance(*p, *q) <= limit))
}

/// A body's points grouped into spatially compact chunks (consecutive in Morton order of the
/// local coordinates), so that whole chunks can be ruled out by their boxes. A kd-tree
/// (kiddo) was tried first and was slower than brute force here: its split-plane bound
/// prunes nothing when the query point is farther from the cloud than the cloud is wide,
/// which is the common case for a pair's distance.
struct Chunks {
    order: Vec<u32>,
}

const CHUNK: usize = 32;

impl Chunks {
    fn new(points: &[DVec3]) -> Self {
        let Some(bounds) = Aabb::from_points(points) else {
            return Chunks { order: Vec::new() };
        };
        let size = (bounds.max - bounds.min).max(DVec3::splat(f64::MIN_POSITIVE));
        let morton = |p: DVec3| {
            let q = ((p - bounds.min) / size * 1023.0)
                .to_array()
                .map(|c| c as u64);
            (0..10).fold(0u64, |code, bit| {
                code | ((q[0] >> bit & 1) << (3 * bit))
                    | ((q[1] >> bit & 1) << (3 * bit + 1))
                    | ((q[2] >> bit & 1) << (3 * bit + 2))
            })
        };
        let mut order: Vec<u32> = (0..points.len() as u32).collect();
        order.sort_by_key(|&i| (morton(points[i as usize]), i));
        Chunks { order }
    }

    /// Each chunk's world points' box.
    fn boxes(&self, world: &[DVec3]) -> Vec<Aabb> {
        self.order
            .chunks(CHUNK)
            .map(|c| {
                let first = world[c[0] as usize];
                c.iter().fold(Aabb::new(first, first), |b, &i| {
                    let p = world[i as usize];
                    Aabb::new(b.min.min(p), b.max.max(p))
                })
            })
            .collect()
    }
}

/// Squared distance between two boxes: no pair of points, one in each, is closer. Rounding
/// is monotone, so the bound holds in floating point too.
fn box_squared_distance(a: &Aabb, b: &Aabb) -> f64 {
    let gap = (b.min - a.max).max(a.min - b.max).max(DVec3::ZERO);
    gap.x * gap.x + gap.y * gap.y + gap.z * gap.z
}

/// The exact minimum distance between two placed clouds whose points are grouped by
/// `chunks_a` and `chunks_b`: the two closest chunks give a first bound, then chunk pairs
/// whose boxes are farther apart than the best pair so far are skipped. Distances use the
/// world points and the formula of the collision decision, so the result equals brute force.
fn chunked_min_distance(ca: &Cloud, chunks_a: &Chunks, cb: &Cloud, chunks_b: &Chunks) -> f64 {
    let (oa, ob) = (&chunks_a.order, &chunks_b.order);
    let (ba, bb) = (chunks_a.boxes(&ca.points), chunks_b.boxes(&cb.points));
    let (Some(_), Some(whole_b)) = (ca.aabb, cb.aabb) else {
        return f64::INFINITY;
    };
    let brute = |i: usize, j: usize, best: &mut f64| {
        for &p in &oa[i * CHUNK..((i + 1) * CHUNK).min(oa.len())] {
            for &q in &ob[j * CHUNK..((j + 1) * CHUNK).min(ob.len())] {
                *best = best.min(squared_distance(
                    ca.points[p as usize],
                    cb.points[q as usize],
                ));
            }
        }
    };
    let closest = |boxes: &[Aabb], to: &Aabb| {
        (0..boxes.len())
            .min_by(|&x, &y| {
                box_squared_distance(&boxes[x], to).total_cmp(&box_squared_distance(&boxes[y], to))
            })
            .expect("clouds with a box have chunks")
    };
    // The chunks closest to each other give a tight first bound; then a chunk of `a` is
    // opened only if it is within that bound of all of `b`, and paired only with chunks
    // of `b` within the bound of it.
    let mut best = f64::INFINITY;
    let first_a = closest(&ba, &whole_b);
    brute(first_a, closest(&bb, &ba[first_a]), &mut best);
    for (i, x) in ba.iter().enumerate() {
        if box_squared_distance(x, &whole_b) > best {
            continue;
        }
        for (j, y) in bb.iter().enumerate() {
            if box_squared_distance(x, y) <= best {
                brute(i, j, &mut best);
            }
        }
    }
    best.sqrt()
}

#[cfg(test)]
/// The exact minimum point-to-point distance between two placed clouds, brute force: the
/// oracle for tests.
pub fn min_distance(a: &Cloud, b: &Cloud) -> f64 {
    min_squared_distance(&a.points, &b.points).sqrt()
}

/// The paper's Algorithm 2 over every checked pair of a scene.
///
/// Each pair is checked in the frame of the two bodies' nearest common ancestor (the world,
/// for bodies on separate branches), with poses composed from that frame down, so that the
/// decision depends on the pair's own axes alone, to the last bit.
pub struct ReferenceEngine {
    scene: Arc<Scene>,
    variant: Variant,
    /// Every distinct (body, path from a pair's frame) the pairs need.
    placements: Vec<Placement>,
    /// For each pair, its two placements.
    pair_placements: Vec<(usize, usize)>,
    /// Per body, its points in chunks. Queries report every pair's distance, not just
    /// whether it is below delta, and brute force over whole clouds took 100 ms per
    /// configuration on the example.
    chunks: Vec<Chunks>,
}

/// A body placed along a joint path; clouds that no axis moves are placed once.
struct Placement {
    body: usize,
    path: Vec<usize>,
    fixed: Option<Cloud>,
}

/// Working memory of [`ReferenceEngine`].
pub struct Scratch {
    joint_values: Vec<f64>,
    clouds: Vec<Cloud>,
    kept_a: Vec<DVec3>,
    kept_b: Vec<DVec3>,
}

impl ReferenceEngine {
    /// An engine for `scene`.
    pub fn new(scene: Arc<Scene>, variant: Variant) -> Self {
        let mut q = Vec::new();
        scene.joint_values(&vec![0.0; scene.axes().len()], &mut q);
        let mut placements: Vec<Placement> = Vec::new();
        let mut place = |body: usize, path: &[usize]| {
            if let Some(k) = placements
                .iter()
                .position(|p| p.body == body && p.path == path)
            {
                return k;
            }
            let moving = path
                .iter()
                .any(|&j| scene.axis_joints().contains(&scene.tree().driver(j)));
            let fixed = (!moving).then(|| {
                let mut cloud = Cloud::default();
                cloud.place(
                    &scene.tree().pose_along(path, &q),
                    &scene.bodies()[body].points,
                );
                cloud
            });
            placements.push(Placement {
                body,
                path: path.to_vec(),
                fixed,
            });
            placements.len() - 1
        };
        let pair_placements = scene
            .pairs()
            .iter()
            .map(|p| (place(p.a, &p.path_a), place(p.b, &p.path_b)))
            .collect();
        let chunks = scene
            .bodies()
            .iter()
            .map(|b| Chunks::new(&b.points))
            .collect();
        ReferenceEngine {
            scene,
            variant,
            placements,
            pair_placements,
            chunks,
        }
    }

    /// Places every moving body at `config`.
    fn place(&self, config: &[f64], s: &mut Scratch) {
        self.scene.joint_values(config, &mut s.joint_values);
        for (placement, cloud) in self.placements.iter().zip(&mut s.clouds) {
            if placement.fixed.is_none() {
                let pose = self
                    .scene
                    .tree()
                    .pose_along(&placement.path, &s.joint_values);
                cloud.place(&pose, &self.scene.bodies()[placement.body].points);
            }
        }
    }

    fn cloud<'a>(&'a self, clouds: &'a [Cloud], placement: usize) -> &'a Cloud {
        self.placements[placement]
            .fixed
            .as_ref()
            .unwrap_or(&clouds[placement])
    }

    /// Every checked pair's minimum distance and collision flag at `config` (task units).
    pub fn query(&self, config: &[f64]) -> QueryReport {
        let mut s = self.scratch();
        self.place(config, &mut s);
        let pairs: Vec<PairReport> = self
            .scene
            .pairs()
            .iter()
            .zip(&self.pair_placements)
            .map(|(pair, &(pa, pb))| {
                let (a, b) = (self.cloud(&s.clouds, pa), self.cloud(&s.clouds, pb));
                let (mut ka, mut kb) = (Vec::new(), Vec::new());
                PairReport {
                    a: self.scene.bodies()[pair.a].name.clone(),
                    b: self.scene.bodies()[pair.b].name.clone(),
                    distance: chunked_min_distance(
                        a,
                        &self.chunks[pair.a],
                        b,
                        &self.chunks[pair.b],
                    ),
                    collision: pair_collides(
                        a,
                        b,
                        self.scene.safe_distance(),
                        self.variant,
                        &mut ka,
                        &mut kb,
                    ),
                }
            })
            .collect();
        QueryReport {
            config: config.to_vec(),
            collision: pairs.iter().any(|p| p.collision),
            pairs,
        }
    }
}

impl CollisionEngine for ReferenceEngine {
    type Scratch = Scratch;

    fn scratch(&self) -> Scratch {
        Scratch {
            joint_values: Vec::new(),
            clouds: vec![Cloud::default(); self.placements.len()],
            kept_a: Vec::new(),
            kept_b: Vec::new(),
        }
    }

    fn collides(&self, config: &[f64], s: &mut Scratch) -> bool {
        self.place(config, s);
        let delta = self.scene.safe_distance();
        for &(pa, pb) in &self.pair_placements {
            let a = self.placements[pa].fixed.as_ref().unwrap_or(&s.clouds[pa]);
            let b = self.placements[pb].fixed.as_ref().unwrap_or(&s.clouds[pb]);
            if pair_collides(a, b, delta, self.variant, &mut s.kept_a, &mut s.kept_b) {
                return true;
            }
        }
        false
    }

    fn name(&self) -> &'static str {
        "reference"
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::Rng;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig { cases: 64, rng_seed: proptest::test_runner::RngSeed::Fixed(7), ..ProptestConfig::default() })]

        /// The chunked distance of queries equals brute force on clouds of any shape, placed
        /// anywhere, near or far.
        #[test]
        fn chunked_distance_equals_brute_force(
            a in prop::collection::vec(prop::array::uniform3(-0.2f64..0.2), 1..300),
            b in prop::collection::vec(prop::array::uniform3(-0.1f64..0.3), 1..300),
            shift in prop::array::uniform3(-0.6f64..0.6),
            angle in -3.2f64..3.2,
        ) {
            let local_a: Vec<DVec3> = a.into_iter().map(DVec3::from).collect();
            let local_b: Vec<DVec3> = b.into_iter().map(DVec3::from).collect();
            let pose = DAffine3::from_translation(DVec3::from(shift))
                * DAffine3::from_axis_angle(DVec3::new(1.0, 2.0, 3.0).normalize(), angle);
            let (mut ca, mut cb) = (Cloud::default(), Cloud::default());
            ca.place(&pose, &local_a);
            cb.place(&DAffine3::IDENTITY, &local_b);
            let chunked = chunked_min_distance(&ca, &Chunks::new(&local_a), &cb, &Chunks::new(&local_b));
            prop_assert_eq!(chunked, min_distance(&ca, &cb));
        }
    }

    fn random_cloud(rng: &mut Rng, n: usize, centre: DVec3, size: f64) -> Cloud {
        let points: Vec<DVec3> = (0..n)
            .map(|_| centre + (rng.point() - DVec3::splat(0.5)) * size)
            .collect();
        Cloud {
            aabb: Aabb::from_points(&points),
            points,
        }
    }

    fn brute_force_min(a: &[DVec3], b: &[DVec3]) -> f64 {
        let mut best = f64::INFINITY;
        for p in a {
            for q in b {
                best = best.min((*p - *q).length());
            }
        }
        best
    }

    #[test]
    fn check_lap_and_remove_points_match_brute_force() {
        let mut rng = Rng(0x1234_5678_9ABC_DEF1);
        for _ in 0..200 {
            let a = random_cloud(&mut rng, 40, DVec3::ZERO, 1.0);
            let offset = rng.point() * 2.0 - 1.0;
            let b = random_cloud(&mut rng, 40, offset, 1.0);
            let (ba, bb) = (a.aabb.unwrap(), b.aabb.unwrap());
            let lap = check_lap(&ba, &bb);
            let separated = (0..3).any(|k| ba.max[k] < bb.min[k] || bb.max[k] < ba.min[k]);
            assert_eq!(lap.is_none(), separated);
            if let Some(ib) = lap {
                let mut kept = Vec::new();
                remove_points(&a.points, &ib, &mut kept);
                let expected: Vec<DVec3> = a
                    .points
                    .iter()
                    .copied()
                    .filter(|p| (0..3).all(|k| p[k] >= ib.min[k] && p[k] <= ib.max[k]))
                    .collect();
                assert_eq!(kept, expected);
            }
        }
    }

    #[test]
    fn find_distance_and_pair_check_match_brute_force() {
        let mut rng = Rng(0x0F0F_1234_5555_AAAA);
        let mut collided = 0;
        for _ in 0..300 {
            let a = random_cloud(&mut rng, 30, DVec3::ZERO, 0.5);
            let offset = rng.point() * 1.4 - 0.7;
            let b = random_cloud(&mut rng, 30, offset, 0.5);
            let truth = brute_force_min(&a.points, &b.points);
            assert!((min_squared_distance(&a.points, &b.points).sqrt() - truth).abs() < 1e-15);
            assert_eq!(min_distance(&a, &b), truth);
            let delta = 0.05 + rng.next() * 0.2;
            let (mut ka, mut kb) = (Vec::new(), Vec::new());
            let hit = pair_collides(&a, &b, delta, Variant::Corrected, &mut ka, &mut kb);
            assert_eq!(hit, truth <= delta, "truth {truth}, delta {delta}");
            collided += usize::from(hit);
        }
        assert!(collided > 30 && collided < 270, "{collided}");
    }

    #[test]
    fn literal_check_lap_misses_close_clouds_whose_boxes_do_not_overlap() {
        // Two parallel plates 3 mm apart, delta 5 mm: the boxes do not overlap.
        let plate = |x: f64| {
            let points: Vec<DVec3> = (0..10)
                .flat_map(|i| (0..10).map(move |j| DVec3::new(x, i as f64 * 0.01, j as f64 * 0.01)))
                .collect();
            Cloud {
                aabb: Aabb::from_points(&points),
                points,
            }
        };
        let (a, b) = (plate(0.0), plate(0.003));
        let (mut ka, mut kb) = (Vec::new(), Vec::new());
        assert!(pair_collides(
            &a,
            &b,
            0.005,
            Variant::Corrected,
            &mut ka,
            &mut kb
        ));
        assert!(!pair_collides(
            &a,
            &b,
            0.005,
            Variant::PaperLiteral,
            &mut ka,
            &mut kb
        ));
        assert!((min_distance(&a, &b) - 0.003).abs() < 1e-15);
    }
}
