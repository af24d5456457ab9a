//! `cspace coordinate`: robots on their own paths, when each may move (`crate::coordinate`).

use super::SceneArgs;
use crate::coordinate::{self, Coordination, ScheduleOutcome};
use anyhow::Context;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct Args {
    /// The coordination task: a task file whose axes are paths (`[[axis]] path = "a.csv"`).
    task: PathBuf,
    /// Directory to write the schedule into: every robot's trajectory (CSV and ROS
    /// JointTrajectory YAML), `schedule.csv` (all robots, `cspace verify` replays it), the
    /// interlocks, the coordination space (`coordination.npz`), each robot pair's
    /// coordination diagram (`diagram-A--B.png`) and the timeline (`timeline.png`).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Also compute the dense N-D grid (every robot's slots, each cell decided by every body
    /// pair), time it against the factors and check the two agree: a benchmark, refused
    /// past 10^7 cells.
    #[arg(long)]
    dense: bool,
    #[command(flatten)]
    scene: SceneArgs,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let c = Coordination::load(&args.task, &args.scene.options())?;
    if let Some(out) = &args.out {
        let mut inputs = c.scene.input_files().to_vec();
        inputs.push(args.task.clone());
        inputs.extend(c.robots.iter().map(|r| r.file.clone()));
        crate::files::check_output(out, "--out", &inputs)?;
    }
    for r in &c.robots {
        let joints: Vec<&str> = r
            .axes
            .iter()
            .map(|&a| c.scene.axes()[a].joint.as_str())
            .collect();
        println!(
            "{}: {} ({}), {} waypoints, {:.2} s on its own (at rest at each waypoint), {} slots of at most {} s",
            r.name,
            r.file.display(),
            joints.join(", "),
            r.waypoints.len(),
            r.duration(),
            r.slots,
            c.dt
        );
    }
    // The dense grid refused before any work, not after the factors.
    let dense_cells = c
        .robots
        .iter()
        .try_fold(1usize, |n, r| n.checked_mul(r.slots))
        .filter(|&n| n <= 10_000_000);
    if args.dense && dense_cells.is_none() {
        anyhow::bail!(
            "--dense: the dense grid has more than 10^7 cells (the product of the robots' slots)"
        );
    }
    let report = coordinate::coordinate(&c)?;
    let space = &report.space;
    let cells: usize = space.pairs.iter().map(|(_, f)| f.len()).sum::<usize>()
        + space.alone.iter().map(Vec::len).sum::<usize>();
    let blocked = |f: &[u8]| f.iter().filter(|&&x| x == 1).count();
    println!(
        "coordination space: {} factors over {} robots ({} cells, {} blocked, {} of them unproven), {} exact distances, {:.2} s",
        space.pairs.len() + space.alone.len(),
        c.robots.len(),
        cells,
        space.pairs.iter().map(|(_, f)| blocked(f)).sum::<usize>()
            + space.alone.iter().map(|f| blocked(f)).sum::<usize>(),
        space.unproven,
        space.distances,
        report.seconds.0
    );
    if args.dense {
        let clock = std::time::Instant::now();
        let oracle = crate::collision::Oracle::new(c.scene.clone(), crate::verify::DEFAULT_METHOD);
        let grid = coordinate::dense(&c, &oracle).context(
            "--dense: the dense grid has more than 10^7 cells (the product of the robots' slots)",
        )?;
        let seconds = clock.elapsed().as_secs_f64();
        let same = space.dense_free().as_deref() == Some(&grid[..]);
        println!(
            "dense grid: {} cells in {seconds:.2} s, {:.1}x the factors' time; the same free cells: {same}",
            grid.len(),
            seconds / report.seconds.0.max(1e-9)
        );
        anyhow::ensure!(
            same,
            "the dense grid and the factors disagree: please report it with the task"
        );
    }
    let s = match &report.outcome {
        ScheduleOutcome::Found(s) => s,
        ScheduleOutcome::Infeasible { positions, blocked } => {
            let mut why = String::new();
            for &(k, by) in blocked {
                let _ = write!(
                    why,
                    "\n  {} at {:.2} s of its path: blocked by {}",
                    c.robots[k].name,
                    c.robots[k].slot_time(positions[k] as f64),
                    match by {
                        Some(r) => format!(
                            "{} at {:.2} s of its path",
                            c.robots[r].name,
                            c.robots[r].slot_time(positions[r] as f64)
                        ),
                        None => "the fixed scene or itself".into(),
                    }
                );
            }
            eprintln!("infeasible: no schedule moves every robot to its path's end (every reachable state explored); the furthest reached:{why}");
            return Ok(ExitCode::from(2));
        }
        ScheduleOutcome::LimitReached { states, .. } => {
            anyhow::bail!(
                "no schedule found within {states} states: give a longer [coordination] dt"
            )
        }
    };
    let makespan = s.makespan(&c);
    let (together, meeting) = report.together;
    println!(
        "schedule: makespan {makespan:.2} s ({} slots{}, found in {:.3} s); one robot after another {:.2} s ({:.2}x); all at once {together:.2} s{}",
        s.positions.len() - 1,
        if s.bound > 1.0 {
            format!(", prioritised robot by robot: at most {:.3}x the fewest", s.bound)
        } else {
            String::new()
        },
        report.seconds.1,
        report.sequential,
        report.sequential / makespan,
        match meeting {
            None => ", free".to_string(),
            Some((slot, meet)) => format!(
                ", collides{} at {:.2} s",
                meet.map_or(String::new(), |(a, b)| format!(" ({} and {})", c.robots[a].name, c.robots[b].name)),
                slot as f64 * c.dt
            ),
        }
    );
    println!("interlocks ({}):", report.interlocks.len());
    for l in &report.interlocks {
        println!(
            "  {} waits at {:.2} s of its path ({:.2}-{:.2} s){}",
            l.waits,
            l.at,
            l.from,
            l.to,
            match (&l.for_robot, l.until) {
                (Some(r), Some(u)) => format!(" until {r} has passed {u:.2} s of its path"),
                _ => " (no other robot in its way: the schedule's choice)".into(),
            }
        );
    }
    let rows = &report.rows;
    let clearance = report.clearance.as_ref().context("no pair is checked")?;
    println!(
        "verified: {} samples, minimum clearance {:.2} mm between {} and {} at {:.2} s: {}",
        clearance.samples,
        clearance.distance * 1e3,
        clearance.a,
        clearance.b,
        rows_time(rows, clearance.along),
        if clearance.safe { "safe" } else { "NOT SAFE" }
    );
    if let Some(out) = &args.out {
        write_out(&c, space, s, &report.rows, &report.interlocks, out)?;
        println!("wrote {}", out.display());
    }
    Ok(if clearance.safe {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// The time of position `along` (rows) in the schedule.
fn rows_time(rows: &[(f64, Vec<f64>)], along: f64) -> f64 {
    let k = (along.floor() as usize).min(rows.len() - 1);
    match rows.get(k + 1) {
        Some(next) => rows[k].0 + (next.0 - rows[k].0) * (along - k as f64),
        None => rows[k].0,
    }
}

fn write_out(
    c: &Coordination,
    space: &coordinate::CoordinationSpace,
    s: &coordinate::Schedule,
    rows: &[(f64, Vec<f64>)],
    locks: &[coordinate::Interlock],
    out: &std::path::Path,
) -> anyhow::Result<()> {
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let write = |name: &str, text: String| -> anyhow::Result<()> {
        let path = out.join(name);
        std::fs::write(&path, text).with_context(|| format!("writing {}", path.display()))
    };
    let axes = c.scene.axis_names();
    let mut all = format!("time,{}\n", axes.join(","));
    for (t, q) in rows {
        let _ = writeln!(all, "{t:?},{}", join(q));
    }
    write("schedule.csv", all)?;
    // What a controller runs, every quarter slot.
    for r in &c.robots {
        let joints: Vec<&str> = r.axes.iter().map(|&a| axes[a]).collect();
        let rows: Vec<(f64, Vec<f64>)> = rows
            .iter()
            .map(|(t, q)| (*t, r.axes.iter().map(|&a| q[a]).collect()))
            .collect();
        let mut csv = format!("time,{}\n", joints.join(","));
        for (t, q) in &rows {
            let _ = writeln!(csv, "{t:?},{}", join(q));
        }
        write(&format!("{}.trajectory.csv", r.name), csv)?;
        // ROS trajectory_msgs/JointTrajectory, as `ros2 topic echo` prints one: radians
        // and metres.
        let mut yaml = format!(
            "joint_names: [{}]\npoints:\n",
            joints
                .iter()
                .map(|j| format!("'{j}'"))
                .collect::<Vec<_>>()
                .join(", ")
        );
        for (t, q) in &rows {
            let internal: Vec<f64> = r
                .axes
                .iter()
                .zip(q)
                .map(|(&a, &v)| c.scene.axes()[a].to_internal(v))
                .collect();
            let sec = t.floor();
            let _ = write!(
                yaml,
                "- positions: [{}]\n  time_from_start: {{sec: {}, nanosec: {}}}\n",
                internal
                    .iter()
                    .map(|v| format!("{v:?}"))
                    .collect::<Vec<_>>()
                    .join(", "),
                sec as u64,
                ((t - sec) * 1e9).round() as u64
            );
        }
        write(&format!("{}.trajectory.yaml", r.name), yaml)?;
    }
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
    write("interlocks.csv", table)?;
    // The pictures: every robot pair's coordination diagram, and the timeline.
    for &((a, b), _) in &space.pairs {
        crate::render::coordination_diagram(
            c,
            space,
            s,
            a,
            b,
            &out.join(format!(
                "diagram-{}--{}.png",
                c.robots[a].name, c.robots[b].name
            )),
        )?;
    }
    crate::render::timeline(c, s, locks, &out.join("timeline.png"))?;
    let file = std::fs::File::create(out.join("coordination.npz"))
        .with_context(|| format!("writing {}", out.join("coordination.npz").display()))?;
    let mut npz = ndarray_npy::NpzWriter::new(file);
    for (k, r) in c.robots.iter().enumerate() {
        npz.add_array(
            format!("alone/{}", r.name),
            &ndarray::Array1::from(space.alone[k].clone()),
        )?;
    }
    for ((a, b), cells) in &space.pairs {
        let array =
            ndarray::Array2::from_shape_vec((space.slots[*a], space.slots[*b]), cells.clone())?;
        npz.add_array(
            format!("pair/{}--{}", c.robots[*a].name, c.robots[*b].name),
            &array,
        )?;
    }
    let positions = ndarray::Array2::from_shape_vec(
        (s.positions.len(), c.robots.len()),
        s.positions.iter().flatten().map(|&p| p as u32).collect(),
    )?;
    npz.add_array("schedule", &positions)?;
    npz.finish()?;
    Ok(())
}

fn join(values: &[f64]) -> String {
    values
        .iter()
        .map(|v| format!("{v:?}"))
        .collect::<Vec<_>>()
        .join(",")
}
