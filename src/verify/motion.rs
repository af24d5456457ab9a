//! Certified motions: the continuous planners' [`MotionSpace`] for a scene, over its
//! [`Oracle`]. A configuration is valid when no pair is within delta; a straight motion is
//! valid when the oracle certifies every configuration on it for every pair
//! ([`Oracle::pair_motion_free`]).

use crate::collision::Method;
use crate::collision::Oracle;
use crate::plan::{MotionSpace, Range};
use crate::scene::{GridAxis, Scene};
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;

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

/// The spacing (radians or metres of the largest move) of the configurations along a motion
/// tested for a collision before every pair is advanced over it.
const PROBE_SPACING: f64 = 0.05;

/// `count` fractions of a motion's way in bisection order: 1/2, 1/4, 3/4, 1/8, ...
fn bisection(count: usize) -> impl Iterator<Item = f64> {
    (1..)
        .flat_map(|level: i32| {
            let parts = 2f64.powi(level);
            (0..1usize << (level - 1)).map(move |k| (2 * k + 1) as f64 / parts)
        })
        .take(count)
}

/// Free configurations and certified motions of a scene by one method.
///
/// A motion is refused as soon as something proves it blocked, which is most of what a
/// shortcutting pass asks: first the pair that blocked the last refused motion is
/// advanced along it (refused motions near each other are mostly blocked by the same
/// pair), then configurations along it are tested for a collision (`PROBE_SPACING`
/// apart), and only then is every pair advanced over the whole motion. Each refusal is a
/// collision found on the motion or a refused advancement, so the answers are those of
/// advancing every pair; only their cost changes.
pub struct Certifier {
    oracle: Arc<Oracle>,
    ranges: Vec<Range>,
    stop: Option<Arc<AtomicBool>>,
    /// The pair that blocked the last refused motion (`usize::MAX`: none yet).
    last_blocker: AtomicUsize,
}

impl Certifier {
    /// Builds the scene's oracle for `method`.
    pub fn new(scene: Arc<Scene>, method: Method) -> Self {
        Self::from_oracle(Arc::new(Oracle::new(scene, method)))
    }

    /// Answers over an oracle already built (and perhaps shared: building one samples the
    /// trees).
    pub fn from_oracle(oracle: Arc<Oracle>) -> Self {
        let ranges = axis_ranges(oracle.scene().axes());
        Certifier {
            oracle,
            ranges,
            stop: None,
            last_blocker: AtomicUsize::new(usize::MAX),
        }
    }

    /// Stops answering "free" once `stop` is set: every configuration and motion is then
    /// called blocked, so a planner asked to stop runs out of samples at once and never
    /// builds on an answer it was not given.
    pub fn stopped_by(mut self, stop: Arc<AtomicBool>) -> Self {
        self.stop = Some(stop);
        self
    }

    fn stopped(&self) -> bool {
        self.stop
            .as_ref()
            .is_some_and(|s| s.load(Ordering::Relaxed))
    }

    /// The oracle it asks.
    pub fn oracle(&self) -> &Oracle {
        &self.oracle
    }

    /// Whether every configuration within `radii` (task units, one per axis) of `centre`
    /// on every axis at once is free: each pair's exact distance at `centre`, less the most
    /// its bodies can come closer over the box (the displacement bound,
    /// [`Oracle::pair_gains`]), stays above the safe distance. What a time-parameterised
    /// path that leaves its certified straight motions near a corner must show
    /// ([`crate::profile::blended`]).
    pub fn box_clear(&self, centre: &[f64], radii: &[f64]) -> bool {
        let scene = self.oracle.scene();
        let delta = scene.safe_distance();
        !self.stopped()
            && scene.pairs().iter().enumerate().all(|(p, pair)| {
                let reach: f64 = pair
                    .axes
                    .iter()
                    .zip(self.oracle.pair_gains(p))
                    .map(|(&k, g)| g * scene.axes()[k].to_internal(radii[k]).abs())
                    .sum();
                // Rounding in the sum is not allowed to shrink the bound below the move.
                let needed = delta + reach * (1.0 + 1e-9);
                self.oracle
                    .pair_distance_capped(p, centre, needed * 2.0 + 1e-9)
                    > needed
            })
    }
}

