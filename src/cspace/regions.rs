//! A C-space read a region at a time, so that what reads one (a query, a section, a
//! comparison, a check, an export) holds a block of cells, not the grid: a C-space in memory
//! and a chunked store ([`crate::store::StoredCSpace`]) answer the same questions through
//! [`Regions`], and the functions here are written once against it.

use super::{combine_factors, CSpace, Comparison, FactorMeta, Meta, PairDifference};
use crate::grid::GridShape;
use crate::{Error, Result};
use std::ops::Range;
use std::path::Path;

/// Cells a block of a C-space in memory aims at: a few MiB, so that block-wise work on one
/// stays within a cache-friendly copy.
const BLOCK_CELLS: usize = 1 << 22;

/// A C-space whose cells are read a region (a box of cells, one range per axis) at a time.
pub trait Regions {
    /// How it was made: its axes, pairs and factors.
    fn meta(&self) -> &Meta;

    /// The occupancy's cells over `ranges` (one per axis), in C order over the ranges.
    fn occupancy_in(&self, ranges: &[Range<usize>]) -> Result<Vec<u8>>;

    /// Factor `k`'s cells over `ranges` (one per axis of the factor), in C order.
    fn factor(&self, k: usize, ranges: &[Range<usize>]) -> Result<Vec<u8>>;

    /// Boxes that tile the grid, in C order of their first cells, each small enough to hold
    /// in memory and cheap to read whole (a store's chunks).
    fn blocks(&self) -> Vec<Vec<Range<usize>>>;
}

/// Calls `row(start, at)` for each run of cells along the last axis of the box `ranges`, in
/// C order: `start` is the full index of the run's first cell, `at` its offset in the box.
pub(crate) fn rows(ranges: &[Range<usize>], mut row: impl FnMut(&[usize], usize)) {
    let n = ranges.len();
    if n == 0 || ranges.iter().any(|r| r.is_empty()) {
        return;
    }
    let length = ranges[n - 1].len();
    let mut index: Vec<usize> = ranges.iter().map(|r| r.start).collect();
    let mut at = 0;
    loop {
        row(&index, at);
        at += length;
        let mut k = n - 1;
        loop {
            if k == 0 {
                return;
            }
            k -= 1;
            index[k] += 1;
            if index[k] < ranges[k].end {
                break;
            }
            index[k] = ranges[k].start;
        }
    }
}

/// The cells of `cells` (C order over `counts`) within `ranges`, refused when the box leaves
/// the grid.
pub(crate) fn cut(counts: &[usize], cells: &[u8], ranges: &[Range<usize>]) -> Result<Vec<u8>> {
    check_box(counts, ranges)?;
    let shape = GridShape::open(counts);
    let length = ranges.last().map_or(1, |r| r.len());
    let mut out = vec![0u8; ranges.iter().map(|r| r.len()).product()];
    rows(ranges, |start, at| {
        let from = shape.flat(start);
        out[at..at + length].copy_from_slice(&cells[from..from + length]);
    });
    Ok(out)
}

/// Refuses a box that is not one range per axis within `counts`.
pub(crate) fn check_box(counts: &[usize], ranges: &[Range<usize>]) -> Result<()> {
    if ranges.len() != counts.len()
        || ranges
            .iter()
            .zip(counts)
            .any(|(r, &n)| r.start > r.end || r.end > n)
    {
        return Err(Error::Setting {
            setting: crate::Setting::Region,
            message: format!("{ranges:?} is not a box of the grid {counts:?}"),
        });
    }
    Ok(())
}

/// Boxes of whole leading-axis slabs of `counts`, about [`BLOCK_CELLS`] each.
fn slabs(counts: &[usize]) -> Vec<Vec<Range<usize>>> {
    let Some((&first, rest)) = counts.split_first() else {
        return Vec::new();
    };
    let per_index: usize = rest.iter().product::<usize>().max(1);
    let thickness = (BLOCK_CELLS / per_index).clamp(1, first.max(1));
    (0..first)
        .step_by(thickness)
        .map(|start| {
            std::iter::once(start..(start + thickness).min(first))
                .chain(rest.iter().map(|&n| 0..n))
                .collect()
        })
        .collect()
}

