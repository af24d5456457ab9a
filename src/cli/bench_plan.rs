//! `cspace bench-plan`: the planners timed on one task. A* on the full grid (time, peak
//! memory, cells expanded) and the 2-D + 2-D decomposition on a C-space file; each
//! continuous planner's success rate and median time over many seeds.

use super::bench::peak_memory;
use super::{MethodArgs, SceneArgs};
use crate::plan::{
    astar, decomposed, prm, rrt_connect, rrt_star, ContinuousOptions, ContinuousStatus, Cost,
    Limits, MotionSpace, Neighbourhood, PlanStatus,
};
use crate::planning::Planner;
use crate::scene::parse_config;
use crate::verify::Certifier;
use crate::{ComputeOptions, Engine};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    /// The task file.
    task: PathBuf,
    /// Start configuration (task units, on the grid).
    #[arg(long, allow_hyphen_values = true)]
    start: String,
    /// Goal configuration (task units, on the grid).
    #[arg(long, allow_hyphen_values = true)]
    goal: String,
    /// The C-space for the grid planners (computed with the fast engine when not given).
    #[arg(long)]
    cspace: Option<PathBuf>,
    /// Seeds per continuous planner.
    #[arg(long, default_value = "20")]
    seeds: u64,
    /// Samples each continuous run may draw.
    #[arg(long, default_value_t = crate::planning::DEFAULT_ITERATIONS)]
    max_iterations: usize,
    /// Axis speed for the grid planners' time cost (task units per second).
    #[arg(long, default_value_t = crate::planning::DEFAULT_SPEED)]
    speed: f64,
    #[command(flatten)]
    method: MethodArgs,
    #[command(flatten)]
    scene: SceneArgs,
}

fn mib(bytes: u64) -> String {
    format!("{:.0} MiB", bytes as f64 / 1048576.0)
}

/// Forgets the peak resident memory so far, so that the next reading is the peak from here
/// (Linux: writing 5 to clear_refs resets VmHWM).
fn reset_peak_memory() -> bool {
    std::fs::write("/proc/self/clear_refs", "5").is_ok()
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    match v.len() {
        0 => f64::NAN,
        n if n % 2 == 1 => v[n / 2],
        n => (v[n / 2 - 1] + v[n / 2]) / 2.0,
    }
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let scene = args.scene.load(&args.task)?;
    let method = args.method.method()?;
    let (start, goal) = (
        parse_config(&args.start, "--start")?,
        parse_config(&args.goal, "--goal")?,
    );
    scene.check_config(&start, "--start")?;
    scene.check_config(&goal, "--goal")?;
    let cspace = match &args.cspace {
        Some(path) => crate::store::read(path)?,
        None => {
            let options = ComputeOptions {
                engine: Engine::Fast,
                method,
                threads: None,
                certify_motion: false,
                reuse: None,
                checkpoint: None,
                cancel: None,
                occupancy_only: false,
            };
            crate::compute(&scene, &options, &|_| {})?
        }
    };
    anyhow::ensure!(
        cspace.meta().input_hash == scene.input_hash(),
        "the C-space was computed for another task"
    );
    let n = scene.axes().len();
    println!(
        "{} on {} cells ({}), {} threads",
        args.task.display(),
        cspace.occupancy().len(),
        cspace
            .shape()
            .iter()
            .map(|c| c.to_string())
            .collect::<Vec<_>>()
            .join(" x "),
        rayon::current_num_threads()
    );
    let (s, g) = (
        cspace.cell_of(&start, "--start")?,
        cspace.cell_of(&goal, "--goal")?,
    );
    let grid = crate::planning::grid(&cspace);
    let cost = Cost::Time {
        steps: cspace.meta().axes.iter().map(|a| a.step).collect(),
        speeds: vec![args.speed; n],
    };
    let before = peak_memory();
    let reset = reset_peak_memory();
    let clock = Instant::now();
    let status = astar(&grid, &s, &g, Neighbourhood::Full, &cost, Limits::default());
    let wall = clock.elapsed().as_secs_f64();
    let peak = if reset { peak_memory() } else { None };
    let describe = |status: &PlanStatus| match status {
        PlanStatus::Found { cost, expanded, .. } => {
            format!(
                "path {cost:.1} s at {} per s, {expanded} cells expanded",
                args.speed
            )
        }
        PlanStatus::Infeasible { expanded } => {
            format!("proven infeasible, {expanded} cells expanded")
        }
        other => format!("{other:?}"),
    };
    println!(
        "{} ({n}-D, full neighbourhood): {}, {wall:.3} s, peak memory {} (the process held {} before)",
        Planner::Astar.name(),
        describe(&status),
        peak.map_or("?".into(), mib),
        before.map_or("?".into(), mib),
    );
    if n % 2 == 0 && n >= 2 {
        let groups = crate::planning::default_order(n);
        let clock = Instant::now();
        let status = decomposed(
            &grid,
            &groups,
            &s,
            &g,
            Neighbourhood::Full,
            &cost,
            Limits::default(),
        );
        println!(
            "{}: {}, {:.3} s",
            Planner::Astar2d2d.name(),
            describe(&status),
            clock.elapsed().as_secs_f64()
        );
    }
    drop(cspace);
    continuous(&args, &Certifier::new(scene, method), &start, &goal);
    Ok(ExitCode::SUCCESS)
}

/// The raw search of a continuous planner: the benchmark times the algorithm alone, without
/// the shortcutting and anchoring of `planning::plan`.
type Search = fn(&dyn MotionSpace, &[f64], &[Vec<f64>], &ContinuousOptions) -> ContinuousStatus;

fn continuous(args: &Args, space: &dyn MotionSpace, start: &[f64], goal: &[f64]) {
    let step = crate::plan::default_step(space.ranges());
    let planners: [(Planner, Search); 3] = [
        (Planner::RrtConnect, rrt_connect),
        (Planner::RrtStar, rrt_star),
        (Planner::Prm, prm),
    ];
    for (planner, plan) in planners {
        let name = planner.name();
        let (mut times, mut lengths, mut solved) = (Vec::new(), Vec::new(), 0);
        for seed in 1..=args.seeds {
            let options = ContinuousOptions {
                seed,
                max_iterations: args.max_iterations,
                step,
                ..ContinuousOptions::default()
            };
            let clock = Instant::now();
            let status = plan(space, start, &[goal.to_vec()], &options);
            times.push(clock.elapsed().as_secs_f64());
            if let ContinuousStatus::Found { length, .. } = status {
                solved += 1;
                lengths.push(length);
            }
        }
        let (lo, hi) = (
            times.iter().copied().fold(f64::INFINITY, f64::min),
            times.iter().copied().fold(0.0, f64::max),
        );
        println!(
            "{name}: {solved}/{} seeds solved, median {:.3} s (min {lo:.3}, max {hi:.3}), median \
             length {:.1} (task units, before shortcutting)",
            args.seeds,
            median(&mut times),
            median(&mut lengths)
        );
    }
}
