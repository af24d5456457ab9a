//! `cspace view`: a local web server for one page that explores a C-space (sections, the
//! robots posed, paths and their clearance), or that page exported as one self-contained
//! HTML file. The page (`viewer/`) and three.js are compiled into the binary: nothing is
//! fetched at run time. The server answers a fixed set of routes and nothing else, so no
//! request can reach a file; every answer to the page's questions comes from the library
//! (`explore`, `crate::section`, `planning`, `verify`).

use super::{MethodArgs, SceneArgs};
use crate::collision::{Oracle, Oracles};
use crate::cspace::section::Section;
use crate::cspace::{Meta, Regions};
use crate::plan::Neighbourhood;
use crate::planning::{self, CostKind, PlanRequest, PlanStatus, Planner, StoredGrid};
use crate::scene::describe::SceneDescription;
use crate::scene::{parse_config, read_path, Scene};
use crate::Method;
use anyhow::Context;
use serde_json::{json, Value};
use std::collections::BTreeMap;
use std::net::IpAddr;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Instant;

const PAGE: &str = include_str!("../../viewer/index.html");
const SCRIPT: &str = include_str!("../../viewer/viewer.js");
const THREE: &str = include_str!("../../viewer/three.min.js");
const ORBIT: &str = include_str!("../../viewer/OrbitControls.js");

/// The most cells a section answered on demand may have: its labels are sent as JSON.
const MAX_SECTION_CELLS: usize = 1 << 20;

/// Memory for a store's chunks during one A* request (MiB): the viewer serves a few at once,
/// so each keeps half of what a single `cspace plan` does.
const VIEW_CHUNK_CACHE_MIB: f64 = planning::DEFAULT_CHUNK_CACHE_MIB / 2.0;

#[derive(clap::Args)]
pub struct Args {
    /// The task file.
    task: PathBuf,
    /// A C-space computed for the task: sections are read from it (otherwise computed on
    /// demand from the task).
    #[arg(long)]
    cspace: Option<PathBuf>,
    /// A path (CSV, as `cspace plan --out` writes it) to draw and animate.
    #[arg(long)]
    path: Option<PathBuf>,
    /// Port to serve on (0: any free port).
    #[arg(long, default_value = "8000")]
    port: u16,
    /// Address to bind to. The default serves this machine only.
    #[arg(long, default_value = "127.0.0.1")]
    bind: IpAddr,
    /// Open the page in the system's browser (xdg-open).
    #[arg(long)]
    open: bool,
    /// Write the page as one self-contained HTML file (the sections of --sections, the
    /// path and its clearance embedded; no server) instead of serving it.
    #[arg(long)]
    export: Option<PathBuf>,
    /// For --export: the sections to embed, as pairs of 1-based axes separated by `:`,
    /// e.g. 1,3:2,4. By default the first two axes.
    #[arg(long)]
    sections: Option<String>,
    /// The configuration shown first (task units, on the grid). By default the path's
    /// start, or every axis at its first value.
    #[arg(long, allow_hyphen_values = true)]
    at: Option<String>,
    /// For a coordination task: the plan `cspace coordinate --out` wrote, whose schedule the
    /// page plays and whose coordination diagrams and timeline it shows (without it, the
    /// task is coordinated when the server starts).
    #[arg(long)]
    plan: Option<PathBuf>,
    /// How distances are measured when no C-space is given (with --cspace, its method).
    #[command(flatten)]
    method: MethodArgs,
    #[command(flatten)]
    scene: SceneArgs,
}

/// Everything the server answers from, loaded and checked once.
struct Viewer {
    scene: Arc<Scene>,
    /// The oracle of the C-space's method (or `--method`'s), for sections and cells.
    oracle: Arc<Oracle>,
    /// Every method's oracle, built when first asked for: plans and verification.
    oracles: Oracles,
    stored: Option<crate::store::Opened>,
    /// Names the pairs blocking the cells of a stored C-space without factors.
    naming: Option<Arc<Oracle>>,
    /// The page's data: the scene, the axes, the path with its clearance, the start cell.
    data: Value,
    /// The plans running for the page, by the token it gave them, so that another request
    /// can stop one (`/api/cancel`).
    running: Mutex<BTreeMap<String, Arc<AtomicBool>>>,
}

