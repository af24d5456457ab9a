use crate::cspace::Regions;
use anyhow::Context;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct Args {
    /// The C-space file (.npz, or a Zarr store: written a slab at a time, never whole).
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
    let source = crate::store::open(&args.file)?;
    crate::cspace::regions::write_npy(&source, &args.npy)
        .with_context(|| format!("writing {}", args.npy.display()))?;
    println!(
        "wrote {}: uint8 array of shape {:?}",
        args.npy.display(),
        source.meta().grid_shape().counts
    );
    Ok(ExitCode::SUCCESS)
}
