//! A* on dense arrays: costs as `f32`, parents as the index of the neighbour taken in the
//! narrowest integer that holds every move (one byte up to five axes with the full
//! neighbourhood, two up to ten, four beyond), visited cells as bits, so that the
//! 42-million-cell example fits in a few hundred MiB (a general A* with hash maps took
//! 1.8 GB on a flooded grid of that size).

use super::{Grid, GridShape};
use std::cmp::Ordering;
use std::collections::BinaryHeap;
use std::sync::atomic::{AtomicBool, Ordering as AtomicOrdering};
use std::sync::Arc;

/// Which cells neighbour a cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Neighbourhood {
    /// All `3^n - 1` cells around it: axes move together.
    Full,
    /// The `2n` cells one step along one axis.
    AxisAligned,
}

/// The cost of a step between neighbouring cells.
#[derive(Debug, Clone, PartialEq)]
pub enum Cost {
    /// Time: axes move at once, each at its speed, so a step takes the time of its slowest
    /// axis (`step / speed`, both per axis, in task units and units per second).
    Time {
        /// Grid step per axis.
        steps: Vec<f64>,
        /// Speed per axis.
        speeds: Vec<f64>,
    },
    /// Euclidean length in joint space (task units).
    Euclidean {
        /// Grid step per axis.
        steps: Vec<f64>,
    },
}

impl Cost {
    fn step(&self, moves: &[i8]) -> f64 {
        match self {
            Cost::Time { steps, speeds } => moves
                .iter()
                .zip(steps.iter().zip(speeds))
                .map(|(&m, (s, v))| f64::from(m.abs()) * s / v)
                .fold(0.0, f64::max),
            Cost::Euclidean { steps } => moves
                .iter()
                .zip(steps)
                .map(|(&m, s)| (f64::from(m) * s).powi(2))
                .sum::<f64>()
                .sqrt(),
        }
    }

    /// The secondary cost of a step, which breaks ties: for time, the move's Euclidean
    /// length with each axis in seconds at its speed, so that of two paths of one time the
    /// one that moves the joints less wins (a move of an axis that does not set the step's
    /// time is otherwise free, and a plan may swing it out and back); none for length.
    fn tie_step(&self, moves: &[i8]) -> f64 {
        match self {
            Cost::Time { steps, speeds } => moves
                .iter()
                .zip(steps.iter().zip(speeds))
                .map(|(&m, (s, v))| (f64::from(m) * s / v).powi(2))
                .sum::<f64>()
                .sqrt(),
            Cost::Euclidean { .. } => 0.0,
        }
    }

    /// A lower bound on the secondary cost between two cells `d` steps apart per axis.
    fn tie_estimate(&self, d: &[usize]) -> f64 {
        match self {
            Cost::Time { steps, speeds } => d
                .iter()
                .zip(steps.iter().zip(speeds))
                .map(|(&n, (s, v))| (n as f64 * s / v).powi(2))
                .sum::<f64>()
                .sqrt(),
            Cost::Euclidean { .. } => 0.0,
        }
    }

    /// A lower bound on the cost between two cells `d` steps apart per axis (absolute,
    /// shortest way round for wrapping axes).
    fn estimate(&self, d: &[usize]) -> f64 {
        match self {
            Cost::Time { steps, speeds } => d
                .iter()
                .zip(steps.iter().zip(speeds))
                .map(|(&n, (s, v))| n as f64 * s / v)
                .fold(0.0, f64::max),
            Cost::Euclidean { steps } => d
                .iter()
                .zip(steps)
                .map(|(&n, s)| (n as f64 * s).powi(2))
                .sum::<f64>()
                .sqrt(),
        }
    }
}

/// What a planner found.
#[derive(Debug, Clone, PartialEq)]
pub enum PlanStatus {
    /// A path of cells from start to goal, and its cost.
    Found {
        /// Cells, start first.
        path: Vec<Vec<usize>>,
        /// Cost of the path.
        cost: f64,
        /// Cells expanded to find it.
        expanded: usize,
    },
    /// The search ran out of cells: start and goal lie in different free components.
    Infeasible {
        /// Cells expanded before it was proven.
        expanded: usize,
    },
    /// The start is off the grid or occupied.
    InvalidStart(String),
    /// The goal is off the grid or occupied.
    InvalidGoal(String),
    /// The expansion or time limit was reached first.
    LimitReached {
        /// Cells expanded.
        expanded: usize,
    },
    /// The search's arrays would exceed the memory limit: nothing was allocated.
    TooLarge {
        /// Bytes the search needs.
        bytes: u64,
    },
}