/// Plans that may run at once, each on one of the server's workers.
const MAX_RUNNING_PLANS: usize = 16;

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let coordination = if crate::coordinate::is_coordination(&crate::files::read_text(&args.task)?)
    {
        for (given, flag) in [
            (args.cspace.is_some(), "--cspace"),
            (args.path.is_some(), "--path"),
        ] {
            anyhow::ensure!(
                !given,
                "{flag}: a coordination task's page shows its schedule; give its plan with --plan (cspace coordinate --out)"
            );
        }
        Some(Coordinated::load(&args)?)
    } else {
        anyhow::ensure!(
            args.plan.is_none(),
            "--plan: {} is not a coordination task (its axes are joints, not paths)",
            args.task.display()
        );
        None
    };
    let stored = match &args.cspace {
        Some(file) => Some(crate::store::open(file)?),
        None => None,
    };
    let scene = match (&stored, &args.cspace, &coordination) {
        (_, _, Some(c)) => c.c.scene.clone(),
        (Some(c), Some(file), _) => args.scene.load_for(&args.task, c.meta(), file)?,
        _ => args.scene.load(&args.task)?,
    };
    let mut inputs = scene.input_files().to_vec();
    inputs.extend(args.cspace.clone());
    inputs.extend(args.path.clone());
    if let Some(c) = &coordination {
        inputs.extend(c.c.robots.iter().map(|r| r.file.clone()));
        inputs.extend(
            args.plan
                .iter()
                .map(|p| p.join(crate::coordinate::PLAN_FILE)),
        );
    }
    super::check_outputs(&[(args.export.as_deref(), "--export")], &inputs)?;
    // A coordination is decided by exact surfaces: its page measures as its plan did.
    let method = match (&stored, &coordination) {
        (Some(c), _) => stored_method(c.meta())?,
        (None, Some(_)) => args
            .method
            .given()?
            .unwrap_or(crate::verify::DEFAULT_METHOD),
        (None, None) => args.method.method()?,
    };
    let oracles = Oracles::new(scene.clone());
    let oracle = oracles.get(method, false);
    let naming = stored.as_ref().and_then(|c| {
        planning::BlockingPairs::with_oracles(c, Some(&scene), |_, _| oracle.clone())
            .naming_oracle()
            .cloned()
    });
    let path = match (&args.path, &coordination) {
        (_, Some(c)) => Some(c.rows.iter().map(|(_, q)| q.clone()).collect()),
        (Some(file), None) => {
            let configs = read_path(file, &scene.axis_names())?.configs;
            for (k, c) in configs.iter().enumerate() {
                scene.check_config(c, &format!("{} row {}", file.display(), k + 1))?;
            }
            anyhow::ensure!(
                !configs.is_empty(),
                "{}: the path has no configuration",
                file.display()
            );
            Some(configs)
        }
        (None, None) => None,
    };
    let at = match (&args.at, &path) {
        (Some(text), _) => {
            let config = parse_config(text, "--at")?;
            scene.check_config(&config, "--at")?;
            grid_cell(&scene, &config, "--at")?
        }
        (None, Some(path)) => nearest_cell(&scene, &path[0]),
        (None, None) => vec![0; scene.axes().len()],
    };
    let path_data = match (&path, &coordination) {
        (Some(p), Some(c)) => {
            let times: Vec<f64> = c.rows.iter().map(|(t, _)| *t).collect();
            let resolution = crate::coordinate::replay_resolution(&c.c);
            path_data(&oracle, &oracles, p, Some((&times, &resolution)))?
        }
        (Some(p), None) => path_data(&oracle, &oracles, p, None)?,
        (None, _) => Value::Null,
    };
    let data = json!({
        "title": args.task.display().to_string(),
        "axes": scene.axes(),
        "description": SceneDescription::of(&scene),
        "pairs": crate::explore::pair_names(&oracle),
        "moving": scene.bodies().iter().map(|b| b.is_moving()).collect::<Vec<_>>(),
        "safe_distance": scene.safe_distance(),
        "method": method.name(),
        "stored": stored.is_some(),
        "at": at,
        "path": path_data,
        "coordination": coordination.as_ref().map(Coordinated::page_data),
    });
    let viewer = Viewer {
        scene,
        oracle,
        oracles,
        stored,
        naming,
        data,
        running: Mutex::new(BTreeMap::new()),
    };
    if let Some(out) = &args.export {
        return export(&viewer, &args, out);
    }
    serve(viewer, &args)
}

