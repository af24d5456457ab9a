use super::{MethodArgs, SceneArgs};
use crate::collision::Oracle;
use crate::scene::read_path;
use crate::verify::verify;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct Args {
    /// The task file.
    task: PathBuf,
    /// The path: a CSV with one configuration per row (axis values in task units), optionally
    /// after a first time or length column, as `cspace plan --out` writes it.
    path: PathBuf,
    /// Largest motion of any axis between two checked configurations (task units; by
    /// default a tenth of each axis's grid step).
    #[arg(long)]
    resolution: Option<f64>,
    /// The distance measured [default: surface, the exact clearance].
    #[command(flatten)]
    method: MethodArgs,
    #[command(flatten)]
    scene: SceneArgs,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if let Some(r) = args.resolution {
        anyhow::ensure!(
            r.is_finite() && r > 0.0,
            "--resolution must be a positive step"
        );
    }
    // A coordination task's schedule (`cspace coordinate --out`'s schedule.csv) is a path
    // over every robot's joints, replayed at a tenth of a slot's move.
    let coordination = crate::coordinate::is_coordination(&crate::files::read_text(&args.task)?)
        .then(|| crate::coordinate::Coordination::load(&args.task, &args.scene.options()))
        .transpose()?;
    let scene = match &coordination {
        Some(c) => c.scene.clone(),
        None => args.scene.load(&args.task)?,
    };
    let resolution = match (args.resolution, &coordination) {
        (Some(r), _) => vec![r; scene.axes().len()],
        (None, Some(c)) => crate::coordinate::replay_resolution(c),
        (None, None) => crate::verify::default_resolution(&scene),
    };
    let path = read_path(&args.path, &scene.axis_names())?.configs;
    for (k, c) in path.iter().enumerate() {
        scene.check_config(c, &format!("{} row {}", args.path.display(), k + 1))?;
    }
    let method = args.method.method_or(crate::verify::DEFAULT_METHOD)?;
    let Some(c) = verify(&Oracle::new(scene.clone(), method), &path, &resolution)? else {
        anyhow::bail!(
            "{}: the path has no configuration with a checked pair",
            args.path.display()
        );
    };
    println!(
        "{} configurations checked ({} method, at most {} between them)",
        c.samples,
        method.name(),
        match args.resolution {
            Some(r) => format!("{r} per axis"),
            None if coordination.is_some() => "a tenth of a slot's move per axis".into(),
            None => "a tenth of a grid step per axis".into(),
        }
    );
    println!(
        "minimum clearance {:.4} mm between {} and {}, {:.2} segments along the path, at {:?}",
        c.distance * 1e3,
        c.a,
        c.b,
        c.along,
        c.config
    );
    if c.safe {
        println!(
            "safe: the clearance stays above the safe distance of {} mm",
            scene.safe_distance() * 1e3
        );
        Ok(ExitCode::SUCCESS)
    } else {
        eprintln!(
            "error: the path comes within the safe distance of {} mm",
            scene.safe_distance() * 1e3
        );
        Ok(ExitCode::FAILURE)
    }
}
