//! Configurations given by users: `40,-10,160,16` on the command line, or a CSV file with
//! one configuration per row in task units. A header row, when there is one, names the
//! columns and decides their order (`time,elevation1,traverse1,...` is read by name, never by
//! position); without one the values are in task order.

use crate::{Error, Result};
use std::path::Path;

/// Parses `v1,v2,...`; every value must be a finite number.
pub fn parse_config(text: &str, location: &str) -> Result<Vec<f64>> {
    text.split(',')
        .map(|v| {
            let v = v.trim();
            match v.parse::<f64>() {
                Ok(x) if x.is_finite() => Ok(x),
                Ok(x) => Err(Error::Config {
                    location: location.into(),
                    message: format!("`{v}` ({x}) is not a finite number"),
                }),
                Err(_) => Err(Error::Config {
                    location: location.into(),
                    message: format!("`{v}` is not a number"),
                }),
            }
        })
        .collect()
}

/// A table of numbers: the header's names (if the first row is not all numbers) and the rows
/// with their line numbers. Blank lines and lines starting with `#` are skipped.
struct Table {
    header: Option<(usize, Vec<String>)>,
    rows: Vec<(usize, Vec<f64>)>,
}

fn parse_table(text: &str, source: &str) -> Result<Table> {
    let mut table = Table {
        header: None,
        rows: Vec::new(),
    };
    for (n, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let location = format!("{source} line {}", n + 1);
        // A row with a cell that is no number at all is the header; NaN or inf is a number,
        // refused below as not finite.
        let numeric = line.split(',').all(|c| c.trim().parse::<f64>().is_ok());
        if !numeric && table.rows.is_empty() && table.header.is_none() {
            let names = line.split(',').map(|c| c.trim().to_string()).collect();
            table.header = Some((n + 1, names));
            continue;
        }
        table.rows.push((n + 1, parse_config(line, &location)?));
    }
    if table.rows.is_empty() {
        return Err(Error::Config {
            location: source.into(),
            message: "no configuration in the file".into(),
        });
    }
    Ok(table)
}

/// The column of each axis (and of the time, when `time` may lead) from a header row.
fn columns(
    names: &[String],
    axes: &[&str],
    timed: bool,
    location: &str,
) -> Result<(Option<usize>, Vec<usize>)> {
    let err = |message: String| Error::Config {
        location: location.into(),
        message,
    };
    let mut time = None;
    let mut of_axis = vec![None; axes.len()];
    for (c, name) in names.iter().enumerate() {
        if timed && c == 0 && matches!(name.as_str(), "time" | "length") {
            time = Some(0);
            continue;
        }
        let Some(k) = axes.iter().position(|a| a == name) else {
            return Err(err(format!(
                "column {} `{name}` is not an axis of the task (axes: {}{})",
                c + 1,
                if timed {
                    "an optional leading `time`, then "
                } else {
                    ""
                },
                axes.join(", ")
            )));
        };
        if let Some(first) = of_axis[k] {
            return Err(err(format!(
                "axis `{name}` has two columns ({} and {})",
                first + 1,
                c + 1
            )));
        }
        of_axis[k] = Some(c);
    }
    let missing: Vec<&str> = axes
        .iter()
        .zip(&of_axis)
        .filter(|(_, c)| c.is_none())
        .map(|(a, _)| *a)
        .collect();
    if !missing.is_empty() {
        return Err(err(format!("no column for axis {}", missing.join(", "))));
    }
    Ok((time, of_axis.into_iter().map(Option::unwrap).collect()))
}

/// A path or a set of configurations from CSV text; `source` names it in errors.
pub fn parse_path(text: &str, source: &str, axes: &[&str]) -> Result<PathFile> {
    read_table(parse_table(text, source)?, source, axes, true)
}

fn read_table(table: Table, source: &str, axes: &[&str], timed: bool) -> Result<PathFile> {
    let (time, order, width) = match &table.header {
        Some((line, names)) => {
            let (time, order) = columns(names, axes, timed, &format!("{source} line {line}"))?;
            (time, order, names.len())
        }
        None => {
            let width = table.rows[0].1.len();
            let time = (timed && width == axes.len() + 1).then_some(0);
            let first = usize::from(time.is_some());
            (time, (first..first + axes.len()).collect(), width)
        }
    };
    let mut times = Vec::new();
    let mut configs = Vec::new();
    for (line, row) in &table.rows {
        if row.len() != width || width < axes.len() {
            return Err(Error::Config {
                location: format!("{source} line {line}"),
                message: format!(
                    "{} values, expected {}",
                    row.len(),
                    match (&table.header, time) {
                        (Some(_), _) => format!("{width}, one per column of the header"),
                        (None, Some(_)) =>
                            format!("{width}: the time, then {} axis values", axes.len()),
                        (None, None) => format!("{} axis values", axes.len()),
                    }
                ),
            });
        }
        if let Some(t) = time {
            times.push(row[t]);
        }
        configs.push(order.iter().map(|&c| row[c]).collect());
    }
    Ok(PathFile {
        times: time.map(|_| times),
        configs,
    })
}

