use super::SceneArgs;
use anyhow::Context;
use cspace::collision::Variant;
use cspace::scene::{parse_config, LoadOptions, Scene};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::path::PathBuf;
use std::process::ExitCode;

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
    let variant = if args.paper_literal {
        Variant::PaperLiteral
    } else {
        Variant::Corrected
    };
    let Engine::Reference = args.engine;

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
    let cspace = cspace::compute(&scene, variant, args.threads, &|n| bar.inc(n))?;
    bar.finish_and_clear();
    cspace
        .write_npz(&args.out)
        .with_context(|| format!("writing {}", args.out.display()))?;
    let threads = args.threads.unwrap_or_else(rayon::current_num_threads);
    let seconds = cspace.meta.compute_seconds;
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
        cspace.meta.occupied_cells,
        100.0 * cspace.meta.occupied_cells as f64 / cells as f64,
        cspace.meta.engine,
        seconds,
        threads,
        cells as f64 / seconds,
        1e3 * seconds * threads as f64 / cells as f64,
    );
    Ok(ExitCode::SUCCESS)
}
