//! Planning. On a C-space grid: A* over any number of axes (circular axes wrap around), and
//! the paper's 2-D + 2-D decomposition; grid planners see a grid, never a robot: the cells,
//! which axes wrap, and the cost of a step. Over the axes' continuous ranges: RRT-Connect,
//! RRT*, PRM and shortcutting, which see a [`MotionSpace`]: ranges, free configurations and
//! certified straight motions.
//!
//! A diagonal step (several axes at once) must not cut a corner: it is allowed only when
//! every cell on the way — each cell reached by moving some, not all, of the step's axes —
//! is free too, so that the straight motion between the two cells stays within free cells.

mod astar;
mod continuous;
mod prm;
mod rrt;
mod shortcut;

pub use crate::grid::GridShape;
pub use astar::{
    astar, decomposed, move_count, path_cost, search_bytes, Cost, Limits, Neighbourhood,
    PlanStatus, SectionGrid,
};
pub use continuous::{
    default_step, distance, interpolate, path_length, ContinuousOptions, ContinuousStatus,
    MotionSpace, Race, Range, DEFAULT_ITERATIONS, DEFAULT_SEED,
};
pub use prm::prm;
pub use rrt::{rrt_connect, rrt_star};
pub use shortcut::{shortcut, ShortcutStats};

/// Answers whether a cell is occupied without the grid in memory (a store read a chunk at
/// a time). A cell it cannot read must answer occupied: a planner never crosses a cell it
/// has not seen free.
pub trait CellLookup {
    /// Whether the cell at `index` (one grid index per axis) is occupied.
    fn occupied(&self, index: &[usize]) -> bool;
}

/// Where a grid's cells come from.
#[derive(Clone, Copy)]
pub enum Cells<'a> {
    /// One byte per cell in memory, C order, 1 = occupied.
    Dense(&'a [u8]),
    /// Cells looked up one at a time.
    Lookup(&'a dyn CellLookup),
}

/// A grid of cells laid out by `shape`.
#[derive(Clone)]
pub struct Grid<'a> {
    /// Cells per axis and the axes that wrap.
    pub shape: GridShape,
    /// The cells.
    pub cells: Cells<'a>,
}

impl<'a> Grid<'a> {
    /// A grid of `cells` in memory (one byte per cell, C order over `shape`, 1 = occupied).
    pub fn dense(shape: GridShape, cells: &'a [u8]) -> Self {
        Grid {
            shape,
            cells: Cells::Dense(cells),
        }
    }

    /// Whether the cell is free.
    pub fn free(&self, index: &[usize]) -> bool {
        match self.cells {
            Cells::Dense(cells) => cells[self.shape.flat(index)] == 0,
            Cells::Lookup(lookup) => !lookup.occupied(index),
        }
    }
}
