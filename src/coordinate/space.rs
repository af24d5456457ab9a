//! The coordination space: per robot pair a 2-D factor over their positions, per robot a
//! 1-D factor against the fixed scene and itself. A cell is a box of path intervals (a slot
//! of each robot's path); it is free only when certified: the exact distance at the box's
//! centre exceeds delta by more than the bodies can move within the box (the displacement
//! gains times each joint's largest move from the centre over the box's intervals). A box
//! that is not certified is cut in four (in two for a 1-D factor), down to
//! [`SUBDIVISIONS`] times; it is blocked when a piece's centre is within delta, or when no
//! certificate is found by then (counted in [`CoordinationSpace::unproven`]).

use super::{Coordination, RobotPath};
use crate::collision::Oracle;
use rayon::prelude::*;

/// How many times a box that is not certified is cut before it is called blocked.
pub const SUBDIVISIONS: u32 = 3;

/// The coordination space of a task.
#[derive(Debug, Clone, PartialEq)]
pub struct CoordinationSpace {
    /// Slots of each robot's path.
    pub slots: Vec<usize>,
    /// Per robot, per slot: 1 where the robot alone (against the fixed scene and itself)
    /// is blocked in that slot's interval of its path.
    pub alone: Vec<Vec<u8>>,
    /// Per robot pair `(a, b)`, `a < b`: `slots[a] x slots[b]` cells, row-major, 1 where the
    /// two robots are blocked with `a` in the row's slot and `b` in the column's.
    pub pairs: Vec<((usize, usize), Vec<u8>)>,
    /// Per robot pair, in `pairs`' order: each cell's first blocking body pair (its index
    /// into the scene's pairs, plus one), 0 where free: what colours a diagram.
    pub labels: Vec<Vec<u32>>,
    /// Cells called blocked without a collision found in them, only for want of a
    /// certificate within [`SUBDIVISIONS`](crate::coordinate::SUBDIVISIONS) cuts.
    pub unproven: u64,
    /// Exact pair distances measured.
    pub distances: u64,
}

impl CoordinationSpace {
    /// The factor of robots `a` and `b` (either order), row-major with the lower index's
    /// slots as rows.
    pub fn factor(&self, a: usize, b: usize) -> &[u8] {
        let key = (a.min(b), a.max(b));
        &self
            .pairs
            .iter()
            .find(|(k, _)| *k == key)
            .expect("every robot pair has a factor")
            .1
    }

    /// Whether robots `a` and `b` are blocked with every robot in box `boxes[k]`.
    pub fn pair_blocked(&self, a: usize, b: usize, boxes: &[usize]) -> bool {
        let (lo, hi) = (a.min(b), a.max(b));
        self.factor(lo, hi)[boxes[lo] * self.slots[hi] + boxes[hi]] == 1
    }

    /// Whether every robot is free with robot `k` in slot box `boxes[k]`.
    pub fn free_at(&self, boxes: &[usize]) -> bool {
        let n = self.slots.len();
        (0..n).all(|k| self.alone[k][boxes[k]] == 0)
            && (0..n).all(|a| (a + 1..n).all(|b| !self.pair_blocked(a, b, boxes)))
    }

    /// What blocks robot `k` at `boxes`: another robot, or `None` for the fixed scene or
    /// itself (or nothing).
    pub fn blocker(&self, k: usize, boxes: &[usize]) -> Option<usize> {
        (0..self.slots.len()).find(|&r| r != k && self.pair_blocked(k, r, boxes))
    }

    /// The cells of the dense N-D grid (every robot's slots) the factors leave free: for
    /// tests and small cases; refused past 10^7 cells.
    pub fn dense_free(&self) -> Option<Vec<bool>> {
        let cells = self
            .slots
            .iter()
            .try_fold(1usize, |n, &s| n.checked_mul(s))
            .filter(|&n| n <= 10_000_000)?;
        let grid = crate::grid::GridShape::open(&self.slots);
        Some((0..cells).map(|i| self.free_at(&grid.unflat(i))).collect())
    }
}

/// One body pair's job: the robots it concerns (`b` for a robot pair, none against the
/// fixed scene or the robot itself).
struct Job {
    pair: usize,
    a: usize,
    b: Option<usize>,
}

