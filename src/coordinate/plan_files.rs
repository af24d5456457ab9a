//! A coordination's answer as files, and read back: what `cspace coordinate --out` and
//! Python's `cspace.coordinate(out=...)` write, and what `cspace render coordination` and
//! `cspace view --plan` read. A plan directory holds `schedule.csv` (every robot, `cspace
//! verify` replays it), each robot's `NAME.trajectory.csv` and `.yaml` (ROS
//! JointTrajectory, radians and metres), `interlocks.csv` and `coordination.npz` (the
//! factors, their blocking body pairs and the schedule's positions, versioned).
//!
//! Reading one back checks it against the task as it is now: every robot's slots and the
//! slot time the same, every cell 0 or 1 with a blocking pair where it is 1, and the
//! schedule allowed by those factors slot by slot. A plan of a task edited since, or an
//! altered file, is refused rather than drawn as free.

use super::{slot_allowed, Coordination, CoordinationSpace, Interlock, Report, Schedule};
use crate::{Error, Result};
use ndarray::{Array1, Array2};
use std::fmt::Write as _;
use std::path::Path;

/// The version of `coordination.npz`'s layout.
pub const PLAN_VERSION: u32 = 1;

/// The file that holds the coordination space and the schedule.
pub const PLAN_FILE: &str = "coordination.npz";

/// SHA-256 of everything a coordination's answer depends on: the scene's inputs (URDF,
/// meshes, task), the slot time, and every robot's path, timing and slots. A plan read for a
/// coordination whose fingerprint differs is refused: an obstacle moved since would
/// otherwise be drawn where it was.
pub fn fingerprint(c: &Coordination) -> String {
    use sha2::{Digest, Sha256};
    let mut h = Sha256::new();
    h.update(c.scene.input_hash().as_bytes());
    h.update(c.dt.to_le_bytes());
    h.update(super::space::SUBDIVISIONS.to_le_bytes());
    for r in &c.robots {
        h.update(r.name.as_bytes());
        h.update([0]);
        for &a in &r.axes {
            h.update((a as u64).to_le_bytes());
        }
        for v in r.waypoints.iter().flatten().chain(&r.times) {
            h.update(v.to_le_bytes());
        }
        for &(a, b, peak) in &r.shapes {
            h.update([a, b, peak].map(f64::to_le_bytes).concat());
        }
        for &f in &r.first_slots {
            h.update((f as u64).to_le_bytes());
        }
    }
    format!("{:x}", h.finalize())
}

/// The names of the files [`write_plan`] and [`crate::render::coordination_pictures`]
/// write into a plan directory for `c`.
pub fn plan_file_names(c: &Coordination) -> Vec<String> {
    let mut names: Vec<String> = ["schedule.csv", "interlocks.csv", PLAN_FILE, "timeline.png"]
        .map(String::from)
        .into();
    for (k, r) in c.robots.iter().enumerate() {
        names.push(format!("{}.trajectory.csv", r.name));
        names.push(format!("{}.trajectory.yaml", r.name));
        for other in &c.robots[k + 1..] {
            names.push(format!("diagram-{}--{}.png", r.name, other.name));
        }
    }
    names
}

/// Refuses plan directory `out` for `c` before any work: a file, a missing parent, or a
/// directory where a file of the plan would overwrite one of the task's inputs.
pub fn check_plan_dir(c: &Coordination, task: &Path, out: &Path, flag: &str) -> Result<()> {
    let mut inputs = c.scene.input_files().to_vec();
    inputs.push(task.to_path_buf());
    inputs.extend(c.robots.iter().map(|r| r.file.clone()));
    crate::files::check_output_dir(out, flag, &inputs, &plan_file_names(c))
}

