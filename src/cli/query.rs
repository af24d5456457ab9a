use super::{MethodArgs, SceneArgs};
use crate::collision::{QueryReport, Variant};
use crate::cspace::Regions;
use crate::planning::BlockingPairs;
use crate::scene::{parse_config, read_configs};
use anyhow::Context;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
#[command(group(clap::ArgGroup::new("input").required(true).args(["config", "configs"])))]
pub struct Args {
    /// The task file, or a C-space file (.npz) whose stored cells and factors are read.
    file: PathBuf,
    /// One configuration: axis values in task order and task units, e.g. 40,-10,160,16.
    #[arg(long, allow_hyphen_values = true)]
    config: Option<String>,
    /// A CSV file with one configuration per row (header optional).
    #[arg(long)]
    configs: Option<PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value = "json")]
    format: Format,
    /// Flag collisions with the paper's CheckLap as printed.
    #[arg(long)]
    paper_literal: bool,
    /// List only the pairs that collide (with a stored C-space: from its factors; a Zarr
    /// store's are read only with this flag, a chunk of every factor per configuration, and
    /// are otherwise `null`).
    #[arg(long)]
    blocking: bool,
    /// With a stored C-space without factors (`--occupancy-only`, the reference engine): the
    /// task it was computed for, on which the fast engine names the pairs of `--blocking`.
    #[arg(long, value_name = "TASK", requires = "blocking")]
    task: Option<PathBuf>,
    #[command(flatten)]
    method: MethodArgs,
    #[command(flatten)]
    scene: SceneArgs,
}

#[derive(Clone, Copy, PartialEq, clap::ValueEnum)]
enum Format {
    Json,
    Csv,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let single = args.config.is_some();
    if args
        .file
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("npz"))
        || crate::store::is_zarr(&args.file)
    {
        return stored(&args, single);
    }
    if args.task.is_some() {
        anyhow::bail!(
            "--task names the task of a stored C-space; {} is read as a task file already",
            args.file.display()
        );
    }
    let scene = args.scene.load(&args.file)?;
    let configs = configurations(&args, &scene.axis_names())?;
    let checked = match &args.configs {
        Some(p) => configs.iter().enumerate().try_for_each(|(k, c)| {
            scene.check_config(c, &format!("{} configuration {}", p.display(), k + 1))
        }),
        None => configs
            .iter()
            .try_for_each(|c| scene.check_config(c, "--config")),
    };
    checked?;
    let variant = if args.paper_literal {
        Variant::PaperLiteral
    } else {
        Variant::Corrected
    };
    // The exact surfaces by default, as `verify` and `plan` check (see
    // `verify::DEFAULT_METHOD`); `--paper-literal` is the point clouds' CheckLap.
    let method = if args.paper_literal && args.method.given()?.is_none() {
        crate::Method::PointCloud
    } else {
        args.method.method_or(crate::verify::DEFAULT_METHOD)?
    };
    let mut reports = crate::query(&scene, method, variant, &configs, None)?;
    if args.blocking {
        if args.format == Format::Csv {
            anyhow::bail!("--blocking lists pairs, which the CSV's fixed columns cannot: use JSON");
        }
        for r in &mut reports {
            r.pairs.retain(|p| p.collision);
        }
    }
    match args.format {
        Format::Json if single => println!("{}", serde_json::to_string_pretty(&reports[0])?),
        Format::Json => println!("{}", serde_json::to_string_pretty(&reports)?),
        Format::Csv => {
            let names: Vec<&str> = scene.axes().iter().map(|a| a.joint.as_str()).collect();
            println!("{}", QueryReport::csv_header(&names, &reports[0].pairs));
            for r in &reports {
                println!("{}", r.csv_row());
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// The configurations asked for, over the axes named `axes`.
fn configurations(args: &Args, axes: &[&str]) -> crate::Result<Vec<Vec<f64>>> {
    match (&args.config, &args.configs) {
        (Some(c), _) => Ok(vec![parse_config(c, "--config")?]),
        (None, Some(path)) => read_configs(path, axes),
        (None, None) => unreachable!("clap requires one of them"),
    }
}

/// Reads cells of a stored C-space: whether each configuration's cell is occupied and which
/// pairs block it.
fn stored(args: &Args, single: bool) -> anyhow::Result<ExitCode> {
    let source = crate::store::open(&args.file)?;
    let meta = source.meta();
    let names: Vec<&str> = meta.axes.iter().map(|a| a.joint.as_str()).collect();
    let configs = configurations(args, &names)?;
    let scene = match &args.task {
        Some(task) => Some(args.scene.load_for(task, meta, &args.file)?),
        None => None,
    };
    let namer = BlockingPairs::new(&source, scene.as_ref());
    if args.blocking && !namer.can_name() {
        if args.task.is_some() && crate::Method::from_name(&meta.method).is_none() {
            anyhow::bail!(
                "{}: its method `{}` is not one this version knows",
                args.file.display(),
                meta.method
            );
        }
        if meta.variant == Variant::PaperLiteral.name() {
            anyhow::bail!(
                "{} holds no pair factors and was computed with the paper's CheckLap as \
                 printed, which the fast engine does not reproduce: query the task file with \
                 --paper-literal",
                args.file.display()
            );
        }
        anyhow::bail!(
            "{} holds no pair factors (engine `{}`{}): give --task TASK, the task it was \
             computed for, to have the fast engine name the pairs, or query the task file",
            args.file.display(),
            meta.engine,
            if meta.engine == "fast" {
                ", --occupancy-only"
            } else {
                ""
            }
        );
    }
    let store = matches!(source, crate::store::Opened::Store(_));
    let mut rows = Vec::new();
    for (k, c) in configs.iter().enumerate() {
        let location = match &args.configs {
            Some(p) => format!("{} configuration {}", p.display(), k + 1),
            None => "--config".into(),
        };
        for v in c {
            anyhow::ensure!(v.is_finite(), "{location}: {v} is not a finite number");
        }
        let index = meta.cell_of(c, &location)?;
        let (collision, blocking) = if (store && !args.blocking) || !namer.can_name() {
            (crate::cspace::regions::occupied(&source, &index)?, None)
        } else {
            let (collision, by) = namer
                .at(&index)
                .with_context(|| format!("reading {} at {location}", args.file.display()))?;
            let pairs: Vec<serde_json::Value> = by
                .iter()
                .map(|p| serde_json::json!({"a": p.a, "b": p.b}))
                .collect();
            (collision, Some(pairs))
        };
        rows.push(serde_json::json!({
            "config": c,
            "collision": collision,
            "blocking": blocking,
        }));
    }
    match args.format {
        Format::Json if single => println!("{}", serde_json::to_string_pretty(&rows[0])?),
        Format::Json => println!("{}", serde_json::to_string_pretty(&rows)?),
        Format::Csv => {
            println!("{},collision,blocking", names.join(","));
            for (row, c) in rows.iter().zip(&configs) {
                let values: Vec<String> = c.iter().map(|v| v.to_string()).collect();
                let blocking: Vec<String> = row["blocking"]
                    .as_array()
                    .into_iter()
                    .flatten()
                    .map(|p| {
                        format!(
                            "{}--{}",
                            p["a"].as_str().unwrap_or(""),
                            p["b"].as_str().unwrap_or("")
                        )
                    })
                    .collect();
                println!(
                    "{},{},{}",
                    values.join(","),
                    u8::from(row["collision"] == true),
                    blocking.join(" ")
                );
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}
