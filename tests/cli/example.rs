//! The built-in double turret: files, point counts, the paper's start and goal, and the
//! whole user path from `example` to NumPy.

use crate::fixture::{numpy, run_ok, s, Fixture};
use cspace::collision::{CollisionEngine, ReferenceEngine, Variant};
use cspace::cspace::CSpace;
use cspace::scene::example::{GOAL, START};
use cspace::scene::{LoadOptions, Scene};

#[test]
fn point_counts_are_within_ten_percent_of_table_two() {
    let f = Fixture::new();
    let scene = Scene::load(&f.double_turret(), &LoadOptions::default()).unwrap();
    let table = cspace::scene::example::PAPER_POINTS;
    assert_eq!(scene.bodies().len(), table.len());
    for (body, (name, paper)) in scene.bodies().iter().zip(table) {
        assert_eq!(body.name, name);
        let ratio = body.points.len() as f64 / paper as f64;
        assert!(
            (0.9..=1.1).contains(&ratio),
            "{name}: {} points",
            body.points.len()
        );
    }
    assert_eq!(scene.cell_count(), 180 * 36 * 180 * 36);
    assert_eq!(scene.pairs().len(), 24);
}

/// The paper's start and goal are free and joined by a free path on the full 2-degree grid:
/// raise gun 2, then gun 1, turn both hulls, lower gun 1, then gun 2. Some cells collide.
#[test]
fn start_and_goal_are_joined_by_a_free_path() {
    let f = Fixture::new();
    let scene =
        std::sync::Arc::new(Scene::load(&f.double_turret(), &LoadOptions::default()).unwrap());
    let engine = ReferenceEngine::new(scene.clone(), Variant::Corrected);
    let mut scratch = engine.scratch();
    let mut c = START;
    let mut path = vec![c];
    let moves: [(usize, f64); 6] = [
        (3, 60.0),
        (1, 60.0),
        (0, GOAL[0]),
        (2, GOAL[2]),
        (1, GOAL[1]),
        (3, GOAL[3]),
    ];
    for (axis, target) in moves {
        while c[axis] != target {
            c[axis] += 2f64.copysign(target - c[axis]);
            path.push(c);
        }
    }
    assert_eq!(*path.last().unwrap(), GOAL);
    for c in &path {
        for (k, axis) in scene.axes().iter().enumerate() {
            assert!(axis.index_of(c[k]).is_some(), "{c:?} is off the grid");
        }
        assert!(!engine.collides(c, &mut scratch), "{c:?} collides");
    }
    // Guns pointing at each other, low, collide with each other; gun 1 low towards o1 too.
    assert!(engine.collides(&[0.0, -10.0, 180.0, -10.0], &mut scratch));
    let report = engine.query(&[120.0, -10.0, 300.0, 60.0]);
    let hit: Vec<_> = report.pairs.iter().filter(|p| p.collision).collect();
    assert!(hit.iter().any(|p| p.a == "g1" && p.b == "o1"), "{hit:?}");
}

#[test]
fn readme_flow_example_compute_info_query_export_numpy() {
    let f = Fixture::new();
    let task = f.double_turret();
    let npz = f.path("dt.npz");
    let out = run_ok(&[
        "compute",
        s(&task),
        "--out",
        s(&npz),
        "--step",
        "30,35,30,35",
        "--quiet",
    ]);
    assert!(out.contains("1296 cells (12 x 3 x 12 x 3)"), "{out}");
    let info = run_ok(&["info", s(&npz)]);
    assert!(
        info.contains("traverse1") && info.contains("wraps around"),
        "{info}"
    );
    let query = run_ok(&["query", s(&task), "--config", "40,-10,160,16"]);
    let json: serde_json::Value = serde_json::from_str(&query).unwrap();
    assert_eq!(
        json["config"],
        serde_json::json!([40.0, -10.0, 160.0, 16.0])
    );
    assert_eq!(json["collision"], false);
    assert_eq!(json["pairs"].as_array().unwrap().len(), 24);
    assert!(json["pairs"][0]["distance"].as_f64().unwrap() > 0.005);
    let npy = f.path("dt.npy");
    run_ok(&["export", s(&npz), "--npy", s(&npy)]);

    let c = CSpace::read_npz(&npz).unwrap();
    let script = format!(
        "import numpy as np, json\n\
         z = np.load('{}')\n\
         o = z['occupancy']; m = json.loads(bytes(z['meta']))\n\
         a = np.load('{}')\n\
         assert o.dtype == np.uint8 and (a == o).all()\n\
         print(o.shape, int(o.sum()), m['axes'][0]['joint'], m['engine'], m['axes'][0]['wraps'])",
        s(&npz),
        s(&npy)
    );
    if let Some(printed) = numpy(&script) {
        let occupied = c.occupancy().iter().filter(|&&v| v == 1).count();
        assert_eq!(
            printed.trim(),
            format!("(12, 3, 12, 3) {occupied} traverse1 fast True")
        );
    }
}
