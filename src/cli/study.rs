//! The paper's case study end to end: the example built, its C-space computed both ways and
//! compared across spacings, the paper's path planned (2-D + 2-D and n-D, on the plain and
//! the motion-certified C-space), verified, every figure rendered, and a report written
//! (`README.md` with the pictures and tables). Also the comparison of the two ways across
//! spacings on its own ([`spacing_rows`]), which `cspace compare-spacing` prints.

use crate::collision::Oracles;
use crate::cspace::{compare, CSpace, Comparison};
use crate::planning::{self, PlanRequest, PlanStatus, Planner, StoredGrid};
use crate::profile::{path_csv, Profile};
use crate::render::{
    profile_plot, render_scene, render_slice, render_volume_sheet, trace_plot, BodyStyle, Section,
    SliceOptions, SliceStyle, View, VolumeOptions,
};
use crate::scene::example::{
    write_double_turret, GOAL, PAPER_HOURS_4D, PAPER_MINUTES_3D_POINTS, PAPER_MINUTES_3D_SURFACE,
    PAPER_POINTS, START,
};
use crate::scene::{LoadOptions, Scene};
use crate::verify::{clearance, trace, Trace};
use crate::{compute, ComputeOptions, Engine, Error, Method, Result};
use std::fmt::Write as _;
use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

/// One point spacing against the surface C-space.
#[derive(Debug, Clone)]
pub struct SpacingRow {
    /// d_m (mm).
    pub spacing_mm: f64,
    /// Points over all bodies.
    pub points: usize,
    /// Seconds to compute the point-cloud C-space.
    pub seconds: f64,
    /// Where it differs from the surface C-space (first = point cloud).
    pub comparison: Comparison,
}

/// Point-cloud C-spaces of the task at `task_path` at each spacing (mm; delta fixed), each
/// compared with `surface`.
pub fn spacing_rows(
    task_path: &Path,
    load: &LoadOptions,
    spacings_mm: &[f64],
    surface: &CSpace,
    threads: Option<usize>,
) -> Result<Vec<SpacingRow>> {
    spacings_mm
        .iter()
        .map(|&mm| {
            let scene = Arc::new(Scene::load(
                task_path,
                &LoadOptions {
                    point_spacing: Some(mm / 1e3),
                    ..load.clone()
                },
            )?);
            let started = Instant::now();
            let cloud = compute(&scene, &fast(Method::PointCloud, threads), &|_| {})?;
            Ok(SpacingRow {
                spacing_mm: mm,
                points: scene.bodies().iter().map(|b| b.points.len()).sum(),
                seconds: started.elapsed().as_secs_f64(),
                comparison: compare(&cloud, surface)?,
            })
        })
        .collect()
}

fn fast(method: Method, threads: Option<usize>) -> ComputeOptions<'static> {
    ComputeOptions {
        method,
        threads,
        ..ComputeOptions::default()
    }
}

/// What `reproduce` runs.
#[derive(Debug, Clone)]
pub struct ReproduceOptions {
    /// Point spacings (mm) compared with the surface method.
    pub spacings_mm: Vec<f64>,
    /// Worker threads (all cores when `None`).
    pub threads: Option<usize>,
}

impl Default for ReproduceOptions {
    fn default() -> Self {
        ReproduceOptions {
            spacings_mm: vec![5.77, 5.0, 4.0, 3.0, 2.0],
            threads: None,
        }
    }
}

/// A planned and verified path of the report.
struct Planned {
    label: String,
    /// The CSV's name in `paths/`.
    file: String,
    found: String,
    path: Vec<Vec<f64>>,
    /// Time at each configuration, every axis at 2 deg/s.
    times: Vec<f64>,
    /// The trapezoidal profile at 2 deg/s and 4 deg/s^2.
    profile: Profile,
    /// Surface distances along the path, replayed at a tenth of a grid step.
    trace: Option<Trace>,
}

