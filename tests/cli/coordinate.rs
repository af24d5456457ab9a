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
