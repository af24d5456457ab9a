//! Coordination of robots that each follow a path of their own (O'Donnell & Lozano-Pérez,
//! 1989): one axis per robot, its position along its own path, and the question of *when*
//! each may move so that they never meet.
//!
//! A coordination task is a task file whose axes are paths (`[[axis]] path = "left.csv"`,
//! a CSV whose header names the robot's joints, in task units, one waypoint a row). Each
//! robot runs its path at its top speed (every move at its slowest joint, as `plan` times
//! paths) or waits; time is cut into slots of `dt` seconds ( `[coordination] dt`), so a
//! robot's position is a whole number of slots along its path. This module owns:
//!
//! - loading ([`Coordination::load`]): the task's scene with the paths' moving joints as its
//!   axes, each robot's waypoints and their times at top speed, checked;
//! - the coordination space ([`space`]): per robot pair a 2-D factor over their two
//!   positions, per robot a 1-D factor against the fixed scene and itself, each cell (a box
//!   of path intervals) free only when certified by an exact distance and the displacement
//!   bound over the box, never sampled; N robots cost O(N² · slots²), not slots^N;
//! - the schedule ([`schedule`]): the fewest slots from all starts to all ends, each robot
//!   moving forward or waiting, by A* over the positions, reading the factors, never forming
//!   the N-D grid; infeasible coordination is proven (every reachable state explored) and
//!   named by the robots and positions that block;
//! - what a controller programmer needs ([`interlocks`], [`Schedule::rows`]): the waits, and
//!   the time-stamped trajectory of every robot, piecewise linear in its joints between rows
//!   so that `verify` replays it exactly.

mod plan_files;
mod space;

pub use plan_files::{
    check_plan_dir, fingerprint, interlock_table, plan_file_names, read_plan, write_plan,
    PLAN_FILE, PLAN_VERSION,
};
pub use space::{dense, space, CoordinationSpace, SUBDIVISIONS};

use crate::collision::Oracle;
use crate::scene::{LoadOptions, Scene};
use crate::{Error, Result};
use std::collections::{BTreeMap, BinaryHeap, HashMap};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Slots a robot's path may take at most: the factors are slots² cells a pair.
pub const MAX_SLOTS: usize = 4096;

/// Robots a coordination may have: the search tries every set of them that may move (2^N
/// a state), and keeps the set as bits.
pub const MAX_ROBOTS: usize = 12;

/// Cells the factors may have together (slots² a robot pair): 10^8 bytes of factors and
/// some 10^8 certified boxes to decide.
pub const MAX_FACTOR_CELLS: u64 = 100_000_000;

/// States the schedule search may visit before it gives up (and says so).
pub const MAX_STATES: usize = 2_000_000;

/// One robot on its path.
#[derive(Debug, Clone)]
pub struct RobotPath {
    /// The robot's name: its path file's stem (`left` for `left.csv`), or for a joint axis
    /// beside the paths the joint's name.
    pub name: String,
    /// The path file (the task file for a joint axis).
    pub file: PathBuf,
    /// The scene's axes it moves (its joints), in the path file's column order.
    pub axes: Vec<usize>,
    /// The waypoints, task units over `axes`.
    pub waypoints: Vec<Vec<f64>>,
    /// When each waypoint is reached on its own timing (s), from 0: each straight segment
    /// from rest to rest with the trapezoid its joints share, within their velocity and
    /// acceleration limits, so that the robot may wait at any waypoint and only there.
    pub times: Vec<f64>,
    /// Each segment's trapezoid over its length (time to cruise, cruise time, peak rate).
    pub shapes: Vec<(f64, f64, f64)>,
    /// The slot each segment starts at: segment `k` is cut into slots of equal time, no
    /// longer than `dt`, from `first_slots[k]` to `first_slots[k + 1]`.
    pub first_slots: Vec<usize>,
    /// Slots to run the whole path.
    pub slots: usize,
}

impl RobotPath {
    /// Its joint values (task units, over `axes`) at time `t` along its path at top speed.
    pub fn at(&self, t: f64) -> Vec<f64> {
        let last = self.times.len() - 1;
        if t <= 0.0 {
            return self.waypoints[0].clone();
        }
        if t >= self.times[last] {
            return self.waypoints[last].clone();
        }
        let k = self.times.partition_point(|&w| w <= t).min(last) - 1;
        let f = crate::profile::s_at(t - self.times[k], self.shapes[k]).clamp(0.0, 1.0);
        self.waypoints[k]
            .iter()
            .zip(&self.waypoints[k + 1])
            .map(|(a, b)| a + (b - a) * f)
            .collect()
    }

    /// Where (s along its own timing) the robot is `p` slots along, `p` fractional: each
    /// slot of a segment covers an equal share of the segment's time.
    pub fn slot_time(&self, p: f64) -> f64 {
        let k = self
            .first_slots
            .partition_point(|&f| f as f64 <= p)
            .clamp(1, self.times.len() - 1)
            - 1;
        let (first, next) = (self.first_slots[k] as f64, self.first_slots[k + 1] as f64);
        let share = if next > first {
            ((p - first) / (next - first)).clamp(0.0, 1.0)
        } else {
            1.0
        };
        self.times[k] + (self.times[k + 1] - self.times[k]) * share
    }

    /// Whether the robot is at rest `p` slots along (at a waypoint): the only places it may
    /// wait.
    pub fn rests_at(&self, p: usize) -> bool {
        self.first_slots.binary_search(&p).is_ok()
    }

    /// The time (s) its path takes on its own timing.
    pub fn duration(&self) -> f64 {
        self.times[self.times.len() - 1]
    }
}

/// A path given by a program instead of a file: the robot's joints and its waypoints (task
/// units, one value a joint).
#[derive(Debug, Clone, PartialEq)]
pub struct GivenPath {
    /// The joints, as a path file's header names them.
    pub joints: Vec<String>,
    /// The waypoints.
    pub waypoints: Vec<Vec<f64>>,
}

/// A coordination task loaded: the scene and every robot on its path.
#[derive(Debug, Clone)]
pub struct Coordination {
    /// The scene: its axes are the joints the paths move.
    pub scene: Arc<Scene>,
    /// The robots, in the task's axis order.
    pub robots: Vec<RobotPath>,
    /// Seconds a slot.
    pub dt: f64,
}

/// Whether a task file's text has path axes (and is a coordination task).
pub fn is_coordination(text: &str) -> bool {
    toml::from_str::<toml::Table>(text).is_ok_and(|t| {
        t.get("axis")
            .and_then(|a| a.as_array())
            .is_some_and(|axes| axes.iter().any(|a| a.get("path").is_some()))
    })
}

