//! The fast engine: the reference engine's answer, cell for cell, without visiting every
//! cell with every pair.
//!
//! 1. **Factors.** A pair's decision depends only on the axes between the two bodies
//!    ([`Pair::axes`]), and the reference decides it in the pair's own frame, so it is
//!    computed once per cell of that smaller grid (1-D for a hull and an obstacle, 4-D only
//!    for the two guns). The C-space is the OR of the factors, broadcast.
//! 2. **Certified boxes.** Over a box of joint intervals no point of a body moves farther
//!    from its place at the box's centre than `sum_k h_k * gain_k` (`h_k` the half-width,
//!    `gain_k` the body's largest distance from the joint's axis over the box, or 1 for a
//!    prismatic joint; `FastEngine::box_reach` bounds it at each box from the centre's
//!    poses). If the bodies at the centre are farther apart than delta plus that bound, every
//!    cell of the box is free; if closer than delta minus it, every cell collides. Other
//!    boxes are halved, each half told the closest pair found (which can rule Apart out
//!    without a query), down to boxes of `SMALL_BOX_CELLS` cells, whose cells get the
//!    exact check, unless (surface method) a plane between the bodies at the box's centre
//!    proves the small box apart, bounding each body's motion along the plane's normal
//!    alone (`FastEngine::apart_across_plane`), and where the bound came close, halved
//!    and tried again across the same plane: on two real arms, a quarter of the exact
//!    checks with factors (a seventh with the occupancy alone) in the same time. Work grows with the C-obstacle's boundary, not with the
//!    number of cells, where a grid step moves the bodies less than delta. Distances are never negative, so
//!    on coarser grids (arms at steps of several degrees) a box of two cells is certified
//!    colliding only where solid primitives sink into each other, or into a surface, deeper
//!    than its bound beyond delta ([`Piece::core_gap`]); every other colliding cell of a
//!    factor gets its own check.
//! 3. **Exact checks** walk two sphere trees ([`SphereTree`]) to find candidate point pairs
//!    and decide each with the reference's formula on the reference's placed points, so a
//!    single cell's answer is the reference's to the last bit. A small box's cells are
//!    checked in a row, each trying first the pair that put the previous cell within delta
//!    (neighbouring cells mostly collide by the same pair): the same answers, sooner.
//! 4. **The occupancy alone** ([`FastEngine::pair_factor_unknown`]): given the C-space so
//!    far, a box whose every C-space cell is already known colliding is left undecided, so
//!    a pair spends no work where another one has already decided the C-space.
//!
//! The same machinery serves the surface method ([`FastEngine::surface`]): trees of
//! pieces (mesh triangles, whole primitives) instead of points, decisions as
//! [`super::SurfaceReference`] makes them. The box bound holds for any distance. Bounds carry
//! a slack of a nanometre, far above rounding, so certified boxes are rigorous in floating
//! point.

use super::surface::{body_pieces, Solids};
use crate::geometry::{Piece, Primitive, Proximity, SphereTree};
use crate::grid::GridShape;
use crate::kinematics::JointKind;
use crate::scene::{Pair, Scene};
use glam::DAffine3;
use glam::DVec3;
use rayon::prelude::*;
use std::sync::atomic::{AtomicU64, AtomicU8, Ordering};
use std::sync::Arc;

/// Added to every bound (m): rounding in poses and distances is below 1e-14 m for scenes of
/// metres, so a nanometre keeps certificates and candidate searches on the safe side.
pub(crate) const SLACK: f64 = 1e-9;

/// Boxes of at most this many cells are decided cell by cell. Proving a box apart walks
/// every node pair within delta plus the box's bound, while most exact checks stop at once
/// (a colliding pair found, or the trees apart at the top); near the boundary small boxes
/// are seldom certified anyway. Measured (surface / point cloud, 2 threads) on two arms
/// (`bench/surface_vs_coal.py`'s scene a): 1 gives 3.7 s / 1.3 s with 189k exact checks,
/// 4 gives 2.6 s / 1.1 s, 16 gives 2.1 s / 0.9 s with 920k, 32 is no better; with the trees'
/// later, cheaper node bounds 4 gives 2.2 s, 8 gives 2.0 s and 16 still 1.8 s (surface).
const SMALL_BOX_CELLS: usize = 16;

/// How far (m) above a body's true extent along a direction the plane certificate may take
/// it ([`SphereTree::plane_gap`]): a tenth of a millimetre, against grid steps that move
/// links centimetres.
const EXTENT_TOLERANCE: f64 = 1e-4;

/// How many levels of a body's tree bound its extent along each joint's direction in the
/// plane certificate ([`SphereTree::box_extent`]): the top boxes of a link are tight across
/// it, and walking the tree for each joint doubled the certificate's cost.
const BOX_LEVELS: u32 = 2;

/// A small box not proven across a plane is halved, each half tried across the same plane,
/// when the bodies' motion along its normal came to less than this many times what the gap
/// allows (halves move them about half as far, less where the quadratic terms count), and
/// otherwise checked cell by cell. Measured on scene (a) of `bench/surface_vs_coal.py` with
/// `--occupancy-only`: 95,865 exact checks without halving, 50,495 at 2, 38,905 at 4,
/// 35,269 at 8, 32,903 at any motion, all in the same time within the machine's noise; with
/// factors 418,032, 274,043, 232,360, 218,351 and 208,532, and on the paper's example 623,824
/// to 497,034, the times again within noise but for 8 and beyond on the example (up to 25%
/// longer). Halving every failed box, the plane's gap below delta included, made 30,515
/// exact checks on scene (a) but took 60% longer on the example.
const HALVING_REACH: f64 = 4.0;

