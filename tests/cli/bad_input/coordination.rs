//! Bad inputs: coordination tasks (`cspace coordinate`): paths and the task's path axes.

use super::*;

/// The coordination example (three arms) written into the fixture, then `edit` applied to
/// the file `name` in it; the command's arguments.
fn coordination(f: &Fixture, name: &str, edit: impl FnOnce(String) -> String) -> Vec<String> {
    let dir = f.path("cell");
    cspace::scene::example::write_coordination(&dir, 3).unwrap();
    let file = dir.join(name);
    let text = std::fs::read_to_string(&file).unwrap();
    std::fs::write(&file, edit(text)).unwrap();
    args(&["coordinate", s(&dir.join("task.toml"))])
}

/// The coordination task `t` with robot c's path replaced by its shoulder joint as an axis
/// (`keys` its start and end), its elbow held.
fn with_turret(t: String, keys: &str) -> String {
    t.replace(
        "[[axis]]\npath = \"c.csv\"\n",
        &format!("[[axis]]\njoint = \"c_shoulder\"\n{keys}"),
    )
    .replace("[coordination]", "[joints]\nc_elbow = 20\n\n[coordination]")
}

/// Bad inputs: coordination tasks and their paths. Long because it is a table.
pub(super) fn coordination_cases() -> Vec<Case> {
    vec![
        case(
            "coordination path leaves its joint limits",
            |f| coordination(f, "a.csv", |t| t.replace("-60.0,110.0", "-60.0,170.0")),
            &["a.csv waypoint 1", "a_elbow", "outside the joint's limits"],
        ),
        case(
            "coordination path columns are not the robot's joints",
            |f| coordination(f, "a.csv", |t| t.replace("a_elbow", "a_wrist")),
            &["a_wrist"],
        ),
        case(
            "coordination path with a single waypoint",
            |f| {
                coordination(f, "b.csv", |t| {
                    t.lines().take(2).collect::<Vec<_>>().join("\n")
                })
            },
            &["b.csv", "1 waypoint: a path needs two or more"],
        ),
        case(
            "coordination path whose time stamps go back",
            |f| {
                coordination(f, "c.csv", |_| {
                    "time,c_shoulder,c_elbow\n0,-60,110\n2,-15,20\n1,15,-20\n".into()
                })
            },
            &["c.csv row 3", "the time goes back from 2 to 1"],
        ),
        case(
            "coordination path with a value that is not a number",
            |f| coordination(f, "a.csv", |t| t.replace("-15.0", "x")),
            &["a.csv", "`x`"],
        ),
        case(
            "coordination joint driven by two paths",
            |f| coordination(f, "b.csv", |t| t.replace("b_shoulder", "a_shoulder")),
            &["b.csv", "joint `a_shoulder` is driven by", "a.csv"],
        ),
        case(
            "coordination path file missing",
            |f| {
                coordination(f, "task.toml", |t| {
                    t.replace("\"c.csv\"", "\"nowhere.csv\"")
                })
            },
            &["nowhere.csv"],
        ),
        case(
            "coordination joint axis beside paths with a step",
            |f| {
                coordination(f, "task.toml", |t| {
                    with_turret(t, "start = -60\nend = 60\nstep = 2\n")
                })
            },
            &["axis[3].step", "it takes no step"],
        ),
        case(
            "coordination joint axis beside paths that does not move",
            |f| coordination(f, "task.toml", |t| with_turret(t, "start = 10\nend = 10\n")),
            &["axis[3].end", "10 is the start too", "[joints]"],
        ),
        case(
            "coordination joint axis beside paths without an end",
            |f| coordination(f, "task.toml", |t| with_turret(t, "start = 10\n")),
            &["axis[3].end", "give where the joint ends"],
        ),
        case(
            "coordination joint axis beside paths beyond its limits",
            |f| {
                coordination(f, "task.toml", |t| {
                    with_turret(t, "start = -60\nend = 600\n")
                })
            },
            &[
                "axis[3].end",
                "c_shoulder: 600",
                "outside the joint's limits",
            ],
        ),
        case(
            "coordination joint axis beside paths also on a path",
            |f| {
                coordination(f, "task.toml", |t| {
                    t.replace(
                        "[[axis]]\npath = \"a.csv\"\n",
                        "[[axis]]\njoint = \"b_shoulder\"\nstart = 0\nend = 10\n",
                    )
                })
            },
            &["joint `b_shoulder` is driven by", "too"],
        ),
        case(
            "coordination two robots of one name",
            |f| {
                let a = coordination(f, "task.toml", |t| {
                    t.replace("\"b.csv\"", "\"other/a.csv\"")
                });
                std::fs::create_dir_all(f.path("cell/other")).unwrap();
                std::fs::copy(f.path("cell/b.csv"), f.path("cell/other/a.csv")).unwrap();
                a
            },
            &["axis[2]", "names robot `a` as axis[1] does"],
        ),
        case(
            "coordination with one robot",
            |f| {
                coordination(f, "task.toml", |t| {
                    t.replace("[[axis]]\npath = \"b.csv\"\n", "")
                        .replace("[[axis]]\npath = \"c.csv\"\n", "")
                })
            },
            &["axis", "1 path: coordination needs two robots or more"],
        ),
        case(
            "coordination slot of no time",
            |f| coordination(f, "task.toml", |t| t.replace("dt = 0.05", "dt = 0")),
            &[
                "coordination.dt",
                "give seconds, more than 0 and at most 10",
            ],
        ),
        case(
            "coordination slot not a number",
            |f| coordination(f, "task.toml", |t| t.replace("dt = 0.05", "dt = \"fast\"")),
            &["coordination.dt", "give seconds"],
        ),
        case(
            "coordination rests every negative time",
            |f| {
                coordination(f, "task.toml", |t| {
                    t.replace("dt = 0.05", "dt = 0.05\nrest_every = -1")
                })
            },
            &["coordination.rest_every", "give seconds"],
        ),
        case(
            "coordination slots too many",
            |f| coordination(f, "task.toml", |t| t.replace("dt = 0.05", "dt = 0.0001")),
            &["a.csv", "slots", "give a longer [coordination] dt"],
        ),
        case(
            "coordination unknown key",
            |f| {
                coordination(f, "task.toml", |t| {
                    t.replace("dt = 0.05", "dt = 0.05\nspeed = 2")
                })
            },
            &["coordination.speed", "unknown key"],
        ),
        case(
            "coordination joint trajectory whose time stamps go back",
            |f| {
                let mut a = coordination(f, "task.toml", |t| t.replace("\"a.csv\"", "\"a.yaml\""));
                std::fs::write(
                    f.path("cell/a.yaml"),
                    crate::coordinate::a_trajectory_yaml(["0", "2", "1", "3"]),
                )
                .unwrap();
                a.truncate(2);
                a
            },
            &["a.yaml point 3", "time_from_start goes back from 2 to 1 s"],
        ),
        case(
            "coordination joint trajectory with positions for other joints",
            |f| {
                let a = coordination(f, "task.toml", |t| t.replace("\"a.csv\"", "\"a.yaml\""));
                let yaml = crate::coordinate::a_trajectory_yaml(["0", "1", "2", "3"]).replacen(
                    "  - -1.0471975511965976\n",
                    "",
                    1,
                );
                std::fs::write(f.path("cell/a.yaml"), yaml).unwrap();
                a
            },
            &["a.yaml point 1", "1 positions for 2 joints"],
        ),
        case(
            "coordination joint trajectory with a time that is not a number",
            |f| {
                let a = coordination(f, "task.toml", |t| t.replace("\"a.csv\"", "\"a.yaml\""));
                let yaml = crate::coordinate::a_trajectory_yaml(["0", "1", "2", ".nan"]);
                std::fs::write(f.path("cell/a.yaml"), yaml).unwrap();
                a
            },
            &[
                "a.yaml point 4",
                "time_from_start NaN: give a time from 0 on",
            ],
        ),
        case(
            "coordination with more robots than it takes",
            |f| {
                coordination(f, "task.toml", |t| {
                    t + &"\n[[axis]]\npath = \"a.csv\"\n".repeat(10)
                })
            },
            &["axis", "13 paths: coordination takes 12 robots at most"],
        ),
        case(
            "coordination factors too large",
            |f| {
                // Twelve arms of some 3,600 slots each: 66 factors of 13 million cells.
                let dir = f.path("cell");
                cspace::scene::example::write_coordination(&dir, 12).unwrap();
                let task = dir.join("task.toml");
                let text = std::fs::read_to_string(&task)
                    .unwrap()
                    .replace("dt = 0.05", "dt = 0.001");
                std::fs::write(&task, text).unwrap();
                args(&["coordinate", s(&task)])
            },
            &[
                "the coordination space",
                "cells of robot-pair factors",
                "give a longer [coordination] dt",
            ],
        ),
        case(
            "coordination yaml that is not a joint trajectory",
            |f| {
                let a = coordination(f, "task.toml", |t| t.replace("\"a.csv\"", "\"a.yaml\""));
                std::fs::write(f.path("cell/a.yaml"), "joint_limits:\n  a: {}\n").unwrap();
                a
            },
            &["a.yaml", "no `joint_names:`: not a JointTrajectory"],
        ),
        case(
            "coordination dense grid too large",
            |f| {
                let dir = f.path("cell");
                cspace::scene::example::write_coordination(&dir, 4).unwrap();
                args(&["coordinate", s(&dir.join("task.toml")), "--dense"])
            },
            &["--dense", "more than 10^7 cells"],
        ),
        case(
            "coordination plan file over an input",
            |f| {
                let mut a = coordination(f, "task.toml", |t| {
                    t.replace("\"a.csv\"", "\"interlocks.csv\"")
                });
                std::fs::copy(f.path("cell/a.csv"), f.path("cell/interlocks.csv")).unwrap();
                a.extend(args(&["--out", s(&f.path("cell"))]));
                a
            },
            &["--out", "interlocks.csv", "is an input"],
        ),
        case(
            "coordination output directory is a file",
            |f| {
                let mut a = coordination(f, "a.csv", |t| t);
                a.extend(args(&["--out", s(&f.path("cell/a.csv"))]));
                a
            },
            &["--out", "is a file: give a directory"],
        ),
        case(
            "render coordination of a plan whose obstacle moved since",
            |f| {
                let a = rendered_plan(f, &["--out", "t.png"]);
                let task = f.path("cell/task.toml");
                let text = std::fs::read_to_string(&task).unwrap();
                let moved = text.replace("xyz = [0, 0, -0.02]", "xyz = [0, 0, -0.03]");
                assert_ne!(moved, text, "the example has a table to move");
                std::fs::write(&task, moved).unwrap();
                a
            },
            &[
                "coordination.npz",
                "written for other inputs",
                "coordinate it again",
            ],
        ),
        case(
            "render coordination of a damaged plan",
            |f| {
                let a = rendered_plan(f, &["--out", "t.png"]);
                let npz = f.path("plan/coordination.npz");
                let bytes = std::fs::read(&npz).unwrap();
                std::fs::write(&npz, &bytes[..bytes.len() / 2]).unwrap();
                a
            },
            &["coordination.npz", "not a coordination plan"],
        ),
        case(
            "render coordination without a plan",
            |f| {
                let a = rendered_plan(f, &["--out", "t.png"]);
                std::fs::remove_file(f.path("plan/coordination.npz")).unwrap();
                a
            },
            &["coordination.npz", "No such file"],
        ),
        case(
            "render coordination of a robot not in the task",
            |f| rendered_plan(f, &["--pair", "a,z", "--out", "d.png"]),
            &["--pair a,z", "no robot \"z\"", "a, b, c"],
        ),
        case(
            "render coordination of one robot",
            |f| rendered_plan(f, &["--pair", "b,b", "--out", "d.png"]),
            &["--pair b,b", "two different robots"],
        ),
        case(
            "render coordination over its plan",
            |f| {
                let out = s(&f.path("plan/coordination.npz")).to_string();
                rendered_plan(f, &["--out", &out])
            },
            &["--out", "is an input"],
        ),
    ]
}

/// The coordination example coordinated into `plan/` (by the library, as `cspace coordinate
/// --out` does); `cspace render coordination` of it with `more` arguments, outputs relative
/// to the fixture.
fn rendered_plan(f: &Fixture, more: &[&str]) -> Vec<String> {
    let dir = f.path("cell");
    cspace::scene::example::write_coordination(&dir, 3).unwrap();
    let task = dir.join("task.toml");
    let c = cspace::coordinate::Coordination::load(&task, &Default::default()).unwrap();
    let report = cspace::coordinate::coordinate(&c).unwrap();
    let cspace::coordinate::ScheduleOutcome::Found(schedule) = &report.outcome else {
        panic!("the example has a schedule");
    };
    cspace::coordinate::write_plan(&c, &report, schedule, &f.path("plan")).unwrap();
    let mut a = args(&[
        "render",
        "coordination",
        s(&task),
        "--plan",
        s(&f.path("plan")),
    ]);
    for m in more {
        a.push(if m.ends_with(".png") && !m.contains('/') {
            s(&f.path(m)).to_string()
        } else {
            m.to_string()
        });
    }
    a
}
