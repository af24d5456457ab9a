//! The section options of `render slice` and `render volume`: `--axes 1,2` (1-based axis
//! numbers) and `--at 3=160,4=16` (the held axes' grid values), parsed into what
//! [`crate::render::Section::new`] takes. Command-line syntax, so the binary's.

use crate::scene::GridAxis;
use crate::{Error, Result};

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