/// Runs the case study into `out` and returns the report's text (also `out/README.md`).
/// `log` hears each step as it starts.
pub fn reproduce(out: &Path, options: &ReproduceOptions, log: &dyn Fn(&str)) -> Result<String> {
    let started = Instant::now();
    std::fs::create_dir_all(out.join("figures")).map_err(|e| io(out, e))?;
    std::fs::create_dir_all(out.join("paths")).map_err(|e| io(out, e))?;
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# The paper's case study, reproduced\n\nWritten by `cspace reproduce` (cspace {}): \
         Yerlikaya & Balkan's double turret among five obstacles, at full density \
         (180 x 36 x 180 x 36 = 41,990,400 cells, delta = 5 mm, d_m = 5 mm).\n",
        env!("CARGO_PKG_VERSION")
    );
    log("writing the example scene");
    let files = write_double_turret(&out.join("scene"))?;
    let scene = Arc::new(Scene::load(&files.task, &LoadOptions::default())?);
    point_table(&mut md, &scene);
    let (points, surface) = computing_times(&mut md, out, &scene, &files.task, options, log)?;
    log("comparing the two ways across point spacings");
    spacings(&mut md, &files.task, &points, &surface, options)?;
    let oracles = Oracles::new(scene.clone());
    let planned = paper_paths(&mut md, out, &oracles, &points, options, log)?;
    log("rendering the figures");
    figures(out, &oracles, &points, &planned[0])?;
    let total = started.elapsed().as_secs_f64();
    figures_text(&mut md, total);
    let readme = out.join("README.md");
    std::fs::write(&readme, &md).map_err(|e| io(&readme, e))?;
    Ok(md)
}

fn io(path: &Path, cause: std::io::Error) -> Error {
    Error::Io {
        path: path.into(),
        cause,
    }
}

/// Table II: each body's points against the paper's.
fn point_table(md: &mut String, scene: &Scene) {
    let _ = writeln!(
        md,
        "## Point clouds (Table II)\n\n| body | points here | the paper | ratio |\n|---|---|---|---|"
    );
    for (body, (name, paper)) in scene.bodies().iter().zip(PAPER_POINTS) {
        let _ = writeln!(
            md,
            "| {name} | {} | {} | {:.3} |",
            thousands(body.points.len() as u64),
            thousands(paper as u64),
            body.points.len() as f64 / paper as f64
        );
        debug_assert_eq!(body.name, name);
    }
}

/// The 4-D C-space both ways and a 3-D one by both engines, timed against the paper's
/// times; the 4-D ones are written to `out` and returned (point clouds, surfaces).
fn computing_times(
    md: &mut String,
    out: &Path,
    scene: &Arc<Scene>,
    task: &Path,
    options: &ReproduceOptions,
    log: &dyn Fn(&str),
) -> Result<(CSpace, CSpace)> {
    let load = LoadOptions::default();
    log("computing the 4-D C-space, point clouds (fast engine)");
    let clock = Instant::now();
    let points = compute(scene, &fast(Method::PointCloud, options.threads), &|_| {})?;
    let points_seconds = clock.elapsed().as_secs_f64();
    points.write_npz(&out.join("dt.npz"))?;

    log("computing one 3-D C-space (elevation2 = -10) with the reference and the fast engine");
    let slice_task = out.join("scene").join("slice3d.toml");
    let slice_text = held_axis_task(task, "elevation2", -10.0)?;
    std::fs::write(&slice_task, slice_text).map_err(|e| io(&slice_task, e))?;
    let slice_scene = Arc::new(Scene::load(&slice_task, &load)?);
    let timed = |scene: &Arc<Scene>, o: ComputeOptions| -> Result<(CSpace, f64)> {
        let clock = Instant::now();
        let c = compute(scene, &o, &|_| {})?;
        Ok((c, clock.elapsed().as_secs_f64()))
    };
    let (reference3, reference3_seconds) = timed(
        &slice_scene,
        ComputeOptions {
            engine: Engine::Reference(crate::collision::Variant::Corrected),
            ..fast(Method::PointCloud, options.threads)
        },
    )?;
    let (fast3, fast3_seconds) = timed(&slice_scene, fast(Method::PointCloud, options.threads))?;
    let (_, surface3_seconds) = timed(
        &slice_scene,
        fast(Method::Surface { solid: false }, options.threads),
    )?;
    let same3 = reference3.occupancy() == fast3.occupancy();

    log("computing the 4-D C-space, surfaces (fast engine)");
    let (surface, surface_seconds) = timed(
        scene,
        fast(Method::Surface { solid: false }, options.threads),
    )?;
    surface.write_npz(&out.join("surface.npz"))?;

    let _ = writeln!(
        md,
        "\n## Computing times (this machine: {} threads)\n\n\
         | C-space | cells | cspace | the paper | speed-up |\n|---|---|---|---|---|\n\
         | 4-D, point clouds (fast engine) | {} | {points_seconds:.1} s | {PAPER_HOURS_4D} h | {:.0}x |\n\
         | 3-D (elevation2 = -10), point clouds, reference engine (Algorithm 2, every cell) | {} | {reference3_seconds:.1} s | {PAPER_MINUTES_3D_POINTS} min | {:.0}x |\n\
         | 3-D, point clouds, fast engine | {} | {fast3_seconds:.2} s | {PAPER_MINUTES_3D_POINTS} min | {:.0}x |\n\
         | 3-D, surfaces (fast engine) | {} | {surface3_seconds:.2} s | {PAPER_MINUTES_3D_SURFACE} min | {:.0}x |\n\
         | 4-D, surfaces (fast engine) | {} | {surface_seconds:.1} s | about a month (estimated) | |\n\n\
         The reference and the fast engine give {} 3-D C-spaces ({} of {} cells occupied).\n",
        rayon::current_num_threads(),
        thousands(points.occupancy().len() as u64),
        PAPER_HOURS_4D * 3600.0 / points_seconds,
        thousands(reference3.occupancy().len() as u64),
        PAPER_MINUTES_3D_POINTS * 60.0 / reference3_seconds,
        thousands(fast3.occupancy().len() as u64),
        PAPER_MINUTES_3D_POINTS * 60.0 / fast3_seconds,
        thousands(fast3.occupancy().len() as u64),
        PAPER_MINUTES_3D_SURFACE * 60.0 / surface3_seconds,
        thousands(surface.occupancy().len() as u64),
        if same3 { "identical" } else { "DIFFERENT" },
        thousands(fast3.meta().occupied_cells),
        thousands(fast3.occupancy().len() as u64),
    );

    Ok((points, surface))
}