impl Coordination {
    /// Loads the coordination task at `task`: reads each path, builds the scene with the
    /// joints the paths move as its axes (the others held at their first waypoint's value
    /// or the task's `[joints]`), times every path at top speed and cuts it into slots.
    pub fn load(task: &Path, options: &LoadOptions) -> Result<Coordination> {
        Coordination::load_with(task, options, &BTreeMap::new())
    }

    /// [`Coordination::load`], with some paths given instead of read: `given` maps a path as
    /// the task names it (`a.csv`) to its joints and waypoints (task units), so that a
    /// program (Python, with arrays) needs no file for them.
    pub fn load_with(
        task: &Path,
        options: &LoadOptions,
        given: &BTreeMap<String, GivenPath>,
    ) -> Result<Coordination> {
        let text = crate::files::read_text(task)?;
        let field = |field: String, message: String| Error::TaskField {
            path: task.into(),
            field,
            message,
        };
        let mut table: toml::Table = toml::from_str(&text).map_err(|e| Error::TaskSyntax {
            path: task.into(),
            message: e.to_string(),
        })?;
        let dir = task.parent().unwrap_or(Path::new("."));
        let mut settings = match table.remove("coordination") {
            None => toml::Table::new(),
            Some(toml::Value::Table(c)) => c,
            Some(other) => {
                return Err(field(
                    "coordination".into(),
                    format!("{other}: a table, [coordination]"),
                ))
            }
        };
        let mut seconds = |key: &str, default: Option<f64>| -> Result<Option<f64>> {
            match settings.remove(key) {
                None => Ok(default),
                Some(v) => v
                    .as_float()
                    .or_else(|| v.as_integer().map(|i| i as f64))
                    .filter(|s| s.is_finite() && *s > 0.0 && *s <= 10.0)
                    .map(Some)
                    .ok_or_else(|| {
                        field(
                            format!("coordination.{key}"),
                            format!("{v}: give seconds, more than 0 and at most 10"),
                        )
                    }),
            }
        };
        let dt = seconds("dt", Some(0.05))?.expect("dt has a default");
        // A stop every `rest_every` seconds at most: each segment cut into as many straight
        // pieces, each from rest to rest, so that a robot may wait within a long segment too
        // (at the cost of the stops).
        let rest_every = seconds("rest_every", None)?;
        if let Some(key) = settings.keys().next() {
            return Err(field(
                format!("coordination.{key}"),
                "unknown key: [coordination] takes `dt` and `rest_every`".into(),
            ));
        }
        let axes = match table.remove("axis") {
            Some(toml::Value::Array(a)) => a,
            _ => {
                return Err(field(
                    "axis".into(),
                    "a coordination task needs [[axis]] path = \"...\" entries, one a robot".into(),
                ))
            }
        };
        if axes.len() > MAX_ROBOTS {
            return Err(field(
                "axis".into(),
                format!(
                    "{} paths: coordination takes {MAX_ROBOTS} robots at most",
                    axes.len()
                ),
            ));
        }
        if axes.len() < 2 {
            return Err(field(
                "axis".into(),
                format!("{} path: coordination needs two robots or more", axes.len()),
            ));
        }
        let mut files = Vec::new();
        let mut named = Vec::new();
        // A joint axis beside the paths: a robot of one joint that moves from the axis's
        // start to its end (a turret slewing), its slots the joint's values in order.
        let mut joint_axes: Vec<Option<(String, f64, f64)>> = Vec::new();
        for (k, axis) in axes.iter().enumerate() {
            let at = |key: &str| format!("axis[{}].{key}", k + 1);
            let Some(entry) = axis.as_table() else {
                return Err(field(format!("axis[{}]", k + 1), "not a table".into()));
            };
            if entry.contains_key("joint") {
                if let Some(key) = entry
                    .keys()
                    .find(|key| !["joint", "start", "end"].contains(&key.as_str()))
                {
                    let message = if key == "step" {
                        "a joint beside paths moves from its start to its end, cut into slots by [coordination] dt: it takes no step".to_string()
                    } else {
                        "unknown key: a joint axis beside paths takes `joint`, `start` and `end`"
                            .to_string()
                    };
                    return Err(field(at(key), message));
                }
                let Some(joint) = entry.get("joint").and_then(|j| j.as_str()) else {
                    return Err(field(at("joint"), "give the joint's name, a string".into()));
                };
                let number = |key: &str| -> Result<f64> {
                    entry
                        .get(key)
                        .and_then(|v| v.as_float().or_else(|| v.as_integer().map(|i| i as f64)))
                        .filter(|v| v.is_finite())
                        .ok_or_else(|| {
                            field(
                                at(key),
                                format!(
                                    "give where the joint {} (task units), a number",
                                    if key == "start" { "starts" } else { "ends" }
                                ),
                            )
                        })
                };
                let (start, end) = (number("start")?, number("end")?);
                if start == end {
                    return Err(field(
                        at("end"),
                        format!("{end} is the start too: a joint that does not move is held with [joints]"),
                    ));
                }
                files.push(task.to_path_buf());
                named.push(joint.to_string());
                joint_axes.push(Some((joint.to_string(), start, end)));
                continue;
            }
            if let Some(key) = entry.keys().find(|key| *key != "path") {
                return Err(field(
                    at(key),
                    "unknown key: a path axis takes `path`".into(),
                ));
            }
            let Some(path) = entry.get("path").and_then(|p| p.as_str()) else {
                return Err(field(
                    at("path"),
                    "give the path's CSV file, a string".into(),
                ));
            };
            files.push(dir.join(path));
            named.push(path.to_string());
            joint_axes.push(None);
        }
        // A robot's name: its path file's stem, or a joint axis's joint. Names key the plan's
        // files and arrays, so two robots may not share one.
        let names: Vec<String> = files
            .iter()
            .zip(&joint_axes)
            .enumerate()
            .map(|(k, (file, joint))| match joint {
                Some((j, _, _)) => j.clone(),
                None => file.file_stem().map_or_else(
                    || format!("robot{}", k + 1),
                    |s| s.to_string_lossy().into_owned(),
                ),
            })
            .collect();
        for (k, name) in names.iter().enumerate() {
            if let Some(first) = names[..k].iter().position(|n| n == name) {
                return Err(field(
                    format!("axis[{}]", k + 1),
                    format!("names robot `{name}` as axis[{}] does: each robot needs a name of its own (its path file's stem)", first + 1),
                ));
            }
        }
        // Where a robot's waypoint is, for messages: a path file's row, or a joint axis's
        // start or end.
        let waypoint_at = |robot: usize, row: usize| match &joint_axes[robot] {
            Some(_) => format!(
                "{} axis[{}].{}",
                task.display(),
                robot + 1,
                if row == 0 { "start" } else { "end" }
            ),
            None => format!("{} waypoint {}", files[robot].display(), row + 1),
        };
        let path_names: Vec<&String> = named
            .iter()
            .zip(&joint_axes)
            .filter(|(_, j)| j.is_none())
            .map(|(n, _)| n)
            .collect();
        if let Some(unused) = given.keys().find(|k| !path_names.contains(k)) {
            return Err(field(
                "axis".into(),
                format!(
                    "a path `{unused}` is given, but no axis names it (they name {})",
                    path_names
                        .iter()
                        .map(|n| n.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            ));
        }
        // The paths' headers name the joints; their values the axes' ranges.
        let mut read = Vec::new();
        let mut owner: HashMap<String, usize> = HashMap::new();
        // JointTrajectory files hold radians and metres: their joints' task units are found
        // in a first loading of the scene with those joints as axes.
        let trajectories: Vec<Option<Table>> = files
            .iter()
            .zip(&named)
            .zip(&joint_axes)
            .map(|((f, n), joint)| {
                (joint.is_none() && is_yaml(f) && !given.contains_key(n))
                    .then(|| read_joint_trajectory(f))
                    .transpose()
            })
            .collect::<Result<_>>()?;
        let units = if trajectories.iter().any(Option::is_some) {
            let mut probe = table.clone();
            let axes: Vec<toml::Value> = trajectories
                .iter()
                .flatten()
                .flat_map(|(header, _)| header[1..].iter())
                .map(|j| {
                    let mut axis = toml::Table::new();
                    axis.insert("joint".into(), j.clone().into());
                    axis.insert("step".into(), 1000.into());
                    toml::Value::Table(axis)
                })
                .collect();
            probe.insert("axis".into(), toml::Value::Array(axes));
            let text = toml::to_string(&probe).expect("a TOML table serialises");
            let scene = Scene::from_text(&text, task, options)?;
            scene
                .axes()
                .iter()
                .map(|a| (a.joint.clone(), a.unit))
                .collect::<HashMap<_, _>>()
        } else {
            HashMap::new()
        };
        for (k, file) in files.iter().enumerate() {
            let (header, rows) = match &trajectories[k] {
                Some((header, rows)) => {
                    let rows = rows
                        .iter()
                        .map(|r| {
                            std::iter::once(r[0])
                                .chain(
                                    header[1..]
                                        .iter()
                                        .zip(&r[1..])
                                        .map(|(j, &v)| units[j].from_internal(v)),
                                )
                                .collect()
                        })
                        .collect();
                    (header.clone(), rows)
                }
                None => match (&joint_axes[k], given.get(&named[k])) {
                    (Some((joint, start, end)), _) => {
                        (vec![joint.clone()], vec![vec![*start], vec![*end]])
                    }
                    (None, Some(g)) => (g.joints.clone(), g.waypoints.clone()),
                    (None, None) => crate::scene::read_rows(file)?,
                },
            };
            let source = match &joint_axes[k] {
                Some(_) => format!("{} axis[{}]", task.display(), k + 1),
                None => file.display().to_string(),
            };
            let named = header.first().is_some_and(|h| h == "time" || h == "length");
            let joints: Vec<String> = header.iter().skip(usize::from(named)).cloned().collect();
            if joints.is_empty() {
                return Err(Error::Config {
                    location: source,
                    message: "no header naming the robot's joints (`shoulder,elbow`, or `time,shoulder,elbow` as `cspace plan` writes)".into(),
                });
            }
            for j in &joints {
                if let Some(other) = owner.insert(j.clone(), k) {
                    return Err(Error::Config {
                        location: source,
                        message: format!(
                            "joint `{j}` is driven by {} too: each joint belongs to one robot's path",
                            files[other].display()
                        ),
                    });
                }
            }
            if rows.len() < 2 {
                return Err(Error::Config {
                    location: source,
                    message: format!("{} waypoint: a path needs two or more", rows.len()),
                });
            }
            // A time column is read only to be checked: the path is timed at top speed.
            if named {
                if let Some(k) = (1..rows.len()).find(|&k| rows[k][0] < rows[k - 1][0]) {
                    return Err(Error::Config {
                        location: format!("{source} row {}", k + 1),
                        message: format!(
                            "the {} goes back from {} to {}: a path's waypoints come in order",
                            header[0],
                            rows[k - 1][0],
                            rows[k][0]
                        ),
                    });
                }
            }
            let waypoints: Vec<Vec<f64>> = rows
                .into_iter()
                .map(|r| r[usize::from(named)..].to_vec())
                .collect();
            read.push((joints, waypoints));
        }
        // The scene: every joint some path moves an axis over the path's range (its step the
        // range: the grid is not used, the certificates are), the others fixed.
        let mut derived = toml::Table::new();
        derived.extend(table);
        let mut joints_table = derived
            .remove("joints")
            .and_then(|j| j.as_table().cloned())
            .unwrap_or_default();
        let mut new_axes = Vec::new();
        let mut moving: Vec<Vec<(usize, String)>> = Vec::new();
        for (joints, waypoints) in &read {
            let mut mine = Vec::new();
            for (c, j) in joints.iter().enumerate() {
                let values = waypoints.iter().map(|w| w[c]);
                let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
                    (l.min(v), h.max(v))
                });
                if !(lo.is_finite() && hi.is_finite()) {
                    return Err(Error::Config {
                        location: j.clone(),
                        message: "a waypoint is not a finite number".into(),
                    });
                }
                if hi > lo {
                    let mut axis = toml::Table::new();
                    axis.insert("joint".into(), j.clone().into());
                    axis.insert("start".into(), lo.into());
                    axis.insert("end".into(), hi.into());
                    axis.insert("step".into(), (hi - lo).into());
                    new_axes.push(toml::Value::Table(axis));
                    mine.push((c, j.clone()));
                } else {
                    joints_table.insert(j.clone(), lo.into());
                }
            }
            moving.push(mine);
        }
        if new_axes.is_empty() {
            return Err(field("axis".into(), "no path moves any joint".into()));
        }
        derived.insert("axis".into(), toml::Value::Array(new_axes));
        if !joints_table.is_empty() {
            derived.insert("joints".into(), toml::Value::Table(joints_table));
        }
        let text = toml::to_string(&derived).expect("a TOML table serialises");
        // A path axis's range is its path's: a range the joint refuses is the path's fault,
        // at the waypoint that leaves the limits.
        let scene = Scene::from_text(&text, task, options).map_err(|e| match &e {
            Error::TaskField { field, message, .. } if field.starts_with("axis[") => {
                let number: Option<usize> = field["axis[".len()..]
                    .split(']')
                    .next()
                    .and_then(|n| n.parse().ok());
                let found = number.and_then(|n| {
                    // The scene numbers its axes from 0.
                    moving
                        .iter()
                        .enumerate()
                        .flat_map(|(robot, mine)| {
                            mine.iter().map(move |(c, j)| (robot, *c, j.clone()))
                        })
                        .nth(n)
                });
                match found {
                    Some((robot, column, joint)) => {
                        let waypoints = &read[robot].1;
                        let end = field.ends_with(".end");
                        let extreme = waypoints.iter().map(|w| w[column]).fold(
                            if end {
                                f64::NEG_INFINITY
                            } else {
                                f64::INFINITY
                            },
                            |m, v| if end { m.max(v) } else { m.min(v) },
                        );
                        let row = waypoints
                            .iter()
                            .position(|w| w[column] == extreme)
                            .unwrap_or(0);
                        Error::Config {
                            location: waypoint_at(robot, row),
                            message: format!(
                                "{joint}: {extreme} is outside the joint's limits ({message})"
                            ),
                        }
                    }
                    None => e,
                }
            }
            _ => e,
        })?;
        let scene = Arc::new(scene);
        let (speeds, _) = crate::planning::axis_speeds(&scene, None);
        let accels = crate::planning::axis_accelerations(&scene, None);
        let mut robots = Vec::new();
        let mut next_axis = 0;
        for (k, ((_, waypoints), mine)) in read.into_iter().zip(moving).enumerate() {
            let file = &files[k];
            let axes: Vec<usize> = (next_axis..next_axis + mine.len()).collect();
            next_axis += mine.len();
            let waypoints: Vec<Vec<f64>> = waypoints
                .iter()
                .map(|w| mine.iter().map(|(c, _)| w[*c]).collect())
                .collect();
            let waypoints = match rest_every {
                None => waypoints,
                Some(every) => with_rests(&waypoints, &axes, &speeds, &accels, every),
            };
            // Each waypoint within the joints' limits, as any configuration given.
            let mut config: Vec<f64> = scene.axes().iter().map(|a| a.start).collect();
            for (row, w) in waypoints.iter().enumerate() {
                for (&a, &v) in axes.iter().zip(w) {
                    config[a] = v;
                }
                scene.check_config(&config, &waypoint_at(k, row))?;
            }
            let mut times = vec![0.0];
            let mut shapes = Vec::new();
            for pair in waypoints.windows(2) {
                let (shape, duration) = segment(&pair[0], &pair[1], &axes, &speeds, &accels);
                times.push(times[times.len() - 1] + duration);
                shapes.push(shape);
            }
            if axes.is_empty() {
                return Err(Error::Config {
                    location: file.display().to_string(),
                    message: "the path moves none of its joints".into(),
                });
            }
            let mut first_slots = vec![0];
            for w in times.windows(2) {
                let n = ((w[1] - w[0]) / dt).ceil() as usize;
                first_slots
                    .push(first_slots[first_slots.len() - 1] + n.max(usize::from(w[1] > w[0])));
            }
            let slots = first_slots[first_slots.len() - 1];
            if slots > MAX_SLOTS {
                return Err(Error::TooLarge {
                    what: format!("the path {}", file.display()),
                    estimate: format!("{slots} slots of {dt} s"),
                    limit: format!("{MAX_SLOTS} slots"),
                    advice: "give a longer [coordination] dt".into(),
                });
            }
            robots.push(RobotPath {
                name: names[k].clone(),
                file: file.clone(),
                axes,
                waypoints,
                times,
                shapes,
                first_slots,
                slots: slots.max(1),
            });
        }
        let cells: u64 = (0..robots.len())
            .flat_map(|a| (a + 1..robots.len()).map(move |b| (a, b)))
            .map(|(a, b)| robots[a].slots as u64 * robots[b].slots as u64)
            .sum();
        if cells > MAX_FACTOR_CELLS {
            return Err(Error::TooLarge {
                what: "the coordination space".into(),
                estimate: format!("{cells} cells of robot-pair factors"),
                limit: format!("{MAX_FACTOR_CELLS} cells"),
                advice: "give a longer [coordination] dt".into(),
            });
        }
        Ok(Coordination { scene, robots, dt })
    }

