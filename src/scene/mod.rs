//! Scene: everything read from the user's files and checked — the robot (URDF, meshes), the
//! task (axes, joint values, delta, d_m), the disabled pairs (task file, SRDF) — turned into
//! bodies with point clouds and the list of body pairs to check.
//!
//! [`Scene::load`] is the one entry point; every later stage takes a [`Scene`].

mod check;
mod compose;
mod configs;
pub mod describe;
pub mod example;
mod limits;
mod mesh;
pub mod packages;
pub(crate) mod sane;
pub mod srdf;
mod task;
mod urdf;
mod urdf_check;
pub mod xacro;

use check::{choose_pairs, sample_bodies, Checker};
pub use configs::{parse_config, parse_path, read_configs, read_path, read_rows, PathFile};
pub use mesh::{load_mesh, write_stl};
pub(crate) use mesh::{parse_collada, parse_obj, parse_stl};
pub(crate) use urdf::{load_urdf, PlacedShape, RobotModel};

use crate::geometry::Sampling;
use crate::kinematics::KinematicTree;
use crate::{Error, Result};
use glam::{DAffine3, DVec3};
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};
use task::TaskFile;

/// Unit of an axis's values in task files, metadata and queries.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Unit {
    /// Degrees (revolute and continuous joints, the default); radians inside.
    #[serde(rename = "deg")]
    Degree,
    /// Radians (revolute and continuous joints, with `angles = "rad"`).
    #[serde(rename = "rad")]
    Radian,
    /// Metres (prismatic joints).
    #[serde(rename = "m")]
    Metre,
}

impl Unit {
    /// A full turn in this unit, for angles.
    pub fn turn(self) -> Option<f64> {
        match self {
            Unit::Degree => Some(360.0),
            Unit::Radian => Some(std::f64::consts::TAU),
            Unit::Metre => None,
        }
    }

    /// Its symbol in files and labels.
    pub fn name(self) -> &'static str {
        match self {
            Unit::Degree => "deg",
            Unit::Radian => "rad",
            Unit::Metre => "m",
        }
    }

    /// A value in this unit from internal units (rad or m).
    pub fn from_internal(self, v: f64) -> f64 {
        match self {
            Unit::Degree => v.to_degrees(),
            Unit::Radian | Unit::Metre => v,
        }
    }
}

/// One C-space axis: a joint and its grid `start:step:end`, inclusive of both ends.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GridAxis {
    /// The joint's URDF name.
    pub joint: String,
    /// Unit of `start`, `end`, `step`.
    pub unit: Unit,
    /// First value.
    pub start: f64,
    /// Last value asked for; the last grid value is `start + (count - 1) * step`.
    pub end: f64,
    /// Step between values.
    pub step: f64,
    /// Number of values.
    pub count: usize,
    /// Whether the axis is a full circle, so that the last value neighbours the first.
    pub wraps: bool,
}

impl GridAxis {
    /// Builds an axis, counting the values from `start` up to `end`.
    pub fn new(joint: &str, unit: Unit, start: f64, end: f64, step: f64) -> Self {
        // The tolerance keeps 0:0.1:1 at 11 values despite 1/0.1 rounding to 9.999...
        let count = ((end - start) / step + 1e-9).floor() as usize + 1;
        let wraps = unit
            .turn()
            .is_some_and(|turn| ((count as f64) * step - turn).abs() < 1e-9 * turn);
        GridAxis {
            joint: joint.to_string(),
            unit,
            start,
            end,
            step,
            count,
            wraps,
        }
    }

    /// Whether `other` has the same values: the same joint, unit, start, step and count.
    /// Its written `end` may differ: `compute --step 3` over `0:358` keeps the task's 358 and
    /// has 357 last, as a task written `0:3:357` does.
    pub fn same_grid(&self, other: &GridAxis) -> bool {
        self.joint == other.joint
            && self.unit == other.unit
            && self.start == other.start
            && self.step == other.step
            && self.count == other.count
            && self.wraps == other.wraps
    }

    /// The `i`-th value in task units.
    pub fn value(&self, i: usize) -> f64 {
        self.start + i as f64 * self.step
    }

