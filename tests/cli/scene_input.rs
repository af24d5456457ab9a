//! URDF features as a user writes them: package:// meshes, OBJ with scale, several collision
//! elements per link, SRDF, mimic joints.

use crate::fixture::{cspace, run_err, run_ok, s, Fixture};
use cspace::scene::{LoadOptions, Scene, SkipReason};

fn obj_cube() -> String {
    // A unit cube centred on the origin, with normals, a material and a line record.
    let mut t = String::from("mtllib cube.mtl\no cube\n");
    for i in 0..8 {
        let c = |b: i32| if i & b == 0 { -0.5 } else { 0.5 };
        t += &format!("v {} {} {}\n", c(1), c(2), c(4));
    }
    t += "vn 0 0 1\nusemtl grey\n";
    for q in [
        [1, 3, 4, 2],
        [5, 6, 8, 7],
        [1, 2, 6, 5],
        [3, 7, 8, 4],
        [1, 5, 7, 3],
        [2, 4, 8, 6],
    ] {
        t += &format!("f {}//1 {}//1 {}//1 {}//1\n", q[0], q[1], q[2], q[3]);
    }
    t + "l 1 2\n"
}

fn write_scene(f: &Fixture) -> std::path::PathBuf {
    f.write("pkgs/shapes/meshes/cube.obj", &obj_cube());
    f.write(
        "robot/arm.urdf",
        r#"<robot name="arm">
  <link name="base">
    <collision><geometry><box size="0.4 0.4 0.1"/></geometry></collision>
  </link>
  <link name="upper">
    <visual><geometry><mesh filename="package://shapes/meshes/missing_visual.dae"/></geometry></visual>
    <collision><origin xyz="0.25 0 0" rpy="0 0 0"/><geometry><cylinder radius="0.03" length="0.5"/></geometry></collision>
    <collision><origin xyz="0.5 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://shapes/meshes/cube.obj" scale="0.1 0.1 0.1"/></geometry></collision>
  </link>
  <link name="twin">
    <collision><geometry><sphere radius="0.05"/></geometry></collision>
  </link>
  <link name="post">
    <collision><geometry><box size="0.1 0.1 0.6"/></geometry></collision>
  </link>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.2" upper="3.2" effort="1" velocity="1"/></joint>
  <joint name="follower" type="revolute"><parent link="base"/><child link="twin"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <mimic joint="shoulder" multiplier="-1" offset="0"/>
    <limit lower="-3.2" upper="3.2" effort="1" velocity="1"/></joint>
  <joint name="post_mount" type="fixed"><parent link="base"/><child link="post"/>
    <origin xyz="0.45 0.2 0.3" rpy="0 0 0"/></joint>
</robot>"#,
    );
    f.write(
        "robot/arm.srdf",
        r#"<robot name="arm"><disable_collisions link1="twin" link2="post" reason="Never"/></robot>"#,
    );
    f.write(
        "robot/task.toml",
        "robot = \"arm.urdf\"\nsafe_distance = 0.01\npoint_spacing = 0.01\n\
         [[axis]]\njoint = \"shoulder\"\nstart = -180\nend = 180\nstep = 5\n\
         [collision]\nsrdf = \"arm.srdf\"\n",
    )
}

#[test]
fn package_uris_resolve_through_the_flag_and_ros_package_path() {
    let f = Fixture::new();
    let task = write_scene(&f);
    let err = run_err(&["info", s(&task)]);
    assert!(err.contains("package://shapes/meshes/cube.obj"), "{err}");
    let out = run_ok(&["info", s(&task), "--package-path", s(&f.path("pkgs"))]);
    assert!(out.contains("upper"), "{out}");
    let status = cspace()
        .args(["info", s(&task)])
        .env(
            "ROS_PACKAGE_PATH",
            format!("/nonexistent:{}", s(&f.path("pkgs"))),
        )
        .output()
        .unwrap();
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
}

#[test]
fn links_pairs_and_mimics_are_read_as_written() {
    let f = Fixture::new();
    let task = write_scene(&f);
    let options = LoadOptions {
        package_paths: vec![f.path("pkgs")],
        steps: None,
        point_spacing: None,
        max_points: None,
        xacro_args: Vec::new(),
    };
    let scene = Scene::load(&task, &options).unwrap();
    let names: Vec<&str> = scene.bodies().iter().map(|b| b.name.as_str()).collect();
    assert_eq!(names, ["base", "upper", "twin", "post"]);
    let upper = &scene.bodies()[1];
    assert_eq!(upper.shapes.len(), 2);
    // The scaled cube's samples end at x = 0.5 + 0.05 in the link frame.
    let far = upper.points.iter().map(|p| p.x).fold(f64::MIN, f64::max);
    assert!((far - 0.55).abs() < 1e-6, "{far}");
    // The mimic joint makes `twin` move with axis 1.
    assert_eq!(scene.bodies()[2].axes, vec![0]);
    assert_eq!(scene.axes()[0].count, 73);
    assert!(
        !scene.axes()[0].wraps,
        "-180..180 repeats its end, so it does not wrap"
    );
    let pair_names: Vec<(&str, &str)> = scene
        .pairs()
        .iter()
        .map(|p| {
            (
                scene.bodies()[p.a].name.as_str(),
                scene.bodies()[p.b].name.as_str(),
            )
        })
        .collect();
    // base-upper and base-twin are adjacent, base-post too, twin-post disabled by the SRDF;
    // upper and twin turn in opposite directions, so they move relative to each other.
    assert_eq!(pair_names, [("upper", "post"), ("upper", "twin")]);
    let reason = |a: &str, b: &str| {
        scene
            .skipped()
            .iter()
            .find(|(x, y, _)| {
                let (x, y) = (&scene.bodies()[*x].name, &scene.bodies()[*y].name);
                (x == a && y == b) || (x == b && y == a)
            })
            .map(|t| t.2)
    };
    assert_eq!(reason("base", "upper"), Some(SkipReason::Adjacent));
    assert_eq!(reason("twin", "post"), Some(SkipReason::Disabled));

    // The mimic turns `twin` by minus the shoulder angle.
    let poses = scene.link_poses(&[90.0]);
    let x = poses[scene.bodies()[2].link].transform_vector3(glam::DVec3::X);
    assert!(
        (x - glam::DVec3::new(0.0, -1.0, 0.0)).length() < 1e-12,
        "{x}"
    );
    // The arm swings into the post: some cells collide, others are free.
    let npz = f.path("arm.npz");
    run_ok(&[
        "compute",
        s(&task),
        "--out",
        s(&npz),
        "--quiet",
        "--package-path",
        s(&f.path("pkgs")),
    ]);
    let c = cspace::cspace::CSpace::read_npz(&npz).unwrap();
    let hits = c.occupancy().iter().filter(|&&v| v == 1).count();
    assert!(hits > 0 && hits < c.occupancy().len(), "{hits}");
}

