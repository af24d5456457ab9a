//! ROS and MoveIt descriptions as their users have them: xacro with macros, args, includes
//! and `$(find)`, packages found by their `package.xml` name, MoveIt SRDFs with default
//! disables and exceptions, adjacency through fixed links; and the real UR5 from
//! `../shared/robots` when it is there.

use crate::fixture::{cspace, run_err, run_ok, run_ok_stderr, s, Fixture};
use cspace::cspace::CSpace;
use std::path::PathBuf;

/// A two-link arm over a post, written as xacro in a package `my_robot` whose folder has
/// another name, three levels below the workspace root. The arm's length is an argument.
fn xacro_workspace(f: &Fixture) -> PathBuf {
    let pkg = "ws/src/group/my_robot-master";
    f.write(
        &format!("{pkg}/package.xml"),
        "<?xml version=\"1.0\"?>\n<package format=\"2\">\n  <name>my_robot</name>\n</package>\n",
    );
    let dir = f.path(pkg).join("meshes");
    std::fs::create_dir_all(&dir).unwrap();
    let post = cspace::geometry::TriangleMesh::cuboid(glam::DVec3::new(0.05, 0.05, 0.3));
    cspace::scene::write_stl(&dir.join("post.stl"), &post).unwrap();
    f.write(
        &format!("{pkg}/urdf/links.xacro"),
        r#"<?xml version="1.0"?>
<robot xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:macro name="rod" params="name length radius:=0.03 *origin">
    <link name="${name}">
      <collision>
        <xacro:insert_block name="origin"/>
        <geometry><cylinder radius="${radius}" length="${length}"/></geometry>
      </collision>
    </link>
  </xacro:macro>
</robot>
"#,
    );
    f.write(
        &format!("{pkg}/urdf/arm.xacro"),
        r#"<?xml version="1.0"?>
<robot name="arm" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:arg name="length" default="0.3"/>
  <xacro:property name="L" value="$(arg length)"/>
  <xacro:include filename="$(find my_robot)/urdf/links.xacro"/>
  <link name="base"/>
  <link name="post">
    <collision>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://my_robot/meshes/post.stl"/></geometry>
    </collision>
  </link>
  <xacro:rod name="link1" length="${L}">
    <origin xyz="${L/2} 0 0" rpy="0 ${pi/2} 0"/>
  </xacro:rod>
  <xacro:rod name="link2" length="${L}">
    <origin xyz="${L/2} 0 0" rpy="0 ${pi/2} 0"/>
  </xacro:rod>
  <joint name="fix" type="fixed"><parent link="base"/><child link="post"/></joint>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="link1"/><axis xyz="0 0 1"/>
    <limit lower="${-pi}" upper="${pi}" effort="1" velocity="1"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="link1"/><child link="link2"/><origin xyz="${L} 0 0"/><axis xyz="0 0 1"/>
    <limit lower="${-pi}" upper="${pi}" effort="1" velocity="1"/>
  </joint>
</robot>
"#,
    );
    f.write(
        "task.toml",
        &format!(
            "robot = \"{pkg}/urdf/arm.xacro\"\nxacro_args = {{ length = \"0.4\" }}\n\
             safe_distance = 0.02\npoint_spacing = 0.02\n{AXES}"
        ),
    )
}

const AXES: &str = "[[axis]]\njoint = \"j1\"\nstart = -180\nend = 180\nstep = 10\n\
    [[axis]]\njoint = \"j2\"\nstart = -180\nend = 180\nstep = 10\n";

/// `package_path` in the task, relative to it: info, compute, plan and render need no flag,
/// and a folder that is not there is refused as the task's field.
#[test]
fn a_task_s_package_path_needs_no_flag() {
    let f = Fixture::new();
    let task = xacro_workspace(&f);
    let text = std::fs::read_to_string(&task).unwrap();
    let with_path = f.write(
        "with_path.toml",
        &format!("package_path = [\"ws\"]\n{text}"),
    );
    let npz = f.path("with_path.npz");
    run_ok(&["info", s(&with_path)]);
    run_ok(&["compute", s(&with_path), "--out", s(&npz), "--quiet"]);
    let out = f.path("path.csv");
    run_ok(&[
        "plan",
        s(&with_path),
        "--cspace",
        s(&npz),
        "--start=-90,0",
        "--goal=90,0",
        "--out",
        s(&out),
    ]);
    run_ok(&["verify", s(&with_path), s(&out)]);
    let picture = f.path("scene.png");
    run_ok(&[
        "render",
        "scene",
        s(&with_path),
        "--config=0,0",
        "--out",
        s(&picture),
    ]);
    assert!(std::fs::metadata(&picture).unwrap().len() > 1000);
    // Without it, and without the flag, the package is not found.
    let err = run_err(&["info", s(&task)]);
    assert!(err.contains("my_robot"), "{err}");
    for (field, value) in [
        ("package_path[2]", "[\"ws\", \"nowhere\"]"),
        ("package_path", "\"nowhere\""),
    ] {
        let bad = f.write("bad.toml", &format!("package_path = {value}\n{text}"));
        let err = run_err(&["info", s(&bad)]);
        assert!(
            err.contains(&format!("field `{field}`")) && err.contains("not a folder"),
            "{err}"
        );
    }
}

/// The SRDF's named states are checked: `info` names the one in collision and its pairs,
/// `compute` warns of it, and `plan` takes a state's name as its start or goal.
#[test]
fn named_states_are_checked_and_plan_takes_them() {
    let f = Fixture::new();
    let task = xacro_workspace(&f);
    f.write(
        "arm.srdf",
        r#"<robot name="arm">
  <group name="arm"><joint name="j1"/><joint name="j2"/></group>
  <group_state name="reach" group="arm"><joint name="j1" value="0"/><joint name="j2" value="0"/></group_state>
  <group_state name="clear" group="arm"><joint name="j1" value="1.5707963"/><joint name="j2" value="0"/></group_state>
  <group_state name="aside" group="arm"><joint name="j1" value="-1.5707963"/><joint name="j2" value="0"/></group_state>
  <group_state name="gripper" group="hand"><joint name="finger" value="0.01"/></group_state>
</robot>
"#,
    );
    let text = std::fs::read_to_string(&task).unwrap();
    let with_states = f.write(
        "states.toml",
        &format!("package_path = \"ws\"\n{text}\n[collision]\nsrdf = \"arm.srdf\"\n"),
    );
    let said = run_ok(&["info", s(&with_states)]);
    let line = |name: &str| {
        said.lines()
            .find(|l| l.trim_start().starts_with(name))
            .unwrap_or_else(|| panic!("{said}"))
            .to_string()
    };
    assert!(
        line("reach").contains("IN COLLISION") && line("reach").contains("post"),
        "{said}"
    );
    assert!(line("clear").ends_with("free"), "{said}");
    assert!(line("gripper").contains("lacks (finger)"), "{said}");
    let npz = f.path("states.npz");
    let (_, warned) = run_ok_stderr(&["compute", s(&with_states), "--out", s(&npz), "--quiet"]);
    assert!(
        warned.contains("SRDF state `reach`: IN COLLISION"),
        "{warned}"
    );
    let out = f.path("from_state.csv");
    run_ok(&[
        "plan",
        s(&with_states),
        "--planner",
        "rrt-connect",
        "--start",
        "clear",
        "--goal",
        "aside",
        "--out",
        s(&out),
    ]);
    let first = std::fs::read_to_string(&out).unwrap();
    let first = first.lines().find(|l| !l.starts_with('#')).unwrap();
    assert!(first.starts_with("time,j1,j2"), "{first}");
    for (start, said) in [
        ("reach", "in collision"),
        (
            "nowhere",
            "neither a configuration nor a named state of the SRDF (reach, clear, aside, gripper)",
        ),
        ("gripper", "names joints the robot lacks"),
    ] {
        let err = run_err(&[
            "plan",
            s(&with_states),
            "--planner",
            "rrt-connect",
            "--start",
            start,
            "--goal",
            "aside",
        ]);
        assert!(err.contains(said), "{start}: {err}");
    }
}