/// Boxes with at least this many cells are split across threads.
const PARALLEL_CELLS: usize = 4096;

/// Counts of the work done, for benchmarks.
#[derive(Debug, Default)]
pub struct Stats {
    /// Single cells decided by the exact check.
    pub exact_checks: AtomicU64,
    /// Boxes decided whole by a certificate.
    pub certified_boxes: AtomicU64,
    /// Of those, boxes proven colliding by solids sunk into each other
    /// ([`Piece::core_gap`]), where the displacement bound exceeds delta.
    pub sunk_boxes: AtomicU64,
    /// Of those, boxes proven apart across a plane (`FastEngine::apart_across_plane`).
    pub plane_boxes: AtomicU64,
    /// Of those, boxes proven across the plane found for a larger box around them.
    pub inherited_plane_boxes: AtomicU64,
}

/// One pair's occupancy over its own axes.
#[derive(Debug, Clone, PartialEq)]
pub struct PairFactor {
    /// Index of the pair in [`Scene::pairs`].
    pub pair: usize,
    /// The pair's axes (indices into the task's axes), ascending.
    pub axes: Vec<usize>,
    /// The axes' lengths.
    pub shape: Vec<usize>,
    /// One byte per cell, C order over `axes`, 1 = collision.
    pub cells: Vec<u8>,
}

/// The fast engine for one scene, over points (`P = DVec3`, the point-cloud method) or
/// pieces (`P = Piece`, the surface method).
pub struct FastEngine<P = DVec3> {
    scene: Arc<Scene>,
    trees: Vec<SphereTree<P>>,
    /// Per pair, per pair axis: metres a point may move per radian (or metre) of that axis.
    gains: Vec<Vec<f64>>,
    /// With the surface method's `solid`: inside tests.
    solids: Option<Solids>,
    /// Per pair, the distance (m) a cell must keep beyond delta: 0, or with
    /// [`FastEngine::certify_motion`] the displacement bound of half a grid step.
    margins: Vec<f64>,
    /// Per body, the sphere (centre in the link's frame, radius) that holds it.
    spheres: Vec<(DVec3, f64)>,
    /// Per pair, per path joint of body `a` then `b`: the pair axis slot that drives it and
    /// the factor on that axis through mimics (`None` for joints no pair axis moves).
    drivers: Vec<[Vec<Option<Driver>>; 2]>,
}

/// The pair axis slot that drives a joint, and the factor on that axis through mimics.
type Driver = (usize, f64);

impl FastEngine<DVec3> {
    /// The point-cloud method: trees over the bodies' point clouds.
    pub fn new(scene: Arc<Scene>) -> Self {
        let clouds = scene.bodies.iter().map(|b| b.points.clone()).collect();
        Self::build(scene, clouds, None)
    }
}

impl FastEngine<Piece> {
    /// The surface method: trees over the bodies' pieces (mesh triangles, whole
    /// primitives); `solid` counts a shape inside another body's closed mesh as a collision.
    pub fn surface(scene: Arc<Scene>, solid: bool) -> Self {
        let pieces: Vec<Vec<Piece>> = scene.bodies.iter().map(body_pieces).collect();
        let solids = solid.then(|| Solids::new(&scene.bodies));
        Self::build(scene, pieces, solids)
    }
}

impl<P: Primitive> FastEngine<P> {
    fn build(scene: Arc<Scene>, items: Vec<Vec<P>>, solids: Option<Solids>) -> Self {
        let trees: Vec<SphereTree<P>> = items.par_iter().map(|i| SphereTree::new(i)).collect();
        let radii: Vec<f64> = items
            .iter()
            .map(|i| {
                let mut hull = Vec::new();
                i.iter()
                    .map(|p| {
                        hull.clear();
                        p.hull_points(&mut hull);
                        hull.iter().map(|c| c.length()).fold(0.0, f64::max) + p.inflation()
                    })
                    .fold(0.0, f64::max)
            })
            .collect();
        let extremes = prismatic_extremes(&scene);
        let gains = scene
            .pairs
            .iter()
            .map(|pair| {
                let body_gain = |body: usize, path: &[usize]| {
                    motion_gains(&scene, pair, path, radii[body], &extremes)
                };
                let (ga, gb) = (
                    body_gain(pair.a, &pair.path_a),
                    body_gain(pair.b, &pair.path_b),
                );
                ga.iter().zip(&gb).map(|(x, y)| x + y).collect()
            })
            .collect();
        let margins = vec![0.0; scene.pairs.len()];
        let spheres = trees
            .iter()
            .map(|t| t.bounding_sphere().unwrap_or((DVec3::ZERO, 0.0)))
            .collect();
        let drivers = scene
            .pairs
            .iter()
            .map(|pair| {
                [&pair.path_a, &pair.path_b].map(|path| {
                    path.iter()
                        .map(|&j| {
                            let (driver, multiplier) = drive(&scene, j);
                            let axis = scene.axis_joints.iter().position(|&a| a == driver)?;
                            let slot = pair.axes.iter().position(|&k| k == axis)?;
                            (scene.tree.joints[j].kind != JointKind::Fixed)
                                .then_some((slot, multiplier.abs()))
                        })
                        .collect()
                })
            })
            .collect();
        FastEngine {
            scene,
            trees,
            gains,
            solids,
            margins,
            spheres,
            drivers,
        }
    }