/// The two ways compared, at the paper's spacing and across `options.spacings_mm`.
fn spacings(
    md: &mut String,
    task: &Path,
    points: &CSpace,
    surface: &CSpace,
    options: &ReproduceOptions,
) -> Result<()> {
    let both = compare(points, surface)?;
    let rows = spacing_rows(
        task,
        &LoadOptions::default(),
        &options.spacings_mm,
        surface,
        options.threads,
    )?;
    let _ = writeln!(
        md,
        "## The two ways compared\n\nAt d_m = 5 mm the point-cloud C-space ({} occupied) and \
         the surface C-space ({} occupied) differ in {} cells: {:.4}% of all cells, {:.3}% of \
         the occupied ones (the paper: about 1%). Across spacings (delta fixed at 5 mm):\n\n\
         | d_m (mm) | points | time (s) | cells differing | % of cells | % of occupied | point cloud only |\n\
         |---|---|---|---|---|---|---|",
        thousands(points.meta().occupied_cells),
        thousands(surface.meta().occupied_cells),
        thousands(both.differing()),
        both.percent_of_cells(),
        both.percent_of_occupied()
    );
    for r in &rows {
        let c = &r.comparison;
        let _ = writeln!(
            md,
            "| {} | {} | {:.2} | {} | {:.4} | {:.3} | {} |",
            r.spacing_mm,
            thousands(r.points as u64),
            r.seconds,
            thousands(c.differing()),
            c.percent_of_cells(),
            c.percent_of_occupied(),
            c.only_first
        );
    }

    Ok(())
}

