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

pub use crate::grid::GridShape;
pub use astar::{
    astar, decomposed, move_count, path_cost, search_bytes, Cost, Limits, Neighbourhood,
    PlanStatus, SectionGrid,
};
pub use continuous::{
    default_step, distance, interpolate, path_length, ContinuousOptions, ContinuousStatus,
    MotionSpace, Range,
};
pub use prm::{prm, shortcut};
pub use rrt::{rrt_connect, rrt_star};

/// A grid of cells, 1 = occupied, laid out by `shape`.
#[derive(Debug, Clone)]
pub struct Grid<'a> {
    /// Cells per axis and the axes that wrap.
    pub shape: GridShape,
    /// One byte per cell.
    pub cells: &'a [u8],
}

impl Grid<'_> {
    /// Whether the cell is free.
    pub fn free(&self, index: &[usize]) -> bool {
        self.cells[self.shape.flat(index)] == 0
    }
}