    /// Marks a cell occupied also when a pair comes within delta plus the displacement bound
    /// of half a grid step on every axis: every point of the straight motion between two
    /// neighbouring free cells (diagonal ones too) is within half a step of one of them, so
    /// the whole motion then keeps delta. Grid paths on such a C-space are safe between
    /// cells as well as at them.
    pub fn certify_motion(mut self) -> Self {
        let scene = &self.scene;
        self.margins = scene
            .pairs
            .iter()
            .zip(&self.gains)
            .map(|(p, gains)| {
                p.axes
                    .iter()
                    .zip(gains)
                    .map(|(&k, g)| {
                        let a = &scene.axes[k];
                        a.to_internal(a.step / 2.0) * g
                    })
                    .sum::<f64>()
                    + SLACK
            })
            .collect();
        self
    }

    /// With `solid`: whether one body of pair `p` lies inside the other at these poses.
    fn inside(&self, p: &Pair, pose_a: &DAffine3, pose_b: &DAffine3) -> bool {
        self.solids
            .as_ref()
            .is_some_and(|solids| solids.either_inside((p.a, pose_a), (p.b, pose_b)))
    }

    /// The occupancy of pair `pair` over its own axes. `progress` is told how many of the
    /// factor's cells were decided, box by box.
    pub fn pair_factor(
        &self,
        pair: usize,
        stats: &Stats,
        progress: &(dyn Fn(u64) + Sync),
    ) -> PairFactor {
        let first = self.scene.axes[self.scene.pairs[pair].axes[0]].count;
        self.pair_factor_slab(pair, 0..first, stats, progress)
    }

    /// The cells of pair `pair`'s factor whose index on the pair's first axis lies in
    /// `first`, C order over the slab: the same bytes as that slab of
    /// [`FastEngine::pair_factor`], since every cell is decided exactly whichever boxes hold
    /// it. A unit of work that a shard or a cluster worker computes on its own.
    pub fn pair_factor_slab(
        &self,
        pair: usize,
        first: std::ops::Range<usize>,
        stats: &Stats,
        progress: &(dyn Fn(u64) + Sync),
    ) -> PairFactor {
        let p = &self.scene.pairs[pair];
        let first_count = self.scene.axes[p.axes[0]].count;
        assert!(
            first.start < first.end && first.end <= first_count,
            "slab {first:?} of a first axis of {first_count} cells"
        );
        let mut lo = vec![0; p.axes.len()];
        let mut hi: Vec<usize> = p
            .axes
            .iter()
            .map(|&k| self.scene.axes[k].count - 1)
            .collect();
        (lo[0], hi[0]) = (first.start, first.end - 1);
        self.pair_factor_within(pair, lo, hi, None, stats, progress)
    }

    /// Pair `pair`'s factor over `known`'s box (its ranges on the pair's axes), where it can
    /// still change the C-space: cells whose every C-space cell of the box `known` already
    /// marks colliding are left undecided (0), and the others are decided exactly. The OR of
    /// such factors, each computed against the OR of those before it (marked with
    /// [`Known::mark`]), is the box's C-space.
    pub fn pair_factor_unknown(
        &self,
        pair: usize,
        known: &Known,
        stats: &Stats,
        progress: &(dyn Fn(u64) + Sync),
    ) -> PairFactor {
        let axes = &self.scene.pairs[pair].axes;
        let lo: Vec<usize> = axes.iter().map(|&k| known.origin[k]).collect();
        let hi: Vec<usize> = axes
            .iter()
            .map(|&k| known.origin[k] + known.grid.counts[k] - 1)
            .collect();
        self.pair_factor_within(pair, lo, hi, Some(known), stats, progress)
    }

    /// Pair `pair`'s factor over the box `lo..=hi` (indices per pair axis), C order over
    /// the box.
    fn pair_factor_within(
        &self,
        pair: usize,
        lo: Vec<usize>,
        hi: Vec<usize>,
        known: Option<&Known>,
        stats: &Stats,
        progress: &(dyn Fn(u64) + Sync),
    ) -> PairFactor {
        let p = &self.scene.pairs[pair];
        let counts: Vec<usize> = p.axes.iter().map(|&k| self.scene.axes[k].count).collect();
        assert!(
            lo.iter()
                .zip(&hi)
                .zip(&counts)
                .all(|((l, h), n)| l <= h && h < n),
            "box {lo:?}..={hi:?} of a factor of {counts:?} cells"
        );
        let shape: Vec<usize> = lo.iter().zip(&hi).map(|(l, h)| h - l + 1).collect();
        let grid = GridShape::open(&shape);
        let out: Vec<AtomicU8> = (0..grid.cells()).map(|_| AtomicU8::new(0)).collect();
        let job = Job {
            engine: self,
            pair,
            grid,
            origin: lo.clone(),
            out: &out,
            stats,
            progress,
            known,
        };
        job.solve(&lo, &hi, f64::INFINITY, None);
        PairFactor {
            pair,
            axes: p.axes.clone(),
            shape,
            cells: out.into_iter().map(AtomicU8::into_inner).collect(),
        }
    }

    /// Every pair's factor, pairs one after another (each split across threads).
    pub fn factors(&self, stats: &Stats, progress: &(dyn Fn(u64) + Sync)) -> Vec<PairFactor> {
        (0..self.scene.pairs.len())
            .map(|p| self.pair_factor(p, stats, progress))
            .collect()
    }

    /// Cells over all factors: the work [`FastEngine::factors`] reports progress against.
    pub fn factor_cells(&self) -> u64 {
        self.scene
            .pairs
            .iter()
            .map(|p| {
                p.axes
                    .iter()
                    .map(|&k| self.scene.axes[k].count as u64)
                    .product::<u64>()
            })
            .sum()
    }