/// The method a stored C-space was computed by.
fn stored_method(meta: &Meta) -> anyhow::Result<Method> {
    Method::from_name(&meta.method).ok_or_else(|| {
        anyhow::anyhow!(
            "the C-space's method `{}` is not one this version knows",
            meta.method
        )
    })
}

/// The grid cell of `config`, which must lie on the grid.
fn grid_cell(scene: &Scene, config: &[f64], location: &str) -> anyhow::Result<Vec<usize>> {
    config
        .iter()
        .zip(scene.axes())
        .map(|(&v, a)| {
            let k = a.index_of(v).with_context(|| {
                format!(
                    "{location}: {v} is not on axis {}'s grid ({} to {} by {})",
                    a.joint,
                    a.start,
                    a.value(a.count - 1),
                    a.step
                )
            })?;
            Ok(k)
        })
        .collect()
}

/// The grid cell nearest `config` (a path's configurations need not lie on the grid).
fn nearest_cell(scene: &Scene, config: &[f64]) -> Vec<usize> {
    config
        .iter()
        .zip(scene.axes())
        .map(|(&v, a)| a.nearest_index(v))
        .collect()
}

/// A path for the page: its clearance replayed at a tenth of each step by the verifying
/// method (the exact surfaces, as `cspace verify` and Python's `Scene.verify` verify it by
/// default: the viewer's point-cloud oracle took 5 s to trace an RRT-Connect path the CLI
/// plans in 0.1 s), with the time of every replayed sample at the axis speeds (the
/// library's, as `plan` takes them), each move at its slowest axis; and the path verified
/// (`clearance`).
/// A coordination task on the page: its robots, their plan (read or computed) and the
/// schedule's rows, which the page plays as its path.
struct Coordinated {
    c: crate::coordinate::Coordination,
    space: crate::coordinate::CoordinationSpace,
    schedule: crate::coordinate::Schedule,
    rows: Vec<(f64, Vec<f64>)>,
}

impl Coordinated {
    fn load(args: &Args) -> anyhow::Result<Coordinated> {
        use crate::coordinate::{self, ScheduleOutcome};
        let c = coordinate::Coordination::load(&args.task, &args.scene.options())?;
        let (space, schedule) = match &args.plan {
            Some(dir) => coordinate::read_plan(&c, dir)?,
            None => {
                eprintln!(
                    "coordinating {} (give --plan to show one computed before)",
                    args.task.display()
                );
                let report = coordinate::coordinate(&c)?;
                match report.outcome {
                    ScheduleOutcome::Found(s) => (report.space, s),
                    _ => anyhow::bail!(
                        "{}: no schedule (cspace coordinate says why): the page shows a schedule",
                        args.task.display()
                    ),
                }
            }
        };
        let rows = schedule.rows(&c);
        Ok(Coordinated {
            c,
            space,
            schedule,
            rows,
        })
    }

