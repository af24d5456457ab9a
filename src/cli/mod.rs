//! Command-line parsing and one file per subcommand. Glue only: every decision a library user
//! would need lives in the library. Compiled into the library (feature `cli`) so that the
//! binary and the Python package's console script run the same command line; only
//! `main` is for them.
#![allow(missing_docs)]

mod bench;
mod bench_plan;
mod collision_matrix;
mod compare;
mod compare_spacing;
mod compute;
mod coordinate;
mod example;
mod export;
mod info;
mod plan;
mod query;
mod render;
mod reproduce;
mod section_args;
mod store;
mod study;
mod sweep_profile;
mod verify;
mod view;
mod xacro;

use crate::Setting;
use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;

#[derive(Parser)]
#[command(
    name = "cspace",
    version,
    about = "Configuration spaces of robots that share a workspace"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Write a built-in example scene (URDF, STL meshes, task.toml).
    Example(example::Args),
    /// Compute the C-space of a task into an .npz file.
    Compute(compute::Args),
    /// Describe a C-space file (.npz) or a task (.toml): axes, bodies, point counts, pairs.
    Info(info::Args),
    /// Per-pair minimum distances and collision flags at configurations.
    Query(query::Args),
    /// Export the occupancy grid of an .npz file.
    Export(export::Args),
    /// Robots on their own paths: the coordination space, the fewest-slot schedule (each
    /// robot moving forward or waiting), its interlocks, verified by exact replay.
    Coordinate(coordinate::Args),
    /// Plan a path between two configurations: A* on a computed C-space, or RRT-Connect,
    /// RRT* or PRM over the continuous ranges with certified motions.
    Plan(Box<plan::Args>),
    /// Replay a path at fine resolution and report its smallest clearance.
    Verify(verify::Args),
    /// Pictures: C-space slices and volumes, the scene, clearance and profile plots.
    Render(render::Args),
    /// Explore a C-space in the browser: sections, the robots posed, paths and their
    /// clearance, served on this machine (or exported as one HTML file).
    View(view::Args),
    /// The paper's case study end to end at full density, as a report with figures.
    Reproduce(reproduce::Args),
    /// Write the grid sweep (the paper's nested loops) as time-domain position profiles.
    SweepProfile(sweep_profile::Args),
    /// Time the engines side by side on a task, then the fast engine at full density.
    Bench(bench::Args),
    /// Time the planners on a task: A* on the full grid, the 2-D + 2-D decomposition, and
    /// each continuous planner over many seeds.
    BenchPlan(bench_plan::Args),
    /// Where two C-space files over the same grid differ, and which pairs make the difference.
    Compare(compare::Args),
    /// Print the URDF (or SRDF) a xacro file expands to.
    Xacro(xacro::Args),
    /// Which pairs need no checking (adjacent, colliding by default, always, never), as MoveIt's
    /// Setup Assistant finds them, written as an SRDF.
    CollisionMatrix(collision_matrix::Args),
    /// Point-cloud C-spaces at several spacings, each against the surface C-space.
    CompareSpacing(compare_spacing::Args),
}

/// Options shared by the commands that load a task.
#[derive(clap::Args)]
struct SceneArgs {
    /// Directory searched for `package://` URIs (repeatable); ROS_PACKAGE_PATH is searched after.
    #[arg(long = "package-path", value_name = "DIR")]
    package_paths: Vec<PathBuf>,
    /// The most points the point clouds may have (default: what half the free memory holds).
    #[arg(long, value_name = "N")]
    max_points: Option<u64>,
    /// An argument of a xacro robot, `name=value` (repeatable; over the task's `xacro_args`).
    #[arg(long = "xacro-arg", value_name = "NAME=VALUE", value_parser = parse_xacro_arg)]
    xacro_args: Vec<(String, String)>,
}

fn parse_xacro_arg(text: &str) -> Result<(String, String), String> {
    let (k, v) = text
        .split_once(":=")
        .or_else(|| text.split_once('='))
        .ok_or_else(|| format!("`{text}`: write name=value"))?;
    let k = k.trim();
    if k.is_empty() {
        return Err(format!("`{text}`: the name is empty"));
    }
    Ok((k.to_string(), v.to_string()))
}

impl SceneArgs {
    /// Loads `task` as written (its own steps and spacing), shared so that engines and
    /// oracles can hold it.
    fn load(&self, task: &std::path::Path) -> crate::Result<Arc<crate::scene::Scene>> {
        let scene = crate::scene::Scene::load(task, &self.options())?;
        warn_skipped_srdf(&scene);
        Ok(Arc::new(scene))
    }

    /// Loads `task` for the C-space `file` whose metadata is `meta`, at its steps and point
    /// spacing (see [`crate::planning::load_for_cspace`]).
    fn load_for(
        &self,
        task: &std::path::Path,
        meta: &crate::cspace::Meta,
        file: &std::path::Path,
    ) -> crate::Result<Arc<crate::scene::Scene>> {
        crate::planning::load_for_cspace(task, &self.options(), meta, file).map(Arc::new)
    }

