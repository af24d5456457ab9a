//! Bad input of every kind the commands read — URDF, meshes, SRDF, task file, CSV, `.npz`,
//! flags — each run as a user runs it, under a memory limit (`ulimit -v`) and a time limit.
//! Every case must end with exit status 1 (2 for clap's own usage errors), an `error:`
//! message that names the file or flag and the field or line at fault, and no panic.

mod coordination;
mod second_round;

use crate::fixture::{s, Fixture, BALL_URDF};
use cspace::cspace::CSpace;
use std::path::PathBuf;
use std::process::Command;

/// Virtual memory a case may use (KiB): 2 GiB, far below what the runaways would take.
const MEMORY_KIB: u64 = 2 << 20;

/// Seconds a case may take.
const SECONDS: u64 = 60;

struct Case {
    name: &'static str,
    /// Writes the case's files and returns the command's arguments.
    setup: fn(&Fixture) -> Vec<String>,
    /// What stderr must contain.
    expect: &'static [&'static str],
    /// Exit status: 1, or clap's 2.
    code: i32,
}

const fn case(
    name: &'static str,
    setup: fn(&Fixture) -> Vec<String>,
    expect: &'static [&'static str],
) -> Case {
    Case {
        name,
        setup,
        expect,
        code: 1,
    }
}

fn args(list: &[&str]) -> Vec<String> {
    list.iter().map(|a| a.to_string()).collect()
}

fn p(f: &Fixture, name: &str) -> String {
    s(&f.path(name)).to_string()
}

/// The ball-and-box task with `from` replaced by `to` in its URDF.
fn urdf_with(f: &Fixture, from: &str, to: &str) -> PathBuf {
    assert!(BALL_URDF.contains(from), "`{from}` is not in the URDF");
    let task = f.ball_and_box("");
    f.write("ball.urdf", &BALL_URDF.replacen(from, to, 1));
    task
}

/// `info` on the ball-and-box task with its URDF edited.
fn info_urdf(f: &Fixture, from: &str, to: &str) -> Vec<String> {
    let task = urdf_with(f, from, to);
    args(&["info", s(&task)])
}

/// `info` on the ball-and-box task with its task text edited.
fn info_task(f: &Fixture, from: &str, to: &str) -> Vec<String> {
    let task = f.ball_and_box("");
    let text = std::fs::read_to_string(&task).unwrap();
    assert!(text.contains(from), "`{from}` is not in the task");
    f.write("task.toml", &text.replacen(from, to, 1));
    args(&["info", s(&task)])
}

/// `info` on the ball-and-box task with text added to its task file.
fn info_task_plus(f: &Fixture, extra: &str) -> Vec<String> {
    let task = f.ball_and_box("");
    let text = std::fs::read_to_string(&task).unwrap();
    f.write("task.toml", &format!("{text}{extra}"));
    args(&["info", s(&task)])
}

/// The ball-and-box scene with its ball made a mesh `file` holding `bytes`.
fn mesh_scene(f: &Fixture, file: &str, bytes: &[u8]) -> Vec<String> {
    let task = urdf_with(
        f,
        r#"<sphere radius="0.05"/>"#,
        &format!(r#"<mesh filename="{file}"/>"#),
    );
    std::fs::write(f.path(file), bytes).unwrap();
    args(&["info", s(&task)])
}

fn cube_stl() -> Vec<u8> {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("c.stl");
    let cube = cspace::geometry::TriangleMesh::cuboid(glam::DVec3::splat(0.05));
    cspace::scene::write_stl(&path, &cube).unwrap();
    std::fs::read(path).unwrap()
}

/// A small valid C-space of the ball-and-box task, computed by the fast engine.
fn npz(f: &Fixture) -> (PathBuf, PathBuf) {
    let task = f.ball_and_box("");
    let out = f.path("c.npz");
    crate::fixture::run_ok(&["compute", s(&task), "--out", s(&out), "--quiet"]);
    (task, out)
}

/// A C-space's parts, open to damage.
struct Parts<'c> {
    meta: &'c mut cspace::cspace::Meta,
    occupancy: &'c mut Vec<u8>,
    factors: &'c mut Vec<Vec<u8>>,
}

/// The C-space of [`npz`] changed by `edit` and written back (resealed when `seal`).
fn tampered(f: &Fixture, seal: bool, edit: fn(&mut Parts)) -> Vec<String> {
    let (_, path) = npz(f);
    let mut c = CSpace::read_npz(&path).unwrap();
    let (meta, occupancy, factors) = c.damage();
    edit(&mut Parts {
        meta,
        occupancy,
        factors,
    });
    if seal {
        let (meta, occupancy, factors) = c.into_parts();
        c = CSpace::from_parts(meta, occupancy, factors);
    }
    c.write_npz(&path).unwrap();
    args(&["info", s(&path)])
}

/// Swaps a free and an occupied cell of the first factor: the counts still hold.
fn swap_cells(c: &mut Parts) {
    let f = &mut c.factors[0];
    let one = f.iter().position(|&v| v == 1).unwrap();
    let zero = f.iter().position(|&v| v == 0).unwrap();
    f.swap(one, zero);
}

/// An `.npz` of the given raw arrays.
fn raw_npz(path: &std::path::Path, meta: &[u8], occupancy: ndarray::ArrayD<f64>) {
    let file = std::fs::File::create(path).unwrap();
    let mut npz = ndarray_npy::NpzWriter::new(file);
    npz.add_array("meta", &ndarray::Array1::from(meta.to_vec()))
        .unwrap();
    npz.add_array("occupancy", &occupancy).unwrap();
    npz.finish().unwrap();
}

fn meta_json(f: &Fixture, edit: fn(&mut serde_json::Value)) -> Vec<u8> {
    let (_, path) = npz(f);
    let c = CSpace::read_npz(&path).unwrap();
    let mut v = serde_json::to_value(c.meta()).unwrap();
    edit(&mut v);
    serde_json::to_vec(&v).unwrap()
}

fn path_csv(f: &Fixture, csv: &str) -> Vec<String> {
    let task = f.ball_and_box("");
    let path = f.write("path.csv", csv);
    args(&["verify", s(&task), s(&path), "--method", "point-cloud"])
}

fn mkfifo(path: &std::path::Path) -> bool {
    Command::new("mkfifo")
        .arg(path)
        .status()
        .is_ok_and(|s| s.success())
}

fn four_axis_npz(f: &Fixture) -> (PathBuf, PathBuf) {
    let task = f.double_turret();
    let out = f.path("dt.npz");
    crate::fixture::run_ok(&[
        "compute",
        s(&task),
        "--out",
        s(&out),
        "--step",
        "30,35,30,35",
        "--quiet",
    ]);
    (task, out)
}

const TWO_ROBOT_JOINTS: &str = r#"<joint name="mount" type="fixed">"#;

fn cases() -> Vec<Case> {
    [
        urdf_the_document_cases(),
        urdf_numbers_1_cases(),
        urdf_numbers_2_cases(),
        meshes_1_cases(),
        meshes_2_cases(),
        point_clouds_that_would_cases(),
        srdf_cases(),
        xacro_packages_moveit_srdfs_1_cases(),
        xacro_packages_moveit_srdfs_2_cases(),
        scenes_composed_in_the_cases(),
        task_file_1_cases(),
        task_file_2_cases(),
        path_and_configuration_csv_cases(),
        c_space_files_1_cases(),
        c_space_files_2_cases(),
        outputs_that_would_destroy_cases(),
        flags_1_cases(),
        flags_2_cases(),
        flags_3_cases(),
        second_round::stores_cases(),
        second_round::checkpoints_and_profiles_cases(),
        second_round::xacro_and_xml_cases(),
        second_round::srdf_matrix_and_composed_cases(),
        coordination::coordination_cases(),
    ]
    .into_iter()
    .flatten()
    .collect()
}

/// `cspace plan` of the ball and box by RRT-Connect, with `more` arguments.
fn rrt_connect_ball(f: &Fixture, more: &[&str]) -> Vec<String> {
    rrt_connect_ball_from(f, "-0.2,-0.25", more)
}

/// [`rrt_connect_ball`] from `start`.
fn rrt_connect_ball_from(f: &Fixture, start: &str, more: &[&str]) -> Vec<String> {
    let task = f.ball_and_box("");
    let mut a = args(&[
        "plan",
        s(&task),
        "--planner",
        "rrt-connect",
        &format!("--start={start}"),
        "--goal=0.4,0.25",
    ]);
    a.extend(more.iter().map(|m| m.to_string()));
    a
}