impl MotionSpace for Certifier {
    fn ranges(&self) -> &[Range] {
        &self.ranges
    }

    fn valid(&self, config: &[f64]) -> bool {
        !self.stopped()
            && (0..self.oracle.scene().pairs().len()).all(|p| !self.oracle.pair_within(p, config))
    }

    fn motion_valid(&self, a: &[f64], b: &[f64]) -> bool {
        if self.stopped() {
            return false;
        }
        let moves: Vec<f64> = self
            .ranges
            .iter()
            .zip(a.iter().zip(b))
            .map(|(r, (x, y))| r.delta(*x, *y))
            .collect();
        let pairs = self.oracle.scene().pairs().len();
        let blocked = |pair: usize| {
            self.last_blocker.store(pair, Ordering::Relaxed);
            false
        };
        let last = self.last_blocker.load(Ordering::Relaxed);
        if last < pairs && !self.oracle.pair_motion_free(last, a, &moves) {
            return blocked(last);
        }
        // More probes along a longer motion: one per PROBE_SPACING of its largest move (in
        // internal units), at least 7, at most 63, in bisection order.
        let scene = self.oracle.scene();
        let longest = moves
            .iter()
            .zip(scene.axes())
            .map(|(m, axis)| axis.to_internal(*m).abs())
            .fold(0.0, f64::max);
        let count = ((longest / PROBE_SPACING).ceil() as usize).clamp(7, 63);
        for f in bisection(count) {
            let probe: Vec<f64> = a.iter().zip(&moves).map(|(x, m)| x + m * f).collect();
            if let Some(pair) = (0..pairs).find(|&p| self.oracle.pair_within(p, &probe)) {
                return blocked(pair);
            }
        }
        // Pairs in parallel: which blocking pair is found first may vary with the threads,
        // whether one is found does not.
        match (0..pairs)
            .into_par_iter()
            .find_any(|&p| p != last && !self.oracle.pair_motion_free(p, a, &moves))
        {
            Some(pair) => blocked(pair),
            None => true,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::example_scene;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]
        /// Refusing early (the last blocker first, then the probes) changes what a motion
        /// check costs, never its answer: every answer is that of advancing every pair over
        /// the motion, whatever the motions asked before; and a motion called free keeps
        /// every pair clear of delta at fine samples along it.
        #[test]
        fn early_refusals_leave_every_answer_as_advancing_every_pair_gives(
            motions in prop::collection::vec(
                ((0.0..358.0f64, -10.0..60.0f64, 0.0..358.0f64, -10.0..60.0f64),
                 (-40.0..40.0f64, -20.0..20.0f64, -40.0..40.0f64, -20.0..20.0f64)), 1..6),
        ) {
            let (_dir, scene) = example_scene(&[2.0, 2.0, 2.0, 2.0]);
            let certifier = Certifier::new(scene.clone(), Method::Surface { solid: false });
            let oracle = certifier.oracle();
            // Short motions, free or blocked about as often.
            for ((a0, a1, a2, a3), (d0, d1, d2, d3)) in motions {
                let elevation = |v: f64| v.clamp(-10.0, 60.0);
                let a = vec![a0, a1, a2, a3];
                let b = vec![a0 + d0, elevation(a1 + d1), a2 + d2, elevation(a3 + d3)];
                let moves: Vec<f64> = certifier
                    .ranges()
                    .iter()
                    .zip(a.iter().zip(&b))
                    .map(|(r, (x, y))| r.delta(*x, *y))
                    .collect();
                let every_pair = (0..scene.pairs().len()).all(|p| oracle.pair_motion_free(p, &a, &moves));
                let answer = certifier.motion_valid(&a, &b);
                prop_assert_eq!(answer, every_pair);
                if answer {
                    for k in 0..=200 {
                        let t = k as f64 / 200.0;
                        let c: Vec<f64> = a.iter().zip(&moves).map(|(x, m)| x + m * t).collect();
                        prop_assert!(oracle.distances(&c).iter().all(|&d| d > scene.safe_distance()), "t = {}", t);
                    }
                }
            }
        }
    }
}
