//! Certified motions: the continuous planners' [`MotionSpace`] for a scene.
//!
//! A straight motion from `a` to `b` moves each point of a pair's bodies, relative to each
//! other, by at most `rate * dt` over a fraction `dt` of the motion, where `rate` sums the
//! fast engine's displacement gains times each axis's move. So if the pair's exact distance
//! at `t` exceeds delta by `spare`, the motion is free for the pair on `[t, t + spare/rate]`;
//! the check advances by that much and measures again (conservative advancement) until it
//! passes the end. The certificate covers every configuration of the motion, not samples.

use crate::collision::FastEngine;
use crate::geometry::Primitive;
use crate::plan::{MotionSpace, Range};
use crate::scene::{GridAxis, Scene};
use glam::DVec3;
use rayon::prelude::*;
use std::sync::atomic::{AtomicU64, Ordering};

/// Kept on top of delta (m), as in the fast engine's certificates: far above rounding.
const SLACK: f64 = 1e-9;

/// A motion whose clearance above delta falls to this (m) is refused rather than advanced
/// in ever smaller steps: near a graze the advancement's steps shrink with the clearance.
pub const MOTION_FLOOR: f64 = 1e-4;

/// The continuous ranges of grid axes: the grid's, since the displacement gains bound
/// prismatic joints by the grid's ends. A circular axis spans its full period.
pub fn axis_ranges(axes: &[GridAxis]) -> Vec<Range> {
    axes.iter()
        .map(|a| Range {
            lo: a.start,
            hi: a.start + a.period().unwrap_or(a.value(a.count - 1) - a.start),
            wraps: a.wraps,
        })
        .collect()
}

/// Free configurations and certified motions of a scene, by the point-cloud method
/// (`P = DVec3`) or the surface method (`P = Piece`).
pub struct Certifier<'s, P> {
    engine: FastEngine<'s, P>,
    ranges: Vec<Range>,
    distance_queries: AtomicU64,
}

impl<'s> Certifier<'s, DVec3> {
    /// The point-cloud method: free when no two points of a pair are within delta.
    pub fn point_cloud(scene: &'s Scene) -> Self {
        Self::new(FastEngine::new(scene))
    }
}

impl<'s> Certifier<'s, crate::geometry::Piece> {
    /// The surface method: free when every pair's surfaces are farther apart than delta
    /// (and, with `solid`, no body is inside another).
    pub fn surface(scene: &'s Scene, solid: bool) -> Self {
        Self::new(FastEngine::surface(scene, solid))
    }
}

impl<'s, P: Primitive> Certifier<'s, P> {
    fn new(engine: FastEngine<'s, P>) -> Self {
        let ranges = axis_ranges(&engine.scene().axes);
        Certifier {
            engine,
            ranges,
            distance_queries: AtomicU64::new(0),
        }
    }

    /// Exact pair distances measured so far, over all checks.
    pub fn distance_queries(&self) -> u64 {
        self.distance_queries.load(Ordering::Relaxed)
    }

    /// Whether pair `pair` keeps delta over the whole motion `a + moves * t`, `t` in 0..=1.
    fn pair_motion_free(&self, pair: usize, a: &[f64], moves: &[f64]) -> bool {
        let scene = self.engine.scene();
        let p = &scene.pairs[pair];
        let rate: f64 = p
            .axes
            .iter()
            .zip(self.engine.pair_gains(pair))
            .map(|(&k, g)| g * scene.axes[k].to_internal(moves[k]).abs())
            .sum();
        let mut q = Vec::new();
        let mut t: f64 = 0.0;
        loop {
            let config: Vec<f64> = a.iter().zip(moves).map(|(x, m)| x + m * t).collect();
            let distance = self.engine.pair_distance(pair, &config, &mut q);
            self.distance_queries.fetch_add(1, Ordering::Relaxed);
            let spare = distance - scene.safe_distance - SLACK;
            if spare <= MOTION_FLOOR {
                return false;
            }
            if rate == 0.0 {
                return true;
            }
            t += spare / rate;
            if t >= 1.0 {
                return true;
            }
        }
    }
}

impl<P: Primitive> MotionSpace for Certifier<'_, P> {
    fn ranges(&self) -> &[Range] {
        &self.ranges
    }

    fn valid(&self, config: &[f64]) -> bool {
        let mut q = Vec::new();
        (0..self.engine.scene().pairs.len()).all(|p| !self.engine.pair_collides(p, config, &mut q))
    }

    fn motion_valid(&self, a: &[f64], b: &[f64]) -> bool {
        let moves: Vec<f64> = self
            .ranges
            .iter()
            .zip(a.iter().zip(b))
            .map(|(r, (x, y))| r.delta(*x, *y))
            .collect();
        (0..self.engine.scene().pairs.len())
            .into_par_iter()
            .all(|p| self.pair_motion_free(p, a, &moves))
    }
}