    /// The scene's configuration (task units, every axis) with robot `k` at time `times[k]`
    /// along its path.
    pub fn config_at(&self, times: &[f64]) -> Vec<f64> {
        let mut config = vec![0.0; self.scene.axes().len()];
        for (robot, &t) in self.robots.iter().zip(times) {
            for (&a, v) in robot.axes.iter().zip(robot.at(t)) {
                config[a] = v;
            }
        }
        config
    }

    /// The robot whose path moves body `body`, or `None` for a body no path moves.
    pub fn robot_of_body(&self, body: usize) -> Option<usize> {
        let axes = &self.scene.bodies()[body].axes;
        self.robots
            .iter()
            .position(|r| axes.iter().any(|a| r.axes.contains(a)))
    }
}

/// The segment's trapezoid and duration from `a` to `b` over `axes` (task units), within
/// the axes' velocity and acceleration limits.
fn segment(
    a: &[f64],
    b: &[f64],
    axes: &[usize],
    speeds: &[f64],
    accels: &[f64],
) -> ((f64, f64, f64), f64) {
    let limit = |limits: &[f64]| {
        axes.iter()
            .zip(a.iter().zip(b))
            .filter(|(_, (x, y))| x != y)
            .map(|(&k, (x, y))| limits[k] / (y - x).abs())
            .fold(f64::INFINITY, f64::min)
    };
    if a == b {
        return ((0.0, 0.0, 1.0), 0.0);
    }
    let shape = crate::profile::trapezoid(limit(speeds), limit(accels));
    (shape, 2.0 * shape.0 + shape.1)
}

