//! Checking a task file against its robot, field by field, and building the bodies and the
//! pairs to check. Every error names the task file and the field at fault.

use super::compose::PrefixedSrdf;
use super::packages::PackageIndex;
use super::sane::{check, Quantity, MAX_ANGLE, MAX_LENGTH, MIN_SIZE};
use super::srdf::{self, Srdf};
use super::task::TaskFile;
use super::xacro::{expand, is_xacro};
use super::{Body, GridAxis, Pair, SkipReason, Unit};
use crate::geometry::{covering_radius_bound, estimate_points, sample};
use crate::kinematics::{JointKind, KinematicTree};
use crate::scene::PlacedShape;

/// How far a task value may lie outside a joint's limit, in radians or metres.
const LIMIT_TOLERANCE: f64 = 1e-9;
use crate::{Error, Result};
use std::path::{Path, PathBuf};

/// The most values one axis may have: far more than any grid that fits in memory, few
/// enough that counts never overflow.
const MAX_AXIS_VALUES: u64 = 1 << 40;

/// What the checks refer to: the task file, the robot file and the robot's tree.
pub(super) struct Checker<'a> {
    pub task_path: &'a Path,
    pub robot_path: &'a Path,
    pub tree: &'a KinematicTree,
    /// Planar and floating joints, held at zero.
    pub held: &'a [String],
    /// The task's unit of angles: degrees or radians.
    pub angles: Unit,
}