/// Bad inputs: URDF: the document. Long because it is a table, one entry per case.
fn urdf_the_document_cases() -> Vec<Case> {
    vec![
        case(
            "urdf empty",
            |f| info_urdf(f, BALL_URDF, ""),
            &["ball.urdf", "the file is empty"],
        ),
        case(
            "urdf truncated",
            |f| {
                let task = f.ball_and_box("");
                f.write("ball.urdf", &BALL_URDF[..BALL_URDF.len() / 2]);
                args(&["info", s(&task)])
            },
            &["ball.urdf", "not well-formed XML", " at 13:"],
        ),
        case(
            "urdf not xml",
            |f| info_urdf(f, BALL_URDF, "hello robot"),
            &["ball.urdf", "not well-formed XML"],
        ),
        case(
            "urdf root not robot",
            |f| info_urdf(f, BALL_URDF, "<sdf version=\"1.6\"><model/></sdf>"),
            &["ball.urdf", "line 1", "root element is <sdf>"],
        ),
        case(
            "urdf not utf-8",
            |f| {
                let task = f.ball_and_box("");
                std::fs::write(f.path("ball.urdf"), b"<robot name=\"\xff\xfe\"/>").unwrap();
                args(&["info", s(&task)])
            },
            &["ball.urdf", "not UTF-8"],
        ),
        case(
            "urdf two links of one name",
            |f| info_urdf(f, r#"<link name="carriage"/>"#, r#"<link name="ball"/>"#),
            &["ball.urdf", "two links are named `ball`", "line"],
        ),
        case(
            "urdf two joints of one name",
            |f| info_urdf(f, r#"<joint name="y""#, r#"<joint name="x""#),
            &["ball.urdf", "two joints are named `x`", "first at line"],
        ),
        case(
            "urdf prismatic without limit",
            |f| {
                info_urdf(
                    f,
                    r#"<axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/>"#,
                    r#"<axis xyz="0 1 0"/>"#,
                )
            },
            &["ball.urdf", "joint `y` is prismatic but has no <limit>"],
        ),
    ]
}

/// Bad inputs: URDF: numbers (1 of 2). Long because it is a table, one entry per case.
fn urdf_numbers_1_cases() -> Vec<Case> {
    vec![
        case(
            "urdf NaN in a joint origin",
            |f| info_urdf(f, r#"<origin xyz="0.3 0 0""#, r#"<origin xyz="0.3 NaN 0""#),
            &[
                "ball.urdf",
                "joint `mount`",
                "xyz",
                "NaN is not a finite number",
            ],
        ),
        case(
            "urdf inf in a joint rpy",
            |f| info_urdf(f, r#"rpy="0 0 0""#, r#"rpy="0 inf 0""#),
            &["ball.urdf", "joint `mount`", "rpy", "inf is not a finite"],
        ),
        case(
            "urdf 1e300 m origin",
            |f| info_urdf(f, r#"<origin xyz="0.3 0 0""#, r#"<origin xyz="1e300 0 0""#),
            &["ball.urdf", "joint `mount`", "outside"],
        ),
        case(
            "urdf origin not a number",
            |f| info_urdf(f, r#"<origin xyz="0.3 0 0""#, r#"<origin xyz="a b c""#),
            &["ball.urdf", "line", "`a` is not a number"],
        ),
        case(
            "urdf origin with two numbers",
            |f| info_urdf(f, r#"<origin xyz="0.3 0 0""#, r#"<origin xyz="0.3 0""#),
            &["ball.urdf", "joint `mount`", "3 numbers expected, found 2"],
        ),
        case(
            "urdf NaN in a collision origin",
            |f| {
                info_urdf(
                    f,
                    r#"<collision><geometry><sphere"#,
                    r#"<collision><origin xyz="0 0 nan"/><geometry><sphere"#,
                )
            },
            &["ball.urdf", "link `ball` <collision>", "not a finite"],
        ),
        case(
            "urdf NaN mimic multiplier",
            |f| {
                info_urdf(
                    f,
                    r#"<axis xyz="0 1 0"/>"#,
                    r#"<axis xyz="0 1 0"/><mimic joint="x" multiplier="NaN"/>"#,
                )
            },
            &["ball.urdf", "joint `y`", "multiplier", "not a finite"],
        ),
        case(
            "urdf inf mimic offset",
            |f| {
                info_urdf(
                    f,
                    r#"<axis xyz="0 1 0"/>"#,
                    r#"<axis xyz="0 1 0"/><mimic joint="x" offset="-inf"/>"#,
                )
            },
            &["ball.urdf", "joint `y`", "offset"],
        ),
        case(
            "urdf NaN joint limit",
            |f| {
                info_urdf(
                    f,
                    r#"<limit lower="-1" upper="1""#,
                    r#"<limit lower="NaN" upper="1""#,
                )
            },
            &["ball.urdf", "joint `x`", "lower", "not a finite"],
        ),
        case(
            "urdf negative velocity limit",
            |f| {
                info_urdf(
                    f,
                    r#"effort="1" velocity="1""#,
                    r#"effort="1" velocity="-1""#,
                )
            },
            &["ball.urdf", "joint `x`", "velocity"],
        ),
        case(
            "urdf negative box size",
            |f| {
                info_urdf(
                    f,
                    r#"<box size="0.2 0.2 0.2"/>"#,
                    r#"<box size="0.2 -0.2 0.2"/>"#,
                )
            },
            &["ball.urdf", "link `block`", "-0.2 is not positive"],
        ),
        case(
            "urdf zero sphere radius",
            |f| info_urdf(f, r#"<sphere radius="0.05"/>"#, r#"<sphere radius="0"/>"#),
            &["ball.urdf", "link `ball`", "radius", "not positive"],
        ),
        case(
            "urdf cylinder thinner than a micrometre",
            |f| {
                info_urdf(
                    f,
                    r#"<sphere radius="0.05"/>"#,
                    r#"<cylinder radius="0.05" length="1e-200"/>"#,
                )
            },
            &["ball.urdf", "link `ball`", "below the smallest size"],
        ),
        case(
            "urdf infinite cylinder",
            |f| {
                info_urdf(
                    f,
                    r#"<sphere radius="0.05"/>"#,
                    r#"<cylinder radius="0.05" length="inf"/>"#,
                )
            },
            &["ball.urdf", "link `ball`", "length", "not a finite"],
        ),
    ]
}

/// Bad inputs: URDF: numbers (2 of 2). Long because it is a table, one entry per case.
fn urdf_numbers_2_cases() -> Vec<Case> {
    vec![
        case(
            "urdf NaN mesh scale",
            |f| {
                info_urdf(
                    f,
                    r#"<sphere radius="0.05"/>"#,
                    r#"<mesh filename="m.stl" scale="1 NaN 1"/>"#,
                )
            },
            &["ball.urdf", "link `ball`", "scale", "not a finite"],
        ),
        case(
            "urdf axis without direction",
            |f| info_urdf(f, r#"<axis xyz="1 0 0"/>"#, r#"<axis xyz="0 0 0"/>"#),
            &["ball.urdf", "joint `x`", "no direction"],
        ),
        case(
            "urdf joint to a missing link",
            |f| info_urdf(f, r#"<child link="block"/>"#, r#"<child link="blocks"/>"#),
            &[
                "ball.urdf",
                "joint `mount`",
                "`blocks`, which does not exist",
            ],
        ),
        case(
            "urdf planar joint as an axis",
            |f| {
                info_urdf(
                    f,
                    r#"<joint name="x" type="prismatic">"#,
                    r#"<joint name="x" type="planar">"#,
                )
            },
            &[
                "task.toml",
                "axis[0].joint",
                "joint `x` is planar or floating",
                "[[robot]] base",
            ],
        ),
        case(
            "urdf capsule",
            |f| {
                info_urdf(
                    f,
                    r#"<sphere radius="0.05"/>"#,
                    r#"<capsule radius="0.05" length="0.1"/>"#,
                )
            },
            &["ball.urdf", "link `ball`", "capsules are not supported"],
        ),
        case(
            "urdf two roots",
            |f| {
                info_urdf(
                    f,
                    TWO_ROBOT_JOINTS,
                    r#"<link name="stray"/><joint name="mount" type="fixed">"#,
                )
            },
            &["ball.urdf", "root"],
        ),
        case(
            "urdf a link with two parents",
            |f| {
                info_urdf(
                    f,
                    r#"<parent link="world"/><child link="block"/>"#,
                    r#"<parent link="world"/><child link="ball"/>"#,
                )
            },
            &["ball.urdf", "ball"],
        ),
        case(
            "robot path is a directory",
            |f| {
                let task = f.ball_and_box("");
                std::fs::remove_file(f.path("ball.urdf")).unwrap();
                std::fs::create_dir(f.path("ball.urdf")).unwrap();
                args(&["info", s(&task)])
            },
            &["ball.urdf", "is a directory"],
        ),
        case(
            "robot file missing",
            |f| info_task(f, r#"robot = "ball.urdf""#, r#"robot = "gone.urdf""#),
            &["task.toml", "field `robot`", "no such file", "gone.urdf"],
        ),
    ]
}

/// Bad inputs: meshes (1 of 2). Long because it is a table, one entry per case.
fn meshes_1_cases() -> Vec<Case> {
    vec![
        case(
            "mesh missing",
            |f| {
                let task = urdf_with(
                    f,
                    r#"<sphere radius="0.05"/>"#,
                    r#"<mesh filename="gone.stl"/>"#,
                );
                args(&["info", s(&task)])
            },
            &["gone.stl", "No such file"],
        ),
        case(
            "mesh is a FIFO",
            |f| {
                let task = urdf_with(
                    f,
                    r#"<sphere radius="0.05"/>"#,
                    r#"<mesh filename="pipe.stl"/>"#,
                );
                assert!(mkfifo(&f.path("pipe.stl")), "mkfifo");
                args(&["info", s(&task)])
            },
            &["pipe.stl", "not a regular file"],
        ),
        case(
            "mesh is /dev/zero",
            |f| {
                let task = urdf_with(
                    f,
                    r#"<sphere radius="0.05"/>"#,
                    r#"<mesh filename="zero.stl"/>"#,
                );
                std::os::unix::fs::symlink("/dev/zero", f.path("zero.stl")).unwrap();
                args(&["info", s(&task)])
            },
            &["zero.stl", "not a regular file"],
        ),
        case(
            "mesh binary STL truncated",
            |f| {
                let stl = cube_stl();
                mesh_scene(f, "m.stl", &stl[..stl.len() - 20])
            },
            &[
                "m.stl",
                "declares 12 triangles, which take 684 bytes; the file has 664",
            ],
        ),
        case(
            "mesh binary STL declaring 2^31 triangles, sparse",
            |f| {
                let args = mesh_scene(f, "big.stl", &[]);
                let file = std::fs::OpenOptions::new()
                    .write(true)
                    .open(f.path("big.stl"))
                    .unwrap();
                let mut header = vec![0u8; 84];
                header[80..84].copy_from_slice(&(1u32 << 31).to_le_bytes());
                std::io::Write::write_all(&mut &file, &header).unwrap();
                file.set_len(84 + 50 * (1u64 << 31)).unwrap();
                args
            },
            &[
                "big.stl",
                "more than the 1073741824 bytes an input may have",
            ],
        ),
        case(
            "mesh binary STL header count larger than the file",
            |f| {
                let mut stl = cube_stl();
                stl[80..84].copy_from_slice(&(1u32 << 31).to_le_bytes());
                mesh_scene(f, "m.stl", &stl)
            },
            &["m.stl", "declares 2147483648 triangles"],
        ),
        case(
            "mesh too short for STL",
            |f| mesh_scene(f, "m.stl", &[1, 2, 3]),
            &["m.stl", "too short for a binary STL"],
        ),
        case(
            "mesh ASCII STL bad number",
            |f| {
                mesh_scene(
                    f,
                    "m.stl",
                    b"solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0,5 0\n",
                )
            },
            &["m.stl", "line 5", "`0,5` is not a number"],
        ),
        case(
            "mesh ASCII STL facet of two vertices",
            |f| {
                mesh_scene(f, "m.stl", b"solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\nendfacet\n")
            },
            &["m.stl", "line 7", "2 vertices, not 3"],
        ),
        case(
            "mesh ASCII STL unknown keyword",
            |f| {
                mesh_scene(
                    f,
                    "m.stl",
                    b"solid s\nfacet normal 0 0 1\nouter loop\nvertx 0 0 0\n",
                )
            },
            &["m.stl", "line 4", "`vertx` is not an ASCII STL keyword"],
        ),
        case(
            "mesh ASCII STL truncated",
            |f| {
                mesh_scene(
                    f,
                    "m.stl",
                    b"solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n",
                )
            },
            &["m.stl", "line 2", "no `endfacet`"],
        ),
        case(
            "mesh OBJ index out of range",
            |f| mesh_scene(f, "m.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n"),
            &["m.obj", "line 4", "vertex 9 does not exist"],
        ),
    ]
}

/// Bad inputs: meshes (2 of 2). Long because it is a table, one entry per case.
fn meshes_2_cases() -> Vec<Case> {
    vec![
        case(
            "mesh OBJ NaN vertex",
            |f| mesh_scene(f, "m.obj", b"v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n"),
            &["m.obj", "line 2", "not finite"],
        ),
        case(
            "mesh OBJ face of two vertices",
            |f| mesh_scene(f, "m.obj", b"v 0 0 0\nv 1 0 0\nf 1 2\n"),
            &["m.obj", "line 3", "needs 3 vertices"],
        ),
        case(
            "mesh OBJ index 0",
            |f| mesh_scene(f, "m.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n"),
            &["m.obj", "line 4", "`0` is not a vertex index"],
        ),
        case(
            "mesh OBJ without faces",
            |f| mesh_scene(f, "m.obj", b"v 0 0 0\nv 1 0 0\n"),
            &["m.obj", "no triangles"],
        ),
        case(
            "mesh Collada that is not XML",
            |f| mesh_scene(f, "m.dae", b"<COLLADA><library_geometries>"),
            &["m.dae", "not a readable Collada file"],
        ),
        case(
            "mesh format unsupported",
            |f| mesh_scene(f, "m.ply", b"ply\n"),
            &["m.ply", "unsupported mesh format `.ply`"],
        ),
        case(
            "mesh scaled out of range",
            |f| {
                let task = urdf_with(
                    f,
                    r#"<sphere radius="0.05"/>"#,
                    r#"<mesh filename="m.stl" scale="1000 1000 1000"/>"#,
                );
                let mut cube = cube_stl();
                // Move one vertex 20 m out: 20 km once scaled.
                cube[96..100].copy_from_slice(&20.0f32.to_le_bytes());
                std::fs::write(f.path("m.stl"), cube).unwrap();
                args(&["info", s(&task)])
            },
            &["m.stl", "farther than 10000 m"],
        ),
    ]
}

/// Bad inputs: point clouds that would not fit. Long because it is a table, one entry per case.
fn point_clouds_that_would_cases() -> Vec<Case> {
    vec![
        case(
            "point spacing of a micrometre",
            |f| info_task(f, "point_spacing = 0.01", "point_spacing = 1e-6"),
            &[
                "point clouds at point_spacing = 0.000001 m",
                "points",
                "more than the limit",
                "raise point_spacing",
            ],
        ),
        case(
            "a 1000 m box",
            |f| {
                info_urdf(
                    f,
                    r#"<box size="0.2 0.2 0.2"/>"#,
                    r#"<box size="1000 1000 1000"/>"#,
                )
            },
            &["point clouds", "link `block`", "more than the limit"],
        ),
        case(
            "--max-points below the clouds",
            |f| {
                let task = f.ball_and_box("");
                args(&["info", s(&task), "--max-points", "10"])
            },
            &["point clouds", "10 points (--max-points)"],
        ),
    ]
}

/// Bad inputs: SRDF. Long because it is a table, one entry per case.
fn srdf_cases() -> Vec<Case> {
    vec![
        case(
            "srdf missing",
            |f| info_task_plus(f, "[collision]\nsrdf = \"gone.srdf\"\n"),
            &["task.toml", "collision.srdf", "no such file"],
        ),
        case(
            "srdf not xml",
            |f| {
                f.write("r.srdf", "<robot name=");
                info_task_plus(f, "[collision]\nsrdf = \"r.srdf\"\n")
            },
            &["r.srdf", "not well-formed XML"],
        ),
        case(
            "srdf disable without link2",
            |f| {
                f.write(
                    "r.srdf",
                    "<robot name=\"r\">\n<disable_collisions link1=\"ball\"/>\n</robot>",
                );
                info_task_plus(f, "[collision]\nsrdf = \"r.srdf\"\n")
            },
            &["r.srdf", "line 2", "without `link2`"],
        ),
        case(
            "srdf is a directory",
            |f| {
                std::fs::create_dir(f.path("r.srdf")).unwrap();
                info_task_plus(f, "[collision]\nsrdf = \"r.srdf\"\n")
            },
            &["r.srdf", "is a directory"],
        ),
    ]
}

/// Bad inputs: xacro, packages, MoveIt SRDFs (1 of 2). Long because it is a table, one entry per case.
fn xacro_packages_moveit_srdfs_1_cases() -> Vec<Case> {
    vec![
        case(
            "xacro with an undefined property",
            |f| {
                f.write("r.urdf.xacro", "<robot name=\"r\" xmlns:xacro=\"http://www.ros.org/wiki/xacro\">\n<link name=\"a\"><collision><geometry><sphere radius=\"${radius}\"/></geometry></collision></link>\n</robot>\n");
                info_task(f, r#"robot = "ball.urdf""#, r#"robot = "r.urdf.xacro""#)
            },
            &["r.urdf.xacro", "xacro:", "radius"],
        ),
        case(
            "xacro including a missing file",
            |f| {
                f.write("r.xacro", "<robot name=\"r\" xmlns:xacro=\"http://www.ros.org/wiki/xacro\"><xacro:include filename=\"gone.xacro\"/></robot>");
                info_task(f, r#"robot = "ball.urdf""#, r#"robot = "r.xacro""#)
            },
            &["r.xacro", "xacro:", "gone.xacro"],
        ),
        case(
            "xacro using an unsupported Python construct",
            |f| {
                f.write("r.xacro", "<robot name=\"r\" xmlns:xacro=\"http://www.ros.org/wiki/xacro\">\n\n<xacro:property name=\"f\" value=\"${lambda x: x}\" lazy_eval=\"false\"/>\n</robot>");
                info_task(f, r#"robot = "ball.urdf""#, r#"robot = "r.xacro""#)
            },
            &["r.xacro:3:", "lambda expressions are not supported"],
        ),
        case(
            "xacro calling an unknown macro",
            |f| {
                f.write("r.xacro", "<robot name=\"r\" xmlns:xacro=\"http://www.ros.org/wiki/xacro\">\n<xacro:no_such_macro a=\"1\"/>\n</robot>");
                info_task(f, r#"robot = "ball.urdf""#, r#"robot = "r.xacro""#)
            },
            &["r.xacro:2:", "unknown macro name: xacro:no_such_macro"],
        ),
        case(
            "xacro macro recursing without end",
            |f| {
                f.write("r.xacro", "<robot name=\"r\" xmlns:xacro=\"http://www.ros.org/wiki/xacro\">\n<xacro:macro name=\"m\" params=\"\"><xacro:m/></xacro:macro>\n<xacro:m/>\n</robot>");
                info_task(f, r#"robot = "ball.urdf""#, r#"robot = "r.xacro""#)
            },
            &["r.xacro:2:", "macros nest deeper than 200", "in macro `m`"],
        ),
        case(
            "xacro including itself",
            |f| {
                f.write("r.xacro", "<robot name=\"r\" xmlns:xacro=\"http://www.ros.org/wiki/xacro\">\n<xacro:include filename=\"r.xacro\"/>\n</robot>");
                info_task(f, r#"robot = "ball.urdf""#, r#"robot = "r.xacro""#)
            },
            &["r.xacro:2:", "includes nest deeper than 64"],
        ),
        case(
            "xacro with a circular property",
            |f| {
                f.write("r.xacro", "<robot name=\"r\" xmlns:xacro=\"http://www.ros.org/wiki/xacro\">\n<xacro:property name=\"a\" value=\"${b}\"/><xacro:property name=\"b\" value=\"${a}\"/>\n<link name=\"${a}\"/>\n</robot>");
                info_task(f, r#"robot = "ball.urdf""#, r#"robot = "r.xacro""#)
            },
            &["r.xacro:3:", "circular variable definition"],
        ),
        case(
            "xacro with an undefined argument",
            |f| {
                f.write("r.xacro", "<robot name=\"r\" xmlns:xacro=\"http://www.ros.org/wiki/xacro\">\n<link name=\"$(arg who)\"/>\n</robot>");
                info_task(f, r#"robot = "ball.urdf""#, r#"robot = "r.xacro""#)
            },
            &[
                "r.xacro:2:",
                "undefined substitution argument `who`",
                "--xacro-arg who=VALUE",
            ],
        ),
        case(
            "xacro loading bad YAML",
            |f| {
                f.write("bad.yaml", "a: [1, 2\n");
                f.write("r.xacro", "<robot name=\"r\" xmlns:xacro=\"http://www.ros.org/wiki/xacro\">\n<xacro:property name=\"y\" value=\"${xacro.load_yaml('bad.yaml')}\" lazy_eval=\"false\"/>\n</robot>");
                info_task(f, r#"robot = "ball.urdf""#, r#"robot = "r.xacro""#)
            },
            &["r.xacro:2:", "bad.yaml"],
        ),
        case(
            "xacro with a non-boolean condition",
            |f| {
                f.write("r.xacro", "<robot name=\"r\" xmlns:xacro=\"http://www.ros.org/wiki/xacro\">\n<xacro:if value=\"maybe\"/>\n</robot>");
                info_task(f, r#"robot = "ball.urdf""#, r#"robot = "r.xacro""#)
            },
            &["r.xacro:2:", "not a boolean expression"],
        ),
        case(
            "xacro macro given an unknown parameter",
            |f| {
                f.write("r.xacro", "<robot name=\"r\" xmlns:xacro=\"http://www.ros.org/wiki/xacro\">\n<xacro:macro name=\"m\" params=\"a\"/>\n<xacro:m a=\"1\" b=\"2\"/>\n</robot>");
                info_task(f, r#"robot = "ball.urdf""#, r#"robot = "r.xacro""#)
            },
            &["r.xacro:3:", "invalid parameter \"b\"", "its parameters: a"],
        ),
        case(
            "joint_limits file missing",
            |f| {
                info_task(
                    f,
                    r#"robot = "ball.urdf""#,
                    "robot = \"ball.urdf\"\njoint_limits = \"gone.yaml\"",
                )
            },
            &["gone.yaml"],
        ),
        case(
            "joint_limits with a NaN acceleration",
            |f| {
                f.write("jl.yaml", "joint_limits:\n  j:\n    has_acceleration_limits: true\n    max_acceleration: .nan\n");
                info_task(
                    f,
                    r#"robot = "ball.urdf""#,
                    "robot = \"ball.urdf\"\njoint_limits = \"jl.yaml\"",
                )
            },
            &[
                "joint_limits",
                "`max_acceleration` = NaN is not a positive rate",
            ],
        ),
    ]
}

/// Bad inputs: xacro, packages, MoveIt SRDFs (2 of 2). Long because it is a table, one entry per case.
fn xacro_packages_moveit_srdfs_2_cases() -> Vec<Case> {
    vec![
        case(
            "joint_limits that is not a MoveIt file",
            |f| {
                f.write("jl.yaml", "j:\n  limit: 1\n");
                info_task(
                    f,
                    r#"robot = "ball.urdf""#,
                    "robot = \"ball.urdf\"\njoint_limits = \"jl.yaml\"",
                )
            },
            &["joint_limits", "no `joint_limits:` mapping"],
        ),
        case(
            "package not found",
            |f| {
                let task = urdf_with(
                    f,
                    r#"<sphere radius="0.05"/>"#,
                    r#"<mesh filename="package://nowhere/m.stl"/>"#,
                );
                std::fs::create_dir_all(f.path("pkgs")).unwrap();
                args(&["info", s(&task), "--package-path", &p(f, "pkgs")])
            },
            &[
                "ball.urdf",
                "package://nowhere/m.stl",
                "no package.xml named `nowhere`",
                "pkgs",
            ],
        ),
        case(
            "srdf list with a missing file",
            |f| {
                f.write("a.srdf", "<robot name=\"r\"/>");
                info_task_plus(f, "[collision]\nsrdf = [\"a.srdf\", \"b.srdf\"]\n")
            },
            &["task.toml", "collision.srdf[1]", "no such file", "b.srdf"],
        ),
        case(
            "srdf whose root is not robot",
            |f| {
                f.write("r.srdf", "<sdf/>");
                info_task_plus(f, "[collision]\nsrdf = \"r.srdf\"\n")
            },
            &["r.srdf", "root element is <sdf>"],
        ),
        Case {
            name: "a xacro argument without a value",
            setup: |f| {
                let task = f.ball_and_box("");
                args(&["info", s(&task), "--xacro-arg", "novalue"])
            },
            expect: &["--xacro-arg", "write name=value"],
            code: 2,
        },
    ]
}

/// Bad inputs: scenes composed in the task file. Long because it is a table, one entry per case.
fn scenes_composed_in_the_cases() -> Vec<Case> {
    vec![
        case(
            "obstacle of an unknown shape",
            |f| {
                info_task_plus(
                    f,
                    "[[obstacle]]\nname = \"t\"\nshape = \"torus\"\nradius = 0.1\n",
                )
            },
            &["task.toml", "obstacle[0].shape", "`torus` is not box"],
        ),
        case(
            "box obstacle without a size",
            |f| info_task_plus(f, "[[obstacle]]\nname = \"t\"\nshape = \"box\"\n"),
            &["task.toml", "obstacle[0].size", "needs `size"],
        ),
        case(
            "sphere obstacle with a size",
            |f| {
                info_task_plus(
                    f,
                    "[[obstacle]]\nname = \"t\"\nshape = \"sphere\"\nradius = 0.1\nsize = [1, 1, 1]\n",
                )
            },
            &[
                "obstacle[0].size",
                "a sphere does not use `size`",
                "`radius`",
            ],
        ),
        case(
            "box obstacle with a radius",
            |f| {
                info_task_plus(
                    f,
                    "[[obstacle]]\nname = \"t\"\nshape = \"box\"\nsize = [1, 1, 1]\nradius = 0.1\n",
                )
            },
            &["obstacle[0].radius", "a box does not use `radius`"],
        ),
        case(
            "cylinder obstacle with a mesh scale",
            |f| {
                info_task_plus(
                    f,
                    "[[obstacle]]\nname = \"t\"\nshape = \"cylinder\"\nradius = 0.1\nlength = 1\nscale = [1, 1, 1]\n",
                )
            },
            &["obstacle[0].scale", "a cylinder does not use `scale`"],
        ),
        case(
            "sphere obstacle with a length",
            |f| {
                info_task_plus(
                    f,
                    "[[obstacle]]\nname = \"t\"\nshape = \"sphere\"\nradius = 0.1\nlength = 2\n",
                )
            },
            &["obstacle[0].length", "a sphere does not use `length`"],
        ),
        case(
            "mesh obstacle with a radius",
            |f| {
                info_task_plus(
                    f,
                    "[[obstacle]]\nname = \"t\"\nshape = \"mesh\"\nfile = \"m.stl\"\nradius = 0.1\n",
                )
            },
            &["obstacle[0].radius", "a mesh does not use `radius`"],
        ),
        case(
            "obstacle at a NaN position",
            |f| {
                info_task_plus(f, "[[obstacle]]\nname = \"t\"\nshape = \"sphere\"\nradius = 0.1\nxyz = [0, nan, 0]\n")
            },
            &["task.toml", "obstacle[0].pose.xyz", "not a finite"],
        ),
        case(
            "obstacle named like a link",
            |f| {
                info_task_plus(
                    f,
                    "[[obstacle]]\nname = \"ball\"\nshape = \"sphere\"\nradius = 0.1\n",
                )
            },
            &[
                "task.toml",
                "obstacle[0].name",
                "`ball` of obstacle[0] is also a link of robot[0]",
            ],
        ),
        case(
            "robot entry with a missing description",
            |f| {
                f.write("t.toml", "safe_distance = 0.02\npoint_spacing = 0.01\n[[robot]]\ndescription = \"gone.urdf\"\n");
                args(&["info", &p(f, "t.toml")])
            },
            &["t.toml", "robot[0].description", "no such file"],
        ),
        case(
            "mesh obstacle with a NaN scale",
            |f| {
                std::fs::write(f.path("m.stl"), cube_stl()).unwrap();
                info_task_plus(f, "[[obstacle]]\nname = \"t\"\nshape = \"mesh\"\nfile = \"m.stl\"\nscale = [1, nan, 1]\n")
            },
            &["task.toml", "link `t` <collision>", "scale", "not a finite"],
        ),
        case(
            "robot entry with a misspelt field",
            |f| {
                f.write("t.toml", "safe_distance = 0.02\npoint_spacing = 0.01\n[[robot]]\ndescriptin = \"ball.urdf\"\n");
                args(&["info", &p(f, "t.toml")])
            },
            &["t.toml", "field `robot[0]`", "unknown field `descriptin`"],
        ),
        case(
            "robot entry with a huge base",
            |f| {
                f.write("ball.urdf", BALL_URDF);
                f.write("t.toml", "safe_distance = 0.02\npoint_spacing = 0.01\n[[robot]]\ndescription = \"ball.urdf\"\nbase = { xyz = [1e9, 0, 0] }\n");
                args(&["info", &p(f, "t.toml")])
            },
            &["t.toml", "robot[0].base.xyz", "outside"],
        ),
    ]
}

/// Bad inputs: task file (1 of 2). Long because it is a table, one entry per case.
fn task_file_1_cases() -> Vec<Case> {
    vec![
        case(
            "task not toml",
            |f| info_task(f, "safe_distance = 0.02", "safe_distance = = 0.02"),
            &["task.toml", "line 2"],
        ),
        case(
            "task unknown field",
            |f| info_task_plus(f, "stride = 3\n"),
            &["task.toml", "unknown field `stride`"],
        ),
        case(
            "task without robot",
            |f| info_task(f, r#"robot = "ball.urdf""#, ""),
            &["task.toml", "missing field `robot`"],
        ),
        case(
            "task NaN safe distance",
            |f| info_task(f, "safe_distance = 0.02", "safe_distance = nan"),
            &[
                "task.toml",
                "field `safe_distance`",
                "not a positive length",
            ],
        ),
        case(
            "task huge safe distance",
            |f| info_task(f, "safe_distance = 0.02", "safe_distance = 1e300"),
            &["task.toml", "field `safe_distance`", "at most 10000 m"],
        ),
        case(
            "task zero point spacing",
            |f| info_task(f, "point_spacing = 0.01", "point_spacing = 0"),
            &[
                "task.toml",
                "field `point_spacing`",
                "not a positive length",
            ],
        ),
        case(
            "task negative point spacing",
            |f| info_task(f, "point_spacing = 0.01", "point_spacing = -0.01"),
            &["task.toml", "field `point_spacing`"],
        ),
        case(
            "task delta below the covering bound",
            |f| info_task(f, "point_spacing = 0.01", "point_spacing = 0.05"),
            &["task.toml", "field `safe_distance`", "sqrt(3)/2"],
        ),
        case(
            "task zero step",
            |f| info_task(f, "step = 0.01", "step = 0"),
            &["task.toml", "axis[0].step", "must be positive"],
        ),
        case(
            "task step that does not divide the range",
            |f| info_task(f, "step = 0.01", "step = 0.07"),
            &[
                "task.toml",
                "axis[0].step",
                "does not divide end - start",
                "a step of",
            ],
        ),
        case(
            "task end below start",
            |f| info_task(f, "end = 0.4", "end = -0.4"),
            &["task.toml", "axis[0].end", "below start"],
        ),
        case(
            "task NaN start",
            |f| info_task(f, "start = -0.2", "start = nan"),
            &["task.toml", "axis[0].start", "not a finite number"],
        ),
        case(
            "task start outside the limits",
            |f| info_task(f, "start = -0.2", "start = -2"),
            &["task.toml", "axis[0].start", "outside the limits [-1, 1]"],
        ),
        case(
            "task unknown axis joint",
            |f| info_task(f, "joint = \"x\"", "joint = \"elbow\""),
            &["task.toml", "axis[0].joint", "no joint named `elbow`"],
        ),
        case(
            "task fixed axis joint",
            |f| info_task(f, "joint = \"x\"", "joint = \"mount\""),
            &["task.toml", "axis[0].joint", "is fixed"],
        ),
        case(
            "task repeated axis joint",
            |f| info_task(f, "joint = \"y\"", "joint = \"x\""),
            &["task.toml", "axis[1].joint", "already axis[0]"],
        ),
        case(
            "task step too fine for an axis",
            |f| info_task(f, "step = 0.01", "step = 1e-300"),
            &["task.toml", "axis[0].step", "an axis may have"],
        ),
        case(
            "task grid of more than 2^64 cells",
            |f| {
                let task = f.ball_and_box("");
                let text = std::fs::read_to_string(&task)
                    .unwrap()
                    .replace(
                        "start = -0.2\nend = 0.4\nstep = 0.01",
                        "start = -1\nend = 1\nstep = 3.637978807091713e-12",
                    )
                    .replace(
                        "start = -0.25\nend = 0.25\nstep = 0.01",
                        "start = -1\nend = 1\nstep = 3.637978807091713e-12",
                    );
                f.write("task.toml", &text);
                args(&["info", s(&task)])
            },
            &["task.toml", "more than 2^64 cells"],
        ),
        case(
            "task unknown [joints] name",
            |f| info_task_plus(f, "[joints]\nelbow = 3\n"),
            &["task.toml", "joints.elbow", "no joint named `elbow`"],
        ),
        case(
            "task [joints] names an axis",
            |f| info_task_plus(f, "[joints]\nx = 0.1\n"),
            &["task.toml", "joints.x", "is a C-space axis"],
        ),
    ]
}

/// Bad inputs: task file (2 of 2). Long because it is a table, one entry per case.
fn task_file_2_cases() -> Vec<Case> {
    vec![
        case(
            "task disable with three names",
            |f| {
                info_task_plus(
                    f,
                    "[collision]\ndisable = [[\"ball\", \"block\", \"world\"]]\n",
                )
            },
            &["task.toml", "collision.disable[0]", "3 names given"],
        ),
        case(
            "task disable of an unknown link",
            |f| info_task_plus(f, "[collision]\ndisable = [[\"ball\", \"table\"]]\n"),
            &["task.toml", "collision.disable[0]", "no link named `table`"],
        ),
        case(
            "task disable of a link with itself",
            |f| info_task_plus(f, "[collision]\ndisable = [[\"ball\", \"ball\"]]\n"),
            &["task.toml", "collision.disable[0]", "twice"],
        ),
        case(
            "task unknown sampling",
            |f| {
                info_task(
                    f,
                    "point_spacing = 0.01",
                    "point_spacing = 0.01\nsampling = \"dense\"",
                )
            },
            &["task.toml", "unknown variant `dense`"],
        ),
        case(
            "task file is a directory",
            |f| {
                std::fs::create_dir(f.path("dir.toml")).unwrap();
                args(&["info", &p(f, "dir.toml")])
            },
            &["dir.toml", "is a directory"],
        ),
        case(
            "task file missing",
            |f| args(&["compute", &p(f, "none.toml"), "--out", &p(f, "o.npz")]),
            &["none.toml", "No such file"],
        ),
        case(
            "task file is a FIFO",
            |f| {
                assert!(mkfifo(&f.path("fifo.toml")), "mkfifo");
                args(&["info", &p(f, "fifo.toml")])
            },
            &["fifo.toml", "not a regular file"],
        ),
    ]
}

/// Bad inputs: path and configuration CSV. Long because it is a table, one entry per case.
fn path_and_configuration_csv_cases() -> Vec<Case> {
    vec![
        case(
            "csv unknown column",
            |f| path_csv(f, "time,x,bogus\n0,0,0\n"),
            &["path.csv line 1", "column 3 `bogus` is not an axis"],
        ),
        case(
            "csv repeated column",
            |f| path_csv(f, "time,x,x\n0,0,0\n"),
            &["path.csv line 1", "axis `x` has two columns (2 and 3)"],
        ),
        case(
            "csv missing column",
            |f| path_csv(f, "time,x\n0,0\n"),
            &["path.csv line 1", "no column for axis y"],
        ),
        case(
            "csv row of another width",
            |f| path_csv(f, "time,x,y\n0,0,0\n1,0\n"),
            &["path.csv line 3", "2 values, expected 3"],
        ),
        case(
            "csv NaN value",
            |f| path_csv(f, "time,x,y\n0,0,0\n1,NaN,0\n"),
            &["path.csv line 3", "not a finite number"],
        ),
        case(
            "csv empty",
            |f| path_csv(f, "time,x,y\n"),
            &["path.csv", "no configuration"],
        ),
        case(
            "csv value outside the limits",
            |f| path_csv(f, "time,x,y\n0,0,0\n1,5,0\n"),
            &["path.csv row 2", "outside the joint's limits"],
        ),
        case(
            "verify resolution of a nanometre",
            |f| {
                let mut a = path_csv(f, "time,x,y\n0,-0.2,-0.2\n1,-0.2,0.2\n");
                a.extend(args(&["--resolution", "1e-9"]));
                a
            },
            &["replaying the path", "pair distances", "coarser resolution"],
        ),
        case(
            "verify resolution of zero",
            |f| {
                let mut a = path_csv(f, "time,x,y\n0,-0.2,-0.2\n1,-0.2,0.2\n");
                a.extend(args(&["--resolution", "0"]));
                a
            },
            &["--resolution must be a positive step"],
        ),
        case(
            "query configs outside the limits",
            |f| {
                let task = f.ball_and_box("");
                let csv = f.write("c.csv", "y,x\n0,0\n0,3\n");
                args(&["query", s(&task), "--configs", s(&csv)])
            },
            &[
                "c.csv configuration 2",
                "x: 3 is outside the joint's limits",
            ],
        ),
        case(
            "query config NaN",
            |f| {
                let task = f.ball_and_box("");
                args(&["query", s(&task), "--config", "0,NaN"])
            },
            &["--config", "not a finite number"],
        ),
        case(
            "info --json of a C-space file",
            |f| {
                let (_, npz) = npz(f);
                args(&["info", s(&npz), "--json"])
            },
            &["--json describes a task's scene", "c.npz is a C-space file"],
        ),
    ]
}

/// Bad inputs: C-space files (1 of 2). Long because it is a table, one entry per case.
fn c_space_files_1_cases() -> Vec<Case> {
    vec![
        case(
            "npz not a zip",
            |f| {
                f.write("junk.npz", "not a zip");
                args(&["info", &p(f, "junk.npz")])
            },
            &["junk.npz", "not an .npz archive"],
        ),
        case(
            "npz occupancy zeroed",
            |f| {
                tampered(f, false, |c| {
                    c.occupancy.fill(0);
                    c.meta.occupied_cells = 0;
                })
            },
            &["c.npz", "`occupancy` does not match its recorded SHA-256"],
        ),
        case(
            "npz occupancy zeroed and resealed",
            |f| {
                tampered(f, true, |c| {
                    c.occupancy.fill(0);
                    c.meta.occupied_cells = 0;
                })
            },
            &["c.npz", "`occupancy` is not the OR of the pair factors"],
        ),
        case(
            "npz occupancy holding 2",
            |f| tampered(f, true, |c| c.occupancy[0] = 2),
            &["c.npz", "`occupancy` holds 2 at flat index 0"],
        ),
        case(
            "npz occupied count wrong",
            |f| tampered(f, true, |c| c.meta.occupied_cells += 1),
            &["c.npz", "`meta.occupied_cells` says"],
        ),
        case(
            "npz factor cell flipped",
            |f| tampered(f, false, |c| c.factors[0][0] ^= 1),
            &[
                "c.npz",
                "`factor/ball--block` has 901 occupied cells",
                "says 900",
            ],
        ),
        case(
            "npz factor cells swapped",
            |f| tampered(f, false, swap_cells),
            &[
                "c.npz",
                "`factor/ball--block` does not match its recorded SHA-256",
            ],
        ),
        case(
            "npz tampered factor given to --reuse",
            |f| {
                let mut a = tampered(f, false, swap_cells);
                let npz = a.pop().unwrap();
                args(&[
                    "compute",
                    &p(f, "task.toml"),
                    "--out",
                    &p(f, "new.npz"),
                    "--reuse",
                    &npz,
                ])
            },
            &["c.npz", "factor/", "SHA-256"],
        ),
        case(
            "npz meta step 0",
            |f| tampered(f, true, |c| c.meta.axes[0].step = 0.0),
            &["c.npz", "`meta.axes[0]` (x)", "step 0 is not positive"],
        ),
        case(
            "npz meta safe distance huge",
            |f| tampered(f, true, |c| c.meta.safe_distance = 1e300),
            &["c.npz", "`meta.safe_distance`"],
        ),
        case(
            "npz meta count inconsistent",
            |f| tampered(f, true, |c| c.meta.axes[1].end = 0.2),
            &["c.npz", "`meta.axes[1]` (y)", "do not follow"],
        ),
        case(
            "npz occupancy of float64",
            |f| {
                let meta = meta_json(f, |_| {});
                raw_npz(
                    &f.path("f8.npz"),
                    &meta,
                    ndarray::ArrayD::zeros(ndarray::IxDyn(&[61, 51])),
                );
                args(&["info", &p(f, "f8.npz")])
            },
            &["f8.npz", "`occupancy` must be uint8 ('|u1'), found '<f8'"],
        ),
        case(
            "npz declaring a grid larger than memory",
            |f| {
                let meta = meta_json(f, |m| {
                    for k in 0..2 {
                        m["axes"][k]["start"] = 0.into();
                        m["axes"][k]["end"] = 9_999_999.into();
                        m["axes"][k]["step"] = 1.into();
                        m["axes"][k]["count"] = 10_000_000.into();
                    }
                    m["factors"] = serde_json::json!([]);
                });
                raw_npz(
                    &f.path("bomb.npz"),
                    &meta,
                    ndarray::ArrayD::zeros(ndarray::IxDyn(&[1])),
                );
                args(&["info", &p(f, "bomb.npz")])
            },
            &["bomb.npz", "bytes of arrays", "memory available"],
        ),
    ]
}

/// Bad inputs: C-space files (2 of 2). Long because it is a table, one entry per case.
fn c_space_files_2_cases() -> Vec<Case> {
    vec![
        case(
            "npz occupancy of another shape",
            |f| {
                let meta = meta_json(f, |m| m["factors"] = serde_json::json!([]));
                let file = std::fs::File::create(f.path("shape.npz")).unwrap();
                let mut npz = ndarray_npy::NpzWriter::new(file);
                npz.add_array("meta", &ndarray::Array1::from(meta)).unwrap();
                npz.add_array(
                    "occupancy",
                    &ndarray::ArrayD::<u8>::zeros(ndarray::IxDyn(&[3, 3])),
                )
                .unwrap();
                npz.finish().unwrap();
                args(&["info", &p(f, "shape.npz")])
            },
            &[
                "shape.npz",
                "`occupancy` has shape [3, 3], the axes in `meta` say [61, 51]",
            ],
        ),
        case(
            "npz without meta",
            |f| {
                let file = std::fs::File::create(f.path("nometa.npz")).unwrap();
                let mut npz = ndarray_npy::NpzWriter::new(file);
                npz.add_array("occupancy", &ndarray::Array1::<u8>::zeros(4))
                    .unwrap();
                npz.finish().unwrap();
                args(&["info", &p(f, "nometa.npz")])
            },
            &["nometa.npz", "no `meta` array"],
        ),
    ]
}

/// Bad inputs: outputs that would destroy inputs, or cannot be written. Long because it is a table, one entry per case.
fn outputs_that_would_destroy_cases() -> Vec<Case> {
    vec![
        case(
            "export over its own input",
            |f| {
                let (_, npz) = npz(f);
                args(&["export", s(&npz), "--npy", s(&npz)])
            },
            &["--npy", "c.npz", "is an input of this command"],
        ),
        case(
            "compute over the task file",
            |f| {
                let task = f.ball_and_box("");
                args(&["compute", s(&task), "--out", s(&task)])
            },
            &["--out", "task.toml", "is an input of this command"],
        ),
        case(
            "compute over the robot",
            |f| {
                let task = f.ball_and_box("");
                args(&["compute", s(&task), "--out", &p(f, "ball.urdf")])
            },
            &["--out", "ball.urdf", "is an input"],
        ),
        case(
            "compute over its --reuse file",
            |f| {
                let (task, npz) = npz(f);
                args(&["compute", s(&task), "--out", s(&npz), "--reuse", s(&npz)])
            },
            &["--out", "c.npz", "is an input"],
        ),
        case(
            "compute into a missing directory",
            |f| {
                let task = f.ball_and_box("");
                args(&["compute", s(&task), "--out", &p(f, "nowhere/c.npz")])
            },
            &["--out", "nowhere", "does not exist"],
        ),
        case(
            "plan --out over the C-space",
            |f| {
                let (task, npz) = npz(f);
                args(&[
                    "plan",
                    s(&task),
                    "--cspace",
                    s(&npz),
                    "--start=-0.2,-0.25",
                    "--goal=0.4,0.25",
                    "--out",
                    s(&npz),
                ])
            },
            &["--out", "c.npz", "is an input"],
        ),
        case(
            "render clearance over the path",
            |f| {
                let task = f.ball_and_box("");
                let path = f.write("path.csv", "time,x,y\n0,-0.2,-0.2\n1,-0.2,0.2\n");
                args(&["render", "clearance", s(&task), s(&path), "--out", s(&path)])
            },
            &["--out", "path.csv", "is an input"],
        ),
        case(
            "sweep-profile over the task",
            |f| {
                let task = f.ball_and_box("");
                args(&["sweep-profile", s(&task), "--out", s(&task)])
            },
            &["--out", "task.toml", "is an input"],
        ),
    ]
}

/// Bad inputs: flags (1 of 3). Long because it is a table, one entry per case.
fn flags_1_cases() -> Vec<Case> {
    vec![
        case(
            "compute with the checkpoint directory at the output",
            |f| {
                let task = f.ball_and_box("");
                args(&[
                    "compute",
                    s(&task),
                    "--out",
                    &p(f, "c.npz"),
                    "--checkpoint",
                    &p(f, "c.npz"),
                ])
            },
            &["--checkpoint", "c.npz", "is --out", "or holds it"],
        ),
        case(
            "compute with the output inside the checkpoint directory",
            |f| {
                let task = f.ball_and_box("");
                std::fs::create_dir_all(f.path("ck")).unwrap();
                args(&[
                    "compute",
                    s(&task),
                    "--out",
                    &p(f, "ck/c.npz"),
                    "--checkpoint",
                    &p(f, "ck"),
                ])
            },
            &["--checkpoint", "ck", "is --out", "or holds it"],
        ),
        case(
            "compute with 100000 threads",
            |f| {
                let task = f.ball_and_box("");
                args(&[
                    "compute",
                    s(&task),
                    "--out",
                    &p(f, "c.npz"),
                    "--threads",
                    "100000",
                ])
            },
            &["--threads 100000: give 1 to 1024"],
        ),
        case(
            "rrt-connect with a step of 0",
            |f| {
                let task = f.ball_and_box("");
                args(&[
                    "plan",
                    s(&task),
                    "--planner",
                    "rrt-connect",
                    "--start=-0.2,-0.25",
                    "--goal=-0.2,0.25",
                    "--extend",
                    "0",
                ])
            },
            &["--extend", "extension step 0 is not a positive length"],
        ),
        case(
            "rrt-connect with no iterations",
            |f| rrt_connect_ball(f, &["--max-iterations", "0"]),
            &["--max-iterations", "iteration budget is 0"],
        ),
        case(
            "rrt-connect with a cell budget, which only the grid planners keep",
            |f| rrt_connect_ball(f, &["--max-cells", "5"]),
            &[
                "--max-cells: bounds the grid planners",
                "--max-iterations and --time-limit",
            ],
        ),
        case(
            "rrt-connect from past the grid, within the joint's limits",
            |f| rrt_connect_ball_from(f, "0.6,-0.25", &[]),
            &[
                "--start",
                "x = 0.6 is outside -0.2..0.4",
                "the range the continuous planners search",
            ],
        ),
        case(
            "rrt-connect with no seeds",
            |f| rrt_connect_ball(f, &["--seeds", "0"]),
            &["--seeds: 0 searches: give 1 to 64"],
        ),
        case(
            "rrt-connect with too many seeds at once",
            |f| rrt_connect_ball(f, &["--seeds", "65"]),
            &["--seeds: 65 searches: give 1 to 64"],
        ),
        case(
            "rrt-connect with a time limit of nothing",
            |f| rrt_connect_ball(f, &["--time-limit", "0"]),
            &["--time-limit: 0 is not a positive number of seconds"],
        ),
        case(
            "astar with a sample budget, which only the continuous planners keep",
            |f| {
                let (task, npz) = npz(f);
                args(&[
                    "plan",
                    s(&task),
                    "--cspace",
                    s(&npz),
                    "--start=-0.2,-0.25",
                    "--goal=0.4,0.25",
                    "--max-iterations",
                    "100",
                ])
            },
            &[
                "--max-iterations: bounds the continuous planners",
                "--max-cells",
            ],
        ),
        case(
            "a negative time limit, read as a value and not as a flag",
            |f| {
                let (task, npz) = npz(f);
                args(&[
                    "plan",
                    s(&task),
                    "--cspace",
                    s(&npz),
                    "--start=-0.2,-0.25",
                    "--goal=0.4,0.25",
                    "--time-limit",
                    "-5",
                ])
            },
            &["--time-limit: -5 is not a positive number of seconds"],
        ),
        case(
            "plan start outside the limits",
            |f| {
                let (task, npz) = npz(f);
                args(&[
                    "plan",
                    s(&task),
                    "--cspace",
                    s(&npz),
                    "--start=-5,-0.25",
                    "--goal=0.4,0.25",
                ])
            },
            &["--start", "x: -5 is outside the joint's limits"],
        ),
    ]
}

/// Bad inputs: flags (2 of 3). Long because it is a table, one entry per case.
fn flags_2_cases() -> Vec<Case> {
    vec![
        case(
            "plan with a negative memory limit",
            |f| {
                let (task, npz) = npz(f);
                args(&[
                    "plan",
                    s(&task),
                    "--cspace",
                    s(&npz),
                    "--start=-0.2,-0.25",
                    "--goal=0.4,0.25",
                    "--memory-limit=-1",
                ])
            },
            &["--memory-limit: -1 is not a positive number of MiB"],
        ),
        case(
            "render volume at azimuth NaN",
            |f| {
                let (_, npz) = four_axis_npz(f);
                args(&[
                    "render",
                    "volume",
                    s(&npz),
                    "--axes",
                    "1,2,3",
                    "--at",
                    "4=-10",
                    "--azimuth",
                    "nan",
                    "--out",
                    &p(f, "v.png"),
                ])
            },
            &["--azimuth NaN", "within ±360"],
        ),
        case(
            "render slice with an axis held twice",
            |f| {
                let (_, npz) = four_axis_npz(f);
                args(&[
                    "render",
                    "slice",
                    s(&npz),
                    "--axes",
                    "1,2",
                    "--at",
                    "3=0,3=30,4=-10",
                    "--out",
                    &p(f, "s.png"),
                ])
            },
            &["--at", "axis 3 (traverse2) is given twice"],
        ),
        case(
            "collision-matrix with no samples",
            |f| {
                let task = f.ball_and_box("");
                args(&[
                    "collision-matrix",
                    s(&task),
                    "--samples",
                    "0",
                    "--out",
                    &p(f, "r.srdf"),
                ])
            },
            &["--samples: 0", "give 1000 to"],
        ),
        case(
            "collision-matrix with too few samples to say never",
            |f| {
                let task = f.ball_and_box("");
                args(&[
                    "collision-matrix",
                    s(&task),
                    "--samples",
                    "1",
                    "--out",
                    &p(f, "r.srdf"),
                ])
            },
            &["--samples: 1", "give 1000 to", "95% confidence"],
        ),
        case(
            "collision-matrix with a NaN share",
            |f| {
                let task = f.ball_and_box("");
                args(&[
                    "collision-matrix",
                    s(&task),
                    "--always",
                    "nan",
                    "--out",
                    &p(f, "r.srdf"),
                ])
            },
            &["--always: NaN", "(0, 1]"],
        ),
        case(
            "collision-matrix with a share above 1",
            |f| {
                let task = f.ball_and_box("");
                args(&[
                    "collision-matrix",
                    s(&task),
                    "--always",
                    "2",
                    "--out",
                    &p(f, "r.srdf"),
                ])
            },
            &["--always: 2", "(0, 1]"],
        ),
        case(
            "collision-matrix over the robot",
            |f| {
                let task = f.ball_and_box("");
                args(&["collision-matrix", s(&task), "--out", &p(f, "ball.urdf")])
            },
            &["--out", "ball.urdf", "is an input"],
        ),
        case(
            "compare with a negative --max-diff",
            |f| {
                let (_, npz) = npz(f);
                args(&["compare", s(&npz), s(&npz), "--max-diff=-1"])
            },
            &["--max-diff -1", "0 to 100"],
        ),
        case(
            "sweep-profile larger than --max-bytes",
            |f| {
                let task = f.ball_and_box("");
                args(&[
                    "sweep-profile",
                    s(&task),
                    "--out",
                    &p(f, "s.csv"),
                    "--max-bytes",
                    "1000",
                ])
            },
            &[
                "sweep profile of 3111 cells",
                "more than the limit of 1000 bytes",
                "--max-bytes",
            ],
        ),
    ]
}

/// Bad inputs: flags (3 of 3). Long because it is a table, one entry per case.
fn flags_3_cases() -> Vec<Case> {
    vec![
        case(
            "a --step that is not a number",
            |f| {
                let task = f.ball_and_box("");
                args(&[
                    "compute",
                    s(&task),
                    "--out",
                    &p(f, "c.npz"),
                    "--step",
                    "fine",
                ])
            },
            &["--step", "`fine` is not a number"],
        ),
        case(
            "a --step count that fits no axis count",
            |f| {
                let task = f.ball_and_box("");
                args(&[
                    "compute",
                    s(&task),
                    "--out",
                    &p(f, "c.npz"),
                    "--step",
                    "1,2,3",
                ])
            },
            &["--step", "give one step or 2"],
        ),
        case(
            "a --step of zero, named as the flag and not as the task's step",
            |f| {
                let task = f.ball_and_box("");
                args(&["compute", s(&task), "--out", &p(f, "c.npz"), "--step", "0"])
            },
            &["field `--step`", "0 must be positive"],
        ),
        case(
            "a negative --step, read as a step and not as a flag",
            |f| {
                let task = f.ball_and_box("");
                args(&["compute", s(&task), "--out", &p(f, "c.npz"), "--step", "-1"])
            },
            &["field `--step`", "-1 must be positive"],
        ),
        Case {
            name: "an unknown flag",
            setup: |f| {
                let task = f.ball_and_box("");
                args(&["compute", s(&task), "--outt", "x.npz"])
            },
            expect: &["unexpected argument '--outt'"],
            code: 2,
        },
        Case {
            name: "a thread count that is not a number",
            setup: |f| {
                let task = f.ball_and_box("");
                args(&["compute", s(&task), "--out", "x.npz", "--threads=-3"])
            },
            expect: &["--threads"],
            code: 2,
        },
    ]
}

#[test]
fn every_bad_input_is_refused_with_a_located_message() {
    let cases = cases();
    assert!(cases.len() >= 250, "{} cases", cases.len());
    let mut names = std::collections::HashSet::new();
    let mut failures = Vec::new();
    for c in &cases {
        assert!(names.insert(c.name), "two cases are named `{}`", c.name);
        let f = Fixture::new();
        let argv = (c.setup)(&f);
        let out = Command::new("sh")
            .arg("-c")
            .arg(format!(
                "ulimit -v {MEMORY_KIB}; exec timeout -s KILL {SECONDS} \"$0\" \"$@\""
            ))
            .arg(env!("CARGO_BIN_EXE_cspace"))
            .args(&argv)
            .current_dir(f.dir.path())
            .output()
            .expect("sh runs");
        let stderr = String::from_utf8_lossy(&out.stderr);
        let mut wrong = Vec::new();
        if out.status.code() != Some(c.code) {
            wrong.push(format!("exit {:?}, expected {}", out.status, c.code));
        }
        if stderr.contains("panicked") || !stderr.starts_with("error:") {
            wrong.push("no clean `error:` message".to_string());
        }
        wrong.extend(
            c.expect
                .iter()
                .filter(|e| !stderr.contains(*e))
                .map(|e| format!("no `{e}`")),
        );
        if !wrong.is_empty() {
            failures.push(format!(
                "{}: {}\n  cspace {}\n  stderr: {}",
                c.name,
                wrong.join("; "),
                argv.join(" "),
                stderr.trim()
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} cases failed:\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n")
    );
}
