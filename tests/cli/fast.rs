//! The fast engine against the reference, cell for cell: random scenes with random joint
//! layouts, and the double turret at a coarse step.

use crate::fixture::{cspace, run_err, run_ok, s, Fixture};
use cspace::collision::Variant;
use cspace::cspace::CSpace;
use cspace::scene::{LoadOptions, Scene};
use cspace::{compute, ComputeOptions, Engine, Method};
use proptest::prelude::*;
use std::path::Path;

#[derive(Debug, Clone)]
struct JointSpec {
    revolute: bool,
    axis: [f64; 3],
    origin: [f64; 3],
}

#[derive(Debug, Clone)]
struct ArmSpec {
    joints: Vec<JointSpec>,
    /// 0 box, 1 sphere, 2 cylinder, 3 mesh (a hexagonal prism).
    shape: u8,
    size: f64,
    /// Whether the first link carries a body too.
    first_link_body: bool,
}

fn joint() -> impl Strategy<Value = JointSpec> {
    (
        any::<bool>(),
        prop::array::uniform3(-1.0f64..1.0),
        prop::array::uniform3(-0.15f64..0.15),
    )
        .prop_filter("axis needs a direction", |(_, a, _)| {
            a.iter().map(|v| v * v).sum::<f64>() > 0.05
        })
        .prop_map(|(revolute, axis, origin)| JointSpec {
            revolute,
            axis,
            origin,
        })
}

fn arm() -> impl Strategy<Value = ArmSpec> {
    (
        prop::collection::vec(joint(), 1..=2),
        0u8..4,
        0.04f64..0.12,
        any::<bool>(),
    )
        .prop_map(|(joints, shape, size, first_link_body)| ArmSpec {
            joints,
            shape,
            size,
            first_link_body,
        })
}

fn geometry(shape: u8, size: f64) -> String {
    match shape {
        0 => format!("<box size=\"{size} {} {}\"/>", size * 0.6, size * 1.3),
        1 => format!("<sphere radius=\"{}\"/>", size / 2.0),
        2 => format!("<cylinder radius=\"{}\" length=\"{size}\"/>", size / 3.0),
        _ => format!("<mesh filename=\"prism.stl\" scale=\"{size} {size} {size}\"/>"),
    }
}

/// The mesh [`geometry`]'s shape 3 and the middle obstacle use: a closed hexagonal prism of
/// unit radius and length.
fn write_prism(f: &Fixture) {
    let prism = cspace::geometry::TriangleMesh::cylinder(0.5, 0.5, 6);
    cspace::scene::write_stl(&f.path("prism.stl"), &prism).unwrap();
}

/// A URDF and task with two arms (1 or 2 joints each) and fixed boxes around a centre;
/// `obstacle` scales the boxes, from free-heavy to collision-heavy scenes.
fn write_scene(f: &Fixture, arms: &[ArmSpec], obstacle: f64) -> std::path::PathBuf {
    write_prism(f);
    let mut urdf = String::from("<robot name=\"random\"><link name=\"world\"/>\n");
    let mut axes = String::new();
    for (i, arm) in arms.iter().enumerate() {
        let base = [0.3 * i as f64 - 0.15, 0.0, 0.0];
        let mut parent = "world".to_string();
        for (k, j) in arm.joints.iter().enumerate() {
            let link = format!("a{i}l{k}");
            let last = k + 1 == arm.joints.len();
            let body = if last {
                geometry(arm.shape, arm.size)
            } else if arm.first_link_body {
                geometry(0, arm.size * 0.7)
            } else {
                String::new()
            };
            let collision = if body.is_empty() {
                String::new()
            } else {
                let offset = if last { arm.size * 0.8 } else { 0.0 };
                format!(
                    "<collision><origin xyz=\"{offset} 0 0\" rpy=\"0 0 0\"/><geometry>{body}</geometry></collision>"
                )
            };
            let o = if k == 0 {
                [base[0] + j.origin[0], j.origin[1], j.origin[2]]
            } else {
                j.origin
            };
            let (kind, limit, range) = if j.revolute {
                (
                    "revolute",
                    "lower=\"-3.2\" upper=\"3.2\"",
                    "start = -90\nend = 90\nstep = 30",
                )
            } else {
                (
                    "prismatic",
                    "lower=\"-1\" upper=\"1\"",
                    "start = -0.15\nend = 0.15\nstep = 0.05",
                )
            };
            urdf += &format!(
                "<link name=\"{link}\">{collision}</link>\n<joint name=\"j{i}{k}\" type=\"{kind}\">\
                 <parent link=\"{parent}\"/><child link=\"{link}\"/>\
                 <origin xyz=\"{} {} {}\" rpy=\"0.1 0.2 0.3\"/><axis xyz=\"{} {} {}\"/>\
                 <limit {limit} effort=\"1\" velocity=\"1\"/></joint>\n",
                o[0], o[1], o[2], j.axis[0], j.axis[1], j.axis[2]
            );
            axes += &format!("[[axis]]\njoint = \"j{i}{k}\"\n{range}\n");
            parent = link;
        }
        if arm.first_link_body && arm.joints.len() == 2 {
            // A tool fixed to the last link: checked against the first link's body in the
            // frame of their common ancestor, not the world's.
            urdf += &format!(
                "<link name=\"a{i}tool\"><collision><geometry><sphere radius=\"{}\"/></geometry></collision></link>\
                 <joint name=\"a{i}tool_mount\" type=\"fixed\"><parent link=\"{parent}\"/>\
                 <child link=\"a{i}tool\"/><origin xyz=\"{} 0 0.02\" rpy=\"0 0 0\"/></joint>\n",
                arm.size / 3.0,
                -arm.size
            );
        }
    }
    for (k, x) in [-0.25f64, 0.05, 0.3].iter().enumerate() {
        // The middle obstacle is a mesh: triangles against every primitive.
        let shape = if k == 1 {
            format!(
                "<mesh filename=\"prism.stl\" scale=\"{s} {s} {s}\"/>",
                s = obstacle
            )
        } else {
            format!("<box size=\"{s} {s} {s}\"/>", s = obstacle)
        };
        urdf += &format!(
            "<link name=\"o{k}\"><collision><geometry>{shape}</geometry></collision></link>\
             <joint name=\"m{k}\" type=\"fixed\"><parent link=\"world\"/><child link=\"o{k}\"/>\
             <origin xyz=\"{x} 0.12 0.05\" rpy=\"0 0 0.4\"/></joint>\n"
        );
    }
    urdf += "</robot>\n";
    f.write("random.urdf", &urdf);
    f.write(
        "task.toml",
        &format!("robot = \"random.urdf\"\nsafe_distance = 0.02\npoint_spacing = 0.02\n{axes}"),
    )
}