    /// A circular axis's period (task units): its values cover the turn once.
    pub fn period(&self) -> Option<f64> {
        self.wraps.then_some(self.count as f64 * self.step)
    }

    /// A task-unit value in internal units (rad or m).
    pub fn to_internal(&self, v: f64) -> f64 {
        match self.unit {
            Unit::Degree => v.to_radians(),
            Unit::Radian | Unit::Metre => v,
        }
    }

    /// The index of the grid value equal to `v` (to a millionth of a step), if there is one.
    pub fn index_of(&self, v: f64) -> Option<usize> {
        let mut k = (v - self.start) / self.step;
        if self.wraps {
            k = k.rem_euclid(self.count as f64);
            if (k - self.count as f64).abs() < 1e-6 {
                k = 0.0;
            }
        }
        let i = k.round();
        ((k - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < self.count).then_some(i as usize)
    }

    /// The index of the grid value nearest `v` (around the circle on a circular axis,
    /// clamped to the ends on another).
    pub fn nearest_index(&self, v: f64) -> usize {
        let k = ((v - self.start) / self.step).round();
        if self.wraps {
            k.rem_euclid(self.count as f64) as usize % self.count
        } else {
            k.clamp(0.0, (self.count - 1) as f64) as usize
        }
    }
}

/// A link with collision geometry, sampled into a point cloud in the link's frame.
#[derive(Debug, Clone)]
pub struct Body {
    /// The link's name.
    pub name: String,
    /// The link's index in the kinematic tree.
    pub link: usize,
    /// Samples of every collision shape, in the link's frame.
    pub points: Vec<DVec3>,
    /// The collision shapes, in the link's frame.
    pub shapes: Vec<PlacedShape>,
    /// The C-space axes that move the body in the world (empty for fixed bodies).
    pub axes: Vec<usize>,
}

impl Body {
    /// Whether some axis moves the body (the paper's MPC as opposed to FPC).
    pub fn is_moving(&self) -> bool {
        !self.axes.is_empty()
    }
}

/// Two bodies that are checked against each other.
#[derive(Debug, Clone, PartialEq)]
pub struct Pair {
    /// First body (index into [`Scene::bodies`]).
    pub a: usize,
    /// Second body.
    pub b: usize,
    /// The axes that change the two bodies' relative pose: the pair's occupancy depends on
    /// these alone.
    pub axes: Vec<usize>,
    /// The two bodies' nearest common ancestor link: the pair is checked in its frame, so
    /// that the decision depends, to the last bit, on the pair's own axes alone.
    pub frame: usize,
    /// Joints from `frame` down to body `a`'s link.
    pub path_a: Vec<usize>,
    /// Joints from `frame` down to body `b`'s link.
    pub path_b: Vec<usize>,
    /// SHA-256 of everything the pair's decision depends on: the two clouds, the joints on
    /// the paths, the pair's axes and delta. A factor computed for an equal hash is reusable.
    pub hash: String,
}

/// A checked pair by its bodies' names: how every output and message names a pair. Written
/// `a--b` (the form of the factors' names in files and stores, since body names may hold a
/// single `-`); Python takes it as the tuple `(a, b)`, JSON as `[a, b]`.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize)]
#[serde(into = "[String; 2]")]
pub struct PairName {
    /// The first body.
    pub a: String,
    /// The second body.
    pub b: String,
}

impl std::fmt::Display for PairName {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}--{}", self.a, self.b)
    }
}

impl From<PairName> for [String; 2] {
    fn from(name: PairName) -> [String; 2] {
        [name.a, name.b]
    }
}

impl From<[String; 2]> for PairName {
    fn from([a, b]: [String; 2]) -> PairName {
        PairName { a, b }
    }
}

/// Why a pair of bodies is not checked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SkipReason {
    /// Parent and child of one joint, as in MoveIt.
    Adjacent,
    /// Disabled by the task file or the SRDF.
    Disabled,
    /// No axis changes their relative pose (two fixed bodies, say).
    Static,
}

