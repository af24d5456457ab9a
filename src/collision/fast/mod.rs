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

mod bounds;
mod job;
mod plane;

use super::surface::{body_pieces, Solids};
use super::SLACK;
use crate::geometry::{Piece, Primitive, SphereTree};
use crate::grid::GridShape;
use crate::kinematics::JointKind;
use crate::scene::{Pair, Scene};
use bounds::{drive, motion_gains, prismatic_extremes};
use glam::DAffine3;
use glam::DVec3;
use job::Job;
pub use job::Known;
use rayon::prelude::*;
use std::sync::atomic::{AtomicU64, AtomicU8, Ordering};
use std::sync::Arc;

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

/// The work a computation took, as files record it: what a resumed or sharded run adds up so
/// that it reports the same counts as one uninterrupted run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Work {
    /// Cells decided by the exact check.
    pub exact_checks: u64,
    /// Boxes decided whole by a certificate.
    pub certified_boxes: u64,
}

impl std::ops::Sub for Work {
    type Output = Work;
    fn sub(self, earlier: Work) -> Work {
        Work {
            exact_checks: self.exact_checks - earlier.exact_checks,
            certified_boxes: self.certified_boxes - earlier.certified_boxes,
        }
    }
}

impl std::ops::AddAssign for Work {
    fn add_assign(&mut self, more: Work) {
        self.exact_checks += more.exact_checks;
        self.certified_boxes += more.certified_boxes;
    }
}

impl Stats {
    /// The work counted so far.
    pub fn work(&self) -> Work {
        Work {
            exact_checks: self.exact_checks.load(Ordering::Relaxed),
            certified_boxes: self.certified_boxes.load(Ordering::Relaxed),
        }
    }

    /// Counts `work` done elsewhere (a resumed piece) as done here.
    pub fn add(&self, work: Work) {
        self.exact_checks
            .fetch_add(work.exact_checks, Ordering::Relaxed);
        self.certified_boxes
            .fetch_add(work.certified_boxes, Ordering::Relaxed);
    }
}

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
        let clouds = scene.bodies().iter().map(|b| b.points.clone()).collect();
        Self::build(scene, clouds, None)
    }
}

impl FastEngine<Piece> {
    /// The surface method: trees over the bodies' pieces (mesh triangles, whole
    /// primitives); `solid` counts a shape inside another body's closed mesh as a collision.
    pub fn surface(scene: Arc<Scene>, solid: bool) -> Self {
        let pieces: Vec<Vec<Piece>> = scene.bodies().iter().map(body_pieces).collect();
        let solids = solid.then(|| Solids::new(scene.bodies()));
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
            .pairs()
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
        let margins = vec![0.0; scene.pairs().len()];
        let spheres = trees
            .iter()
            .map(|t| t.bounding_sphere().unwrap_or((DVec3::ZERO, 0.0)))
            .collect();
        let drivers = scene
            .pairs()
            .iter()
            .map(|pair| {
                [&pair.path_a, &pair.path_b].map(|path| {
                    path.iter()
                        .map(|&j| {
                            let (driver, multiplier) = drive(&scene, j);
                            let axis = scene.axis_joints().iter().position(|&a| a == driver)?;
                            let slot = pair.axes.iter().position(|&k| k == axis)?;
                            (scene.tree().joints[j].kind != JointKind::Fixed)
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
            .pairs()
            .iter()
            .zip(&self.gains)
            .map(|(p, gains)| {
                p.axes
                    .iter()
                    .zip(gains)
                    .map(|(&k, g)| {
                        let a = &scene.axes()[k];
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
        let first = self.scene.axes()[self.scene.pairs()[pair].axes[0]].count;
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
        let p = &self.scene.pairs()[pair];
        let first_count = self.scene.axes()[p.axes[0]].count;
        assert!(
            first.start < first.end && first.end <= first_count,
            "slab {first:?} of a first axis of {first_count} cells"
        );
        let mut lo = vec![0; p.axes.len()];
        let mut hi: Vec<usize> = p
            .axes
            .iter()
            .map(|&k| self.scene.axes()[k].count - 1)
            .collect();
        (lo[0], hi[0]) = (first.start, first.end - 1);
        self.pair_factor_within(pair, lo, hi, None, stats, progress)
    }

    /// Pair `pair`'s factor over `known`'s box (its ranges on the pair's axes), where it can
    /// still change the C-space: cells whose every C-space cell of the box `known` already
    /// marks colliding are left undecided (0), and the others are decided exactly. The OR of
    /// such factors, each computed against the OR of those before it (marked with
    /// [`Known::mark`]), is the box's C-space.
    pub(crate) fn pair_factor_unknown(
        &self,
        pair: usize,
        known: &Known,
        stats: &Stats,
        progress: &(dyn Fn(u64) + Sync),
    ) -> PairFactor {
        let axes = &self.scene.pairs()[pair].axes;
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
        let p = &self.scene.pairs()[pair];
        let counts: Vec<usize> = p.axes.iter().map(|&k| self.scene.axes()[k].count).collect();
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
        (0..self.scene.pairs().len())
            .map(|p| self.pair_factor(p, stats, progress))
            .collect()
    }

    /// Cells over all factors: the work [`FastEngine::factors`] reports progress against.
    pub fn factor_cells(&self) -> u64 {
        self.scene
            .pairs()
            .iter()
            .map(|p| {
                p.axes
                    .iter()
                    .map(|&k| self.scene.axes()[k].count as u64)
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
        self.pair_distance_capped(pair, config, q, f64::INFINITY)
    }

    /// [`FastEngine::pair_distance`] where only distances below `cap` matter: the distance
    /// when below `cap`, else `cap` ([`SphereTree::min_distance_capped`]).
    pub fn pair_distance_capped(
        &self,
        pair: usize,
        config: &[f64],
        q: &mut Vec<f64>,
        cap: f64,
    ) -> f64 {
        self.pair_distance_by(pair, config, q, |a, b, pose| {
            a.min_distance_capped(b, pose, cap)
        })
    }

    /// [`FastEngine::pair_distance`] searched to the end ([`SphereTree::min_distance_exact`]):
    /// what a query reports.
    pub fn pair_distance_exact(&self, pair: usize, config: &[f64], q: &mut Vec<f64>) -> f64 {
        self.pair_distance_by(pair, config, q, |a, b, pose| a.min_distance_exact(b, pose))
    }

    fn pair_distance_by(
        &self,
        pair: usize,
        config: &[f64],
        q: &mut Vec<f64>,
        measure: impl Fn(&SphereTree<P>, &SphereTree<P>, &DAffine3) -> f64,
    ) -> f64 {
        let p = &self.scene.pairs()[pair];
        self.scene.joint_values(config, q);
        let tree = self.scene.tree();
        let (pose_a, pose_b) = (tree.pose_along(&p.path_a, q), tree.pose_along(&p.path_b, q));
        let distance = measure(
            &self.trees[p.a],
            &self.trees[p.b],
            &(pose_b.inverse() * pose_a),
        );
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
        let p = &self.scene.pairs()[pair];
        let tree = self.scene.tree();
        let (pose_a, pose_b) = (tree.pose_along(&p.path_a, q), tree.pose_along(&p.path_b, q));
        self.trees[p.a].any_within_after(
            &pose_a,
            &self.trees[p.b],
            &pose_b,
            self.scene.safe_distance() + self.margins[pair],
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
        (0..self.scene.pairs().len()).any(|pair| self.pair_collides_at(pair, q))
    }

    fn name(&self) -> &'static str {
        "fast"
    }
}
