use super::{flag, with_flags, MethodArgs, SceneArgs};
use crate::collision::Oracles;
use crate::cspace::Regions;
use crate::plan::Neighbourhood;
use crate::planning::{
    CostKind, PlanOutcome, PlanRequest, PlanStatus, Planner, SpeedSource, StoredGrid,
};
use crate::scene::{parse_config, Scene};
use anyhow::Context;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct Args {
    /// The task file.
    task: PathBuf,
    /// The C-space file computed for it (grid planners).
    #[arg(long)]
    cspace: Option<PathBuf>,
    /// Start configuration (task units; on the grid for the grid planners), or the name of
    /// a named state of the task's SRDF (`home`).
    #[arg(long, allow_hyphen_values = true)]
    start: String,
    /// Goal configuration (task units; on the grid for the grid planners), or a named
    /// state's name. Given again, a
    /// goal set for the continuous planners: the path ends at whichever goal they reach.
    #[arg(long, allow_hyphen_values = true, required = true)]
    goal: Vec<String>,
    /// The planner: astar, astar-2d2d (a stored C-space), rrt-connect, rrt-star or prm
    /// (over the continuous ranges, every motion certified).
    #[arg(long, default_value = "astar", value_parser = parse_planner)]
    planner: Planner,
    /// For astar-2d2d: the axis groups driven one after another (1-based) [default:
    /// consecutive pairs, 1,2:3,4:...].
    #[arg(long)]
    order: Option<String>,
    /// Grid planners: which cells neighbour a cell [default: full].
    #[arg(long, value_enum)]
    neighbourhood: Option<NeighbourhoodArg>,
    /// Grid planners: what a path costs [default: time].
    #[arg(long, value_enum)]
    cost: Option<CostArg>,
    /// Axis speed for the time cost (task units per second; one for all axes or one per
    /// axis). By default the joints' velocity limits from the description when every axis
    /// has one, otherwise 2.
    #[arg(long)]
    speed: Option<String>,
    /// Write the path as CSV (time or cost so far, then the axis values).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Write a motion profile: time, absolute and incremental positions, sampled every
    /// --dt, with --max-speed and --max-accel per axis (circular axes unwrapped).
    #[arg(long)]
    profile: Option<PathBuf>,
    /// Speed limit for the profile (task units per second; one or one per axis). By default
    /// the axis speeds of the time cost (--speed).
    #[arg(long)]
    max_speed: Option<String>,
    /// Acceleration limit for the profile (task units per second squared; one or one per
    /// axis). By default the task's `joint_limits` file's, when it gives every axis one,
    /// otherwise 4.
    #[arg(long)]
    max_accel: Option<String>,
    /// Profile sample interval (s).
    #[arg(long, default_value = "0.05")]
    dt: f64,
    /// The profile passes corners without stopping where a blend is certified free (its
    /// box clear of the safe distance by exact distances and the displacement bound), and
    /// stops at the others; by default it stops at every corner.
    #[arg(long, requires = "profile")]
    blend: bool,
    /// Grid planners: give up after expanding this many cells.
    #[arg(long)]
    max_cells: Option<usize>,
    /// Give up after this many seconds: a grid search, or a continuous planner's search
    /// and shortcutting (a path found stands, shortened as far as the time allowed).
    #[arg(long)]
    time_limit: Option<f64>,
    /// Grid planners: refuse a search whose arrays would take more than this (MiB), the
    /// chunk cache included.
    #[arg(long)]
    memory_limit: Option<f64>,
    /// Grid planners on a Zarr store: memory for the store's chunks read so far (MiB); the
    /// occupancy is read a chunk at a time, never whole [default: 256].
    #[arg(long)]
    chunk_cache: Option<f64>,
    /// Continuous planners and shortcutting: the seed of their samples (the same seed, the
    /// same path) [default: 1].
    #[arg(long)]
    seed: Option<u64>,
    /// Continuous planners: searches run at once on the threads, with the seeds from --seed
    /// on; the lowest seed that finds a path gives it (the same path whatever the thread
    /// count), and the others then stop [default: 1].
    #[arg(long)]
    seeds: Option<usize>,
    /// Continuous planners: samples to draw at most [default: 20000, the library's
    /// `DEFAULT_ITERATIONS`].
    #[arg(long)]
    max_iterations: Option<usize>,
    /// Continuous planners: longest motion added at once (task units, Euclidean; by default
    /// a twentieth of the diagonal of the axes' ranges).
    #[arg(long)]
    extend: Option<f64>,
    /// Shortcutting rounds on the path found, each motion certified (default 200 for the
    /// continuous planners, 0 for the grid planners).
    #[arg(long)]
    shortcut: Option<usize>,
    /// How the continuous planners and shortcutting certify motions: exact distances between
    /// point clouds or surfaces [default: surface, the exact clearance].
    #[command(flatten)]
    method: MethodArgs,
    #[command(flatten)]
    scene: SceneArgs,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum NeighbourhoodArg {
    /// All 3^n - 1 neighbours: axes move together.
    Full,
    /// One axis at a time.
    Axis,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum CostArg {
    /// Time, each axis at its speed, a step taking the time of its slowest axis.
    Time,
    /// Euclidean length in joint space.
    Euclidean,
}

fn parse_planner(name: &str) -> Result<Planner, String> {
    Planner::from_name(name).map_err(|e| e.to_string())
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let planner = args.planner;
    let stored = match (&args.cspace, planner.needs_grid()) {
        (Some(file), true) => Some((crate::store::open(file)?, file.as_path())),
        _ => None,
    };
    let scene = match &stored {
        Some((opened, file)) => args.scene.load_for(&args.task, opened.meta(), file)?,
        None => args.scene.load(&args.task)?,
    };
    let mut inputs = scene.input_files().to_vec();
    inputs.extend(args.cspace.clone());
    super::check_outputs(
        &[
            (args.out.as_deref(), "--out"),
            (args.profile.as_deref(), "--profile"),
        ],
        &inputs,
    )?;
    let request = request(&args, &scene)?;
    let unread: Vec<String> = request
        .unread(args.cspace.is_some())
        .iter()
        .map(|&s| flag(s))
        .collect();
    if !unread.is_empty() {
        eprintln!(
            "note: {} does not read {}",
            planner.name(),
            unread.join(", ")
        );
    }
    let oracles = Oracles::new(scene.clone());
    let grid = stored.as_ref().map(|(opened, _)| StoredGrid::from(opened));
    let outcome = crate::planning::plan(&oracles, grid, &request).map_err(with_flags)?;
    if let Some(e) = outcome.refusal(&request) {
        return Err(with_flags(e));
    }
    if let (Some(reads), Some((_, file))) = (&outcome.chunks, &stored) {
        eprintln!(
            "read {} chunks of {} into a cache of {} ({:.0} MiB at a bit a cell)",
            reads.loads,
            file.display(),
            reads.capacity,
            reads.bytes as f64 / 1048576.0
        );
    }
    if !report(&outcome, &args, scene.axes().len()) {
        return Ok(ExitCode::FAILURE);
    }
    write_outputs(&args, &scene, &outcome, &oracles, &request)?;
    Ok(ExitCode::SUCCESS)
}

/// The request the flags make; the library checks it.
fn request(args: &Args, scene: &Scene) -> anyhow::Result<PlanRequest> {
    let axes = scene.axes().len();
    // A configuration, or the name of one of the SRDF's named states.
    let config = |text: &str, flag: &str| -> anyhow::Result<Vec<f64>> {
        let named = !text.is_empty()
            && text
                .chars()
                .all(|c| c.is_alphanumeric() || c == '_' || c == '-')
            && text.parse::<f64>().is_err();
        Ok(if named {
            scene.state_config(text, flag)?
        } else {
            parse_config(text, flag)?
        })
    };
    let per_axis = |text: &Option<String>, what: &str| {
        text.as_deref()
            .map(|t| super::per_axis(t, what, axes))
            .transpose()
    };
    Ok(PlanRequest {
        start: config(&args.start, "--start")?,
        goal: config(&args.goal[0], "--goal")?,
        more_goals: args.goal[1..]
            .iter()
            .map(|g| config(g, "--goal"))
            .collect::<anyhow::Result<_>>()?,
        planner: args.planner,
        method: args.method.given()?,
        order: args
            .order
            .as_deref()
            .map(crate::planning::parse_order)
            .transpose()
            .map_err(with_flags)?,
        neighbourhood: args.neighbourhood.map(|n| match n {
            NeighbourhoodArg::Full => Neighbourhood::Full,
            NeighbourhoodArg::Axis => Neighbourhood::AxisAligned,
        }),
        cost: args.cost.map(|c| match c {
            CostArg::Time => CostKind::Time,
            CostArg::Euclidean => CostKind::Euclidean,
        }),
        speeds: per_axis(&args.speed, "--speed")?,
        seed: args.seed,
        seeds: args.seeds,
        max_iterations: args.max_iterations,
        extend: args.extend,
        shortcut: args.shortcut,
        max_cells: args.max_cells,
        time_limit: args.time_limit,
        memory_limit: args.memory_limit,
        chunk_cache: args.chunk_cache,
    })
}

/// Prints how the plan ended; whether a path was found.
fn report(outcome: &PlanOutcome, args: &Args, n: usize) -> bool {
    if outcome.status != PlanStatus::Found {
        report_failure(outcome, args, n);
        return false;
    }
    report_found(outcome, args);
    true
}

/// Why no path came back: proven infeasible, a limit, or the memory it would need.
fn report_failure(outcome: &PlanOutcome, args: &Args, n: usize) {
    let expanded = outcome.expanded.unwrap_or(0);
    let iterations = outcome.iterations.unwrap_or(0);
    let seconds = outcome.seconds;
    match &outcome.status {
        // Refusals are errors before the report.
        PlanStatus::Found
        | PlanStatus::InvalidStart { .. }
        | PlanStatus::InvalidGoal { .. }
        | PlanStatus::InvalidOptions { .. } => {}
        PlanStatus::Infeasible => match outcome.full_search {
            Some(full) => {
                println!(
                    "the 2-D + 2-D decomposition finds no path: a section it must cross is \
                         closed ({expanded} cells searched)"
                );
                match (full.steps, full.cost) {
                    (Some(steps), Some(cost)) => println!(
                        "the full {n}-D search does find one: {steps} steps, cost {cost:.3} \
                             (--planner astar)"
                    ),
                    _ => println!("the full {n}-D search finds none either: proven infeasible"),
                }
            }
            None => println!(
                "proven infeasible: start and goal are in different free components \
                     ({expanded} cells searched)"
            ),
        },
        PlanStatus::LimitReached if outcome.planner.needs_grid() => {
            println!(
                "gave up after {expanded} cells (--max-cells or --time-limit): no answer either way"
            );
        }
        PlanStatus::LimitReached => {
            let gave_up = outcome.gave_up.unwrap_or(crate::planning::GaveUp {
                timed_out: false,
                closest: None,
            });
            println!(
                "no path after {iterations} samples ({seconds:.2} s, {}){}: sampling planners \
                 cannot prove that none exists (try {}, another --seed, or a grid planner)",
                if gave_up.timed_out {
                    "the --time-limit"
                } else {
                    "the --max-iterations budget"
                },
                match (gave_up.closest, outcome.planner) {
                    (Some(d), Planner::RrtConnect) => {
                        format!("; the two trees came within {d:.4} (task units) of each other")
                    }
                    (Some(d), _) =>
                        format!("; the tree came within {d:.4} (task units) of the goal"),
                    (None, _) => String::new(),
                },
                if gave_up.timed_out {
                    "a longer --time-limit"
                } else {
                    "more --max-iterations"
                }
            );
        }
        PlanStatus::TooLarge { bytes } => {
            println!(
                "not searched: the search needs {:.0} MiB, over {}",
                *bytes as f64 / 1048576.0,
                if args.memory_limit.is_some() {
                    "--memory-limit"
                } else {
                    "the free memory"
                }
            );
        }
    }
}

/// The path found: the search's figures, shortcutting, and the path's time and length.
fn report_found(outcome: &PlanOutcome, args: &Args) {
    let name = outcome.planner.name();
    let expanded = outcome.expanded.unwrap_or(0);
    let iterations = outcome.iterations.unwrap_or(0);
    let seconds = outcome.seconds;
    match outcome.cost {
        Some((total, kind)) => {
            let unit = match kind {
                CostKind::Time => "s",
                CostKind::Euclidean => "(task units)",
            };
            let cells = outcome.shortcut.map_or(outcome.path.len(), |s| s.before);
            println!(
                "found: {cells} cells, {} steps, cost {total:.3} {unit} ({expanded} cells expanded)",
                cells.saturating_sub(1)
            );
        }
        None => println!(
            "found ({name}, seed {}): {} configurations, {iterations} samples, {} exact \
             distances, {seconds:.2} s; every motion certified",
            outcome.seed,
            outcome.shortcut.map_or(outcome.path.len(), |s| s.before),
            outcome.distance_queries
        ),
    }
    if let Some(s) = outcome.shortcut {
        println!(
            "shortcut ({} of {} rounds, {} motions checked, {} taken, {} method): {} -> {} configurations, length {:.3} -> {:.3}",
            s.rounds,
            s.asked,
            s.checks,
            s.taken,
            outcome.method.name(),
            s.before,
            s.after,
            s.length_before,
            outcome.length
        );
    }
    let speeds: Vec<String> = outcome.speeds.iter().map(|x| format!("{x:.4}")).collect();
    let source = match outcome.speed_source {
        SpeedSource::Given => format!("--speed {}", args.speed.as_deref().unwrap_or_default()),
        SpeedSource::Description => {
            format!("the description's velocity limits ({})", speeds.join(","))
        }
        SpeedSource::Default => format!(
            "{} task units/s (no velocity limit on every axis)",
            crate::planning::DEFAULT_SPEED
        ),
    };
    println!(
        "path: {} configurations, {:.3} s at {source} (each move at its slowest axis), \
         length {:.3} (task units)",
        outcome.path.len(),
        outcome.times.last().copied().unwrap_or(0.0),
        outcome.length
    );
}

/// Writes the path (`--out`) and its motion profile (`--profile`).
fn write_outputs(
    args: &Args,
    scene: &Scene,
    outcome: &PlanOutcome,
    oracles: &Oracles,
    request: &PlanRequest,
) -> anyhow::Result<()> {
    let names: Vec<&str> = scene.axes().iter().map(|a| a.joint.as_str()).collect();
    let periods = crate::planning::periods(scene);
    if let Some(out) = &args.out {
        let csv = crate::profile::path_csv(&names, &outcome.times, &outcome.path, &periods);
        write(out, &csv)?;
        println!("wrote {}", out.display());
    }
    let Some(out) = &args.profile else {
        return Ok(());
    };
    let n = scene.axes().len();
    let per_axis = |text: &Option<String>, what: &str| {
        text.as_deref()
            .map(|t| super::per_axis(t, what, n))
            .transpose()
    };
    let max_speeds = per_axis(&args.max_speed, "--max-speed")?.unwrap_or(outcome.speeds.clone());
    let accels = crate::planning::axis_accelerations(
        scene,
        per_axis(&args.max_accel, "--max-accel")?.as_deref(),
    );
    let (profile, blends) = if args.blend {
        let certifier = crate::verify::Certifier::from_oracle(oracles.get(request.method(), false));
        let (profile, report) = crate::planning::blended_profile(
            &certifier,
            &outcome.path,
            &max_speeds,
            &accels,
            args.dt,
        )
        .map_err(with_flags)?;
        (profile, Some(report))
    } else {
        let profile =
            crate::planning::motion_profile(scene, &outcome.path, &max_speeds, &accels, args.dt)
                .map_err(with_flags)?;
        (profile, None)
    };
    write(out, &profile.to_csv(&names))?;
    if let Some(b) = blends {
        println!(
            "blended {} of {} corners without stopping (each blend's box certified free), \
             stopped at {}: {:.2} s against {:.2} s stopping at every corner",
            b.blended,
            b.blended + b.stopped,
            b.stopped,
            b.seconds,
            b.rest_to_rest_seconds
        );
    }
    let shown = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x:.4}"))
            .collect::<Vec<_>>()
            .join(",")
    };
    println!(
        "wrote {}: {:.2} s at most {} per s and {} per s^2",
        out.display(),
        profile.times.last().copied().unwrap_or(0.0),
        shown(&max_speeds),
        shown(&accels),
    );
    Ok(())
}

fn write(path: &Path, text: &str) -> anyhow::Result<()> {
    std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))
}