    /// What the page draws the coordination diagrams and the timeline from: per robot its
    /// axes and its configuration at each slot's middle, per robot pair the cells' blocking
    /// body pairs (the scene's pair index plus one, 0 free), the schedule and its waits.
    fn page_data(&self) -> Value {
        let c = &self.c;
        let robots: Vec<Value> = c
            .robots
            .iter()
            .map(|r| {
                let middles: Vec<Vec<f64>> = (0..r.slots)
                    .map(|p| r.at(r.slot_time(p as f64 + 0.5)))
                    .collect();
                json!({"name": r.name, "axes": r.axes, "slots": r.slots, "slot_configs": middles})
            })
            .collect();
        let pairs: Vec<Value> = self
            .space
            .pairs
            .iter()
            .zip(&self.space.labels)
            .map(|(((a, b), _), labels)| json!({"a": a, "b": b, "labels": labels}))
            .collect();
        json!({
            "dt": c.dt,
            "robots": robots,
            "pairs": pairs,
            "schedule": self.schedule.positions,
            "makespan": self.schedule.makespan(c),
            "sequential": c.robots.iter().map(|r| r.slots as f64 * c.dt).sum::<f64>(),
            "interlocks": crate::coordinate::interlocks(c, &self.space, &self.schedule),
        })
    }
}

/// The page's path: `path` replayed (at `given`'s resolution, else the default) with its
/// closest pair at each sample, timed at the axis speeds or at `given`'s row times.
fn path_data(
    oracle: &Oracle,
    oracles: &Oracles,
    path: &[Vec<f64>],
    given: Option<(&[f64], &[f64])>,
) -> crate::Result<Value> {
    let scene = oracle.scene();
    let resolution = match given {
        Some((_, r)) => r.to_vec(),
        None => crate::verify::default_resolution(scene),
    };
    let verifier = oracles.get(crate::verify::DEFAULT_METHOD, false);
    let trace = crate::verify::trace_closest(&verifier, path, &resolution)?;
    let times = match given {
        Some((t, _)) => t.to_vec(),
        None => {
            let (speeds, _) = planning::axis_speeds(scene, None);
            planning::time_path(scene, path, &speeds)?.times
        }
    };
    let at_time = |along: f64| {
        let k = (along.floor() as usize).min(times.len().saturating_sub(2));
        match (times.get(k), times.get(k + 1)) {
            (Some(a), Some(b)) => a + (b - a) * (along - k as f64),
            (Some(a), None) => *a,
            _ => 0.0,
        }
    };
    let sample_times: Vec<f64> = trace.along.iter().map(|&a| at_time(a)).collect();
    // The trace's own minimum: verifying replayed the path a second time.
    let clearance = crate::verify::clearance_of_closest(&trace, scene.safe_distance());
    Ok(json!({
        "configs": path,
        "along": trace.along,
        "times": sample_times,
        "samples": trace.configs,
        "min_distance": trace.distance,
        "min_pair": trace.pair,
        "clearance": clearance,
        "clearance_method": verifier.method().name(),
    }))
}

fn path_json(viewer: &Viewer, path: &[Vec<f64>]) -> crate::Result<Value> {
    path_data(&viewer.oracle, &viewer.oracles, path, None)
}

fn serve(viewer: Viewer, args: &Args) -> anyhow::Result<ExitCode> {
    let server = tiny_http::Server::http((args.bind, args.port))
        .map_err(|e| anyhow::anyhow!("cannot serve on {}:{}: {e}", args.bind, args.port))?;
    let address = server
        .server_addr()
        .to_ip()
        .context("the server has no IP address")?;
    let url = format!("http://{address}/");
    println!("serving {} at {url} (Ctrl-C stops)", args.task.display());
    if args.open {
        if let Err(e) = std::process::Command::new("xdg-open").arg(&url).spawn() {
            eprintln!("warning: could not open a browser ({e}); open {url} yourself");
        }
    }
    let server = Arc::new(server);
    let viewer = Arc::new(viewer);
    // A few workers, so that a long section does not hold up a hover; the library's own
    // work runs on rayon's pool.
    let workers: Vec<_> = (0..4)
        .map(|_| {
            let (server, viewer) = (server.clone(), viewer.clone());
            std::thread::spawn(move || {
                for request in server.incoming_requests() {
                    respond(&viewer, request);
                }
            })
        })
        .collect();
    for w in workers {
        let _ = w.join();
    }
    Ok(ExitCode::SUCCESS)
}

