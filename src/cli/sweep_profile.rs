use super::SceneArgs;
use anyhow::Context;
use cspace::profile::{sweep_profile, SweepTiming};
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct Args {
    /// The task file.
    task: PathBuf,
    /// The CSV to write: time, the axis values, and the cell's C-order index while at a cell.
    #[arg(long)]
    out: PathBuf,
    /// Seconds spent at each cell.
    #[arg(long, default_value = "1")]
    dwell: f64,
    /// Drive each move between cells (start-overs included) rest to rest within --max-speed
    /// and --max-accel, instead of jumping to the next cell.
    #[arg(long)]
    smooth: bool,
    /// With --smooth: speed limit (task units per second; one or one per axis).
    #[arg(long, default_value = "20")]
    max_speed: String,
    /// With --smooth: acceleration limit (task units per second squared; one or one per axis).
    #[arg(long, default_value = "40")]
    max_accel: String,
    /// With --smooth: sample interval during moves (s).
    #[arg(long, default_value = "0.05")]
    dt: f64,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    #[command(flatten)]
    scene: SceneArgs,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    anyhow::ensure!(
        args.dwell.is_finite() && args.dwell >= 0.0,
        "--dwell must be zero or more seconds"
    );
    let scene = args.scene.load(&args.task)?;
    let n = scene.axes.len();
    let timing = if args.smooth {
        anyhow::ensure!(
            args.dt.is_finite() && args.dt > 0.0,
            "--dt must be positive"
        );
        SweepTiming::Smooth {
            dwell: args.dwell,
            speeds: super::per_axis(&args.max_speed, "--max-speed", n)?,
            accels: super::per_axis(&args.max_accel, "--max-accel", n)?,
            dt: args.dt,
        }
    } else {
        anyhow::ensure!(
            args.dwell > 0.0,
            "--dwell must be positive without --smooth"
        );
        SweepTiming::Steps { dwell: args.dwell }
    };
    let values: Vec<Vec<f64>> = scene
        .axes
        .iter()
        .map(|a| (0..a.count).map(|i| a.value(i)).collect())
        .collect();
    let cells = scene.cell_count();
    let bar = super::progress_bar(cells, args.quiet, "cells");
    // Written beside the target and renamed, so that an interrupted run leaves no half file.
    let partial = args.out.with_extension("csv.partial");
    let file = std::fs::File::create(&partial)
        .with_context(|| format!("writing {}", partial.display()))?;
    let mut out = std::io::BufWriter::new(file);
    let names: Vec<&str> = scene.axes.iter().map(|a| a.joint.as_str()).collect();
    writeln!(out, "time,{},cell", names.join(","))?;
    let mut end = 0.0;
    let mut rows = 0u64;
    sweep_profile(&values, &timing, &mut |t, p, cell| -> std::io::Result<()> {
        write!(out, "{t}")?;
        for v in p {
            write!(out, ",{v}")?;
        }
        match cell {
            Some(c) => {
                if c % 65_536 == 0 {
                    bar.set_position(c);
                }
                writeln!(out, ",{c}")?
            }
            None => writeln!(out, ",")?,
        }
        end = t;
        rows += 1;
        Ok(())
    })
    .with_context(|| format!("writing {}", partial.display()))?;
    out.flush()?;
    drop(out);
    std::fs::rename(&partial, &args.out)
        .with_context(|| format!("writing {}", args.out.display()))?;
    bar.finish_and_clear();
    println!(
        "wrote {}: {cells} cells, {rows} rows, {:.1} s ({})",
        args.out.display(),
        end + args.dwell,
        if args.smooth {
            "smoothing on: every move rest to rest"
        } else {
            "smoothing off: the nested loops as they are"
        }
    );
    Ok(ExitCode::SUCCESS)
}