    /// The scene the engine was built for.
    pub fn scene(&self) -> &Arc<Scene> {
        &self.scene
    }

    /// How far (m) the bodies of pair `pair` may come closer per unit (radian or metre) of
    /// each of the pair's axes ([`Pair::axes`]): the displacement bound the certificates use.
    pub fn pair_gains(&self, pair: usize) -> &[f64] {
        &self.gains[pair]
    }

    /// The exact distance (m) between the bodies of pair `pair` at `config` (task units):
    /// between point clouds or surfaces; 0 when, with `solid`, one body is inside the other.
    pub fn pair_distance(&self, pair: usize, config: &[f64], q: &mut Vec<f64>) -> f64 {
        let p = &self.scene.pairs[pair];
        self.scene.joint_values(config, q);
        let tree = &self.scene.tree;
        let (pose_a, pose_b) = (tree.pose_along(&p.path_a, q), tree.pose_along(&p.path_b, q));
        let distance = self.trees[p.a].min_distance(&self.trees[p.b], &(pose_b.inverse() * pose_a));
        if self.inside(p, &pose_a, &pose_b) {
            0.0
        } else {
            distance
        }
    }

    /// The exact decision for one pair at `config` (task units), as the reference makes it.
    pub fn pair_collides(&self, pair: usize, config: &[f64], q: &mut Vec<f64>) -> bool {
        self.scene.joint_values(config, q);
        self.pair_collides_at(pair, q)
    }

    /// The exact decision for one pair at the joint values `q` (internal units, every
    /// joint, mimics applied).
    pub fn pair_collides_at(&self, pair: usize, q: &[f64]) -> bool {
        self.pair_collides_after(pair, q, &mut None)
    }

    /// [`FastEngine::pair_collides_at`], trying first the pair of items `witness` found
    /// within delta at a neighbouring cell, and leaving it holding this cell's
    /// ([`SphereTree::any_within_after`]): the same answer, sooner.
    fn pair_collides_after(
        &self,
        pair: usize,
        q: &[f64],
        witness: &mut Option<(u32, u32)>,
    ) -> bool {
        let p = &self.scene.pairs[pair];
        let tree = &self.scene.tree;
        let (pose_a, pose_b) = (tree.pose_along(&p.path_a, q), tree.pose_along(&p.path_b, q));
        self.trees[p.a].any_within_after(
            &pose_a,
            &self.trees[p.b],
            &pose_b,
            self.scene.safe_distance + self.margins[pair],
            SLACK,
            witness,
        ) || self.inside(p, &pose_a, &pose_b)
    }
}

/// Cell by cell, as every engine: each pair decided exactly (its factors and certified
/// boxes are [`FastEngine::pair_factor`]'s, for whole grids).
impl<P: Primitive> super::CollisionEngine for FastEngine<P> {
    type Scratch = Vec<f64>;

    fn scratch(&self) -> Vec<f64> {
        Vec::new()
    }

    fn collides(&self, config: &[f64], q: &mut Vec<f64>) -> bool {
        self.scene.joint_values(config, q);
        (0..self.scene.pairs.len()).any(|pair| self.pair_collides_at(pair, q))
    }

    fn name(&self) -> &'static str {
        "fast"
    }
}

impl<P: Primitive> FastEngine<P> {
    /// How far (m) the bodies of pair `pair` may come closer over a box of joint values
    /// around the centre its paths are `placed` at ([`joint_frames`]), per pair axis, the
    /// box reaching `half[k]` (internal units) either side on pair axis `k`.
    ///
    /// A rotation by at most `h` about an axis moves a point at most `r h`, `r` its largest
    /// distance from the axis over the box. That distance is bounded at the box's centre
    /// from the body's sphere, placed, plus how far the joints below can carry the body
    /// within the box (joints above move axis and body together). Walking each path from the
    /// body up gives every joint's bound from those below: far tighter on an arm than one
    /// radius for the whole chain.
    fn box_reach(&self, pair: usize, placed: &Placed, half: &[f64], reach: &mut [f64]) {
        let scene = &self.scene;
        let p = &scene.pairs[pair];
        reach.iter_mut().for_each(|r| *r = 0.0);
        for (side, (path, body)) in [(&p.path_a, p.a), (&p.path_b, p.b)].into_iter().enumerate() {
            let drivers = &self.drivers[pair][side];
            let (frames, pose) = &placed[side];
            let (centre, radius) = self.spheres[body];
            let centre = pose.transform_point3(centre);
            // How far the joints below the current one carry the body over the box.
            let mut carried = 0.0;
            for i in (0..path.len()).rev() {
                let Some((slot, multiplier)) = drivers[i] else {
                    continue;
                };
                let joint = &scene.tree.joints[path[i]];
                let turn = half[slot] * multiplier;
                let moved = if joint.kind.is_rotation() {
                    let frame = &frames[i];
                    let axis = frame.transform_vector3(joint.axis).normalize();
                    let from_axis = (centre - frame.translation).cross(axis).length();
                    turn * (from_axis + radius + carried) * (1.0 + 1e-12)
                } else {
                    turn
                };
                reach[slot] += moved;
                carried += moved;
            }
        }
    }
}

