//! `cspace view`: the server's answers over raw HTTP, the exported page, and bad input. The
//! page itself is tested in a real browser by `tests/browser/test_view.py`.

use crate::fixture::{cspace, run_err, run_ok, s, Fixture};
use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::process::{Child, Stdio};

/// The example at a coarse grid (30 x 8 x 30 x 8 cells: traverses by 12°, elevations by
/// 10°), its C-space and a path on it.
fn example(f: &Fixture) -> (String, String, String) {
    let task = f.double_turret_at(12, 10);
    let npz = f.path("dt.npz");
    run_ok(&["compute", s(&task), "--out", s(&npz)]);
    let path = f.write(
        "path.csv",
        "traverse1,elevation1,traverse2,elevation2\n36,-10,156,10\n36,0,156,10\n",
    );
    (
        s(&task).to_string(),
        s(&npz).to_string(),
        s(&path).to_string(),
    )
}

struct Server {
    child: Child,
    address: String,
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn serve(args: &[&str]) -> Server {
    let mut child = cspace()
        .arg("view")
        .args(args)
        .args(["--port", "0"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let address = line
        .split("http://")
        .nth(1)
        .and_then(|rest| rest.split('/').next())
        .unwrap_or_else(|| panic!("no address in {line:?}"))
        .to_string();
    Server { child, address }
}

/// A raw GET (no URL normalisation on the way): status and body.
fn get(server: &Server, target: &str) -> (u16, String) {
    let mut stream = TcpStream::connect(&server.address).unwrap();
    write!(
        stream,
        "GET {target} HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n"
    )
    .unwrap();
    let mut reply = String::new();
    stream.read_to_string(&mut reply).unwrap();
    let status = reply[9..12].parse().unwrap();
    let body = reply.split("\r\n\r\n").nth(1).unwrap_or("").to_string();
    (status, body)
}

#[test]
fn the_server_answers_its_routes_and_nothing_else() {
    let f = Fixture::new();
    let (task, npz, path) = example(&f);
    let server = serve(&[&task, "--cspace", &npz, "--path", &path]);
    let (status, page) = get(&server, "/");
    assert_eq!(status, 200);
    assert!(page.contains("<script src=\"viewer.js\"></script>"));
    let (status, scene) = get(&server, "/api/scene");
    assert_eq!(status, 200);
    let scene: serde_json::Value = serde_json::from_str(&scene).unwrap();
    assert_eq!(scene["axes"].as_array().unwrap().len(), 4);
    assert_eq!(scene["path"]["configs"].as_array().unwrap().len(), 2);
    assert_eq!(scene["at"], serde_json::json!([3, 0, 13, 2]));
    let (status, section) = get(&server, "/api/section?axes=0,2&at=3,0,13,2");
    assert_eq!(status, 200, "{section}");
    let section: serde_json::Value = serde_json::from_str(&section).unwrap();
    assert_eq!(section["shape"], serde_json::json!([30, 30]));
    assert_eq!(section["labels"].as_array().unwrap().len(), 900);
    let (status, cell) = get(&server, "/api/cell?at=3,0,13,2");
    assert_eq!(status, 200, "{cell}");
    let cell: serde_json::Value = serde_json::from_str(&cell).unwrap();
    assert_eq!(cell["pairs"].as_array().unwrap().len(), 24);
    assert_eq!(cell["poses"].as_array().unwrap().len(), 9);
    for (target, status, says) in [
        ("/api/cell?at=30,0,0,0", 400, "off the grid"),
        ("/api/cell?at=1,2", 400, "off the grid"),
        ("/api/cell?at=a,0,0,0", 400, "not a grid index"),
        ("/api/cell", 400, "gives no `at`"),
        ("/api/section?axes=0,0&at=0,0,0,0", 400, "distinct axis"),
        ("/api/section?axes=0,1,2&at=0,0,0,0", 400, "two axes"),
        (
            "/api/plan?start=0,0,0,0&goal=0,0,0,0&planner=dijkstra",
            400,
            "planner",
        ),
        ("/api/cancel", 400, "gives no `request`"),
        ("/api/cancel?request=", 400, "not a token"),
        ("/api/cancel?request=a%2Fb", 400, "not a token"),
        ("/api/cancel?request=../x", 400, "not a token"),
        (
            "/api/cancel?request=aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa",
            400,
            "not a token",
        ),
        ("/api/cancel?request=idle", 200, "\"cancelled\":false"),
        (
            "/api/plan?start=3,0,13,2&goal=22,0,1,1&planner=astar&request=a%20b",
            400,
            "not a token",
        ),
        ("/../../etc/passwd", 404, "not served"),
        ("/viewer.js/../../Cargo.toml", 404, "not served"),
        ("/src/main.rs", 404, "not served"),
    ] {
        let (got, body) = get(&server, target);
        assert_eq!(got, status, "{target}: {body}");
        assert!(body.contains(says), "{target}: {body}");
    }
}

#[test]
fn a_path_is_planned_from_the_page_between_two_cells() {
    let f = Fixture::new();
    let (task, npz, _) = example(&f);
    let server = serve(&[&task, "--cspace", &npz]);
    let (status, plan) = get(
        &server,
        "/api/plan?start=3,0,13,2&goal=22,0,1,1&planner=astar",
    );
    assert_eq!(status, 200, "{plan}");
    let plan: serde_json::Value = serde_json::from_str(&plan).unwrap();
    let configs = plan["configs"].as_array().unwrap();
    assert_eq!(configs[0], serde_json::json!([36.0, -10.0, 156.0, 10.0]));
    let minimum = plan["min_distance"].as_array().unwrap();
    assert_eq!(minimum.len(), plan["samples"].as_array().unwrap().len());
    // An occupied end is refused, naming its pairs.
    let (status, body) = get(
        &server,
        "/api/plan?start=0,0,0,0&goal=22,0,1,1&planner=astar",
    );
    assert_eq!(status, 400);
    assert!(body.contains("in collision"), "{body}");
}

#[test]
fn without_a_c_space_sections_are_computed_as_the_stored_one() {
    let f = Fixture::new();
    let (task, npz, _) = example(&f);
    let stored = serve(&[&task, "--cspace", &npz]);
    let fresh = serve(&[&task]);
    // A file without factors has its sections' pairs found from the task.
    let alone = f.path("alone.npz");
    run_ok(&["compute", &task, "--out", s(&alone), "--occupancy-only"]);
    let unnamed = serve(&[&task, "--cspace", s(&alone)]);
    for query in [
        "/api/section?axes=0,2&at=3,0,13,2",
        "/api/section?axes=1,3&at=3,0,13,2",
    ] {
        let labels = |server: &Server| {
            let (status, body) = get(server, query);
            assert_eq!(status, 200, "{body}");
            let v: serde_json::Value = serde_json::from_str(&body).unwrap();
            (v["labels"].clone(), v["names"].clone())
        };
        let from_factors = labels(&stored);
        assert!(
            from_factors.0.as_array().unwrap().iter().any(|l| l != 0),
            "{query}: an occupied cell"
        );
        assert_eq!(labels(&fresh), from_factors, "{query}");
        assert_eq!(labels(&unnamed), from_factors, "{query}");
    }
}

#[test]
fn the_exported_page_holds_its_data_and_scripts() {
    let f = Fixture::new();
    let (task, npz, path) = example(&f);
    let out = f.path("page.html");
    let said = run_ok(&[
        "view",
        &task,
        "--cspace",
        &npz,
        "--path",
        &path,
        "--export",
        s(&out),
        "--sections",
        "1,3:2,4",
    ]);
    assert!(said.contains("2 section(s)"), "{said}");
    let page = std::fs::read_to_string(&out).unwrap();
    assert!(page.contains("window.CSPACE_DATA = {"));
    assert!(!page.contains("src=\""), "nothing is loaded from elsewhere");
    assert!(page.contains("Three.js Authors"));
    let data = page
        .split("window.CSPACE_DATA = ")
        .nth(1)
        .and_then(|rest| rest.split(";</script>").next())
        .unwrap();
    let data: serde_json::Value = serde_json::from_str(data).unwrap();
    let sections = data["sections"].as_array().unwrap();
    assert_eq!(sections[0]["axes"], serde_json::json!([0, 2]));
    assert_eq!(sections[1]["axes"], serde_json::json!([1, 3]));
    assert!(data["path"]["min_distance"].as_array().unwrap().len() > 2);
}

#[test]
fn bad_viewer_input_is_refused() {
    let f = Fixture::new();
    let (task, npz, path) = example(&f);
    let other = f.path("other.npz");
    let coarser = f.wider_task(std::path::Path::new(&task));
    run_ok(&["compute", s(&coarser), "--out", s(&other)]);
    let bad_path = f.write(
        "bad.csv",
        "traverse1,elevation1,traverse2,elevation2\n36,-10,156,10\n36,90,156,10\n",
    );
    let empty_path = f.write("empty.csv", "traverse1,elevation1,traverse2,elevation2\n");
    let out = f.path("page.html");
    let cell = f.path("cell");
    run_ok(&["example", "coordination", "--out", s(&cell)]);
    let coordination = s(&cell.join("task.toml")).to_string();
    let plan = f.path("plan");
    run_ok(&["coordinate", &coordination, "--out", s(&plan)]);
    let plan_file = s(&plan.join("coordination.npz")).to_string();
    for (args, says) in [
        (
            vec![coordination.as_str(), "--path", path.as_str()],
            "--path: a coordination task's page shows its schedule",
        ),
        (
            vec![coordination.as_str(), "--cspace", npz.as_str()],
            "--cspace: a coordination task's page",
        ),
        (vec![task.as_str(), "--plan", s(&plan)], "--plan: "),
        (
            vec![coordination.as_str(), "--plan", s(&f.path("nowhere"))],
            "coordination.npz",
        ),
        (
            vec![
                coordination.as_str(),
                "--plan",
                s(&plan),
                "--export",
                &plan_file,
            ],
            "--export",
        ),
        (vec![task.as_str(), "--cspace", s(&other)], "another task"),
        (
            vec![task.as_str(), "--cspace", "missing.npz"],
            "missing.npz",
        ),
        (vec![task.as_str(), "--path", s(&bad_path)], "row 2"),
        (vec![task.as_str(), "--path", s(&empty_path)], "empty.csv"),
        (
            vec![task.as_str(), "--at", "37,-10,156,10"],
            "not on axis traverse1",
        ),
        (vec![task.as_str(), "--at", "36,-10"], "--at"),
        (vec![task.as_str(), "--export", task.as_str()], "--export"),
        (
            vec![
                task.as_str(),
                "--export",
                path.as_str(),
                "--path",
                path.as_str(),
            ],
            "--export",
        ),
        (
            vec![task.as_str(), "--export", s(&out), "--sections", "1,1"],
            "--sections",
        ),
        (
            vec![task.as_str(), "--export", s(&out), "--sections", "1,5"],
            "--sections",
        ),
        (vec![task.as_str(), "--solid"], "--solid"),
        (
            vec![
                task.as_str(),
                "--cspace",
                npz.as_str(),
                "--bind",
                "not-an-ip",
            ],
            "not-an-ip",
        ),
    ] {
        let mut full = vec!["view"];
        full.extend(args.iter().copied());
        let err = run_err(&full);
        assert!(err.contains(says), "{args:?}: {err}");
    }
    assert!(!out.exists(), "no page is written from bad input");
}