impl Regions for CSpace {
    fn meta(&self) -> &Meta {
        &self.meta
    }

    fn occupancy_in(&self, ranges: &[Range<usize>]) -> Result<Vec<u8>> {
        cut(&self.shape(), &self.occupancy, ranges)
    }

    fn factor(&self, k: usize, ranges: &[Range<usize>]) -> Result<Vec<u8>> {
        let (f, cells) = self
            .meta
            .factors
            .get(k)
            .zip(self.factors.get(k))
            .ok_or_else(|| Error::Setting {
                setting: crate::Setting::Factor,
                message: format!("the C-space has no factor {k}"),
            })?;
        let counts: Vec<usize> = f.axes.iter().map(|&a| self.meta.axes[a].count).collect();
        cut(&counts, cells, ranges)
    }

    fn blocks(&self) -> Vec<Vec<Range<usize>>> {
        slabs(&self.shape())
    }
}

/// The box of one cell.
fn at_cell(index: &[usize]) -> Vec<Range<usize>> {
    index.iter().map(|&i| i..i + 1).collect()
}

/// `ranges` (over all axes) on factor `f`'s axes.
pub(crate) fn project(f: &FactorMeta, ranges: &[Range<usize>]) -> Vec<Range<usize>> {
    f.axes.iter().map(|&k| ranges[k].clone()).collect()
}

/// Refuses an index that is not one grid index per axis.
pub(crate) fn check_index(meta: &Meta, index: &[usize]) -> Result<()> {
    let counts: Vec<usize> = meta.axes.iter().map(|a| a.count).collect();
    check_box(&counts, &at_cell(index))
}

/// Whether the cell at `index` (one grid index per axis) is occupied.
pub fn occupied(source: &dyn Regions, index: &[usize]) -> Result<bool> {
    check_index(source.meta(), index)?;
    Ok(source.occupancy_in(&at_cell(index))?[0] == 1)
}

/// The factors (indices into `meta.factors`) that mark the cell at `index`.
pub fn blocking(source: &dyn Regions, index: &[usize]) -> Result<Vec<usize>> {
    check_index(source.meta(), index)?;
    let ranges = at_cell(index);
    let mut found = Vec::new();
    for (k, f) in source.meta().factors.iter().enumerate() {
        if source.factor(k, &project(f, &ranges))?[0] == 1 {
            found.push(k);
        }
    }
    Ok(found)
}

/// Whether the cell at `index` is occupied, and the factors that mark it; refused when the
/// two disagree (the occupancy is the OR of the factors wherever there are factors).
pub fn cell_state(source: &dyn Regions, index: &[usize]) -> Result<(bool, Vec<usize>)> {
    let occupied = occupied(source, index)?;
    let by = blocking(source, index)?;
    let meta = source.meta();
    if !meta.factors.is_empty() && occupied == by.is_empty() {
        return Err(Error::Setting {
            setting: crate::Setting::CSpace,
            message: format!(
                "cell {index:?} is {} while its factors say {}: the C-space is inconsistent",
                if occupied { "occupied" } else { "free" },
                if by.is_empty() { "free" } else { "occupied" }
            ),
        });
    }
    Ok((occupied, by))
}

/// The factors' cells over the box `ranges`, combined: the occupancy they imply there.
/// Factors over the same axes are ORed as they are read, so that memory holds one region
/// per set of axes, not one per pair (two 6-axis arms have dozens of 6-axis pairs).
fn combined(source: &dyn Regions, ranges: &[Range<usize>]) -> Result<Vec<u8>> {
    let mut groups: Vec<(Vec<usize>, Vec<u8>)> = Vec::new();
    for (k, f) in source.meta().factors.iter().enumerate() {
        let cells = source.factor(k, &project(f, ranges))?;
        match groups.iter_mut().find(|(axes, _)| *axes == f.axes) {
            Some((_, group)) => {
                for (g, c) in group.iter_mut().zip(&cells) {
                    *g |= c;
                }
            }
            None => groups.push((f.axes.clone(), cells)),
        }
    }
    let views: Vec<(&[usize], &[u8])> = groups
        .iter()
        .map(|(a, c)| (a.as_slice(), c.as_slice()))
        .collect();
    let extent: Vec<usize> = ranges.iter().map(|r| r.len()).collect();
    Ok(combine_factors(&extent, &views))
}