/// `scale="-1 1 1"` (valid URDF, used by Talos, TIAGo and Centauro for their mirrored
/// parts, there across y) gives the C-space a mirrored copy of the mesh file gives: the
/// barrel g1 mirrored across its y-z plane (it then points back), once by its scale and
/// once as its own file, by point clouds and by solid surfaces (which need the mirrored
/// faces outward).
#[test]
fn a_mirrored_mesh_gives_the_c_space_of_a_mirrored_copy_of_the_file() {
    let f = Fixture::new();
    let task = f.double_turret_at(10, 10);
    let urdf = task.with_file_name("double_turret.urdf");
    let text = std::fs::read_to_string(&urdf).unwrap();
    let original = "<collision><geometry><mesh filename=\"meshes/g1.stl\"/>";
    assert!(text.contains(original));
    let meshes = task.with_file_name("meshes");
    let mirror = glam::DVec3::new(-1.0, 1.0, 1.0);
    let copy = cspace::scene::load_mesh(&meshes.join("g1.stl"), mirror).unwrap();
    cspace::scene::write_stl(&meshes.join("g1_mirrored.stl"), &copy).unwrap();
    let compute = |mesh: &str, out: &str, extra: &[&str]| {
        std::fs::write(&urdf, text.replace(original, mesh)).unwrap();
        let out = f.path(out);
        let mut args = vec!["compute", s(&task), "--out", s(&out), "--quiet"];
        args.extend_from_slice(extra);
        run_ok(&args);
        cspace::cspace::CSpace::read_npz(&out)
            .unwrap()
            .occupancy()
            .to_vec()
    };
    let scaled_mesh = "<collision><geometry><mesh filename=\"meshes/g1.stl\" scale=\"-1 1 1\"/>";
    let copied_mesh = "<collision><geometry><mesh filename=\"meshes/g1_mirrored.stl\"/>";
    let count = |cells: &[u8]| cells.iter().filter(|&&c| c == 1).count();
    for extra in [&[][..], &["--method", "surface", "--solid"][..]] {
        let scaled = compute(scaled_mesh, "scaled.npz", extra);
        let copied = compute(copied_mesh, "copied.npz", extra);
        let unmirrored = compute(original, "original.npz", extra);
        assert!(
            scaled == copied,
            "{extra:?}: {} and {} occupied",
            count(&scaled),
            count(&copied)
        );
        assert!(
            scaled != unmirrored,
            "{extra:?}: the barrel is not symmetric across its y-z plane"
        );
    }
}

/// Limits given in radians are odd numbers of degrees: an end just past one (60 on a joint
/// of ±1.047 rad, ±59.989°) is refused with how far past and the value to give instead,
/// which is then taken; a configuration off the grid is told the nearest grid value.
#[test]
fn values_just_past_a_radian_limit_are_refused_with_the_value_to_give() {
    let f = Fixture::new();
    f.write(
        "r.urdf",
        r#"<robot name="r">
  <link name="base"><collision><geometry><sphere radius="0.05"/></geometry></collision></link>
  <link name="arm"><collision><origin xyz="0.5 0 0"/><geometry><box size="0.6 0.05 0.05"/></geometry></collision></link>
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-1.047" upper="1.047" effort="1" velocity="1"/></joint>
</robot>"#,
    );
    let task = |axis: &str| {
        f.write(
            "task.toml",
            &format!("robot = \"r.urdf\"\nsafe_distance = 0.01\npoint_spacing = 0.01\n[[axis]]\njoint = \"j\"\n{axis}"),
        )
    };
    let err = run_err(&["info", s(&task("start = -60\nend = 60\nstep = 5\n"))]);
    assert!(
        err.contains("axis[0].start")
            && err.contains("by 0.011319")
            && err.contains("give -59.988681"),
        "{err}"
    );
    let t = task("start = -59.988681\nend = 59.988681\nstep = 59.988681\n");
    run_ok(&["info", s(&t)]);
    let out = f.path("r.npz");
    run_ok(&["compute", s(&t), "--out", s(&out), "--quiet"]);
    let err = run_err(&["query", s(&out), "--config", "0.0001"]);
    assert!(err.contains("the nearest grid value is 0"), "{err}");
    run_ok(&["query", s(&out), "--config", "0"]);
}
