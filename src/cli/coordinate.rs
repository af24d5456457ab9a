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
        coordinate::check_plan_dir(&c, &args.task, out, "--out")?;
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
        coordinate::write_plan(&c, &report, s, out)?;
        crate::render::coordination_pictures(&c, space, s, &report.interlocks, out)?;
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
