use super::section_args::{parse_at, parse_axes};
use super::{MethodArgs, SceneArgs};
use crate::collision::Oracle;
use crate::cspace::Regions;
use crate::explore::stored_section;
use crate::planning::BlockingPairs;
use crate::render::{
    profile_plot, render_scene, render_slice, render_volume_sheet, trace_plot, BodyStyle,
    SliceOptions, SliceStyle, View, VolumeOptions,
};
use crate::scene::{parse_config, read_path, read_rows};
use crate::store::Opened;
use crate::Method;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;

#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    what: What,
}

#[derive(clap::Subcommand)]
enum What {
    /// A 2-D section of a C-space: cells coloured by the pair that blocks them.
    Slice(SliceArgs),
    /// A 3-D section as shaded voxels, or a sheet of them.
    Volume(VolumeArgs),
    /// The bodies at a configuration from four viewpoints, the closest pair marked.
    Scene(SceneRenderArgs),
    /// Each pair's clearance along a path over time.
    Clearance(ClearanceArgs),
    /// A motion profile (`cspace plan --profile`): positions over time.
    Profile(ProfileArgs),
    /// A coordination (`cspace coordinate --out PLAN`): a robot pair's coordination
    /// diagram, or the timeline of every robot.
    Coordination(CoordinationArgs),
}

#[derive(clap::Args)]
struct CoordinationArgs {
    /// The coordination task.
    task: PathBuf,
    /// The directory `cspace coordinate --out` wrote.
    #[arg(long)]
    plan: PathBuf,
    /// The robot pair whose diagram to draw, e.g. a,b (their path files' stems); without
    /// it, the timeline.
    #[arg(long)]
    pair: Option<String>,
    /// The picture (.png or .svg).
    #[arg(long)]
    out: PathBuf,
    #[command(flatten)]
    scene: SceneArgs,
}

#[derive(clap::Args)]
struct SliceArgs {
    /// The C-space file.
    cspace: PathBuf,
    /// The section's two axes (1-based), the first as x (or angle), e.g. 1,2.
    #[arg(long)]
    axes: String,
    /// Grid values of the other axes, e.g. 3=160,4=16.
    #[arg(long, default_value = "", allow_hyphen_values = true)]
    at: String,
    /// A path to draw (CSV as `cspace plan --out` writes it).
    #[arg(long)]
    path: Option<PathBuf>,
    /// Circular when the first axis wraps (auto), or forced either way.
    #[arg(long, value_enum, default_value = "auto")]
    style: StyleArg,
    /// The picture (.png or .svg).
    #[arg(long)]
    out: PathBuf,
    #[command(flatten)]
    naming: Naming,
}

/// How the cells of a C-space without factors get their pairs.
#[derive(clap::Args)]
struct Naming {
    /// With a C-space without factors (`--occupancy-only`, the reference engine): the task
    /// it was computed for, on which the fast engine finds the pair blocking each cell
    /// (otherwise such cells are drawn occupied, without a pair).
    #[arg(long, value_name = "TASK")]
    task: Option<PathBuf>,
    #[command(flatten)]
    scene: SceneArgs,
}