/// Options for [`Scene::load`] that do not come from the task file.
#[derive(Debug, Clone, Default)]
pub struct LoadOptions {
    /// Directories searched for `package://` URIs before `ROS_PACKAGE_PATH`.
    pub package_paths: Vec<PathBuf>,
    /// Replaces the axes' steps: one value for every axis, or one per axis.
    pub steps: Option<Vec<f64>>,
    /// Replaces the task's `point_spacing` (m).
    pub point_spacing: Option<f64>,
    /// The most points the clouds may have; by default what half the available memory holds.
    pub max_points: Option<u64>,
    /// xacro arguments (`name`, `value`), over the task's `xacro_args`.
    pub xacro_args: Vec<(String, String)>,
}

/// A checked task: bodies with point clouds, the grid, and the pairs to check.
#[derive(Debug, Clone)]
pub struct Scene {
    /// The task file.
    task_path: PathBuf,
    /// The robot's name in the URDF.
    robot_name: String,
    /// Links and joints.
    tree: KinematicTree,
    /// Links with collision geometry, in URDF order.
    bodies: Vec<Body>,
    /// The C-space axes, in task order.
    axes: Vec<GridAxis>,
    /// For each axis, the index of its joint.
    axis_joints: Vec<usize>,
    /// Every joint's value when no axis moves it (internal units, mimics not yet applied).
    base_joint_values: Vec<f64>,
    /// delta (m).
    safe_distance: f64,
    /// d_m (m).
    point_spacing: f64,
    /// How bodies were sampled.
    sampling: Sampling,
    /// Pairs to check: moving against fixed first, then moving against moving (the order of
    /// the paper's Algorithm 1).
    pairs: Vec<Pair>,
    /// Pairs not checked, and why.
    skipped: Vec<(usize, usize, SkipReason)>,
    /// The links of the task's `[[obstacle]]` entries.
    obstacles: Vec<String>,
    /// SHA-256 of everything that determines the C-space.
    input_hash: String,
    /// Every file the scene was read from: the task, the robot, its meshes, the SRDF. An
    /// output must be none of them.
    input_files: Vec<PathBuf>,
    /// What the SRDF files say (their groups and other elements that do not bear on
    /// collision are counted in `ignored`).
    srdf: srdf::Srdf,
    /// Each axis's velocity limit (task units per second), where its joint has one: from the
    /// task's `joint_limits` file, else the URDF's `<limit velocity>`.
    axis_velocities: Vec<Option<f64>>,
    /// Each axis's acceleration limit (task units per second squared), where the task's
    /// `joint_limits` file gives one.
    axis_accelerations: Vec<Option<f64>>,
}

/// A scene is read through accessors: its input hash and its pairs' hashes are computed from
/// everything else once, when it is loaded, so nothing may change it afterwards.
impl Scene {
    /// The task file (or what stands for it, `<dict>` from Python).
    pub fn task_path(&self) -> &Path {
        &self.task_path
    }

    /// The robot's (or the composed scene's) name.
    pub fn robot_name(&self) -> &str {
        &self.robot_name
    }

    /// The kinematic tree.
    pub fn tree(&self) -> &KinematicTree {
        &self.tree
    }

    /// The bodies: links with collision geometry and obstacles.
    pub fn bodies(&self) -> &[Body] {
        &self.bodies
    }

    /// The grid's axes, in task order.
    pub fn axes(&self) -> &[GridAxis] {
        &self.axes
    }

    /// Each axis's joint (index into the tree's joints).
    pub fn axis_joints(&self) -> &[usize] {
        &self.axis_joints
    }

    /// Every joint's value where no axis drives it (internal units).
    pub fn base_joint_values(&self) -> &[f64] {
        &self.base_joint_values
    }

    /// The safe distance delta (m).
    pub fn safe_distance(&self) -> f64 {
        self.safe_distance
    }

    /// The point spacing d_m (m).
    pub fn point_spacing(&self) -> f64 {
        self.point_spacing
    }

    /// How the point clouds are sampled.
    pub fn sampling(&self) -> Sampling {
        self.sampling
    }

    /// The checked pairs.
    pub fn pairs(&self) -> &[Pair] {
        &self.pairs
    }