impl Checker<'_> {
    fn field_error(&self, field: &str, message: String) -> Error {
        Error::TaskField {
            path: self.task_path.into(),
            field: field.into(),
            message,
        }
    }

    fn joint_named(&self, field: &str, name: &str) -> Result<usize> {
        self.tree.joint_index(name).ok_or_else(|| {
            let movable: Vec<&str> = self
                .tree
                .joints
                .iter()
                .filter(|j| j.kind != JointKind::Fixed)
                .map(|j| j.name.as_str())
                .collect();
            self.field_error(
                field,
                format!(
                    "no joint named `{name}` in `{}` (movable joints: {})",
                    self.robot_path.display(),
                    movable.join(", ")
                ),
            )
        })
    }

    /// The unit of joint `j`'s values in the task.
    fn unit(&self, j: usize) -> Unit {
        if self.tree.joints[j].kind.is_rotation() {
            self.angles
        } else {
            Unit::Metre
        }
    }

    fn in_task_units(&self, j: usize, v: f64) -> f64 {
        self.unit(j).from_internal(v)
    }

    /// A hint for a value of a rotation that looks like degrees in a task that reads
    /// radians (`angles = "rad"`): more than a turn in radians, and within one in degrees.
    fn degrees_hint(&self, j: usize, v: f64) -> &'static str {
        let rotation = self.tree.joints[j].kind.is_rotation();
        if rotation
            && self.unit(j) == Unit::Radian
            && v.abs() > std::f64::consts::TAU
            && v.abs() <= 360.0
        {
            " (this task reads angles in radians, `angles = \"rad\"`: is it in degrees? \
             Remove `angles = \"rad\"` to write degrees)"
        } else {
            ""
        }
    }

    fn check_limits(&self, field: &str, j: usize, v: f64) -> Result<()> {
        if let Some((lo, hi)) = self.tree.joints[j].kind.limits() {
            // 1e-9 rad (or m) either way: a limit written to a few decimals in the URDF and
            // the same angle in the task's degrees differ by rounding only.
            let internal = match self.unit(j) {
                Unit::Degree => v.to_radians(),
                _ => v,
            };
            if internal < lo - LIMIT_TOLERANCE || internal > hi + LIMIT_TOLERANCE {
                let (lo_internal, hi_internal) = (lo, hi);
                let shown = |x: f64| (x * 1e9).round() / 1e9;
                let (lo, hi) = (
                    shown(self.in_task_units(j, lo)),
                    shown(self.in_task_units(j, hi)),
                );
                // Limits in radians are odd numbers of degrees (59.989 for 1.047 rad): say
                // by how much, and the nearest value within them to six decimals (the limit
                // rounded when that is within the tolerance, else cut inward), rather than
                // refuse alone.
                let inside = |x: f64| {
                    let r = match self.unit(j) {
                        Unit::Degree => x.to_radians(),
                        _ => x,
                    };
                    r >= lo_internal - LIMIT_TOLERANCE && r <= hi_internal + LIMIT_TOLERANCE
                };
                let (beyond, limit, inward): (f64, f64, fn(f64) -> f64) = if v > hi {
                    (v - hi, hi, f64::floor)
                } else {
                    (lo - v, lo, f64::ceil)
                };
                let rounded = (limit * 1e6).round() / 1e6;
                let within = if inside(rounded) {
                    rounded
                } else {
                    inward(limit * 1e6) / 1e6
                };
                return Err(self.field_error(
                    field,
                    format!(
                        "{v} is outside the limits [{lo}, {hi}] of joint `{}` by {}: \
                         give {within} (the limit, within it), or a value between the limits{}",
                        self.tree.joints[j].name,
                        (beyond * 1e6).round() / 1e6,
                        self.degrees_hint(j, v)
                    ),
                ));
            }
        }
        Ok(())
    }

    /// A joint value, step or bound in task units: finite and within [`MAX_LENGTH`] metres
    /// or [`MAX_ANGLE`] radians.
    fn task_value(&self, field: &str, j: usize, v: f64) -> Result<()> {
        let internal = match self.unit(j) {
            Unit::Degree => v.to_radians(),
            _ => v,
        };
        let quantity = if self.tree.joints[j].kind.is_rotation() {
            Quantity::Angle
        } else {
            Quantity::Length
        };
        check(internal, quantity).map_err(|_| {
            let (limit, unit) = match quantity {
                Quantity::Angle if self.angles == Unit::Degree => (MAX_ANGLE.to_degrees(), "deg"),
                Quantity::Angle => (MAX_ANGLE, "rad"),
                _ => (MAX_LENGTH, "m"),
            };
            self.field_error(
                field,
                format!(
                    "{v} is not a finite number within ±{limit} {unit}{}",
                    self.degrees_hint(j, v)
                ),
            )
        })
    }

    /// Refuses a step that does not divide `end - start` (the grid would silently stop short
    /// of `end`), unless the axis covers the full circle, whose last value is one step short
    /// of the first by design.
    fn step_fits(&self, i: usize, axis: &GridAxis, overridden: bool) -> Result<()> {
        let last = axis.value(axis.count - 1);
        let slack = 1e-9 * axis.step.max(1.0);
        if axis.wraps || (last - axis.end).abs() <= slack {
            return Ok(());
        }
        let span = axis.end - axis.start;
        let fitting_step = span / (span / axis.step).round().max(1.0);
        let field = if overridden {
            "steps".to_string()
        } else {
            format!("axis[{i}].step")
        };
        Err(self.field_error(
            &field,
            format!(
                "step {} does not divide end - start = {span} of axis `{}`: the grid would stop \
                 at {last}, short of end = {}. Use end = {last} or {}, or a step of {fitting_step}",
                axis.step,
                axis.joint,
                axis.end,
                last + axis.step,
            ),
        ))
    }

    fn movable(&self, field: &str, j: usize) -> Result<()> {
        let joint = &self.tree.joints[j];
        if self.held.contains(&joint.name) {
            return Err(self.field_error(
                field,
                format!(
                    "joint `{}` is planar or floating: cspace holds such joints at zero; place \
                     the robot with a [[robot]] base pose instead",
                    joint.name
                ),
            ));
        }
        if joint.kind == JointKind::Fixed {
            return Err(self.field_error(field, format!("joint `{}` is fixed", joint.name)));
        }
        if let Some(m) = joint.mimic {
            return Err(self.field_error(
                field,
                format!(
                    "joint `{}` mimics `{}`: set the leader instead",
                    joint.name, self.tree.joints[m.leader].name
                ),
            ));
        }
        Ok(())
    }

    /// `safe_distance` and `point_spacing`: positive, and delta >= sqrt(3)/2 d_m unless
    /// the task allows otherwise.
    pub fn lengths(&self, task: &TaskFile) -> Result<()> {
        for (field, v) in [
            ("safe_distance", task.safe_distance),
            ("point_spacing", task.point_spacing),
        ] {
            if check(v, Quantity::Size).is_err() {
                return Err(self.field_error(
                    field,
                    format!("{v} is not a positive length of at least {MIN_SIZE:e} m and at most {MAX_LENGTH} m"),
                ));
            }
        }
        let needed = covering_radius_bound(task.point_spacing);
        if task.safe_distance < needed && !task.allow_unsafe_spacing {
            return Err(self.field_error(
                "safe_distance",
                format!(
                    "{} m is below sqrt(3)/2 * point_spacing = {needed:.6} m. Two point clouds \
                     can then pass within safe_distance of each other with no pair of samples \
                     that close, so collisions would be missed (the paper's condition \
                     delta >= sqrt(3)/2 * d_m is necessary and sufficient). Lower \
                     point_spacing, raise safe_distance, or set allow_unsafe_spacing = true.",
                    task.safe_distance
                ),
            ));
        }
        Ok(())
    }

    /// The grid axes and their joints; `steps` replaces the task's steps (one for all axes
    /// or one per axis).
    ///
    /// Long because it checks the task's `[[axis]]` entries field by field (joint, range,
    /// step, unit, wrap), table-like, each with its own message.
    pub fn axes(
        &self,
        task: &TaskFile,
        steps: Option<&[f64]>,
    ) -> Result<(Vec<GridAxis>, Vec<usize>)> {
        if task.axis.is_empty() {
            return Err(self.field_error("axis", "the task has no [[axis]] entry".into()));
        }
        if let Some(steps) = steps {
            if steps.len() != 1 && steps.len() != task.axis.len() {
                return Err(Error::Setting {
                    setting: crate::Setting::Steps,
                    message: format!(
                        "give one step or {} (one per axis), not {}",
                        task.axis.len(),
                        steps.len()
                    ),
                });
            }
        }
        let mut axes = Vec::new();
        let mut axis_joints = Vec::new();
        for (i, spec) in task.axis.iter().enumerate() {
            let field = |name: &str| format!("axis[{i}].{name}");
            let j = self.joint_named(&field("joint"), &spec.joint)?;
            self.movable(&field("joint"), j)?;
            if let Some(first) = axis_joints.iter().position(|&a| a == j) {
                return Err(self.field_error(
                    &field("joint"),
                    format!(
                        "joint `{}` is already axis[{first}]: each joint is one axis",
                        spec.joint
                    ),
                ));
            }
            let step = match &steps {
                Some(s) if s.len() == 1 => s[0],
                Some(s) => s[i],
                None => spec.step,
            };
            let limits = self.tree.joints[j]
                .kind
                .limits()
                .map(|(lo, hi)| (self.in_task_units(j, lo), self.in_task_units(j, hi)));
            let start = spec.start.unwrap_or(limits.map_or(0.0, |l| l.0));
            let end = match (spec.end, limits) {
                (Some(e), _) => e,
                // The last grid value within the upper limit: an end the user did not write
                // is not one the step must divide.
                (None, Some((_, hi))) if step > 0.0 && hi >= start => {
                    let last = start + ((hi - start) / step + 1e-9).floor() * step;
                    // Rounded off at 1e-12 so that `info` shows -0.0718, not
                    // -0.07180000000000009; well inside the limit tolerance.
                    (last * 1e12).round() / 1e12
                }
                (None, Some((_, hi))) => hi,
                (None, None) => start + self.angles.turn().unwrap_or(360.0) - step,
            };
            // An overriding step is the caller's, not the task file's.
            let step_field = if steps.is_some() {
                "steps".to_string()
            } else {
                field("step")
            };
            for (name, v) in [
                (field("start"), start),
                (field("end"), end),
                (step_field.clone(), step),
            ] {
                self.task_value(&name, j, v)?;
            }
            if step <= 0.0 {
                return Err(self.field_error(&step_field, format!("{step} must be positive")));
            }
            if end < start {
                return Err(
                    self.field_error(&field("end"), format!("{end} is below start {start}"))
                );
            }
            self.check_limits(&field("start"), j, start)?;
            self.check_limits(&field("end"), j, end)?;
            let unit = self.unit(j);
            let values = ((end - start) / step).floor() + 1.0;
            if values > MAX_AXIS_VALUES as f64 {
                return Err(self.field_error(
                    &step_field,
                    format!(
                        "{step} over {}..{} gives {values:.3e} values, more than the \
                         {MAX_AXIS_VALUES} an axis may have",
                        start, end
                    ),
                ));
            }
            let mut axis = GridAxis::new(&spec.joint, unit, start, end, step);
            // A grid that covers a full turn wraps only where the joint can go round: a
            // continuous joint, or a turn strictly inside its limits. A revolute joint of
            // exactly ±180° must not be driven across its seam the short way.
            if let Some((lo, hi)) = limits {
                let turn = unit.turn().unwrap_or(f64::INFINITY);
                axis.wraps &= lo < start - 1e-9 && start + turn < hi - 1e-9;
            }
            self.step_fits(i, &axis, steps.is_some())?;
            axes.push(axis);
            axis_joints.push(j);
        }
        let cells = axes
            .iter()
            .try_fold(1u64, |n, a| n.checked_mul(a.count as u64));
        if cells.is_none() {
            return Err(self.field_error(
                "axis",
                format!(
                    "the grid has more than 2^64 cells ({})",
                    axes.iter()
                        .map(|a| a.count.to_string())
                        .collect::<Vec<_>>()
                        .join(" x ")
                ),
            ));
        }
        Ok((axes, axis_joints))
    }

    /// Every joint's value when no axis moves it (internal units), from `[joints]`.
    pub fn joint_values(&self, task: &TaskFile, axis_joints: &[usize]) -> Result<Vec<f64>> {
        let mut base_joint_values = vec![0.0; self.tree.joints.len()];
        let mut followers = Vec::new();
        for (name, &v) in &task.joints {
            let field = format!("joints.{name}");
            let j = self.joint_named(&field, name)?;
            if self.tree.joints[j].mimic.is_some() {
                // Checked once the leaders' values are known.
                followers.push((field, j, v));
                continue;
            }
            self.movable(&field, j)?;
            if axis_joints.contains(&j) {
                return Err(self.field_error(
                    &field,
                    format!("joint `{name}` is a C-space axis; its value comes from the grid"),
                ));
            }
            self.task_value(&field, j, v)?;
            self.check_limits(&field, j, v)?;
            base_joint_values[j] = match self.unit(j) {
                Unit::Degree => v.to_radians(),
                _ => v,
            };
        }
        for (field, j, v) in followers {
            let m = self.tree.joints[j].mimic.expect("a follower");
            let leader = &self.tree.joints[m.leader];
            if axis_joints.contains(&m.leader) {
                return Err(self.field_error(
                    &field,
                    format!(
                        "joint `{}` mimics `{}`, a C-space axis: its value follows the grid",
                        self.tree.joints[j].name, leader.name
                    ),
                ));
            }
            let expected =
                self.in_task_units(j, m.multiplier * base_joint_values[m.leader] + m.offset);
            if (expected - v).abs() > 1e-9 * (1.0 + expected.abs()) {
                return Err(self.field_error(
                    &field,
                    format!(
                        "{v} disagrees with its leader: `{}` mimics `{}` ({} x leader + {}), which \
                         gives {expected}; give the leader's value, or this one",
                        self.tree.joints[j].name, leader.name, m.multiplier, m.offset
                    ),
                ));
            }
        }
        for (j, joint) in self.tree.joints.iter().enumerate() {
            if joint.mimic.is_none()
                && !axis_joints.contains(&j)
                && !task.joints.contains_key(&joint.name)
            {
                self.check_limits(&format!("joints.{}", joint.name), j, 0.0)
                    .map_err(|_| {
                        self.field_error(
                            &format!("joints.{}", joint.name),
                            format!(
                                "joint `{}` defaults to 0, which is outside its limits: give it a \
                             value in [joints]",
                                joint.name
                            ),
                        )
                    })?;
            }
        }
        Ok(base_joint_values)
    }

    /// The pairs disabled by the task file and its SRDF files, what the SRDFs say (as bytes,
    /// for the input hash), and the SRDF files read.
    pub fn disabled_pairs(
        &self,
        task: &TaskFile,
        dir: &Path,
        packages: &PackageIndex,
        xacro_args: &[(String, String)],
        robot_srdfs: &[PrefixedSrdf],
    ) -> Result<(Srdf, Vec<u8>, Vec<PathBuf>)> {
        let mut all = Srdf::default();
        for (k, names) in task.collision.disable.iter().enumerate() {
            let [a, b] = names.as_slice() else {
                return Err(self.field_error(
                    &format!("collision.disable[{k}]"),
                    format!(
                        "{} names given ({}): each entry is a pair of two links",
                        names.len(),
                        names.join(", ")
                    ),
                ));
            };
            if a == b {
                return Err(self.field_error(
                    &format!("collision.disable[{k}]"),
                    format!("names link `{a}` twice"),
                ));
            }
            for name in [a, b] {
                if self.tree.link_index(name).is_none() {
                    return Err(self.field_error(
                        &format!("collision.disable[{k}]"),
                        format!("no link named `{name}` in `{}`", self.robot_path.display()),
                    ));
                }
            }
            all.disabled.push([a.clone(), b.clone()]);
        }
        let mut bytes = Vec::new();
        let mut files = Vec::new();
        let names = task
            .collision
            .srdf
            .as_ref()
            .map(|s| s.names())
            .unwrap_or_default();
        let mut srdfs: Vec<PrefixedSrdf> = names
            .iter()
            .enumerate()
            .map(|(k, name)| PrefixedSrdf {
                path: dir.join(name),
                field: if names.len() == 1 {
                    "collision.srdf".to_string()
                } else {
                    format!("collision.srdf[{k}]")
                },
                prefix: String::new(),
                xacro_args: xacro_args.to_vec(),
            })
            .collect();
        srdfs.extend(robot_srdfs.iter().cloned());
        for PrefixedSrdf {
            path,
            field,
            prefix,
            xacro_args,
        } in srdfs
        {
            if !path.exists() {
                return Err(self.field_error(&field, format!("no such file `{}`", path.display())));
            }
            let text = if is_xacro(&path) {
                expand(&path, &xacro_args, packages)?
            } else {
                crate::files::read_text(&path)?
            };
            // Entries for links the robot lacks (an SRDF for the whole robot read for one
            // arm of it) are skipped and listed, as MoveIt warns and skips them.
            let srdf = srdf::parse(&text, &path)?
                .prefixed(&prefix)
                .known_links_only(|link| self.tree.link_index(link).is_some());
            bytes.extend(
                format!(
                    "{:?}{:?}{:?}",
                    srdf.disabled, srdf.default_disabled, srdf.enabled
                )
                .bytes(),
            );
            all.extend(srdf);
            files.push(path);
        }
        Ok((all, bytes, files))
    }
}