impl<P: Primitive> FastEngine<P> {
    /// Whether the bodies of pair `pair` stay farther apart than `delta` over the box of
    /// joint values reaching `half` either side of the centre they are `placed` at ([`Across`]; as
    /// [`FastEngine::box_reach`] takes them), proven across one plane, on whose normal the
    /// bodies' projections are `gap` apart at the centre ([`SphereTree::plane_gap`]). The
    /// normal (in the pair's frame) is `normal` where given, a larger box's around this one
    /// (the bodies move little between their centres, and GJK costs more than the rest of the
    /// certificate), else GJK's between the bodies' outlines; it is left in `normal` for
    /// the smaller boxes.
    ///
    /// [`FastEngine::box_reach`] bounds how far a point moves in any direction; across a
    /// plane only the motion along its normal `n` counts. Take the box's joints one at a
    /// time, each path from the body up: each joint then turns about its axis as placed at
    /// the centre (the joints above it have not moved yet), carrying points that the joints
    /// below have moved by at most `carried`. Turning by `a <= t` about a unit axis `w`
    /// through `o` moves a point `p` along `n` by `sin a (p - o).(n x w) + (1 - cos a)
    /// (w x (w x (p - o))).n`: at most `t (s + carried |n x w|) + t^2 / 2 r`, with `s` the
    /// largest `|(x - o).(n x w)|` over the body at the centre (from its top boxes) and `r` the
    /// bound on the distance from the axis that `box_reach` uses. A link reaching towards
    /// the other body, turning about an axis across the plane, moves along `n` by its
    /// width, not by its length. A slide by `t` along `w` moves points by `t |w.n|`.
    fn apart_across_plane(
        &self,
        pair: usize,
        placed: &Placed,
        half: &[f64],
        delta: f64,
        normal: &mut Option<DVec3>,
    ) -> Across {
        let scene = &self.scene;
        let p = &scene.pairs[pair];
        let (pose_a, pose_b) = (placed[0].1, placed[1].1);
        let (tree_a, tree_b) = (&self.trees[p.a], &self.trees[p.b]);
        let enough = delta + 2.0 * SLACK;
        let along = normal.map(|n| pose_b.matrix3.transpose() * n);
        let Some((gap, towards_a)) = tree_a.plane_gap(
            tree_b,
            &(pose_b.inverse() * pose_a),
            EXTENT_TOLERANCE,
            along,
        ) else {
            return Across::Fails;
        };
        let normal = *normal.insert(pose_b.transform_vector3(towards_a));
        if gap <= enough {
            return Across::Fails;
        }
        let mut motion = 0.0;
        for (side, (path, body)) in [(&p.path_a, p.a), (&p.path_b, p.b)].into_iter().enumerate() {
            let (frames, pose) = &placed[side];
            let tree = &self.trees[body];
            // At least `max |(x - o).u|` over the body placed at the centre, from its extents
            // along `u` and `-u` in its own frame.
            let reach_along = |o: DVec3, u: DVec3| {
                let local = pose.matrix3.transpose() * u;
                let offset = (pose.translation - o).dot(u);
                (tree.box_extent(local, BOX_LEVELS) + offset)
                    .max(tree.box_extent(-local, BOX_LEVELS) - offset)
            };
            let (centre, radius) = self.spheres[body];
            let centre = pose.transform_point3(centre);
            let mut carried = 0.0;
            for i in (0..path.len()).rev() {
                let Some((slot, multiplier)) = self.drivers[pair][side][i] else {
                    continue;
                };
                let joint = &scene.tree.joints[path[i]];
                let turn = half[slot] * multiplier;
                let frame = &frames[i];
                let axis = frame.transform_vector3(joint.axis).normalize();
                let (moved, along) = if joint.kind.is_rotation() {
                    let from_axis = (centre - frame.translation).cross(axis).length();
                    let r = from_axis + radius + carried;
                    let u = normal.cross(axis);
                    let s = reach_along(frame.translation, u);
                    (
                        turn * r,
                        turn * (s + carried * u.length()) + turn * turn / 2.0 * r,
                    )
                } else {
                    (turn, turn * axis.dot(normal).abs())
                };
                let moved = moved * (1.0 + 1e-12);
                motion += along.min(moved) * (1.0 + 1e-12);
                if gap - motion / HALVING_REACH <= enough {
                    return Across::Fails;
                }
                carried += moved;
            }
        }
        if gap - motion > enough {
            Across::Apart
        } else {
            Across::Close
        }
    }
}

/// What [`FastEngine::apart_across_plane`] proves of a box.
#[derive(Debug, Clone, Copy)]
enum Across {
    Apart,
    /// Not proven, but the bodies' motion along the normal came to less than
    /// [`HALVING_REACH`] times what the gap allows: smaller boxes may be proven across the
    /// same plane.
    Close,
    /// Not proven, and not worth halving.
    Fails,
}

/// Each joint's frame along a pair's paths and the body's pose at their end ([`joint_frames`]),
/// at a box's centre.
type Placed = [(Vec<DAffine3>, DAffine3); 2];

/// Each joint's frame along `path` (its axis through the frame's origin) and the body's
/// pose at its end, in the frame the path starts from, at the joint values `q`.
fn joint_frames(scene: &Scene, path: &[usize], q: &[f64]) -> (Vec<DAffine3>, DAffine3) {
    let mut frames = Vec::with_capacity(path.len());
    let mut pose = DAffine3::IDENTITY;
    for &j in path {
        let joint = &scene.tree.joints[j];
        frames.push(pose * joint.origin);
        pose *= joint.transform(q[j]);
    }
    (frames, pose)
}