/// The paper's path planned on the plain and the motion-certified C-space, both ways,
/// verified and written to `out/paths`.
fn paper_paths(
    md: &mut String,
    out: &Path,
    oracles: &Oracles,
    points: &CSpace,
    options: &ReproduceOptions,
    log: &dyn Fn(&str),
) -> Result<Vec<Planned>> {
    let scene = oracles.scene();
    let timed = |o: ComputeOptions| -> Result<(CSpace, f64)> {
        let clock = Instant::now();
        let c = compute(scene, &o, &|_| {})?;
        Ok((c, clock.elapsed().as_secs_f64()))
    };
    log("computing the motion-certified C-space");
    let (certified, certified_seconds) = timed(ComputeOptions {
        certify_motion: true,
        ..fast(Method::PointCloud, options.threads)
    })?;

    log("planning and verifying the paper's path");
    let mut planned = Vec::new();
    for (cspace, name) in [(points, "plain"), (&certified, "certified")] {
        for (planner, label, slug) in [
            (Planner::Astar2d2d, "2-D + 2-D", "2d2d"),
            (Planner::Astar, "n-D A*", "nd"),
        ] {
            let mut p = plan_and_verify(oracles, cspace, planner, &format!("{name}, {label}"))?;
            p.file = format!("{name}_{slug}.csv");
            planned.push(p);
        }
    }
    for p in &planned {
        if !p.path.is_empty() {
            let file = out.join("paths").join(&p.file);
            let names: Vec<&str> = scene.axes().iter().map(|a| a.joint.as_str()).collect();
            let csv = path_csv(&names, &p.times, &p.path, &planning::periods(scene));
            std::fs::write(&file, csv).map_err(|e| io(&file, e))?;
        }
    }
    let _ = writeln!(
        md,
        "\n## The paper's path\n\nStart ({}), goal ({}); time at 2 deg/s with the time of each \
         step its slowest axis's (the paper's 156 s), as a trapezoidal profile at 2 deg/s and \
         4 deg/s^2, and the smallest surface clearance along the path replayed at 0.2 degrees \
         (the paper: 5.4 mm, g1-o3, in its scene). The motion-certified C-space ({} occupied, \
         {certified_seconds:.1} s) marks cells from which a move to a neighbour could come \
         within delta.\n\n| C-space, planner | result | length (deg) | path time | profile time | min. surface clearance |\n|---|---|---|---|---|---|",
        join(&START),
        join(&GOAL),
        thousands(certified.meta().occupied_cells)
    );
    for p in &planned {
        match p
            .trace
            .as_ref()
            .and_then(|t| clearance(t, scene.safe_distance()))
        {
            Some(c) => {
                let _ = writeln!(
                    md,
                    "| {} | {} | {:.1} | {:.0} s | {:.1} s | {:.2} mm, {}-{}{} |",
                    p.label,
                    p.found,
                    crate::plan::path_length(&crate::verify::axis_ranges(scene.axes()), &p.path),
                    p.times.last().copied().unwrap_or(0.0),
                    p.profile.times.last().copied().unwrap_or(0.0),
                    c.distance * 1e3,
                    c.a,
                    c.b,
                    if c.safe { "" } else { " (below delta)" }
                );
            }
            None => {
                let _ = writeln!(md, "| {} | {} | | | | |", p.label, p.found);
            }
        }
    }

    Ok(planned)
}

/// Figs. 4, 15-21 into `out/figures`: the scene, volumes, sections with the paper's path
/// (`paper`), its profiles and its clearance.
fn figures(out: &Path, oracles: &Oracles, points: &CSpace, paper: &Planned) -> Result<()> {
    let scene = oracles.scene();
    let figures = out.join("figures");
    let paper_path = &paper.path;
    let fig = |name: &str| figures.join(name);
    let point_clouds = oracles.get(Method::PointCloud, false);
    render_scene(
        &point_clouds,
        &START,
        &View::STANDARD,
        BodyStyle::Meshes,
        &fig("fig15_scene_at_start.png"),
    )?;
    render_scene(
        &point_clouds,
        &START,
        &View::STANDARD,
        BodyStyle::Points,
        &fig("fig04_point_clouds_at_start.png"),
    )?;
    for (name, values) in [
        ("fig16_volumes.png", [-10.0, 0.0, 10.0, 20.0]),
        ("fig17_volumes.png", [30.0, 40.0, 50.0, 60.0]),
    ] {
        let sections: Vec<Section> = values
            .iter()
            .map(|&v| {
                let at = [0, 0, 0, points.meta().axes[3].index_of(v).unwrap_or(0)];
                Section::new(points, &[0, 2, 1], &at)
            })
            .collect();
        render_volume_sheet(
            points.meta(),
            &sections,
            &VolumeOptions::default(),
            &fig(name),
        )?;
    }
    let index = |k: usize, v: f64| points.meta().axes[k].index_of(v).unwrap_or(0);
    let first = Section::new(
        points,
        &[0, 1],
        &[0, 0, index(2, START[2]), index(3, START[3])],
    );
    let second = Section::new(
        points,
        &[2, 3],
        &[index(0, GOAL[0]), index(1, GOAL[1]), 0, 0],
    );
    for (section, name) in [(&first, "fig18_first_pair"), (&second, "fig19_second_pair")] {
        for (style, suffix) in [
            (SliceStyle::Circular, ""),
            (SliceStyle::Rectangular, "_rect"),
        ] {
            render_slice(
                points.meta(),
                section,
                style,
                &SliceOptions {
                    path: paper_path.clone(),
                    title: None,
                },
                &fig(&format!("{name}{suffix}.png")),
            )?;
        }
    }
    if let Some(t) = &paper.trace {
        let names: Vec<String> = scene.axes().iter().map(|a| a.joint.clone()).collect();
        profile_plot(
            &paper.profile.times,
            &paper.profile.positions,
            &names,
            "deg",
            &fig("fig20_profiles.png"),
        )?;
        trace_plot(
            t,
            Some(&paper.times),
            scene.safe_distance(),
            &fig("fig21_clearance.png"),
        )?;
    }
    Ok(())
}