fn both(task: &std::path::Path) -> (CSpace, CSpace) {
    both_with(task, Method::PointCloud)
}

/// The fast engine's and the reference's C-spaces of a task, by `method`.
fn both_with(task: &std::path::Path, method: Method) -> (CSpace, CSpace) {
    let scene = std::sync::Arc::new(Scene::load(task, &LoadOptions::default()).unwrap());
    let run = |engine| {
        let options = ComputeOptions {
            engine,
            method,
            threads: None,
            certify_motion: false,
            reuse: None,
            checkpoint: None,
            cancel: None,
            occupancy_only: false,
        };
        compute(&scene, &options, &|_| {}).unwrap()
    };
    (
        run(Engine::Fast),
        run(Engine::Reference(Variant::Corrected)),
    )
}

/// The fast engine's occupancy alone ([`ComputeOptions::occupancy_only`]) on 1 and 2
/// threads: the same bytes, and no factors.
fn occupancy_only(task: &std::path::Path, method: Method) -> CSpace {
    let scene = std::sync::Arc::new(Scene::load(task, &LoadOptions::default()).unwrap());
    let run = |threads| {
        let options = ComputeOptions {
            method,
            threads: Some(threads),
            occupancy_only: true,
            ..ComputeOptions::default()
        };
        compute(&scene, &options, &|_| {}).unwrap()
    };
    let (one, two) = (run(1), run(2));
    assert_eq!(one.occupancy(), two.occupancy());
    assert!(one.factors().is_empty() && one.meta().factors.is_empty());
    assert_eq!(stored_occupancy_only(&scene, method), one.occupancy());
    one
}

/// The occupancy alone computed into a Zarr store whose chunks halve the first axis: pairs
/// spanning it decided chunk by chunk in the occupancy units, the others as factor units.
fn stored_occupancy_only(scene: &std::sync::Arc<Scene>, method: Method) -> Vec<u8> {
    use cspace::store::{Store, StoreOptions};
    let f = Fixture::new();
    let path = f.path("alone.zarr");
    let mut chunks: Vec<usize> = scene.axes().iter().map(|a| a.count).collect();
    chunks[0] = chunks[0].div_ceil(2);
    let options = StoreOptions {
        occupancy_only: true,
        ..StoreOptions::default()
    };
    let store = Store::open(&path, scene.clone(), method, options, Some(chunks)).unwrap();
    let oracle = cspace::collision::Oracle::new(scene.clone(), method);
    for unit in store.units() {
        store.run(&oracle, unit).unwrap();
    }
    store.finish().unwrap();
    cspace::store::read(&path).unwrap().occupancy().to_vec()
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 24,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x5EED),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn fast_equals_reference_on_random_scenes(
        arms in prop::collection::vec(arm(), 1..=2),
        obstacle in prop_oneof![0.02f64..0.06, 0.15f64..0.3],
    ) {
        let f = Fixture::new();
        let task = write_scene(&f, &arms, obstacle);
        let (fast, reference) = both(&task);
        prop_assert_eq!(fast.occupancy(), reference.occupancy());
        let alone = occupancy_only(&task, Method::PointCloud);
        prop_assert_eq!(alone.occupancy(), reference.occupancy());
        for (meta, cells) in fast.meta().factors.iter().zip(fast.factors()) {
            prop_assert_eq!(meta.occupied_cells, cells.iter().filter(|&&c| c == 1).count() as u64);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 16,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x5EED_5EED),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    /// The surface method: the fast engine against brute force over all pairs of pieces, on
    /// boxes, spheres, cylinders and meshes (exact primitives against each other and against
    /// triangles), hollow and solid.
    #[test]
    fn fast_surface_equals_brute_force_on_random_scenes(
        arms in prop::collection::vec(arm(), 1..=2),
        obstacle in prop_oneof![0.02f64..0.06, 0.15f64..0.3],
        solid in any::<bool>(),
    ) {
        let f = Fixture::new();
        let task = write_scene(&f, &arms, obstacle);
        let (fast, reference) = both_with(&task, Method::Surface { solid });
        prop_assert_eq!(reference.meta().engine.as_str(), "surface-reference");
        prop_assert_eq!(fast.occupancy(), reference.occupancy());
        let alone = occupancy_only(&task, Method::Surface { solid });
        prop_assert_eq!(alone.occupancy(), reference.occupancy());
    }
}

/// A box that can sink wholly into a large closed mesh: hollow, it touches nothing there;
/// solid, it collides. A cylinder (a solid primitive) takes part too.
#[test]
fn solid_counts_a_body_swallowed_by_another() {
    let f = Fixture::new();
    let tank = cspace::geometry::TriangleMesh::cuboid(glam::DVec3::splat(0.2));
    cspace::scene::write_stl(&f.path("tank.stl"), &tank).unwrap();
    f.write(
        "sink.urdf",
        r#"<robot name="sink"><link name="world"/>
  <link name="probe"><collision><geometry><box size="0.04 0.04 0.04"/></geometry></collision></link>
  <link name="tank"><collision><geometry><mesh filename="tank.stl"/></geometry></collision></link>
  <link name="pipe"><collision><geometry><cylinder radius="0.03" length="0.2"/></geometry></collision></link>
  <joint name="x" type="prismatic"><parent link="world"/><child link="probe"/>
    <axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="t" type="fixed"><parent link="world"/><child link="tank"/><origin xyz="0.5 0 0" rpy="0 0 0"/></joint>
  <joint name="p" type="fixed"><parent link="world"/><child link="pipe"/><origin xyz="-0.3 0 0" rpy="0 0 0"/></joint>
</robot>"#,
    );
    let task = f.write(
        "task.toml",
        "robot = \"sink.urdf\"\nsafe_distance = 0.005\npoint_spacing = 0.005\n\
         [[axis]]\njoint = \"x\"\nstart = -0.3\nend = 0.6\nstep = 0.01\n",
    );
    let (hollow_fast, hollow_ref) = both_with(&task, Method::Surface { solid: false });
    let (solid_fast, solid_ref) = both_with(&task, Method::Surface { solid: true });
    assert_eq!(hollow_fast.occupancy(), hollow_ref.occupancy());
    assert_eq!(solid_fast.occupancy(), solid_ref.occupancy());
    // x = 0.5 puts the probe in the middle of the tank.
    let centre = hollow_fast.flat_index(&[80]);
    assert_eq!(
        (
            hollow_fast.occupancy()[centre],
            solid_fast.occupancy()[centre]
        ),
        (0, 1)
    );
    // x = -0.3 puts it in the pipe's axis: colliding either way.
    assert_eq!(
        (hollow_fast.occupancy()[0], solid_fast.occupancy()[0]),
        (1, 1)
    );
    assert_eq!(solid_fast.meta().method, "surface-solid");
}

