use super::{MethodArgs, SceneArgs};
use crate::collision::Variant;
use crate::scene::{parse_config, LoadOptions, Scene};
use crate::{compute, work, ComputeOptions, Engine, Method};
use anyhow::Context;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;

#[derive(clap::Args)]
pub struct Args {
    /// The task file.
    task: PathBuf,
    /// The .npz file to write, or a Zarr store (a directory named `*.zarr`), computed unit
    /// by unit and resumed where a run stopped.
    #[arg(long)]
    out: PathBuf,
    /// With a .zarr output: run only the K-th of N slices of the factor units (K from 0 to
    /// N - 1; a Slurm array task, a Kubernetes indexed Job), or once they are all done, of
    /// the occupancy units; then `--finish`.
    #[arg(long, value_name = "K/N", conflicts_with = "finish")]
    shard: Option<String>,
    /// With a .zarr output: check that every factor unit is done (listing those that are
    /// not), run the occupancy units left (forming the occupancy chunk by chunk) and write
    /// the metadata.
    #[arg(long)]
    finish: bool,
    /// With a .zarr output: the occupancy's chunk shape, one length per axis (by default the
    /// trailing axes whole, about 4 MiB per chunk).
    #[arg(long, value_name = "C,C,...")]
    chunks: Option<String>,
    /// Collision engine.
    #[arg(long, value_enum, default_value = "fast")]
    engine: EngineArg,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Use the paper's CheckLap as printed, without growing the boxes by delta (reference
    /// engine only).
    #[arg(long)]
    paper_literal: bool,
    /// Also mark cells from which a move to a neighbouring cell could come within the safe
    /// distance (half a grid step's displacement bound): grid paths then stay safe between
    /// cells too.
    #[arg(long)]
    certify_motion: bool,
    /// Take the pair factors of an earlier fast-engine result wherever nothing they depend on
    /// changed.
    #[arg(long, value_name = "OLD.npz")]
    reuse: Option<PathBuf>,
    /// Replace the task's steps: one value for all axes or one per axis, in task units.
    #[arg(long, value_name = "S[,S...]", allow_hyphen_values = true)]
    step: Option<String>,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
    /// Where finished pair factors (fast engine) or blocks of cells (reference engine) are
    /// saved as the run goes, so that running the same command again after an interruption
    /// resumes (default `.OUT.checkpoint` beside the output, removed once it is written).
    #[arg(long, value_name = "DIR")]
    checkpoint: Option<PathBuf>,
    /// Save no checkpoint.
    #[arg(long, conflicts_with = "checkpoint")]
    no_checkpoint: bool,
    /// Fast engine: write the occupancy alone, without pair factors. Each pair (fewest axes
    /// first) decides only cells that the pairs before it left free: the same occupancy
    /// with far fewer exact checks on arms, but `query --blocking` and `compare` then get no
    /// pairs from the file, and `--reuse` nothing. In a .zarr store, the pairs spanning
    /// every axis the chunks cut are decided so, chunk by chunk, in the occupancy units.
    #[arg(long)]
    occupancy_only: bool,
    #[command(flatten)]
    method: MethodArgs,
    #[command(flatten)]
    scene: SceneArgs,
}