#[derive(PartialEq)]
struct Open {
    f: f64,
    /// The secondary cost's estimate through the cell ([`Cost::tie_step`]).
    tie: f64,
    cell: usize,
}

impl Eq for Open {}

impl Ord for Open {
    fn cmp(&self, other: &Self) -> Ordering {
        // Smallest f first, then the smallest secondary cost; ties by cell index, so the
        // search is deterministic.
        other
            .f
            .total_cmp(&self.f)
            .then_with(|| other.tie.total_cmp(&self.tie))
            .then_with(|| other.cell.cmp(&self.cell))
    }
}

impl PartialOrd for Open {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// The step offsets of a neighbourhood in `n` dimensions.
fn offsets(n: usize, neighbourhood: Neighbourhood) -> Vec<Vec<i8>> {
    let mut all = Vec::new();
    match neighbourhood {
        Neighbourhood::AxisAligned => {
            for k in 0..n {
                for s in [-1i8, 1] {
                    let mut d = vec![0; n];
                    d[k] = s;
                    all.push(d);
                }
            }
        }
        Neighbourhood::Full => {
            for code in 0..3usize.pow(n as u32) {
                let d: Vec<i8> = (0..n)
                    .map(|k| (code / 3usize.pow(k as u32) % 3) as i8 - 1)
                    .collect();
                if d.iter().any(|&v| v != 0) {
                    all.push(d);
                }
            }
        }
    }
    all
}

/// The cell one step `d` from `index`, if it is on the grid (wrapping where the axis wraps).
fn shifted(grid: &Grid, index: &[usize], d: &[i8], mask: usize) -> Option<Vec<usize>> {
    let mut out = index.to_vec();
    for (k, &m) in d.iter().enumerate() {
        if m == 0 || mask & (1 << k) == 0 {
            continue;
        }
        out[k] = grid.shape.step(k, index[k], i64::from(m))?;
    }
    Some(out)
}

fn check_end(grid: &Grid, cell: &[usize], what: &str) -> Result<(), String> {
    let counts = &grid.shape.counts;
    if cell.len() != counts.len() || cell.iter().zip(counts).any(|(i, n)| i >= n) {
        return Err(format!("the {what} {cell:?} is off the grid {:?}", counts));
    }
    if !grid.free(cell) {
        return Err(format!("the {what} {cell:?} is occupied"));
    }
    Ok(())
}

/// Limits on a search; `Limits::default()` sets none.
#[derive(Debug, Clone, Default)]
pub struct Limits {
    /// Cells expanded at most.
    pub cells: Option<usize>,
    /// Seconds at most (checked every 1,024 expansions).
    pub seconds: Option<f64>,
    /// Bytes the search's arrays may take ([`search_bytes`]).
    pub bytes: Option<u64>,
    /// Ends the search (as a reached limit) once set, checked every 1,024 expansions: a
    /// request cancelled from the page or by Ctrl-C.
    pub stop: Option<Arc<AtomicBool>>,
}

/// The number of moves from a cell of an `n`-axis grid, if it is countable in a `usize`.
pub fn move_count(n: usize, neighbourhood: Neighbourhood) -> Option<usize> {
    match neighbourhood {
        Neighbourhood::AxisAligned => n.checked_mul(2),
        Neighbourhood::Full => 3usize.checked_pow(u32::try_from(n).ok()?).map(|m| m - 1),
    }
}

/// The bytes A* allocates for a grid of `cells` over `n` axes: an `f32` cost and a parent
/// per cell (one, two or four bytes, by the number of moves), a bit of closed set, the open
/// heap (at most a few per cent of the cells in practice; counted as an eighth), and the
/// table of moves. Saturates at `u64::MAX`.
pub fn search_bytes(cells: usize, n: usize, neighbourhood: Neighbourhood) -> u64 {
    let Some(moves) = move_count(n, neighbourhood) else {
        return u64::MAX;
    };
    let cells = cells as u64;
    let parent = Parents::width(moves) as u64;
    let move_table = (moves as u64).saturating_mul(n as u64 + 8 + 24);
    // Per cell: the cost and the secondary cost so far (4 bytes each), the parent.
    cells
        .saturating_mul(8 + parent)
        .saturating_add(cells.div_ceil(8))
        .saturating_add(cells / 8 * std::mem::size_of::<Open>() as u64)
        .saturating_add(move_table)
}

/// Each cell's cost so far, infinite until reached. Stored as the cost's bits XOR those of
/// infinity, so that the array starts as zeros: the allocator hands those out as untouched
/// pages, and a search that reaches few cells of a large grid keeps few of them in memory
/// (filling 42 million cells with infinity made all 160 MiB resident on the example).
struct Costs(Vec<u32>);

impl Costs {
    const UNREACHED: u32 = f32::INFINITY.to_bits();

