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

/// A grid of cells, 1 = occupied, C order over `shape`.
#[derive(Debug, Clone)]
pub struct Grid<'a> {
    /// Cells per axis.
    pub shape: Vec<usize>,
    /// Whether each axis is a full circle (its last cell neighbours its first).
    pub wraps: Vec<bool>,
    /// One byte per cell.
    pub cells: &'a [u8],
}

impl Grid<'_> {
    /// The flat index of a cell.
    pub fn flat(&self, index: &[usize]) -> usize {
        index
            .iter()
            .zip(&self.shape)
            .fold(0, |flat, (&i, &n)| flat * n + i)
    }

    /// The per-axis indices of a flat index.
    pub fn unflat(&self, mut flat: usize) -> Vec<usize> {
        let mut index = vec![0; self.shape.len()];
        for k in (0..self.shape.len()).rev() {
            index[k] = flat % self.shape[k];
            flat /= self.shape[k];
        }
        index
    }

    /// Whether the cell is free.
    pub fn free(&self, index: &[usize]) -> bool {
        self.cells[self.flat(index)] == 0
    }
}
