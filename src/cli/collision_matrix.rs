use super::SceneArgs;
use crate::collision::matrix::{collision_matrix, srdf, MatrixOptions, Reason};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct Args {
    /// The task file.
    task: PathBuf,
    /// Random configurations of all movable joints (at least 1000: with none of N samples
    /// colliding, a pair collides in less than 3/N of the joint space at 95% confidence).
    #[arg(long, default_value = "10000")]
    samples: usize,
    /// The seed of the samples (the same seed, the same file).
    #[arg(long, default_value = "1")]
    seed: u64,
    /// Share of the samples in collision from which a pair counts as always colliding, and
    /// from which a pair colliding at the default pose is disabled.
    #[arg(long, default_value = "0.95")]
    always: f64,
    /// Judge pairs with the task's [[obstacle]] entries too (left out by default: an SRDF
    /// describes the robot, and an obstacle that moves would make them stale).
    #[arg(long)]
    obstacles: bool,
    /// The SRDF to write.
    #[arg(long)]
    out: PathBuf,
    #[command(flatten)]
    scene: SceneArgs,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let options = MatrixOptions {
        samples: args.samples,
        seed: args.seed,
        always: args.always,
        obstacles: args.obstacles,
    };
    options.check().map_err(super::with_flags)?;
    let scene = args.scene.load(&args.task)?;
    super::check_outputs(&[(Some(&args.out), "--out")], scene.input_files())?;
    let clock = std::time::Instant::now();
    let matrix = collision_matrix(&scene, &options).map_err(super::with_flags)?;
    let comment = format!(
        "written by cspace collision-matrix: {} samples of all movable joints, seed {}, a pair \
         colliding within {} m; always from {:.0}% of the samples{}",
        args.samples,
        args.seed,
        scene.safe_distance(),
        100.0 * args.always,
        if args.obstacles {
            "; pairs with the task's obstacles included"
        } else {
            ""
        }
    );
    let text = srdf(scene.robot_name(), &matrix, &comment);
    crate::files::write_atomically(&args.out, |f| std::io::Write::write_all(f, text.as_bytes()))?;
    let count = |r: Reason| matrix.disabled.iter().filter(|p| p.reason == r).count();
    println!(
        "wrote {}: {} of {} pairs disabled ({} adjacent, {} in collision by default, {} always, \
         {} never in {} samples), {:.1} s",
        args.out.display(),
        matrix.disabled.len(),
        matrix.pairs,
        count(Reason::Adjacent),
        count(Reason::Default),
        count(Reason::Always),
        count(Reason::Never),
        args.samples,
        clock.elapsed().as_secs_f64()
    );
    for p in &matrix.kept_default {
        println!(
            "kept checked: {} and {} collide at the default pose but are free in {:.1}% of the samples",
            p.a,
            p.b,
            100.0 * (1.0 - p.share())
        );
    }
    if matrix.obstacle_pairs > 0 {
        println!(
            "left out: {} pairs with the task's obstacles (--obstacles judges them too)",
            matrix.obstacle_pairs
        );
    }
    Ok(ExitCode::SUCCESS)
}
