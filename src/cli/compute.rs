use super::SceneArgs;
use anyhow::Context;
use cspace::collision::{CollisionEngine, ReferenceEngine, Variant};
use cspace::cspace::{BodyMeta, CSpace, Meta, FORMAT_VERSION};
use cspace::scene::{parse_config, LoadOptions, Scene};
use cspace::sweep::{check_grid_fits, sweep};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    /// The task file.
    task: PathBuf,
    /// The .npz file to write.
    #[arg(long)]
    out: PathBuf,
    /// Collision engine.
    #[arg(long, value_enum, default_value = "reference")]
    engine: Engine,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Use the paper's CheckLap as printed, without growing the boxes by delta.
    #[arg(long)]
    paper_literal: bool,
    /// Replace the task's steps: one value for all axes or one per axis, in task units.
    #[arg(long, value_name = "S[,S...]")]
    step: Option<String>,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
    #[command(flatten)]
    scene: SceneArgs,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum Engine {
    /// The paper's Algorithm 2, brute force within intersection boxes.
    Reference,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if args.threads == Some(0) {
        anyhow::bail!("--threads must be at least 1");
    }
    let steps = args
        .step
        .as_deref()
        .map(|s| parse_config(s, "--step"))
        .transpose()?;
    let options = LoadOptions {
        package_paths: args.scene.package_paths,
        steps,
    };
    let scene = Scene::load(&args.task, &options)?;
    check_grid_fits(&scene)?;
    let variant = if args.paper_literal {
        Variant::PaperLiteral
    } else {
        Variant::Corrected
    };
    let Engine::Reference = args.engine;
    let engine = ReferenceEngine::new(&scene, variant);

    let cells = scene.cell_count();
    let bar = if args.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::with_draw_target(Some(cells), ProgressDrawTarget::stderr())
    };
    bar.set_style(
        ProgressStyle::with_template(
            "{elapsed_precise} [{bar:40}] {human_pos}/{human_len} cells, {per_sec:0}, ETA {eta}",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    let started = Instant::now();
    let occupancy = sweep(&scene, &engine, args.threads, &|n| bar.inc(n))?;
    let seconds = started.elapsed().as_secs_f64();
    bar.finish_and_clear();

    let occupied = occupancy.iter().filter(|&&c| c == 1).count() as u64;
    let body_name = |i: usize| scene.bodies[i].name.clone();
    let cspace = CSpace {
        meta: Meta {
            format: FORMAT_VERSION,
            cspace_version: env!("CARGO_PKG_VERSION").into(),
            task: args.task.display().to_string(),
            robot: scene.robot_name.clone(),
            axes: scene.axes.clone(),
            safe_distance: scene.safe_distance,
            point_spacing: scene.point_spacing,
            sampling: scene.sampling.name().into(),
            method: "point-cloud".into(),
            engine: engine.name().into(),
            variant: variant.name().into(),
            input_hash: scene.input_hash.clone(),
            bodies: scene
                .bodies
                .iter()
                .map(|b| BodyMeta {
                    name: b.name.clone(),
                    points: b.points.len(),
                    moving: b.is_moving(),
                })
                .collect(),
            pairs: scene
                .pairs
                .iter()
                .map(|p| [body_name(p.a), body_name(p.b)])
                .collect(),
            occupied_cells: occupied,
            compute_seconds: seconds,
        },
        occupancy,
    };
    cspace
        .write_npz(&args.out)
        .with_context(|| format!("writing {}", args.out.display()))?;
    let threads = args.threads.unwrap_or_else(rayon::current_num_threads);
    println!(
        "wrote {}: {} cells ({}), {} occupied ({:.2}%), {} engine, {:.1} s on {} threads \
         ({:.0} cells/s, {:.3} ms per cell per thread)",
        args.out.display(),
        cells,
        cspace
            .shape()
            .iter()
            .map(|n| n.to_string())
            .collect::<Vec<_>>()
            .join(" x "),
        occupied,
        100.0 * occupied as f64 / cells as f64,
        engine.name(),
        seconds,
        threads,
        cells as f64 / seconds,
        1e3 * seconds * threads as f64 / cells as f64,
    );
    Ok(ExitCode::SUCCESS)
}