/// An answer: status, content type, body.
type Reply = (u16, &'static str, Vec<u8>);

fn respond(viewer: &Viewer, request: tiny_http::Request) {
    let (status, kind, body) = if *request.method() != tiny_http::Method::Get {
        error(405, "only GET is served")
    } else {
        route(viewer, request.url())
    };
    let header = tiny_http::Header::from_bytes(&b"Content-Type"[..], kind.as_bytes())
        .expect("a static header is valid");
    let response = tiny_http::Response::from_data(body)
        .with_status_code(status)
        .with_header(header);
    // A page closed mid-answer is not the server's failure.
    let _ = request.respond(response);
}

fn route(viewer: &Viewer, url: &str) -> Reply {
    let (path, query) = url.split_once('?').unwrap_or((url, ""));
    let text = |kind, body: &str| (200, kind, body.as_bytes().to_vec());
    match path {
        "/" | "/index.html" => text("text/html; charset=utf-8", PAGE),
        "/viewer.js" => text("text/javascript; charset=utf-8", SCRIPT),
        "/three.min.js" => text("text/javascript; charset=utf-8", THREE),
        "/OrbitControls.js" => text("text/javascript; charset=utf-8", ORBIT),
        "/api/scene" => json_reply(Ok(viewer.data.clone())),
        "/api/section" => json_reply(section(viewer, query)),
        "/api/cell" => json_reply(cell(viewer, query)),
        "/api/plan" => json_reply(plan(viewer, query)),
        "/api/cancel" => json_reply(cancel(viewer, query)),
        _ => error(404, &format!("{path}: not served here")),
    }
}

fn json_reply(answer: anyhow::Result<Value>) -> Reply {
    match answer {
        Ok(v) => (200, "application/json", v.to_string().into_bytes()),
        Err(e) => error(400, &format!("{e:#}")),
    }
}

fn error(status: u16, message: &str) -> Reply {
    (
        status,
        "application/json",
        json!({ "error": message }).to_string().into_bytes(),
    )
}

/// The value of `name` in a query string (`a=1&b=2`).
fn parameter<'q>(query: &'q str, name: &str) -> anyhow::Result<&'q str> {
    query
        .split('&')
        .filter_map(|kv| kv.split_once('='))
        .find(|(k, _)| *k == name)
        .map(|(_, v)| v)
        .with_context(|| format!("the request gives no `{name}`"))
}

/// `1,2,3` into numbers.
fn indices(text: &str, name: &str) -> anyhow::Result<Vec<usize>> {
    text.split(',')
        .map(|v| {
            v.parse()
                .with_context(|| format!("{name}: `{v}` is not a grid index"))
        })
        .collect()
}

/// A grid cell of the request, checked against the grid.
fn cell_of(viewer: &Viewer, query: &str, name: &str) -> anyhow::Result<Vec<usize>> {
    let cell = indices(parameter(query, name)?, name)?;
    let axes = viewer.scene.axes();
    anyhow::ensure!(
        cell.len() == axes.len() && cell.iter().zip(axes).all(|(&i, a)| i < a.count),
        "{name}: cell {cell:?} is off the grid ({} axes of {:?} cells)",
        axes.len(),
        axes.iter().map(|a| a.count).collect::<Vec<_>>()
    );
    Ok(cell)
}

