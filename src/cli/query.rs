use super::SceneArgs;
use cspace::collision::{QueryReport, ReferenceEngine, Variant};
use cspace::scene::{parse_config, read_configs, LoadOptions, Scene};
use rayon::prelude::*;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
#[command(group(clap::ArgGroup::new("input").required(true).args(["config", "configs"])))]
pub struct Args {
    /// The task file.
    task: PathBuf,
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
    #[command(flatten)]
    scene: SceneArgs,
}

#[derive(Clone, Copy, PartialEq, clap::ValueEnum)]
enum Format {
    Json,
    Csv,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let options = LoadOptions {
        package_paths: args.scene.package_paths,
        steps: None,
    };
    let scene = Scene::load(&args.task, &options)?;
    let (configs, single) = match (&args.config, &args.configs) {
        (Some(c), _) => (vec![parse_config(c, "--config")?], true),
        (None, Some(path)) => (read_configs(path)?, false),
        (None, None) => unreachable!("clap requires one of them"),
    };
    for (k, c) in configs.iter().enumerate() {
        let location = match &args.configs {
            Some(p) => format!("{} configuration {}", p.display(), k + 1),
            None => "--config".into(),
        };
        scene.check_config(c, &location)?;
    }
    let variant = if args.paper_literal {
        Variant::PaperLiteral
    } else {
        Variant::Corrected
    };
    let engine = ReferenceEngine::new(&scene, variant);
    let reports: Vec<QueryReport> = configs.par_iter().map(|c| engine.query(c)).collect();
    match args.format {
        Format::Json if single => println!("{}", serde_json::to_string_pretty(&reports[0])?),
        Format::Json => println!("{}", serde_json::to_string_pretty(&reports)?),
        Format::Csv => {
            let names: Vec<&str> = scene.axes.iter().map(|a| a.joint.as_str()).collect();
            println!("{}", QueryReport::csv_header(&names, &reports[0].pairs));
            for r in &reports {
                println!("{}", r.csv_row());
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}
