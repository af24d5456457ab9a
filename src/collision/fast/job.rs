//! One pair's factor being filled: boxes of cells split and decided, certified whole where
//! the displacement bounds allow, cell by cell where they are small; and [`Known`], the
//! occupancy so far when the occupancy alone is wanted.

use super::bounds::joint_frames;
use super::plane::Across;
use super::{FastEngine, PairFactor, Stats, PARALLEL_CELLS, SMALL_BOX_CELLS};
use crate::collision::SLACK;
use crate::geometry::{Primitive, Proximity};
use crate::grid::GridShape;
use crate::scene::Scene;
use glam::DVec3;
use rayon::prelude::*;
use std::sync::atomic::{AtomicU8, Ordering};

/// One pair's factor being filled.
pub(super) struct Job<'e, P> {
    pub(super) engine: &'e FastEngine<P>,
    pub(super) pair: usize,
    /// The grid of the box being filled.
    pub(super) grid: GridShape,
    /// The box's first cell, per pair axis.
    pub(super) origin: Vec<usize>,
    pub(super) out: &'e [AtomicU8],
    pub(super) stats: &'e Stats,
    pub(super) progress: &'e (dyn Fn(u64) + Sync),
    /// The C-space's cells known colliding so far, with occupancy alone wanted: a factor
    /// cell whose every cell of the C-space is among them is left undecided.
    pub(super) known: Option<&'e Known<'e>>,
}

/// A box of the C-space's cells with the occupancy so far (1 = known colliding), when the
/// occupancy alone is wanted: the whole grid for one file, one chunk for a store's unit.
pub struct Known<'a> {
    /// One byte per cell of the box, C order.
    cells: &'a [AtomicU8],
    /// The box's first cell, per task axis.
    pub(super) origin: Vec<usize>,
    /// The box's extents.
    pub(super) grid: GridShape,
}

impl<'a> Known<'a> {
    /// The whole grid of `scene`, `cells` one byte per cell.
    pub fn whole(scene: &Scene, cells: &'a [AtomicU8]) -> Self {
        Known::of_box(cells, vec![0; scene.axes().len()], &scene.shape())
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
        let mut config: Vec<f64> = scene.axes().iter().map(|a| a.start).collect();
        for (&k, v) in scene.pairs()[self.pair].axes.iter().zip(values) {
            config[k] = v;
        }
        config
    }

    /// Decides every cell of the box `lo..=hi` (indices per pair axis). `hint` bounds the
    /// pair's distance at the box's centre from above (from the parent box's closest pair
    /// found, moved by at most the parent's bound along the split), or is infinite;
    /// `normal` is the plane a larger small box around this one was tried across.
    ///
    /// Long because it is one case analysis over shared bounds (a small box cell by cell,
    /// certified apart, certified colliding, proven across a plane, split), each case short.
    pub(super) fn solve(&self, lo: &[usize], hi: &[usize], hint: f64, mut normal: Option<DVec3>) {
        let scene = self.scene();
        let pair = &scene.pairs()[self.pair];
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
        let axes: Vec<_> = pair.axes.iter().map(|&k| &scene.axes()[k]).collect();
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
        let delta = scene.safe_distance() + self.engine.margins[self.pair];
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
        let pair = &scene.pairs()[self.pair];
        let config = self.config(
            pair.axes
                .iter()
                .zip(index)
                .map(|(&k, &i)| scene.axes()[k].value(i)),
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
        for (slot, &k) in self.scene().pairs()[self.pair].axes.iter().enumerate() {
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
