use super::SceneArgs;
use cspace::collision::matrix::{collision_matrix, srdf, MatrixOptions, Reason};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct Args {
    /// The task file.
    task: PathBuf,
    /// Random configurations of all movable joints.
    #[arg(long, default_value = "10000")]
    samples: usize,
    /// The seed of the samples (the same seed, the same file).
    #[arg(long, default_value = "1")]
    seed: u64,
    /// Share of the samples in collision from which a pair counts as always colliding.
    #[arg(long, default_value = "0.95")]
    always: f64,
    /// The SRDF to write.
    #[arg(long)]
    out: PathBuf,
    #[command(flatten)]
    scene: SceneArgs,
}

/// The most samples: each is a check of every pair.
const MAX_SAMPLES: usize = 10_000_000;

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    anyhow::ensure!(
        (1..=MAX_SAMPLES).contains(&args.samples),
        "--samples {}: give 1 to {MAX_SAMPLES}",
        args.samples
    );
    anyhow::ensure!(
        args.always.is_finite() && args.always > 0.0 && args.always <= 1.0,
        "--always {}: give a share in (0, 1]",
        args.always
    );
    let scene = args.scene.load(&args.task)?;
    super::check_outputs(&[(Some(&args.out), "--out")], scene.input_files())?;
    let options = MatrixOptions {
        samples: args.samples,
        seed: args.seed,
        always: args.always,
    };
    let clock = std::time::Instant::now();
    let pairs = collision_matrix(&scene, &options);
    let comment = format!(
        "written by cspace collision-matrix: {} samples of all movable joints, seed {}, a pair \
         colliding within {} m; always from {:.0}% of the samples",
        args.samples,
        args.seed,
        scene.safe_distance(),
        100.0 * args.always
    );
    let text = srdf(scene.robot_name(), &pairs, &comment);
    cspace::files::write_atomically(&args.out, |f| std::io::Write::write_all(f, text.as_bytes()))?;
    let count = |r: Reason| pairs.iter().filter(|p| p.reason == r).count();
    let bodies = scene.bodies().len();
    println!(
        "wrote {}: {} of {} pairs disabled ({} adjacent, {} in collision by default, {} always, \
         {} never in {} samples), {:.1} s",
        args.out.display(),
        pairs.len(),
        bodies * (bodies - 1) / 2,
        count(Reason::Adjacent),
        count(Reason::Default),
        count(Reason::Always),
        count(Reason::Never),
        args.samples,
        clock.elapsed().as_secs_f64()
    );
    Ok(ExitCode::SUCCESS)
}
