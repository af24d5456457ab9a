//! A section of a C-space: some axes free, the others held at grid values, each cell
//! labelled free or with the first pair (in pair order) whose factor blocks it: what the
//! pictures draw and what a program (or Python) reads of a section.

use crate::cspace::CSpace;
use crate::grid::GridShape;

/// An occupied cell whose blocking pair is unknown (the file has no factors).
pub const UNKNOWN: u16 = u16::MAX;

/// A section of a C-space.
#[derive(Debug, Clone, PartialEq)]
pub struct Section {
    /// The section's axes (indices into the task's axes), in the order asked.
    pub axes: Vec<usize>,
    /// Cells per section axis.
    pub shape: Vec<usize>,
    /// Per cell (C order over `axes`): 0 free, `k + 1` blocked first by factor `k`, or
    /// [`UNKNOWN`].
    pub labels: Vec<u16>,
    /// Each factor's pair, `a-b`.
    pub names: Vec<String>,
    /// The full grid index of the section's first cell (held axes at their values).
    pub at: Vec<usize>,
}

impl Section {
    /// The section of `cspace` over `axes` through the grid index `at` (its values on
    /// `axes` are ignored).
    pub fn new(cspace: &CSpace, axes: &[usize], at: &[usize]) -> Section {
        let grid = cspace.grid_shape();
        let shape = grid.over(axes).counts;
        let mut index = at.to_vec();
        let mut labels = vec![0u16; shape.iter().product()];
        for (flat, label) in labels.iter_mut().enumerate() {
            grid.unflat_over(axes, flat, &mut index);
            if cspace.occupancy[grid.flat(&index)] == 0 {
                continue;
            }
            *label = cspace
                .meta
                .factors
                .iter()
                .zip(&cspace.factors)
                .position(|(f, cells)| cells[grid.flat_over(&f.axes, &index)] == 1)
                .map_or(UNKNOWN, |k| k as u16 + 1);
        }
        let mut at = at.to_vec();
        for &k in axes {
            at[k] = 0;
        }
        Section {
            axes: axes.to_vec(),
            shape,
            labels,
            names: cspace
                .meta
                .factors
                .iter()
                .map(|f| format!("{}-{}", f.a, f.b))
                .collect(),
            at,
        }
    }

    /// The label of the cell with per-section-axis indices `index`.
    pub fn label(&self, index: &[usize]) -> u16 {
        self.labels[GridShape::open(&self.shape).flat(index)]
    }

    /// The labels that occur, ascending (0 excluded): the legend's entries.
    pub fn present(&self) -> Vec<u16> {
        let mut seen: Vec<u16> = self.labels.iter().copied().filter(|&l| l != 0).collect();
        seen.sort_unstable();
        seen.dedup();
        seen
    }

    /// The legend text of label `l`.
    pub fn name(&self, l: u16) -> &str {
        if l == UNKNOWN {
            "occupied"
        } else {
            &self.names[l as usize - 1]
        }
    }
}