/// The real UR5 with its MoveIt SRDF and one more state that folds the forearm into the
/// base: `info` says its `home` and `up` are free and names the pairs of the folded one.
#[test]
fn the_ur5_s_folded_state_is_named_in_collision() {
    let Some(robots) = shared_robots() else {
        return;
    };
    let f = Fixture::new();
    let xacro = robots.join("ur_description/urdf/ur5.xacro");
    let srdf = std::fs::read_to_string(robots.join("ur5_moveit_config/config/ur5.srdf")).unwrap();
    let folded = srdf.replace(
        "</robot>",
        "<group_state name=\"folded\" group=\"manipulator\"><joint name=\"shoulder_pan_joint\" value=\"0\"/>\
         <joint name=\"shoulder_lift_joint\" value=\"0\"/><joint name=\"elbow_joint\" value=\"2.967\"/></group_state></robot>",
    );
    let srdf = f.write("ur5.srdf", &folded);
    let axes = "[[axis]]\njoint = \"shoulder_pan_joint\"\nstep = 10\n\
        [[axis]]\njoint = \"shoulder_lift_joint\"\nstart = -180\nend = 0\nstep = 10\n\
        [[axis]]\njoint = \"elbow_joint\"\nstep = 10\n";
    let task = f.write(
        "task.toml",
        &format!(
            "robot = \"{}\"\npackage_path = \"{}\"\nsafe_distance = 0.01\npoint_spacing = 0.01\n\
             {axes}[collision]\nsrdf = \"{}\"\n",
            s(&xacro),
            s(&robots),
            s(&srdf)
        ),
    );
    let info = run_ok(&["info", s(&task)]);
    let state = |name: &str| {
        info.lines()
            .find(|l| l.trim_start().starts_with(&format!("{name} ")))
            .unwrap_or_else(|| panic!("{info}"))
            .to_string()
    };
    assert!(state("home").ends_with("free"), "{info}");
    assert!(state("up").ends_with("free"), "{info}");
    assert!(
        state("folded").contains("IN COLLISION")
            && state("folded").contains("forearm_link--base_link_inertia"),
        "{info}"
    );
    // `up` holds wrist 1 at -90 degrees, which this task holds at 0: not a start here.
    let err = run_err(&[
        "plan",
        s(&task),
        "--planner",
        "prm",
        "--start",
        "up",
        "--goal",
        "home",
    ]);
    assert!(
        err.contains("wrist_1_joint") && err.contains("which the task holds at"),
        "{err}"
    );
}

#[test]
fn a_xacro_robot_in_a_package_equals_the_same_robot_written_as_urdf() {
    let f = Fixture::new();
    let task = xacro_workspace(&f);
    let ws = f.path("ws");
    let expanded = run_ok(&[
        "xacro",
        s(&f.path("ws/src/group/my_robot-master/urdf/arm.xacro")),
        "--xacro-arg",
        "length=0.4",
        "--package-path",
        s(&ws),
    ]);
    assert!(
        expanded.contains("length=\"0.4\"") && expanded.contains("package://my_robot"),
        "{expanded}"
    );
    f.write("plain/arm.urdf", &expanded);
    let post = f.path("ws/src/group/my_robot-master/meshes/post.stl");
    let plain = f.write(
        "plain/task.toml",
        &format!("robot = \"arm.urdf\"\nsafe_distance = 0.02\npoint_spacing = 0.02\n{AXES}"),
    );
    let (a, b) = (f.path("xacro.npz"), f.path("plain.npz"));
    run_ok(&[
        "compute",
        s(&task),
        "--out",
        s(&a),
        "--package-path",
        s(&ws),
        "--quiet",
    ]);
    run_ok(&[
        "compute",
        s(&plain),
        "--out",
        s(&b),
        "--package-path",
        s(&ws),
        "--quiet",
    ]);
    let (a, b) = (CSpace::read_npz(&a).unwrap(), CSpace::read_npz(&b).unwrap());
    assert_eq!(a.occupancy(), b.occupancy());
    let occupied = a.meta().occupied_cells as f64 / a.occupancy().len() as f64;
    assert!(occupied > 0.01 && occupied < 0.9, "{occupied}");
    assert!(post.exists());
    // The command line's argument wins over the task's: a longer arm reaches the post more.
    let longer = f.path("longer.npz");
    run_ok(&[
        "compute",
        s(&task),
        "--out",
        s(&longer),
        "--package-path",
        s(&ws),
        "--xacro-arg",
        "length=0.6",
        "--quiet",
    ]);
    let longer = CSpace::read_npz(&longer).unwrap();
    assert!(longer.meta().occupied_cells > a.meta().occupied_cells);
    // Without the package path the package is not found, and the message says where it looked.
    let err = run_err(&["info", s(&task)]);
    assert!(err.contains("my_robot"), "{err}");
}

#[test]
fn moveit_srdfs_default_disables_exceptions_several_files_and_xacro() {
    let f = Fixture::new();
    let task = xacro_workspace(&f);
    let ws = f.path("ws");
    f.write(
        "arm.srdf",
        "<robot name=\"arm\">\n<group name=\"arm\"><chain base_link=\"base\" tip_link=\"link2\"/></group>\n\
         <virtual_joint name=\"v\" type=\"fixed\" parent_frame=\"world\" child_link=\"base\"/>\n\
         <disable_default_collisions link=\"link2\"/>\n\
         <enable_collisions link1=\"link2\" link2=\"post\"/>\n</robot>\n",
    );
    f.write(
        "more.srdf.xacro",
        "<robot name=\"arm\" xmlns:xacro=\"http://www.ros.org/wiki/xacro\">\n\
         <xacro:property name=\"other\" value=\"post\"/>\n\
         <disable_collisions link1=\"link1\" link2=\"${other}\" reason=\"Never\"/>\n</robot>\n",
    );
    let text = std::fs::read_to_string(&task).unwrap();
    f.write(
        "task.toml",
        &format!("{text}[collision]\nsrdf = [\"arm.srdf\", \"more.srdf.xacro\"]\n"),
    );
    let info = run_ok(&["info", s(&task), "--package-path", s(&ws)]);
    // link1-post is off (second file); link2-post is on again despite the default.
    assert!(
        info.contains("link2      post       depends on axes 1,2"),
        "{info}"
    );
    assert!(
        info.lines()
            .any(|l| l.contains("post") && l.contains("link1") && l.contains("disabled")),
        "{info}"
    );
    assert!(info.contains("<group> x1"), "{info}");
    assert!(info.contains("virtual joint `v`"), "{info}");
    f.write(
        "arm.srdf",
        "<robot name=\"arm\"><enable_collisions link1=\"link2\" link2=\"tool\"/></robot>",
    );
    // An SRDF for a larger robot (a tool this description lacks) is read for the links
    // it has: its other entries are skipped, warned of and listed, as MoveIt does.
    f.write(
        "arm.srdf",
        "<robot name=\"arm\"><enable_collisions link1=\"link2\" link2=\"tool\"/>\
         <disable_collisions link1=\"link1\" link2=\"gripper\"/>\
         <disable_default_collisions link=\"camera\"/></robot>",
    );
    let (info, stderr) = run_ok_stderr(&["info", s(&task), "--package-path", s(&ws)]);
    assert!(
        stderr.contains("warning: 3 SRDF entries name links the robot lacks and were skipped"),
        "{stderr}"
    );
    assert!(
        info.contains("SRDF entries naming links the robot lacks, skipped: <disable_collisions link1=\"link1\" link2=\"gripper\">, <disable_default_collisions link=\"camera\">, <enable_collisions link1=\"link2\" link2=\"tool\">"),
        "{info}"
    );
    assert!(
        info.lines()
            .any(|l| l.contains("post") && l.contains("link1") && l.contains("disabled")),
        "the known links' entries still hold: {info}"
    );
}