/// For each prismatic joint, the largest |value| it takes on the grid (0 for others): values
/// are linear in one axis, so the grid's ends bound them.
fn prismatic_extremes(scene: &Scene) -> Vec<f64> {
    let ends = |first: bool| -> Vec<f64> {
        let config: Vec<f64> = scene
            .axes
            .iter()
            .map(|a| if first { a.start } else { a.value(a.count - 1) })
            .collect();
        let mut q = Vec::new();
        scene.joint_values(&config, &mut q);
        q
    };
    let (lo, hi) = (ends(true), ends(false));
    scene
        .tree
        .joints
        .iter()
        .enumerate()
        .map(|(j, joint)| match joint.kind {
            JointKind::Prismatic { .. } => lo[j].abs().max(hi[j].abs()),
            _ => 0.0,
        })
        .collect()
}

/// How far, per unit of each of the pair's axes, a point of `points` (placed along `path`)
/// can move. A rotation by `t` about a joint's axis moves a point `r` from the axis by at
/// most `r t`; `r` is bounded by the lengths of the links below the joint plus the body's
/// radius. Motions of the joints along the path add up.
fn motion_gains(
    scene: &Scene,
    pair: &Pair,
    path: &[usize],
    radius: f64,
    prismatic: &[f64],
) -> Vec<f64> {
    let tree = &scene.tree;
    let mut gains = vec![0.0; pair.axes.len()];
    for (i, &j) in path.iter().enumerate() {
        let (driver, multiplier) = drive(scene, j);
        let Some(axis) = scene.axis_joints.iter().position(|&a| a == driver) else {
            continue;
        };
        let slot = pair
            .axes
            .iter()
            .position(|&k| k == axis)
            .expect("the pair's axes hold every axis on its paths");
        gains[slot] += multiplier.abs()
            * if tree.joints[j].kind.is_rotation() {
                let below: f64 = path[i + 1..]
                    .iter()
                    .map(|&l| tree.joints[l].origin.translation.length() + prismatic[l])
                    .sum();
                (below + radius) * (1.0 + 1e-12)
            } else {
                1.0
            };
    }
    gains
}

/// The joint whose value drives joint `j`, and the factor on it through mimic chains.
fn drive(scene: &Scene, mut j: usize) -> (usize, f64) {
    let mut factor = 1.0;
    while let Some(m) = scene.tree.joints[j].mimic {
        factor *= m.multiplier;
        j = m.leader;
    }
    (j, factor)
}

/// One pair's factor being filled.
struct Job<'e, P> {
    engine: &'e FastEngine<P>,
    pair: usize,
    /// The grid of the box being filled.
    grid: GridShape,
    /// The box's first cell, per pair axis.
    origin: Vec<usize>,
    out: &'e [AtomicU8],
    stats: &'e Stats,
    progress: &'e (dyn Fn(u64) + Sync),
    /// The C-space's cells known colliding so far, with occupancy alone wanted: a factor
    /// cell whose every cell of the C-space is among them is left undecided.
    known: Option<&'e Known<'e>>,
}

/// A box of the C-space's cells with the occupancy so far (1 = known colliding), when the
/// occupancy alone is wanted: the whole grid for one file, one chunk for a store's unit.
pub struct Known<'a> {
    /// One byte per cell of the box, C order.
    cells: &'a [AtomicU8],
    /// The box's first cell, per task axis.
    origin: Vec<usize>,
    /// The box's extents.
    grid: GridShape,
}

impl<'a> Known<'a> {
    /// The whole grid of `scene`, `cells` one byte per cell.
    pub fn whole(scene: &Scene, cells: &'a [AtomicU8]) -> Self {
        Known::of_box(cells, vec![0; scene.axes.len()], &scene.shape())
    }

    /// The box of `counts` cells per axis from `origin`, `cells` one byte per cell.
    pub fn of_box(cells: &'a [AtomicU8], origin: Vec<usize>, counts: &[usize]) -> Self {
        let grid = GridShape::open(counts);
        assert_eq!(origin.len(), counts.len(), "an origin per axis");
        assert_eq!(cells.len(), grid.cells(), "one byte per cell of the box");
        Known {
            cells,
            origin,
            grid,
        }
    }

    /// Marks every cell of the box where `factor` (over this box's ranges on its axes, as
    /// [`FastEngine::pair_factor_unknown`] gives it) collides, broadcast along the axes it
    /// does not depend on.
    pub fn mark(&self, factor: &PairFactor) {
        let grid = &self.grid;
        let own: Vec<usize> = factor.axes.iter().map(|&k| grid.counts[k]).collect();
        assert_eq!(factor.shape, own, "the factor covers the box's ranges");
        let factor_grid = GridShape::open(&factor.shape);
        let others: Vec<usize> = (0..grid.axes())
            .filter(|k| !factor.axes.contains(k))
            .collect();
        factor
            .cells
            .par_iter()
            .enumerate()
            .filter(|(_, &c)| c == 1)
            .for_each(|(flat, _)| {
                let mut index = vec![0; grid.axes()];
                for (&k, i) in factor.axes.iter().zip(factor_grid.unflat(flat)) {
                    index[k] = i;
                }
                loop {
                    self.cells[grid.flat(&index)].store(1, Ordering::Relaxed);
                    let Some(slot) = others.iter().rposition(|&k| index[k] + 1 < grid.counts[k])
                    else {
                        break;
                    };
                    index[others[slot]] += 1;
                    for &k in &others[slot + 1..] {
                        index[k] = 0;
                    }
                }
            });
    }
}