#[derive(Clone, Copy, PartialEq, clap::ValueEnum)]
enum EngineArg {
    /// Pair factors and certified boxes; the reference's answer, bit for bit.
    Fast,
    /// The paper's Algorithm 2 on every cell, brute force within intersection boxes.
    Reference,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if let Some(n) = args.threads {
        anyhow::ensure!(
            (1..=crate::MAX_THREADS).contains(&n),
            "--threads {n}: give 1 to {}",
            crate::MAX_THREADS
        );
    }
    let steps = args
        .step
        .as_deref()
        .map(|s| parse_config(s, "--step"))
        .transpose()?;
    let options = LoadOptions {
        package_paths: args.scene.package_paths.clone(),
        steps,
        point_spacing: None,
        max_points: args.scene.max_points,
        xacro_args: args.scene.xacro_args.clone(),
    };
    let scene = Arc::new(Scene::load(&args.task, &options).map_err(super::with_flags)?);
    super::warn_skipped_srdf(&scene);
    let engine = engine(&args)?;
    let mut inputs = scene.input_files().to_vec();
    inputs.extend(args.reuse.clone());
    super::check_outputs(&[(Some(&args.out), "--out")], &inputs)?;
    let checkpoint = checkpoint_dir(&args, &inputs)?;
    let old = match &args.reuse {
        Some(_) if engine != Engine::Fast => anyhow::bail!("--reuse needs the fast engine"),
        Some(path) => Some(crate::store::read(path)?),
        None => None,
    };
    let method = args.method.method()?;
    super::warn_colliding_states(&scene, method);
    if args.paper_literal && method != Method::PointCloud {
        anyhow::bail!("--paper-literal is a variant of the point-cloud method's CheckLap");
    }
    if crate::store::is_zarr(&args.out) {
        return into_store(&args, scene, engine, method, old.is_some());
    }
    anyhow::ensure!(
        args.shard.is_none() && !args.finish && args.chunks.is_none(),
        "--shard, --finish and --chunks go with a Zarr store: --out NAME.zarr"
    );
    let bar = super::progress_bar(
        work(&scene, engine),
        args.quiet,
        match engine {
            Engine::Fast => "factor cells",
            Engine::Reference(_) => "cells",
        },
    );
    let options = ComputeOptions {
        engine,
        method,
        threads: args.threads,
        certify_motion: args.certify_motion,
        reuse: old.as_ref(),
        checkpoint: checkpoint.as_deref(),
        cancel: None,
        occupancy_only: args.occupancy_only,
    };
    let cspace = compute(&scene, &options, &|n| bar.inc(n)).map_err(super::with_flags)?;
    bar.finish_and_clear();
    cspace
        .write_npz(&args.out)
        .with_context(|| format!("writing {}", args.out.display()))?;
    if let Some(dir) = &checkpoint {
        crate::compute::discard_checkpoint(dir)?;
    }
    report(&args, &scene, &cspace);
    Ok(ExitCode::SUCCESS)
}

/// The engine the flags choose.
fn engine(args: &Args) -> anyhow::Result<Engine> {
    Ok(match (args.engine, args.paper_literal) {
        (EngineArg::Reference, literal) => Engine::Reference(if literal {
            Variant::PaperLiteral
        } else {
            Variant::Corrected
        }),
        (EngineArg::Fast, false) => Engine::Fast,
        (EngineArg::Fast, true) => anyhow::bail!(
            "--paper-literal needs --engine reference: the fast engine reproduces the corrected \
             CheckLap"
        ),
    })
}

/// The checkpoint directory: `--checkpoint`, none with `--no-checkpoint`, otherwise a hidden
/// directory beside the output. Refused when it holds an input.
fn checkpoint_dir(args: &Args, inputs: &[PathBuf]) -> anyhow::Result<Option<PathBuf>> {
    let checkpoint = match (&args.checkpoint, args.no_checkpoint) {
        (_, true) => None,
        (Some(dir), _) => Some(dir.clone()),
        (None, false) => {
            let name = args.out.file_name().unwrap_or_default().to_string_lossy();
            Some(args.out.with_file_name(format!(".{name}.checkpoint")))
        }
    };
    if let Some(dir) = &checkpoint {
        // Compared resolved (`.`, `..`, links): `--checkpoint .` holds `task.toml`.
        let resolved = |p: &Path| {
            p.canonicalize()
                .or_else(|_| std::path::absolute(p))
                .unwrap_or_else(|_| p.to_path_buf())
        };
        let place = resolved(dir);
        anyhow::ensure!(
            !inputs.iter().any(|i| resolved(i).starts_with(&place)),
            "--checkpoint {}: holds an input of this command; choose another directory",
            dir.display()
        );
        let foreign = crate::compute::checkpoint_foreign_files(dir);
        anyhow::ensure!(
            foreign.is_empty(),
            "--checkpoint {}: holds files that are not checkpoint pieces (such as {}); its \
             pieces are removed once the output is written, so give an empty or new directory",
            dir.display(),
            foreign[0].display()
        );
        // The directory is removed once the output is written: it must not be the output
        // nor hold it.
        let out_place = args
            .out
            .parent()
            .map(|p| {
                resolved(if p.as_os_str().is_empty() {
                    Path::new(".")
                } else {
                    p
                })
            })
            .map(|p| p.join(args.out.file_name().unwrap_or_default()))
            .unwrap_or_else(|| resolved(&args.out));
        anyhow::ensure!(
            !out_place.starts_with(&place),
            "--checkpoint {}: is --out {} or holds it; choose another directory (by default \
             .{}.checkpoint beside the output)",
            dir.display(),
            args.out.display(),
            args.out.file_name().unwrap_or_default().to_string_lossy()
        );
    }
    Ok(checkpoint)
}