/// The proptest above must see both kinds of scene and pairs checked in a frame other than
/// the world's; this pins that its generator makes them.
#[test]
fn random_scenes_cover_free_and_collision_heavy_cases_and_link_frames() {
    let mut arm = ArmSpec {
        joints: vec![
            JointSpec {
                revolute: true,
                axis: [0.0, 0.0, 1.0],
                origin: [0.0, 0.0, 0.05],
            },
            JointSpec {
                revolute: false,
                axis: [1.0, 0.0, 0.0],
                origin: [0.1, 0.0, 0.0],
            },
        ],
        shape: 0,
        size: 0.1,
        first_link_body: false,
    };
    let f = Fixture::new();
    let share = |c: &CSpace| c.meta().occupied_cells as f64 / c.occupancy().len() as f64;
    for (obstacle, free_heavy) in [(0.03, true), (0.28, false)] {
        let (fast, reference) = both(&write_scene(&f, std::slice::from_ref(&arm), obstacle));
        assert_eq!(fast.occupancy(), reference.occupancy());
        assert_eq!(share(&fast) < 0.3, free_heavy, "{}", share(&fast));
        assert_eq!(share(&fast) > 0.6, !free_heavy, "{}", share(&fast));
    }
    arm.first_link_body = true;
    let task = write_scene(&f, std::slice::from_ref(&arm), 0.03);
    let scene = Scene::load(&task, &LoadOptions::default()).unwrap();
    let frames: Vec<&str> = scene
        .pairs()
        .iter()
        .map(|p| scene.tree().links[p.frame].as_str())
        .collect();
    assert!(frames.contains(&"a0l0"), "{frames:?}");
    let (fast, reference) = both(&task);
    assert_eq!(fast.occupancy(), reference.occupancy());
}

/// Small boxes of the surface method are proven apart across a plane on two-arm scenes, some
/// of them halves of a larger box tried across its plane (so the random-scene proptest above
/// holds both against brute force too), and the C-space stays brute force's, hollow and
/// solid.
#[test]
fn plane_certificates_decide_boxes_and_agree_with_brute_force() {
    let arm = |shape| ArmSpec {
        joints: vec![
            JointSpec {
                revolute: true,
                axis: [0.0, 0.0, 1.0],
                origin: [0.0, 0.0, 0.05],
            },
            JointSpec {
                revolute: true,
                axis: [0.0, 1.0, 0.0],
                origin: [0.1, 0.0, 0.0],
            },
        ],
        shape,
        size: 0.08,
        first_link_body: true,
    };
    let f = Fixture::new();
    let task = write_scene(&f, &[arm(3), arm(2)], 0.03);
    let scene = std::sync::Arc::new(Scene::load(&task, &LoadOptions::default()).unwrap());
    for solid in [false, true] {
        let engine = cspace::collision::FastEngine::surface(scene.clone(), solid);
        let stats = cspace::collision::Stats::default();
        engine.factors(&stats, &|_| {});
        let planes = stats.plane_boxes.load(std::sync::atomic::Ordering::Relaxed);
        assert!(
            planes > 0,
            "no box proven apart across a plane (solid {solid})"
        );
        let inherited = stats
            .inherited_plane_boxes
            .load(std::sync::atomic::Ordering::Relaxed);
        assert!(
            inherited > 0,
            "no half of a box proven across its plane (solid {solid})"
        );
        let (fast, reference) = both_with(&task, Method::Surface { solid });
        assert_eq!(fast.occupancy(), reference.occupancy(), "solid {solid}");
    }
}

#[test]
fn fast_equals_reference_on_the_double_turret_at_ten_degrees() {
    let f = Fixture::new();
    let task = f.double_turret();
    let (fast, reference) = (f.path("fast.npz"), f.path("reference.npz"));
    run_ok(&[
        "compute",
        s(&task),
        "--out",
        s(&fast),
        "--step",
        "10",
        "--quiet",
    ]);
    run_ok(&[
        "compute",
        s(&task),
        "--out",
        s(&reference),
        "--step",
        "10",
        "--engine",
        "reference",
        "--quiet",
    ]);
    let (a, b) = (
        CSpace::read_npz(&fast).unwrap(),
        CSpace::read_npz(&reference).unwrap(),
    );
    assert_eq!(a.meta().engine, "fast");
    assert_eq!(a.occupancy(), b.occupancy());
    assert_eq!(a.meta().factors.len(), 24);
    let stats = a.meta().stats.as_ref().unwrap();
    // Certified boxes decide most cells. (Boxes of up to 16 cells are checked cell by cell,
    // which costs less than proving them apart: a fifth of the cells at this coarse step.)
    assert!(stats.exact_checks < stats.factor_cells / 4, "{stats:?}");
}

/// `--occupancy-only`: the reference's occupancy with fewer exact checks and no factors in
/// the file; its flags refused where they cannot work.
#[test]
fn occupancy_only_equals_the_reference_with_fewer_exact_checks() {
    let f = Fixture::new();
    let task = f.double_turret();
    let (full, alone, reference) = (f.path("full.npz"), f.path("alone.npz"), f.path("ref.npz"));
    let common = ["--step", "10", "--quiet", "--no-checkpoint"];
    run_ok(&[&["compute", s(&task), "--out", s(&full)], &common[..]].concat());
    let out = run_ok(
        &[
            &["compute", s(&task), "--out", s(&alone), "--occupancy-only"],
            &common[..],
        ]
        .concat(),
    );
    assert!(out.contains("pairs (occupancy only)"), "{out}");
    run_ok(
        &[
            &[
                "compute",
                s(&task),
                "--out",
                s(&reference),
                "--engine",
                "reference",
            ],
            &common[..],
        ]
        .concat(),
    );
    let (full, alone, reference) = (
        CSpace::read_npz(&full).unwrap(),
        CSpace::read_npz(&alone).unwrap(),
        CSpace::read_npz(&reference).unwrap(),
    );
    assert_eq!(alone.occupancy(), reference.occupancy());
    assert!(alone.factors().is_empty() && alone.meta().factors.is_empty());
    let checks = |c: &CSpace| c.meta().stats.as_ref().unwrap().exact_checks;
    assert!(
        checks(&alone) < checks(&full),
        "{} >= {}",
        checks(&alone),
        checks(&full)
    );
    let info = run_ok(&["info", s(&f.path("alone.npz"))]);
    assert!(info.contains("computed with --occupancy-only"), "{info}");
    let info = run_ok(&["info", s(&f.path("full.npz"))]);
    assert!(!info.contains("--occupancy-only"), "{info}");
    // `alone.npz` was computed with `--step 10` over `task`'s finer steps: the task is read
    // at the file's steps. Another safe distance is another task.
    let at_origin = |task: &Path| {
        let alone = f.path("alone.npz");
        let args = [
            "query",
            s(&alone),
            "--config",
            "0,0,0,0",
            "--blocking",
            "--task",
        ];
        cspace().args(args).arg(task).output().unwrap()
    };
    let out = at_origin(&task);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let wider = f.wider_task(&task);
    let refused = String::from_utf8_lossy(&at_origin(&wider).stderr).into_owned();
    assert!(refused.contains("computed for another task"), "{refused}");
}