    /// The same scene checking `pairs` instead (their hashes computed), for a probe over other
    /// pairs than the task's (the collision matrix samples every pair of bodies).
    pub(crate) fn with_pairs(&self, pairs: Vec<Pair>) -> Scene {
        let mut probe = self.clone();
        probe.pairs = pairs;
        probe.hash_pairs();
        probe
    }

    /// Whether body `body` is one of the task's `[[obstacle]]` entries rather than a robot's
    /// link.
    pub fn is_obstacle(&self, body: usize) -> bool {
        self.obstacles.contains(&self.bodies[body].name)
    }

    /// The pairs not checked, and why.
    pub fn skipped(&self) -> &[(usize, usize, SkipReason)] {
        &self.skipped
    }

    /// SHA-256 of everything the C-space depends on.
    pub fn input_hash(&self) -> &str {
        &self.input_hash
    }

    /// Every file read.
    pub fn input_files(&self) -> &[PathBuf] {
        &self.input_files
    }

    /// What the SRDFs said.
    pub fn srdf(&self) -> &srdf::Srdf {
        &self.srdf
    }

    /// Each axis's velocity limit (task units per second), where the description gives one.
    pub fn axis_velocities(&self) -> &[Option<f64>] {
        &self.axis_velocities
    }

    /// Each axis's acceleration limit (task units per second squared), where given.
    pub fn axis_accelerations(&self) -> &[Option<f64>] {
        &self.axis_accelerations
    }
}

/// The robot a task describes, loaded: one URDF or xacro file, or the scene composed from
/// its `[[robot]]` and `[[obstacle]]` entries.
struct LoadedRobot {
    model: RobotModel,
    /// The description file (the task itself for a composed scene).
    path: PathBuf,
    /// Every description file read.
    files: Vec<PathBuf>,
    /// The composed robots' own SRDFs.
    srdfs: Vec<compose::PrefixedSrdf>,
}

fn load_robot(
    task: &TaskFile,
    robots: &task::RobotField,
    task_path: &Path,
    packages: &packages::PackageIndex,
    xacro_args: &[(String, String)],
    options: &LoadOptions,
) -> Result<LoadedRobot> {
    let dir = task_path.parent().unwrap_or(Path::new("."));
    if let task::RobotField::One(name) = robots {
        if task.obstacle.is_empty() {
            let robot_path = dir.join(name);
            if !robot_path.exists() {
                return Err(Error::TaskField {
                    path: task_path.into(),
                    field: "robot".into(),
                    message: format!("no such file `{}`", robot_path.display()),
                });
            }
            return Ok(LoadedRobot {
                model: load_urdf(&robot_path, packages, xacro_args)?,
                path: robot_path.clone(),
                files: vec![robot_path],
                srdfs: Vec::new(),
            });
        }
    }
    let robots = match robots {
        task::RobotField::One(name) => vec![task::RobotSpec {
            description: name.clone(),
            prefix: String::new(),
            base: task::Pose::default(),
            srdf: None,
            xacro_args: task.xacro_args.clone(),
        }],
        task::RobotField::Many(robots) => robots.clone(),
    };
    if robots.is_empty() {
        return Err(Error::TaskField {
            path: task_path.into(),
            field: "robot".into(),
            message: "no [[robot]] entry".into(),
        });
    }
    let composed = compose::compose(
        task_path,
        dir,
        &robots,
        &task.obstacle,
        packages,
        &options.xacro_args,
    )?;
    urdf_check::precheck(&composed.urdf).map_err(|m| Error::Urdf {
        path: task_path.into(),
        message: format!("the scene composed from [[robot]] and [[obstacle]]: {m}"),
    })?;
    Ok(LoadedRobot {
        model: urdf::model_from_text(&composed.urdf, task_path, dir, packages)?,
        path: task_path.to_path_buf(),
        files: composed.files,
        srdfs: composed.srdfs,
    })
}