/// Reads a CSV of configurations over `axes` (the task's axis names, in task order).
pub fn read_configs(path: &Path, axes: &[&str]) -> Result<Vec<Vec<f64>>> {
    let source = path.display().to_string();
    let text = crate::files::read_text(path)?;
    Ok(read_table(parse_table(&text, &source)?, &source, axes, false)?.configs)
}

/// Reads a table of numbers whose columns are not axes (a profile): the header's names and
/// the rows, each of the header's width.
pub fn read_rows(path: &Path) -> Result<(Vec<String>, Vec<Vec<f64>>)> {
    let source = path.display().to_string();
    let table = parse_table(&crate::files::read_text(path)?, &source)?;
    let header = table.header.map(|(_, names)| names).unwrap_or_default();
    let width = if header.is_empty() {
        table.rows[0].1.len()
    } else {
        header.len()
    };
    let mut rows = Vec::with_capacity(table.rows.len());
    for (line, row) in table.rows {
        if row.len() != width {
            return Err(Error::Config {
                location: format!("{source} line {line}"),
                message: format!("{} values, expected {width}", row.len()),
            });
        }
        rows.push(row);
    }
    Ok((header, rows))
}

/// A path read from a CSV.
#[derive(Debug, Clone, PartialEq)]
pub struct PathFile {
    /// The `time` (or `length`) column, when the file has one before the axis values.
    pub times: Option<Vec<f64>>,
    /// The configurations (task units, task order).
    pub configs: Vec<Vec<f64>>,
}

/// A path as `cspace plan --out` writes it: a header `time,<axis names>` (columns found by
/// name, in any order), or rows of an optional time then the axis values in task order.
pub fn read_path(path: &Path, axes: &[&str]) -> Result<PathFile> {
    let source = path.display().to_string();
    parse_path(&crate::files::read_text(path)?, &source, axes)
}

#[cfg(test)]
mod tests {
    use super::*;

    const AXES: [&str; 2] = ["t1", "e1"];

    #[test]
    fn header_is_optional_and_bad_cells_are_located() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("c.csv");
        std::fs::write(&p, "t1,e1\n40,-10\n\n# comment\n264, 0\n").unwrap();
        assert_eq!(
            read_configs(&p, &AXES).unwrap(),
            vec![vec![40.0, -10.0], vec![264.0, 0.0]]
        );
        std::fs::write(&p, "40,-10\n1,x\n").unwrap();
        let err = read_configs(&p, &AXES).unwrap_err().to_string();
        assert!(err.contains("line 2") && err.contains("`x`"), "{err}");
        std::fs::write(&p, "40,NaN\n").unwrap();
        let err = read_configs(&p, &AXES).unwrap_err().to_string();
        assert!(
            err.contains("line 1") && err.contains("not a finite"),
            "{err}"
        );
    }

    #[test]
    fn columns_are_mapped_by_name() {
        let p = parse_path("time,e1,t1\n0,-10,40\n1,0,264\n", "p.csv", &AXES).unwrap();
        assert_eq!(p.times, Some(vec![0.0, 1.0]));
        assert_eq!(p.configs, vec![vec![40.0, -10.0], vec![264.0, 0.0]]);
        let p = parse_path("0,40,-10\n", "p.csv", &AXES).unwrap();
        assert_eq!(p.configs, vec![vec![40.0, -10.0]]);
        for (text, needle) in [
            ("time,t1,e2\n0,1,2\n", "column 3 `e2` is not an axis"),
            ("time,t1,t1\n0,1,2\n", "axis `t1` has two columns (2 and 3)"),
            ("time,t1\n0,1\n", "no column for axis e1"),
            ("t1,e1\n0,1,2\n", "line 2: 3 values, expected 2"),
        ] {
            let e = parse_path(text, "p.csv", &AXES).unwrap_err().to_string();
            assert!(
                e.contains(needle) && e.contains("p.csv line"),
                "{text}: {e}"
            );
        }
    }
}