/// `waypoints` with each segment cut into the fewest equal pieces whose own rest-to-rest
/// durations are at most `every` seconds (or pieces of a thousandth, at most).
fn with_rests(
    waypoints: &[Vec<f64>],
    axes: &[usize],
    speeds: &[f64],
    accels: &[f64],
    every: f64,
) -> Vec<Vec<f64>> {
    let mut out = vec![waypoints[0].clone()];
    for w in waypoints.windows(2) {
        let mut pieces = 1;
        while pieces < 1000 {
            let end: Vec<f64> = w[0]
                .iter()
                .zip(&w[1])
                .map(|(a, b)| a + (b - a) / pieces as f64)
                .collect();
            if segment(&w[0], &end, axes, speeds, accels).1 <= every {
                break;
            }
            pieces += 1;
        }
        for p in 1..=pieces {
            let f = p as f64 / pieces as f64;
            out.push(
                w[0].iter()
                    .zip(&w[1])
                    .map(|(a, b)| a + (b - a) * f)
                    .collect(),
            );
        }
    }
    out
}

/// A path file read: its header (the joints, after a `time` column when it has one) and
/// its rows.
type Table = (Vec<String>, Vec<Vec<f64>>);

fn is_yaml(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("yaml") || e.eq_ignore_ascii_case("yml"))
}

