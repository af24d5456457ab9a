//! Every bad input gives a clear error naming the file and field, a non-zero exit and no
//! panic.

use crate::fixture::{run_err, run_ok, s, Fixture, BALL_URDF};

const GOOD: &str = "robot = \"ball.urdf\"\nsafe_distance = 0.02\npoint_spacing = 0.01\n\
    [[axis]]\njoint = \"x\"\nstart = -0.2\nend = 0.4\nstep = 0.05\n";

/// Writes the ball scene with `GOOD` edited by `edit`, runs `info`, returns the error.
fn error_for(edit: impl Fn(&str) -> String) -> String {
    let f = Fixture::new();
    f.write("ball.urdf", BALL_URDF);
    let task = f.write("task.toml", &edit(GOOD));
    let err = run_err(&["info", s(&task)]);
    assert!(
        err.contains("task.toml") || err.contains("ball.urdf"),
        "{err}"
    );
    err
}

fn expect(err: &str, parts: &[&str]) {
    for p in parts {
        assert!(err.contains(p), "expected `{p}` in: {err}");
    }
}

#[test]
fn the_good_task_loads() {
    let f = Fixture::new();
    f.write("ball.urdf", BALL_URDF);
    let task = f.write("task.toml", GOOD);
    let out = run_ok(&["info", s(&task)]);
    assert!(out.contains("ball") && out.contains("13 values"), "{out}");
}

#[test]
fn unknown_joint() {
    let err = error_for(|t| t.replace("joint = \"x\"", "joint = \"nope\""));
    expect(
        &err,
        &[
            "axis[0].joint",
            "no joint named `nope`",
            "movable joints: x, y",
        ],
    );
}

#[test]
fn fixed_joint_as_axis() {
    let err = error_for(|t| t.replace("joint = \"x\"", "joint = \"mount\""));
    expect(&err, &["axis[0].joint", "is fixed"]);
}

#[test]
fn zero_and_negative_steps() {
    for step in ["0", "-0.05"] {
        let err = error_for(|t| t.replace("step = 0.05", &format!("step = {step}")));
        expect(&err, &["axis[0].step", "must be positive"]);
    }
}

#[test]
fn end_below_start() {
    let err = error_for(|t| t.replace("end = 0.4", "end = -0.3"));
    expect(&err, &["axis[0].end", "below start"]);
}

#[test]
fn outside_the_urdf_limits() {
    let err = error_for(|t| t.replace("end = 0.4", "end = 1.5"));
    expect(&err, &["axis[0].end", "outside the limits [-1, 1]", "`x`"]);
    let err = error_for(|t| format!("{t}[joints]\ny = 2\n"));
    expect(&err, &["joints.y", "outside the limits"]);
}

#[test]
fn not_a_number() {
    let err = error_for(|t| t.replace("start = -0.2", "start = nan"));
    expect(&err, &["axis[0].start", "NaN is not a finite number"]);
    let err = error_for(|t| t.replace("safe_distance = 0.02", "safe_distance = nan"));
    expect(&err, &["safe_distance", "not a positive length"]);
}

#[test]
fn unknown_names_in_joints_and_collision() {
    let err = error_for(|t| format!("{t}[joints]\nelbow = 3\n"));
    expect(&err, &["joints.elbow", "no joint named `elbow`"]);
    let err = error_for(|t| format!("{t}[collision]\ndisable = [[\"ball\", \"table\"]]\n"));
    expect(&err, &["collision.disable[0]", "no link named `table`"]);
    let err = error_for(|t| format!("{t}[joints]\nx = 0.1\n"));
    expect(&err, &["joints.x", "is a C-space axis"]);
}

#[test]
fn syntax_errors_and_unknown_fields_give_the_line() {
    let err = error_for(|t| t.replace("step = 0.05", "step = = 0.05"));
    expect(&err, &["task.toml", "line 8"]);
    let err = error_for(|t| t.replace("step = 0.05", "stride = 0.05"));
    expect(&err, &["unknown field `stride`"]);
    let err = error_for(|t| t.replace("safe_distance = 0.02\n", ""));
    expect(&err, &["missing field `safe_distance`"]);
}