/// The report's section on the figures.
fn figures_text(md: &mut String, total: f64) {
    let _ = writeln!(
        md,
        "\n## Figures\n\nThe bodies at the start, as surfaces (Fig. 15) and as point clouds (Fig. 4), the \
         closest pair marked:\n\n![scene](figures/fig15_scene_at_start.png)\n\n\
         ![point clouds](figures/fig04_point_clouds_at_start.png)\n\n\
         3-D C-spaces over traverse1, traverse2 (horizontal) and elevation1 (vertical) for \
         elevation2 = -10, 0, 10, 20 (Fig. 16) and 30 to 60 (Fig. 17), coloured by the pair \
         that blocks each cell:\n\n![Fig. 16](figures/fig16_volumes.png)\n\n\
         ![Fig. 17](figures/fig17_volumes.png)\n\n\
         The 2-D sections the paper's planner drives in, with the 2-D + 2-D path: axes 1-2 at \
         the start's traverse2 and elevation2 (Fig. 18), axes 3-4 at the goal's traverse1 and \
         elevation1 (Fig. 19); angle = traverse, radius = elevation (rectangular versions in \
         `figures/*_rect.png`):\n\n![Fig. 18](figures/fig18_first_pair.png)\n\n\
         ![Fig. 19](figures/fig19_second_pair.png)\n\n\
         The 2-D + 2-D path's motion profiles at 2 deg/s and 4 deg/s^2 (Fig. 20) and each \
         pair's surface clearance along it (Fig. 21):\n\n\
         ![Fig. 20](figures/fig20_profiles.png)\n\n![Fig. 21](figures/fig21_clearance.png)\n\n\
         Files: `dt.npz` (point clouds), `surface.npz`, `paths/*.csv`, `scene/` (URDF, meshes, \
         task files).\n\n`cspace reproduce` took {total:.0} s."
    );
}

/// `41990400` as `41,990,400`.
fn thousands(n: impl Into<u64>) -> String {
    let digits = n.into().to_string();
    let mut out = String::new();
    for (k, c) in digits.chars().enumerate() {
        if k > 0 && (digits.len() - k) % 3 == 0 {
            out.push(',');
        }
        out.push(c);
    }
    out
}