/// A ROS `trajectory_msgs/JointTrajectory` in YAML, as `ros2 topic echo` prints it (the
/// first message of several, `---` apart) or MoveIt writes one: a header `time` then its
/// joints, and a row a point, `time_from_start` in seconds, then positions (radians and
/// metres). Refuses a point whose positions do not match the joints, and time stamps that
/// go back.
fn read_joint_trajectory(path: &Path) -> Result<Table> {
    use saphyr::{Scalar, Yaml};
    let source = path.display().to_string();
    let bad = |location: String, message: String| Error::Config { location, message };
    let text = crate::files::read_text(path)?;
    let documents =
        ::xacro::yaml::parse(&text).map_err(|e| bad(source.clone(), format!("not YAML: {e}")))?;
    let Some(message) = documents
        .iter()
        .find(|d| d.as_mapping_get("joint_names").is_some())
    else {
        return Err(bad(
            source,
            "no `joint_names:`: not a JointTrajectory".into(),
        ));
    };
    let number = |y: &Yaml| match y {
        Yaml::Value(Scalar::Integer(i)) => Some(*i as f64),
        Yaml::Value(Scalar::FloatingPoint(f)) => Some(**f),
        _ => None,
    };
    let list = |y: Option<&Yaml<'static>>| match y {
        Some(Yaml::Sequence(items)) => Some(items.clone()),
        _ => None,
    };
    let names = list(message.as_mapping_get("joint_names"))
        .ok_or_else(|| bad(source.clone(), "`joint_names` is not a list".into()))?;
    let mut header = vec!["time".to_string()];
    for n in &names {
        header.push(
            n.as_str()
                .ok_or_else(|| bad(source.clone(), "a joint name is not a string".into()))?
                .to_string(),
        );
    }
    let points = list(message.as_mapping_get("points"))
        .ok_or_else(|| bad(source.clone(), "no `points:` list".into()))?;
    let mut rows = Vec::new();
    for (k, point) in points.iter().enumerate() {
        let at = format!("{source} point {}", k + 1);
        let positions = list(point.as_mapping_get("positions"))
            .ok_or_else(|| bad(at.clone(), "no `positions:` list".into()))?;
        if positions.len() != names.len() {
            return Err(bad(
                at,
                format!("{} positions for {} joints", positions.len(), names.len()),
            ));
        }
        let time = match point.as_mapping_get("time_from_start") {
            None => 0.0,
            Some(t) => {
                let part = |key: &str| t.as_mapping_get(key).and_then(number).unwrap_or(0.0);
                part("sec") + part("nanosec") * 1e-9 + part("secs") + part("nsecs") * 1e-9
            }
        };
        if !(time.is_finite() && time >= 0.0) {
            return Err(bad(
                at,
                format!("time_from_start {time}: give a time from 0 on"),
            ));
        }
        let mut row = vec![time];
        for p in &positions {
            let v = number(p)
                .filter(|v| v.is_finite())
                .ok_or_else(|| bad(at.clone(), "a position is not a finite number".into()))?;
            row.push(v);
        }
        if let Some(previous) = rows.last().map(|r: &Vec<f64>| r[0]) {
            if time < previous {
                return Err(bad(
                    at,
                    format!("time_from_start goes back from {previous} to {time} s: a trajectory's points come in order"),
                ));
            }
        }
        rows.push(row);
    }
    Ok((header, rows))
}

/// A schedule: every robot's position (slots along its path) after each slot.
#[derive(Debug, Clone, PartialEq)]
pub struct Schedule {
    /// Positions at slot 0, 1, ...: the first all zeros, the last every robot's end.
    pub positions: Vec<Vec<usize>>,
    /// Seconds a slot.
    pub dt: f64,
    /// How many times the fewest slots it may take at most: 1 when the search proved it the
    /// fewest; more when the search ran out of states and prioritised planning (each robot
    /// through the schedules of the ones before it) answered, over the fewest slots the
    /// search had proved any schedule needs.
    pub bound: f64,
}

impl Schedule {
    /// The time (s) from the first start to the last robot's end.
    pub fn makespan(&self, c: &Coordination) -> f64 {
        // A robot's last slot ends where its path does.
        let arrived = |k: usize| {
            self.positions
                .iter()
                .position(|p| p[k] == c.robots[k].slots)
                .unwrap_or(0)
        };
        (0..c.robots.len()).map(arrived).max().unwrap_or(0) as f64 * self.dt
    }

    /// The time-stamped trajectory of every robot: rows of (time, the scene's configuration)
    /// every quarter slot, each robot where its own timing puts it (a waiting one at rest at
    /// a waypoint).
    pub fn rows(&self, c: &Coordination) -> Vec<(f64, Vec<f64>)> {
        let mut rows = Vec::new();
        let at = |from: &[usize], to: &[usize], f: f64| -> Vec<f64> {
            c.robots
                .iter()
                .enumerate()
                .map(|(k, r)| r.slot_time(from[k] as f64 + (to[k] - from[k]) as f64 * f))
                .collect()
        };
        for (k, w) in self.positions.windows(2).enumerate() {
            for q in 0..4 {
                let f = q as f64 / 4.0;
                rows.push(((k as f64 + f) * self.dt, c.config_at(&at(&w[0], &w[1], f))));
            }
        }
        let last = &self.positions[self.positions.len() - 1];
        rows.push((
            (self.positions.len() - 1) as f64 * self.dt,
            c.config_at(&at(last, last, 0.0)),
        ));
        rows
    }
}

/// How a schedule search ended.
#[derive(Debug, Clone, PartialEq)]
pub enum ScheduleOutcome {
    /// The fewest slots.
    Found(Schedule),
    /// No schedule exists: every reachable state was explored. The furthest state reached
    /// and what stops each of its robots.
    Infeasible {
        /// Positions (slots) of the furthest state reached.
        positions: Vec<usize>,
        /// `(robot, blocked by)`: `Some(other robot)` or `None` (the fixed scene or itself).
        blocked: Vec<(usize, Option<usize>)>,
    },
    /// [`MAX_STATES`] states were visited without an answer.
    LimitReached {
        /// States visited.
        states: usize,
        /// The fewest slots any schedule can take, as far as the search got: the least
        /// f (slots so far plus the most any robot has left) of the states still open.
        reached: usize,
    },
}