    fn options(&self) -> crate::scene::LoadOptions {
        crate::scene::LoadOptions {
            package_paths: self.package_paths.clone(),
            max_points: self.max_points,
            xacro_args: self.xacro_args.clone(),
            ..Default::default()
        }
    }
}

/// The flag of each library setting that is one, in one table: a setting is the flag of the
/// same name (`max_iterations` is `--max-iterations`) but for these, and the settings no
/// command takes as a flag keep their name in messages.
const RENAMED_FLAGS: &[(Setting, &str)] =
    &[(Setting::Steps, "--step"), (Setting::Speeds, "--speed")];
const NOT_FLAGS: &[Setting] = &[
    Setting::Unit,
    Setting::Axes,
    Setting::Region,
    Setting::Npy,
    Setting::Factor,
];

/// The flag of `setting`, or its name where no command takes it as a flag.
fn flag(setting: Setting) -> String {
    match RENAMED_FLAGS.iter().find(|(s, _)| *s == setting) {
        Some((_, flag)) => (*flag).into(),
        None if NOT_FLAGS.contains(&setting) => setting.name().into(),
        None => format!("--{}", setting.name().replace('_', "-")),
    }
}

/// Says on stderr which SRDF entries were skipped for naming links the robot lacks.
/// A named state's check as `info` and the warnings say it.
fn state_verdict(verdict: &crate::collision::StateVerdict) -> String {
    use crate::collision::StateVerdict;
    match verdict {
        StateVerdict::Free => "free".into(),
        StateVerdict::Colliding(pairs) => {
            let pairs: Vec<String> = pairs.iter().map(ToString::to_string).collect();
            format!("IN COLLISION: {}", pairs.join(", "))
        }
        StateVerdict::UnknownJoints(joints) => format!(
            "not checked: it names joints the robot lacks ({})",
            joints.join(", ")
        ),
    }
}

/// Warns of each SRDF named state in collision, by `method`.
fn warn_colliding_states(scene: &std::sync::Arc<crate::scene::Scene>, method: crate::Method) {
    if scene.named_states().is_empty() {
        return;
    }
    let oracle = crate::collision::Oracle::new(scene.clone(), method);
    for (name, verdict) in oracle.check_named_states() {
        if let crate::collision::StateVerdict::Colliding(_) = verdict {
            eprintln!("warning: SRDF state `{name}`: {}", state_verdict(&verdict));
        }
    }
}

fn warn_skipped_srdf(scene: &crate::scene::Scene) {
    let skipped = &scene.srdf().skipped;
    if !skipped.is_empty() {
        eprintln!(
            "warning: {} SRDF entries name links the robot lacks and were skipped (as MoveIt \
             skips them): {}{}",
            skipped.len(),
            skipped
                .iter()
                .take(4)
                .cloned()
                .collect::<Vec<_>>()
                .join(", "),
            if skipped.len() > 4 {
                ", ... (`cspace info` lists them)"
            } else {
                ""
            }
        );
    }
}

/// A library error as the command line says it: the setting, the configuration or the task
/// field at fault by its flag, and the planning limits its message names by their flags.
/// A location that is no flag of the command (`path row 3`) is left as it is.
fn with_flags(e: crate::Error) -> anyhow::Error {
    let located = |name: String| match name.as_str() {
        "start" | "goal" => format!("--{name}"),
        _ => name,
    };
    match e {
        crate::Error::Setting { setting, message } => {
            let message = crate::planning::PLAN_SETTINGS
                .iter()
                .filter(|s| s.name().contains('_'))
                .fold(message, |m, &s| m.replace(s.name(), &flag(s)));
            anyhow::anyhow!("{}: {message}", flag(setting))
        }
        crate::Error::Config { location, message } => crate::Error::Config {
            location: located(location),
            message,
        }
        .into(),
        crate::Error::Blocked {
            location,
            shown,
            pairs,
        } => crate::Error::Blocked {
            location: located(location),
            shown,
            pairs,
        }
        .into(),
        crate::Error::TaskField {
            path,
            field,
            message,
        } if field == Setting::Steps.name() => crate::Error::TaskField {
            path,
            field: flag(Setting::Steps),
            message,
        }
        .into(),
        e => e.into(),
    }
}

/// How pair distances are measured, shared by the commands that measure them. Each command
/// takes its default from the library (`ComputeOptions`'s for a C-space, the planners' and
/// the verifier's for motions and paths).
#[derive(clap::Args)]
struct MethodArgs {
    /// The distance measured: between the point clouds (the paper's first way) or between
    /// the collision surfaces (its second way) [default: the command's, see its help].
    #[arg(long, value_enum)]
    method: Option<MethodArg>,
    /// With the surface method, a body wholly inside a closed other collides too.
    #[arg(long)]
    solid: bool,
}

#[derive(Clone, Copy, PartialEq, clap::ValueEnum)]
enum MethodArg {
    PointCloud,
    Surface,
}