/// Bytes a sample costs while clouds are built and indexed (the point, its merge key, its
/// share of the trees), measured on the example with some margin.
const BYTES_PER_POINT: u64 = 128;

/// The most points the clouds may have: `max_points` when given, otherwise what half the
/// available memory holds.
fn point_limit(max_points: Option<u64>) -> (u64, String) {
    match max_points {
        Some(n) => (n, format!("{n} points (--max-points)")),
        None => {
            let available = crate::files::available_memory().unwrap_or(16 << 30);
            let n = available / 2 / BYTES_PER_POINT;
            (
                n,
                format!(
                    "{n} points (half the {} MiB of memory available, at {BYTES_PER_POINT} \
                     bytes a point)",
                    available >> 20
                ),
            )
        }
    }
}

/// Links with collision geometry, sampled into point clouds in their own frames. The point
/// count is estimated first, and a spacing that would need more than the limit is refused.
pub(super) fn sample_bodies(
    collision: &[Vec<PlacedShape>],
    tree: &KinematicTree,
    task: &TaskFile,
    axes_of: &dyn Fn(&[usize]) -> Vec<usize>,
    max_points: Option<u64>,
) -> Result<Vec<Body>> {
    let (limit, limit_text) = point_limit(max_points);
    let mut total = 0.0;
    let mut largest = (0.0, 0);
    for (link, shapes) in collision.iter().enumerate() {
        let estimate: f64 = shapes
            .iter()
            .map(|s| estimate_points(&s.shape, task.point_spacing, task.sampling))
            .sum();
        total += estimate;
        if estimate > largest.0 {
            largest = (estimate, link);
        }
    }
    if total > limit as f64 {
        return Err(Error::TooLarge {
            what: format!("point clouds at point_spacing = {} m", task.point_spacing),
            estimate: format!(
                "about {total:.3e} points (link `{}` alone about {:.3e})",
                tree.links[largest.1], largest.0
            ),
            limit: limit_text,
            advice: "raise point_spacing (the count grows as its inverse square, or cube for \
                     volume sampling), check mesh scales and box sizes, or pass --max-points"
                .into(),
        });
    }
    let mut bodies = Vec::new();
    for (link, shapes) in collision.iter().enumerate() {
        if shapes.is_empty() {
            continue;
        }
        let mut points = Vec::new();
        for shape in shapes {
            let local =
                sample(&shape.shape, task.point_spacing, task.sampling).map_err(|message| {
                    Error::Mesh {
                        path: PathBuf::from(&shape.source),
                        message: format!("link `{}`: {message}", tree.links[link]),
                    }
                })?;
            points.extend(local.into_iter().map(|p| shape.origin.transform_point3(p)));
        }
        bodies.push(Body {
            name: tree.links[link].clone(),
            link,
            points,
            shapes: shapes.clone(),
            axes: axes_of(&tree.path_from_root(link)),
        });
    }
    Ok(bodies)
}