#[derive(PartialEq, Eq)]
struct Open {
    f: usize,
    g: usize,
    progress: usize,
    state: u32,
}

impl Ord for Open {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        // Least f first; of equals, the furthest along (fewest needless waits), then the
        // earliest made (deterministic).
        other
            .f
            .cmp(&self.f)
            .then(self.progress.cmp(&other.progress))
            .then(other.state.cmp(&self.state))
    }
}

impl PartialOrd for Open {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

/// The fewest-slot schedule: A* over the robots' positions from all zeros to every path's
/// end; a slot moves any non-empty set of robots one slot forward, the others wait; a move
/// is allowed when every robot's 1-D factor and every pair's 2-D factor is free at the
/// boxes the move sweeps (a waiting robot's box is the one ahead of it). The heuristic, the
/// most slots any robot has left, never overestimates: the schedule has the fewest slots.
pub fn schedule(c: &Coordination, space: &CoordinationSpace) -> ScheduleOutcome {
    // Prioritised planning first (one robot after another in the task's order, each the
    // earliest through the ones before it): a schedule to beat, so that A* pushes no state
    // that cannot. When A* runs out of states the prioritised schedule stands, with the
    // bound A* proved: its slots over the least f A* had reached, which no schedule beats.
    // (Weighted A*, f = g + 2h or 4h, ran out of states on six arms round a table too.)
    let fallback = prioritised(c, space);
    let mut outcome = search(c, space, fallback.as_ref().map(|s| s.positions.len() - 1));
    match (&outcome, fallback) {
        (ScheduleOutcome::LimitReached { reached, .. }, Some(mut s)) => {
            s.bound = (s.positions.len() - 1) as f64 / (*reached).max(1) as f64;
            outcome = ScheduleOutcome::Found(s);
        }
        // Nothing shorter exists: the prioritised schedule has the fewest slots.
        (ScheduleOutcome::Infeasible { .. }, Some(mut s)) => {
            s.bound = 1.0;
            outcome = ScheduleOutcome::Found(s);
        }
        _ => {}
    }
    match outcome {
        ScheduleOutcome::Found(s) => ScheduleOutcome::Found(compact(c, space, s)),
        other => other,
    }
}

/// The boxes a slot sweeps from positions `p` with the robots of `moving` (a bit each)
/// moving: a moving robot's slot ahead, a waiting one's box ahead of it too (its last at
/// its end).
fn slot_boxes(space: &CoordinationSpace, p: &[usize], moving: u32) -> Vec<usize> {
    p.iter()
        .zip(&space.slots)
        .enumerate()
        .map(|(k, (&at, &end))| {
            if moving & (1 << k) != 0 {
                at
            } else {
                at.min(end - 1)
            }
        })
        .collect()
}

/// The robots that move from `from` to `to`, a bit each.
fn moving_mask(from: &[usize], to: &[usize]) -> u32 {
    from.iter()
        .zip(to)
        .enumerate()
        .filter(|(_, (a, b))| b > a)
        .fold(0, |m, (k, _)| m | (1 << k))
}

/// Whether the slot from `from` to `to` is allowed: each robot one slot forward or none,
/// within its path, the boxes swept free.
pub(crate) fn slot_allowed(
    c: &Coordination,
    space: &CoordinationSpace,
    from: &[usize],
    to: &[usize],
) -> bool {
    from.iter()
        .zip(to)
        .zip(&c.robots)
        .all(|((&a, &b), r)| (b == a + 1 || (b == a && r.rests_at(a))) && b <= r.slots)
        && space.free_at(&slot_boxes(space, from, moving_mask(from, to)))
}

/// The schedule with every robot's moves as early as the others let them be, the slots as
/// many: a robot's wait followed later by a move becomes the move first, whenever the whole
/// shifted schedule stays allowed, until none can be. A* finds the fewest slots but may
/// spread a robot's waits (move, wait, move); after this a robot waits where it must, in
/// one run, which is where an interlock goes.
fn compact(c: &Coordination, space: &CoordinationSpace, mut s: Schedule) -> Schedule {
    let n = space.slots.len();
    let slots = s.positions.len() - 1;
    let mut changed = true;
    while changed {
        changed = false;
        for k in 0..n {
            for t in 0..slots {
                let here = s.positions[t][k];
                if here >= space.slots[k] || s.positions[t + 1][k] != here {
                    continue;
                }
                let Some(u) = (t + 1..slots).find(|&u| s.positions[u + 1][k] > s.positions[u][k])
                else {
                    continue;
                };
                let mut tried = s.positions.clone();
                for p in tried.iter_mut().take(u + 1).skip(t + 1) {
                    p[k] += 1;
                }
                if (t..=u).all(|v| slot_allowed(c, space, &tried[v], &tried[v + 1])) {
                    s.positions = tried;
                    changed = true;
                }
            }
        }
    }
    s
}

/// The box robot `k` sweeps in slot `t` of `positions` (its row of positions per slot, held
/// at its end past the last).
fn box_of(positions: &[usize], t: usize, end: usize) -> usize {
    let here = positions[t.min(positions.len() - 1)];
    let next = positions[(t + 1).min(positions.len() - 1)];
    if next > here {
        here
    } else {
        here.min(end - 1)
    }
}

/// Prioritised planning: each robot in turn, the earliest arrival over (slot, position)
/// through the schedules of the robots before it, waiting only at waypoints, and staying
/// clear of them at its end until they are done. `None` when a robot finds no way within
/// the horizon (every robot's slots together, twice).
fn prioritised(c: &Coordination, space: &CoordinationSpace) -> Option<Schedule> {
    let n = c.robots.len();
    let horizon = 2 * c.robots.iter().map(|r| r.slots).sum::<usize>() + 1;
    let mut placed: Vec<(usize, Vec<usize>)> = Vec::new();
    for k in 0..n {
        let end = c.robots[k].slots;
        let clear = |t: usize, mine: usize, moving: bool| -> bool {
            let b = if moving { mine } else { mine.min(end - 1) };
            space.alone[k][b] == 0
                && placed.iter().all(|(r, row)| {
                    let mut boxes = vec![0; n];
                    boxes[k] = b;
                    boxes[*r] = box_of(row, t, c.robots[*r].slots);
                    !space.pair_blocked(k, *r, &boxes)
                })
        };
        let done_by = placed.iter().map(|(_, row)| row.len()).max().unwrap_or(0);
        // parent[t][p]: the position at slot t - 1 from which p was reached at slot t.
        let mut reached: Vec<Vec<Option<usize>>> = vec![vec![None; end + 1]; horizon + 1];
        reached[0][0] = Some(0);
        let mut arrival = None;
        'slots: for t in 0..horizon {
            for p in 0..=end {
                if reached[t][p].is_none() {
                    continue;
                }
                if p == end && (t..done_by.max(t + 1)).all(|u| clear(u, end, false)) {
                    arrival = Some(t);
                    break 'slots;
                }
                if p < end && clear(t, p, true) {
                    reached[t + 1][p + 1].get_or_insert(p);
                }
                if (p == end || c.robots[k].rests_at(p)) && clear(t, p, false) {
                    reached[t + 1][p].get_or_insert(p);
                }
            }
        }
        let arrival = arrival?;
        let mut row = vec![end; arrival + 1];
        let mut p = end;
        for t in (1..=arrival).rev() {
            row[t] = p;
            p = reached[t][p].expect("a reached state has a parent");
        }
        row[0] = 0;
        placed.push((k, row));
    }
    let slots = placed.iter().map(|(_, row)| row.len()).max().unwrap_or(1);
    let positions = (0..slots)
        .map(|t| {
            placed
                .iter()
                .map(|(k, row)| row.get(t).copied().unwrap_or(c.robots[*k].slots))
                .collect()
        })
        .collect();
    Some(Schedule {
        positions,
        dt: c.dt,
        bound: f64::INFINITY,
    })
}