/// Writes the answer `report` of `c` (with its schedule `s`) into directory `out`, made if
/// absent. Pictures are [`crate::render::coordination_pictures`]'s.
pub fn write_plan(c: &Coordination, report: &Report, s: &Schedule, out: &Path) -> Result<()> {
    std::fs::create_dir(out)
        .or_else(|e| if out.is_dir() { Ok(()) } else { Err(e) })
        .map_err(|e| Error::io(out, e))?;
    let write = |name: &str, text: String| -> Result<()> {
        crate::files::write_atomically(&out.join(name), |f| {
            std::io::Write::write_all(f, text.as_bytes())
        })
    };
    let axes = c.scene.axis_names();
    let mut all = format!("time,{}\n", axes.join(","));
    for (t, q) in &report.rows {
        let _ = writeln!(all, "{t:?},{}", join(q));
    }
    write("schedule.csv", all)?;
    for r in &c.robots {
        let joints: Vec<&str> = r.axes.iter().map(|&a| axes[a]).collect();
        let mut csv = format!("time,{}\n", joints.join(","));
        // ROS trajectory_msgs/JointTrajectory, as `ros2 topic echo` prints one.
        let mut yaml = format!(
            "joint_names: [{}]\npoints:\n",
            joints
                .iter()
                .map(|j| format!("'{j}'"))
                .collect::<Vec<_>>()
                .join(", ")
        );
        for (t, q) in &report.rows {
            let own: Vec<f64> = r.axes.iter().map(|&a| q[a]).collect();
            let _ = writeln!(csv, "{t:?},{}", join(&own));
            let internal: Vec<f64> = r
                .axes
                .iter()
                .zip(&own)
                .map(|(&a, &v)| c.scene.axes()[a].to_internal(v))
                .collect();
            let sec = t.floor();
            let _ = write!(
                yaml,
                "- positions: [{}]\n  time_from_start: {{sec: {}, nanosec: {}}}\n",
                join_with(&internal, ", "),
                sec as u64,
                ((t - sec) * 1e9).round() as u64
            );
        }
        write(&format!("{}.trajectory.csv", r.name), csv)?;
        write(&format!("{}.trajectory.yaml", r.name), yaml)?;
    }
    write("interlocks.csv", interlock_table(&report.interlocks))?;
    write_npz(c, &report.space, s, &out.join(PLAN_FILE))
}

/// The interlocks as the CSV table a controller programmer reads.
pub fn interlock_table(locks: &[Interlock]) -> String {
    let mut table = String::from("waits,at_s,from_s,to_s,for,until_s\n");
    for l in locks {
        let _ = writeln!(
            table,
            "{},{:.4},{:.4},{:.4},{},{}",
            l.waits,
            l.at,
            l.from,
            l.to,
            l.for_robot.as_deref().unwrap_or(""),
            l.until.map_or(String::new(), |u| format!("{u:.4}"))
        );
    }
    table
}

fn pair_name(c: &Coordination, a: usize, b: usize) -> String {
    format!("{}--{}", c.robots[a].name, c.robots[b].name)
}

fn write_npz(c: &Coordination, space: &CoordinationSpace, s: &Schedule, path: &Path) -> Result<()> {
    crate::files::write_atomically(path, |file| {
        let mut npz = ndarray_npy::NpzWriter::new(file);
        let mut add = || -> std::result::Result<(), Box<dyn std::error::Error>> {
            npz.add_array("version", &Array1::from(vec![PLAN_VERSION]))?;
            npz.add_array("dt", &Array1::from(vec![c.dt]))?;
            npz.add_array("inputs", &Array1::from(fingerprint(c).into_bytes()))?;
            npz.add_array("bound", &Array1::from(vec![s.bound]))?;
            npz.add_array("unproven", &Array1::from(vec![space.unproven]))?;
            let slots: Vec<u32> = space.slots.iter().map(|&n| n as u32).collect();
            npz.add_array("slots", &Array1::from(slots))?;
            for (k, r) in c.robots.iter().enumerate() {
                npz.add_array(
                    format!("alone/{}", r.name),
                    &Array1::from(space.alone[k].clone()),
                )?;
            }
            for (((a, b), cells), labels) in space.pairs.iter().zip(&space.labels) {
                let shape = (space.slots[*a], space.slots[*b]);
                let name = pair_name(c, *a, *b);
                npz.add_array(
                    format!("pair/{name}"),
                    &Array2::from_shape_vec(shape, cells.clone())?,
                )?;
                npz.add_array(
                    format!("labels/{name}"),
                    &Array2::from_shape_vec(shape, labels.clone())?,
                )?;
            }
            let positions: Vec<u32> = s.positions.iter().flatten().map(|&p| p as u32).collect();
            npz.add_array(
                "schedule",
                &Array2::from_shape_vec((s.positions.len(), c.robots.len()), positions)?,
            )?;
            Ok(())
        };
        add().map_err(|e| std::io::Error::other(e.to_string()))?;
        npz.finish().map(|_| ()).map_err(std::io::Error::other)
    })
}

