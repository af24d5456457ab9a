use crate::scene::example::{write_coordination, write_double_turret, write_narrow_passage};
use anyhow::Context;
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
    /// How many arms the coordination example has (2 to 12).
    #[arg(long, default_value_t = 3)]
    arms: usize,
}

#[derive(Clone, clap::ValueEnum)]
enum Name {
    /// The paper's case study: two turrets among five obstacles.
    DoubleTurret,
    /// Two balls on x-y slides that swap sides of a wall through narrow slots.
    NarrowPassage,
    /// Three arms round a table, each on its own pick-and-place path across the middle
    /// (`cspace coordinate`).
    Coordination,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let files = match args.name {
        Name::DoubleTurret => write_double_turret(&args.out),
        Name::NarrowPassage => write_narrow_passage(&args.out),
        Name::Coordination => write_coordination(&args.out, args.arms),
    }
    .context("writing the example")?;
    if files.meshes.is_empty() {
        println!(
            "wrote {} and {}",
            files.task.display(),
            files.urdf.display()
        );
    } else {
        println!(
            "wrote {}, {} and {} meshes",
            files.task.display(),
            files.urdf.display(),
            files.meshes.len()
        );
    }
    Ok(ExitCode::SUCCESS)
}
