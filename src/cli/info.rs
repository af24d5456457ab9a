use super::SceneArgs;
use crate::cspace::regions::Checked;
use crate::cspace::Meta;
use crate::cspace::Regions;
use crate::scene::{Scene, SkipReason};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct Args {
    /// A C-space file (.npz or a Zarr store, read a chunk at a time and checked) or a task
    /// file (.toml).
    file: PathBuf,
    /// With a task: print the scene as JSON (joints, axes' grid values, every body's shapes,
    /// the checked pairs; metres and radians), for other programs.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    scene: SceneArgs,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let is_npz = args
        .file
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("npz"))
        || crate::store::is_zarr(&args.file);
    if is_npz {
        if args.json {
            anyhow::bail!(
                "--json describes a task's scene; {} is a C-space file",
                args.file.display()
            );
        }
        let source = crate::store::open(&args.file)?;
        let bar = super::progress_bar(0, source.blocks().len() < 64, "checking");
        let checked = crate::cspace::regions::check(&source, &args.file, &|done, of| {
            bar.set_length(of as u64);
            bar.set_position(done as u64)
        })?;
        bar.finish_and_clear();
        print_cspace(source.meta(), checked);
    } else if args.json {
        let scene = args.scene.load(&args.file)?;
        let description = crate::scene::describe::SceneDescription::of(&scene);
        println!("{}", serde_json::to_string(&description)?);
    } else {
        let scene = args.scene.load(&args.file)?;
        print_task(&scene);
        print_named_states(&scene);
    }
    Ok(ExitCode::SUCCESS)
}

/// The SRDF's named states, each checked by the exact surfaces: MoveIt users take them as
/// starts, and one in collision is a plan that cannot begin.
fn print_named_states(scene: &std::sync::Arc<Scene>) {
    if scene.named_states().is_empty() {
        return;
    }
    let oracle = crate::collision::Oracle::new(scene.clone(), crate::verify::DEFAULT_METHOD);
    println!("SRDF named states (checked by the exact surfaces, the checked pairs):");
    for (name, verdict) in oracle.check_named_states() {
        println!("  {name:<14} {}", super::state_verdict(&verdict));
    }
}

fn print_axes<'a>(axes: impl Iterator<Item = &'a crate::scene::GridAxis>) {
    println!("axes:");
    for (k, a) in axes.enumerate() {
        let unit = a.unit.name();
        println!(
            "  {}: {:<14} {}:{}:{} {unit}, {} values{}",
            k + 1,
            a.joint,
            a.start,
            a.step,
            a.value(a.count - 1),
            a.count,
            if a.wraps { ", wraps around" } else { "" }
        );
    }
}

/// Prints a C-space's metadata and what reading it all counted.
fn print_cspace(m: &Meta, checked: Checked) {
    let Checked { cells, occupied } = checked;
    println!("C-space of `{}` from {}", m.robot, m.task);
    print_axes(m.axes.iter());
    println!(
        "cells: {cells} ({}), occupied {occupied} ({:.2}%)",
        m.axes
            .iter()
            .map(|a| a.count)
            .map(|n| n.to_string())
            .collect::<Vec<_>>()
            .join(" x "),
        100.0 * occupied as f64 / cells.max(1) as f64
    );
    println!(
        "method: {} ({} sampling), engine {}, CheckLap {}",
        m.method, m.sampling, m.engine, m.variant
    );
    println!(
        "safe distance {} m, point spacing {} m",
        m.safe_distance, m.point_spacing
    );
    println!("bodies:");
    for b in &m.bodies {
        println!(
            "  {:<10} {:>7} points  {}",
            b.name,
            b.points,
            if b.moving { "moving" } else { "fixed" }
        );
    }
    println!(
        "pairs checked ({}): {}",
        m.pairs.len(),
        m.pairs
            .iter()
            .map(|[a, b]| format!("{a}-{b}"))
            .collect::<Vec<_>>()
            .join(" ")
    );
    if !m.factors.is_empty() {
        println!("pair factors (which pair blocks which cells):");
        for f in &m.factors {
            let axes: Vec<String> = f.axes.iter().map(|&k| (k + 1).to_string()).collect();
            let cells: usize = f.axes.iter().map(|&k| m.axes[k].count).product();
            println!(
                "  {:<10} {:<10} axes {:<8} {:>9} of {:>9} cells occupied",
                f.a,
                f.b,
                axes.join(","),
                f.occupied_cells,
                cells
            );
        }
    } else if m.stats.is_some() && !m.pairs.is_empty() {
        println!(
            "no pair factors (computed with --occupancy-only): `query --blocking` and `compare` \
             get no pairs from it, --reuse nothing"
        );
    }
    if let Some(s) = &m.stats {
        println!(
            "fast engine: {} exact checks over {} factor cells, {} boxes certified{}",
            s.exact_checks,
            s.factor_cells,
            s.certified_boxes,
            if s.reused_factors.is_empty() {
                String::new()
            } else {
                format!(", {} factors reused", s.reused_factors.len())
            }
        );
    }
    println!(
        "computed by cspace {}, input hash {}",
        m.cspace_version, m.input_hash
    );
}