/// The coordination space and schedule in plan directory `dir`, written for `c`: refused
/// when they do not belong to `c` as it is now, or do not hold together.
pub fn read_plan(c: &Coordination, dir: &Path) -> Result<(CoordinationSpace, Schedule)> {
    let path = dir.join(PLAN_FILE);
    let bad = |message: String| Error::CSpaceFile {
        path: path.clone(),
        message,
    };
    let file = std::fs::File::open(&path).map_err(|e| Error::io(&path, e))?;
    let mut npz = ndarray_npy::NpzReader::new(file)
        .map_err(|e| bad(format!("not a coordination plan ({e})")))?;
    let version: Array1<u32> = npz
        .by_name("version")
        .map_err(|e| bad(format!("no `version` ({e}): not a coordination plan")))?;
    if version.as_slice() != Some(&[PLAN_VERSION][..]) {
        return Err(bad(format!(
            "version {:?}; this cspace reads version {PLAN_VERSION}",
            version.to_vec()
        )));
    }
    let mut array1 = |name: &str| -> Result<Array1<f64>> {
        npz.by_name(name).map_err(|e| bad(format!("`{name}`: {e}")))
    };
    let dt = array1("dt")?;
    let bound = array1("bound")?;
    let (dt, bound) = match (dt.as_slice(), bound.as_slice()) {
        (Some(&[dt]), Some(&[bound])) => (dt, bound),
        _ => return Err(bad("`dt` and `bound` must hold one number each".into())),
    };
    if dt != c.dt {
        return Err(bad(format!(
            "written with slots of {dt} s, the task now has {} s: coordinate it again",
            c.dt
        )));
    }
    if !(bound.is_finite() && bound >= 1.0) {
        return Err(bad(format!("`bound` is {bound}: at least 1")));
    }
    let unproven: Array1<u64> = npz
        .by_name("unproven")
        .map_err(|e| bad(format!("`unproven`: {e}")))?;
    let unproven = match unproven.as_slice() {
        Some(&[u]) => u,
        _ => return Err(bad("`unproven` must hold one number".into())),
    };
    let inputs: Array1<u8> = npz
        .by_name("inputs")
        .map_err(|e| bad(format!("`inputs`: {e}")))?;
    if inputs.to_vec() != fingerprint(c).into_bytes() {
        return Err(bad(
            "written for other inputs: the task, a path, a joint limit or a file the scene reads has changed since; coordinate it again".into(),
        ));
    }
    let slots: Array1<u32> = npz
        .by_name("slots")
        .map_err(|e| bad(format!("`slots`: {e}")))?;
    let expected: Vec<u32> = c.robots.iter().map(|r| r.slots as u32).collect();
    if slots.to_vec() != expected {
        return Err(bad(format!(
            "written for robots of {:?} slots, the task's paths now take {expected:?}: coordinate it again",
            slots.to_vec()
        )));
    }
    let cell_values = |name: &str, cells: &[u8]| -> Result<()> {
        match cells.iter().position(|&x| x > 1) {
            Some(i) => Err(bad(format!("`{name}` cell {i} is {}: 0 or 1", cells[i]))),
            None => Ok(()),
        }
    };
    let mut alone = Vec::new();
    for r in &c.robots {
        let name = format!("alone/{}", r.name);
        let cells: Array1<u8> = npz
            .by_name(&name)
            .map_err(|e| bad(format!("`{name}`: {e} (robots renamed since?)")))?;
        if cells.len() != r.slots {
            return Err(bad(format!(
                "`{name}` has {} cells, not {}",
                cells.len(),
                r.slots
            )));
        }
        cell_values(&name, cells.as_slice().unwrap_or_default())?;
        alone.push(cells.to_vec());
    }
    let pairs_in_scene = c.scene.pairs().len() as u32;
    let n = c.robots.len();
    let (mut pairs, mut labels) = (Vec::new(), Vec::new());
    for a in 0..n {
        for b in a + 1..n {
            let name = pair_name(c, a, b);
            let cells: Array2<u8> = npz
                .by_name(&format!("pair/{name}"))
                .map_err(|e| bad(format!("`pair/{name}`: {e}")))?;
            let named: Array2<u32> = npz
                .by_name(&format!("labels/{name}"))
                .map_err(|e| bad(format!("`labels/{name}`: {e}")))?;
            let shape = [c.robots[a].slots, c.robots[b].slots];
            if cells.shape() != shape || named.shape() != shape {
                return Err(bad(format!(
                    "`pair/{name}` or `labels/{name}` is not {shape:?} cells"
                )));
            }
            let (cells, named): (Vec<u8>, Vec<u32>) = (
                cells.iter().copied().collect(),
                named.iter().copied().collect(),
            );
            cell_values(&format!("pair/{name}"), &cells)?;
            if let Some(i) = (0..cells.len())
                .find(|&i| (cells[i] == 1) != (named[i] != 0) || named[i] > pairs_in_scene)
            {
                return Err(bad(format!(
                    "`labels/{name}` cell {i} ({}) does not name the pair blocking `pair/{name}` ({})",
                    named[i], cells[i]
                )));
            }
            pairs.push(((a, b), cells));
            labels.push(named);
        }
    }
    let space = CoordinationSpace {
        slots: c.robots.iter().map(|r| r.slots).collect(),
        alone,
        pairs,
        labels,
        unproven,
        distances: 0,
    };
    let rows: Array2<u32> = npz
        .by_name("schedule")
        .map_err(|e| bad(format!("`schedule`: {e}")))?;
    if rows.ncols() != n || rows.nrows() < 2 {
        return Err(bad(format!(
            "`schedule` is {:?}: at least two rows of {n} positions",
            rows.shape()
        )));
    }
    let positions: Vec<Vec<usize>> = rows
        .rows()
        .into_iter()
        .map(|r| r.iter().map(|&p| p as usize).collect())
        .collect();
    let ends: Vec<usize> = c.robots.iter().map(|r| r.slots).collect();
    if positions[0].iter().any(|&p| p != 0) || positions[positions.len() - 1] != ends {
        return Err(bad(
            "`schedule` must start with every robot at 0 and end with each at its path's end"
                .into(),
        ));
    }
    if let Some(k) = positions
        .windows(2)
        .position(|w| !slot_allowed(c, &space, &w[0], &w[1]))
    {
        return Err(bad(format!(
            "`schedule` slot {k} ({:?} to {:?}) is not allowed by the factors (a robot moves back, skips, waits off a waypoint, or meets another)",
            positions[k],
            positions[k + 1]
        )));
    }
    Ok((
        space,
        Schedule {
            positions,
            dt,
            bound,
        },
    ))
}

fn join(values: &[f64]) -> String {
    join_with(values, ",")
}

fn join_with(values: &[f64], separator: &str) -> String {
    values
        .iter()
        .map(|v| format!("{v:?}"))
        .collect::<Vec<_>>()
        .join(separator)
}
