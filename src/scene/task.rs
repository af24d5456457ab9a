//! The task file (TOML): which robot, which joints span the C-space and how finely, the safe
//! distance and point spacing, and which pairs are not checked.
//!
//! ```toml
//! robot = "double_turret.urdf"      # relative to the task file; or a .xacro file
//! xacro_args = { hand = "true" }     # arguments of a xacro robot
//! joint_limits = "joint_limits.yaml" # MoveIt's velocity and acceleration limits, optional
//! safe_distance = 0.005             # delta (m)
//! point_spacing = 0.005             # d_m (m)
//! sampling = "surface"              # or "volume"
//!
//! [[axis]]                          # C-space axes, in order
//! joint = "traverse1"
//! start = 0                         # degrees for revolute/continuous, metres for prismatic
//! end = 358                         # start and end default to the joint's limits
//! step = 2
//!
//! [joints]                          # other movable joints (default 0)
//! elevation3 = 10
//!
//! [collision]
//! disable = [["h1", "o4"]]
//! srdf = "double_turret.srdf"       # or a list; MoveIt's collision settings apply too
//! ```

use crate::geometry::Sampling;
use serde::Deserialize;
use std::collections::BTreeMap;

/// The task file as written, before it is checked against the robot.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskFile {
    /// The URDF or xacro file, relative to the task file; or `[[robot]]` entries
    /// ([`TaskFile::robots`] reads them, with the entry at fault named).
    pub robot: toml::Value,
    /// Obstacles placed in the world.
    #[serde(default)]
    pub obstacle: Vec<ObstacleSpec>,
    /// Arguments of a xacro robot (`arm_id = "panda"`).
    #[serde(default)]
    pub xacro_args: BTreeMap<String, String>,
    /// Folders searched for `package://` and `$(find)` (one, or a list), relative to the
    /// task file; searched before `--package-path` and `ROS_PACKAGE_PATH`.
    pub package_path: Option<OneOrMany>,
    /// A MoveIt `joint_limits.yaml`, relative to the task file: velocity and acceleration
    /// limits for time costs and motion profiles.
    pub joint_limits: Option<std::path::PathBuf>,
    /// The C-space axes in order.
    #[serde(default)]
    pub axis: Vec<AxisSpec>,
    /// The unit of revolute and continuous joints' values in this file, in CSV files and in
    /// queries: degrees (the default) or radians.
    #[serde(default)]
    pub angles: Angles,
    /// Values of the other movable joints, in task units.
    #[serde(default)]
    pub joints: BTreeMap<String, f64>,
    /// delta (m): a pair closer than this collides.
    pub safe_distance: f64,
    /// d_m (m): the sampling spacing of the point clouds.
    pub point_spacing: f64,
    /// Surface or volume sampling (default surface).
    #[serde(default = "default_sampling")]
    pub sampling: Sampling,
    /// Accept `safe_distance < sqrt(3)/2 * point_spacing`.
    #[serde(default)]
    pub allow_unsafe_spacing: bool,
    /// Pairs that are not checked.
    #[serde(default)]
    pub collision: CollisionSpec,
}

fn default_sampling() -> Sampling {
    Sampling::Surface
}

/// One `[[axis]]` entry: a grid `start:step:end`, inclusive of both ends.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisSpec {
    /// The URDF joint this axis drives.
    pub joint: String,
    /// First value (deg or m); by default the joint's lower limit (0 for a continuous
    /// joint).
    pub start: Option<f64>,
    /// Last value (deg or m), reached exactly; by default the joint's upper limit (for a
    /// continuous joint, one step short of a full turn, so that the axis wraps).
    pub end: Option<f64>,
    /// Step (deg or m), positive.
    pub step: f64,
}

/// The `[collision]` table.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CollisionSpec {
    /// Link pairs not checked; each entry must name exactly two links (checked on load, so
    /// that `["a", "b", "c"]` is refused rather than cut to a pair).
    #[serde(default)]
    pub disable: Vec<Vec<String>>,
    /// SRDF files (one, or a list) whose collision settings apply, relative to the task
    /// file; each may be xacro.
    pub srdf: Option<OneOrMany>,
}