/// A C-space without factors (`--occupancy-only`, the reference engine) names the pairs
/// that block a start, and `query --blocking` the pairs of a cell, from the task: the
/// factors' answer; not for the paper's CheckLap as printed, which no fast engine gives.
/// Long because each way of naming the pairs (planning, `query --blocking`, the refusals)
/// is checked against the same three files.
#[test]
fn pairs_of_a_cspace_without_factors_are_named_from_the_task() {
    let g = Fixture::new();
    let coarse = g.double_turret_at(10, 10);
    let blocked = |file: &str, extra: &[&str]| {
        let out = g.path(file);
        run_ok(&[&["compute", s(&coarse), "--out", s(&out), "--quiet"], extra].concat());
        run_err(&[
            "plan",
            s(&coarse),
            "--cspace",
            s(&out),
            "--start=0,-10,0,-10",
            "--goal=180,10,180,10",
        ])
    };
    let named = blocked("named.npz", &[]);
    assert!(named.contains("in collision (g1--h2"), "{named}");
    assert_eq!(blocked("unnamed.npz", &["--occupancy-only"]), named);
    assert_eq!(blocked("reference.npz", &["--engine", "reference"]), named);
    // `query --blocking` names them too, given the task: the factors' answer, cell by cell.
    let configs = g.path("configs.csv");
    std::fs::write(&configs, "0,-10,0,-10\n180,10,180,10\n90,0,270,0\n").unwrap();
    let query = |file: &str, extra: &[&str]| {
        let file = g.path(file);
        run_ok(
            &[
                &["query", s(&file), "--configs", s(&configs), "--blocking"],
                extra,
            ]
            .concat(),
        )
    };
    let from_factors = query("named.npz", &[]);
    assert!(from_factors.contains("\"g1\""), "{from_factors}");
    assert!(
        from_factors.contains("\"collision\": false"),
        "{from_factors}"
    );
    for file in ["unnamed.npz", "reference.npz"] {
        assert_eq!(query(file, &["--task", s(&coarse)]), from_factors, "{file}");
    }
    let refused = run_err(&[
        "query",
        s(&g.path("unnamed.npz")),
        "--config",
        "0,0,0,0",
        "--blocking",
    ]);
    assert!(refused.contains("holds no pair factors"), "{refused}");
    assert!(refused.contains("--task TASK"), "{refused}");
    // The paper's CheckLap as printed has no fast engine to name its pairs.
    let literal = g.path("literal.npz");
    run_ok(&[
        "compute",
        s(&coarse),
        "--out",
        s(&literal),
        "--engine",
        "reference",
        "--paper-literal",
        "--quiet",
    ]);
    let refused = run_err(&[
        "query",
        s(&literal),
        "--config",
        "0,0,0,0",
        "--blocking",
        "--task",
        s(&coarse),
    ]);
    assert!(refused.contains("with --paper-literal"), "{refused}");
    let refused = run_err(&[
        "query",
        s(&coarse),
        "--config",
        "0,0,0,0",
        "--blocking",
        "--task",
        s(&coarse),
    ]);
    assert!(refused.contains("read as a task file already"), "{refused}");
    let refused = run_err(&[
        "query",
        s(&g.path("unnamed.npz")),
        "--config",
        "0,0,0,0",
        "--task",
        s(&coarse),
    ]);
    assert!(refused.contains("--blocking"), "{refused}");
    let refused = run_err(&[
        "compute",
        s(&coarse),
        "--out",
        s(&g.path("r.npz")),
        "--engine",
        "reference",
        "--occupancy-only",
        "--step",
        "10",
    ]);
    assert!(refused.contains("occupancy"), "{refused}");
}

/// Factors an occupancy-only run saves are left undecided where earlier pairs collide: a
/// run that keeps factors must not resume them (it would read those cells as free), and an
/// occupancy-only run resumes them to the same bytes.
#[test]
fn checkpoints_of_occupancy_only_runs_are_resumed_only_by_such_runs() {
    let f = Fixture::new();
    let scene = double_turret_at_ten_degrees(&f);
    let dir = f.path("checkpoint");
    let run = |occupancy_only| {
        let options = ComputeOptions {
            checkpoint: Some(&dir),
            occupancy_only,
            ..ComputeOptions::default()
        };
        compute(&scene, &options, &|_| {}).unwrap()
    };
    let resumed = |c: &CSpace| c.meta().stats.as_ref().unwrap().resumed_factors.len();
    let first = run(true);
    assert_eq!(resumed(&first), 0);
    let full = run(false);
    assert_eq!(resumed(&full), 0, "a full run took partial factors");
    assert_eq!(full.occupancy(), first.occupancy());
    let again = run(true);
    assert_eq!(resumed(&again), scene.pairs().len());
    assert_eq!(again.occupancy(), first.occupancy());
}

/// The paper's on-line case: one obstacle moves; only its four pairs are recomputed, and the
/// result is what a full computation gives.
#[test]
fn reuse_recomputes_only_the_moved_obstacles_factors() {
    let f = Fixture::new();
    let task = f.double_turret();
    let old = f.path("old.npz");
    run_ok(&[
        "compute",
        s(&task),
        "--out",
        s(&old),
        "--step",
        "10",
        "--quiet",
    ]);
    let urdf = task.with_file_name("double_turret.urdf");
    let text = std::fs::read_to_string(&urdf).unwrap();
    let moved = text.replace("<origin xyz=\"0.775 -0.303", "<origin xyz=\"0.70 -0.25");
    assert_ne!(text, moved);
    std::fs::write(&urdf, moved).unwrap();
    let (reused, full) = (f.path("reused.npz"), f.path("full.npz"));
    let out = run_ok(&[
        "compute",
        s(&task),
        "--out",
        s(&reused),
        "--step",
        "10",
        "--reuse",
        s(&old),
        "--quiet",
    ]);
    assert!(
        out.contains("reused 20 factors; recomputed 4: h1--o3 g1--o3 h2--o3 g2--o3"),
        "{out}"
    );
    run_ok(&[
        "compute",
        s(&task),
        "--out",
        s(&full),
        "--step",
        "10",
        "--quiet",
    ]);
    let (a, b) = (
        CSpace::read_npz(&reused).unwrap(),
        CSpace::read_npz(&full).unwrap(),
    );
    assert_eq!(a.occupancy(), b.occupancy());
    assert_eq!(a.factors(), b.factors());
    assert_ne!(a.occupancy(), CSpace::read_npz(&old).unwrap().occupancy());
}

