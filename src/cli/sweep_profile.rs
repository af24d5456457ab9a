use super::SceneArgs;
use crate::profile::{sweep_profile, SweepTiming};
use anyhow::Context;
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
    /// With --smooth: speed limit (task units per second; one or one per axis). By default
    /// the joints' velocity limits (task `joint_limits` file, else URDF) when every axis has
    /// one, otherwise 20.
    #[arg(long)]
    max_speed: Option<String>,
    /// With --smooth: acceleration limit (task units per second squared; one or one per
    /// axis). By default the task's `joint_limits` file's when every axis has one, otherwise 40.
    #[arg(long)]
    max_accel: Option<String>,
    /// With --smooth: sample interval during moves (s).
    #[arg(long, default_value = "0.05")]
    dt: f64,
    /// The most bytes the CSV may take (default 16 GiB, and never more than the disk's free
    /// space): a larger sweep is refused before writing, or stopped and removed if its moves
    /// turn out longer than estimated.
    #[arg(long, value_name = "BYTES")]
    max_bytes: Option<u64>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    #[command(flatten)]
    scene: SceneArgs,
}

/// The flag's values, else the description's limits when every axis has one, else `fallback`.
fn limit_or(
    flag: &Option<String>,
    name: &str,
    limits: &[Option<f64>],
    fallback: f64,
) -> anyhow::Result<Vec<f64>> {
    Ok(
        match (flag, limits.iter().copied().collect::<Option<Vec<f64>>>()) {
            (Some(text), _) => super::per_axis(text, name, limits.len())?,
            (None, Some(v)) => v,
            (None, None) => vec![fallback; limits.len()],
        },
    )
}

/// Writes the grid sweep as a profile. Long because it is the command's script: each flag
/// checked and defaulted in turn, then the profile streamed.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    anyhow::ensure!(
        args.dwell.is_finite() && args.dwell >= 0.0,
        "--dwell must be zero or more seconds"
    );
    let scene = args.scene.load(&args.task)?;
    super::check_outputs(&[(Some(&args.out), "--out")], scene.input_files())?;
    let n = scene.axes().len();
    let timing = if args.smooth {
        anyhow::ensure!(
            args.dt.is_finite() && args.dt > 0.0,
            "--dt must be positive"
        );
        SweepTiming::Smooth {
            dwell: args.dwell,
            speeds: limit_or(
                &args.max_speed,
                "--max-speed",
                scene.axis_velocities(),
                20.0,
            )?,
            accels: limit_or(
                &args.max_accel,
                "--max-accel",
                scene.axis_accelerations(),
                40.0,
            )?,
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
        .axes()
        .iter()
        .map(|a| (0..a.count).map(|i| a.value(i)).collect())
        .collect();
    let cells = scene.cell_count();
    // At least one row a cell, each at least a digit and a comma per column.
    let at_least = cells.saturating_mul(2 * (n as u64 + 2));
    let free = crate::files::free_disk_space(&args.out);
    let limit = args
        .max_bytes
        .unwrap_or(16 << 30)
        .min(free.unwrap_or(u64::MAX));
    if at_least > limit {
        return Err(crate::Error::TooLarge {
            what: format!("the sweep profile of {cells} cells"),
            estimate: format!("at least {at_least} bytes of CSV"),
            limit: format!(
                "{limit} bytes ({})",
                if free.is_some_and(|f| f == limit) {
                    "the free space on the output's disk"
                } else {
                    "--max-bytes, default 16 GiB"
                }
            ),
            advice: "coarsen the grid with larger steps, or raise --max-bytes".into(),
        }
        .into());
    }
    let bar = super::progress_bar(cells, args.quiet, "cells");
    // Written beside the target and renamed, so that an interrupted run leaves no half file.
    let mut partial = crate::files::Temporary::create(&args.out, "partial")?;
    let mut out = std::io::BufWriter::new(partial.file());
    let names: Vec<&str> = scene.axes().iter().map(|a| a.joint.as_str()).collect();
    writeln!(out, "time,{},cell", names.join(","))?;
    let mut end = 0.0;
    let mut rows = 0u64;
    let mut written = 0u64;
    sweep_profile(&values, &timing, &mut |t, p, cell| -> anyhow::Result<()> {
        let mut line = t.to_string();
        for v in p {
            line += &format!(",{v}");
        }
        match cell {
            Some(c) => {
                if c % 65_536 == 0 {
                    bar.set_position(c);
                }
                line += &format!(",{c}\n");
            }
            None => line += ",\n",
        }
        written += line.len() as u64;
        if written > limit {
            anyhow::bail!(
                "the profile grew past {limit} bytes after {rows} rows and was removed; \
                 raise --max-bytes or coarsen the grid"
            );
        }
        out.write_all(line.as_bytes())?;
        end = t;
        rows += 1;
        Ok(())
    })
    .with_context(|| format!("writing {}", args.out.display()))?;
    out.flush()?;
    drop(out);
    partial.commit()?;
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