/// The unit of angles in a task.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Angles {
    /// Degrees.
    #[default]
    Deg,
    /// Radians, as ROS writes them.
    Rad,
}

/// `robot = "file"` or `[[robot]]` tables.
#[derive(Debug, Clone)]
pub enum RobotField {
    /// One description.
    One(String),
    /// Several robots composed into one scene.
    Many(Vec<RobotSpec>),
}

/// A pose: `xyz` (m) and `rpy` (rad), as URDF's `<origin>`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pose {
    /// Position (m).
    #[serde(default)]
    pub xyz: [f64; 3],
    /// Roll, pitch, yaw (rad).
    #[serde(default)]
    pub rpy: [f64; 3],
}

/// One `[[robot]]` entry.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    /// The URDF or xacro file, relative to the task file.
    pub description: String,
    /// Put before each of its link and joint names (`left_`), so that two copies differ.
    #[serde(default)]
    pub prefix: String,
    /// Where its root link is in the world.
    #[serde(default)]
    pub base: Pose,
    /// Its SRDF files (link names without the prefix, as the robot's own SRDF has them).
    pub srdf: Option<OneOrMany>,
    /// Its xacro arguments.
    #[serde(default)]
    pub xacro_args: BTreeMap<String, String>,
}

/// One `[[obstacle]]` entry: a shape fixed in the world.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleSpec {
    /// Its link's name.
    pub name: String,
    /// `box`, `cylinder`, `sphere`, `capsule` or `mesh`.
    pub shape: String,
    /// A box's edge lengths (m).
    pub size: Option<[f64; 3]>,
    /// A cylinder's, sphere's or capsule's radius (m).
    pub radius: Option<f64>,
    /// A cylinder's or capsule's length along its z axis (m; a capsule's without its caps).
    pub length: Option<f64>,
    /// A mesh file, relative to the task file (or `package://`).
    pub file: Option<String>,
    /// A mesh's scale per axis.
    pub scale: Option<[f64; 3]>,
    /// Position (m).
    #[serde(default)]
    pub xyz: [f64; 3],
    /// Roll, pitch, yaw (rad).
    #[serde(default)]
    pub rpy: [f64; 3],
}

/// One file name or a list of them.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
pub enum OneOrMany {
    /// `srdf = "robot.srdf"`
    One(String),
    /// `srdf = ["arm.srdf", "hand.srdf"]`
    Many(Vec<String>),
}

impl OneOrMany {
    /// The names, in order.
    pub fn names(&self) -> Vec<&str> {
        match self {
            OneOrMany::One(s) => vec![s.as_str()],
            OneOrMany::Many(v) => v.iter().map(String::as_str).collect(),
        }
    }
}

impl TaskFile {
    /// The `robot` field: a file name or `[[robot]]` entries; an error names the field at
    /// fault (`robot[1]`) and says why. Read by hand because serde's untagged enums say only
    /// that nothing matched.
    pub fn robots(&self) -> Result<RobotField, (String, String)> {
        match &self.robot {
            toml::Value::String(s) => Ok(RobotField::One(s.clone())),
            toml::Value::Array(entries) => entries
                .iter()
                .enumerate()
                .map(|(i, e)| {
                    e.clone()
                        .try_into::<RobotSpec>()
                        .map_err(|err| (format!("robot[{i}]"), err.to_string().trim().to_string()))
                })
                .collect::<Result<Vec<_>, _>>()
                .map(RobotField::Many),
            other => Err((
                "robot".into(),
                format!(
                    "a {} : write `robot = \"robot.urdf\"` or [[robot]] entries",
                    other.type_str()
                ),
            )),
        }
    }

    /// Parses task-file text; the error message carries the line and column.
    pub fn parse(text: &str) -> Result<Self, String> {
        toml::from_str(text).map_err(|e| e.to_string())
    }
}
