use super::{MethodArgs, SceneArgs};
use anyhow::Context;
use cspace::cspace::Regions;
use cspace::plan::{
    shortcut, ContinuousOptions, ContinuousStatus, Cost, Limits, MotionSpace, Neighbourhood,
    PlanStatus,
};
use cspace::planning::{ContinuousPlanner, GridPlanner};
use cspace::scene::{parse_config, Scene};
use cspace::store::Opened;
use cspace::verify::Certifier;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    /// The task file.
    task: PathBuf,
    /// The C-space file computed for it (grid planners).
    #[arg(long)]
    cspace: Option<PathBuf>,
    /// Start configuration (task units; on the grid for the grid planners).
    #[arg(long, allow_hyphen_values = true)]
    start: String,
    /// Goal configuration (task units; on the grid for the grid planners).
    #[arg(long, allow_hyphen_values = true)]
    goal: String,
    /// The planner.
    #[arg(long, value_enum, default_value = "astar")]
    planner: Planner,
    /// For astar-2d2d: the axis groups driven one after another (1-based) [default: 1,2:3,4].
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
    /// Grid planners: give up after expanding this many cells.
    #[arg(long)]
    max_cells: Option<usize>,
    /// Grid planners: give up after this many seconds.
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
    /// Continuous planners: samples to draw at most [default: 20000].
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
    /// How the continuous planners and shortcutting check motions: exact distances between
    /// point clouds or surfaces.
    #[command(flatten)]
    method: MethodArgs,
    #[command(flatten)]
    scene: SceneArgs,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum Planner {
    /// A* over all axes at once.
    Astar,
    /// The paper's decomposition: A* on 2-D sections, one axis group after another.
    #[value(name = "astar-2d2d")]
    Astar2d2d,
    /// Two random trees grown toward each other over the continuous ranges.
    RrtConnect,
    /// A random tree rewired toward shorter paths.
    RrtStar,
    /// A probabilistic roadmap.
    Prm,
}

impl Planner {
    fn on_grid(self) -> bool {
        self.continuous().is_none()
    }

    fn continuous(self) -> Option<ContinuousPlanner> {
        match self {
            Planner::Astar | Planner::Astar2d2d => None,
            Planner::RrtConnect => Some(ContinuousPlanner::RrtConnect),
            Planner::RrtStar => Some(ContinuousPlanner::RrtStar),
            Planner::Prm => Some(ContinuousPlanner::Prm),
        }
    }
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

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    check_planner_flags(&args)?;
    let grid_cspace = match (&args.cspace, args.planner.on_grid()) {
        (Some(file), true) => Some((cspace::store::open(file)?, file.as_path())),
        _ => None,
    };
    let scene = match &grid_cspace {
        Some((opened, file)) => args.scene.load_for(&args.task, opened.meta(), file)?,
        None => args.scene.load(&args.task)?,
    };
    let mut inputs = scene.input_files.clone();
    inputs.extend(args.cspace.clone());
    super::check_outputs(
        &[
            (args.out.as_deref(), "--out"),
            (args.profile.as_deref(), "--profile"),
        ],
        &inputs,
    )?;
    let method = args.method.method()?;
    let n = scene.axes.len();
    let per_axis = |text: &str, what: &str| super::per_axis(text, what, n);
    let from_description = cspace::planning::description_speeds(&scene);
    let (speeds, speed_source) = match (&args.speed, from_description) {
        (Some(text), _) => (per_axis(text, "--speed")?, format!("--speed {text}")),
        (None, Some(v)) => {
            let shown: Vec<String> = v.iter().map(|x| format!("{x:.4}")).collect();
            (
                v,
                format!("the description's velocity limits ({})", shown.join(",")),
            )
        }
        (None, None) => (
            vec![cspace::planning::DEFAULT_SPEED; n],
            format!(
                "{} task units/s (no velocity limit on every axis)",
                cspace::planning::DEFAULT_SPEED
            ),
        ),
    };
    let (start, goal) = (
        parse_config(&args.start, "--start")?,
        parse_config(&args.goal, "--goal")?,
    );
    scene.check_config(&start, "--start")?;
    scene.check_config(&goal, "--goal")?;
    let rounds = args
        .shortcut
        .unwrap_or(if args.planner.on_grid() { 0 } else { 200 });
    let grid_path = if args.planner.on_grid() {
        let Some((opened, file)) = grid_cspace else {
            anyhow::bail!(
                "--planner {}: give the C-space to plan on with --cspace (compute it with \
                 `cspace compute`), or use a continuous planner (rrt-connect, rrt-star, prm)",
                planner_name(args.planner)
            );
        };
        match plan_on_grid(&args, &scene, opened, file, &start, &goal, &speeds)? {
            Some(path) => Some(path),
            None => return Ok(ExitCode::FAILURE),
        }
    } else {
        None
    };
    let path = match grid_path {
        Some(path) if rounds == 0 => path,
        grid_path => {
            let certifier = Certifier::new(scene.clone(), method);
            let path = match grid_path {
                Some(path) => path,
                None => match plan_continuous(&args, &certifier, &start, &goal) {
                    Some(path) => path,
                    None => return Ok(ExitCode::FAILURE),
                },
            };
            if rounds == 0 {
                path
            } else {
                let shorter = shortcut(&certifier, &path, rounds, seed(&args));
                println!(
                    "shortcut ({rounds} rounds, {} method): {} -> {} configurations",
                    method.name(),
                    path.len(),
                    shorter.len()
                );
                shorter
            }
        }
    };
    let cspace::planning::TimedPath {
        unwrapped: _,
        times,
        length,
    } = cspace::planning::time_path(&scene, &path, &speeds)?;
    println!(
        "path: {} configurations, {:.3} s at {} (each move at its slowest axis), \
         length {length:.3} (task units)",
        path.len(),
        times.last().copied().unwrap_or(0.0),
        speed_source
    );
    let names: Vec<&str> = scene.axes.iter().map(|a| a.joint.as_str()).collect();
    if let Some(out) = &args.out {
        write(
            out,
            &cspace::profile::path_csv(&names, &times, &path, &cspace::planning::periods(&scene)),
        )?;
        println!("wrote {}", out.display());
    }
    if let Some(out) = &args.profile {
        anyhow::ensure!(
            args.dt.is_finite() && args.dt > 0.0,
            "--dt must be positive"
        );
        let max_speeds = match &args.max_speed {
            Some(text) => per_axis(text, "--max-speed")?,
            None => speeds.clone(),
        };
        let accels = match (
            &args.max_accel,
            cspace::planning::description_accelerations(&scene),
        ) {
            (Some(text), _) => per_axis(text, "--max-accel")?,
            (None, Some(a)) => a,
            (None, None) => vec![cspace::planning::DEFAULT_ACCELERATION; n],
        };
        let profile =
            cspace::planning::motion_profile(&scene, &path, &max_speeds, &accels, args.dt)?;
        write(out, &profile.to_csv(&names))?;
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
    }
    Ok(ExitCode::SUCCESS)
}

