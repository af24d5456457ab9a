use super::study::{reproduce, ReproduceOptions};
use crate::scene::parse_config;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    /// The report's directory (created if missing): README.md, figures/, paths/, the C-spaces.
    #[arg(long)]
    out: PathBuf,
    /// Point spacings (mm) compared with the surface method.
    #[arg(long, default_value = "5.77,5,4,3,2")]
    spacings: String,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let spacings_mm = parse_config(&args.spacings, "--spacings")?;
    anyhow::ensure!(
        spacings_mm.iter().all(|s| s.is_finite() && *s > 0.0),
        "--spacings: give positive spacings in millimetres"
    );
    let started = Instant::now();
    let log = |step: &str| eprintln!("[{:6.1} s] {step}", started.elapsed().as_secs_f64());
    reproduce(
        &args.out,
        &ReproduceOptions {
            spacings_mm,
            threads: args.threads,
        },
        &log,
    )?;
    println!(
        "wrote {} in {:.0} s",
        args.out.join("README.md").display(),
        started.elapsed().as_secs_f64()
    );
    Ok(ExitCode::SUCCESS)
}