/// A body whose mesh changes (here its scale, its placement unchanged) has every pair
/// recomputed: a factor's hash holds each body's cloud, by the cloud's own hash.
#[test]
fn reuse_recomputes_the_pairs_of_a_changed_mesh() {
    let f = Fixture::new();
    let task = f.double_turret();
    let old = f.path("old.npz");
    let compute = |out: &std::path::Path, reuse: Option<&std::path::Path>| {
        let mut args = vec![
            "compute",
            s(&task),
            "--out",
            s(out),
            "--step",
            "10",
            "--quiet",
        ];
        if let Some(r) = reuse {
            args.extend(["--reuse", s(r)]);
        }
        run_ok(&args)
    };
    compute(&old, None);
    let urdf = task.with_file_name("double_turret.urdf");
    let text = std::fs::read_to_string(&urdf).unwrap();
    let scaled = text.replace(
        "<mesh filename=\"meshes/o3.stl\"/>",
        "<mesh filename=\"meshes/o3.stl\" scale=\"1.2 1.2 1.2\"/>",
    );
    assert_ne!(text, scaled);
    std::fs::write(&urdf, scaled).unwrap();
    let out = compute(&f.path("reused.npz"), Some(&old));
    assert!(
        out.contains("reused 20 factors; recomputed 4: h1--o3 g1--o3 h2--o3 g2--o3"),
        "{out}"
    );
}

/// Surface factors are reused from files that measured primitives as solids (format 3) and
/// recomputed from older ones, which meshed them.
#[test]
fn surface_factors_of_older_files_are_not_reused() {
    let f = Fixture::new();
    let task = f.double_turret();
    let old = f.path("old.npz");
    let compute = |reuse: &std::path::Path, out: &str| {
        run_ok(&[
            "compute",
            s(&task),
            "--out",
            s(&f.path(out)),
            "--step",
            "10",
            "--method",
            "surface",
            "--reuse",
            s(reuse),
            "--quiet",
        ])
    };
    run_ok(&[
        "compute",
        s(&task),
        "--out",
        s(&old),
        "--step",
        "10",
        "--method",
        "surface",
        "--quiet",
    ]);
    let out = compute(&old, "again.npz");
    assert!(out.contains("reused 24 factors; recomputed 0"), "{out}");
    let older = CSpace::read_npz(&old).unwrap().with_meta(|m| m.format = 2);
    let older_path = f.path("older.npz");
    older.write_npz(&older_path).unwrap();
    let out = compute(&older_path, "fresh.npz");
    assert!(out.contains("reused 0 factors; recomputed 24"), "{out}");
}

#[test]
fn query_reads_blocking_pairs_from_a_stored_cspace() {
    let f = Fixture::new();
    let task = f.double_turret();
    let npz = f.path("dt.npz");
    run_ok(&[
        "compute",
        s(&task),
        "--out",
        s(&npz),
        "--step",
        "10",
        "--quiet",
    ]);
    let out = run_ok(&["query", s(&npz), "--config", "0,-10,180,-10", "--blocking"]);
    let json: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(json["collision"], true);
    let pairs: Vec<String> = json["blocking"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| format!("{}--{}", p["a"].as_str().unwrap(), p["b"].as_str().unwrap()))
        .collect();
    assert!(pairs.contains(&"g1--g2".to_string()), "{pairs:?}");
    let free = run_ok(&["query", s(&npz), "--config", "40,-10,160,20", "--blocking"]);
    assert!(
        free.contains("\"collision\": false") && free.contains("\"blocking\": []"),
        "{free}"
    );
    let err = crate::fixture::run_err(&["query", s(&npz), "--config", "41,-10,160,20"]);
    assert!(
        err.contains("traverse1: 41 is not on the grid 0:10:350"),
        "{err}"
    );
}

#[test]
fn fast_engine_gives_the_same_bytes_for_one_and_two_threads() {
    let f = Fixture::new();
    let task = f.double_turret();
    let (one, two) = (f.path("one.npz"), f.path("two.npz"));
    for (out, threads) in [(&one, "1"), (&two, "2")] {
        run_ok(&[
            "compute",
            s(&task),
            "--out",
            s(out),
            "--step",
            "6,7,6,7",
            "--threads",
            threads,
            "--quiet",
        ]);
    }
    let (a, b) = (
        CSpace::read_npz(&one).unwrap(),
        CSpace::read_npz(&two).unwrap(),
    );
    assert_eq!(a.occupancy(), b.occupancy());
    assert_eq!(a.factors(), b.factors());
    assert_eq!(a.meta().stats, b.meta().stats);
}

#[test]
fn compare_reports_where_the_two_ways_differ_and_enforces_max_diff() {
    let f = Fixture::new();
    let task = f.double_turret();
    let (cloud, surface) = (f.path("cloud.npz"), f.path("surface.npz"));
    run_ok(&[
        "compute",
        s(&task),
        "--out",
        s(&cloud),
        "--step",
        "10",
        "--quiet",
    ]);
    run_ok(&[
        "compute",
        s(&task),
        "--out",
        s(&surface),
        "--step",
        "10",
        "--method",
        "surface",
        "--quiet",
    ]);
    let out = run_ok(&["compare", s(&cloud), s(&surface)]);
    // The point-cloud distance is never below the surface distance: every difference is a
    // cell the surface method occupies and the point clouds do not.
    assert!(out.contains("0 occupied in the first only"), "{out}");
    let a = CSpace::read_npz(&cloud).unwrap();
    let b = CSpace::read_npz(&surface).unwrap();
    let c = cspace::cspace::compare(&a, &b).unwrap();
    assert!(c.only_second > 0 && c.only_first == 0, "{c:?}");
    assert!(c.percent_of_occupied() < 1.0, "{c:?}");
    assert!(!c.pairs.is_empty());
    let status = crate::fixture::cspace()
        .args(["compare", s(&cloud), s(&surface), "--max-diff", "0"])
        .output()
        .unwrap();
    assert!(!status.status.success());
    assert!(String::from_utf8_lossy(&status.stderr).contains("more than --max-diff 0%"));
    run_ok(&["compare", s(&cloud), s(&surface), "--max-diff", "1"]);
    // Without factors on one side, the pairs go unnamed, and the output says so.
    assert!(!out.contains("no pair is named"), "{out}");
    let alone = f.path("alone.npz");
    let step = [
        "--step",
        "10",
        "--quiet",
        "--method",
        "surface",
        "--occupancy-only",
    ];
    run_ok(&[&["compute", s(&task), "--out", s(&alone)], &step[..]].concat());
    let out = run_ok(&["compare", s(&cloud), s(&alone)]);
    assert!(
        out.contains("no pair is named") && out.contains("alone.npz holds no pair factors"),
        "{out}"
    );
    assert!(!out.contains("by the pair"), "{out}");
    let table = run_ok(&[
        "compare-spacing",
        s(&task),
        "--step",
        "20,35,20,35",
        "--spacings",
        "5.77,3",
    ]);
    assert_eq!(
        table
            .lines()
            .filter(|l| l.starts_with("| 5.77 |") || l.starts_with("| 3 |"))
            .count(),
        2,
        "{table}"
    );
}