impl Naming {
    /// The oracle naming the pairs of `source` (the C-space `file`), when a task is given
    /// and the file has no factors.
    fn oracle(&self, source: &Opened, file: &Path) -> anyhow::Result<Option<Arc<Oracle>>> {
        let Some(task) = &self.task else {
            return Ok(None);
        };
        let scene = self.scene.load_for(task, source.meta(), file)?;
        Ok(BlockingPairs::new(source, Some(&scene))
            .naming_oracle()
            .cloned())
    }
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum StyleArg {
    Auto,
    Rectangular,
    Circular,
}

#[derive(clap::Args)]
struct VolumeArgs {
    /// The C-space file.
    cspace: PathBuf,
    /// The section's three axes (1-based); the third is drawn vertical.
    #[arg(long)]
    axes: String,
    /// Grid values of the other axes, e.g. 4=-10.
    #[arg(long, default_value = "", allow_hyphen_values = true)]
    at: String,
    /// A sheet: one section per value of one held axis, e.g. 4=-10,0,10,20.
    #[arg(long, allow_hyphen_values = true)]
    grid: Option<String>,
    /// Viewpoint: degrees about the vertical axis.
    #[arg(long, default_value = "-60", allow_hyphen_values = true)]
    azimuth: f64,
    /// Viewpoint: degrees above the plane of the first two axes.
    #[arg(long, default_value = "30", allow_hyphen_values = true)]
    elevation: f64,
    /// The picture (.png).
    #[arg(long)]
    out: PathBuf,
    #[command(flatten)]
    naming: Naming,
}

#[derive(clap::Args)]
struct SceneRenderArgs {
    /// The task file.
    task: PathBuf,
    /// The configuration (task units).
    #[arg(long, allow_hyphen_values = true)]
    config: String,
    /// Draw the collision surfaces instead of the point clouds.
    #[arg(long)]
    meshes: bool,
    /// The picture (.png).
    #[arg(long)]
    out: PathBuf,
    #[command(flatten)]
    scene: SceneArgs,
}

#[derive(clap::Args)]
struct ClearanceArgs {
    /// The task file.
    task: PathBuf,
    /// The path (CSV as `cspace plan --out` writes it; its time column is the x axis).
    path: PathBuf,
    /// Largest motion of any axis between samples (task units; by default a tenth of each
    /// axis's grid step).
    #[arg(long)]
    resolution: Option<f64>,
    /// The picture (.png or .svg).
    #[arg(long)]
    out: PathBuf,
    #[command(flatten)]
    method: MethodArgs,
    #[command(flatten)]
    scene: SceneArgs,
}

#[derive(clap::Args)]
struct ProfileArgs {
    /// The profile CSV (time, absolute positions, incremental positions).
    profile: PathBuf,
    /// The positions' unit, for the axis label.
    #[arg(long, default_value = "deg")]
    unit: String,
    /// The picture (.png or .svg).
    #[arg(long)]
    out: PathBuf,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    match args.what {
        What::Slice(a) => slice(a),
        What::Volume(a) => volume(a),
        What::Scene(a) => scene(a),
        What::Clearance(a) => clearance(a),
        What::Profile(a) => profile(a),
        What::Coordination(a) => coordination(a),
    }?;
    Ok(ExitCode::SUCCESS)
}

fn coordination(a: CoordinationArgs) -> anyhow::Result<()> {
    let c = crate::coordinate::Coordination::load(&a.task, &a.scene.options())?;
    let mut inputs = c.scene.input_files().to_vec();
    inputs.push(a.task.clone());
    inputs.extend(c.robots.iter().map(|r| r.file.clone()));
    inputs.push(a.plan.join(crate::coordinate::PLAN_FILE));
    super::check_outputs(&[(Some(&a.out), "--out")], &inputs)?;
    let (space, schedule) = crate::coordinate::read_plan(&c, &a.plan)?;
    match &a.pair {
        Some(text) => {
            let robot = |name: &str| {
                c.robots.iter().position(|r| r.name == name).ok_or_else(|| {
                    let names: Vec<&str> = c.robots.iter().map(|r| r.name.as_str()).collect();
                    anyhow::anyhow!(
                        "--pair {text}: no robot {name:?}; the task's robots are {}",
                        names.join(", ")
                    )
                })
            };
            let (first, second) = text
                .split_once(',')
                .ok_or_else(|| anyhow::anyhow!("--pair {text}: give two robots, e.g. a,b"))?;
            let (ra, rb) = (robot(first.trim())?, robot(second.trim())?);
            anyhow::ensure!(ra != rb, "--pair {text}: give two different robots");
            crate::render::coordination_diagram(&c, &space, &schedule, ra, rb, &a.out)?;
        }
        None => {
            let locks = crate::coordinate::interlocks(&c, &space, &schedule);
            crate::render::timeline(&c, &schedule, &locks, &a.out)?;
        }
    }
    println!("wrote {}", a.out.display());
    Ok(())
}

fn slice(a: SliceArgs) -> anyhow::Result<()> {
    let mut inputs = vec![a.cspace.clone()];
    inputs.extend(a.path.clone());
    inputs.extend(a.naming.task.clone());
    super::check_outputs(&[(Some(&a.out), "--out")], &inputs)?;
    let source = crate::store::open(&a.cspace)?;
    let axes = &source.meta().axes;
    let free = parse_axes(&a.axes, axes, 2)?;
    let at = parse_at(&a.at, axes, &free)?;
    let naming = a.naming.oracle(&source, &a.cspace)?;
    let section = stored_section(&source, naming.as_deref(), &free, &at)?;
    let path = match &a.path {
        Some(p) => {
            let names: Vec<&str> = axes.iter().map(|a| a.joint.as_str()).collect();
            read_path(p, &names)?.configs
        }
        None => Vec::new(),
    };
    let style = match a.style {
        StyleArg::Auto => SliceStyle::Auto,
        StyleArg::Rectangular => SliceStyle::Rectangular,
        StyleArg::Circular => SliceStyle::Circular,
    };
    render_slice(
        source.meta(),
        &section,
        style,
        &SliceOptions { path, title: None },
        &a.out,
    )?;
    println!("wrote {}", a.out.display());
    Ok(())
}

fn volume(a: VolumeArgs) -> anyhow::Result<()> {
    for (flag, v) in [("--azimuth", a.azimuth), ("--elevation", a.elevation)] {
        anyhow::ensure!(
            v.is_finite() && v.abs() <= 360.0,
            "{flag} {v}: give an angle in degrees within ±360"
        );
    }
    let mut inputs = vec![a.cspace.clone()];
    inputs.extend(a.naming.task.clone());
    super::check_outputs(&[(Some(&a.out), "--out")], &inputs)?;
    let source = crate::store::open(&a.cspace)?;
    let axes = &source.meta().axes;
    let free = parse_axes(&a.axes, axes, 3)?;
    let naming = a.naming.oracle(&source, &a.cspace)?;
    let ats: Vec<String> = match &a.grid {
        None => vec![a.at.clone()],
        Some(grid) => {
            let (k, values) = grid
                .split_once('=')
                .ok_or_else(|| anyhow::anyhow!("--grid: write axis=v1,v2,..., e.g. 4=-10,0,10"))?;
            parse_config(values, "--grid")?
                .iter()
                .map(|v| {
                    if a.at.is_empty() {
                        format!("{k}={v}")
                    } else {
                        format!("{},{k}={v}", a.at)
                    }
                })
                .collect()
        }
    };
    let sections = ats
        .iter()
        .map(|at| {
            stored_section(
                &source,
                naming.as_deref(),
                &free,
                &parse_at(at, axes, &free)?,
            )
        })
        .collect::<crate::Result<Vec<_>>>()?;
    let options = VolumeOptions {
        azimuth: a.azimuth,
        elevation: a.elevation,
    };
    render_volume_sheet(source.meta(), &sections, &options, &a.out)?;
    println!("wrote {}", a.out.display());
    Ok(())
}

fn scene(a: SceneRenderArgs) -> anyhow::Result<()> {
    let scene = a.scene.load(&a.task)?;
    super::check_outputs(&[(Some(&a.out), "--out")], scene.input_files())?;
    let config = parse_config(&a.config, "--config")?;
    scene.check_config(&config, "--config")?;
    let style = if a.meshes {
        BodyStyle::Meshes
    } else {
        BodyStyle::Points
    };
    let oracle = Oracle::new(scene, Method::PointCloud);
    let closest = render_scene(&oracle, &config, &View::STANDARD, style, &a.out)?;
    match closest {
        Some(c) => println!(
            "wrote {}: closest pair {}-{} at {:.2} mm",
            a.out.display(),
            c.a,
            c.b,
            c.distance * 1e3
        ),
        None => println!("wrote {}", a.out.display()),
    }
    Ok(())
}

fn clearance(a: ClearanceArgs) -> anyhow::Result<()> {
    let scene = a.scene.load(&a.task)?;
    let mut inputs = scene.input_files().to_vec();
    inputs.push(a.path.clone());
    super::check_outputs(&[(Some(&a.out), "--out")], &inputs)?;
    let method = a.method.method()?;
    let crate::scene::PathFile {
        times,
        configs: path,
    } = read_path(&a.path, &scene.axis_names())?;
    for (k, c) in path.iter().enumerate() {
        scene.check_config(c, &format!("{} row {}", a.path.display(), k + 1))?;
    }
    if let Some(r) = a.resolution {
        anyhow::ensure!(
            r.is_finite() && r > 0.0,
            "--resolution must be a positive step"
        );
    }
    let resolution: Vec<f64> = scene
        .axes()
        .iter()
        .map(|x| a.resolution.unwrap_or(x.step / 10.0))
        .collect();
    let trace = crate::verify::trace(&Oracle::new(scene.clone(), method), &path, &resolution)?;
    trace_plot(&trace, times.as_deref(), scene.safe_distance(), &a.out)?;
    println!(
        "wrote {}: {} samples, {} pairs ({} method)",
        a.out.display(),
        trace.along.len(),
        trace.pairs.len(),
        method.name()
    );
    Ok(())
}

fn profile(a: ProfileArgs) -> anyhow::Result<()> {
    super::check_outputs(&[(Some(&a.out), "--out")], std::slice::from_ref(&a.profile))?;
    let (header, rows) = read_rows(&a.profile)?;
    let absolute: Vec<String> = header
        .iter()
        .skip(1)
        .filter(|h| !h.ends_with("_incremental"))
        .cloned()
        .collect();
    anyhow::ensure!(
        header.first().is_some_and(|h| h == "time") && !absolute.is_empty(),
        "{}: not a profile (a header `time,<axes>,<axes>_incremental` as `cspace plan --profile` writes)",
        a.profile.display()
    );
    let n = absolute.len();
    let times: Vec<f64> = rows.iter().map(|r| r[0]).collect();
    let positions: Vec<Vec<f64>> = rows.iter().map(|r| r[1..=n].to_vec()).collect();
    profile_plot(&times, &positions, &absolute, &a.unit, &a.out)?;
    println!("wrote {}", a.out.display());
    Ok(())
}
