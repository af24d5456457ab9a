//! A section of a C-space: some axes free, the others held at grid values, each cell
//! labelled free or with the first pair (in pair order) whose factor blocks it: what the
//! pictures draw and what a program (or Python) reads of a section.

use crate::cspace::regions::{project, Regions};
use crate::cspace::CSpace;
use crate::grid::GridShape;
use crate::{Error, Result};
use std::ops::Range;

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
        Section::read(cspace, axes, at).expect("a C-space in memory reads any section of it")
    }

    /// The section over `axes` (distinct axes, in the order the section's array takes them)
    /// through the grid index `at` of a C-space read a region at a time: only the section's
    /// cells, and its factors' cells there, are read.
    pub fn read(source: &dyn Regions, axes: &[usize], at: &[usize]) -> Result<Section> {
        let meta = source.meta();
        let grid = meta.grid_shape();
        check_section(&grid, axes, at)?;
        let ranges: Vec<Range<usize>> = (0..grid.axes())
            .map(|k| {
                if axes.contains(&k) {
                    0..grid.counts[k]
                } else {
                    at[k]..at[k] + 1
                }
            })
            .collect();
        let occupancy = source.occupancy_in(&ranges)?;
        // A free section needs no factor read (a store's factor chunks can be large).
        let factors = if occupancy.contains(&1) {
            meta.factors
                .iter()
                .enumerate()
                .map(|(k, f)| source.factor(k, &project(f, &ranges)))
                .collect::<Result<Vec<_>>>()?
        } else {
            Vec::new()
        };
        let local = GridShape::open(&ranges.iter().map(|r| r.len()).collect::<Vec<_>>());
        let shape = grid.over(axes).counts;
        let mut index = at.to_vec();
        let mut within = vec![0; grid.axes()];
        let mut labels = vec![0u16; shape.iter().product()];
        for (flat, label) in labels.iter_mut().enumerate() {
            grid.unflat_over(axes, flat, &mut index);
            for ((w, &i), r) in within.iter_mut().zip(&index).zip(&ranges) {
                *w = i - r.start;
            }
            if occupancy[local.flat(&within)] == 0 {
                continue;
            }
            *label = meta
                .factors
                .iter()
                .zip(&factors)
                .position(|(f, cells)| cells[local.flat_over(&f.axes, &within)] == 1)
                .map_or(UNKNOWN, |k| k as u16 + 1);
        }
        let names = meta
            .factors
            .iter()
            .map(|f| format!("{}--{}", f.a, f.b))
            .collect();
        Ok(Section::labelled(axes, shape, labels, names, at))
    }

    /// A section from its labels, its pairs' names and a held cell `at` (its values on
    /// `axes` are set to 0).
    pub fn labelled(
        axes: &[usize],
        shape: Vec<usize>,
        labels: Vec<u16>,
        names: Vec<String>,
        at: &[usize],
    ) -> Section {
        let mut at = at.to_vec();
        for &k in axes {
            at[k] = 0;
        }
        Section {
            axes: axes.to_vec(),
            shape,
            labels,
            names,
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

/// Refuses a section whose axes repeat or lie off the grid, or whose held cell is off it.
pub fn check_section(grid: &GridShape, axes: &[usize], at: &[usize]) -> Result<()> {
    let n = grid.axes();
    let mut seen = axes.to_vec();
    seen.sort_unstable();
    seen.dedup();
    if axes.is_empty() || seen.len() != axes.len() || seen.last().is_some_and(|&k| k >= n) {
        return Err(Error::Setting {
            setting: crate::Setting::Axes,
            message: format!(
                "{axes:?}: give distinct axis indices from 0 to {}",
                n.saturating_sub(1)
            ),
        });
    }
    if at.len() != n || at.iter().zip(&grid.counts).any(|(&i, &c)| i >= c) {
        return Err(Error::Config {
            location: "at".into(),
            message: format!("cell {at:?} is off the grid {:?}", grid.counts),
        });
    }
    Ok(())
}