/// The paper's path's motion profile, read back: speeds and accelerations within the limits,
/// axes ending at the goal (circular axes unwrapped), incremental columns starting at zero.
fn the_profile_keeps_its_limits(f: &Fixture, task: &Path, npz: &Path, ends: &[&str]) {
    let profile = f.path("profile.csv");
    let mut args = vec![
        "plan",
        s(task),
        "--cspace",
        s(npz),
        "--profile",
        s(&profile),
        "--max-speed",
        "2",
        "--max-accel",
        "4",
        "--dt",
        "0.02",
    ];
    args.extend(ends.iter().copied());
    run_ok(&args);
    let text = std::fs::read_to_string(&profile).unwrap();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert!(rows[0][5..].iter().all(|&v| v == 0.0));
    let last = rows.last().unwrap();
    for (k, goal) in [264.0, 0.0, 10.0, -10.0].iter().enumerate() {
        assert!(((last[1 + k] - goal) % 360.0).abs() < 1e-9, "{last:?}");
    }
    let (mut vmax, mut amax) = (0.0f64, 0.0f64);
    for w in rows.windows(3) {
        let (d0, d1) = (w[1][0] - w[0][0], w[2][0] - w[1][0]);
        for ((a, b), c) in w[0][1..5].iter().zip(&w[1][1..5]).zip(&w[2][1..5]) {
            let (v0, v1) = ((b - a) / d0, (c - b) / d1);
            vmax = vmax.max(v0.abs()).max(v1.abs());
            amax = amax.max(((v1 - v0) / ((d0 + d1) / 2.0)).abs());
        }
    }
    assert!(vmax <= 2.0 * 1.0001 && vmax > 1.9, "speed {vmax}");
    assert!(amax <= 4.0 * 1.05, "acceleration {amax}");
}

/// The paper's start and goal on the example at full density: both planners find paths,
/// they verify, and a start in collision is refused with the pair that blocks it.
#[test]
fn plan_and_verify_the_papers_path() {
    let f = Fixture::new();
    let task = f.double_turret();
    let npz = f.path("dt.npz");
    run_ok(&["compute", s(&task), "--out", s(&npz), "--quiet"]);
    let (nd, two) = (f.path("nd.csv"), f.path("2d2d.csv"));
    let ends = ["--start", "40,-10,160,16", "--goal", "264,0,10,-10"];
    let plan = |planner: &str, out: &std::path::Path| {
        let mut args = vec![
            "plan",
            s(&task),
            "--cspace",
            s(&npz),
            "--planner",
            planner,
            "--out",
            s(out),
        ];
        args.extend(ends);
        run_ok(&args)
    };
    let found_nd = plan("astar", &nd);
    let found_2d = plan("astar-2d2d", &two);
    let seconds = |out: &str| -> f64 {
        out.split("cost ")
            .nth(1)
            .unwrap()
            .split(' ')
            .next()
            .unwrap()
            .parse()
            .unwrap()
    };
    // At 2 deg/s a grid step takes a second; the full search is never slower.
    assert!(
        seconds(&found_nd) <= seconds(&found_2d),
        "{found_nd} {found_2d}"
    );
    let rows = std::fs::read_to_string(&nd).unwrap();
    assert!(
        rows.starts_with("# positions are continuous (unwrapped)")
            && rows.contains("\ntime,traverse1,elevation1,traverse2,elevation2\n0,40,-10,160,16\n"),
        "{rows}"
    );
    // The goal's traverse1 = 264 is reached going down through 0: -96, as the path moved.
    assert!(rows.trim_end().ends_with(",-96,0,10,-10"), "{rows}");
    the_profile_keeps_its_limits(&f, &task, &npz, &ends);
    for path in [&nd, &two] {
        let out = run_ok(&[
            "verify",
            s(&task),
            s(path),
            "--method",
            "point-cloud",
            "--resolution",
            "0.5",
        ]);
        assert!(out.contains("safe:"), "{out}");
    }
    let err = crate::fixture::run_err(&[
        "plan",
        s(&task),
        "--cspace",
        s(&npz),
        "--start",
        "0,-10,180,-10",
        "--goal",
        "264,0,10,-10",
    ]);
    assert!(
        err.contains("--start") && err.contains("in collision") && err.contains("g1--g2"),
        "{err}"
    );
}

/// On a motion-certified C-space the full search still finds the paper's path, the 2-D + 2-D
/// decomposition does not and says so, and the path found verifies.
#[test]
fn on_a_motion_certified_cspace_the_full_search_finds_the_papers_path() {
    let f = Fixture::new();
    let task = f.double_turret();
    let ends = ["--start", "40,-10,160,16", "--goal", "264,0,10,-10"];
    let certified = f.path("certified.npz");
    run_ok(&[
        "compute",
        s(&task),
        "--out",
        s(&certified),
        "--certify-motion",
        "--quiet",
    ]);
    let mut args = vec![
        "plan",
        s(&task),
        "--cspace",
        s(&certified),
        "--planner",
        "astar-2d2d",
    ];
    args.extend(ends);
    let out = crate::fixture::cspace().args(&args).output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(!out.status.success());
    assert!(
        text.contains("2-D + 2-D decomposition finds no path")
            && text.contains("full 4-D search does find one"),
        "{text}"
    );
    let safe = f.path("safe.csv");
    let mut args = vec![
        "plan",
        s(&task),
        "--cspace",
        s(&certified),
        "--out",
        s(&safe),
    ];
    args.extend(ends);
    run_ok(&args);
    let out = run_ok(&["verify", s(&task), s(&safe), "--method", "point-cloud"]);
    assert!(out.contains("safe:"), "{out}");
}