    fn new(cells: usize) -> Self {
        Costs(vec![0; cells])
    }

    fn get(&self, cell: usize) -> f32 {
        f32::from_bits(self.0[cell] ^ Self::UNREACHED)
    }

    fn set(&mut self, cell: usize, cost: f32) {
        self.0[cell] = cost.to_bits() ^ Self::UNREACHED;
    }
}

/// Each cell's parent as the index + 1 of the move that reached it (0 = none), stored in the
/// narrowest integer that holds every move.
enum Parents {
    U8(Vec<u8>),
    U16(Vec<u16>),
    U32(Vec<u32>),
}

impl Parents {
    fn width(moves: usize) -> usize {
        if moves < usize::from(u8::MAX) {
            1
        } else if moves < usize::from(u16::MAX) {
            2
        } else {
            4
        }
    }

    fn new(cells: usize, moves: usize) -> Parents {
        match Parents::width(moves) {
            1 => Parents::U8(vec![0; cells]),
            2 => Parents::U16(vec![0; cells]),
            _ => Parents::U32(vec![0; cells]),
        }
    }

    fn set(&mut self, cell: usize, m: usize) {
        // `width` chose a type that holds every move index + 1.
        match self {
            Parents::U8(p) => p[cell] = (m + 1) as u8,
            Parents::U16(p) => p[cell] = (m + 1) as u16,
            Parents::U32(p) => p[cell] = (m + 1) as u32,
        }
    }