fn write(path: &Path, text: &str) -> anyhow::Result<()> {
    std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))
}

fn planner_name(p: Planner) -> &'static str {
    match p {
        Planner::Astar => "astar",
        Planner::Astar2d2d => "astar-2d2d",
        Planner::RrtConnect => "rrt-connect",
        Planner::RrtStar => "rrt-star",
        Planner::Prm => "prm",
    }
}

/// The axis groups of astar-2d2d when `--order` is not given.
const DEFAULT_ORDER: &str = "1,2:3,4";
/// MiB of a store's chunks the grid planners keep when `--chunk-cache` is not given.
const DEFAULT_CHUNK_CACHE: f64 = 256.0;
/// Samples the continuous planners draw at most when `--max-iterations` is not given.
const DEFAULT_ITERATIONS: usize = 20_000;

fn seed(args: &Args) -> u64 {
    args.seed.unwrap_or(1)
}

/// Checks the flags against the chosen planner. A limit it would not keep is refused: the
/// user relies on it holding (a time limit given to a sampling planner would leave it
/// unbounded in time). Other flags it would not read are named on stderr, so that a script
/// giving every planner the same flags still runs.
fn check_planner_flags(args: &Args) -> anyhow::Result<()> {
    let name = planner_name(args.planner);
    let (limits, unread, bounded) = match args.planner.continuous() {
        Some(_) => (
            vec![
                (args.time_limit.is_some(), "--time-limit"),
                (args.max_cells.is_some(), "--max-cells"),
                (args.memory_limit.is_some(), "--memory-limit"),
            ],
            vec![
                (args.cspace.is_some(), "--cspace"),
                (args.order.is_some(), "--order"),
                (args.neighbourhood.is_some(), "--neighbourhood"),
                (args.cost.is_some(), "--cost"),
                (args.chunk_cache.is_some(), "--chunk-cache"),
            ],
            format!(
                "the grid planners (astar, astar-2d2d); {name} plans over the continuous \
                 ranges with exact distances, bounded by --max-iterations"
            ),
        ),
        None => (
            vec![(args.max_iterations.is_some(), "--max-iterations")],
            vec![
                (args.extend.is_some(), "--extend"),
                (
                    args.seed.is_some() && args.shortcut.unwrap_or(0) == 0,
                    "--seed",
                ),
                (
                    args.order.is_some() && matches!(args.planner, Planner::Astar),
                    "--order",
                ),
            ],
            format!(
                "the continuous planners (rrt-connect, rrt-star, prm); {name} is bounded by \
                 --max-cells, --time-limit and --memory-limit"
            ),
        ),
    };
    let named = |flags: Vec<(bool, &'static str)>| -> Vec<&'static str> {
        flags
            .into_iter()
            .filter_map(|(given, flag)| given.then_some(flag))
            .collect()
    };
    if let Some(limit) = named(limits).first() {
        anyhow::bail!("{limit} bounds {bounded}");
    }
    let unread = named(unread);
    if !unread.is_empty() {
        eprintln!("note: {name} does not read {}", unread.join(", "));
    }
    Ok(())
}

/// Runs a continuous planner; `None` when it found nothing (and said so).
fn plan_continuous(
    args: &Args,
    certifier: &Certifier,
    start: &[f64],
    goal: &[f64],
) -> Option<Vec<Vec<f64>>> {
    let planner = args.planner.continuous()?;
    let space: &dyn MotionSpace = certifier;
    let options = ContinuousOptions {
        seed: seed(args),
        max_iterations: args.max_iterations.unwrap_or(DEFAULT_ITERATIONS),
        step: args
            .extend
            .unwrap_or_else(|| cspace::plan::default_step(space.ranges())),
        ..ContinuousOptions::default()
    };
    let clock = Instant::now();
    let status = cspace::planning::search_continuous(space, planner, start, goal, &options);
    let name = planner_name(args.planner);
    let seconds = clock.elapsed().as_secs_f64();
    match status {
        ContinuousStatus::Found {
            path,
            length,
            iterations,
        } => {
            println!(
                "found ({name}, seed {}): {} configurations, length {length:.3}, {iterations} \
                 samples, {} exact distances, {seconds:.2} s; every motion certified",
                seed(args),
                path.len(),
                certifier.oracle().distance_queries()
            );
            Some(path)
        }
        ContinuousStatus::InvalidStart => {
            eprintln!("error: --start {} is in collision", args.start);
            None
        }
        ContinuousStatus::InvalidGoal => {
            eprintln!("error: --goal {} is in collision", args.goal);
            None
        }
        ContinuousStatus::InvalidOptions(why) => {
            eprintln!("error: --extend / --max-iterations: {why}");
            None
        }
        ContinuousStatus::LimitReached { iterations } => {
            println!(
                "no path after {iterations} samples ({seconds:.2} s): sampling planners cannot \
                 prove that none exists (try more --max-iterations, another --seed, or a grid \
                 planner)"
            );
            None
        }
    }
}

/// Runs a grid planner; `None` when it found nothing (and said so).
fn plan_on_grid(
    args: &Args,
    scene: &Arc<Scene>,
    mut opened: Opened,
    file: &Path,
    start: &[f64],
    goal: &[f64],
    speeds: &[f64],
) -> anyhow::Result<Option<Vec<Vec<f64>>>> {
    let chunk_cache = args.chunk_cache.unwrap_or(DEFAULT_CHUNK_CACHE);
    anyhow::ensure!(
        chunk_cache.is_finite() && chunk_cache > 0.0,
        "--chunk-cache must be positive MiB"
    );
    // A store stays on disk: the search reads its occupancy a chunk at a time through a
    // bounded cache, and the pairs that block an end are read at that cell.
    let (start, goal) = (
        cspace::planning::free_cell(&opened, start, "--start", &args.start, Some(scene))?,
        cspace::planning::free_cell(&opened, goal, "--goal", &args.goal, Some(scene))?,
    );
    // The factors served only to name the pairs blocking an end: the search needs the
    // occupancy alone, and on the example they are half the file's memory.
    if let Opened::Memory(c) = &mut opened {
        c.factors = Vec::new();
    }
    let searched = opened.searched((chunk_cache * 1048576.0) as u64);
    let grid = searched.grid();
    let axes = &opened.meta().axes;
    let steps: Vec<f64> = axes.iter().map(|a| a.step).collect();
    let cost_arg = args.cost.unwrap_or(CostArg::Time);
    let cost = match cost_arg {
        CostArg::Time => Cost::Time {
            steps,
            speeds: speeds.to_vec(),
        },
        CostArg::Euclidean => Cost::Euclidean { steps },
    };
    let neighbourhood = match args.neighbourhood.unwrap_or(NeighbourhoodArg::Full) {
        NeighbourhoodArg::Full => Neighbourhood::Full,
        NeighbourhoodArg::Axis => Neighbourhood::AxisAligned,
    };
    if let Some(t) = args.time_limit {
        anyhow::ensure!(
            t.is_finite() && t > 0.0,
            "--time-limit must be positive seconds"
        );
    }
    if let Some(m) = args.memory_limit {
        anyhow::ensure!(
            m.is_finite() && m > 0.0,
            "--memory-limit must be positive MiB"
        );
    }
    // Without --memory-limit, the free memory: a search that cannot fit is a status, not an
    // abort (a full neighbourhood over many axes lists 3^n - 1 moves).
    let budget = args
        .memory_limit
        .map(|m| (m * 1048576.0) as u64)
        .or_else(cspace::files::available_memory);
    let limits = Limits {
        cells: args.max_cells,
        seconds: args.time_limit,
        bytes: budget.map(|b| b.saturating_sub(searched.cache_bytes())),
    };
    let planner = match args.planner {
        Planner::Astar2d2d => GridPlanner::Decomposed(parse_groups(
            args.order.as_deref().unwrap_or(DEFAULT_ORDER),
            axes.len(),
        )?),
        _ => GridPlanner::Astar,
    };
    let planned =
        cspace::planning::search_grid(&grid, &start, &goal, &planner, neighbourhood, &cost, limits);
    searched.check()?;
    if let cspace::store::Searched::Store(cache) = &searched {
        eprintln!(
            "read {} chunks of {} into a cache of {} ({:.0} MiB at a bit a cell)",
            cache.loads(),
            file.display(),
            cache.capacity(),
            cache.bytes() as f64 / 1048576.0
        );
    }
    match planned.status {
        PlanStatus::Found {
            path,
            cost: total,
            expanded,
        } => {
            let unit = match cost_arg {
                CostArg::Time => "s",
                CostArg::Euclidean => "(task units)",
            };
            println!(
                "found: {} cells, {} steps, cost {total:.3} {unit} ({expanded} cells expanded)",
                path.len(),
                path.len() - 1
            );
            Ok(Some(cspace::planning::cell_values(axes, &path)))
        }
        PlanStatus::Infeasible { expanded } => {
            if let Some(full) = planned.full_search {
                println!(
                    "the 2-D + 2-D decomposition finds no path: a section it must cross is closed \
                     ({expanded} cells searched)"
                );
                match full {
                    PlanStatus::Found { path, cost, .. } => println!(
                        "the full {}-D search does find one: {} steps, cost {cost:.3} (--planner astar)",
                        axes.len(),
                        path.len() - 1
                    ),
                    _ => println!("the full {}-D search finds none either: proven infeasible", axes.len()),
                }
            } else {
                println!(
                    "proven infeasible: start and goal are in different free components ({expanded} cells searched)"
                );
            }
            Ok(None)
        }
        PlanStatus::LimitReached { expanded } => {
            println!(
                "gave up after {expanded} cells (--max-cells or --time-limit): no answer either way"
            );
            Ok(None)
        }
        PlanStatus::TooLarge { bytes } => {
            println!(
                "not searched: the search needs {:.0} MiB, over {}",
                bytes as f64 / 1048576.0,
                if args.memory_limit.is_some() {
                    "--memory-limit"
                } else {
                    "the free memory"
                }
            );
            Ok(None)
        }
        PlanStatus::InvalidStart(e) | PlanStatus::InvalidGoal(e) => anyhow::bail!(e),
    }
}
/// `1,2:3,4` into 0-based axis groups covering every axis once.
fn parse_groups(text: &str, axes: usize) -> anyhow::Result<Vec<Vec<usize>>> {
    let groups: Vec<Vec<usize>> = text
        .split(':')
        .map(|g| {
            g.split(',')
                .map(|v| {
                    let k: usize = v
                        .trim()
                        .parse()
                        .with_context(|| format!("--order: `{v}` is not an axis number"))?;
                    anyhow::ensure!(
                        (1..=axes).contains(&k),
                        "--order: axis {k} does not exist (1 to {axes})"
                    );
                    Ok(k - 1)
                })
                .collect()
        })
        .collect::<anyhow::Result<_>>()?;
    let mut all: Vec<usize> = groups.iter().flatten().copied().collect();
    all.sort_unstable();
    anyhow::ensure!(
        all == (0..axes).collect::<Vec<_>>(),
        "--order must name every axis once, e.g. 1,2:3,4"
    );
    Ok(groups)
}
