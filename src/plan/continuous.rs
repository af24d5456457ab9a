//! What the continuous planners see of a robot: the axes' ranges, whether a configuration is
//! free, and whether a straight motion is free over its whole length. The planners are
//! written against [`MotionSpace`] alone; `verify::Certifier` answers it for a scene with
//! exact distances and the fast engine's displacement bound.

use rand::RngExt;
use rand_chacha::ChaCha8Rng;

/// One axis of a continuous space (task units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// Smallest value.
    pub lo: f64,
    /// Largest value (for a circular axis, `lo` plus its period).
    pub hi: f64,
    /// Whether `hi` is `lo` again: a full circle, where motions take the short way round.
    pub wraps: bool,
}

impl Range {
    fn period(&self) -> f64 {
        self.hi - self.lo
    }

    /// The move from `a` to `b`: the short way round on a circular axis.
    pub fn delta(&self, a: f64, b: f64) -> f64 {
        let d = b - a;
        if self.wraps {
            let p = self.period();
            (d + p / 2.0).rem_euclid(p) - p / 2.0
        } else {
            d
        }
    }

    /// `v` brought into `lo..hi` on a circular axis.
    pub fn normalize(&self, v: f64) -> f64 {
        if self.wraps {
            self.lo + (v - self.lo).rem_euclid(self.period())
        } else {
            v
        }
    }
}

/// A robot as the continuous planners see it.
pub trait MotionSpace: Sync {
    /// The axes' ranges, in task order.
    fn ranges(&self) -> &[Range];

    /// Whether `config` (task units) is free.
    fn valid(&self, config: &[f64]) -> bool;

    /// Whether every configuration of the straight motion from `a` to `b` (circular axes the
    /// short way round) is free: certified over the whole motion, not sampled along it.
    fn motion_valid(&self, a: &[f64], b: &[f64]) -> bool;
}

/// What a continuous planner found.
#[derive(Debug, Clone, PartialEq)]
pub enum ContinuousStatus {
    /// A path whose every straight motion is certified free.
    Found {
        /// Configurations, start first (task units; circular axes within their range).
        path: Vec<Vec<f64>>,
        /// Euclidean length in task units (circular axes the short way).
        length: f64,
        /// Iterations (samples drawn) used.
        iterations: usize,
    },
    /// The start is outside the ranges or not free.
    InvalidStart,
    /// A goal is outside the ranges or not free, or no goal was given.
    InvalidGoal,
    /// No path within the iteration budget or the time limit. Sampling planners cannot
    /// prove that none exists.
    LimitReached {
        /// Iterations used.
        iterations: usize,
        /// Whether the time limit ended the search (else the iteration budget).
        timed_out: bool,
        /// How close (task units, Euclidean) the search came: RRT-Connect's two trees to
        /// each other, RRT*'s tree to the nearest goal; `None` for PRM.
        closest: Option<f64>,
    },
    /// The options cannot be planned with (a step that is not positive would never
    /// advance); nothing was searched.
    InvalidOptions(String),
}

/// Settings shared by the continuous planners.
#[derive(Debug, Clone)]
pub struct ContinuousOptions {
    /// Seed of the random samples: the same seed gives the same path.
    pub seed: u64,
    /// Samples to draw at most.
    pub max_iterations: usize,
    /// When to stop searching, if not at the iteration budget.
    pub deadline: Option<std::time::Instant>,
    /// A search among several run at once: it stops once a search of a lower index has
    /// found a path.
    pub race: Option<Race>,
    /// Set from outside to stop the search (a cancelled request): it then ends as if its
    /// budget ran out, at its next sample.
    pub stop: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
    /// Longest motion added in one extension (task units, Euclidean).
    pub step: f64,
    /// RRT*: samples drawn after the first solution, to improve it.
    pub refine_iterations: usize,
    /// PRM: roadmap neighbours tried per sample.
    pub neighbours: usize,
}

/// Samples a continuous planner draws at most unless told otherwise.
pub const DEFAULT_ITERATIONS: usize = 20_000;
/// The seed of the samples unless told otherwise: the same seed, the same path.
pub const DEFAULT_SEED: u64 = 1;

impl Default for ContinuousOptions {
    fn default() -> Self {
        ContinuousOptions {
            seed: DEFAULT_SEED,
            max_iterations: DEFAULT_ITERATIONS,
            deadline: None,
            race: None,
            stop: None,
            step: 10.0,
            refine_iterations: 1_000,
            neighbours: 10,
        }
    }
}

impl ContinuousOptions {
    /// Whether the deadline has passed.
    pub fn past_deadline(&self) -> bool {
        self.deadline
            .is_some_and(|d| std::time::Instant::now() >= d)
    }