/// What [`check`] counted.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Checked {
    /// Cells in the grid.
    pub cells: u64,
    /// Occupied cells.
    pub occupied: u64,
}

/// Reads every cell of `source` once and checks it: cells 0 or 1, the occupancy equal to
/// the OR of the factors (when there are factors), and the occupied count equal to the
/// metadata's. It reads a slab of whole blocks at a time (each block where a slab would be
/// too large); `progress(done, of)` is called after each. `path` names the C-space in
/// errors.
pub fn check(
    source: &dyn Regions,
    path: &Path,
    progress: &dyn Fn(usize, usize),
) -> Result<Checked> {
    let bad = |message: String| Error::CSpaceFile {
        path: path.into(),
        message,
    };
    let meta = source.meta();
    let blocks = passes(source);
    let mut occupied = 0u64;
    let mut cells = 0u64;
    for (done, ranges) in blocks.iter().enumerate() {
        let occupancy = source.occupancy_in(ranges)?;
        if occupancy.iter().any(|&c| c > 1) {
            return Err(bad("holds cells other than 0 and 1".into()));
        }
        if !meta.factors.is_empty() {
            let implied = combined(source, ranges)?;
            if let Some(at) = implied.iter().zip(&occupancy).position(|(a, b)| a != b) {
                let extent: Vec<usize> = ranges.iter().map(|r| r.len()).collect();
                let local = GridShape::open(&extent).unflat(at);
                let cell: Vec<usize> = local.iter().zip(ranges).map(|(i, r)| r.start + i).collect();
                return Err(bad(format!(
                    "its occupancy differs from the OR of its factors at cell {cell:?}"
                )));
            }
        }
        occupied += occupancy.iter().filter(|&&c| c == 1).count() as u64;
        cells += occupancy.len() as u64;
        progress(done + 1, blocks.len());
    }
    if occupied != meta.occupied_cells {
        return Err(bad(format!(
            "holds {occupied} occupied cells, its metadata says {}",
            meta.occupied_cells
        )));
    }
    Ok(Checked { cells, occupied })
}

/// Compares two C-spaces cell by cell, a slab or a block of the first at a time
/// (as [`check`] reads them); their axes must have the same values.
pub fn compare(first: &dyn Regions, second: &dyn Regions) -> Result<Comparison> {
    let (m1, m2) = (first.meta(), second.meta());
    if m1.axes.len() != m2.axes.len() || m1.axes.iter().zip(&m2.axes).any(|(a, b)| !a.same_grid(b))
    {
        return Err(Error::Mismatch {
            what: "compare".into(),
        });
    }
    let common: Vec<(usize, usize)> = m1
        .factors
        .iter()
        .enumerate()
        .filter_map(|(i, f)| {
            m2.factors
                .iter()
                .position(|g| g.a == f.a && g.b == f.b && g.axes == f.axes)
                .map(|j| (i, j))
        })
        .collect();
    let mut pairs: Vec<PairDifference> = common
        .iter()
        .map(|&(i, _)| PairDifference {
            a: m1.factors[i].a.clone(),
            b: m1.factors[i].b.clone(),
            only_first: 0,
            only_second: 0,
        })
        .collect();
    let mut comparison = Comparison {
        cells: 0,
        occupied_either: 0,
        only_first: 0,
        only_second: 0,
        pairs: Vec::new(),
    };
    for ranges in passes(first) {
        let (x, y) = (first.occupancy_in(&ranges)?, second.occupancy_in(&ranges)?);
        comparison.cells += x.len() as u64;
        let mut differing = Vec::new();
        for (at, (&p, &q)) in x.iter().zip(&y).enumerate() {
            comparison.occupied_either += u64::from(p == 1 || q == 1);
            if p != q {
                if p == 1 {
                    comparison.only_first += 1;
                } else {
                    comparison.only_second += 1;
                }
                differing.push(at);
            }
        }
        if differing.is_empty() || common.is_empty() {
            continue;
        }
        let extent: Vec<usize> = ranges.iter().map(|r| r.len()).collect();
        let local = GridShape::open(&extent);
        let mut index = vec![0; extent.len()];
        for (d, &(i, j)) in pairs.iter_mut().zip(&common) {
            let f = &m1.factors[i];
            let box_over = project(f, &ranges);
            let (a, b) = (first.factor(i, &box_over)?, second.factor(j, &box_over)?);
            for &at in &differing {
                local.unflat_into(at, &mut index);
                let cell = local.flat_over(&f.axes, &index);
                match (a[cell], b[cell]) {
                    (1, 0) => d.only_first += 1,
                    (0, 1) => d.only_second += 1,
                    _ => {}
                }
            }
        }
    }
    pairs.retain(|d| d.only_first + d.only_second > 0);
    comparison.pairs = pairs;
    Ok(comparison)
}

