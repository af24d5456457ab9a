//! Path shortcutting: a path from a continuous planner made shorter by straight motions,
//! each certified before it is taken.
//!
//! A round draws two points on the path and replaces the stretch between them by the
//! straight motion joining them, when that is shorter and certified free. Half the rounds
//! join two of the path's waypoints; the others join points anywhere on its segments
//! (interpolated), which cuts corners that no pair of waypoints can (as OMPL's
//! `shortcutPath` does). The part of a segment kept on either side of an interpolated point
//! lies on a straight motion that was certified whole, so it is certified too. A pair of
//! waypoints whose motion was refused is not tried again until the path changes, and the
//! rounds stop once [`STALL`] rounds in a row have gained less than [`MIN_GAIN`] of the
//! length: most of a path's gain comes in its first rounds, and a refused motion costs as
//! much to check as a certified one.

use super::continuous::{distance, interpolate, MotionSpace};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::HashSet;

/// Rounds in a row without a worthwhile gain after which shortcutting stops.
pub const STALL: usize = 24;

/// The least share of the path's length a round must save to count as a gain.
pub const MIN_GAIN: f64 = 1e-3;

/// What shortcutting did.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ShortcutStats {
    /// Rounds run (at most the rounds asked for).
    pub rounds: usize,
    /// Motions checked.
    pub checks: usize,
    /// Shortcuts taken.
    pub taken: usize,
}

/// Shortens `path` by at most `rounds` rounds of shortcuts (see the module's doc), stopping
/// at `deadline` with what it has then: the path
/// only ever gets shorter, every motion it gains is certified, the motions it keeps are
/// pieces of the ones it had, and the same seed gives the same path.
pub fn shortcut(
    space: &dyn MotionSpace,
    path: &[Vec<f64>],
    rounds: usize,
    seed: u64,
    deadline: Option<std::time::Instant>,
) -> (Vec<Vec<f64>>, ShortcutStats) {
    let ranges = space.ranges();
    let mut path = path.to_vec();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut stats = ShortcutStats::default();
    let mut refused: HashSet<(usize, usize)> = HashSet::new();
    let mut stalled = 0;
    let past = || deadline.is_some_and(|d| std::time::Instant::now() >= d);
    while stats.rounds < rounds && stalled < STALL && path.len() >= 3 && !past() {
        stats.rounds += 1;
        stalled += 1;
        // Where each waypoint lies along the path.
        let mut at = vec![0.0];
        for w in path.windows(2) {
            at.push(at[at.len() - 1] + distance(ranges, &w[0], &w[1]));
        }
        let total = at[at.len() - 1];
        let (from, to) = if rng.random_bool(0.5) {
            let i = rng.random_range(0..path.len() - 2);
            let j = rng.random_range(i + 2..path.len());
            if refused.contains(&(i, j)) {
                continue;
            }
            ((i, 0.0), (j - 1, 1.0))
        } else {
            let (a, b) = (rng.random_range(0.0..total), rng.random_range(0.0..total));
            let locate = |s: f64| {
                let k = at.partition_point(|&x| x <= s).clamp(1, path.len() - 1) - 1;
                let length = at[k + 1] - at[k];
                (
                    k,
                    if length > 0.0 {
                        (s - at[k]) / length
                    } else {
                        0.0
                    },
                )
            };
            let (first, second) = (locate(a.min(b)), locate(a.max(b)));
            if first.0 == second.0 {
                // Both on one straight segment: nothing to cut.
                continue;
            }
            (first, second)
        };
        let point = |(k, f): (usize, f64)| interpolate(ranges, &path[k], &path[k + 1], f);
        let (p, q) = (point(from), point(to));
        let along = (at[from.0 + 1] - at[from.0]) * (1.0 - from.1)
            + (at[to.0] - at[from.0 + 1])
            + (at[to.0 + 1] - at[to.0]) * to.1;
        let direct = distance(ranges, &p, &q);
        if direct >= along {
            continue;
        }
        stats.checks += 1;
        if !space.motion_valid(&p, &q) {
            if from.1 == 0.0 && to.1 == 1.0 {
                refused.insert((from.0, to.0 + 1));
            }
            continue;
        }
        stats.taken += 1;
        if along - direct >= MIN_GAIN * total {
            stalled = 0;
        }
        // Waypoints before the cut, its two ends (an end at a waypoint kept once), and the
        // waypoints after it.
        let mut shorter: Vec<Vec<f64>> = path[..=from.0].to_vec();
        if from.1 > 0.0 {
            shorter.push(p);
        }
        if to.1 < 1.0 {
            shorter.push(q);
        }
        shorter.extend_from_slice(&path[to.0 + 1..]);
        path = shorter;
        refused.clear();
    }
    (path, stats)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::continuous::toy::Walls;
    use crate::plan::path_length;

    #[test]
    fn a_corner_no_pair_of_waypoints_can_cut_is_cut_between_them() {
        // An L round a wall's corner: no waypoint sees another past the corner, but points
        // along the two legs do, so the path ends up hugging the corner, far shorter.
        let space = Walls::new(vec![[2.0, 2.0, 8.0, 8.0]]);
        let path = vec![vec![1.0, 9.0], vec![1.0, 1.0], vec![9.0, 1.0]];
        let (shorter, stats) = shortcut(&space, &path, 200, 3, None);
        let before = path_length(&space.ranges, &path);
        let after = path_length(&space.ranges, &shorter);
        assert!(after < before - 1.0, "{before} -> {after}");
        assert!(stats.taken > 0 && stats.checks >= stats.taken && stats.rounds <= 200);
        assert_eq!(
            (shorter.first(), shorter.last()),
            (path.first(), path.last())
        );
        assert!(shorter.windows(2).all(|w| space.motion_valid(&w[0], &w[1])));
        // The same seed, the same path; and it stops well before 200 rounds once no round
        // gains.
        assert_eq!(shortcut(&space, &path, 200, 3, None), (shorter, stats));
        assert!(stats.rounds < 200, "{stats:?}");
    }

    #[test]
    fn a_straight_path_and_no_rounds_are_left_as_they_are() {
        let space = Walls::new(vec![]);
        let straight = vec![vec![1.0, 1.0], vec![9.0, 9.0]];
        assert_eq!(shortcut(&space, &straight, 200, 1, None).0, straight);
        let bent = vec![vec![1.0, 1.0], vec![5.0, 9.0], vec![9.0, 1.0]];
        let (same, stats) = shortcut(&space, &bent, 0, 1, None);
        assert_eq!((same, stats.checks), (bent, 0));
    }
}