/// A* for the fewest slots, pushing no state whose f reaches `beat` slots (a schedule of
/// that many is known); `Infeasible` then means none of fewer slots exists.
fn search(c: &Coordination, space: &CoordinationSpace, beat: Option<usize>) -> ScheduleOutcome {
    let n = c.robots.len();
    let ends: Vec<usize> = c.robots.iter().map(|r| r.slots).collect();
    let boxes = |p: &[usize], moving: u32| slot_boxes(space, p, moving);
    let allowed = |b: &[usize]| space.free_at(b);
    let h = |p: &[usize]| (0..n).map(|k| ends[k] - p[k]).max().unwrap_or(0);
    let mut states: Vec<Vec<usize>> = vec![vec![0; n]];
    let mut index: HashMap<Vec<usize>, u32> = HashMap::new();
    index.insert(vec![0; n], 0);
    let mut g = vec![0usize];
    let mut parent = vec![u32::MAX];
    let mut closed = vec![false];
    let mut open = BinaryHeap::new();
    open.push(Open {
        f: h(&states[0]),
        g: 0,
        progress: 0,
        state: 0,
    });
    let mut furthest = 0u32;
    while let Some(Open {
        f, g: cost, state, ..
    }) = open.pop()
    {
        let s = state as usize;
        if closed[s] || cost > g[s] {
            continue;
        }
        closed[s] = true;
        let p = states[s].clone();
        if p.iter().sum::<usize>() > states[furthest as usize].iter().sum::<usize>() {
            furthest = state;
        }
        if p == ends {
            let mut positions = vec![p];
            let mut at = parent[s];
            while at != u32::MAX {
                positions.push(states[at as usize].clone());
                at = parent[at as usize];
            }
            positions.reverse();
            return ScheduleOutcome::Found(Schedule {
                positions,
                dt: c.dt,
                bound: 1.0,
            });
        }
        if states.len() >= MAX_STATES {
            return ScheduleOutcome::LimitReached {
                states: states.len(),
                reached: f,
            };
        }
        let can_move: u32 = (0..n)
            .filter(|&k| p[k] < ends[k])
            .fold(0, |m, k| m | (1 << k));
        // A robot between waypoints is under way: it may not wait there.
        let must_move: u32 = (0..n)
            .filter(|&k| !c.robots[k].rests_at(p[k]))
            .fold(0, |m, k| m | (1 << k));
        // Every non-empty subset of the robots that can move.
        let mut moving = can_move;
        while moving != 0 {
            if moving & must_move == must_move && allowed(&boxes(&p, moving)) {
                let next: Vec<usize> = (0..n)
                    .map(|k| p[k] + usize::from(moving & (1 << k) != 0))
                    .collect();
                let id = match index.get(&next) {
                    Some(&id) => id,
                    None => {
                        let id = states.len() as u32;
                        index.insert(next.clone(), id);
                        states.push(next.clone());
                        g.push(usize::MAX);
                        parent.push(u32::MAX);
                        closed.push(false);
                        id
                    }
                };
                let i = id as usize;
                if cost + 1 < g[i] && beat.is_none_or(|b| cost + 1 + h(&next) < b) {
                    g[i] = cost + 1;
                    parent[i] = state;
                    open.push(Open {
                        f: cost + 1 + h(&next),
                        g: cost + 1,
                        progress: next.iter().sum(),
                        state: id,
                    });
                }
            }
            moving = (moving - 1) & can_move;
        }
    }
    let positions = states[furthest as usize].clone();
    let blocked = (0..n)
        .filter(|&k| positions[k] < ends[k])
        .map(|k| (k, space.blocker(k, &boxes(&positions, 1 << k))))
        .collect();
    ScheduleOutcome::Infeasible { positions, blocked }
}

/// A wait a controller must program: robot `waits` holds at `at` (s along its own path)
/// until robot `for_robot` has passed `until` (s along its path).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Interlock {
    /// The robot that waits (its name).
    pub waits: String,
    /// Where it waits: seconds along its own path at top speed.
    pub at: f64,
    /// From when to when it waits in the schedule (s).
    pub from: f64,
    /// See `from`.
    pub to: f64,
    /// The robot it waits for (its name), or `None` when no other robot blocks the box
    /// ahead (a wait the schedule chose, not one it needs).
    pub for_robot: Option<String>,
    /// Where the robot waited for has to be before the waiting one goes on (s along its
    /// path).
    pub until: Option<f64>,
}