/// Writes the occupancy as `.npy` (uint8, C order) at `path`, atomically, a slab of whole
/// blocks at a time: memory holds one slab along the first axis, not the grid. The header is
/// written here because ndarray-npy writes an array it holds whole.
pub fn write_npy(source: &dyn Regions, path: &Path) -> Result<()> {
    use std::io::Write;
    let counts: Vec<usize> = source.meta().axes.iter().map(|a| a.count).collect();
    let slabs = slabs_of_blocks(source, &counts);
    let largest = slabs
        .iter()
        .map(|s| s.iter().map(|r| r.len() as u64).product::<u64>())
        .max()
        .unwrap_or(0);
    if let Some(free) = crate::files::available_memory() {
        if largest > free {
            return Err(Error::TooLarge {
                what: format!("writing {}", path.display()),
                estimate: format!("{largest} bytes for one slab of the grid's chunks"),
                limit: format!("{free} bytes of free memory"),
                advice: "store the C-space with chunks thinner along its first axis (--chunks)"
                    .into(),
            });
        }
    }
    let shape = counts.iter().map(|n| format!("{n}, ")).collect::<String>();
    let shape = if counts.len() == 1 {
        shape.trim_end().to_string()
    } else {
        shape.trim_end_matches(", ").to_string()
    };
    let mut header = format!("{{'descr': '|u1', 'fortran_order': False, 'shape': ({shape})}}");
    // NumPy pads the header with spaces so that the data starts at a multiple of 64 bytes.
    let unpadded = 10 + header.len() + 1;
    header.push_str(&" ".repeat(unpadded.next_multiple_of(64) - unpadded));
    header.push('\n');
    let header_length = u16::try_from(header.len()).map_err(|_| Error::Setting {
        setting: crate::Setting::Npy,
        message: "the grid has too many axes for a .npy header".into(),
    })?;
    crate::files::write_atomically(path, |file| {
        let mut out = std::io::BufWriter::new(file);
        out.write_all(b"\x93NUMPY\x01\x00")?;
        out.write_all(&header_length.to_le_bytes())?;
        out.write_all(header.as_bytes())?;
        for ranges in &slabs {
            let cells = source.occupancy_in(ranges).map_err(std::io::Error::other)?;
            out.write_all(&cells)?;
        }
        out.flush()
    })
}

/// Cells a pass over a C-space reads at once at most when it reads whole slabs.
const SLAB_CELLS: u64 = 1 << 26;