    fn get(&self, cell: usize) -> usize {
        match self {
            Parents::U8(p) => usize::from(p[cell]),
            Parents::U16(p) => usize::from(p[cell]),
            Parents::U32(p) => p[cell] as usize,
        }
    }
}

/// How far apart (relative) two costs so far may be and still count as one: f32 sums of the
/// same steps in another order.
const TIE_TOLERANCE: f32 = 1e-6;

/// A* from `start` to `goal` (per-axis indices), within `limits`. Of paths of one cost, the
/// one of least secondary cost (for time, the joints' motion) is taken.
///
/// Long because the search is one loop (pop, goal test, neighbours under the corner rule,
/// push) over arrays it keeps local, the hot path of every grid plan.
pub fn astar(
    grid: &Grid,
    start: &[usize],
    goal: &[usize],
    neighbourhood: Neighbourhood,
    cost: &Cost,
    limits: Limits,
) -> PlanStatus {
    if let Err(e) = check_end(grid, start, "start") {
        return PlanStatus::InvalidStart(e);
    }
    if let Err(e) = check_end(grid, goal, "goal") {
        return PlanStatus::InvalidGoal(e);
    }
    let n = grid.shape.axes();
    let cells = grid.shape.cells();
    let bytes = search_bytes(cells, n, neighbourhood);
    let move_limit = u32::MAX as usize - 1;
    if limits.bytes.is_some_and(|b| bytes > b)
        || move_count(n, neighbourhood).is_none_or(|m| m > move_limit)
    {
        return PlanStatus::TooLarge { bytes };
    }
    let clock = std::time::Instant::now();
    let moves = offsets(n, neighbourhood);
    let step_costs: Vec<f64> = moves.iter().map(|d| cost.step(d)).collect();
    let tie_costs: Vec<f64> = moves.iter().map(|d| cost.tie_step(d)).collect();
    let distance = |index: &[usize]| -> Vec<usize> {
        index
            .iter()
            .zip(goal)
            .enumerate()
            .map(|(k, (&a, &b))| grid.shape.separation(k, a, b))
            .collect()
    };
    let mut g = Costs::new(cells);
    let mut g_tie = Costs::new(cells);
    let mut parent = Parents::new(cells, moves.len());
    let mut closed = vec![0u64; cells.div_ceil(64)];
    let (start_flat, goal_flat) = (grid.shape.flat(start), grid.shape.flat(goal));
    g.set(start_flat, 0.0);
    g_tie.set(start_flat, 0.0);
    let mut open = BinaryHeap::new();
    open.push(Open {
        f: cost.estimate(&distance(start)),
        tie: cost.tie_estimate(&distance(start)),
        cell: start_flat,
    });
    let mut expanded = 0;
    while let Some(Open { cell, .. }) = open.pop() {
        if closed[cell / 64] & (1 << (cell % 64)) != 0 {
            continue;
        }
        closed[cell / 64] |= 1 << (cell % 64);
        if cell == goal_flat {
            let path = trace(grid, &moves, &parent, start_flat, goal_flat);
            return PlanStatus::Found {
                cost: path_cost(&path, cost),
                path,
                expanded,
            };
        }
        expanded += 1;
        let out_of_time = || {
            expanded % 1024 == 0
                && (limits
                    .seconds
                    .is_some_and(|s| clock.elapsed().as_secs_f64() > s)
                    || limits
                        .stop
                        .as_ref()
                        .is_some_and(|s| s.load(AtomicOrdering::Relaxed)))
        };
        if limits.cells.is_some_and(|l| expanded >= l) || out_of_time() {
            return PlanStatus::LimitReached { expanded };
        }
        let index = grid.shape.unflat(cell);
        'moves: for (m, d) in moves.iter().enumerate() {
            let Some(next) = shifted(grid, &index, d, usize::MAX) else {
                continue;
            };
            if !grid.free(&next) {
                continue;
            }
            // No corner cutting: every cell reached by moving a proper subset of the axes.
            let axes: Vec<usize> = (0..n).filter(|&k| d[k] != 0).collect();
            for subset in 1..(1usize << axes.len()) - 1 {
                let mask = axes
                    .iter()
                    .enumerate()
                    .filter(|(b, _)| subset & (1 << b) != 0)
                    .fold(0, |mask, (_, &k)| mask | (1 << k));
                match shifted(grid, &index, d, mask) {
                    Some(corner) if grid.free(&corner) => {}
                    _ => continue 'moves,
                }
            }
            let next_flat = grid.shape.flat(&next);
            let candidate = g.get(cell) + step_costs[m] as f32;
            let candidate_tie = g_tie.get(cell) + tie_costs[m] as f32;
            let known = g.get(next_flat);
            // Costs summed in another order differ in their last bits: within TIE_TOLERANCE
            // of each other they are one time, and the secondary cost decides.
            let better = candidate < known * (1.0 - TIE_TOLERANCE)
                || (candidate <= known * (1.0 + TIE_TOLERANCE)
                    && candidate_tie < g_tie.get(next_flat));
            if better {
                g.set(next_flat, candidate);
                g_tie.set(next_flat, candidate_tie);
                parent.set(next_flat, m);
                let to_goal = distance(&next);
                open.push(Open {
                    f: f64::from(candidate) + cost.estimate(&to_goal),
                    tie: f64::from(candidate_tie) + cost.tie_estimate(&to_goal),
                    cell: next_flat,
                });
            }
        }
    }
    PlanStatus::Infeasible { expanded }
}