    /// Whether a search of a lower index in the same race has found a path, or the search
    /// was stopped from outside.
    pub fn outrun(&self) -> bool {
        self.race.as_ref().is_some_and(Race::outrun)
            || self
                .stop
                .as_ref()
                .is_some_and(|s| s.load(std::sync::atomic::Ordering::Relaxed))
    }
}

/// Searches run at once, the lowest index that finds a path winning: each knows its index
/// and shares the lowest index found so far.
#[derive(Debug, Clone)]
pub struct Race {
    /// This search's index.
    pub index: usize,
    /// The lowest index that has found a path (`usize::MAX`: none yet).
    pub found: std::sync::Arc<std::sync::atomic::AtomicUsize>,
}

impl Race {
    /// Whether a lower index has found a path.
    pub fn outrun(&self) -> bool {
        self.found.load(std::sync::atomic::Ordering::Relaxed) < self.index
    }

    /// Says that this search found a path.
    pub fn finished(&self) {
        self.found
            .fetch_min(self.index, std::sync::atomic::Ordering::Relaxed);
    }
}

impl PartialEq for Race {
    fn eq(&self, other: &Race) -> bool {
        self.index == other.index && std::sync::Arc::ptr_eq(&self.found, &other.found)
    }
}

/// A default extension step: a twentieth of the diagonal of the ranges (task units).
pub fn default_step(ranges: &[Range]) -> f64 {
    ranges
        .iter()
        .map(|r| (r.hi - r.lo).powi(2))
        .sum::<f64>()
        .sqrt()
        / 20.0
}

/// Euclidean distance in task units, circular axes the short way round.
pub fn distance(ranges: &[Range], a: &[f64], b: &[f64]) -> f64 {
    ranges
        .iter()
        .zip(a.iter().zip(b))
        .map(|(r, (x, y))| r.delta(*x, *y).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// The configuration a fraction `t` of the way from `a` to `b`.
pub fn interpolate(ranges: &[Range], a: &[f64], b: &[f64], t: f64) -> Vec<f64> {
    ranges
        .iter()
        .zip(a.iter().zip(b))
        .map(|(r, (x, y))| r.normalize(x + r.delta(*x, *y) * t))
        .collect()
}

/// The Euclidean length of a path.
pub fn path_length(ranges: &[Range], path: &[Vec<f64>]) -> f64 {
    path.windows(2)
        .map(|w| distance(ranges, &w[0], &w[1]))
        .sum()
}

/// From `from` toward `to`, at most `step` away.
pub(crate) fn steer(ranges: &[Range], from: &[f64], to: &[f64], step: f64) -> Vec<f64> {
    let d = distance(ranges, from, to);
    if d <= step {
        to.to_vec()
    } else {
        interpolate(ranges, from, to, step / d)
    }
}

/// A uniform sample of the ranges.
pub(crate) fn sample(ranges: &[Range], rng: &mut ChaCha8Rng) -> Vec<f64> {
    ranges
        .iter()
        .map(|r| {
            if r.hi > r.lo {
                rng.random_range(r.lo..r.hi)
            } else {
                r.lo
            }
        })
        .collect()
}

/// Whether `config` lies within the ranges.
pub(crate) fn within(ranges: &[Range], config: &[f64]) -> bool {
    config.len() == ranges.len()
        && ranges
            .iter()
            .zip(config)
            .all(|(r, v)| v.is_finite() && (r.wraps || (r.lo..=r.hi).contains(v)))
}

/// The index of the configuration in `nodes` nearest to `q`; ties go to the earlier node.
/// A linear scan: the metric wraps around circular axes, which kd-trees (kiddo) do not
/// support, and trees of the sizes planned here (thousands of nodes) scan in microseconds
/// next to a motion check's milliseconds.
pub(crate) fn nearest<'a>(
    ranges: &[Range],
    nodes: impl Iterator<Item = &'a [f64]>,
    q: &[f64],
) -> usize {
    let mut best = (f64::INFINITY, 0);
    for (i, n) in nodes.enumerate() {
        let d = distance(ranges, n, q);
        if d < best.0 {
            best = (d, i);
        }
    }
    best.1
}

/// The indices of the `k` configurations in `nodes` nearest to `q`, nearest first (ties by
/// index), with their distances.
pub(crate) fn k_nearest<'a>(
    ranges: &[Range],
    nodes: impl Iterator<Item = &'a [f64]>,
    q: &[f64],
    k: usize,
) -> Vec<(f64, usize)> {
    let mut all: Vec<(f64, usize)> = nodes
        .enumerate()
        .map(|(i, n)| (distance(ranges, n, q), i))
        .collect();
    all.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
    all.truncate(k);
    all
}