/// The boxes a pass over every cell reads in turn: the slabs of [`slabs_of_blocks`] while
/// they stay within [`SLAB_CELLS`] (a store's factor chunks span whole slabs, so a slab reads
/// each of them once, where a block at a time would decode each again for every block it
/// meets), the blocks otherwise.
fn passes(source: &dyn Regions) -> Vec<Vec<Range<usize>>> {
    let counts: Vec<usize> = source.meta().axes.iter().map(|a| a.count).collect();
    let slabs = slabs_of_blocks(source, &counts);
    if slabs
        .iter()
        .all(|s| s.iter().map(|r| r.len() as u64).product::<u64>() <= SLAB_CELLS)
    {
        slabs
    } else {
        source.blocks()
    }
}

/// Slabs along the first axis, each as thick as the blocks are there, so that each slab is
/// contiguous in C order and reads whole blocks.
fn slabs_of_blocks(source: &dyn Regions, counts: &[usize]) -> Vec<Vec<Range<usize>>> {
    let mut starts: Vec<usize> = source
        .blocks()
        .iter()
        .filter_map(|b| b.first().map(|r| r.start))
        .collect();
    starts.sort_unstable();
    starts.dedup();
    let first = counts.first().copied().unwrap_or(0);
    starts
        .iter()
        .enumerate()
        .map(|(k, &start)| {
            let end = starts.get(k + 1).copied().unwrap_or(first);
            std::iter::once(start..end)
                .chain(counts[1..].iter().map(|&n| 0..n))
                .collect()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_visit_a_box_in_c_order() {
        let mut seen = Vec::new();
        rows(&[1..3, 0..2, 2..5], |start, at| {
            seen.push((start.to_vec(), at))
        });
        assert_eq!(
            seen,
            vec![
                (vec![1, 0, 2], 0),
                (vec![1, 1, 2], 3),
                (vec![2, 0, 2], 6),
                (vec![2, 1, 2], 9)
            ]
        );
    }

    #[test]
    fn a_cut_equals_the_cells_picked_one_by_one() {
        let counts = [3, 4, 5];
        let cells: Vec<u8> = (0..60).map(|v| v as u8).collect();
        let ranges = [1..3, 1..4, 0..2];
        let got = cut(&counts, &cells, &ranges).unwrap();
        let shape = GridShape::open(&counts);
        let mut want = Vec::new();
        for i in ranges[0].clone() {
            for j in ranges[1].clone() {
                for k in ranges[2].clone() {
                    want.push(cells[shape.flat(&[i, j, k])]);
                }
            }
        }
        assert_eq!(got, want);
    }

    #[test]
    fn a_box_off_the_grid_is_refused() {
        let cells = vec![0u8; 12];
        assert!(cut(&[3, 4], &cells, &[0..3, 2..5]).is_err());
        assert!(cut(&[3, 4], &cells, std::slice::from_ref(&(0..3))).is_err());
    }

    #[test]
    fn the_npy_written_a_slab_at_a_time_is_what_ndarray_npy_writes() {
        use ndarray_npy::WriteNpyExt;
        let dir = tempfile::tempdir().unwrap();
        for counts in [vec![5], vec![3, 4], vec![7, 1, 300], vec![2, 3, 4, 5, 6]] {
            let cells: Vec<u8> = (0..counts.iter().product::<usize>())
                .map(|v| u8::from(v % 3 == 0))
                .collect();
            let array =
                ndarray::ArrayD::from_shape_vec(ndarray::IxDyn(&counts), cells.clone()).unwrap();
            let mut want = Vec::new();
            array.write_npy(&mut want).unwrap();
            let mut cspace = crate::testutil::cspace_of(&counts);
            cspace.occupancy = cells;
            let path = dir.path().join("o.npy");
            write_npy(&cspace, &path).unwrap();
            assert_eq!(std::fs::read(&path).unwrap(), want, "{counts:?}");
        }
    }

    #[test]
    fn slabs_tile_the_grid() {
        let counts = [7, 1 << 20];
        let all = slabs(&counts);
        assert_eq!(all.len(), 2);
        assert_eq!(all[0][0], 0..4);
        assert_eq!(all[1][0], 4..7);
        assert!(all.iter().all(|b| b[1] == (0..1 << 20)));
    }
}