fn section(viewer: &Viewer, query: &str) -> anyhow::Result<Value> {
    let axes = indices(parameter(query, "axes")?, "axes")?;
    let at = cell_of(viewer, query, "at")?;
    let clock = Instant::now();
    let section = section_at(viewer, &axes, &at)?;
    Ok(json!({
        "axes": section.axes,
        "shape": section.shape,
        "labels": section.labels,
        "names": section.names,
        "at": section.at,
        "seconds": clock.elapsed().as_secs_f64(),
    }))
}

fn section_at(viewer: &Viewer, axes: &[usize], at: &[usize]) -> anyhow::Result<Section> {
    let grid = crate::grid::GridShape {
        counts: viewer.scene.axes().iter().map(|a| a.count).collect(),
        wraps: viewer.scene.axes().iter().map(|a| a.wraps).collect(),
    };
    crate::explore::check_section(&grid, axes, at)?;
    anyhow::ensure!(axes.len() == 2, "axes: a section has two axes");
    let cells = grid.over(axes).cells();
    anyhow::ensure!(
        cells <= MAX_SECTION_CELLS,
        "a section of {cells} cells is more than the {MAX_SECTION_CELLS} served"
    );
    Ok(match &viewer.stored {
        Some(c) => crate::explore::stored_section(c, viewer.naming.as_deref(), axes, at)?,
        None => crate::explore::section(&viewer.oracle, axes, at)?,
    })
}

fn cell(viewer: &Viewer, query: &str) -> anyhow::Result<Value> {
    let at = cell_of(viewer, query, "at")?;
    let config: Vec<f64> = at
        .iter()
        .zip(viewer.scene.axes())
        .map(|(&i, a)| a.value(i))
        .collect();
    let clock = Instant::now();
    let state = crate::explore::config_state(&viewer.oracle, &config)?;
    let occupied = match &viewer.stored {
        Some(c) => crate::cspace::regions::occupied(c, &at)?,
        None => state.pairs.iter().any(|p| p.blocking),
    };
    let mut answer = serde_json::to_value(&state)?;
    answer["occupied"] = json!(occupied);
    // Each body's pose in the world (row-major 4 x 4), against which the page's own forward
    // kinematics can be checked.
    let poses = viewer.scene.link_poses(&config);
    answer["poses"] = json!(viewer
        .scene
        .bodies()
        .iter()
        .map(|b| glam::DMat4::from(poses[b.link])
            .transpose()
            .to_cols_array_2d())
        .collect::<Vec<_>>());
    answer["seconds"] = json!(clock.elapsed().as_secs_f64());
    Ok(answer)
}

/// A plan between two cells: the request's settings by the library's names
/// ([`crate::planning::Setting::name`]), each a query parameter (`planner=rrt-connect`,
/// `seed=5`, `order=1,2:3,4`, `speeds=1,2,1,2`), planned by the library as the CLI's `plan`
/// and Python's `Scene.plan` plan it.
fn plan(viewer: &Viewer, query: &str) -> anyhow::Result<Value> {
    let scene = &viewer.scene;
    let values = |name: &str| -> anyhow::Result<Vec<f64>> {
        let cell = cell_of(viewer, query, name)?;
        Ok(cell
            .iter()
            .zip(scene.axes())
            .map(|(&i, a)| a.value(i))
            .collect())
    };
    let request = plan_request(query, values("start")?, values("goal")?)?;
    let grid = viewer.stored.as_ref().map(StoredGrid::from);
    let outcome = match parameter(query, "request") {
        Ok(token) => {
            let token = plan_token(token)?;
            let stop = Arc::new(AtomicBool::new(false));
            {
                let mut running = viewer.running.lock().unwrap_or_else(|e| e.into_inner());
                if running.contains_key(&token) {
                    anyhow::bail!("request: a plan `{token}` is running already");
                }
                if running.len() >= MAX_RUNNING_PLANS {
                    anyhow::bail!(
                        "{MAX_RUNNING_PLANS} plans are running: cancel one or wait for it"
                    );
                }
                running.insert(token.clone(), stop.clone());
            }
            let outcome = planning::plan_until(&viewer.oracles, grid, &request, Some(stop));
            viewer
                .running
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .remove(&token);
            match outcome {
                Err(crate::Error::Interrupted) => return Ok(json!({ "cancelled": true })),
                other => other?,
            }
        }
        Err(_) => planning::plan(&viewer.oracles, grid, &request)?,
    };
    if let Some(e) = outcome.refusal(&request) {
        return Err(e.into());
    }
    if outcome.status != PlanStatus::Found {
        anyhow::bail!("no path: {}", outcome.status.name());
    }
    let mut answer = path_json(viewer, &outcome.path)?;
    answer["seconds"] = json!(outcome.seconds);
    answer["status"] = json!(outcome.status.name());
    Ok(answer)
}

