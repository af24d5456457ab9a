//! xacro descriptions, expanded by the `xacro-rs` crate (macros with default and block
//! parameters, properties, args, `${}` expressions, `if`/`unless`, `include`, `$(find)`,
//! `$(arg)`, `$(env)`, `$(optenv)`, `xacro.load_yaml`, `insert_block`). It was measured on the
//! descriptions in `../shared/robots`: it expands ur_description's UR5 and UR10; it stops
//! on franka_description's `xyz.split(' ')[1]` (a method call then an index) and on
//! panda_moveit_config's list comprehensions over `python.range`, which it reports with the
//! macro and file stack. `$(find NAME)` resolves through the same package index as
//! `package://` URIs.

use super::packages::PackageIndex;
use crate::{Error, Result};
use std::path::Path;
use xacro_rs::extensions::{CwdExtension, EnvExtension, FindExtension, OptEnvExtension};
use xacro_rs::XacroProcessor;

/// Whether `path` names a xacro file (`.xacro`, as in `ur5.xacro` or `panda.urdf.xacro`).
pub fn is_xacro(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("xacro"))
}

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

/// The URDF (or SRDF) text that `path` expands to with `args` (`name:=value` pairs).
pub fn expand(path: &Path, args: &[(String, String)], packages: &PackageIndex) -> Result<String> {
    // Read through the checked reader first: xacro-rs opens files itself, and a FIFO or a
    // device given as the description must be refused, not read.
    crate::files::read_text(path)?;
    let mut builder = XacroProcessor::builder()
        .clear_extensions()
        .with_extension(Box::new(FindExtension::with_search_paths(
            packages.packages.values().cloned().collect(),
        )))
        .with_extension(Box::new(EnvExtension))
        .with_extension(Box::new(OptEnvExtension::new()))
        .with_extension(Box::new(CwdExtension))
        .with_ros_yaml_units();
    for (k, v) in args {
        builder = builder.with_arg(k.clone(), v.clone());
    }
    builder.build().run(path).map_err(|e| Error::Urdf {
        path: path.into(),
        message: format!("xacro: {e}"),
    })
}