#[test]
fn adjacency_sees_through_links_without_geometry_and_keeps_fixed_tools_checked() {
    let f = Fixture::new();
    f.write(
        "r.urdf",
        r#"<robot name="r">
  <link name="base"><collision><geometry><box size="0.2 0.2 0.2"/></geometry></collision></link>
  <link name="arm"><collision><origin xyz="0.3 0 0"/><geometry><box size="0.4 0.05 0.05"/></geometry></collision></link>
  <link name="arm_sc"><collision><origin xyz="0.15 0 0"/><geometry><sphere radius="0.1"/></geometry></collision></link>
  <link name="flange"/>
  <link name="tool"><collision><geometry><sphere radius="0.05"/></geometry></collision></link>
  <joint name="j1" type="continuous"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/></joint>
  <joint name="sc" type="fixed"><parent link="arm"/><child link="arm_sc"/></joint>
  <joint name="j2" type="continuous"><parent link="arm"/><child link="flange"/><origin xyz="0.6 0 0"/><axis xyz="0 0 1"/></joint>
  <joint name="j3" type="continuous"><parent link="flange"/><child link="tool"/><axis xyz="1 0 0"/></joint>
</robot>"#,
    );
    let task = f.write(
        "task.toml",
        "robot = \"r.urdf\"\nsafe_distance = 0.02\npoint_spacing = 0.02\n\
         [[axis]]\njoint = \"j1\"\nstart = 0\nend = 350\nstep = 10\n\
         [[axis]]\njoint = \"j2\"\nstart = 0\nend = 350\nstep = 10\n",
    );
    let info = run_ok(&["info", s(&task)]);
    for pair in [
        "base           arm ",
        "arm            arm_sc",
        "arm            tool",
    ] {
        assert!(
            info.lines()
                .any(|l| l.contains(pair) && l.contains("adjacent")),
            "{pair}: {info}"
        );
    }
    // The capsule fixed to the arm is checked against the base (it could hit it), and
    // collides with it in every cell: compute says so.
    assert!(
        info.lines()
            .any(|l| l.contains("arm_sc") && l.contains("base") && l.contains("depends on")),
        "{info}"
    );
    let out = cspace()
        .args(["compute", s(&task), "--out", s(&f.path("c.npz")), "--quiet"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("arm_sc and base collide in every cell"),
        "{stderr}"
    );
}

#[test]
fn a_pair_touching_in_every_cell_is_warned_about() {
    let f = Fixture::new();
    f.write(
        "r.urdf",
        r#"<robot name="r">
  <link name="base"><collision><geometry><cylinder radius="0.3" length="0.1"/></geometry></collision></link>
  <link name="arm"><collision><origin xyz="2 0 0"/><geometry><sphere radius="0.05"/></geometry></collision></link>
  <link name="skirt"><collision><geometry><cylinder radius="0.35" length="0.05"/></geometry></collision></link>
  <joint name="j1" type="continuous"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/></joint>
  <joint name="j2" type="continuous"><parent link="arm"/><child link="skirt"/><axis xyz="0 0 1"/></joint>
</robot>"#,
    );
    let task = f.write(
        "task.toml",
        "robot = \"r.urdf\"\nsafe_distance = 0.02\npoint_spacing = 0.02\n\
         [[axis]]\njoint = \"j2\"\nstart = 0\nend = 350\nstep = 10\n",
    );
    let out = cspace()
        .args(["compute", s(&task), "--out", s(&f.path("c.npz")), "--quiet"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains("skirt and base collide in every cell")
            || stderr.contains("base and skirt collide in every cell"),
        "{stderr}"
    );
    // Without factors the pair cannot be named, but the run still says what it sees.
    let out = cspace()
        .args(["compute", s(&task), "--out", s(&f.path("d.npz")), "--quiet"])
        .arg("--occupancy-only")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(stderr.contains("every cell collides"), "{stderr}");
}

/// `../shared/robots`, or `None` with a message when this clone does not have it.
/// The share of a C-space file's cells that are occupied.
fn occupied_fraction(path: &std::path::Path) -> f64 {
    let c = CSpace::read_npz(path).unwrap();
    c.meta().occupied_cells as f64 / c.occupancy().len() as f64
}

fn shared_robots() -> Option<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/robots");
    if dir.join("ur_description").is_dir() {
        Some(dir)
    } else {
        eprintln!("skipping: ../shared/robots is not here (a user's clone does not have it)");
        None
    }
}

#[test]
fn the_ur5_loads_from_its_xacro_and_its_moveit_srdf() {
    let Some(robots) = shared_robots() else {
        return;
    };
    let f = Fixture::new();
    let xacro = robots.join("ur_description/urdf/ur5.xacro");
    let srdf = robots.join("ur5_moveit_config/config/ur5.srdf");
    let axes = "[[axis]]\njoint = \"shoulder_pan_joint\"\nstart = -180\nend = 180\nstep = 15\n\
        [[axis]]\njoint = \"shoulder_lift_joint\"\nstart = -180\nend = 0\nstep = 15\n\
        [[axis]]\njoint = \"elbow_joint\"\nstart = -180\nend = 180\nstep = 15\n";
    let task = f.write(
        "task.toml",
        &format!(
            "robot = \"{}\"\nsafe_distance = 0.01\npoint_spacing = 0.01\n{axes}\
             [collision]\nsrdf = \"{}\"\n",
            s(&xacro),
            s(&srdf)
        ),
    );
    let info = run_ok(&["info", s(&task), "--package-path", s(&robots)]);
    assert!(info.contains("robot `ur5_robot`"), "{info}");
    assert!(info.contains("wrist_3_link"), "{info}");
    assert!(info.contains("5 disabled"), "{info}");
    let out = f.path("ur5.npz");
    run_ok(&[
        "compute",
        s(&task),
        "--out",
        s(&out),
        "--package-path",
        s(&robots),
        "--quiet",
    ]);
    let occupied = occupied_fraction(&out);
    assert!(occupied > 0.02 && occupied < 0.6, "UR5 occupied {occupied}");
}

#[test]
fn axes_default_to_the_joint_limits_and_a_continuous_joint_to_a_full_turn() {
    let f = Fixture::new();
    f.write(
        "r.urdf",
        r#"<robot name="r">
  <link name="base"/><link name="a"><collision><geometry><sphere radius="0.05"/></geometry></collision></link>
  <link name="b"><collision><origin xyz="0.3 0 0"/><geometry><sphere radius="0.05"/></geometry></collision></link>
  <joint name="limited" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/>
    <limit lower="-1.5707963267948966" upper="1.5707963267948966" effort="1" velocity="1"/></joint>
  <joint name="free" type="continuous"><parent link="base"/><child link="b"/><axis xyz="0 0 1"/></joint>
</robot>"#,
    );
    let task = f.write(
        "task.toml",
        "robot = \"r.urdf\"\nsafe_distance = 0.02\npoint_spacing = 0.02\n\
         [[axis]]\njoint = \"limited\"\nstep = 15\n[[axis]]\njoint = \"free\"\nstep = 30\n",
    );
    let info = run_ok(&["info", s(&task)]);
    assert!(info.contains("-90:15:90 deg, 13 values"), "{info}");
    assert!(
        info.contains("0:30:330 deg, 12 values, wraps around"),
        "{info}"
    );
    f.write(
        "task.toml",
        "robot = \"r.urdf\"\nsafe_distance = 0.02\npoint_spacing = 0.02\n\
         [[axis]]\njoint = \"limited\"\nstep = 25\n",
    );
    // An end the user did not write stops at the last grid value within the limit.
    let info = run_ok(&["info", s(&task)]);
    assert!(info.contains("-90:25:85 deg, 8 values"), "{info}");
    f.write(
        "task.toml",
        "robot = \"r.urdf\"\nsafe_distance = 0.02\npoint_spacing = 0.02\n\
         [[axis]]\njoint = \"limited\"\nend = 90\nstep = 25\n",
    );
    let err = run_err(&["info", s(&task)]);
    assert!(
        err.contains("axis[0].step") && err.contains("does not divide"),
        "{err}"
    );
}

/// A wrapper URDF around the robot text `urdf`, as a user writes one by hand: every name
/// prefixed, each root fixed to `world` at its base, obstacles as links.
fn wrapper(robots: &[(&str, &str, &str, &str)], obstacles: &str) -> String {
    let mut out = String::from("<robot name=\"scene\">\n<link name=\"world\"/>\n");
    for (urdf, root, prefix, origin) in robots {
        let body = urdf
            .split_once("<robot")
            .and_then(|(_, rest)| rest.split_once('>'))
            .map(|(_, rest)| rest.rsplit_once("</robot>").unwrap().0)
            .unwrap();
        out += &body
            .replace(" name=\"", &format!(" name=\"{prefix}"))
            .replace(" link=\"", &format!(" link=\"{prefix}"));
        out += &format!(
            "<joint name=\"{prefix}mount\" type=\"fixed\"><parent link=\"world\"/>\
             <child link=\"{prefix}{root}\"/>{origin}</joint>\n"
        );
    }
    out + obstacles + "</robot>\n"
}

const TABLE_TOML: &str =
    "[[obstacle]]\nname = \"table\"\nshape = \"box\"\nsize = [1.2, 0.8, 0.04]\n\
    xyz = [0.3, 0, -0.05]\n\
    [[obstacle]]\nname = \"pole\"\nshape = \"capsule\"\nradius = 0.05\nlength = 0.3\n\
    xyz = [0.4, 0, 0.15]\nrpy = [0, 0.3, 0]\n";

const TABLE_URDF: &str = r#"<link name="table"><collision><geometry><box size="1.2 0.8 0.04"/></geometry></collision></link>
<joint name="table_pose" type="fixed"><parent link="world"/><child link="table"/><origin xyz="0.3 0 -0.05"/></joint>
<link name="pole"><collision><geometry><cylinder radius="0.05" length="0.3"/></geometry></collision>
<collision><origin xyz="0 0 0.15"/><geometry><sphere radius="0.05"/></geometry></collision>
<collision><origin xyz="0 0 -0.15"/><geometry><sphere radius="0.05"/></geometry></collision></link>
<joint name="pole_pose" type="fixed"><parent link="world"/><child link="pole"/><origin xyz="0.4 0 0.15" rpy="0 0.3 0"/></joint>
"#;

#[test]
fn two_robots_and_obstacles_in_the_task_file_equal_a_wrapper_urdf() {
    let f = Fixture::new();
    let arm = r#"<robot name="arm">
  <link name="base"><collision><geometry><cylinder radius="0.06" length="0.1"/></geometry></collision></link>
  <link name="upper"><collision><origin xyz="0.2 0 0.1" rpy="0 1.5707963 0"/><geometry><cylinder radius="0.03" length="0.4"/></geometry></collision></link>
  <link name="fore"><collision><origin xyz="0.15 0 0"/><geometry><sphere radius="0.05"/></geometry></collision></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="upper"/><axis xyz="0 0 1"/><limit lower="-3.2" upper="3.2" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="upper"/><child link="fore"/><origin xyz="0.4 0 0.1"/><axis xyz="0 1 0"/><limit lower="-3.2" upper="3.2" effort="1" velocity="1"/></joint>
</robot>
"#;
    f.write("arm/arm.urdf", arm);
    let axes = "[[axis]]\njoint = \"l_j1\"\nstart = -180\nend = 180\nstep = 15\n\
        [[axis]]\njoint = \"r_j1\"\nstart = -180\nend = 180\nstep = 15\n\
        [[axis]]\njoint = \"r_j2\"\nstart = -90\nend = 90\nstep = 30\n";
    let composed = f.write(
        "composed.toml",
        &format!(
            "safe_distance = 0.02\npoint_spacing = 0.02\n\
             [[robot]]\ndescription = \"arm/arm.urdf\"\nprefix = \"l_\"\nbase = {{ xyz = [0, 0.35, 0] }}\n\
             [[robot]]\ndescription = \"arm/arm.urdf\"\nprefix = \"r_\"\nbase = {{ xyz = [0.6, -0.3, 0], rpy = [0, 0, 3.14159] }}\n\
             {TABLE_TOML}{axes}"
        ),
    );
    f.write(
        "wrapper.urdf",
        &wrapper(
            &[
                (arm, "base", "l_", "<origin xyz=\"0 0.35 0\"/>"),
                (
                    arm,
                    "base",
                    "r_",
                    "<origin xyz=\"0.6 -0.3 0\" rpy=\"0 0 3.14159\"/>",
                ),
            ],
            TABLE_URDF,
        ),
    );
    let wrapped = f.write(
        "wrapped.toml",
        &format!("robot = \"wrapper.urdf\"\nsafe_distance = 0.02\npoint_spacing = 0.02\n{axes}"),
    );
    let (a, b) = (f.path("a.npz"), f.path("b.npz"));
    run_ok(&["compute", s(&composed), "--out", s(&a), "--quiet"]);
    run_ok(&["compute", s(&wrapped), "--out", s(&b), "--quiet"]);
    let (a, b) = (CSpace::read_npz(&a).unwrap(), CSpace::read_npz(&b).unwrap());
    assert_eq!(
        a.occupancy(),
        b.occupancy(),
        "composed and wrapper scenes differ"
    );
    assert_eq!(a.meta().pairs, b.meta().pairs);
    assert!(
        a.meta()
            .pairs
            .iter()
            .any(|[x, y]| x.starts_with("l_") && y.starts_with("r_")
                || x.starts_with("r_") && y.starts_with("l_")),
        "{:?}",
        a.meta().pairs
    );
    assert!(a
        .meta()
        .pairs
        .iter()
        .any(|[x, y]| x == "pole" || y == "pole"));
    let share = a.meta().occupied_cells as f64 / a.occupancy().len() as f64;
    assert!(share > 0.01 && share < 0.9, "{share}");
    // Two robots without prefixes share link names: refused, naming the field.
    let text = std::fs::read_to_string(&composed)
        .unwrap()
        .replace("prefix = \"r_\"", "prefix = \"l_\"");
    f.write("composed.toml", &text);
    let err = run_err(&["info", s(&composed)]);
    assert!(
        err.contains("robot[1].prefix") && err.contains("`l_base`"),
        "{err}"
    );
}

#[test]
fn two_ur5s_on_a_table_written_in_the_task_file_equal_the_wrapper_urdf() {
    let Some(robots) = shared_robots() else {
        return;
    };
    let f = Fixture::new();
    let xacro = robots.join("ur_description/urdf/ur5.xacro");
    let ur5 = run_ok(&["xacro", s(&xacro), "--package-path", s(&robots)]);
    let axes = "[[axis]]\njoint = \"l_shoulder_pan_joint\"\nstart = -180\nend = 180\nstep = 30\n\
        [[axis]]\njoint = \"l_shoulder_lift_joint\"\nstart = -180\nend = 0\nstep = 30\n\
        [[axis]]\njoint = \"r_shoulder_pan_joint\"\nstart = -180\nend = 180\nstep = 30\n\
        [[axis]]\njoint = \"r_shoulder_lift_joint\"\nstart = -180\nend = 0\nstep = 30\n";
    let composed = f.write(
        "composed.toml",
        &format!(
            "safe_distance = 0.01\npoint_spacing = 0.02\nallow_unsafe_spacing = true\n\
             [[robot]]\ndescription = \"{x}\"\nprefix = \"l_\"\nbase = {{ xyz = [0, 0.4, 0] }}\n\
             [[robot]]\ndescription = \"{x}\"\nprefix = \"r_\"\nbase = {{ xyz = [0, -0.4, 0] }}\n\
             {TABLE_TOML}{axes}",
            x = s(&xacro)
        ),
    );
    f.write(
        "wrapper.urdf",
        &wrapper(
            &[
                (&ur5, "base_link", "l_", "<origin xyz=\"0 0.4 0\"/>"),
                (&ur5, "base_link", "r_", "<origin xyz=\"0 -0.4 0\"/>"),
            ],
            TABLE_URDF,
        ),
    );
    let wrapped = f.write(
        "wrapped.toml",
        &format!(
            "robot = \"wrapper.urdf\"\nsafe_distance = 0.01\npoint_spacing = 0.02\n\
             allow_unsafe_spacing = true\n{axes}"
        ),
    );
    let (a, b) = (f.path("a.npz"), f.path("b.npz"));
    let pkg = ["--package-path", s(&robots)];
    run_ok(
        &[
            &["compute", s(&composed), "--out", s(&a), "--quiet"][..],
            &pkg,
        ]
        .concat(),
    );
    run_ok(
        &[
            &["compute", s(&wrapped), "--out", s(&b), "--quiet"][..],
            &pkg,
        ]
        .concat(),
    );
    let (a, b) = (CSpace::read_npz(&a).unwrap(), CSpace::read_npz(&b).unwrap());
    assert_eq!(
        a.occupancy(),
        b.occupancy(),
        "composed and wrapper scenes differ"
    );
    let share = a.meta().occupied_cells as f64 / a.occupancy().len() as f64;
    assert!(share > 0.01 && share < 0.95, "{share}");
    // Its pan x pan section, with the long prefixed pair names: every text inside the
    // picture, each pair in a colour of its own, the names whole.
    let section = cspace::render::Section::new(&a, &[0, 2], &[0, 5, 0, 5]);
    let layout = cspace::render::slice_layout(
        a.meta(),
        &section,
        cspace::render::SliceStyle::Auto,
        &cspace::render::SliceOptions::default(),
    );
    assert!(layout.colours.len() > 3, "{:?}", layout.colours);
    for (k, (name, colour)) in layout.colours.iter().enumerate() {
        assert!(
            !layout.colours[..k].iter().any(|(_, c)| c == colour),
            "{name} shares its colour"
        );
        assert!(
            layout.texts.iter().any(|(t, _)| t == name),
            "{name} is not shown whole"
        );
    }
    let (w, h) = layout.size;
    for (text, [x0, y0, x1, y1]) in &layout.texts {
        assert!(
            *x0 >= 0 && *y0 >= 0 && *x1 <= w as i32 && *y1 <= h as i32,
            "{text} leaves the {w}x{h} picture"
        );
    }
}

#[test]
fn a_full_turn_wraps_only_where_the_joint_can_go_round_and_paths_are_written_unwrapped() {
    let f = Fixture::new();
    f.write(
        "r.urdf",
        r#"<robot name="r">
  <link name="base"/><link name="post"><collision><origin xyz="0 -0.5 0"/><geometry><box size="0.1 0.1 0.1"/></geometry></collision></link>
  <link name="a"><collision><origin xyz="0.3 0 0"/><geometry><sphere radius="0.05"/></geometry></collision></link>
  <link name="b"><collision><origin xyz="-0.3 0 0.5"/><geometry><sphere radius="0.05"/></geometry></collision></link>
  <link name="c"><collision><origin xyz="0 0.3 1"/><geometry><sphere radius="0.05"/></geometry></collision></link>
  <joint name="fix" type="fixed"><parent link="base"/><child link="post"/></joint>
  <joint name="round" type="continuous"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/></joint>
  <joint name="half" type="revolute"><parent link="base"/><child link="b"/><origin xyz="0 0 0.5"/><axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="1" velocity="1"/></joint>
  <joint name="two" type="revolute"><parent link="base"/><child link="c"/><origin xyz="0 0 1"/><axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="1" velocity="1"/></joint>
</robot>"#,
    );
    let task = f.write(
        "task.toml",
        "robot = \"r.urdf\"\nsafe_distance = 0.02\npoint_spacing = 0.02\n\
         [[axis]]\njoint = \"round\"\nstart = 0\nend = 350\nstep = 10\n\
         [[axis]]\njoint = \"half\"\nstart = -180\nend = 170\nstep = 10\n\
         [[axis]]\njoint = \"two\"\nstart = -180\nend = 170\nstep = 10\n",
    );
    let info = run_ok(&["info", s(&task)]);
    let line = |name: &str| info.lines().find(|l| l.contains(name)).unwrap().to_string();
    assert!(line("round").contains("wraps around"), "{info}");
    assert!(
        !line("half").contains("wraps"),
        "±180° is no full turn inside its limits: {info}"
    );
    assert!(line("two").contains("wraps around"), "{info}");
    let npz = f.path("c.npz");
    run_ok(&["compute", s(&task), "--out", s(&npz), "--quiet"]);
    let path = f.path("p.csv");
    run_ok(&[
        "plan",
        s(&task),
        "--cspace",
        s(&npz),
        "--start",
        "330,0,0",
        "--goal",
        "30,0,0",
        "--out",
        s(&path),
    ]);
    let csv = std::fs::read_to_string(&path).unwrap();
    assert!(
        csv.starts_with("# positions are continuous (unwrapped)"),
        "{csv}"
    );
    let firsts: Vec<f64> = csv
        .lines()
        .skip(2)
        .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
        .collect();
    assert_eq!(firsts.first(), Some(&330.0));
    assert_eq!(
        firsts.last(),
        Some(&390.0),
        "the seam crossed forwards: {csv}"
    );
    assert!(firsts.windows(2).all(|w| w[1] >= w[0]), "{csv}");
    // The unwrapped path reads back and verifies.
    run_ok(&["verify", s(&task), s(&path), "--method", "point-cloud"]);
}

#[test]
fn a_parked_floating_base_is_held_at_zero() {
    let f = Fixture::new();
    let task = f.ball_and_box("");
    let urdf = crate::fixture::BALL_URDF.replace(
        r#"<joint name="mount" type="fixed">"#,
        r#"<joint name="mount" type="floating">"#,
    );
    f.write("ball.urdf", &urdf);
    let floating = f.path("floating.npz");
    run_ok(&["compute", s(&task), "--out", s(&floating), "--quiet"]);
    f.write("ball.urdf", crate::fixture::BALL_URDF);
    let fixed = f.path("fixed.npz");
    run_ok(&["compute", s(&task), "--out", s(&fixed), "--quiet"]);
    assert_eq!(
        CSpace::read_npz(&floating).unwrap().occupancy(),
        CSpace::read_npz(&fixed).unwrap().occupancy()
    );
}

#[test]
fn the_ur5_collada_visuals_read_in_metres_like_its_stl_collision_meshes() {
    let Some(robots) = shared_robots() else {
        return;
    };
    let dir = robots.join("ur_description/meshes/ur5");
    for part in [
        "base", "shoulder", "upperarm", "forearm", "wrist1", "wrist2", "wrist3",
    ] {
        let load = |kind: &str, ext: &str| {
            let path = dir.join(kind).join(format!("{part}.{ext}"));
            cspace::scene::load_mesh(&path, glam::DVec3::ONE)
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        };
        let (visual, collision) = (load("visual", "dae"), load("collision", "stl"));
        let extent = |m: &cspace::geometry::TriangleMesh| {
            let lo = m
                .vertices
                .iter()
                .fold(glam::DVec3::splat(f64::MAX), |a, v| a.min(*v));
            let hi = m
                .vertices
                .iter()
                .fold(glam::DVec3::splat(f64::MIN), |a, v| a.max(*v));
            hi - lo
        };
        let (v, c) = (extent(&visual), extent(&collision));
        // The same part, in the same unit: extents within 30 % of each other.
        let ratio = v.length() / c.length();
        assert!(
            (0.7..1.3).contains(&ratio),
            "{part}: visual {v} collision {c}"
        );
    }
}

#[test]
fn collision_matrix_finds_adjacent_default_and_never_pairs_deterministically() {
    let f = Fixture::new();
    f.write(
        "r.urdf",
        r#"<robot name="r">
  <link name="base"><collision><geometry><cylinder radius="0.3" length="0.1"/></geometry></collision></link>
  <link name="arm"><collision><origin xyz="2 0 0"/><geometry><sphere radius="0.05"/></geometry></collision></link>
  <link name="skirt"><collision><geometry><cylinder radius="0.35" length="0.05"/></geometry></collision></link>
  <link name="far"><collision><origin xyz="0 0 5"/><geometry><sphere radius="0.05"/></geometry></collision></link>
  <link name="rod"><collision><origin xyz="0.5 0 0"/><geometry><box size="1 0.05 0.05"/></geometry></collision></link>
  <link name="post"><collision><origin xyz="0 0.8 0"/><geometry><box size="0.1 0.1 0.5"/></geometry></collision></link>
  <joint name="j1" type="continuous"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/></joint>
  <joint name="j2" type="continuous"><parent link="arm"/><child link="skirt"/><axis xyz="0 0 1"/></joint>
  <joint name="j3" type="fixed"><parent link="base"/><child link="far"/></joint>
  <joint name="j4" type="continuous"><parent link="base"/><child link="rod"/><axis xyz="0 0 1"/></joint>
  <joint name="j5" type="fixed"><parent link="base"/><child link="post"/></joint>
  <link name="wall"><collision><origin xyz="1.05 -3 0"/><geometry><box size="2 0.5 0.5"/></geometry></collision></link>
  <link name="slider"><collision><origin xyz="0 -2.735 0"/><geometry><sphere radius="0.01"/></geometry></collision></link>
  <joint name="j6" type="fixed"><parent link="base"/><child link="wall"/></joint>
  <joint name="j7" type="prismatic"><parent link="base"/><child link="slider"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="1" effort="1" velocity="1"/></joint>
</robot>"#,
    );
    let task = f.write(
        "task.toml",
        "robot = \"r.urdf\"\nsafe_distance = 0.02\npoint_spacing = 0.02\n\
         [[axis]]\njoint = \"j1\"\nstep = 30\n",
    );
    let (one, two) = (f.path("one.srdf"), f.path("two.srdf"));
    let out = run_ok(&[
        "collision-matrix",
        s(&task),
        "--samples",
        "2000",
        "--out",
        s(&one),
    ]);
    assert!(out.contains("wrote"), "{out}");
    run_ok(&[
        "collision-matrix",
        s(&task),
        "--samples",
        "2000",
        "--out",
        s(&two),
    ]);
    let text = std::fs::read_to_string(&one).unwrap();
    assert_eq!(
        text,
        std::fs::read_to_string(&two).unwrap(),
        "same seed, same file"
    );
    let reason = |a: &str, b: &str| {
        text.lines()
            .find(|l| {
                (l.contains(&format!("link1=\"{a}\"")) && l.contains(&format!("link2=\"{b}\"")))
                    || (l.contains(&format!("link1=\"{b}\""))
                        && l.contains(&format!("link2=\"{a}\"")))
            })
            .and_then(|l| l.split("reason=\"").nth(1))
            .map(|r| r.split('"').next().unwrap().to_string())
    };
    assert_eq!(reason("base", "arm").as_deref(), Some("Adjacent"));
    assert_eq!(
        reason("base", "skirt").as_deref(),
        Some("Default"),
        "{text}"
    );
    assert_eq!(reason("arm", "far").as_deref(), Some("Never"), "{text}");
    assert_eq!(reason("rod", "skirt").as_deref(), Some("Default"), "{text}");
    // The rod sweeps through the post in some samples only: it stays checked.
    assert_eq!(reason("rod", "post"), None, "{text}");
    // Clear of the wall at the default pose (slider at 0), along its face past 3 cm of 1 m.
    assert_eq!(
        reason("slider", "wall").as_deref(),
        Some("Always"),
        "{text}"
    );
    // The file is an SRDF the task takes.
    let text = std::fs::read_to_string(&task).unwrap();
    f.write(
        "task.toml",
        &format!("{text}[collision]\nsrdf = \"one.srdf\"\n"),
    );
    run_ok(&["info", s(&task)]);
}

/// A pair that collides at the default pose (an arm folded onto a stop at 0) but is free in
/// most samples stays checked, said so, where the Setup Assistant would disable it; pairs
/// with the task's obstacles are left out unless asked for; each disabled pair carries its
/// evidence.
#[test]
fn the_collision_matrix_disables_a_pair_only_with_evidence() {
    let f = Fixture::new();
    f.write(
        "r.urdf",
        r#"<robot name="r">
  <link name="base"><collision><geometry><sphere radius="0.05"/></geometry></collision></link>
  <link name="arm"><collision><origin xyz="0.5 0 0"/><geometry><box size="1 0.05 0.05"/></geometry></collision></link>
  <link name="stop"><collision><origin xyz="0.7 0 0"/><geometry><sphere radius="0.05"/></geometry></collision></link>
  <joint name="j1" type="continuous"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/></joint>
  <joint name="j2" type="fixed"><parent link="base"/><child link="stop"/></joint>
</robot>"#,
    );
    let task = f.write(
        "task.toml",
        "safe_distance = 0.02\npoint_spacing = 0.02\n\
         [[robot]]\ndescription = \"r.urdf\"\n\
         [[obstacle]]\nname = \"crate\"\nshape = \"box\"\nsize = [0.2, 0.2, 0.2]\nxyz = [0, 0, 3]\n\
         [[axis]]\njoint = \"j1\"\nstep = 30\n",
    );
    let out = f.path("r.srdf");
    let said = run_ok(&[
        "collision-matrix",
        s(&task),
        "--samples",
        "2000",
        "--out",
        s(&out),
    ]);
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(
        said.contains("kept checked: arm and stop collide at the default pose but are free in 9"),
        "{said}"
    );
    assert!(!text.contains("link1=\"arm\" link2=\"stop\""), "{text}");
    assert!(text.contains("kept checked: arm and stop"), "{text}");
    assert!(!text.contains("crate"), "obstacles are left out: {text}");
    assert!(
        said.contains("left out: 3 pairs with the task's obstacles"),
        "{said}"
    );
    assert!(
        text.contains(
            "<!-- joined by a joint -->\n  <disable_collisions link1=\"base\" link2=\"arm\""
        ),
        "{text}"
    );
    run_ok(&[
        "collision-matrix",
        s(&task),
        "--samples",
        "2000",
        "--obstacles",
        "--out",
        s(&out),
    ]);
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(
        text.contains(
            "<!-- colliding in none of 2000 samples: in less than 0.150% of the joint space at 95% confidence -->\n  \
             <disable_collisions link1=\"arm\" link2=\"crate\" reason=\"Never\"/>"
        ),
        "{text}"
    );
}

#[test]
fn the_ur5_collision_matrix_agrees_with_its_moveit_config_on_adjacent_pairs() {
    let Some(robots) = shared_robots() else {
        return;
    };
    let f = Fixture::new();
    let task = f.write(
        "task.toml",
        &format!(
            "robot = \"{}\"\nsafe_distance = 0.01\npoint_spacing = 0.01\n\
             [[axis]]\njoint = \"shoulder_pan_joint\"\nstep = 30\n",
            s(&robots.join("ur_description/urdf/ur5.xacro"))
        ),
    );
    let out = f.path("ur5.srdf");
    run_ok(&[
        "collision-matrix",
        s(&task),
        "--out",
        s(&out),
        "--package-path",
        s(&robots),
    ]);
    let ours = std::fs::read_to_string(&out).unwrap();
    let theirs = std::fs::read_to_string(robots.join("ur5_moveit_config/config/ur5.srdf")).unwrap();
    let pairs = |text: &str, reason: &str| {
        let mut v: Vec<[String; 2]> = text
            .lines()
            .filter(|l| {
                l.contains("<disable_collisions") && l.contains(&format!("reason=\"{reason}\""))
            })
            .map(|l| {
                let attr = |k: &str| {
                    l.split(&format!("{k}=\""))
                        .nth(1)
                        .unwrap()
                        .split('"')
                        .next()
                        .unwrap()
                        .to_string()
                };
                let mut p = [attr("link1"), attr("link2")];
                p.sort();
                p
            })
            .collect();
        v.sort();
        v
    };
    assert_eq!(pairs(&ours, "Adjacent"), pairs(&theirs, "Adjacent"));
    for p in pairs(&ours, "Never") {
        assert!(
            pairs(&theirs, "Never").contains(&p),
            "{p:?} never collides here only"
        );
    }
}

#[test]
fn a_task_in_radians_equals_the_same_task_in_degrees() {
    let f = Fixture::new();
    let task = xacro_workspace(&f);
    let ws = f.path("ws");
    let text = std::fs::read_to_string(&task).unwrap();
    let rad = text.replace(
        AXES,
        "angles = \"rad\"\n[[axis]]\njoint = \"j1\"\nstart = -3.141592653589793\nstep = 0.17453292519943295\n\
         [[axis]]\njoint = \"j2\"\nstep = 0.17453292519943295\n",
    );
    let deg = text.replace(
        AXES,
        "[[axis]]\njoint = \"j1\"\nstart = -180\nstep = 10\n[[axis]]\njoint = \"j2\"\nstep = 10\n",
    );
    let (rt, dt) = (f.write("rad.toml", &rad), f.write("deg.toml", &deg));
    let info = run_ok(&["info", s(&rt), "--package-path", s(&ws)]);
    assert!(info.contains(" rad, 37 values"), "{info}");
    let (a, b) = (f.path("rad.npz"), f.path("deg.npz"));
    run_ok(&[
        "compute",
        s(&rt),
        "--out",
        s(&a),
        "--package-path",
        s(&ws),
        "--quiet",
    ]);
    run_ok(&[
        "compute",
        s(&dt),
        "--out",
        s(&b),
        "--package-path",
        s(&ws),
        "--quiet",
    ]);
    let (a, b) = (CSpace::read_npz(&a).unwrap(), CSpace::read_npz(&b).unwrap());
    assert_eq!(a.occupancy(), b.occupancy());
    assert_eq!(a.meta().axes[0].unit, cspace::scene::Unit::Radian);
    // A configuration in radians is checked against the limits in radians.
    let err = run_err(&["query", s(&rt), "--config", "4,0", "--package-path", s(&ws)]);
    assert!(
        err.contains("outside the joint's limits [-3.14159"),
        "{err}"
    );
}

#[test]
fn a_mimic_follower_in_joints_is_accepted_when_it_agrees_with_its_leader() {
    let f = Fixture::new();
    f.write(
        "r.urdf",
        r#"<robot name="r">
  <link name="base"/><link name="a"><collision><origin xyz="0.3 0 0"/><geometry><sphere radius="0.05"/></geometry></collision></link>
  <link name="finger1"><collision><origin xyz="0.2 0 0"/><geometry><sphere radius="0.02"/></geometry></collision></link>
  <link name="finger2"><collision><origin xyz="-0.2 0 0"/><geometry><sphere radius="0.02"/></geometry></collision></link>
  <joint name="j1" type="continuous"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/></joint>
  <joint name="f1" type="revolute"><parent link="base"/><child link="finger1"/><origin xyz="0 0 0.5"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="f2" type="revolute"><parent link="base"/><child link="finger2"/><origin xyz="0 0 0.5"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/><mimic joint="f1" multiplier="-1" offset="0"/></joint>
</robot>"#,
    );
    let task = |joints: &str| {
        f.write(
            "task.toml",
            &format!(
                "robot = \"r.urdf\"\nsafe_distance = 0.02\npoint_spacing = 0.02\n\
                 [[axis]]\njoint = \"j1\"\nstep = 30\n[joints]\n{joints}"
            ),
        )
    };
    run_ok(&["info", s(&task("f1 = 10\nf2 = -10\n"))]);
    let err = run_err(&["info", s(&task("f1 = 10\nf2 = 5\n"))]);
    assert!(
        err.contains("joints.f2")
            && err.contains("disagrees with its leader")
            && err.contains("gives -10"),
        "{err}"
    );
}

#[test]
fn plans_are_timed_at_the_descriptions_velocity_limits_unless_given() {
    let f = Fixture::new();
    let task = xacro_workspace(&f);
    let ws = f.path("ws");
    let npz = f.path("c.npz");
    run_ok(&[
        "compute",
        s(&task),
        "--out",
        s(&npz),
        "--package-path",
        s(&ws),
        "--quiet",
    ]);
    let plan = |extra: &[&str]| {
        let mut a = vec![
            "plan",
            s(&task),
            "--cspace",
            s(&npz),
            "--package-path",
            s(&ws),
            "--start=-90,0",
            "--goal=-60,0",
        ];
        a.extend_from_slice(extra);
        run_ok(&a)
    };
    // velocity="1" rad/s is 57.2958 deg/s: 30 degrees in about half a second.
    let out = plan(&[]);
    assert!(
        out.contains("the description's velocity limits (57.2958,57.2958)"),
        "{out}"
    );
    assert!(out.contains("0.524 s"), "{out}");
    let out = plan(&["--speed", "2"]);
    assert!(out.contains("15.000 s at --speed 2"), "{out}");
    // A MoveIt joint_limits.yaml overrides the velocity and adds accelerations, whose
    // names take the task's xacro arguments as MoveIt's substitution does.
    f.write(
        "joint_limits.yaml",
        "joint_limits:\n  j$(arg first):\n    has_velocity_limits: true\n    max_velocity: 0.5\n    \
         has_acceleration_limits: true\n    max_acceleration: 2\n  j2:\n    max_velocity: 0.5\n    \
         max_acceleration: 1\n",
    );
    let text = std::fs::read_to_string(&task).unwrap();
    let with_limits = text.replacen(
        "xacro_args = { ",
        "joint_limits = \"joint_limits.yaml\"\nxacro_args = { first = \"1\", ",
        1,
    );
    assert_ne!(with_limits, text);
    std::fs::write(&task, with_limits).unwrap();
    let profile = f.path("profile.csv");
    let out = plan(&["--profile", s(&profile)]);
    assert!(
        out.contains("the description's velocity limits (28.6479,28.6479)"),
        "{out}"
    );
    assert!(out.contains("per s and 114.5916,57.2958 per s^2"), "{out}");
    let out = plan(&["--profile", s(&profile), "--max-accel", "9"]);
    assert!(out.contains("per s and 9.0000,9.0000 per s^2"), "{out}");
    let text = std::fs::read_to_string(&task).unwrap();
    std::fs::write(&task, text.replace("first = \"1\", ", "")).unwrap();
    let err = run_err(&["info", s(&task), "--package-path", s(&ws)]);
    assert!(
        err.contains("joint_limits") && err.contains("needs the xacro argument `first`"),
        "{err}"
    );
}

/// A task on franka_description's Panda with its hand, in radians, followed by `rest`.
fn panda_task(f: &Fixture, robots: &std::path::Path, rest: &str) -> PathBuf {
    f.write(
        "panda.toml",
        &format!(
            "robot = \"{}\"\nxacro_args = {{ hand = \"true\" }}\nsafe_distance = 0.01\n\
             point_spacing = 0.01\nangles = \"rad\"\n{rest}",
            s(&robots.join("franka_description/robots/panda/panda.urdf.xacro"))
        ),
    )
}

#[test]
fn the_panda_loads_from_its_xacro_with_the_official_moveit_srdf_alone() {
    let Some(robots) = shared_robots() else {
        return;
    };
    let f = Fixture::new();
    let task = panda_task(
        &f,
        &robots,
        &format!(
            "[[axis]]\njoint = \"panda_joint2\"\nstep = 0.25\n\
             [[axis]]\njoint = \"panda_joint4\"\nstep = 0.25\n\
             [[axis]]\njoint = \"panda_joint6\"\nstep = 0.25\n\
             [collision]\nsrdf = \"{}\"\n",
            s(&robots.join("panda_moveit_config/config/panda.srdf.xacro"))
        ),
    );
    let info = run_ok(&["info", s(&task), "--package-path", s(&robots)]);
    assert!(info.contains("robot `panda`"), "{info}");
    assert!(
        info.contains("panda_hand_sc") && info.contains("panda_leftfinger"),
        "{info}"
    );
    // The capsule (`_sc`) pairs the SRDF re-enables are the only ones checked.
    assert!(info.contains("pairs checked (14)"), "{info}");
    let out = f.path("panda.npz");
    let (_, stderr) = run_ok_stderr(&[
        "compute",
        s(&task),
        "--out",
        s(&out),
        "--package-path",
        s(&robots),
        "--quiet",
    ]);
    assert!(!stderr.contains("every cell"), "{stderr}");
    let occupied = occupied_fraction(&out);
    assert!(
        occupied > 0.02 && occupied < 0.6,
        "Panda occupied {occupied}"
    );
}

#[test]
fn the_dual_panda_loads_from_its_xacro_and_its_collision_matrix_makes_it_plausible() {
    let Some(robots) = shared_robots() else {
        return;
    };
    let f = Fixture::new();
    let body = format!(
        "robot = \"{}\"\nsafe_distance = 0.02\npoint_spacing = 0.02\nangles = \"rad\"\n\
         [joints]\npanda_1_joint4 = -1.5\npanda_2_joint4 = -1.5\n\
         [[axis]]\njoint = \"panda_1_joint1\"\nstep = 0.4\n\
         [[axis]]\njoint = \"panda_1_joint2\"\nstep = 0.4\n\
         [[axis]]\njoint = \"panda_2_joint1\"\nstep = 0.4\n",
        s(&robots.join("franka_description/robots/dual_panda/dual_panda_example.urdf.xacro"))
    );
    let task = f.write("dual.toml", &body);
    let bare = f.path("bare.npz");
    let pkg = ["--package-path", s(&robots)];
    let (_, stderr) = run_ok_stderr(
        &[
            &["compute", s(&task), "--out", s(&bare), "--quiet"][..],
            &pkg,
        ]
        .concat(),
    );
    // Without an SRDF each arm's capsules touch its meshes: flagged, not silent.
    assert!(
        stderr.contains("panda_1_link1_sc") && stderr.contains("every cell"),
        "{stderr}"
    );
    let srdf = f.path("dual.srdf");
    run_ok(
        &[
            &[
                "collision-matrix",
                s(&task),
                "--samples",
                "2000",
                "--out",
                s(&srdf),
            ][..],
            &pkg,
        ]
        .concat(),
    );
    let task = f.write(
        "dual.toml",
        &format!("{body}[collision]\nsrdf = \"dual.srdf\"\n"),
    );
    let out = f.path("dual.npz");
    let (_, stderr) = run_ok_stderr(
        &[
            &["compute", s(&task), "--out", s(&out), "--quiet"][..],
            &pkg,
        ]
        .concat(),
    );
    assert!(!stderr.contains("every cell"), "{stderr}");
    let occupied = occupied_fraction(&out);
    assert!(
        occupied > 0.02 && occupied < 0.6,
        "dual Panda occupied {occupied}"
    );
}

/// The pairs an SRDF leaves unchecked: `<disable_collisions>`, and every pair of a link under
/// `<disable_default_collisions>` unless `<enable_collisions>` names it.
fn unchecked_pairs(srdf: &str, links: &[String]) -> std::collections::BTreeSet<[String; 2]> {
    let doc = roxmltree::Document::parse(srdf).unwrap();
    let pair = |a: &str, b: &str| {
        let mut p = [a.to_string(), b.to_string()];
        p.sort();
        p
    };
    fn elements<'d, 'i>(
        doc: &'d roxmltree::Document<'i>,
        tag: &'static str,
    ) -> impl Iterator<Item = roxmltree::Node<'d, 'i>> {
        doc.descendants().filter(move |n| n.has_tag_name(tag))
    }
    let attr_pairs = |tag: &'static str| -> std::collections::BTreeSet<[String; 2]> {
        elements(&doc, tag)
            .map(|n| pair(n.attribute("link1").unwrap(), n.attribute("link2").unwrap()))
            .collect()
    };
    let disabled = attr_pairs("disable_collisions");
    let enabled = attr_pairs("enable_collisions");
    let default_off: Vec<&str> = elements(&doc, "disable_default_collisions")
        .map(|n| n.attribute("link").unwrap())
        .collect();
    let mut out = std::collections::BTreeSet::new();
    for (i, a) in links.iter().enumerate() {
        for b in &links[i + 1..] {
            let p = pair(a, b);
            let off = disabled.contains(&p)
                || ((default_off.contains(&a.as_str()) || default_off.contains(&b.as_str()))
                    && !enabled.contains(&p));
            if off {
                out.insert(p);
            }
        }
    }
    out
}

