//! The queries the fast engine asks of two trees, one moved by a rigid transform: how their
//! distance compares with two thresholds, the minimum distance, and whether some pair is
//! within delta.

use super::*;
use crate::geometry::hull::Closest;
use glam::{DAffine3, DVec3};

/// A lower bound on two bodies' distance from their hulls, and GJK's closest points on the
/// hulls (in the second body's frame), near which the closest pieces are when it is tight.
#[derive(Debug, Clone, Copy)]
pub(super) struct Floor {
    pub(super) bound: f64,
    pub(super) closest: Closest,
}

/// Node pairs still to visit, each with the lower bound on its distance found when it was
/// queued. Trees are balanced, so a depth-first walk of two of them holds at most one pending
/// pair per level of each: a fixed array, no allocation per query.
pub(super) struct Stack {
    pub(super) items: [(u32, u32, f64); 128],
    pub(super) len: usize,
}

impl Stack {
    /// A stack holding the two roots, whose bound is not known yet.
    pub(super) fn new() -> Self {
        Stack {
            items: [(0, 0, f64::NEG_INFINITY); 128],
            len: 1,
        }
    }

    pub(super) fn pop(&mut self) -> Option<(u32, u32, f64)> {
        self.len = self.len.checked_sub(1)?;
        Some(self.items[self.len])
    }

    pub(super) fn push(&mut self, item: (u32, u32, f64)) {
        self.items[self.len] = item;
        self.len += 1;
    }
}

/// How many squared distances [`least_squared_distance`] measures at once.
const LANES_BUFFER: usize = 32;

/// The least squared distance from `p` to the items of `chunk` (at most [`LANES_BUFFER`]):
/// measured into a buffer, then reduced in four independent lanes, which the compiler
/// turns into packed instructions (a compare-and-keep loop over the items runs one at a
/// time). The same formula per pair as brute force, so the same least value.
#[inline]
fn least_squared_distance<P: Primitive>(p: &P, chunk: &[P]) -> f64 {
    let mut squares = [f64::INFINITY; LANES_BUFFER];
    for (square, q) in squares.iter_mut().zip(chunk) {
        *square = p.squared_distance(q);
    }
    let mut lanes = [f64::INFINITY; 4];
    for four in squares.chunks_exact(4) {
        for (lane, &x) in lanes.iter_mut().zip(four) {
            *lane = if x < *lane { x } else { *lane };
        }
    }
    lanes.into_iter().fold(f64::INFINITY, f64::min)
}

impl<P: Primitive> SphereTree<P> {
    /// The leaf holding the item nearest `point`, by branch and bound on the nodes' spheres.
    pub(super) fn nearest_leaf(&self, point: DVec3) -> &Node {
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

    pub(super) fn leaf_items(&self, node: &Node) -> impl Iterator<Item = (&P, &ItemBound)> {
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
                self.descend(other, self_to_other, (i, j), upper, false, &mut stack);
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
        self.min_distance_capped(other, self_to_other, f64::INFINITY)
    }

    /// [`SphereTree::min_distance`] where only distances below `cap` matter: the distance
    /// when it is below `cap`, otherwise `cap` (a lower bound then). The branch and bound
    /// starts with `cap` as its best, so two bodies whose root spheres (or hulls) are `cap`
    /// apart cost one test: conservative advancement over a motion needs no more than the
    /// distance that finishes it.
    pub fn min_distance_capped(
        &self,
        other: &SphereTree<P>,
        self_to_other: &DAffine3,
        cap: f64,
    ) -> f64 {
        self.min_distance_within(other, self_to_other, cap, HULL_TOLERANCE)
    }

    /// [`SphereTree::min_distance`] without the hulls' early answer: the least distance
    /// between items, searched to the end (for point clouds, the distance of the closest two
    /// points, as brute force finds it up to the rounding of placing them).
    pub fn min_distance_exact(&self, other: &SphereTree<P>, self_to_other: &DAffine3) -> f64 {
        self.min_distance_within(other, self_to_other, f64::INFINITY, 0.0)
    }

    /// The branch and bound of the distance queries: below `cap`, answered once a pair comes
    /// within `tolerance` of the hulls' floor.
    ///
    /// Long because the branch and bound is one loop over a stack of node pairs whose
    /// pruning tests (spheres, witness planes, boxes, hulls) share the best distance so far.
    fn min_distance_within(
        &self,
        other: &SphereTree<P>,
        self_to_other: &DAffine3,
        cap: f64,
        tolerance: f64,
    ) -> f64 {
        if self.nodes.is_empty() || other.nodes.is_empty() {
            return f64::INFINITY.min(cap);
        }
        if cap.is_finite()
            && self.nodes[0].gap::<P>(&other.nodes[0], self_to_other, cap, true) >= cap
        {
            return cap;
        }
        let found = self.floor(other, self_to_other);
        let floor = found.map_or(f64::NEG_INFINITY, |f| f.bound);
        if floor >= cap {
            return cap;
        }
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
        let mut best = cap;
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
        if best <= floor + tolerance {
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
        // Points placed once, as `moved` holds pieces: a point's bound is the point itself.
        let mut placed: Vec<P> = Vec::new();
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
            if !P::PLANAR && ends_walk::<P>(a, true) && ends_walk::<P>(b, true) {
                if first_moved.is_empty() {
                    first_moved = vec![u32::MAX; self.nodes.len()];
                }
                if first_moved[i as usize] == u32::MAX {
                    first_moved[i as usize] = placed.len() as u32;
                    placed.extend(
                        self.items[a.items[0] as usize..a.items[1] as usize]
                            .iter()
                            .map(|p| p.placed(self_to_other)),
                    );
                }
                let first = first_moved[i as usize] as usize;
                let items = &placed[first..first + (a.items[1] - a.items[0]) as usize];
                let theirs = &other.items[b.items[0] as usize..b.items[1] as usize];
                // Squared distances are compared with the best's square grown by far more
                // than its rounding, so no point closer than the best is passed over; the
                // best itself stays the least square root, as brute force finds it.
                let mut reach2 = best * best * (1.0 + 1e-12);
                for p in items {
                    // A point farther from the other leaf's sphere than the best meets none
                    // of its points: one test for the leaf's eight.
                    if p.point_distance(b.centre) - b.radius >= best {
                        continue;
                    }
                    for chunk in theirs.chunks(LANES_BUFFER) {
                        let nearest2 = least_squared_distance(p, chunk);
                        if nearest2 < reach2 {
                            let d = nearest2.sqrt();
                            if d < best {
                                best = d;
                                reach2 = best * best * (1.0 + 1e-12);
                            }
                        }
                    }
                }
                if best == 0.0 {
                    return 0.0;
                }
            } else if a.leaf && b.leaf {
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
                if best <= floor + tolerance {
                    return floor.min(best);
                }
            } else {
                self.descend(other, self_to_other, (i, j), best, true, &mut stack);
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
    pub(super) fn any_pair(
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
                self.descend(other, self_to_other, (i, j), threshold, false, &mut stack);
            }
        }
        None
    }
}