/// A C-space computed with `--step` over the task is planned on at its own steps, and one of
/// another safe distance is another task's.
#[test]
fn a_cspace_computed_with_a_step_is_planned_on_at_its_steps() {
    let f = Fixture::new();
    let task = f.double_turret();
    let coarse = f.path("coarse.npz");
    run_ok(&[
        "compute",
        s(&task),
        "--out",
        s(&coarse),
        "--step",
        "10",
        "--quiet",
    ]);
    let coarse_path = f.path("coarse.csv");
    let plan_coarse = |task: &Path| {
        let args = [
            "plan",
            s(task),
            "--cspace",
            s(&coarse),
            "--start",
            "40,-10,160,20",
            "--goal",
            "260,0,10,-10",
            "--out",
            s(&coarse_path),
        ];
        crate::fixture::cspace().args(args).output().unwrap()
    };
    let out = plan_coarse(&task);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rows = std::fs::read_to_string(&coarse_path).unwrap();
    for row in rows.lines().filter(|l| !l.starts_with('#')).skip(1) {
        for v in row.split(',').skip(1) {
            let v: f64 = v.parse().unwrap();
            assert_eq!(v.rem_euclid(10.0), 0.0, "{row}: off the 10-degree grid");
        }
    }
    // Another safe distance is another task.
    let wider = f.wider_task(&task);
    let err = String::from_utf8_lossy(&plan_coarse(&wider).stderr).into_owned();
    assert!(err.contains("computed for another task"), "{err}");
}

/// A set cancel flag stops every engine at its first progress report, with the library's
/// own error: the Python package's Ctrl-C relies on it (its own test times the stop).
#[test]
fn a_cancelled_compute_returns_interrupted() {
    let f = Fixture::new();
    let scene =
        std::sync::Arc::new(Scene::load(&f.double_turret(), &LoadOptions::default()).unwrap());
    let cancel = std::sync::atomic::AtomicBool::new(true);
    for (engine, method) in [
        (Engine::Fast, Method::PointCloud),
        (Engine::Fast, Method::Surface { solid: false }),
        (Engine::Reference(Variant::Corrected), Method::PointCloud),
        (
            Engine::Reference(Variant::Corrected),
            Method::Surface { solid: true },
        ),
    ] {
        let options = ComputeOptions {
            engine,
            method,
            cancel: Some(&cancel),
            ..ComputeOptions::default()
        };
        let result = compute(&scene, &options, &|_| {});
        assert!(
            matches!(result, Err(cspace::Error::Interrupted)),
            "{engine:?} {method:?}: {:?}",
            result.map(|c| c.meta().occupied_cells)
        );
    }
}

/// Combinations that cannot mean what they say are refused by the library itself, before
/// any work, naming the option at fault (the CLI refuses them too, with its flags).
#[test]
fn the_library_refuses_options_that_do_not_go_together() {
    let f = Fixture::new();
    let scene =
        std::sync::Arc::new(Scene::load(&f.double_turret(), &LoadOptions::default()).unwrap());
    let stored = compute(&scene, &ComputeOptions::default(), &|_| {}).unwrap();
    let reference = Engine::Reference(Variant::Corrected);
    let cases = [
        (
            ComputeOptions {
                engine: reference,
                certify_motion: true,
                ..ComputeOptions::default()
            },
            "certify_motion",
        ),
        (
            ComputeOptions {
                engine: reference,
                reuse: Some(&stored),
                ..ComputeOptions::default()
            },
            "reuse",
        ),
        (
            ComputeOptions {
                engine: Engine::Reference(Variant::PaperLiteral),
                method: Method::Surface { solid: false },
                ..ComputeOptions::default()
            },
            "paper_literal",
        ),
        (
            ComputeOptions {
                threads: Some(0),
                ..ComputeOptions::default()
            },
            "threads",
        ),
        (
            ComputeOptions {
                engine: reference,
                occupancy_only: true,
                ..ComputeOptions::default()
            },
            "occupancy_only",
        ),
    ];
    for (options, field) in cases {
        match compute(&scene, &options, &|_| panic!("work started for {field}")) {
            Err(cspace::Error::Setting { setting, .. }) => assert_eq!(setting.name(), field),
            other => panic!("{field}: {:?}", other.map(|c| c.meta().occupied_cells)),
        }
    }
}

/// The built-in double turret with every axis at 10 degrees, loaded.
fn double_turret_at_ten_degrees(f: &Fixture) -> std::sync::Arc<Scene> {
    let options = LoadOptions {
        steps: Some(vec![10.0]),
        ..LoadOptions::default()
    };
    std::sync::Arc::new(Scene::load(&f.double_turret(), &options).unwrap())
}

/// The fast engine behind the engines' common trait, cell by cell through the sweep,
/// answers as its factors do, both ways.
#[test]
fn the_fast_engine_cell_by_cell_equals_its_factors() {
    let f = Fixture::new();
    let scene = double_turret_at_ten_degrees(&f);
    for method in [Method::PointCloud, Method::Surface { solid: false }] {
        let options = ComputeOptions {
            method,
            ..ComputeOptions::default()
        };
        let factored = compute(&scene, &options, &|_| {}).unwrap();
        let oracle = cspace::collision::Oracle::new(scene.clone(), method);
        let by_cell = cspace::sweep::sweep(&scene, &oracle, &|_| {}, None).unwrap();
        assert!(by_cell.contains(&1) && by_cell.contains(&0), "{method:?}");
        assert_eq!(by_cell, factored.occupancy(), "{method:?}");
    }
}

/// A factor computed in slabs of its first axis, as shards and cluster workers compute it,
/// is the whole factor's bytes, however the slabs are cut.
#[test]
fn factor_slabs_put_together_equal_the_whole_factor() {
    let f = Fixture::new();
    let scene = double_turret_at_ten_degrees(&f);
    for method in [Method::PointCloud, Method::Surface { solid: false }] {
        let oracle = cspace::collision::Oracle::new(scene.clone(), method);
        let stats = cspace::collision::Stats::default();
        for pair in 0..scene.pairs().len() {
            let whole = oracle.pair_factor(pair, &stats, &|_| {});
            let n = whole.shape[0];
            for cuts in [vec![0, n], vec![0, 1, n], vec![0, n / 3, n / 2, n - 1, n]] {
                let mut cells = Vec::new();
                for w in cuts.windows(2).filter(|w| w[0] < w[1]) {
                    let slab = oracle.pair_factor_slab(pair, w[0]..w[1], &stats, &|_| {});
                    assert_eq!(slab.shape[0], w[1] - w[0]);
                    cells.extend(slab.cells);
                }
                assert_eq!(cells, whole.cells, "{method:?} pair {pair} cut at {cuts:?}");
            }
        }
    }
}