#[test]
fn the_panda_collision_matrix_agrees_with_panda_moveit_config_on_the_capsule_pairs() {
    let Some(robots) = shared_robots() else {
        return;
    };
    let f = Fixture::new();
    let task = panda_task(
        &f,
        &robots,
        "[joints]\npanda_joint4 = -1.5\n[[axis]]\njoint = \"panda_joint2\"\nstep = 0.5\n",
    );
    let out = f.path("panda.srdf");
    let pkg = ["--package-path", s(&robots)];
    run_ok(&[&["collision-matrix", s(&task), "--out", s(&out)][..], &pkg].concat());
    let theirs = run_ok(
        &[
            &[
                "xacro",
                s(&robots.join("panda_moveit_config/config/panda.srdf.xacro")),
            ][..],
            &["--xacro-arg", "hand=true"],
            &pkg,
        ]
        .concat(),
    );
    let links: Vec<String> = (0..8)
        .map(|i| format!("panda_link{i}"))
        .chain([
            "panda_hand".into(),
            "panda_leftfinger".into(),
            "panda_rightfinger".into(),
        ])
        .flat_map(|l| {
            let sc = format!("{l}_sc");
            if l.contains("finger") {
                vec![l]
            } else {
                vec![l, sc]
            }
        })
        .filter(|l| l != "panda_link8_sc" && l != "panda_link8")
        .collect();
    let ours = unchecked_pairs(&std::fs::read_to_string(&out).unwrap(), &links);
    let theirs = unchecked_pairs(&theirs, &links);
    let capsules = |set: &std::collections::BTreeSet<[String; 2]>| -> Vec<[String; 2]> {
        set.iter()
            .filter(|p| p[0].ends_with("_sc") && p[1].ends_with("_sc"))
            .cloned()
            .collect()
    };
    // Where both decide by geometry, the capsule pairs, they agree pair for pair, except the
    // pairs the Setup Assistant disables for colliding at the default pose that are free in
    // a sizeable share of the samples: those stay checked, each said so in the file.
    let text = std::fs::read_to_string(&out).unwrap();
    let kept: Vec<[String; 2]> = capsules(&theirs)
        .into_iter()
        .filter(|p| !capsules(&ours).contains(p))
        .collect();
    for [a, b] in &kept {
        assert!(
            text.contains(&format!(
                "kept checked: {a} and {b} collide at the default pose"
            )) || text.contains(&format!(
                "kept checked: {b} and {a} collide at the default pose"
            )),
            "{a}--{b} is checked without a word: {text}"
        );
    }
    assert!(kept.len() <= 4, "{kept:?}");
    assert!(capsules(&ours).len() >= 18, "{:?}", capsules(&ours));
    // panda_moveit_config also leaves every mesh pair to the capsules, by design; sampling
    // keeps some of those checked, and never disables a pair that config checks.
    assert!(
        ours.is_subset(&theirs),
        "{:?}",
        ours.difference(&theirs).collect::<Vec<_>>()
    );
}

#[test]
fn xacro_messages_go_to_stderr_and_the_document_to_stdout() {
    let f = Fixture::new();
    let file = f.write(
        "w.xacro",
        "<robot name=\"r\" xmlns:xacro=\"http://www.ros.org/wiki/xacro\">\
         ${xacro.warning('no inertia for', 'link1')}<link name=\"a\"/>\
         <xacro:include filename=\"none*.xacro\"/></robot>\n",
    );
    let (stdout, stderr) = run_ok_stderr(&["xacro", s(&file)]);
    assert!(
        stdout.contains("<link name=\"a\"/>") && !stdout.contains("warning"),
        "{stdout}"
    );
    assert!(
        stderr.contains("warning: xacro.warning: no inertia for link1"),
        "{stderr}"
    );
    assert!(
        stderr.contains("none*.xacro\" matched no files"),
        "{stderr}"
    );
}
