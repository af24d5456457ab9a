//! Indices of an n-D grid: C order (the last axis fastest) between a cell's per-axis indices
//! and its place in a flat array, indices over a subset of the axes (a pair's factor, a
//! section), and steps that wrap on a circular axis. Every array of cells in cspace (the
//! occupancy, factors, sections, the planners' grids) is laid out by [`GridShape`].

/// The cells per axis of a grid, and which axes are full circles (their last cell neighbours
/// their first).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct GridShape {
    /// Cells per axis.
    pub counts: Vec<usize>,
    /// Whether each axis wraps.
    pub wraps: Vec<bool>,
}

impl GridShape {
    /// A grid of `counts` cells per axis, none wrapping.
    pub fn open(counts: &[usize]) -> Self {
        GridShape {
            counts: counts.to_vec(),
            wraps: vec![false; counts.len()],
        }
    }

    /// The number of axes.
    pub fn axes(&self) -> usize {
        self.counts.len()
    }

    /// The number of cells.
    pub fn cells(&self) -> usize {
        self.counts.iter().product()
    }

    /// The flat index of the cell at `index` (one index per axis).
    pub fn flat(&self, index: &[usize]) -> usize {
        index
            .iter()
            .zip(&self.counts)
            .fold(0, |flat, (&i, &n)| flat * n + i)
    }

    /// The per-axis indices of flat index `flat`.
    pub fn unflat(&self, flat: usize) -> Vec<usize> {
        let mut index = vec![0; self.axes()];
        self.unflat_into(flat, &mut index);
        index
    }

    /// Writes the per-axis indices of `flat` into `index`.
    pub fn unflat_into(&self, mut flat: usize, index: &mut [usize]) {
        for (i, &n) in index.iter_mut().zip(&self.counts).rev() {
            *i = flat % n;
            flat /= n;
        }
    }

    /// The flat index, over the sub-grid of `axes` (ascending indices into this grid's axes,
    /// as a pair factor's), of the cell of the full grid at `index`.
    pub fn flat_over(&self, axes: &[usize], index: &[usize]) -> usize {
        axes.iter()
            .fold(0, |flat, &k| flat * self.counts[k] + index[k])
    }

    /// Per axis of this grid, how far apart in the flat array of the sub-grid over `axes`
    /// neighbouring cells along that axis lie: 0 for an axis the sub-grid does not span. The
    /// sub-grid's flat index of a cell is its indices times these, summed.
    pub fn strides_over(&self, axes: &[usize]) -> Vec<usize> {
        let mut strides = vec![0; self.axes()];
        let mut stride = 1;
        for &k in axes.iter().rev() {
            strides[k] = stride;
            stride *= self.counts[k];
        }
        strides
    }

    /// Sets `index` on `axes` to the cell at `flat` of the sub-grid over `axes`, leaving
    /// the other axes as they are: a section's cell within the full grid.
    pub fn unflat_over(&self, axes: &[usize], mut flat: usize, index: &mut [usize]) {
        for &k in axes.iter().rev() {
            index[k] = flat % self.counts[k];
            flat /= self.counts[k];
        }
    }

    /// The sub-grid over `axes`.
    pub fn over(&self, axes: &[usize]) -> GridShape {
        GridShape {
            counts: axes.iter().map(|&k| self.counts[k]).collect(),
            wraps: axes.iter().map(|&k| self.wraps[k]).collect(),
        }
    }

    /// Index `i` moved by `d` cells along axis `k`: around the circle on a wrapping axis,
    /// `None` past either end of another.
    pub fn step(&self, k: usize, i: usize, d: i64) -> Option<usize> {
        let n = self.counts[k] as i64;
        let v = i as i64 + d;
        if self.wraps[k] {
            Some(v.rem_euclid(n) as usize)
        } else {
            (0..n).contains(&v).then_some(v as usize)
        }
    }

    /// How many cells apart indices `a` and `b` are along axis `k`, the short way round on
    /// a wrapping axis.
    pub fn separation(&self, k: usize, a: usize, b: usize) -> usize {
        let d = a.abs_diff(b);
        if self.wraps[k] {
            d.min(self.counts[k] - d)
        } else {
            d
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flat_and_unflat_are_inverse_in_c_order() {
        let shape = GridShape::open(&[3, 4, 5]);
        assert_eq!(shape.cells(), 60);
        assert_eq!(shape.flat(&[0, 0, 1]), 1);
        assert_eq!(shape.flat(&[0, 1, 0]), 5);
        assert_eq!(shape.flat(&[1, 0, 0]), 20);
        for flat in 0..shape.cells() {
            assert_eq!(shape.flat(&shape.unflat(flat)), flat);
        }
    }

    #[test]
    fn indices_over_some_axes_are_the_sub_grids() {
        let shape = GridShape::open(&[3, 4, 5]);
        let axes = [0, 2];
        let sub = shape.over(&axes);
        let mut index = vec![2, 3, 0];
        for flat in 0..sub.cells() {
            shape.unflat_over(&axes, flat, &mut index);
            assert_eq!(index[1], 3, "the other axes stay");
            assert_eq!(shape.flat_over(&axes, &index), flat);
            let strides = shape.strides_over(&axes);
            assert_eq!(strides[1], 0);
            let by_strides: usize = index.iter().zip(&strides).map(|(i, s)| i * s).sum();
            assert_eq!(by_strides, flat);
            assert_eq!(sub.flat(&[index[0], index[2]]), flat);
        }
    }

    #[test]
    fn steps_wrap_only_on_circular_axes() {
        let shape = GridShape {
            counts: vec![4, 4],
            wraps: vec![true, false],
        };
        assert_eq!(shape.step(0, 0, -1), Some(3));
        assert_eq!(shape.step(0, 3, 1), Some(0));
        assert_eq!(shape.step(1, 0, -1), None);
        assert_eq!(shape.step(1, 3, 1), None);
        assert_eq!(shape.step(1, 2, 1), Some(3));
        assert_eq!(shape.separation(0, 0, 3), 1);
        assert_eq!(shape.separation(1, 0, 3), 3);
    }
}