/// The coordination space of `c`, each pair's distances by `oracle` (built for `c.scene`).
pub fn space(c: &Coordination, oracle: &Oracle) -> CoordinationSpace {
    let scene = &c.scene;
    let n = c.robots.len();
    let jobs: Vec<Job> = scene
        .pairs()
        .iter()
        .enumerate()
        .filter_map(
            |(p, pair)| match (c.robot_of_body(pair.a), c.robot_of_body(pair.b)) {
                (Some(i), Some(j)) if i != j => Some(Job {
                    pair: p,
                    a: i.min(j),
                    b: Some(i.max(j)),
                }),
                (Some(i), _) | (None, Some(i)) => Some(Job {
                    pair: p,
                    a: i,
                    b: None,
                }),
                (None, None) => None,
            },
        )
        .collect();
    let slots: Vec<usize> = c.robots.iter().map(|r| r.slots).collect();
    let measured = std::sync::atomic::AtomicU64::new(0);
    let unproven = std::sync::atomic::AtomicU64::new(0);
    let checker = &Checker {
        c,
        oracle,
        measured: &measured,
        unproven: &unproven,
    };
    // Every job's blocked cells, rows in parallel: the answer does not depend on the order.
    let blocked: Vec<Vec<u8>> = jobs
        .par_iter()
        .map(|job| {
            let rows = slots[job.a];
            let columns = job.b.map_or(1, |b| slots[b]);
            (0..rows)
                .into_par_iter()
                .flat_map_iter(|row| {
                    (0..columns).map(move |column| {
                        u8::from(checker.cell_blocked(job, row, job.b.map(|_| column)))
                    })
                })
                .collect()
        })
        .collect();
    let mut alone: Vec<Vec<u8>> = slots.iter().map(|&s| vec![0; s]).collect();
    let mut pairs: Vec<((usize, usize), Vec<u8>)> = (0..n)
        .flat_map(|a| (a + 1..n).map(move |b| (a, b)))
        .map(|(a, b)| ((a, b), vec![0; slots[a] * slots[b]]))
        .collect();
    let mut labels: Vec<Vec<u32>> = pairs.iter().map(|(_, f)| vec![0; f.len()]).collect();
    for (job, cells) in jobs.iter().zip(blocked) {
        let target = match job.b {
            None => &mut alone[job.a],
            Some(b) => {
                let k = pairs
                    .iter()
                    .position(|(k, _)| *k == (job.a, b))
                    .expect("every robot pair has a factor");
                for (l, &cell) in labels[k].iter_mut().zip(&cells) {
                    if cell == 1 && *l == 0 {
                        *l = job.pair as u32 + 1;
                    }
                }
                &mut pairs[k].1
            }
        };
        for (t, cell) in target.iter_mut().zip(cells) {
            *t |= cell;
        }
    }
    CoordinationSpace {
        slots,
        alone,
        pairs,
        labels,
        unproven: unproven.into_inner(),
        distances: measured.into_inner(),
    }
}

struct Checker<'a> {
    c: &'a Coordination,
    oracle: &'a Oracle,
    measured: &'a std::sync::atomic::AtomicU64,
    unproven: &'a std::sync::atomic::AtomicU64,
}

/// The largest move (task units) of each of `robot`'s axes from its value at `centre` over
/// the times `lo..=hi` along its path: at the interval's ends or at a waypoint within it,
/// the path being straight between waypoints.
fn largest_moves(robot: &RobotPath, lo: f64, hi: f64, centre: f64) -> Vec<f64> {
    let at_centre = robot.at(centre);
    let mut moves = vec![0.0f64; at_centre.len()];
    let times = robot.times.iter().copied().filter(|&t| t > lo && t < hi);
    for t in [lo, hi].into_iter().chain(times) {
        for (m, (v, c)) in moves.iter_mut().zip(robot.at(t).iter().zip(&at_centre)) {
            *m = m.max((v - c).abs());
        }
    }
    moves
}

/// An interval of a robot's path: from, to (s).
type Span = (f64, f64);

/// What a box is found to be.
#[derive(Clone, Copy, PartialEq)]
enum Found {
    Free,
    Collides,
    Unproven,
}