/// A plan's token as the page gives it: at most 64 letters, digits, `-` or `_`.
fn plan_token(token: &str) -> anyhow::Result<String> {
    if token.is_empty()
        || token.len() > 64
        || !token
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
    {
        anyhow::bail!("request: `{token}` is not a token (1 to 64 letters, digits, - or _)");
    }
    Ok(token.into())
}

/// Stops the running plan of the token `request`; whether one was running.
fn cancel(viewer: &Viewer, query: &str) -> anyhow::Result<Value> {
    let token = plan_token(parameter(query, "request")?)?;
    let running = viewer.running.lock().unwrap_or_else(|e| e.into_inner());
    let found = running.get(&token);
    if let Some(stop) = found {
        stop.store(true, Ordering::Relaxed);
    }
    Ok(json!({ "cancelled": found.is_some() }))
}

/// The plan request of a query's parameters, parsed as the library names them.
fn plan_request(query: &str, start: Vec<f64>, goal: Vec<f64>) -> anyhow::Result<PlanRequest> {
    let text = |name: &str| parameter(query, name).ok();
    let number = |name: &str| -> anyhow::Result<Option<f64>> {
        text(name)
            .map(|v| {
                v.parse()
                    .with_context(|| format!("{name}: `{v}` is not a number"))
            })
            .transpose()
    };
    let count = |name: &str| -> anyhow::Result<Option<usize>> {
        text(name)
            .map(|v| {
                v.parse()
                    .with_context(|| format!("{name}: `{v}` is not a count"))
            })
            .transpose()
    };
    let method = match text("method") {
        None => None,
        Some("point-cloud") => Some(Method::PointCloud),
        Some("surface") => Some(Method::Surface { solid: false }),
        Some("surface-solid") => Some(Method::Surface { solid: true }),
        Some(other) => {
            anyhow::bail!("method: `{other}`: give point-cloud, surface or surface-solid")
        }
    };
    Ok(PlanRequest {
        start,
        goal,
        more_goals: Vec::new(),
        planner: match text("planner") {
            Some(name) => Planner::from_name(name)?,
            None => Planner::default(),
        },
        method,
        order: text("order").map(planning::parse_order).transpose()?,
        neighbourhood: match text("neighbourhood") {
            None => None,
            Some("full") => Some(Neighbourhood::Full),
            Some("axis") => Some(Neighbourhood::AxisAligned),
            Some(other) => anyhow::bail!("neighbourhood: `{other}`: give full or axis"),
        },
        cost: match text("cost") {
            None => None,
            Some("time") => Some(CostKind::Time),
            Some("euclidean") => Some(CostKind::Euclidean),
            Some(other) => anyhow::bail!("cost: `{other}`: give time or euclidean"),
        },
        speeds: text("speeds")
            .map(|v| parse_config(v, "speeds"))
            .transpose()?,
        seed: text("seed")
            .map(|v| {
                v.parse()
                    .with_context(|| format!("seed: `{v}` is not a whole number"))
            })
            .transpose()?,
        seeds: count("seeds")?,
        max_iterations: count("max_iterations")?,
        extend: number("extend")?,
        shortcut: count("shortcut")?,
        max_cells: count("max_cells")?,
        time_limit: number("time_limit")?,
        memory_limit: number("memory_limit")?,
        chunk_cache: Some(number("chunk_cache")?.unwrap_or(VIEW_CHUNK_CACHE_MIB)),
    })
}