impl<P: Primitive> Job<'_, P> {
    fn scene(&self) -> &Scene {
        &self.engine.scene
    }

    /// A full configuration (task units) with the pair's axes at `values`; other axes stay at
    /// their start, which the pair's decision does not depend on.
    fn config(&self, values: impl Iterator<Item = f64>) -> Vec<f64> {
        let scene = self.scene();
        let mut config: Vec<f64> = scene.axes.iter().map(|a| a.start).collect();
        for (&k, v) in scene.pairs[self.pair].axes.iter().zip(values) {
            config[k] = v;
        }
        config
    }

    /// Decides every cell of the box `lo..=hi` (indices per pair axis). `hint` bounds the
    /// pair's distance at the box's centre from above (from the parent box's closest pair
    /// found, moved by at most the parent's bound along the split), or is infinite;
    /// `normal` is the plane a larger small box around this one was tried across.
    fn solve(&self, lo: &[usize], hi: &[usize], hint: f64, mut normal: Option<DVec3>) {
        let scene = self.scene();
        let pair = &scene.pairs[self.pair];
        let cells: usize = lo.iter().zip(hi).map(|(l, h)| h - l + 1).product();
        let mut q = Vec::new();
        let trees = (&self.engine.trees[pair.a], &self.engine.trees[pair.b]);
        let cores = trees.0.core_reach() + trees.1.core_reach();
        if self.known_colliding(lo, hi) {
            (self.progress)(cells as u64);
            return;
        }
        let small = cells <= SMALL_BOX_CELLS;
        if small && cells > 1 && cores == 0.0 && !P::PLANE_BOXES {
            self.cell_by_cell(lo, hi);
            return;
        }
        if cells == 1 {
            self.check_cell(lo, &mut q, &mut None);
            return;
        }
        let axes: Vec<_> = pair.axes.iter().map(|&k| &scene.axes[k]).collect();
        let centre = self.config(
            axes.iter()
                .zip(lo.iter().zip(hi))
                .map(|(a, (&l, &h))| (a.value(l) + a.value(h)) / 2.0),
        );
        let half: Vec<f64> = axes
            .iter()
            .zip(lo.iter().zip(hi))
            .map(|(a, (&l, &h))| a.to_internal((a.value(h) - a.value(l)) / 2.0))
            .collect();
        scene.joint_values(&centre, &mut q);
        let delta = scene.safe_distance + self.engine.margins[self.pair];
        let mut reach = vec![0.0; half.len()];
        let placed = [&pair.path_a, &pair.path_b].map(|path| joint_frames(scene, path, &q));
        self.engine.box_reach(self.pair, &placed, &half, &mut reach);
        let (pose_a, pose_b) = (placed[0].1, placed[1].1);
        let bound: f64 = reach.iter().sum();
        if small && P::PLANE_BOXES {
            // Projections on a line are never farther apart than the bodies, and the plane
            // allows each joint at least about `h^2 / 2 r` of motion: a box whose centre may
            // be closer than that beyond delta is not worth the plane's GJK.
            let bent: f64 = reach.iter().zip(&half).map(|(r, h)| r * h / 2.0).sum();
            let inherited = normal.is_some();
            let across = if hint - delta > bent {
                self.engine
                    .apart_across_plane(self.pair, &placed, &half, delta, &mut normal)
            } else {
                Across::Fails
            };
            match across {
                Across::Apart => {
                    self.stats.plane_boxes.fetch_add(1, Ordering::Relaxed);
                    if inherited {
                        self.stats
                            .inherited_plane_boxes
                            .fetch_add(1, Ordering::Relaxed);
                    }
                    self.certify(lo, hi, cells, None);
                    return;
                }
                // The halves reuse this box's normal: finding each its own by GJK cut 15%
                // more exact checks on scene (a) of bench/surface_vs_coal.py but took up to
                // 20% longer.
                Across::Close if cores == 0.0 => {
                    self.halve(lo, hi, cells, &reach, hint, normal);
                    return;
                }
                Across::Close | Across::Fails if cores == 0.0 => {
                    self.cell_by_cell(lo, hi);
                    return;
                }
                Across::Close | Across::Fails => {}
            }
        }
        let (lower, upper) = (delta - bound - 2.0 * SLACK, delta + bound + 2.0 * SLACK);
        let a_to_b = pose_b.inverse() * pose_a;
        // Distances are never negative, so when the bound exceeds delta they prove no box
        // colliding. Solid primitives sunk into each other (or into a surface) deeper than
        // the bound beyond delta do, through their cores' gap: on two arms of primitives at
        // 2.5-5 degree steps, 10% fewer exact checks and 10% less time, small boxes included
        // (they cost one core test each before going cell by cell).
        let cores_collide = || {
            let sunk = lower <= 0.0 && trees.0.cores_within(trees.1, &a_to_b, lower);
            if sunk {
                self.stats.sunk_boxes.fetch_add(1, Ordering::Relaxed);
            }
            sunk
        };
        if cells <= SMALL_BOX_CELLS {
            if cores_collide() {
                self.certify(lo, hi, cells, Some(1));
            } else {
                self.cell_by_cell(lo, hi);
            }
            return;
        }
        // A pair known within `upper` rules Apart out. Then when `lower` is negative nothing
        // is left to test (Within needs a distance below it), and otherwise only Within is:
        // a search at the tight threshold `lower`, far cheaper than one at `upper`.
        let verdict = if hint > upper {
            trees.0.proximity(trees.1, &a_to_b, lower, upper)
        } else if lower <= 0.0 {
            Proximity::Between(hint)
        } else {
            match trees.0.proximity(trees.1, &a_to_b, lower, lower) {
                Proximity::Within => Proximity::Within,
                Proximity::Between(w) => Proximity::Between(w.min(hint)),
                Proximity::Apart => Proximity::Between(hint),
            }
        };
        let verdict = match verdict {
            Proximity::Between(_) if cores_collide() => Proximity::Within,
            verdict => verdict,
        };
        match verdict {
            // The surfaces stay apart over the whole box, so whether one body is inside the
            // other cannot change within it: the centre tells.
            Proximity::Apart if self.engine.inside(pair, &pose_a, &pose_b) => {
                self.certify(lo, hi, cells, Some(1))
            }
            Proximity::Apart => self.certify(lo, hi, cells, None),
            Proximity::Within => self.certify(lo, hi, cells, Some(1)),
            Proximity::Between(witness) => {
                self.halve(lo, hi, cells, &reach, witness.min(hint), None)
            }
        }
    }

    /// Solves the two halves of the box `lo..=hi`, split across the axis that contributes
    /// most to the bound, `hint` bounding the pair's distance at its centre from above and
    /// `normal` the plane it was tried across, if any.
    fn halve(
        &self,
        lo: &[usize],
        hi: &[usize],
        cells: usize,
        reach: &[f64],
        hint: f64,
        normal: Option<DVec3>,
    ) {
        let split = (0..lo.len())
            .filter(|&k| hi[k] > lo[k])
            .max_by(|&x, &y| reach[x].total_cmp(&reach[y]).then(y.cmp(&x)))
            .expect("a box of several cells has a long axis");
        let mid = (lo[split] + hi[split]) / 2;
        let (mut left_hi, mut right_lo) = (hi.to_vec(), lo.to_vec());
        left_hi[split] = mid;
        right_lo[split] = mid + 1;
        // Each half's centre lies within half this box's width along `split` of this
        // centre, so the pair's distance there exceeds this one by at most that reach.
        let hint = hint + reach[split] + 2.0 * SLACK;
        if cells >= PARALLEL_CELLS {
            rayon::join(
                || self.solve(lo, &left_hi, hint, normal),
                || self.solve(&right_lo, hi, hint, normal),
            );
        } else {
            self.solve(lo, &left_hi, hint, normal);
            self.solve(&right_lo, hi, hint, normal);
        }
    }

    /// Decides every cell of the box `lo..=hi` on its own, each trying first the pair of
    /// items that put the previous one within delta.
    fn cell_by_cell(&self, lo: &[usize], hi: &[usize]) {
        let (mut q, mut witness) = (Vec::new(), None);
        let mut index = lo.to_vec();
        loop {
            self.check_cell(&index, &mut q, &mut witness);
            let Some(k) = (0..index.len()).rev().find(|&k| index[k] < hi[k]) else {
                break;
            };
            index[k] += 1;
            index[k + 1..].copy_from_slice(&lo[k + 1..]);
        }
    }

    /// The exact check of one cell.
    fn check_cell(&self, index: &[usize], q: &mut Vec<f64>, witness: &mut Option<(u32, u32)>) {
        if self.known_colliding(index, index) {
            (self.progress)(1);
            return;
        }
        let scene = self.scene();
        let pair = &scene.pairs[self.pair];
        let config = self.config(
            pair.axes
                .iter()
                .zip(index)
                .map(|(&k, &i)| scene.axes[k].value(i)),
        );
        scene.joint_values(&config, q);
        if self.engine.pair_collides_after(self.pair, q, witness) {
            self.out[self.flat(index)].store(1, Ordering::Relaxed);
        }
        self.stats.exact_checks.fetch_add(1, Ordering::Relaxed);
        (self.progress)(1);
    }

    /// Whether every C-space cell of the factor's box `lo..=hi` is known colliding.
    fn known_colliding(&self, lo: &[usize], hi: &[usize]) -> bool {
        let Some(known) = self.known else {
            return false;
        };
        let mut from = vec![0; known.grid.axes()];
        let mut to: Vec<usize> = known.grid.counts.iter().map(|n| n - 1).collect();
        for (slot, &k) in self.scene().pairs[self.pair].axes.iter().enumerate() {
            (from[k], to[k]) = (lo[slot] - known.origin[k], hi[slot] - known.origin[k]);
        }
        let mut index = from.clone();
        loop {
            if known.cells[known.grid.flat(&index)].load(Ordering::Relaxed) == 0 {
                return false;
            }
            let Some(k) = (0..index.len()).rev().find(|&k| index[k] < to[k]) else {
                return true;
            };
            index[k] += 1;
            index[k + 1..].copy_from_slice(&from[k + 1..]);
        }
    }

    fn flat(&self, index: &[usize]) -> usize {
        index
            .iter()
            .zip(&self.origin)
            .zip(&self.grid.counts)
            .fold(0, |flat, ((&i, &o), &n)| flat * n + (i - o))
    }

    /// Records a box decided whole; `value` is written to every cell (zeros are already there).
    fn certify(&self, lo: &[usize], hi: &[usize], cells: usize, value: Option<u8>) {
        if let Some(v) = value {
            let mut index = lo.to_vec();
            loop {
                self.out[self.flat(&index)].store(v, Ordering::Relaxed);
                let Some(k) = (0..index.len()).rev().find(|&k| index[k] < hi[k]) else {
                    break;
                };
                index[k] += 1;
                index[k + 1..].copy_from_slice(&lo[k + 1..]);
            }
        }
        self.stats.certified_boxes.fetch_add(1, Ordering::Relaxed);
        (self.progress)(cells as u64);
    }
}
