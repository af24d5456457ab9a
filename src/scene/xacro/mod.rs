//! xacro descriptions, expanded by the workspace's `xacro` crate (`crates/xacro`), with its
//! errors as the library's [`Error::Xacro`] and the task's xacro arguments merged with the
//! command line's.

use super::packages::PackageIndex;
use crate::{Error, Result};
use std::path::Path;

pub use ::xacro::is_xacro;

/// A description's xacro arguments: those of its task entry, then the command line's, which
/// win where both name one.
pub fn merge_args(
    task: &std::collections::BTreeMap<String, String>,
    command_line: &[(String, String)],
) -> Vec<(String, String)> {
    let mut args: Vec<(String, String)> = task
        .iter()
        .filter(|(k, _)| !command_line.iter().any(|(o, _)| o == *k))
        .map(|(k, v)| (k.clone(), v.clone()))
        .collect();
    args.extend(command_line.iter().cloned());
    args
}

/// The URDF (or SRDF) text that `path` expands to with `args` (`name:=value` pairs), and the
/// messages the expansion printed (`xacro.warning`, includes that matched nothing).
pub fn expand_with_messages(
    path: &Path,
    args: &[(String, String)],
    packages: &PackageIndex,
) -> Result<(String, Vec<String>)> {
    ::xacro::expand_with_messages(path, args, packages).map_err(|f| Error::Xacro {
        path: f.file,
        line: f.line,
        message: f.message,
    })
}

/// The URDF (or SRDF) text that `path` expands to with `args` (`name:=value` pairs).
pub fn expand(path: &Path, args: &[(String, String)], packages: &PackageIndex) -> Result<String> {
    expand_with_messages(path, args, packages).map(|(text, _)| text)
}