/// Two arms of capsules (cylinders capped by spheres) that cross: at 5-degree steps a box
/// of two cells moves a link farther than delta, so only the solids' cores prove boxes
/// colliding. Some are, and the C-space is still brute force's, hollow and solid.
#[test]
fn sunk_capsules_certify_colliding_boxes_and_agree_with_brute_force() {
    let f = Fixture::new();
    let limit = "<limit lower=\"-3.2\" upper=\"3.2\" effort=\"1\" velocity=\"1\"/>";
    let capsule = |length: f64, radius: f64| {
        format!(
            "<collision><origin xyz=\"{} 0 0\" rpy=\"0 1.5707963 0\"/><geometry>\
             <cylinder radius=\"{radius}\" length=\"{length}\"/></geometry></collision>\
             <collision><origin xyz=\"{length} 0 0\"/><geometry><sphere radius=\"{radius}\"/>\
             </geometry></collision>",
            length / 2.0
        )
    };
    let mut urdf = String::from("<robot name=\"capsules\"><link name=\"world\"/>\n");
    let mut axes = String::new();
    for (side, x, yaw) in [("L", 0.0, 0.0), ("R", 0.6, std::f64::consts::PI)] {
        urdf += &format!(
            "<link name=\"{side}_base\"/><joint name=\"{side}_mount\" type=\"fixed\">\
             <parent link=\"world\"/><child link=\"{side}_base\"/>\
             <origin xyz=\"{x} 0 0\" rpy=\"0 0 {yaw}\"/></joint>\n\
             <link name=\"{side}_1\">{}</link><joint name=\"{side}_j1\" type=\"revolute\">\
             <parent link=\"{side}_base\"/><child link=\"{side}_1\"/><axis xyz=\"0 0 1\"/>{limit}</joint>\n\
             <link name=\"{side}_2\">{}</link><joint name=\"{side}_j2\" type=\"revolute\">\
             <parent link=\"{side}_1\"/><child link=\"{side}_2\"/><origin xyz=\"0.4 0 0\"/>\
             <axis xyz=\"0 0 1\"/>{limit}</joint>\n",
            capsule(0.4, 0.05),
            capsule(0.3, 0.04)
        );
        for j in ["j1", "j2"] {
            axes += &format!("[[axis]]\njoint = \"{side}_{j}\"\nstart = -30\nend = 30\nstep = 5\n");
        }
    }
    urdf += "</robot>\n";
    f.write("capsules.urdf", &urdf);
    let task = f.write(
        "task.toml",
        &format!("robot = \"capsules.urdf\"\nsafe_distance = 0.01\npoint_spacing = 0.01\n{axes}"),
    );
    let scene = std::sync::Arc::new(Scene::load(&task, &LoadOptions::default()).unwrap());
    for solid in [false, true] {
        let method = Method::Surface { solid };
        let oracle = cspace::collision::Oracle::new(scene.clone(), method);
        let stats = cspace::collision::Stats::default();
        for pair in 0..scene.pairs().len() {
            oracle.pair_factor(pair, &stats, &|_| {});
        }
        let sunk = stats.sunk_boxes.into_inner();
        assert!(sunk > 20, "{sunk} boxes proven colliding by the cores");
        let (fast, reference) = both_with(&task, method);
        assert_eq!(reference.meta().engine, "surface-reference");
        assert!(fast.occupancy().contains(&0) && fast.occupancy().contains(&1));
        assert!(fast.occupancy() == reference.occupancy(), "solid {solid}");
    }
}

/// The pairs of a file without factors are found at the cell from the task, and a cell whose
/// stored state the engine contradicts is refused, not reported with no pair.
#[test]
fn blocking_pairs_without_factors_come_from_the_task_and_must_agree_with_it() {
    use cspace::cspace::section::{Section, UNKNOWN};
    use cspace::explore::stored_section;
    use cspace::planning::BlockingPairs;
    let f = Fixture::new();
    let scene = std::sync::Arc::new(
        Scene::load(&f.double_turret_at(20, 10), &LoadOptions::default()).unwrap(),
    );
    let options = ComputeOptions {
        occupancy_only: true,
        ..ComputeOptions::default()
    };
    let mut alone = compute(&scene, &options, &|_| {}).unwrap();
    let full = compute(&scene, &ComputeOptions::default(), &|_| {}).unwrap();
    let shape = full.grid_shape();
    let occupied = full.occupancy().iter().position(|&c| c == 1).unwrap();
    let free = full.occupancy().iter().position(|&c| c == 0).unwrap();
    let [occupied, free] = [occupied, free].map(|k| shape.unflat(k));
    let from_factors = BlockingPairs::new(&full, None);
    let from_task = BlockingPairs::new(&alone, Some(&scene));
    assert!(!BlockingPairs::new(&alone, None).can_name());
    for cell in [&occupied, &free] {
        assert_eq!(
            from_task.at(cell).unwrap(),
            from_factors.at(cell).unwrap(),
            "{cell:?}"
        );
    }
    assert!(!from_task.at(&occupied).unwrap().1.is_empty());
    // Sections through both cells, each of the two pairs of axes: the factors' labels.
    let naming = from_task.naming_oracle().cloned();
    assert!(naming.is_some() && from_factors.naming_oracle().is_none());
    let sections = [[0, 2], [1, 3]];
    for (axes, cell) in sections.iter().flat_map(|a| [(a, &occupied), (a, &free)]) {
        assert_eq!(
            stored_section(&alone, naming.as_deref(), axes, cell).unwrap(),
            Section::new(&full, axes, cell),
            "{axes:?} {cell:?}"
        );
    }
    let unnamed = stored_section(&alone, None, &[0, 2], &occupied).unwrap();
    assert!(unnamed.labels.contains(&UNKNOWN));
    for cell in [&occupied, &free] {
        let k = shape.flat(cell);
        alone.damage().1[k] ^= 1;
        let err = BlockingPairs::new(&alone, Some(&scene))
            .at(cell)
            .unwrap_err()
            .to_string();
        assert!(err.contains("not computed for this task"), "{err}");
        let err = stored_section(&alone, naming.as_deref(), &[0, 2], cell)
            .unwrap_err()
            .to_string();
        assert!(err.contains("not computed for this task"), "{err}");
        alone.damage().1[k] ^= 1;
    }
}
