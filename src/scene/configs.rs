//! Configurations given by users: `40,-10,160,16` on the command line, or a CSV file with
//! one configuration per row (axis values in task order and task units, header optional).

use crate::{Error, Result};
use std::path::Path;

/// Parses `v1,v2,...`.
pub fn parse_config(text: &str, location: &str) -> Result<Vec<f64>> {
    text.split(',')
        .map(|v| {
            v.trim().parse::<f64>().map_err(|_| Error::Config {
                location: location.into(),
                message: format!("`{}` is not a number", v.trim()),
            })
        })
        .collect()
}

/// Reads a CSV of configurations. A first row that is not all numbers is a header; blank
/// lines and lines starting with `#` are skipped.
pub fn read_configs(path: &Path) -> Result<Vec<Vec<f64>>> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let mut configs = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let location = format!("{} line {}", path.display(), n + 1);
        match parse_config(line, &location) {
            Ok(c) => configs.push(c),
            Err(_) if configs.is_empty() && n == 0 => continue,
            Err(e) => return Err(e),
        }
    }
    if configs.is_empty() {
        return Err(Error::Config {
            location: path.display().to_string(),
            message: "no configuration in the file".into(),
        });
    }
    Ok(configs)
}

/// A path read from a CSV.
#[derive(Debug, Clone, PartialEq)]
pub struct PathFile {
    /// The first column, when the rows have one before the axis values (time or length).
    pub times: Option<Vec<f64>>,
    /// The configurations (task units).
    pub configs: Vec<Vec<f64>>,
}

/// A path as `cspace plan --out` writes it: per row an optional time (or length) column,
/// then `axes` axis values; a row of another width is an error naming its line.
pub fn read_path(path: &Path, axes: usize) -> Result<PathFile> {
    let rows = read_configs(path)?;
    let timed = rows.first().is_some_and(|r| r.len() == axes + 1);
    let mut times = Vec::new();
    let mut configs = Vec::new();
    for (k, row) in rows.into_iter().enumerate() {
        let expected = axes + usize::from(timed);
        if row.len() != expected {
            return Err(Error::Config {
                location: format!("{} row {}", path.display(), k + 1),
                message: format!(
                    "{} values, expected {axes} axis values{}",
                    row.len(),
                    if timed { " after the time" } else { "" }
                ),
            });
        }
        if timed {
            times.push(row[0]);
            configs.push(row[1..].to_vec());
        } else {
            configs.push(row);
        }
    }
    Ok(PathFile {
        times: timed.then_some(times),
        configs,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_is_optional_and_bad_cells_are_located() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("c.csv");
        std::fs::write(&p, "t1,e1\n40,-10\n\n# comment\n264, 0\n").unwrap();
        assert_eq!(
            read_configs(&p).unwrap(),
            vec![vec![40.0, -10.0], vec![264.0, 0.0]]
        );
        std::fs::write(&p, "40,-10\n1,x\n").unwrap();
        let err = read_configs(&p).unwrap_err().to_string();
        assert!(err.contains("line 2") && err.contains("`x`"), "{err}");
    }
}