/// The ends brought into range, or the answer already: an end not free, no goal, or the
/// straight motion from the start to a goal certified (the first such goal in order).
pub(crate) fn prepare(
    space: &dyn MotionSpace,
    options: &ContinuousOptions,
    start: &[f64],
    goals: &[Vec<f64>],
) -> Result<(Vec<f64>, Vec<Vec<f64>>), ContinuousStatus> {
    if !(options.step.is_finite() && options.step > 0.0) {
        return Err(ContinuousStatus::InvalidOptions(format!(
            "the extension step {} is not a positive length",
            options.step
        )));
    }
    if options.max_iterations == 0 {
        return Err(ContinuousStatus::InvalidOptions(
            "the iteration budget is 0".into(),
        ));
    }
    if !within(space.ranges(), start) || !space.valid(start) {
        return Err(ContinuousStatus::InvalidStart);
    }
    if goals.is_empty()
        || goals
            .iter()
            .any(|goal| !within(space.ranges(), goal) || !space.valid(goal))
    {
        return Err(ContinuousStatus::InvalidGoal);
    }
    let normalized = |q: &[f64]| -> Vec<f64> {
        space
            .ranges()
            .iter()
            .zip(q)
            .map(|(r, v)| r.normalize(*v))
            .collect()
    };
    let start = normalized(start);
    let goals: Vec<Vec<f64>> = goals.iter().map(|g| normalized(g)).collect();
    if let Some(goal) = goals.iter().find(|goal| space.motion_valid(&start, goal)) {
        return Err(found(space, vec![start, goal.clone()], 0));
    }
    Ok((start, goals))
}

/// A found path with its length.
pub(crate) fn found(
    space: &dyn MotionSpace,
    path: Vec<Vec<f64>>,
    iterations: usize,
) -> ContinuousStatus {
    ContinuousStatus::Found {
        length: path_length(space.ranges(), &path),
        path,
        iterations,
    }
}

/// A plane with rectangular walls, where motions are checked exactly (segment against
/// rectangle), for testing planners without a robot.
#[cfg(test)]
pub(crate) mod toy {
    use super::{MotionSpace, Range};

    pub struct Walls {
        pub ranges: Vec<Range>,
        /// Rectangles (x0, y0, x1, y1).
        pub walls: Vec<[f64; 4]>,
    }

    impl Walls {
        /// The square 0..10 x 0..10 with `walls`.
        pub fn new(walls: Vec<[f64; 4]>) -> Self {
            let r = Range {
                lo: 0.0,
                hi: 10.0,
                wraps: false,
            };
            Walls {
                ranges: vec![r, r],
                walls,
            }
        }
    }

    /// Whether the segment a-b meets the closed rectangle (Liang-Barsky clipping).
    fn hits(a: &[f64], b: &[f64], w: &[f64; 4]) -> bool {
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        for k in 0..2 {
            let d = b[k] - a[k];
            let (lo, hi) = (w[k], w[k + 2]);
            if d == 0.0 {
                if a[k] < lo || a[k] > hi {
                    return false;
                }
            } else {
                let (mut e0, mut e1) = ((lo - a[k]) / d, (hi - a[k]) / d);
                if e0 > e1 {
                    std::mem::swap(&mut e0, &mut e1);
                }
                t0 = t0.max(e0);
                t1 = t1.min(e1);
                if t0 > t1 {
                    return false;
                }
            }
        }
        true
    }

    impl MotionSpace for Walls {
        fn ranges(&self) -> &[Range] {
            &self.ranges
        }

        fn valid(&self, q: &[f64]) -> bool {
            self.walls.iter().all(|w| !hits(q, q, w))
        }

        fn motion_valid(&self, a: &[f64], b: &[f64]) -> bool {
            self.walls.iter().all(|w| !hits(a, b, w))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circular_axes_move_the_short_way_round() {
        let r = [Range {
            lo: 0.0,
            hi: 360.0,
            wraps: true,
        }];
        assert_eq!(r[0].delta(358.0, 2.0), 4.0);
        assert_eq!(r[0].delta(2.0, 358.0), -4.0);
        assert_eq!(distance(&r, &[350.0], &[10.0]), 20.0);
        assert_eq!(interpolate(&r, &[350.0], &[10.0], 0.75), vec![5.0]);
        assert!(within(&r, &[400.0]));
        let line = [Range {
            lo: -10.0,
            hi: 60.0,
            wraps: false,
        }];
        assert_eq!(line[0].delta(60.0, -10.0), -70.0);
        assert!(!within(&line, &[61.0]));
    }

    #[test]
    fn nearest_neighbours_use_the_wrapping_metric() {
        let r = [Range {
            lo: 0.0,
            hi: 360.0,
            wraps: true,
        }];
        let nodes = [vec![180.0], vec![350.0], vec![20.0]];
        assert_eq!(nearest(&r, nodes.iter().map(|n| n.as_slice()), &[5.0]), 1);
        let k = k_nearest(&r, nodes.iter().map(|n| n.as_slice()), &[5.0], 2);
        assert_eq!(k, vec![(15.0, 1), (15.0, 2)]);
    }
}