/// `--out NAME.zarr`: the C-space computed into a store, unit by unit.
fn into_store(
    args: &Args,
    scene: Arc<Scene>,
    engine: Engine,
    method: Method,
    reuses: bool,
) -> anyhow::Result<ExitCode> {
    anyhow::ensure!(
        engine == Engine::Fast,
        "--out {}: a store is computed in units of the fast engine's factors; use --engine fast",
        args.out.display()
    );
    anyhow::ensure!(
        !reuses,
        "--reuse writes .npz files; a store resumes by itself (run the same command again)"
    );
    anyhow::ensure!(
        args.checkpoint.is_none(),
        "--checkpoint goes with .npz outputs: a store keeps its own record of finished units"
    );
    super::store::run(
        &args.out,
        scene,
        method,
        crate::store::StoreOptions {
            certify_motion: args.certify_motion,
            occupancy_only: args.occupancy_only,
        },
        super::store::Plan {
            shard: args.shard.as_deref(),
            finish: args.finish,
            chunks: args.chunks.as_deref(),
            threads: args.threads,
            quiet: args.quiet,
        },
    )
}

/// What was written and how it went: cells, occupancy, speed, the fast engine's work, the
/// pairs that collide everywhere, and what was resumed or reused.
fn report(args: &Args, scene: &Scene, cspace: &crate::cspace::CSpace) {
    let cells = scene.cell_count();
    let threads = args.threads.unwrap_or_else(rayon::current_num_threads);
    let seconds = cspace.meta().compute_seconds;
    println!(
        "wrote {}: {} cells ({}), {} occupied ({:.2}%), {} engine, {:.1} s on {} thread{} \
         ({:.0} cells/s, {:.3} µs per cell per thread)",
        args.out.display(),
        cells,
        cspace
            .shape()
            .iter()
            .map(|n| n.to_string())
            .collect::<Vec<_>>()
            .join(" x "),
        cspace.meta().occupied_cells,
        100.0 * cspace.meta().occupied_cells as f64 / cells as f64,
        cspace.meta().engine,
        seconds,
        threads,
        if threads == 1 { "" } else { "s" },
        cells as f64 / seconds,
        1e6 * seconds * threads as f64 / cells as f64,
    );
    for (f, cells) in cspace.meta().factors.iter().zip(cspace.factors()) {
        if f.occupied_cells == cells.len() as u64 {
            eprintln!(
                "warning: {} and {} collide in every cell of their factor (axes {}): probably \
                 touching by design; disable the pair (task `[collision] disable` or an SRDF) \
                 if so",
                f.a,
                f.b,
                f.axes
                    .iter()
                    .map(|k| (k + 1).to_string())
                    .collect::<Vec<_>>()
                    .join(",")
            );
        }
    }
    if args.occupancy_only && cspace.meta().occupied_cells == cells {
        eprintln!(
            "warning: every cell collides; without --occupancy-only the run names the pairs \
             that collide in every cell of their factor (probably touching by design)"
        );
    }
    let Some(stats) = &cspace.meta().stats else {
        return;
    };
    println!(
        "fast engine: {} {} over {} cells, {} exact checks ({:.3}% of the grid's cells), \
         {} boxes certified",
        scene.pairs().len(),
        if args.occupancy_only {
            "pairs (occupancy only)"
        } else {
            "factors"
        },
        stats.factor_cells,
        stats.exact_checks,
        100.0 * stats.exact_checks as f64 / cells as f64,
        stats.certified_boxes
    );
    if !stats.resumed_factors.is_empty() {
        println!(
            "resumed {} of {} factors from the checkpoint of an interrupted run",
            stats.resumed_factors.len(),
            scene.pairs().len()
        );
    }
    if args.reuse.is_some() {
        let fresh: Vec<String> = (0..scene.pairs().len())
            .map(|p| scene.pair_name(p).to_string())
            .filter(|n| !stats.reused_factors.contains(n))
            .collect();
        println!(
            "reused {} factors; recomputed {}: {}",
            stats.reused_factors.len(),
            fresh.len(),
            if fresh.is_empty() {
                "none".to_string()
            } else {
                fresh.join(" ")
            }
        );
    }
}
