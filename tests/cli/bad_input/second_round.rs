//! Bad inputs, second round: stores, checkpoints, profiles, xacro and XML bounds, SRDF, the
//! collision matrix and composed scenes, as a hostile or careless user gives them. Each
//! store case computes a small store of the ball-and-box task first, then alters it.

use super::*;
use crate::fixture::run_ok;

/// The ball-and-box task computed into `s.zarr` in chunks of 8 x 8 cells (56 chunks); the
/// chunk [6, 3] (unit `or-45`) holds occupied cells, at x = 0.3, y = 0.
fn ball_store(f: &Fixture) -> (String, String) {
    let task = f.ball_and_box("");
    let store = f.path("s.zarr");
    run_ok(&[
        "compute",
        s(&task),
        "--out",
        s(&store),
        "--chunks",
        "8,8",
        "--quiet",
    ]);
    (s(&task).to_string(), s(&store).to_string())
}

/// A configuration in chunk [6, 3], occupied.
const IN_CHUNK: &str = "0.3,0";

/// Re-encodes chunk `indices` of `array` rolled by one cell: as many occupied cells, others.
fn roll(store: &str, array: &str, indices: &[u64]) {
    let storage = std::sync::Arc::new(zarrs::filesystem::FilesystemStore::new(store).unwrap());
    let array = zarrs::array::Array::open(storage, array).unwrap();
    let mut cells: Vec<u8> = array.retrieve_chunk(indices).unwrap();
    let before = cells.clone();
    cells.rotate_right(1);
    assert_ne!(cells, before, "the roll moves cells");
    array.store_chunk(indices, cells).unwrap();
}

fn marker(store: &str, unit: &str) -> PathBuf {
    PathBuf::from(store)
        .join(".cspace/done")
        .join(format!("{unit}.json"))
}

/// Edits the JSON file at `path` with `edit`.
fn edit_json(path: &Path, edit: impl FnOnce(&mut serde_json::Value)) {
    let mut doc: serde_json::Value = serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap();
    edit(&mut doc);
    std::fs::write(path, serde_json::to_vec(&doc).unwrap()).unwrap();
}

use std::path::Path;

fn query(store: &str) -> Vec<String> {
    args(&["query", store, "--config", IN_CHUNK])
}