fn print_task(s: &Scene) {
    println!(
        "task {} (robot `{}`)",
        s.task_path().display(),
        s.robot_name()
    );
    print_axes(s.axes().iter());
    println!(
        "cells: {} ({}), occupancy array {} bytes",
        s.cell_count(),
        s.shape()
            .iter()
            .map(|n| n.to_string())
            .collect::<Vec<_>>()
            .join(" x "),
        s.cell_count()
    );
    println!(
        "safe distance {} m, point spacing {} m ({} sampling)",
        s.safe_distance(),
        s.point_spacing(),
        s.sampling().name()
    );
    println!("bodies:");
    for b in s.bodies() {
        let axes: Vec<String> = b.axes.iter().map(|&a| (a + 1).to_string()).collect();
        println!(
            "  {:<10} {:>7} points  {:<6} {}",
            b.name,
            b.points.len(),
            if b.is_moving() { "moving" } else { "fixed" },
            if axes.is_empty() {
                String::new()
            } else {
                format!("by axes {}", axes.join(","))
            }
        );
    }
    println!("pairs checked ({}):", s.pairs().len());
    for p in s.pairs() {
        let axes: Vec<String> = p.axes.iter().map(|&a| (a + 1).to_string()).collect();
        println!(
            "  {:<10} {:<10} depends on axes {}",
            s.bodies()[p.a].name,
            s.bodies()[p.b].name,
            axes.join(",")
        );
    }
    let count = |r: SkipReason| s.skipped().iter().filter(|(_, _, x)| *x == r).count();
    println!(
        "pairs skipped: {} adjacent, {} disabled, {} that no axis moves apart",
        count(SkipReason::Adjacent),
        count(SkipReason::Disabled),
        count(SkipReason::Static)
    );
    for &(a, b, reason) in s.skipped() {
        println!(
            "  {:<14} {:<14} {}",
            s.bodies()[a].name,
            s.bodies()[b].name,
            match reason {
                SkipReason::Adjacent =>
                    "adjacent (joined by a joint; links without geometry seen through)",
                SkipReason::Disabled => "disabled (task file or SRDF)",
                SkipReason::Static => "no axis moves them apart",
            }
        );
    }
    if !s.srdf().ignored.is_empty() {
        let ignored: Vec<String> = s
            .srdf()
            .ignored
            .iter()
            .map(|(tag, n)| format!("<{tag}> x{n}"))
            .collect();
        println!(
            "SRDF elements that do not bear on collision, ignored: {}",
            ignored.join(", ")
        );
    }
    if !s.srdf().skipped.is_empty() {
        println!(
            "SRDF entries naming links the robot lacks, skipped: {}",
            s.srdf().skipped.join(", ")
        );
    }
    for [name, kind, child] in &s.srdf().virtual_joints {
        println!(
            "SRDF virtual joint `{name}` ({kind}) to `{child}`: the root stays where the URDF \
             puts it"
        );
    }
}