fn join(v: &[f64]) -> String {
    v.iter()
        .map(|x| x.to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

/// The task at `task` with the axis of `joint` taken out and the joint held at `value`
/// (task units), edited as TOML: the other axes, tables and comments' meaning stay.
fn held_axis_task(task: &Path, joint: &str, value: f64) -> Result<String> {
    let text = std::fs::read_to_string(task).map_err(|cause| Error::Io {
        path: task.into(),
        cause,
    })?;
    let field = |message: String| Error::TaskField {
        path: task.into(),
        field: "axis".into(),
        message,
    };
    let mut table: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| Error::TaskSyntax {
            path: task.into(),
            message: e.to_string(),
        })?;
    let axes = table
        .get_mut("axis")
        .and_then(toml::Value::as_array_mut)
        .ok_or_else(|| field("the example task has no axes".into()))?;
    let before = axes.len();
    axes.retain(|a| a.get("joint").and_then(toml::Value::as_str) != Some(joint));
    if axes.len() == before {
        return Err(field(format!("no axis drives `{joint}`")));
    }
    let joints = table
        .entry("joints")
        .or_insert_with(|| toml::Value::Table(toml::Table::new()));
    let Some(joints) = joints.as_table_mut() else {
        return Err(Error::TaskField {
            path: task.into(),
            field: "joints".into(),
            message: "is not a table".into(),
        });
    };
    joints.insert(joint.into(), toml::Value::Float(value));
    toml::to_string(&table).map_err(|e| field(e.to_string()))
}

/// Plans the paper's query on `cspace` with `planner` (the library's planning entry point,
/// at the default speed of 2 deg/s on every axis, as the paper times it) and verifies the
/// path with the scene's exact surfaces.
fn plan_and_verify(
    oracles: &Oracles,
    cspace: &CSpace,
    planner: Planner,
    label: &str,
) -> Result<Planned> {
    let scene = oracles.scene();
    let n = cspace.meta().axes.len();
    let request = PlanRequest {
        speeds: Some(vec![planning::DEFAULT_SPEED; n]),
        ..PlanRequest::new(START.to_vec(), GOAL.to_vec(), planner)
    };
    let outcome = planning::plan(oracles, Some(StoredGrid::Memory(cspace)), &request)?;
    if let Some(refused) = outcome.refusal(&request) {
        return Err(refused);
    }
    let expanded = outcome.expanded.unwrap_or(0);
    let found = match outcome.status {
        PlanStatus::Found => format!(
            "{} steps, {expanded} cells expanded",
            outcome.path.len() - 1
        ),
        PlanStatus::Infeasible if planner == Planner::Astar2d2d => {
            format!("no path: a section it must cross is closed ({expanded} cells searched)")
        }
        PlanStatus::Infeasible => format!("proven infeasible ({expanded} cells searched)"),
        other => format!("{other:?}"),
    };
    if outcome.path.is_empty() {
        return Ok(Planned {
            label: label.into(),
            file: String::new(),
            found,
            path: Vec::new(),
            times: Vec::new(),
            profile: Profile {
                times: Vec::new(),
                positions: Vec::new(),
            },
            trace: None,
        });
    }
    let accelerations = vec![planning::DEFAULT_ACCELERATION; n];
    let surfaces = oracles.get(crate::verify::DEFAULT_METHOD, false);
    Ok(Planned {
        label: label.into(),
        file: String::new(),
        found,
        profile: planning::motion_profile(
            scene,
            &outcome.path,
            &outcome.speeds,
            &accelerations,
            0.05,
        )?,
        trace: Some(trace(
            &surfaces,
            &outcome.path,
            &crate::verify::default_resolution(scene),
        )?),
        times: outcome.times,
        path: outcome.path,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_axis_is_held_by_editing_the_task_as_toml() {
        let dir = tempfile::tempdir().unwrap();
        let files = write_double_turret(dir.path()).unwrap();
        let text = held_axis_task(&files.task, "elevation2", -10.0).unwrap();
        let table: toml::Table = text.parse().unwrap();
        let joints: Vec<&str> = table["axis"]
            .as_array()
            .unwrap()
            .iter()
            .map(|a| a["joint"].as_str().unwrap())
            .collect();
        assert_eq!(joints, ["traverse1", "elevation1", "traverse2"]);
        assert_eq!(table["joints"]["elevation2"].as_float(), Some(-10.0));
        let scene = Scene::from_text(&text, &files.task, &LoadOptions::default()).unwrap();
        assert_eq!(scene.axes().len(), 3);
        match held_axis_task(&files.task, "wrist", 0.0) {
            Err(Error::TaskField { field, message, .. }) => {
                assert_eq!(field, "axis");
                assert!(message.contains("wrist"), "{message}");
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn thousands_are_grouped() {
        assert_eq!(thousands(0u64), "0");
        assert_eq!(thousands(999u64), "999");
        assert_eq!(thousands(41_990_400u64), "41,990,400");
    }
}