#[test]
fn missing_files() {
    let err = error_for(|t| t.replace("ball.urdf", "gone.urdf"));
    expect(&err, &["field `robot`", "gone.urdf"]);
    let err = error_for(|t| format!("{t}[collision]\nsrdf = \"gone.srdf\"\n"));
    expect(&err, &["collision.srdf", "gone.srdf"]);

    let f = Fixture::new();
    f.write(
        "m.urdf",
        r#"<robot name="m"><link name="a"/><link name="b"><collision><geometry>
           <mesh filename="meshes/gone.stl"/></geometry></collision></link>
           <joint name="j" type="continuous"><parent link="a"/><child link="b"/></joint></robot>"#,
    );
    let task = f.write(
        "task.toml",
        "robot = \"m.urdf\"\nsafe_distance = 0.02\npoint_spacing = 0.01\n\
         [[axis]]\njoint = \"j\"\nstart = 0\nend = 90\nstep = 10\n",
    );
    let err = run_err(&["info", s(&task)]);
    expect(&err, &["meshes/gone.stl", "No such file"]);
    let err = run_err(&["info", s(&f.path("nothing.toml"))]);
    expect(&err, &["nothing.toml", "No such file"]);
}

#[test]
fn unsafe_spacing_is_refused_with_the_reason_unless_allowed() {
    let err = error_for(|t| t.replace("safe_distance = 0.02", "safe_distance = 0.008"));
    expect(
        &err,
        &[
            "safe_distance",
            "sqrt(3)/2 * point_spacing = 0.008660",
            "allow_unsafe_spacing",
        ],
    );
    let f = Fixture::new();
    f.write("ball.urdf", BALL_URDF);
    let task = f.write(
        "task.toml",
        &format!(
            "allow_unsafe_spacing = true\n{}",
            GOOD.replace("safe_distance = 0.02", "safe_distance = 0.008")
        ),
    );
    run_ok(&["info", s(&task)]);
}

#[test]
fn bad_urdf() {
    let f = Fixture::new();
    f.write("bad.urdf", "<robot name=\"r\"><link name=\"a\"></robot>");
    let task = f.write("task.toml", &GOOD.replace("ball.urdf", "bad.urdf"));
    let err = run_err(&["info", s(&task)]);
    expect(&err, &["bad.urdf"]);
    f.write(
        "two_roots.urdf",
        "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/></robot>",
    );
    let task = f.write("task.toml", &GOOD.replace("ball.urdf", "two_roots.urdf"));
    expect(&run_err(&["info", s(&task)]), &["exactly one root link"]);
}

#[test]
fn bad_configurations_for_query() {
    let f = Fixture::new();
    let task = f.ball_and_box("");
    let err = run_err(&["query", s(&task), "--config", "0.1"]);
    expect(
        &err,
        &["--config", "1 values given, the task has 2 axes (x, y)"],
    );
    let err = run_err(&["query", s(&task), "--config", "0.1,5"]);
    expect(&err, &["y: 5 is outside the joint's limits [-1, 1]"]);
    let err = run_err(&["query", s(&task), "--config", "0.1,abc"]);
    expect(&err, &["`abc` is not a number"]);
    let csv = f.write("c.csv", "x,y\n0,0\n0,1,2\n");
    let err = run_err(&["query", s(&task), "--configs", s(&csv)]);
    expect(&err, &["c.csv line 3", "3 values, expected 2"]);
    let err = run_err(&["compute", s(&task), "--out", "x.npz", "--step", "1,2,3"]);
    expect(&err, &["--step", "give one step or 2"]);
}

#[test]
fn volume_sampling_of_an_open_mesh() {
    let f = Fixture::new();
    let open = "solid open\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n\
                vertex 0 1 0\nendloop\nendfacet\nendsolid open\n";
    f.write("tri.stl", open);
    f.write(
        "m.urdf",
        r#"<robot name="m"><link name="a"/><link name="b"><collision><geometry>
           <mesh filename="tri.stl"/></geometry></collision></link>
           <joint name="j" type="continuous"><parent link="a"/><child link="b"/></joint></robot>"#,
    );
    let task = f.write(
        "task.toml",
        "robot = \"m.urdf\"\nsafe_distance = 0.2\npoint_spacing = 0.1\nsampling = \"volume\"\n\
         [[axis]]\njoint = \"j\"\nstart = 0\nend = 90\nstep = 10\n",
    );
    expect(
        &run_err(&["info", s(&task)]),
        &["tri.stl", "link `b`", "closed mesh"],
    );
}

#[test]
fn engine_options_that_do_not_go_together() {
    let f = Fixture::new();
    let task = f.ball_and_box("");
    let out = s(&f.path("c.npz")).to_string();
    let err = run_err(&["compute", s(&task), "--out", &out, "--paper-literal"]);
    expect(&err, &["--paper-literal needs --engine reference"]);
    let err = run_err(&[
        "compute",
        s(&task),
        "--out",
        &out,
        "--engine",
        "reference",
        "--reuse",
        "x.npz",
    ]);
    expect(&err, &["--reuse needs the fast engine"]);
    let err = run_err(&["compute", s(&task), "--out", &out, "--threads", "0"]);
    expect(&err, &["--threads 0: give 1 to 1024"]);
}