/// `1,3:2,4` into 0-based axis pairs.
fn parse_sections(text: &str, axes: usize) -> anyhow::Result<Vec<Vec<usize>>> {
    text.split(':')
        .map(|pair| {
            let picked: Vec<usize> = pair
                .split(',')
                .map(|v| {
                    let k: usize = v
                        .trim()
                        .parse()
                        .with_context(|| format!("--sections: `{v}` is not an axis number"))?;
                    anyhow::ensure!(
                        (1..=axes).contains(&k),
                        "--sections: axis {k} does not exist (1 to {axes})"
                    );
                    Ok(k - 1)
                })
                .collect::<anyhow::Result<_>>()?;
            anyhow::ensure!(
                picked.len() == 2 && picked[0] != picked[1],
                "--sections: `{pair}`: give two different axes, e.g. 1,3"
            );
            Ok(picked)
        })
        .collect()
}

/// The page with its data and scripts inlined: it opens from a file, with no server and no
/// network.
fn export(viewer: &Viewer, args: &Args, out: &std::path::Path) -> anyhow::Result<ExitCode> {
    let n = viewer.scene.axes().len();
    anyhow::ensure!(n >= 2, "a section needs two axes; the task has {n}");
    let sections = parse_sections(args.sections.as_deref().unwrap_or("1,2"), n)?;
    let at: Vec<usize> = serde_json::from_value(viewer.data["at"].clone())?;
    let embedded: Vec<Value> = sections
        .iter()
        .map(|axes| {
            let s = section_at(viewer, axes, &at)?;
            Ok(json!({
                "axes": s.axes,
                "shape": s.shape,
                "labels": s.labels,
                "names": s.names,
                "at": at,
            }))
        })
        .collect::<anyhow::Result<_>>()?;
    let mut data = viewer.data.clone();
    data["sections"] = json!(embedded);
    // `</` cannot end the script element from inside the data.
    let data = data.to_string().replace("</", "<\\/");
    let inline = |code: &str| {
        format!(
            "<script>\n{}\n</script>",
            code.replace("</script", "<\\/script")
        )
    };
    let page = PAGE
        .replace("<script src=\"three.min.js\"></script>", &inline(THREE))
        .replace("<script src=\"OrbitControls.js\"></script>", &inline(ORBIT))
        .replace(
            "<script src=\"viewer.js\"></script>",
            &format!(
                "<script>window.CSPACE_DATA = {data};</script>\n{}",
                inline(SCRIPT)
            ),
        );
    std::fs::write(out, page).with_context(|| format!("writing {}", out.display()))?;
    println!(
        "wrote {}: {} section(s), {}",
        out.display(),
        sections.len(),
        if viewer.data["path"].is_null() {
            "no path".to_string()
        } else {
            "the path and its clearance".to_string()
        }
    );
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sections_parse_into_axis_pairs() {
        assert_eq!(parse_sections("1,3:2,4", 4).unwrap(), [[0, 2], [1, 3]]);
        for bad in ["1", "1,1", "1,5", "a,2", "1,2,3"] {
            assert!(parse_sections(bad, 4).is_err(), "{bad}");
        }
    }

    #[test]
    fn parameters_are_found_by_name() {
        assert_eq!(parameter("axes=0,2&at=1,2", "at").unwrap(), "1,2");
        assert!(parameter("axes=0,2", "at").is_err());
        assert_eq!(indices("3,4", "at").unwrap(), [3, 4]);
        assert!(indices("3,-4", "at").is_err());
        assert!(indices("", "at").is_err());
    }
}
