use super::*;
use crate::geometry::{Piece, PieceTree};
use crate::testutil::Rng;
use glam::DQuat;
use proptest::prelude::*;

fn brute_min(a: &[DVec3], pose_a: &DAffine3, b: &[DVec3], pose_b: &DAffine3) -> f64 {
    let mut best = f64::INFINITY;
    for p in a {
        for q in b {
            best = best.min((pose_a.transform_point3(*p) - pose_b.transform_point3(*q)).length());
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
        let pose = DAffine3::from_rotation_translation(DQuat::from_axis_angle(axis, 3.0), offset);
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
            * DAffine3::from_axis_angle(DVec3::new(0.3, -1.0, 0.2).normalize(), rng.next() * 6.0);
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
            * DAffine3::from_axis_angle(DVec3::new(1.0, 0.2, -0.4).normalize(), rng.next() * 6.0);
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
                let gap = x.gap::<Piece>(y, &a_to_b, f64::INFINITY, true);
                let moved_first = x
                    .placed(&a_to_b)
                    .gap::<Piece>(y, &InPlace, f64::INFINITY, true);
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
/// Long because it builds the trees, the witness planes and the brute-force check of every
/// pruned pair in one place, each step short.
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
        let plane = WitnessPlane::new(p.witness(q).expect("triangles"), &a_to_b).expect("apart");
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
            * DAffine3::from_axis_angle(DVec3::new(0.3, -1.0, 0.5).normalize(), rng.next() * 6.0);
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

/// The exact search between clouds, which compares points a subtree of
/// `Primitive::DISTANCE_LEAF` at a time and prunes by the nodes' boxes, finds brute force's
/// least distance to the last bit, and its capped form is min(distance, cap).
#[test]
fn exact_cloud_distances_are_brute_force_s_to_the_last_bit() {
    let mut rng = Rng(0x005E_ED0F_C10D);
    for round in 0..60 {
        // Flat patches (the sampled faces whose near ties the boxes prune) and loose clouds.
        let flat = round % 2 == 0;
        let mut cloud = |n: usize| -> Vec<DVec3> {
            (0..n)
                .map(|_| {
                    let p = (rng.point() - DVec3::splat(0.5)) * 0.3;
                    if flat {
                        DVec3::new(p.x, p.y, 0.0)
                    } else {
                        p
                    }
                })
                .collect()
        };
        let (a, b) = (cloud(700), cloud(500));
        let (ta, tb) = (PointTree::new(&a), PointTree::new(&b));
        let a_to_b = DAffine3::from_translation((rng.point() - DVec3::splat(0.5)) * 0.6)
            * DAffine3::from_axis_angle(DVec3::new(0.2, 1.0, -0.4).normalize(), rng.next() * 6.0);
        let placed: Vec<DVec3> = a.iter().map(|p| a_to_b.transform_point3(*p)).collect();
        let truth = placed
            .iter()
            .flat_map(|p| b.iter().map(|q| crate::geometry::squared_distance(*p, *q)))
            .fold(f64::INFINITY, f64::min)
            .sqrt();
        assert_eq!(ta.min_distance_exact(&tb, &a_to_b), truth);
        for cap in [truth * 0.5, truth * 1.5] {
            assert_eq!(ta.min_distance_capped(&tb, &a_to_b, cap), truth.min(cap));
        }
    }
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
        // Capped, the distance where it is below the cap and the cap where not: never
        // above the distance, so an advancement on it stays conservative.
        for cap in [truth * 0.5, truth * 0.99, truth * 1.01, truth * 2.0, 0.0] {
            let capped = ta.min_distance_capped(&tb, &a_to_b, cap);
            let expected = truth.min(cap);
            prop_assert!(
                capped <= expected + 1e-12 && capped >= expected - HULL_TOLERANCE - 1e-12,
                "cap {cap}: {capped} against {expected}"
            );
        }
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