/// Where `package://` is looked for: the task's `package_path` (relative to the task file,
/// each a folder), then the caller's (`--package-path`); `ROS_PACKAGE_PATH` after them.
fn package_roots(task: &TaskFile, task_path: &Path, options: &LoadOptions) -> Result<Vec<PathBuf>> {
    let dir = task_path.parent().unwrap_or(Path::new("."));
    let given = task
        .package_path
        .as_ref()
        .map(|p| p.names())
        .unwrap_or_default();
    let mut roots = Vec::with_capacity(given.len() + options.package_paths.len());
    for (k, name) in given.iter().enumerate() {
        let root = dir.join(name);
        if !root.is_dir() {
            return Err(Error::TaskField {
                path: task_path.into(),
                field: match task.package_path {
                    Some(task::OneOrMany::Many(_)) => format!("package_path[{}]", k + 1),
                    _ => "package_path".into(),
                },
                message: format!(
                    "{}: not a folder (relative paths start at the task file's folder)",
                    root.display()
                ),
            });
        }
        roots.push(root);
    }
    roots.extend(options.package_paths.iter().cloned());
    Ok(roots)
}

impl Scene {
    /// Reads and checks a task file and everything it refers to.
    ///
    /// ```
    /// use cspace::scene::{example, LoadOptions, Scene};
    /// let dir = tempfile::tempdir()?;
    /// let files = example::write_double_turret(dir.path())?;
    /// let scene = Scene::load(&files.task, &LoadOptions::default())?;
    /// assert_eq!(scene.axes().len(), 4);
    /// assert_eq!(scene.pairs().len(), 24);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn load(task_path: &Path, options: &LoadOptions) -> Result<Scene> {
        Scene::from_text(&crate::files::read_text(task_path)?, task_path, options)
    }

    /// Checks a task given as TOML text, and everything it refers to. `task_path` stands for
    /// the task in messages and outputs' checks, and its directory is where relative paths
    /// in the task start; it need not exist (a task built in a program, say).
    pub fn from_text(text: &str, task_path: &Path, options: &LoadOptions) -> Result<Scene> {
        let mut task = TaskFile::parse(text).map_err(|message| Error::TaskSyntax {
            path: task_path.into(),
            message,
        })?;
        if let Some(spacing) = options.point_spacing {
            task.point_spacing = spacing;
        }
        let dir = task_path.parent().unwrap_or(Path::new("."));
        let xacro_args = xacro::merge_args(&task.xacro_args, &options.xacro_args);
        let packages = packages::PackageIndex::new(&package_roots(&task, task_path, options)?);
        let robots = task.robots().map_err(|(field, message)| Error::TaskField {
            path: task_path.into(),
            field,
            message,
        })?;
        let LoadedRobot {
            model: robot,
            path: robot_path,
            files: robot_files,
            srdfs: robot_srdfs,
        } = load_robot(&task, &robots, task_path, &packages, &xacro_args, options)?;
        let check = Checker {
            task_path,
            robot_path: &robot_path,
            tree: &robot.tree,
            held: &robot.held_joints,
            angles: match task.angles {
                task::Angles::Deg => Unit::Degree,
                task::Angles::Rad => Unit::Radian,
            },
        };
        check.lengths(&task)?;
        let (axes, axis_joints) = check.axes(&task, options.steps.as_deref())?;
        let base_joint_values = check.joint_values(&task, &axis_joints)?;
        let (disabled, srdf_bytes, srdf_files) =
            check.disabled_pairs(&task, dir, &packages, &xacro_args, &robot_srdfs)?;
        let mut input_files = vec![task_path.to_path_buf()];
        input_files.extend(robot_files);
        input_files.extend(robot.mesh_files.iter().cloned());
        input_files.extend(srdf_files);

        let tree = robot.tree;
        let axes_of = |joints: &[usize]| {
            let mut a: Vec<usize> = joints
                .iter()
                .filter_map(|&j| axis_joints.iter().position(|&a| a == tree.driver(j)))
                .collect();
            a.sort_unstable();
            a.dedup();
            a
        };
        let bodies = sample_bodies(&robot.collision, &tree, &task, &axes_of, options.max_points)?;
        let (pairs, skipped) = choose_pairs(&tree, &bodies, &disabled, &axes_of);
        let mut scene = Scene {
            task_path: task_path.into(),
            robot_name: robot.name,
            tree,
            bodies,
            axes,
            axis_joints,
            base_joint_values,
            safe_distance: task.safe_distance,
            point_spacing: task.point_spacing,
            sampling: task.sampling,
            pairs,
            skipped,
            obstacles: task.obstacle.iter().map(|o| o.name.clone()).collect(),
            input_hash: String::new(),
            input_files,
            srdf: disabled.clone(),
            axis_velocities: Vec::new(),
            axis_accelerations: Vec::new(),
        };
        scene.read_axis_limits(&task, dir, &xacro_args, &robot.velocities)?;
        scene.input_hash = scene.hash(&srdf_bytes);
        scene.hash_pairs();
        Ok(scene)
    }

    /// Each axis's velocity and acceleration limits (task units): the task's `joint_limits`
    /// file first, then the description's velocities (`velocities`, per joint, internal
    /// units).
    fn read_axis_limits(
        &mut self,
        task: &TaskFile,
        dir: &Path,
        xacro_args: &[(String, String)],
        velocities: &[Option<f64>],
    ) -> Result<()> {
        let file_limits = match &task.joint_limits {
            Some(file) => {
                let path = dir.join(file);
                let limits = limits::read(&path, xacro_args)?;
                self.input_files.push(path);
                limits
            }
            None => Default::default(),
        };
        let axis_limits: Vec<limits::JointLimits> = self
            .axes
            .iter()
            .map(|a| file_limits.get(&a.joint).copied().unwrap_or_default())
            .collect();
        self.axis_velocities = self
            .axes
            .iter()
            .zip(&self.axis_joints)
            .zip(&axis_limits)
            .map(|((a, &j), l)| {
                l.velocity
                    .or(velocities[j])
                    .map(|v| a.unit.from_internal(v))
            })
            .collect();
        self.axis_accelerations = self
            .axes
            .iter()
            .zip(&axis_limits)
            .map(|(a, l)| l.acceleration.map(|v| a.unit.from_internal(v)))
            .collect();
        Ok(())
    }

    /// Every pair's hash ([`Pair::hash`]).
    fn hash_pairs(&mut self) {
        // Each cloud hashed once, not once per pair: on two real arms (109 pairs) hashing
        // every pair's clouds took 0.2 s, three quarters of loading the scene.
        let clouds: Vec<[u8; 32]> = self
            .bodies
            .iter()
            .map(|b| {
                let mut h = Sha256::new();
                hash_points(&mut h, &b.points);
                h.finalize().into()
            })
            .collect();
        for k in 0..self.pairs.len() {
            self.pairs[k].hash = self.pair_hash(&self.pairs[k], &clouds);
        }
    }

    /// Hash of what pair `pair`'s decision depends on: delta, its axes, the two clouds (by
    /// their hashes, `clouds`, per body) and the joints on its paths with their fixed values
    /// and drivers.
    fn pair_hash(&self, pair: &Pair, clouds: &[[u8; 32]]) -> String {
        let mut h = Sha256::new();
        h.update(self.safe_distance.to_le_bytes());
        for &k in &pair.axes {
            hash_axis(&mut h, &self.axes[k]);
        }
        for (body, path) in [(pair.a, &pair.path_a), (pair.b, &pair.path_b)] {
            h.update(b"body");
            h.update(clouds[body]);
            for &j in path.iter() {
                hash_joint(&mut h, &self.tree.joints[j]);
                h.update(self.base_joint_values[j].to_le_bytes());
                let driver = self.tree.driver(j);
                h.update(self.base_joint_values[driver].to_le_bytes());
                let axis = self.axis_joints.iter().position(|&a| a == driver);
                h.update(format!("{axis:?}").as_bytes());
            }
        }
        hex(h)
    }

    /// Hash of what determines the C-space: the grid, delta, the pairs, the kinematics and the
    /// point clouds themselves (so that a changed mesh changes it, a reformatted file not).
    fn hash(&self, extra: &[u8]) -> String {
        let mut h = Sha256::new();
        for a in &self.axes {
            hash_axis(&mut h, a);
        }
        h.update(self.safe_distance.to_le_bytes());
        for v in &self.base_joint_values {
            h.update(v.to_le_bytes());
        }
        for j in &self.tree.joints {
            hash_joint(&mut h, j);
        }
        for b in &self.bodies {
            h.update(b.name.as_bytes());
            hash_points(&mut h, &b.points);
        }
        for p in &self.pairs {
            h.update((p.a as u64).to_le_bytes());
            h.update((p.b as u64).to_le_bytes());
        }
        h.update(extra);
        hex(h)
    }

    /// Pair `p` by its bodies' names.
    pub fn pair_name(&self, p: usize) -> PairName {
        let pair = &self.pairs[p];
        PairName {
            a: self.bodies[pair.a].name.clone(),
            b: self.bodies[pair.b].name.clone(),
        }
    }

    /// The axes' joint names, in task order.
    pub fn axis_names(&self) -> Vec<&str> {
        self.axes.iter().map(|a| a.joint.as_str()).collect()
    }

    /// The axes' lengths, in task order.
    pub fn shape(&self) -> Vec<usize> {
        self.axes.iter().map(|a| a.count).collect()
    }

    /// The number of cells, saturating at `u64::MAX`.
    pub fn cell_count(&self) -> u64 {
        self.axes
            .iter()
            .fold(1u64, |n, a| n.saturating_mul(a.count as u64))
    }

    /// The configuration (task units) of the cell with C-order flat index `index`.
    pub fn cell_config(&self, mut index: usize, config: &mut [f64]) {
        for (k, axis) in self.axes.iter().enumerate().rev() {
            config[k] = axis.value(index % axis.count);
            index /= axis.count;
        }
    }

    /// Every joint's value (internal units, mimics applied) at a configuration in task units.
    pub fn joint_values(&self, config: &[f64], q: &mut Vec<f64>) {
        q.clear();
        q.extend_from_slice(&self.base_joint_values);
        for ((axis, &j), &v) in self.axes.iter().zip(&self.axis_joints).zip(config) {
            q[j] = axis.to_internal(v);
        }
        self.tree.apply_mimics(q);
    }

    /// World pose of every link at a configuration in task units.
    pub fn link_poses(&self, config: &[f64]) -> Vec<DAffine3> {
        let mut q = Vec::new();
        self.joint_values(config, &mut q);
        let mut poses = vec![DAffine3::IDENTITY; self.tree.links.len()];
        self.tree.link_poses(&q, &mut poses);
        poses
    }

    /// The SRDF's named states (`<group_state>`), composed robots' with their prefix.
    pub fn named_states(&self) -> &[srdf::NamedState] {
        &self.srdf.states
    }

    /// The joint values (internal units, every joint, mimics applied) of a named state: the
    /// task's held values with the state's joints set. `Err`: the joints it names that the
    /// robot lacks.
    pub fn state_joint_values(
        &self,
        state: &srdf::NamedState,
    ) -> std::result::Result<Vec<f64>, Vec<String>> {
        let mut q = self.base_joint_values.clone();
        let mut unknown = Vec::new();
        for (joint, value) in &state.joints {
            match self.tree.joint_index(joint) {
                Some(j) => q[j] = *value,
                None => unknown.push(joint.clone()),
            }
        }
        if !unknown.is_empty() {
            return Err(unknown);
        }
        self.tree.apply_mimics(&mut q);
        Ok(q)
    }

    /// The named state `name` as a configuration of the axes (task units), for a start or a
    /// goal. Refused when no state has that name, when it gives an axis's joint no value,
    /// names a joint the robot lacks, or sets a joint the task holds to another value (the
    /// C-space is computed with it held).
    pub fn state_config(&self, name: &str, location: &str) -> Result<Vec<f64>> {
        let err = |message: String| Error::Config {
            location: location.into(),
            message,
        };
        let names: Vec<&str> = self.srdf.states.iter().map(|s| s.name.as_str()).collect();
        let Some(state) = self.srdf.states.iter().find(|s| s.name == name) else {
            return Err(err(if names.is_empty() {
                format!("`{name}` is neither a configuration nor a named state: the task's SRDF has none")
            } else {
                format!(
                    "`{name}` is neither a configuration nor a named state of the SRDF ({})",
                    names.join(", ")
                )
            }));
        };
        let q = self.state_joint_values(state).map_err(|unknown| {
            err(format!(
                "state `{name}` names joints the robot lacks: {}",
                unknown.join(", ")
            ))
        })?;
        let mut config = Vec::with_capacity(self.axes.len());
        for (axis, &j) in self.axes.iter().zip(&self.axis_joints) {
            if !state.joints.iter().any(|(joint, _)| *joint == axis.joint) {
                return Err(err(format!(
                    "state `{name}` gives axis {} no value",
                    axis.joint
                )));
            }
            config.push(axis.unit.from_internal(q[j]));
        }
        for (joint, value) in &state.joints {
            let j = self.tree.joint_index(joint).expect("checked above");
            if !self.axis_joints.contains(&j) && (self.base_joint_values[j] - value).abs() > 1e-9 {
                return Err(err(format!(
                    "state `{name}` sets {joint} = {value}, which the task holds at {}: put \
                     it on an axis, or hold it there in [joints]",
                    self.base_joint_values[j]
                )));
            }
        }
        self.check_config(&config, location)?;
        Ok(config)
    }

    /// Checks a configuration given by a user: one finite value per axis, within the joint's
    /// limits. `location` names where it came from.
    pub fn check_config(&self, config: &[f64], location: &str) -> Result<()> {
        let err = |message: String| Error::Config {
            location: location.into(),
            message,
        };
        if config.len() != self.axes.len() {
            return Err(err(format!(
                "{} values given, the task has {} axes ({})",
                config.len(),
                self.axes.len(),
                self.axes
                    .iter()
                    .map(|a| a.joint.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            )));
        }
        for ((axis, &j), &v) in self.axes.iter().zip(&self.axis_joints).zip(config) {
            let quantity = match axis.unit {
                Unit::Degree | Unit::Radian => sane::Quantity::Angle,
                Unit::Metre => sane::Quantity::Length,
            };
            if let Err(e) = sane::check(axis.to_internal(v), quantity) {
                return Err(err(format!("{}: {v}: {e}", axis.joint)));
            }
            if let Some((lo, hi)) = self.tree.joints[j].kind.limits() {
                let x = axis.to_internal(v);
                if x < lo - 1e-9 || x > hi + 1e-9 {
                    let (lo, hi) = (axis.unit.from_internal(lo), axis.unit.from_internal(hi));
                    return Err(err(format!(
                        "{}: {v} is outside the joint's limits [{lo}, {hi}]",
                        axis.joint
                    )));
                }
            }
        }
        Ok(())
    }
}

