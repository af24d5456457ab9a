//! ROS packages found on the file system, for `package://` URIs and `$(find)`: the `xacro`
//! crate's index, which cspace's mesh and SRDF paths share.

pub use ::xacro::packages::*;
