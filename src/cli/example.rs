use anyhow::Context;
use cspace::scene::example::write_double_turret;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct Args {
    /// Which example.
    #[arg(value_enum)]
    name: Name,
    /// Directory to write into (created if missing).
    #[arg(long)]
    out: PathBuf,
}

#[derive(Clone, clap::ValueEnum)]
enum Name {
    /// The paper's case study: two turrets among five obstacles.
    DoubleTurret,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let Name::DoubleTurret = args.name;
    let files = write_double_turret(&args.out).context("writing the example")?;
    println!(
        "wrote {}, {} and {} meshes",
        files.task.display(),
        files.urdf.display(),
        files.meshes.len()
    );
    Ok(ExitCode::SUCCESS)
}
