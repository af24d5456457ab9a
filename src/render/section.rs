//! A section of a C-space: some axes free, the others held at grid values, each cell
//! labelled free or with the first pair (in pair order) whose factor blocks it.

use crate::cspace::CSpace;
use crate::scene::GridAxis;
use crate::{Error, Result};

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

fn bad(location: &str, message: String) -> Error {
    Error::Config {
        location: location.into(),
        message,
    }
}

/// `1,2` (1-based axis numbers) into axis indices: `count` distinct axes of `axes`.
pub fn parse_axes(text: &str, axes: &[GridAxis], count: usize) -> Result<Vec<usize>> {
    let picked: Vec<usize> = text
        .split(',')
        .map(|v| {
            let k: usize = v
                .trim()
                .parse()
                .map_err(|_| bad("--axes", format!("`{v}` is not an axis number")))?;
            if (1..=axes.len()).contains(&k) {
                Ok(k - 1)
            } else {
                Err(bad(
                    "--axes",
                    format!("axis {k} does not exist (1 to {})", axes.len()),
                ))
            }
        })
        .collect::<Result<_>>()?;
    let mut unique = picked.clone();
    unique.sort_unstable();
    unique.dedup();
    if picked.len() != count || unique.len() != count {
        return Err(bad(
            "--axes",
            format!(
                "give {count} different axes, e.g. 1,2{}",
                if count == 3 { ",3" } else { "" }
            ),
        ));
    }
    Ok(picked)
}

/// `3=160,4=16` into a full grid index: every axis outside `free` given an on-grid value.
pub fn parse_at(text: &str, axes: &[GridAxis], free: &[usize]) -> Result<Vec<usize>> {
    let mut index: Vec<Option<usize>> = (0..axes.len())
        .map(|k| free.contains(&k).then_some(0))
        .collect();
    for item in text.split(',').filter(|t| !t.trim().is_empty()) {
        let (k, v) = item
            .split_once('=')
            .ok_or_else(|| bad("--at", format!("`{item}`: write axis=value, e.g. 3=160")))?;
        let k: usize = k
            .trim()
            .parse()
            .ok()
            .filter(|k| (1..=axes.len()).contains(k))
            .ok_or_else(|| {
                bad(
                    "--at",
                    format!("`{k}` is not an axis (1 to {})", axes.len()),
                )
            })?;
        let axis = &axes[k - 1];
        if !free.contains(&(k - 1)) && index[k - 1].is_some() {
            return Err(bad(
                "--at",
                format!("axis {k} ({}) is given twice", axis.joint),
            ));
        }
        if free.contains(&(k - 1)) {
            return Err(bad(
                "--at",
                format!("axis {k} ({}) is one of the section's own axes", axis.joint),
            ));
        }
        let v: f64 = v
            .trim()
            .parse()
            .map_err(|_| bad("--at", format!("`{v}` is not a number")))?;
        let i = axis.index_of(v).ok_or_else(|| {
            bad(
                "--at",
                format!(
                    "{} = {v} is not on the grid {}:{}:{}",
                    axis.joint,
                    axis.start,
                    axis.step,
                    axis.value(axis.count - 1)
                ),
            )
        })?;
        index[k - 1] = Some(i);
    }
    let missing: Vec<String> = index
        .iter()
        .enumerate()
        .filter(|(_, i)| i.is_none())
        .map(|(k, _)| format!("{}={}", k + 1, axes[k].joint))
        .collect();
    if !missing.is_empty() {
        return Err(bad(
            "--at",
            format!("give a value for every other axis: {}", missing.join(", ")),
        ));
    }
    Ok(index.into_iter().map(|i| i.unwrap_or(0)).collect())
}

impl Section {
    /// The section of `cspace` over `axes` through the grid index `at` (its values on
    /// `axes` are ignored).
    pub fn new(cspace: &CSpace, axes: &[usize], at: &[usize]) -> Section {
        let grid = &cspace.meta.axes;
        let shape: Vec<usize> = axes.iter().map(|&k| grid[k].count).collect();
        let cells: usize = shape.iter().product();
        let mut index = at.to_vec();
        let mut labels = vec![0u16; cells];
        for (flat, label) in labels.iter_mut().enumerate() {
            let mut rest = flat;
            for (&k, &n) in axes.iter().zip(&shape).rev() {
                index[k] = rest % n;
                rest /= n;
            }
            if cspace.occupancy[cspace.flat_index(&index)] == 0 {
                continue;
            }
            *label = cspace
                .meta
                .factors
                .iter()
                .zip(&cspace.factors)
                .position(|(f, cells)| {
                    let i = f.axes.iter().fold(0, |i, &k| i * grid[k].count + index[k]);
                    cells[i] == 1
                })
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
        let flat = index
            .iter()
            .zip(&self.shape)
            .fold(0, |flat, (&i, &n)| flat * n + i);
        self.labels[flat]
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Unit;

    fn axes() -> Vec<GridAxis> {
        vec![
            GridAxis::new("t1", Unit::Degree, 0.0, 358.0, 2.0),
            GridAxis::new("e1", Unit::Degree, -10.0, 60.0, 2.0),
            GridAxis::new("t2", Unit::Degree, 0.0, 358.0, 2.0),
        ]
    }

    #[test]
    fn held_axes_are_parsed_onto_the_grid() {
        let a = axes();
        assert_eq!(parse_axes("3, 1", &a, 2).unwrap(), vec![2, 0]);
        assert_eq!(parse_at("2=16", &a, &[0, 2]).unwrap(), vec![0, 13, 0]);
        let message = |r: Result<Vec<usize>>| r.unwrap_err().to_string();
        assert!(message(parse_at("", &a, &[0, 2])).contains("2=e1"));
        assert!(message(parse_at("2=17", &a, &[0, 2])).contains("not on the grid"));
        assert!(message(parse_at("1=4", &a, &[0, 2])).contains("section's own axes"));
        assert!(message(parse_at("9=4", &a, &[0, 2])).contains("not an axis"));
        assert!(message(parse_axes("1,1", &a, 2)).contains("different axes"));
        assert!(message(parse_axes("1,4", &a, 2)).contains("does not exist"));
    }
}
