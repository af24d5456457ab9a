//! `cspace compare-spacing`: the paper's comparison of its two ways, across point spacings.

use super::study::spacing_rows;
use super::SceneArgs;
use crate::scene::{parse_config, LoadOptions, Scene};
use crate::{compute, ComputeOptions, Method};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    /// The task file (its safe distance stays fixed).
    task: PathBuf,
    /// Point spacings d_m to try, in millimetres.
    #[arg(long, default_value = "5.77,5,4,3,2")]
    spacings: String,
    /// Replace the task's steps (one for all axes or one per axis, task units).
    #[arg(long, value_name = "S[,S...]", allow_hyphen_values = true)]
    step: Option<String>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// With the surface method, a body inside another collides too.
    #[arg(long)]
    solid: bool,
    #[command(flatten)]
    scene: SceneArgs,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let spacings = parse_config(&args.spacings, "--spacings")?;
    if let Some(bad) = spacings.iter().find(|s| !(s.is_finite() && **s > 0.0)) {
        anyhow::bail!("--spacings: {bad} is not a positive spacing (mm)");
    }
    let steps = args
        .step
        .as_deref()
        .map(|s| parse_config(s, "--step"))
        .transpose()?;
    let load = LoadOptions {
        package_paths: args.scene.package_paths.clone(),
        steps,
        point_spacing: None,
        max_points: args.scene.max_points,
        xacro_args: args.scene.xacro_args.clone(),
    };
    let scene = Arc::new(Scene::load(&args.task, &load).map_err(super::with_flags)?);
    let options = ComputeOptions {
        method: Method::Surface { solid: args.solid },
        threads: args.threads,
        ..ComputeOptions::default()
    };
    let started = Instant::now();
    let surface = compute(&scene, &options, &|_| {})?;
    let seconds = started.elapsed().as_secs_f64();
    println!(
        "surface C-space: {} cells, {} occupied ({:.3}%), {seconds:.1} s; safe distance {} mm",
        surface.occupancy().len(),
        surface.meta().occupied_cells,
        100.0 * surface.meta().occupied_cells as f64 / surface.occupancy().len() as f64,
        scene.safe_distance() * 1e3
    );
    println!("| d_m (mm) | points | time (s) | cells differing | % of cells | % of occupied | point cloud only |");
    println!("|---|---|---|---|---|---|---|");
    for r in spacing_rows(&args.task, &load, &spacings, &surface, args.threads)? {
        let c = &r.comparison;
        println!(
            "| {} | {} | {:.2} | {} | {:.4} | {:.3} | {} |",
            r.spacing_mm,
            r.points,
            r.seconds,
            c.differing(),
            c.percent_of_cells(),
            c.percent_of_occupied(),
            c.only_first
        );
    }
    Ok(ExitCode::SUCCESS)
}
