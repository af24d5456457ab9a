use anyhow::Context;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct Args {
    /// The C-space file (.npz).
    file: PathBuf,
    /// Write the occupancy grid as .npy here.
    #[arg(long)]
    npy: PathBuf,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    super::check_outputs(
        &[(Some(&args.npy), "--npy")],
        std::slice::from_ref(&args.file),
    )?;
    let cspace = cspace::store::read(&args.file)?;
    cspace
        .write_npy(&args.npy)
        .with_context(|| format!("writing {}", args.npy.display()))?;
    println!(
        "wrote {}: uint8 array of shape {:?}",
        args.npy.display(),
        cspace.shape()
    );
    Ok(ExitCode::SUCCESS)
}