/// The waits of `schedule`: each run of slots in which a robot that has not finished stays
/// where it is, with the robot whose factor blocks the box ahead of it in the slot before it
/// goes on.
pub fn interlocks(c: &Coordination, space: &CoordinationSpace, s: &Schedule) -> Vec<Interlock> {
    let n = c.robots.len();
    let mut out = Vec::new();
    for k in 0..n {
        let end = c.robots[k].slots;
        let mut slot = 0;
        while slot + 1 < s.positions.len() {
            let here = s.positions[slot][k];
            if here < end && s.positions[slot + 1][k] == here {
                let first = slot;
                while slot + 1 < s.positions.len() && s.positions[slot + 1][k] == here {
                    slot += 1;
                }
                // Its whole way on made one slot earlier (not waiting in its last waiting
                // slot): the first robot it would then meet.
                let mut earlier = s.positions.clone();
                for p in earlier.iter_mut().skip(slot + 1) {
                    p[k] = (p[k] + 1).min(end);
                }
                let blocker = (slot..earlier.len() - 1).find_map(|v| {
                    let boxes = slot_boxes(
                        space,
                        &earlier[v],
                        moving_mask(&earlier[v], &earlier[v + 1]),
                    );
                    (0..n).find(|&r| r != k && space.pair_blocked(k, r, &boxes))
                });
                let resumes = &s.positions[(slot + 1).min(s.positions.len() - 1)];
                out.push(Interlock {
                    waits: c.robots[k].name.clone(),
                    at: c.robots[k].slot_time(here as f64),
                    from: first as f64 * s.dt,
                    to: (slot + 1) as f64 * s.dt,
                    for_robot: blocker.map(|r| c.robots[r].name.clone()),
                    until: blocker.map(|r| c.robots[r].slot_time(resumes[r] as f64)),
                });
            }
            slot += 1;
        }
    }
    out
}

/// Where robots meet: a slot, and the two robots (when a pair, not one robot alone).
pub type Meeting = (usize, Option<(usize, usize)>);

/// The schedule of every robot at top speed from the start, none waiting, if it is free;
/// otherwise the first slot where it is not and the robots that meet there.
pub fn uncoordinated(
    c: &Coordination,
    space: &CoordinationSpace,
) -> std::result::Result<Schedule, Meeting> {
    let n = c.robots.len();
    let longest = c.robots.iter().map(|r| r.slots).max().unwrap_or(0);
    let mut positions = Vec::new();
    for slot in 0..=longest {
        positions.push(
            (0..n)
                .map(|k| slot.min(c.robots[k].slots))
                .collect::<Vec<_>>(),
        );
    }
    for (slot, p) in positions.iter().enumerate().take(longest) {
        let boxes: Vec<usize> = (0..n).map(|k| p[k].min(c.robots[k].slots - 1)).collect();
        if !space.free_at(&boxes) {
            let meet = (0..n)
                .flat_map(|a| (a + 1..n).map(move |b| (a, b)))
                .find(|&(a, b)| space.pair_blocked(a, b, &boxes));
            return Err((slot, meet));
        }
    }
    Ok(Schedule {
        positions,
        dt: c.dt,
        bound: 1.0,
    })
}

/// Everything a coordination answers, as `cspace coordinate` and Python's
/// `cspace.coordinate` report it.
#[derive(Debug, Clone)]
pub struct Report {
    /// The coordination space.
    pub space: CoordinationSpace,
    /// The schedule search's end.
    pub outcome: ScheduleOutcome,
    /// The schedule's waits (empty without a schedule).
    pub interlocks: Vec<Interlock>,
    /// The schedule's rows (time, the scene's configuration; empty without a schedule).
    pub rows: Vec<(f64, Vec<f64>)>,
    /// The schedule replayed with exact distances.
    pub clearance: Option<crate::verify::Clearance>,
    /// Every robot one after another (s).
    pub sequential: f64,
    /// Every robot at once, none waiting (s), and whether that collides: the slot and the
    /// robots that meet there.
    pub together: (f64, Option<Meeting>),
    /// Seconds the coordination space and the schedule search took.
    pub seconds: (f64, f64),
}

/// The coordination of `c`: its space by the exact surfaces, the schedule, its interlocks
/// and its replay. A robot blocked on its own path (by the fixed scene or itself) is refused:
/// no schedule can help it.
///
/// ```
/// use cspace::coordinate::{coordinate, Coordination};
/// use cspace::scene::{example, LoadOptions};
/// let dir = tempfile::tempdir()?;
/// let files = example::write_coordination(dir.path(), 3)?;
/// let task = Coordination::load(&files.task, &LoadOptions::default())?;
/// let report = coordinate(&task)?;
/// let clearance = report.clearance.expect("a schedule, replayed");
/// assert!(clearance.safe);
/// assert!(report.rows.last().unwrap().0 <= report.sequential);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn coordinate(c: &Coordination) -> Result<Report> {
    let clock = std::time::Instant::now();
    let oracle = Oracle::new(c.scene.clone(), crate::verify::DEFAULT_METHOD);
    let space = space(c, &oracle);
    let computed = clock.elapsed().as_secs_f64();
    for (k, r) in c.robots.iter().enumerate() {
        if let Some(slot) = space.alone[k].iter().position(|&x| x == 1) {
            return Err(Error::Config {
                location: r.file.display().to_string(),
                message: format!(
                    "{} is blocked on its own path (by the fixed scene or itself) at {:.2} s: no schedule can help; plan its path again",
                    r.name,
                    slot as f64 * c.dt
                ),
            });
        }
    }
    let outcome = schedule(c, &space);
    let searched = clock.elapsed().as_secs_f64() - computed;
    let (interlocks, rows, clearance) = match &outcome {
        ScheduleOutcome::Found(s) => {
            let rows = s.rows(c);
            let clearance = verify_schedule(c, &oracle, &rows)?;
            (interlocks(c, &space, s), rows, clearance)
        }
        _ => (Vec::new(), Vec::new(), None),
    };
    Ok(Report {
        sequential: c.robots.iter().map(|r| r.slots as f64 * c.dt).sum(),
        together: (
            c.robots
                .iter()
                .map(|r| r.slots as f64 * c.dt)
                .fold(0.0, f64::max),
            uncoordinated(c, &space).err(),
        ),
        space,
        outcome,
        interlocks,
        rows,
        clearance,
        seconds: (computed, searched),
    })
}

/// The clearance of a schedule replayed with exact distances: its rows replayed by
/// [`crate::verify::verify`] at a tenth of the distance each axis moves in a slot at top
/// speed.
pub fn verify_schedule(
    c: &Coordination,
    oracle: &Oracle,
    rows: &[(f64, Vec<f64>)],
) -> Result<Option<crate::verify::Clearance>> {
    let path: Vec<Vec<f64>> = rows.iter().map(|(_, q)| q.clone()).collect();
    crate::verify::verify(oracle, &path, &replay_resolution(c))
}

/// A tenth of what each axis moves in a slot at top speed (task units).
pub fn replay_resolution(c: &Coordination) -> Vec<f64> {
    let (speeds, _) = crate::planning::axis_speeds(&c.scene, None);
    speeds.iter().map(|v| v * c.dt / 10.0).collect()
}

#[cfg(test)]
mod tests;
