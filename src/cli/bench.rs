//! `cspace bench`: the engines side by side on one scene, then the fast engine at the task's
//! own density. Speed is measured here, not in tests: the machines are shared and noisy.

use super::{MethodArgs, SceneArgs};
use crate::collision::Variant;
use crate::scene::{parse_config, LoadOptions, Scene};
use crate::{compute, ComputeOptions, Engine, Method};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    /// The task file.
    task: PathBuf,
    /// Step for the side-by-side run (one for all axes or one per axis, task units).
    #[arg(long, default_value = "10")]
    step: String,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Skip the fast engine's run at the task's own steps.
    #[arg(long)]
    no_full: bool,
    #[command(flatten)]
    method: MethodArgs,
    #[command(flatten)]
    scene: SceneArgs,
}

/// CPU time of this process so far (user + system), from /proc where there is one.
pub(super) fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    let fields: Vec<&str> = stat.rsplit_once(')')?.1.split_whitespace().collect();
    let ticks: f64 = fields.get(11)?.parse::<f64>().ok()? + fields.get(12)?.parse::<f64>().ok()?;
    // Linux reports in USER_HZ, 100 per second on every mainstream configuration.
    Some(ticks / 100.0)
}

/// Peak resident memory of this process (bytes), from /proc where there is one.
pub(super) fn peak_memory() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    Some(line.split_whitespace().nth(1)?.parse::<u64>().ok()? * 1024)
}

struct Run {
    wall: f64,
    cpu: Option<f64>,
    cspace: crate::cspace::CSpace,
}

fn timed(
    scene: &Arc<Scene>,
    engine: Engine,
    method: Method,
    threads: Option<usize>,
) -> anyhow::Result<Run> {
    let (cpu0, t0) = (cpu_seconds(), Instant::now());
    let options = ComputeOptions {
        engine,
        method,
        threads,
        ..ComputeOptions::default()
    };
    let cspace = compute(scene, &options, &|_| {})?;
    Ok(Run {
        wall: t0.elapsed().as_secs_f64(),
        cpu: cpu_seconds().zip(cpu0).map(|(b, a)| b - a),
        cspace,
    })
}

fn cpu(r: &Run) -> String {
    r.cpu.map_or("?".into(), |c| format!("{c:.2} s"))
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let method = args.method.method()?;
    let coarse = LoadOptions {
        package_paths: args.scene.package_paths.clone(),
        steps: Some(parse_config(&args.step, "--step")?),
        point_spacing: None,
        max_points: args.scene.max_points,
        xacro_args: args.scene.xacro_args.clone(),
    };
    let scene = Arc::new(Scene::load(&args.task, &coarse).map_err(super::with_flags)?);
    let cells = scene.cell_count();
    println!(
        "side by side at step {} ({} cells, {} pairs):",
        args.step,
        cells,
        scene.pairs().len()
    );
    let reference = timed(
        &scene,
        Engine::Reference(Variant::Corrected),
        method,
        args.threads,
    )?;
    let fast = timed(&scene, Engine::Fast, method, args.threads)?;
    let same = reference.cspace.occupancy() == fast.cspace.occupancy();
    println!(
        "  reference: {:>9.3} s wall, {:>9} CPU, {:.4} ms per cell per thread",
        reference.wall,
        cpu(&reference),
        1e3 * reference.cpu.unwrap_or(reference.wall) / cells as f64
    );
    println!(
        "  fast:      {:>9.3} s wall, {:>9} CPU",
        fast.wall,
        cpu(&fast)
    );
    println!(
        "  fast is {:.0}x faster (wall){}; occupancy {}",
        reference.wall / fast.wall,
        match (reference.cpu, fast.cpu) {
            (Some(r), Some(f)) if f > 0.0 => format!(", {:.0}x (CPU)", r / f),
            _ => String::new(),
        },
        if same { "identical" } else { "DIFFERS" }
    );
    if !same {
        return Ok(ExitCode::FAILURE);
    }
    if args.no_full {
        return Ok(ExitCode::SUCCESS);
    }
    let full = LoadOptions {
        package_paths: args.scene.package_paths,
        steps: None,
        point_spacing: None,
        max_points: args.scene.max_points,
        xacro_args: args.scene.xacro_args.clone(),
    };
    let scene = Arc::new(Scene::load(&args.task, &full)?);
    let cells = scene.cell_count();
    let fast = timed(&scene, Engine::Fast, method, args.threads)?;
    let stats = fast
        .cspace
        .meta()
        .stats
        .clone()
        .expect("the fast engine reports its work");
    println!("fast engine at the task's steps ({cells} cells):");
    println!(
        "  {:.2} s wall, {} CPU, {:.0} cells/s, peak memory {}",
        fast.wall,
        cpu(&fast),
        cells as f64 / fast.wall,
        peak_memory().map_or("?".into(), |b| format!("{:.0} MiB", b as f64 / 1048576.0))
    );
    println!(
        "  {} exact checks for {} cells ({:.3}%), {} boxes certified, {} factor cells",
        stats.exact_checks,
        cells,
        100.0 * stats.exact_checks as f64 / cells as f64,
        stats.certified_boxes,
        stats.factor_cells
    );
    println!(
        "  {:.2}% occupied; reference at this density, from its time per cell above: ~{:.0} s",
        100.0 * fast.cspace.meta().occupied_cells as f64 / cells as f64,
        reference.cpu.unwrap_or(reference.wall) / reference.cspace.occupancy().len() as f64
            * cells as f64
            / rayon::current_num_threads() as f64
    );
    Ok(ExitCode::SUCCESS)
}