/// Bad inputs: Zarr stores altered after they were written. Long because it is a table,
/// one entry per case.
pub(super) fn stores_cases() -> Vec<Case> {
    vec![
        case(
            "store chunk re-encoded with its count kept, queried",
            |f| {
                let (_, store) = ball_store(f);
                roll(&store, "/occupancy", &[6, 3]);
                query(&store)
            },
            &[
                "s.zarr",
                "chunk [6, 3] of /occupancy",
                "content hash differs",
            ],
        ),
        case(
            "store chunk re-encoded, exported",
            |f| {
                let (_, store) = ball_store(f);
                roll(&store, "/occupancy", &[6, 3]);
                args(&["export", &store, "--npy", &p(f, "o.npy")])
            },
            &["content hash differs"],
        ),
        case(
            "store chunk re-encoded, planned on",
            |f| {
                let (task, store) = ball_store(f);
                roll(&store, "/occupancy", &[6, 3]);
                args(&[
                    "plan", &task, "--cspace", &store, "--start", IN_CHUNK, "--goal", "0.4,0.25",
                ])
            },
            &["content hash differs"],
        ),
        case(
            "store chunk re-encoded, compared",
            |f| {
                let (task, store) = ball_store(f);
                let npz = p(f, "b.npz");
                run_ok(&["compute", &task, "--out", &npz, "--quiet"]);
                roll(&store, "/occupancy", &[6, 3]);
                args(&["compare", &npz, &store])
            },
            &["content hash differs"],
        ),
        case(
            "store chunk re-encoded, rendered",
            |f| {
                let (_, store) = ball_store(f);
                roll(&store, "/occupancy", &[6, 3]);
                args(&[
                    "render",
                    "slice",
                    &store,
                    "--axes",
                    "1,2",
                    "--out",
                    &p(f, "s.png"),
                ])
            },
            &["content hash differs"],
        ),
        case(
            "store factor chunk re-encoded, read by info",
            |f| {
                let (_, store) = ball_store(f);
                roll(&store, "/factor/ball--block", &[0, 0]);
                args(&["info", &store])
            },
            &["of /factor/ball--block", "content hash differs"],
        ),
        case(
            "store chunk file removed",
            |f| {
                let (_, store) = ball_store(f);
                std::fs::remove_file(PathBuf::from(&store).join("occupancy/c/6/3")).unwrap();
                query(&store)
            },
            &[
                "chunk [6, 3] of /occupancy holds 0 occupied cells",
                "was altered",
            ],
        ),
        case(
            "store chunk file not zstd",
            |f| {
                let (_, store) = ball_store(f);
                std::fs::write(PathBuf::from(&store).join("occupancy/c/6/3"), b"not zstd").unwrap();
                query(&store)
            },
            &["chunk [6, 3] of /occupancy cannot be read"],
        ),
        case(
            "store chunk file swapped with another",
            |f| {
                let (_, store) = ball_store(f);
                let dir = PathBuf::from(&store).join("occupancy/c");
                let (a, b) = (dir.join("6/3"), dir.join("5/3"));
                let (x, y) = (std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
                std::fs::write(&a, y).unwrap();
                std::fs::write(&b, x).unwrap();
                query(&store)
            },
            &["of /occupancy", "was altered"],
        ),
        case(
            "store unit marker removed",
            |f| {
                let (_, store) = ball_store(f);
                std::fs::remove_file(marker(&store, "or-45")).unwrap();
                query(&store)
            },
            &["unit or-45", "has no readable marker"],
        ),
        case(
            "store unit marker not JSON",
            |f| {
                let (_, store) = ball_store(f);
                std::fs::write(marker(&store, "or-45"), "{").unwrap();
                query(&store)
            },
            &["unit or-45", "has no readable marker"],
        ),
        case(
            "store unit marker without a content hash",
            |f| {
                let (_, store) = ball_store(f);
                edit_json(&marker(&store, "or-45"), |d| {
                    d.as_object_mut().unwrap().remove("chunk_sha256");
                });
                query(&store)
            },
            &["unit or-45", "recorded no content hash", "compute it again"],
        ),
        case(
            "store unit marker with another hash",
            |f| {
                let (_, store) = ball_store(f);
                edit_json(&marker(&store, "or-45"), |d| {
                    d["chunk_sha256"] = serde_json::json!("00".repeat(32));
                });
                query(&store)
            },
            &["content hash differs"],
        ),
        case(
            "store unit marker with another count",
            |f| {
                let (_, store) = ball_store(f);
                edit_json(&marker(&store, "or-45"), |d| {
                    d["occupied_cells"] = serde_json::json!(1);
                });
                query(&store)
            },
            &["unit or-45 wrote 1", "was altered"],
        ),
        case(
            "store plan with edited chunks, computed again",
            |f| {
                let (task, store) = ball_store(f);
                edit_json(&PathBuf::from(&store).join(".cspace/plan.json"), |d| {
                    d["chunks"] = serde_json::json!([4, 8]);
                });
                args(&["compute", &task, "--out", &store, "--quiet"])
            },
            &["plan.json", "the plan was edited"],
        ),
        case(
            "store plan not JSON",
            |f| {
                let (task, store) = ball_store(f);
                std::fs::write(PathBuf::from(&store).join(".cspace/plan.json"), "[").unwrap();
                args(&["compute", &task, "--out", &store, "--quiet"])
            },
            &["plan.json", "not a store plan"],
        ),
        case(
            "store metadata with a zero step",
            |f| {
                let (_, store) = ball_store(f);
                edit_json(&PathBuf::from(&store).join("zarr.json"), |d| {
                    d["attributes"]["cspace_meta"]["axes"][1]["step"] = serde_json::json!(0.0);
                });
                query(&store)
            },
            &["cspace_meta", "step 0 is not positive"],
        ),
        case(
            "store metadata with another cell count",
            |f| {
                let (_, store) = ball_store(f);
                edit_json(&PathBuf::from(&store).join("zarr.json"), |d| {
                    d["attributes"]["cspace_meta"]["axes"][0]["count"] = serde_json::json!(60);
                });
                query(&store)
            },
            &["s.zarr", "cspace_meta"],
        ),
        case(
            "store metadata removed",
            |f| {
                let (_, store) = ball_store(f);
                edit_json(&PathBuf::from(&store).join("zarr.json"), |d| {
                    d["attributes"]
                        .as_object_mut()
                        .unwrap()
                        .remove("cspace_meta");
                });
                query(&store)
            },
            &["is not finished (no cspace_meta)"],
        ),
        case(
            "store occupancy shape edited",
            |f| {
                let (_, store) = ball_store(f);
                edit_json(&PathBuf::from(&store).join("occupancy/zarr.json"), |d| {
                    d["shape"] = serde_json::json!([61, 50]);
                });
                query(&store)
            },
            &["/occupancy has shape [61, 50], the metadata says [61, 51]"],
        ),
        case(
            "store occupancy chunk shape edited",
            |f| {
                let (_, store) = ball_store(f);
                edit_json(&PathBuf::from(&store).join("occupancy/zarr.json"), |d| {
                    d["chunk_grid"]["configuration"]["chunk_shape"] = serde_json::json!([4, 8]);
                });
                query(&store)
            },
            &["s.zarr"],
        ),
        case(
            "store copied without its unit records",
            |f| {
                let (_, store) = ball_store(f);
                std::fs::remove_dir_all(PathBuf::from(&store).join(".cspace")).unwrap();
                query(&store)
            },
            &["has no unit records (.cspace/done)"],
        ),
        case(
            "store that is a file",
            |f| {
                let task = f.ball_and_box("");
                f.write("s.zarr", "not a store");
                args(&["compute", s(&task), "--out", &p(f, "s.zarr"), "--quiet"])
            },
            &["s.zarr", "is not a directory"],
        ),
        case(
            "store chunks of one cell each",
            |f| {
                let task = f.ball_and_box("");
                args(&[
                    "compute",
                    s(&task),
                    "--out",
                    &p(f, "t.zarr"),
                    "--chunks",
                    "1,1",
                    "--quiet",
                ])
            },
            &["--chunks", "3111 chunks of 1 cells", "the default 61,51"],
        ),
        case(
            "store chunk longer than its axis",
            |f| {
                let task = f.ball_and_box("");
                args(&[
                    "compute",
                    s(&task),
                    "--out",
                    &p(f, "t.zarr"),
                    "--chunks",
                    "62,8",
                    "--quiet",
                ])
            },
            &["--chunks", "each from 1 to"],
        ),
        case(
            "store factor chunk re-encoded before the occupancy units",
            |f| {
                let task = f.ball_and_box("");
                let store = p(f, "u.zarr");
                run_ok(&[
                    "compute",
                    s(&task),
                    "--out",
                    &store,
                    "--chunks",
                    "8,8",
                    "--shard",
                    "0/1",
                    "--quiet",
                ]);
                roll(&store, "/factor/ball--block", &[0, 0]);
                args(&["compute", s(&task), "--out", &store, "--finish", "--quiet"])
            },
            &["of /factor/ball--block", "content hash differs"],
        ),
        case(
            "store queried off its grid",
            |f| {
                let (_, store) = ball_store(f);
                args(&["query", &store, "--config", "0.3001,0"])
            },
            &["0.3001 is not on the grid", "the nearest grid value is 0.3"],
        ),
        case(
            "store factor metadata removed",
            |f| {
                let (_, store) = ball_store(f);
                std::fs::remove_file(PathBuf::from(&store).join("factor/ball--block/zarr.json"))
                    .unwrap();
                args(&["info", &store])
            },
            &["s.zarr", "zarr"],
        ),
        case(
            "store planned on with no chunk cache",
            |f| {
                let (task, store) = ball_store(f);
                args(&[
                    "plan",
                    &task,
                    "--cspace",
                    &store,
                    "--start",
                    "-0.2,-0.25",
                    "--goal",
                    "0.1,0.25",
                    "--chunk-cache",
                    "0",
                ])
            },
            &["--chunk-cache"],
        ),
        case(
            "store viewed with a section over one axis twice",
            |f| {
                let (task, store) = ball_store(f);
                args(&[
                    "view",
                    &task,
                    "--cspace",
                    &store,
                    "--export",
                    &p(f, "v.html"),
                    "--sections",
                    "1,1",
                ])
            },
            &["--sections"],
        ),
        case(
            "store viewed with a section past its axes",
            |f| {
                let (task, store) = ball_store(f);
                args(&[
                    "view",
                    &task,
                    "--cspace",
                    &store,
                    "--export",
                    &p(f, "v.html"),
                    "--sections",
                    "1,3",
                ])
            },
            &["--sections"],
        ),
        case(
            "store of another task, computed into",
            |f| {
                let (task, store) = ball_store(f);
                let text = std::fs::read_to_string(&task).unwrap();
                std::fs::write(
                    &task,
                    text.replace("safe_distance = 0.02", "safe_distance = 0.03"),
                )
                .unwrap();
                args(&["compute", &task, "--out", &store, "--quiet"])
            },
            &["s.zarr", "holds another computation"],
        ),
    ]
}

/// Bad inputs: checkpoints and motion profiles. Long because it is a table, one entry per
/// case.
pub(super) fn checkpoints_and_profiles_cases() -> Vec<Case> {
    vec![
        case(
            "checkpoint in the task's own directory",
            |f| {
                let task = f.ball_and_box("");
                args(&[
                    "compute",
                    s(&task),
                    "--out",
                    &p(f, "c.npz"),
                    "--checkpoint",
                    ".",
                ])
            },
            &["--checkpoint .", "holds an input"],
        ),
        case(
            "checkpoint above the task's directory",
            |f| {
                let task = f.ball_and_box("");
                args(&[
                    "compute",
                    s(&task),
                    "--out",
                    &p(f, "c.npz"),
                    "--checkpoint",
                    "..",
                ])
            },
            &["--checkpoint ..", "holds an input"],
        ),
        case(
            "checkpoint directory holding other files",
            |f| {
                let task = f.ball_and_box("");
                f.write("mine/notes.txt", "keep me");
                args(&[
                    "compute",
                    s(&task),
                    "--out",
                    &p(f, "c.npz"),
                    "--checkpoint",
                    &p(f, "mine"),
                ])
            },
            &[
                "--checkpoint",
                "holds files that are not checkpoint pieces",
                "notes.txt",
            ],
        ),
        case(
            "checkpoint that is a file",
            |f| {
                let task = f.ball_and_box("");
                f.write("cp", "a file");
                args(&[
                    "compute",
                    s(&task),
                    "--out",
                    &p(f, "c.npz"),
                    "--checkpoint",
                    &p(f, "cp"),
                ])
            },
            &["cp"],
        ),
        case(
            "profile of unbounded length from a tiny acceleration",
            |f| {
                let task = f.ball_and_box("");
                plan_profile(f, &task, &["--max-accel", "1e-300"])
            },
            &["the motion profile", "samples", "--max-accel"],
        ),
        case(
            "profile with a tiny dt",
            |f| {
                let task = f.ball_and_box("");
                plan_profile(f, &task, &["--dt", "1e-12"])
            },
            &["the motion profile", "2000000 samples"],
        ),
        case(
            "profile acceleration from joint_limits too small",
            |f| {
                let task = f.ball_and_box("joint_limits = \"limits.yaml\"\n");
                f.write(
                    "limits.yaml",
                    "joint_limits:\n  x:\n    has_acceleration_limits: true\n    max_acceleration: 1e-300\n  y:\n    has_acceleration_limits: true\n    max_acceleration: 1e-300\n",
                );
                plan_profile(f, &task, &[])
            },
            &["the motion profile", "samples"],
        ),
        case(
            "smooth sweep profile with a tiny acceleration",
            |f| {
                let task = f.ball_and_box("");
                args(&[
                    "sweep-profile",
                    s(&task),
                    "--smooth",
                    "--max-accel",
                    "1e-300",
                    "--out",
                    &p(f, "p.csv"),
                ])
            },
            &["the motion profile", "samples"],
        ),
    ]
}

/// A plan on the ball-and-box task (RRT-Connect, no C-space needed) with its profile, and
/// `extra` flags.
fn plan_profile(f: &Fixture, task: &Path, extra: &[&str]) -> Vec<String> {
    let mut a = args(&[
        "plan",
        s(task),
        "--planner",
        "rrt-connect",
        "--start",
        "-0.2,-0.25",
        "--goal",
        "0.1,0.25",
        "--profile",
        &p(f, "p.csv"),
    ]);
    a.extend(extra.iter().map(|e| e.to_string()));
    a
}

fn xacro_task(f: &Fixture, body: &str) -> Vec<String> {
    f.write(
        "r.xacro",
        &format!(
            "<robot name=\"r\" xmlns:xacro=\"http://www.ros.org/wiki/xacro\">\n{body}\n<link name=\"l\"/></robot>\n"
        ),
    );
    args(&["xacro", &p(f, "r.xacro")])
}

fn xacro_property(f: &Fixture, expr: &str) -> Vec<String> {
    xacro_task(
        f,
        &format!(
            "<xacro:property name=\"p\" value=\"${{{expr}}}\"/><link name=\"${{len(str(p))}}\"/>"
        ),
    )
}

/// Bad inputs: xacro expressions and documents without bounds, and XML nested without end.
/// Long because it is a table, one entry per case.
pub(super) fn xacro_and_xml_cases() -> Vec<Case> {
    vec![
        case(
            "xacro string repeated 10^10 times",
            |f| xacro_property(f, "'a'*(10**10)"),
            &["r.xacro:2", "would be longer than the 4194304"],
        ),
        case(
            "xacro list repeated 10^10 times",
            |f| xacro_property(f, "[0]*(10**10)"),
            &["r.xacro:2", "would be longer than the 1048576"],
        ),
        case(
            "xacro string repeated 2^62 times",
            |f| xacro_property(f, "'ab'*(2**62)"),
            &["r.xacro:2", "would be longer"],
        ),
        case(
            "xacro empty list repeated 2^61 times",
            |f| xacro_property(f, "len([]*(2**61)) + 'x'"),
            &["r.xacro:2", "unsupported operand"],
        ),
        case(
            "xacro nested comprehension filtered to nothing",
            |f| xacro_property(f, "[0 for x in range(10**6) for y in range(10**6) if 0]"),
            &["r.xacro:2", "more than 10000000 steps"],
        ),
        case(
            "xacro comprehension of two million items",
            |f| xacro_property(f, "[0 for x in range(1000) for y in range(2000)]"),
            &["r.xacro:2", "more than the 1048576 items"],
        ),
        case(
            "xacro range of 2^64 items",
            |f| xacro_property(f, "range(-9223372036854775807 - 1, 9223372036854775807)"),
            &["r.xacro:2", "range()"],
        ),
        case(
            "xacro list of a long list repeated, as text",
            |f| xacro_property(f, "len(str([[0]*(2**20)]*(2**20)))"),
            &["r.xacro:2", "longer than the 4194304"],
        ),
        case(
            "xacro 101 nested parentheses",
            |f| xacro_property(f, &format!("{}1{}", "(".repeat(101), ")".repeat(101))),
            &["r.xacro:2", "nests deeper than 100"],
        ),
        case(
            "xacro 100,000 nested parentheses",
            |f| {
                xacro_property(
                    f,
                    &format!("{}1{}", "(".repeat(100_000), ")".repeat(100_000)),
                )
            },
            &["r.xacro:2", "more than the 1000 read"],
        ),
        case(
            "xacro 150 unary minus signs",
            |f| xacro_property(f, &format!("{}1", "-".repeat(150))),
            &["r.xacro:2", "nests deeper than 100"],
        ),
        case(
            "xacro a sum of 600 terms",
            |f| xacro_property(f, &vec!["1"; 600].join("+")),
            &["r.xacro:2", "more than the 1000 read"],
        ),
        case(
            "xacro format width of 2000",
            |f| xacro_property(f, "'%2000d' % 1"),
            &["r.xacro:2", "above 1000"],
        ),
        case(
            "xacro format precision of 5000",
            |f| xacro_property(f, "'%.5000f' % 1.0"),
            &["r.xacro:2", "above 1000"],
        ),
        case(
            "xacro %d of a string",
            |f| xacro_property(f, "'%05d' % 'a'"),
            &["r.xacro:2", "a number is required"],
        ),
        case(
            "xacro an unknown conversion",
            |f| xacro_property(f, "'%y' % 1"),
            &["r.xacro:2", "'%y' is not supported"],
        ),
        case(
            "xacro %d of NaN",
            |f| xacro_property(f, "'%d' % float('nan')"),
            &["r.xacro:2", "cannot convert"],
        ),
        case(
            "xacro property doubled 40 times",
            |f| {
                let body: String = (0..40)
                    .map(|i| {
                        format!(
                            "<xacro:property name=\"p{}\" value=\"${{p{i}+p{i}}}\"/>",
                            i + 1
                        )
                    })
                    .collect();
                xacro_task(
                    f,
                    &format!(
                        "<xacro:property name=\"p0\" value=\"ab\"/>{body}<link name=\"${{p40}}\"/>"
                    ),
                )
            },
            &["r.xacro:2", "would be longer than the 4194304"],
        ),
        case(
            "xacro 2^20 macro calls",
            |f| {
                let body: String = (0..20)
                    .map(|i| {
                        format!(
                            "<xacro:macro name=\"m{}\"><xacro:m{i}/><xacro:m{i}/></xacro:macro>",
                            i + 1
                        )
                    })
                    .collect();
                xacro_task(f, &format!("<xacro:macro name=\"m0\"><link name=\"x\"/></xacro:macro>{body}<xacro:m20/>"))
            },
            &["r.xacro:2", "more than 200000 macro calls"],
        ),
        case(
            "xacro macro nesting elements without end",
            |f| {
                xacro_task(
                    f,
                    "<xacro:macro name=\"m\"><a><b><xacro:m/></b></a></xacro:macro><xacro:m/>",
                )
            },
            &["r.xacro:2", "deeper than"],
        ),
        case(
            "xacro 200,000 nested elements",
            |f| {
                xacro_task(
                    f,
                    &format!("{}{}", "<a>".repeat(200_000), "</a>".repeat(200_000)),
                )
            },
            &["r.xacro:2", "elements nest deeper than 250"],
        ),
        case(
            "xacro load_yaml of an alias bomb",
            |f| {
                let mut bomb = String::from("a: &a [x, x, x, x, x, x, x, x, x, x]\n");
                for (prev, name) in "abcdefgh".chars().zip("bcdefghi".chars()) {
                    bomb += &format!(
                        "{name}: &{name} [{}]\n",
                        vec![format!("*{prev}"); 10].join(", ")
                    );
                }
                f.write("b.yaml", &bomb);
                xacro_task(f, "<xacro:property name=\"y\" value=\"${xacro.load_yaml('b.yaml')}\"/><link name=\"${len(str(y))}\"/>")
            },
            &["b.yaml", "more than 1000000 nodes"],
        ),
        case(
            "joint_limits of an alias bomb",
            |f| {
                let mut bomb =
                    String::from("joint_limits:\n  a: &a [x, x, x, x, x, x, x, x, x, x]\n");
                for (prev, name) in "abcdefgh".chars().zip("bcdefghi".chars()) {
                    bomb += &format!(
                        "  {name}: &{name} [{}]\n",
                        vec![format!("*{prev}"); 10].join(", ")
                    );
                }
                f.write("limits.yaml", &bomb);
                let task = f.ball_and_box("joint_limits = \"limits.yaml\"\n");
                args(&["info", s(&task)])
            },
            &["limits.yaml", "more than 1000000 nodes"],
        ),
        case(
            "urdf nested 100,000 elements deep",
            |f| {
                let task = f.ball_and_box("");
                f.write(
                    "ball.urdf",
                    &BALL_URDF.replacen(
                        "<link name=\"world\"/>",
                        &format!(
                            "<link name=\"world\">{}{}</link>",
                            "<a>".repeat(100_000),
                            "</a>".repeat(100_000)
                        ),
                        1,
                    ),
                );
                args(&["info", s(&task)])
            },
            &["ball.urdf", "elements nest deeper than 250"],
        ),
        case(
            "srdf nested 100,000 elements deep",
            |f| {
                f.write(
                    "r.srdf",
                    &format!(
                        "<robot name=\"r\">{}{}</robot>",
                        "<g>".repeat(100_000),
                        "</g>".repeat(100_000)
                    ),
                );
                info_task_plus(f, "[collision]\nsrdf = \"r.srdf\"\n")
            },
            &["r.srdf", "elements nest deeper than 250"],
        ),
        case(
            "collada nested 100,000 elements deep",
            |f| {
                std::fs::write(
                    f.path("m.dae"),
                    format!(
                        "<COLLADA>{}{}</COLLADA>",
                        "<node>".repeat(100_000),
                        "</node>".repeat(100_000)
                    ),
                )
                .unwrap();
                info_urdf(
                    f,
                    r#"<sphere radius="0.05"/>"#,
                    r#"<mesh filename="m.dae"/>"#,
                )
            },
            &["m.dae", "elements nest deeper than 250"],
        ),
        case(
            "obj face before the first vertex",
            |f| {
                std::fs::write(f.path("m.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -7 -2 -1\n").unwrap();
                info_urdf(
                    f,
                    r#"<sphere radius="0.05"/>"#,
                    r#"<mesh filename="m.obj"/>"#,
                )
            },
            &["m.obj", "line 4", "`-7`", "before the first vertex"],
        ),
        case(
            "urdf mesh scale of zero",
            |f| {
                std::fs::write(f.path("m.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
                info_urdf(
                    f,
                    r#"<sphere radius="0.05"/>"#,
                    r#"<mesh filename="m.obj" scale="1 0 1"/>"#,
                )
            },
            &["ball.urdf", "mesh scale 0 is not a non-zero number"],
        ),
    ]
}

/// Bad inputs: SRDF, the collision matrix and scenes composed in the task file. Long because
/// it is a table, one entry per case.
pub(super) fn srdf_matrix_and_composed_cases() -> Vec<Case> {
    vec![
        case(
            "collision-matrix with 999 samples",
            |f| {
                let task = f.ball_and_box("");
                args(&[
                    "collision-matrix",
                    s(&task),
                    "--samples",
                    "999",
                    "--out",
                    &p(f, "r.srdf"),
                ])
            },
            &["--samples: 999", "give 1000 to"],
        ),
        case(
            "collision-matrix with more samples than checked",
            |f| {
                let task = f.ball_and_box("");
                args(&[
                    "collision-matrix",
                    s(&task),
                    "--samples",
                    "100000000",
                    "--out",
                    &p(f, "r.srdf"),
                ])
            },
            &["--samples: 100000000", "give 1000 to 10000000"],
        ),
        case(
            "collision-matrix with a negative share",
            |f| {
                let task = f.ball_and_box("");
                args(&[
                    "collision-matrix",
                    s(&task),
                    "--always",
                    "-0.5",
                    "--out",
                    &p(f, "r.srdf"),
                ])
            },
            &["--always: -0.5", "(0, 1]"],
        ),
        case(
            "collision-matrix with an infinite share",
            |f| {
                let task = f.ball_and_box("");
                args(&[
                    "collision-matrix",
                    s(&task),
                    "--always",
                    "inf",
                    "--out",
                    &p(f, "r.srdf"),
                ])
            },
            &["--always: inf", "(0, 1]"],
        ),
        case(
            "collision-matrix over its task",
            |f| {
                let task = f.ball_and_box("");
                args(&["collision-matrix", s(&task), "--out", s(&task)])
            },
            &["--out", "task.toml", "is an input"],
        ),
        case(
            "radian task with degrees",
            |f| {
                f.write(
                    "r.urdf",
                    "<robot name=\"r\"><link name=\"a\"><collision><geometry><sphere radius=\"0.05\"/></geometry></collision></link>\
                     <link name=\"b\"><collision><origin xyz=\"0.5 0 0\"/><geometry><sphere radius=\"0.05\"/></geometry></collision></link>\
                     <joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/><axis xyz=\"0 0 1\"/>\
                     <limit lower=\"-3\" upper=\"3\" effort=\"1\" velocity=\"1\"/></joint></robot>",
                );
                f.write(
                    "t.toml",
                    "robot = \"r.urdf\"\nangles = \"rad\"\nsafe_distance = 0.01\npoint_spacing = 0.01\n[[axis]]\njoint = \"j\"\nstart = -90\nend = 90\nstep = 10\n",
                );
                args(&["info", &p(f, "t.toml")])
            },
            &["axis[0].start", "-90", "is it in degrees?"],
        ),
        case(
            "end just past a radian limit",
            |f| {
                f.write(
                    "r.urdf",
                    "<robot name=\"r\"><link name=\"a\"><collision><geometry><sphere radius=\"0.05\"/></geometry></collision></link>\
                     <link name=\"b\"><collision><origin xyz=\"0.5 0 0\"/><geometry><sphere radius=\"0.05\"/></geometry></collision></link>\
                     <joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/><axis xyz=\"0 0 1\"/>\
                     <limit lower=\"-1.047\" upper=\"1.047\" effort=\"1\" velocity=\"1\"/></joint></robot>",
                );
                f.write(
                    "t.toml",
                    "robot = \"r.urdf\"\nsafe_distance = 0.01\npoint_spacing = 0.01\n[[axis]]\njoint = \"j\"\nstart = 0\nend = 60\nstep = 5\n",
                );
                args(&["info", &p(f, "t.toml")])
            },
            &[
                "axis[0].end",
                "60 is outside the limits",
                "by 0.011319",
                "give 59.988681",
            ],
        ),
        case(
            "obstacle sphere with a box size and a radius",
            |f| {
                info_task_plus(f, "[[obstacle]]\nname = \"t\"\nshape = \"sphere\"\nradius = 0.1\nsize = [1, 1, 1]\nscale = [1, 1, 1]\n")
            },
            &["obstacle[0].size", "a sphere does not use `size`"],
        ),
        case(
            "obstacle capsule with a mesh file",
            |f| {
                info_task_plus(f, "[[obstacle]]\nname = \"t\"\nshape = \"capsule\"\nradius = 0.1\nlength = 1\nfile = \"m.stl\"\n")
            },
            &["obstacle[0].file", "a capsule does not use `file`"],
        ),
        case(
            "obstacle box with a length",
            |f| {
                info_task_plus(
                    f,
                    "[[obstacle]]\nname = \"t\"\nshape = \"box\"\nsize = [1, 1, 1]\nlength = 1\n",
                )
            },
            &["obstacle[0].length", "a box does not use `length`"],
        ),
    ]
}
