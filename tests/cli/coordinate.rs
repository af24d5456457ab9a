//! `cspace coordinate` as a user runs it: the built-in example end to end, its schedule
//! replayed by `cspace verify`, and a coordination that cannot be.

use crate::fixture::{cspace, run_ok, s, Fixture};

#[test]
fn the_example_s_schedule_is_written_and_verify_replays_it_safe() {
    let f = Fixture::new();
    let dir = f.path("cell");
    run_ok(&["example", "coordination", "--out", s(&dir)]);
    let task = dir.join("task.toml");
    let out = f.path("plan");
    let said = run_ok(&["coordinate", s(&task), "--out", s(&out)]);
    assert!(
        said.contains("makespan") && said.contains("collides"),
        "{said}"
    );
    assert!(said.contains("until") && said.contains(": safe"), "{said}");
    for name in [
        "schedule.csv",
        "interlocks.csv",
        "coordination.npz",
        "a.trajectory.csv",
        "c.trajectory.yaml",
    ] {
        assert!(out.join(name).is_file(), "{name}");
    }
    let yaml = std::fs::read_to_string(out.join("b.trajectory.yaml")).unwrap();
    assert!(
        yaml.starts_with("joint_names: ['b_shoulder', 'b_elbow']\npoints:\n- positions: ["),
        "{yaml}"
    );
    let verified = run_ok(&["verify", s(&task), s(&out.join("schedule.csv"))]);
    assert!(
        verified.contains("safe: the clearance stays above"),
        "{verified}"
    );
    // The pictures drawn again from the plan, as `cspace coordinate` drew them.
    let render = |pair: &[&str], picture: &std::path::Path| {
        let mut a = vec!["render", "coordination", s(&task), "--plan", s(&out)];
        a.extend_from_slice(pair);
        a.extend(["--out", s(picture)]);
        run_ok(&a);
        std::fs::read(picture).unwrap()
    };
    assert_eq!(
        render(&[], &f.path("timeline.png")),
        std::fs::read(out.join("timeline.png")).unwrap()
    );
    assert_eq!(
        render(&["--pair", "c,a"], &f.path("diagram.png")),
        std::fs::read(out.join("diagram-a--c.png")).unwrap()
    );
    let svg = render(&["--pair", "a,b"], &f.path("diagram.svg"));
    assert!(String::from_utf8_lossy(&svg).contains("<svg"));
    // The same inputs, the same bytes.
    let again = f.path("again");
    run_ok(&["coordinate", s(&task), "--out", s(&again)]);
    for name in ["schedule.csv", "interlocks.csv", "a.trajectory.yaml"] {
        assert_eq!(
            std::fs::read(out.join(name)).unwrap(),
            std::fs::read(again.join(name)).unwrap(),
            "{name}"
        );
    }
}

#[test]
fn robots_whose_paths_end_in_each_other_s_way_are_reported_infeasible() {
    let f = Fixture::new();
    let dir = f.path("cell");
    run_ok(&["example", "coordination", "--arms", "2", "--out", s(&dir)]);
    for name in ["a", "b"] {
        std::fs::write(
            dir.join(format!("{name}.csv")),
            format!("{name}_shoulder,{name}_elbow\n-60,110\n0,0\n"),
        )
        .unwrap();
    }
    let out = cspace()
        .args(["coordinate", s(&dir.join("task.toml"))])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("infeasible") && stderr.contains("blocked by b at")
            || stderr.contains("blocked by a at"),
        "{stderr}"
    );
}

/// The example's path of arm `a` as a ROS JointTrajectory (radians), as `ros2 topic echo`
/// prints one.
pub fn a_trajectory_yaml(times: [&str; 4]) -> String {
    let rad = |d: f64| d.to_radians();
    let mut yaml = String::from("header:\n  stamp:\n    sec: 0\n    nanosec: 0\n  frame_id: ''\njoint_names:\n- a_shoulder\n- a_elbow\npoints:\n");
    for ((s, e), t) in [(-60.0, 110.0), (-15.0, 20.0), (15.0, -20.0), (60.0, -110.0)]
        .into_iter()
        .zip(times)
    {
        yaml += &format!(
            "- positions:\n  - {:?}\n  - {:?}\n  velocities: []\n  accelerations: []\n  effort: []\n  time_from_start:\n    sec: {t}\n    nanosec: 0\n",
            rad(s),
            rad(e)
        );
    }
    yaml + "---\n"
}

#[test]
fn a_path_given_as_a_ros_joint_trajectory_is_the_same_path() {
    let f = Fixture::new();
    let dir = f.path("cell");
    run_ok(&["example", "coordination", "--out", s(&dir)]);
    let task = dir.join("task.toml");
    let by_csv = run_ok(&["coordinate", s(&task)]);
    std::fs::write(dir.join("a.yaml"), a_trajectory_yaml(["0", "1", "2", "3"])).unwrap();
    let text = std::fs::read_to_string(&task)
        .unwrap()
        .replace("\"a.csv\"", "\"a.yaml\"");
    std::fs::write(&task, text).unwrap();
    let by_yaml = run_ok(&["coordinate", s(&task)]);
    assert!(by_yaml.starts_with("a: "), "{by_yaml}");
    // The same schedule: its makespan and every wait.
    let schedule = |t: &str| {
        t.lines()
            .filter(|l| l.starts_with("schedule:") || l.contains(" waits at "))
            .map(|l| l.split(", found in").next().unwrap().to_string())
            .collect::<Vec<_>>()
    };
    assert!(schedule(&by_csv).len() > 2, "{by_csv}");
    assert_eq!(schedule(&by_csv), schedule(&by_yaml));
}