impl MethodArgs {
    /// The method given, `None` when neither flag is.
    fn given(&self) -> anyhow::Result<Option<crate::Method>> {
        match (self.method, self.solid) {
            (Some(MethodArg::PointCloud), true) => {
                anyhow::bail!("--solid goes with --method surface: point clouds are already solid or hollow by their sampling")
            }
            (Some(MethodArg::PointCloud), false) => Ok(Some(crate::Method::PointCloud)),
            (Some(MethodArg::Surface), solid) | (None, solid @ true) => {
                Ok(Some(crate::Method::Surface { solid }))
            }
            (None, false) => Ok(None),
        }
    }

    /// The method given, or `default`; `--solid` alone is the solid surfaces where the
    /// default is a surface method, and refused where it is the point clouds.
    fn method_or(&self, default: crate::Method) -> anyhow::Result<crate::Method> {
        if self.method.is_none() && self.solid && default == crate::Method::PointCloud {
            anyhow::bail!("--solid goes with --method surface: this command measures point clouds by default, which are already solid or hollow by their sampling");
        }
        Ok(self.given()?.unwrap_or(default))
    }

    /// The method of a C-space: given, or `ComputeOptions`'s default.
    fn method(&self) -> anyhow::Result<crate::Method> {
        self.method_or(crate::ComputeOptions::default().method)
    }
}

/// Refuses, before any work, outputs that are inputs, that are each other, or whose
/// directory is missing or read-only. `outputs` pairs each path with the flag naming it.
fn check_outputs(
    outputs: &[(Option<&std::path::Path>, &str)],
    inputs: &[PathBuf],
) -> crate::Result<()> {
    let mut earlier: Vec<PathBuf> = inputs.to_vec();
    for &(path, flag) in outputs {
        let Some(path) = path else { continue };
        crate::files::check_output(path, flag, &earlier)?;
        earlier.push(path.to_path_buf());
    }
    Ok(())
}

/// One positive value per axis from `text`: one value for all axes, or one each.
fn per_axis(text: &str, what: &str, axes: usize) -> anyhow::Result<Vec<f64>> {
    let v = crate::scene::parse_config(text, what)?;
    let v = match v.len() {
        1 => vec![v[0]; axes],
        k if k == axes => v,
        k => anyhow::bail!("{what}: give one value or {axes} (one per axis), not {k}"),
    };
    anyhow::ensure!(
        v.iter().all(|x| x.is_finite() && *x > 0.0),
        "{what}: give positive values"
    );
    Ok(v)
}

/// A progress bar on stderr (hidden with `quiet` or when stderr is not a terminal).
fn progress_bar(len: u64, quiet: bool, what: &'static str) -> indicatif::ProgressBar {
    use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
    let bar = if quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::stderr())
    };
    bar.set_style(
        ProgressStyle::with_template(
            "{elapsed_precise} [{bar:40}] {human_pos}/{human_len} {msg}, {per_sec:0}, ETA {eta}",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    bar.set_message(what);
    bar
}

/// The command line, with a negative number taken as a flag's value wherever one is expected,
/// so that `--time-limit -5` is refused by the flag's own check, not as an unknown argument.
fn command_line(args: Vec<String>) -> Cli {
    fn negatives(command: clap::Command) -> clap::Command {
        command
            .allow_negative_numbers(true)
            .mut_subcommands(negatives)
    }
    let matches = negatives(Cli::command()).get_matches_from(args);
    Cli::from_arg_matches(&matches).unwrap_or_else(|e| e.exit())
}

/// The command line run on `args` (the program's name first), as the `cspace` binary runs
/// it: errors printed as `error: ...` with exit status 1, clap's usage errors with 2.
pub fn main(args: Vec<String>) -> ExitCode {
    // Rust ignores SIGPIPE, so that `cspace info F.npz | head -1` made every print panic
    // once the reader had gone; the default action ends the process quietly, as Unix tools do.
    #[cfg(unix)]
    // SAFETY: restoring a signal's default disposition, before the command starts any thread.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    // SIGINT and SIGTERM: temporaries being written are removed, so that an interrupted
    // command leaves nothing behind; finished checkpoints stay for the next run.
    let _ = ctrlc::set_handler(|| {
        crate::files::remove_temporaries();
        eprintln!("interrupted");
        std::process::exit(130);
    });
    match run(args) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn run(args: Vec<String>) -> anyhow::Result<ExitCode> {
    match command_line(args).command {
        Command::Example(a) => example::run(a),
        Command::Compute(a) => compute::run(a),
        Command::Info(a) => info::run(a),
        Command::Query(a) => query::run(a),
        Command::Export(a) => export::run(a),
        Command::Coordinate(a) => coordinate::run(a),
        Command::Plan(a) => plan::run(*a),
        Command::Verify(a) => verify::run(a),
        Command::SweepProfile(a) => sweep_profile::run(a),
        Command::Render(a) => render::run(a),
        Command::View(a) => view::run(a),
        Command::Reproduce(a) => reproduce::run(a),
        Command::Bench(a) => bench::run(a),
        Command::BenchPlan(a) => bench_plan::run(a),
        Command::Compare(a) => compare::run(a),
        Command::Xacro(a) => xacro::run(a),
        Command::CollisionMatrix(a) => collision_matrix::run(a),
        Command::CompareSpacing(a) => compare_spacing::run(a),
    }
}