impl Checker<'_> {
    /// Whether the cell (robot `job.a` in slot `row`, robot `job.b` in slot `column`) is
    /// blocked for the job's body pair.
    fn cell_blocked(&self, job: &Job, row: usize, column: Option<usize>) -> bool {
        let span = |robot: usize, slot: usize| {
            let r = &self.c.robots[robot];
            (r.slot_time(slot as f64), r.slot_time(slot as f64 + 1.0))
        };
        let second = job.b.zip(column).map(|(b, column)| span(b, column));
        match self.examine(job, span(job.a, row), second, SUBDIVISIONS) {
            Found::Free => false,
            Found::Collides => true,
            Found::Unproven => {
                self.unproven
                    .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                true
            }
        }
    }

    fn examine(
        &self,
        job: &Job,
        first: (f64, f64),
        second: Option<(f64, f64)>,
        cuts: u32,
    ) -> Found {
        let c = self.c;
        let scene = &c.scene;
        let mid = |(lo, hi): (f64, f64)| (lo + hi) / 2.0;
        let mut times = vec![0.0; c.robots.len()];
        times[job.a] = mid(first);
        if let (Some(b), Some(s)) = (job.b, second) {
            times[b] = mid(s);
        }
        let config = c.config_at(&times);
        self.measured
            .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let distance = self.oracle.pair_distance(job.pair, &config);
        let delta = scene.safe_distance();
        if distance <= delta {
            return Found::Collides;
        }
        // How far the pair may come closer within the box: each robot's joints' largest
        // moves from the centre, through the pair's displacement gains.
        let mut moves = vec![0.0; scene.axes().len()];
        let mut spread = |robot: usize, (lo, hi): (f64, f64)| {
            let r = &c.robots[robot];
            for (&a, m) in r.axes.iter().zip(largest_moves(r, lo, hi, (lo + hi) / 2.0)) {
                moves[a] = m;
            }
        };
        spread(job.a, first);
        if let (Some(b), Some(s)) = (job.b, second) {
            spread(b, s);
        }
        let pair = &scene.pairs()[job.pair];
        let bound: f64 = pair
            .axes
            .iter()
            .zip(self.oracle.pair_gains(job.pair))
            .map(|(&k, g)| g * scene.axes()[k].to_internal(moves[k]))
            .sum::<f64>()
            * (1.0 + 1e-9);
        if distance - bound > delta + crate::collision::SLACK + crate::geometry::GJK_TOLERANCE {
            return Found::Free;
        }
        if cuts == 0 {
            return Found::Unproven;
        }
        let halves = |(lo, hi): (f64, f64)| [(lo, (lo + hi) / 2.0), ((lo + hi) / 2.0, hi)];
        let pieces: Vec<(Span, Option<Span>)> = match second {
            None => halves(first).into_iter().map(|f| (f, None)).collect(),
            Some(s) => halves(first)
                .into_iter()
                .flat_map(|f| halves(s).into_iter().map(move |t| (f, Some(t))))
                .collect(),
        };
        let mut found = Found::Free;
        for (f, t) in pieces {
            match self.examine(job, f, t, cuts - 1) {
                Found::Collides => return Found::Collides,
                Found::Unproven => found = Found::Unproven,
                Found::Free => {}
            }
        }
        found
    }
}

/// The free cells of the dense N-D grid (every robot's slots, row-major), each decided by
/// every body pair at the cell itself, as a coordination space without factors is computed:
/// what the factors are measured against. `None` past 10^7 cells.
pub fn dense(c: &Coordination, oracle: &Oracle) -> Option<Vec<bool>> {
    let slots: Vec<usize> = c.robots.iter().map(|r| r.slots).collect();
    let cells = slots
        .iter()
        .try_fold(1usize, |n, &s| n.checked_mul(s))
        .filter(|&n| n <= 10_000_000)?;
    let grid = crate::grid::GridShape::open(&slots);
    let blocked = brute_force(c, oracle);
    Some(
        (0..cells)
            .into_par_iter()
            .map(|i| !blocked(&grid.unflat(i)))
            .collect(),
    )
}

/// Whether the N-D cell `cell` (one slot a robot) is blocked, every body pair decided at
/// the cell itself.
pub(super) fn brute_force<'a>(
    c: &'a Coordination,
    oracle: &'a Oracle,
) -> impl Fn(&[usize]) -> bool + Sync + 'a {
    move |cell: &[usize]| {
        let measured = std::sync::atomic::AtomicU64::new(0);
        let unproven = std::sync::atomic::AtomicU64::new(0);
        let checker = Checker {
            c,
            oracle,
            measured: &measured,
            unproven: &unproven,
        };
        c.scene.pairs().iter().enumerate().any(|(p, pair)| {
            let (i, j) = (c.robot_of_body(pair.a), c.robot_of_body(pair.b));
            let job = match (i, j) {
                (Some(i), Some(j)) if i != j => Job {
                    pair: p,
                    a: i.min(j),
                    b: Some(i.max(j)),
                },
                (Some(i), _) | (None, Some(i)) => Job {
                    pair: p,
                    a: i,
                    b: None,
                },
                (None, None) => return false,
            };
            checker.cell_blocked(&job, cell[job.a], job.b.map(|b| cell[b]))
        })
    }
}
