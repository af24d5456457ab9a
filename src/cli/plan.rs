use super::SceneArgs;
use anyhow::Context;
use cspace::cspace::CSpace;
use cspace::plan::{astar, decomposed, Cost, Grid, Neighbourhood, PlanStatus};
use cspace::scene::parse_config;
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct Args {
    /// The task file.
    task: PathBuf,
    /// The C-space file computed for it.
    #[arg(long)]
    cspace: PathBuf,
    /// Start configuration (task units, on the grid).
    #[arg(long, allow_hyphen_values = true)]
    start: String,
    /// Goal configuration (task units, on the grid).
    #[arg(long, allow_hyphen_values = true)]
    goal: String,
    /// The planner.
    #[arg(long, value_enum, default_value = "astar")]
    planner: Planner,
    /// For astar-2d2d: the axis groups driven one after another (1-based), e.g. 1,2:3,4.
    #[arg(long, default_value = "1,2:3,4")]
    order: String,
    /// Which cells neighbour a cell.
    #[arg(long, value_enum, default_value = "full")]
    neighbourhood: NeighbourhoodArg,
    /// What a path costs.
    #[arg(long, value_enum, default_value = "time")]
    cost: CostArg,
    /// Axis speed for the time cost (task units per second; one for all axes or one per axis).
    #[arg(long, default_value = "2")]
    speed: String,
    /// Write the path as CSV (time or cost so far, then the axis values).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Write a motion profile: time, absolute and incremental positions, sampled every
    /// --dt, with --max-speed and --max-accel per axis (circular axes unwrapped).
    #[arg(long)]
    profile: Option<PathBuf>,
    /// Speed limit for the profile (task units per second; one or one per axis).
    #[arg(long, default_value = "2")]
    max_speed: String,
    /// Acceleration limit for the profile (task units per second squared; one or one per axis).
    #[arg(long, default_value = "4")]
    max_accel: String,
    /// Profile sample interval (s).
    #[arg(long, default_value = "0.05")]
    dt: f64,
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
    let scene = args.scene.load(&args.task)?;
    let cspace = CSpace::read_npz(&args.cspace)?;
    if cspace.meta.axes != scene.axes || cspace.meta.input_hash != scene.input_hash {
        anyhow::bail!(
            "{} was computed for another task (or an earlier version of {}): compute it again \
             with `cspace compute`",
            args.cspace.display(),
            args.task.display()
        );
    }
    let axes = &cspace.meta.axes;
    let end = |text: &str, what: &str| -> anyhow::Result<Vec<usize>> {
        let config = parse_config(text, what)?;
        scene.check_config(&config, what)?;
        let index = cspace.cell_of(&config, what)?;
        if cspace.occupancy[cspace.flat_index(&index)] == 1 {
            let pairs: Vec<String> = cspace
                .blocking(&index)
                .iter()
                .map(|f| format!("{}-{}", f.a, f.b))
                .collect();
            anyhow::bail!(
                "{what}: {text} is in collision{}",
                if pairs.is_empty() {
                    String::new()
                } else {
                    format!(" ({})", pairs.join(", "))
                }
            );
        }
        Ok(index)
    };
    let (start, goal) = (end(&args.start, "--start")?, end(&args.goal, "--goal")?);
    let steps: Vec<f64> = axes.iter().map(|a| a.step).collect();
    let cost = match args.cost {
        CostArg::Time => {
            let s = parse_config(&args.speed, "--speed")?;
            let speeds = match s.len() {
                1 => vec![s[0]; axes.len()],
                n if n == axes.len() => s,
                n => anyhow::bail!(
                    "--speed: give one speed or {} (one per axis), not {n}",
                    axes.len()
                ),
            };
            if let Some(bad) = speeds.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
                anyhow::bail!("--speed: {bad} is not a positive speed");
            }
            Cost::Time { steps, speeds }
        }
        CostArg::Euclidean => Cost::Euclidean { steps },
    };
    let neighbourhood = match args.neighbourhood {
        NeighbourhoodArg::Full => Neighbourhood::Full,
        NeighbourhoodArg::Axis => Neighbourhood::AxisAligned,
    };
    let grid = Grid {
        shape: cspace.shape(),
        wraps: axes.iter().map(|a| a.wraps).collect(),
        cells: &cspace.occupancy,
    };
    let status = match args.planner {
        Planner::Astar => astar(&grid, &start, &goal, neighbourhood, &cost, None),
        Planner::Astar2d2d => {
            let groups = parse_groups(&args.order, axes.len())?;
            decomposed(&grid, &groups, &start, &goal, neighbourhood, &cost)
        }
    };
    match status {
        PlanStatus::Found {
            path,
            cost: total,
            expanded,
        } => {
            let unit = match args.cost {
                CostArg::Time => "s",
                CostArg::Euclidean => "(task units)",
            };
            println!(
                "found: {} cells, {} steps, cost {total:.3} {unit} ({expanded} cells expanded)",
                path.len(),
                path.len() - 1
            );
            if let Some(out) = &args.out {
                let mut text = format!(
                    "{},{}\n",
                    match args.cost {
                        CostArg::Time => "time",
                        CostArg::Euclidean => "length",
                    },
                    axes.iter()
                        .map(|a| a.joint.as_str())
                        .collect::<Vec<_>>()
                        .join(",")
                );
                let mut so_far = 0.0;
                for (k, cell) in path.iter().enumerate() {
                    if k > 0 {
                        so_far += cspace::plan::path_cost(&path[k - 1..=k], &cost);
                    }
                    let values: Vec<String> = cell
                        .iter()
                        .zip(axes)
                        .map(|(&i, a)| a.value(i).to_string())
                        .collect();
                    text += &format!("{so_far},{}\n", values.join(","));
                }
                let mut file = std::fs::File::create(out)
                    .with_context(|| format!("writing {}", out.display()))?;
                file.write_all(text.as_bytes())?;
                println!("wrote {}", out.display());
            }
            if let Some(out) = &args.profile {
                let per_axis = |text: &str, what: &str| -> anyhow::Result<Vec<f64>> {
                    let v = parse_config(text, what)?;
                    let v = match v.len() {
                        1 => vec![v[0]; axes.len()],
                        n if n == axes.len() => v,
                        n => anyhow::bail!("{what}: give one value or {}, not {n}", axes.len()),
                    };
                    anyhow::ensure!(
                        v.iter().all(|x| x.is_finite() && *x > 0.0),
                        "{what}: limits must be positive"
                    );
                    Ok(v)
                };
                anyhow::ensure!(
                    args.dt.is_finite() && args.dt > 0.0,
                    "--dt must be positive"
                );
                let (speeds, accels) = (
                    per_axis(&args.max_speed, "--max-speed")?,
                    per_axis(&args.max_accel, "--max-accel")?,
                );
                // Unwrap circular axes so that each move is the short one the planner took.
                let mut values: Vec<Vec<f64>> = Vec::with_capacity(path.len());
                for cell in &path {
                    let mut v: Vec<f64> = cell.iter().zip(axes).map(|(&i, a)| a.value(i)).collect();
                    if let Some(prev) = values.last() {
                        for ((x, p), a) in v.iter_mut().zip(prev).zip(axes) {
                            if a.wraps {
                                let period = a.count as f64 * a.step;
                                *x =
                                    p + ((*x - p + period / 2.0).rem_euclid(period) - period / 2.0);
                            }
                        }
                    }
                    values.push(v);
                }
                let profile =
                    cspace::profile::time_parameterize(&values, &speeds, &accels, args.dt);
                let names: Vec<&str> = axes.iter().map(|a| a.joint.as_str()).collect();
                std::fs::write(out, profile.to_csv(&names))
                    .with_context(|| format!("writing {}", out.display()))?;
                println!(
                    "wrote {}: {:.2} s at most {} per s and {} per s^2",
                    out.display(),
                    profile.times.last().copied().unwrap_or(0.0),
                    args.max_speed,
                    args.max_accel
                );
            }
            Ok(ExitCode::SUCCESS)
        }
        PlanStatus::Infeasible { expanded } => {
            if let Planner::Astar2d2d = args.planner {
                println!(
                    "the 2-D + 2-D decomposition finds no path: a section it must cross is closed \
                     ({expanded} cells searched)"
                );
                match astar(&grid, &start, &goal, neighbourhood, &cost, None) {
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
            Ok(ExitCode::FAILURE)
        }
        PlanStatus::LimitReached { expanded } => {
            println!("gave up after {expanded} cells");
            Ok(ExitCode::FAILURE)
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