/// The pairs to check, moving against fixed first and then moving against moving (the
/// order of the paper's Algorithm 1), and the pairs skipped with their reasons.
pub(super) fn choose_pairs(
    tree: &KinematicTree,
    bodies: &[Body],
    disabled: &Srdf,
    axes_of: &dyn Fn(&[usize]) -> Vec<usize>,
) -> (Vec<Pair>, Vec<(usize, usize, SkipReason)>) {
    let is_disabled = |a: &str, b: &str| disabled.disables(a, b);
    let mut has_geometry = vec![false; tree.links.len()];
    for b in bodies {
        has_geometry[b.link] = true;
    }
    let adjacency = tree.adjacency(&has_geometry);

    let mut moving_fixed = Vec::new();
    let mut moving_moving = Vec::new();
    let mut skipped = Vec::new();
    for a in 0..bodies.len() {
        for b in a + 1..bodies.len() {
            let (ba, bb) = (&bodies[a], &bodies[b]);
            let pair_axes = axes_of(&tree.joints_between(ba.link, bb.link));
            let reason = if tree.adjacent(ba.link, bb.link) || adjacency.adjacent(ba.link, bb.link)
            {
                Some(SkipReason::Adjacent)
            } else if is_disabled(&ba.name, &bb.name) {
                Some(SkipReason::Disabled)
            } else if pair_axes.is_empty() {
                Some(SkipReason::Static)
            } else {
                None
            };
            if let Some(r) = reason {
                skipped.push((a, b, r));
                continue;
            }
            // Moving body first, as the paper's MPC_i against FPC_k.
            let (a, b) = if ba.is_moving() { (a, b) } else { (b, a) };
            let (la, lb) = (bodies[a].link, bodies[b].link);
            let frame = tree.common_ancestor(la, lb);
            let pair = Pair {
                a,
                b,
                axes: pair_axes,
                frame,
                path_a: tree.path_between(frame, la),
                path_b: tree.path_between(frame, lb),
                hash: String::new(),
            };
            if bodies[a].is_moving() && bodies[b].is_moving() {
                moving_moving.push(pair);
            } else {
                moving_fixed.push(pair);
            }
        }
    }
    moving_fixed.sort_by_key(|p| (p.a, p.b));
    let mut pairs = moving_fixed;
    pairs.extend(moving_moving);
    (pairs, skipped)
}