/// The path to `goal`, followed back through the parents.
fn trace(
    grid: &Grid,
    moves: &[Vec<i8>],
    parent: &Parents,
    start: usize,
    goal: usize,
) -> Vec<Vec<usize>> {
    let mut path = vec![grid.shape.unflat(goal)];
    let mut cell = goal;
    while cell != start {
        let m = parent.get(cell) - 1;
        let back: Vec<i8> = moves[m].iter().map(|v| -v).collect();
        let previous = shifted(grid, &path[path.len() - 1], &back, usize::MAX)
            .expect("a parent is on the grid");
        cell = grid.shape.flat(&previous);
        path.push(previous);
    }
    path.reverse();
    path
}

/// A 2-D (or any) section of a grid: the other axes fixed at given indices.
pub struct SectionGrid {
    /// The section's axes (indices into the full grid's axes).
    pub axes: Vec<usize>,
    /// Its cells.
    pub cells: Vec<u8>,
    /// Its shape.
    pub shape: GridShape,
}

impl SectionGrid {
    /// The section of `grid` through `at` (a full cell) over `axes`.
    pub fn new(grid: &Grid, axes: &[usize], at: &[usize]) -> Self {
        let shape = grid.shape.over(axes);
        let mut index = at.to_vec();
        let cells = (0..shape.cells())
            .map(|flat| {
                grid.shape.unflat_over(axes, flat, &mut index);
                u8::from(!grid.free(&index))
            })
            .collect();
        SectionGrid {
            axes: axes.to_vec(),
            cells,
            shape,
        }
    }

    /// The section as a grid.
    pub fn grid(&self) -> Grid<'_> {
        Grid::dense(self.shape.clone(), &self.cells)
    }
}

/// The paper's 2-D + 2-D planner: the axes are driven in groups, one after another; each
/// group plans on the section through the values reached so far (the start values of the
/// groups still to move, the goal values of those already moved).
pub fn decomposed(
    grid: &Grid,
    groups: &[Vec<usize>],
    start: &[usize],
    goal: &[usize],
    neighbourhood: Neighbourhood,
    cost: &Cost,
    limits: Limits,
) -> PlanStatus {
    let mut at = start.to_vec();
    let mut path = vec![start.to_vec()];
    let mut expanded_total = 0;
    for group in groups {
        let section = SectionGrid::new(grid, group, &at);
        let sub = |cell: &[usize]| -> Vec<usize> { group.iter().map(|&k| cell[k]).collect() };
        let mut target = at.clone();
        for &k in group {
            target[k] = goal[k];
        }
        let sub_cost = match cost {
            Cost::Time { steps, speeds } => Cost::Time {
                steps: group.iter().map(|&k| steps[k]).collect(),
                speeds: group.iter().map(|&k| speeds[k]).collect(),
            },
            Cost::Euclidean { steps } => Cost::Euclidean {
                steps: group.iter().map(|&k| steps[k]).collect(),
            },
        };
        match astar(
            &section.grid(),
            &sub(&at),
            &sub(&target),
            neighbourhood,
            &sub_cost,
            limits.clone(),
        ) {
            PlanStatus::Found {
                path: part,
                expanded,
                ..
            } => {
                expanded_total += expanded;
                for cell in part.into_iter().skip(1) {
                    let mut full = at.clone();
                    for (&k, v) in group.iter().zip(cell) {
                        full[k] = v;
                    }
                    path.push(full);
                }
                at = target;
            }
            PlanStatus::Infeasible { expanded } => {
                expanded_total += expanded;
                return PlanStatus::Infeasible {
                    expanded: expanded_total,
                };
            }
            other => return other,
        }
    }
    PlanStatus::Found {
        cost: path_cost(&path, cost),
        path,
        expanded: expanded_total,
    }
}

/// The cost of a path of neighbouring cells under `cost` (in `f64`, whatever the search
/// kept). A jump of more than one cell on an axis is a step across a wrapping axis's seam.
pub fn path_cost(path: &[Vec<usize>], cost: &Cost) -> f64 {
    path.windows(2)
        .map(|w| {
            let d: Vec<i8> = w[0]
                .iter()
                .zip(&w[1])
                .map(|(&a, &b)| {
                    let diff = b as i64 - a as i64;
                    (if diff.abs() > 1 { -diff.signum() } else { diff }) as i8
                })
                .collect();
            cost.step(&d)
        })
        .sum()
}

#[cfg(test)]
mod tests;