fn hash_axis(h: &mut Sha256, a: &GridAxis) {
    h.update(a.joint.as_bytes());
    for v in [a.start, a.step, a.count as f64] {
        h.update(v.to_le_bytes());
    }
}

fn hash_joint(h: &mut Sha256, j: &crate::kinematics::Joint) {
    h.update(j.name.as_bytes());
    h.update(format!("{:?}{:?}", j.kind, j.mimic).as_bytes());
    for v in j
        .origin
        .to_cols_array()
        .into_iter()
        .chain(j.axis.to_array())
    {
        h.update(v.to_le_bytes());
    }
}

fn hash_points(h: &mut Sha256, points: &[DVec3]) {
    for p in points {
        for v in p.to_array() {
            h.update(v.to_le_bytes());
        }
    }
}

fn hex(h: Sha256) -> String {
    h.finalize().iter().map(|b| format!("{b:02x}")).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grids_are_inclusive_and_full_circles_wrap() {
        let t = GridAxis::new("t", Unit::Degree, 0.0, 358.0, 2.0);
        assert_eq!((t.count, t.wraps), (180, true));
        let e = GridAxis::new("e", Unit::Degree, -10.0, 60.0, 2.0);
        assert_eq!((e.count, e.wraps), (36, false));
        let coarse = GridAxis::new("t", Unit::Degree, 0.0, 358.0, 10.0);
        assert_eq!((coarse.count, coarse.wraps), (36, true));
        assert_eq!(GridAxis::new("x", Unit::Metre, 0.0, 1.0, 0.1).count, 11);
        assert_eq!(t.index_of(40.0), Some(20));
        assert_eq!(t.index_of(360.0), Some(0));
        assert_eq!(t.index_of(41.0), None);
        assert_eq!(e.index_of(62.0), None);
    }
}
