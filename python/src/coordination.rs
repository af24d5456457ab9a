//! `cspace.coordinate`: robots on their own paths (the library's `coordinate`), as a dict of
//! numbers, lists and numpy arrays.

use crate::calls::{load_options, off_the_gil, to_python};
use crate::errors::raise;
use cspace::coordinate::{Coordination, GivenPath, ScheduleOutcome};
use numpy::{PyArray, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

/// A path given as an array: its joints, and its `(waypoints, joints)` array.
type GivenArray<'py> = (Vec<String>, Bound<'py, PyAny>);

/// Robots that each follow a path of their own: when each may move so that they never meet.
///
/// `task` is a coordination task (its axes are paths, `[[axis]] path = "a.csv"`); `paths`
/// may give some of them as arrays instead of files: `{"a.csv": (["a_shoulder", "a_elbow"],
/// waypoints)}`, the waypoints an `(n, joints)` array in task units. Returns a dict:
/// "robots" (name, joints, duration at top speed, slots), "dt", "factors" (per robot pair
/// "a--b", a `uint8` array over the two robots' slots, 1 where blocked), "alone", "unproven",
/// "status" ("found", "infeasible", "limit-reached"), "sequential" and "together" (the times
/// of one robot after another and of all at once) with "together_collides"; when found,
/// "makespan", "schedule" (each slot's positions, `(slots + 1, robots)`), "times" and
/// "configs" (the trajectory of all robots, every axis, every quarter slot), "axes", "interlocks" and
/// "clearance" (the schedule replayed with exact distances); when infeasible, "positions"
/// and "blocked" (robot, and the robot that blocks it or None).
///
/// `out`, a directory, receives what `cspace coordinate --out` writes there (the schedule,
/// every robot's trajectory as CSV and JointTrajectory YAML, the interlocks, the
/// coordination space and the pictures) when a schedule is found; it is checked before
/// any work.
#[pyfunction]
#[pyo3(signature = (task, paths=None, package_paths=None, xacro_args=None, out=None))]
pub(crate) fn coordinate<'py>(
    py: Python<'py>,
    task: PathBuf,
    paths: Option<BTreeMap<String, GivenArray<'py>>>,
    package_paths: Option<Vec<PathBuf>>,
    xacro_args: Option<BTreeMap<String, String>>,
    out: Option<PathBuf>,
) -> PyResult<Bound<'py, PyDict>> {
    let mut given = BTreeMap::new();
    for (name, (joints, waypoints)) in paths.unwrap_or_default() {
        let array = py
            .import("numpy")?
            .call_method1("ascontiguousarray", (waypoints, "float64"))?
            .cast_into::<PyArrayDyn<f64>>()?;
        let shape = array.shape().to_vec();
        if shape.len() != 2 || shape[1] != joints.len() {
            return Err(raise(cspace::Error::Config {
                location: format!("paths[{name:?}]"),
                message: format!(
                    "an array of shape {shape:?}: give (waypoints, {}), a column a joint",
                    joints.len()
                ),
            }));
        }
        let flat = array.readonly().as_slice()?.to_vec();
        let waypoints = flat.chunks(shape[1].max(1)).map(<[f64]>::to_vec).collect();
        given.insert(name, GivenPath { joints, waypoints });
    }
    let options = load_options(package_paths, xacro_args, None);
    let cancel = AtomicBool::new(false);
    let (c, report) = off_the_gil(
        py,
        &cancel,
        || {
            let c = Coordination::load_with(&task, &options, &given)?;
            if let Some(dir) = &out {
                cspace::coordinate::check_plan_dir(&c, &task, dir, "out")?;
            }
            let report = cspace::coordinate::coordinate(&c)?;
            if let (Some(dir), ScheduleOutcome::Found(s)) = (&out, &report.outcome) {
                cspace::coordinate::write_plan(&c, &report, s, dir)?;
                cspace::render::coordination_pictures(
                    &c,
                    &report.space,
                    s,
                    &report.interlocks,
                    dir,
                )?;
            }
            Ok((c, report))
        },
        |_| Ok(()),
    )?;
    let answer = PyDict::new(py);
    let robots: Vec<serde_json::Value> = c
        .robots
        .iter()
        .map(|r| {
            serde_json::json!({
                "name": r.name,
                "file": r.file,
                "joints": r.axes.iter().map(|&a| c.scene.axes()[a].joint.clone()).collect::<Vec<_>>(),
                "duration": r.duration(),
                "slots": r.slots,
            })
        })
        .collect();
    answer.set_item("robots", to_python(py, &robots)?)?;
    answer.set_item("dt", c.dt)?;
    let space = &report.space;
    let factors = PyDict::new(py);
    for ((a, b), cells) in &space.pairs {
        let array =
            PyArray::from_vec(py, cells.clone()).reshape(vec![space.slots[*a], space.slots[*b]])?;
        factors.set_item(
            format!("{}--{}", c.robots[*a].name, c.robots[*b].name),
            array,
        )?;
    }
    answer.set_item("factors", factors)?;
    let alone = PyDict::new(py);
    for (r, cells) in c.robots.iter().zip(&space.alone) {
        alone.set_item(&r.name, PyArray::from_vec(py, cells.clone()))?;
    }
    answer.set_item("alone", alone)?;
    answer.set_item("unproven", space.unproven)?;
    answer.set_item("sequential", report.sequential)?;
    answer.set_item("together", report.together.0)?;
    answer.set_item("together_collides", report.together.1.is_some())?;
    match &report.outcome {
        ScheduleOutcome::Found(s) => {
            answer.set_item("status", "found")?;
            answer.set_item("makespan", s.makespan(&c))?;
            answer.set_item("bound", s.bound)?;
            let flat: Vec<i64> = s.positions.iter().flatten().map(|&p| p as i64).collect();
            answer.set_item(
                "schedule",
                PyArray::from_vec(py, flat).reshape(vec![s.positions.len(), c.robots.len()])?,
            )?;
            let axes = c.scene.axes().len();
            let rows = &report.rows;
            answer.set_item(
                "times",
                PyArray::from_vec(py, rows.iter().map(|r| r.0).collect()),
            )?;
            let flat: Vec<f64> = rows.iter().flat_map(|r| r.1.iter().copied()).collect();
            answer.set_item(
                "configs",
                PyArray::from_vec(py, flat).reshape(vec![rows.len(), axes])?,
            )?;
            answer.set_item("axes", c.scene.axis_names())?;
            answer.set_item("interlocks", to_python(py, &report.interlocks)?)?;
            answer.set_item("clearance", to_python(py, &report.clearance)?)?;
        }
        ScheduleOutcome::Infeasible { positions, blocked } => {
            answer.set_item("status", "infeasible")?;
            answer.set_item("positions", positions.clone())?;
            let named: Vec<(String, Option<String>)> = blocked
                .iter()
                .map(|&(k, by)| {
                    (
                        c.robots[k].name.clone(),
                        by.map(|r| c.robots[r].name.clone()),
                    )
                })
                .collect();
            answer.set_item("blocked", named)?;
        }
        ScheduleOutcome::LimitReached { states, .. } => {
            answer.set_item("status", "limit-reached")?;
            answer.set_item("states", *states)?;
        }
    }
    Ok(answer)
}

/// Writes the coordination example (`arms` arms round a table, each on its own path) into
/// `directory` and returns the task file's path.
#[pyfunction]
#[pyo3(signature = (directory, arms=3))]
pub(crate) fn write_coordination_example(directory: PathBuf, arms: usize) -> PyResult<PathBuf> {
    let files = cspace::scene::example::write_coordination(&directory, arms).map_err(raise)?;
    Ok(files.task)
}
