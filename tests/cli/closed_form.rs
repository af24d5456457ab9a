//! A scene whose C-space is known in closed form: a sphere moved in x and y against a cube.

use crate::fixture::{run_ok, s, Fixture};
use cspace::cspace::CSpace;

const RADIUS: f64 = 0.05;
const HALF: f64 = 0.1;
const CENTRE_X: f64 = 0.3;
const DELTA: f64 = 0.02;
const SPACING: f64 = 0.01;

/// Distance from a point to the cube's boundary, and whether the point is inside.
fn to_cube(x: f64, y: f64) -> (f64, bool) {
    let (dx, dy) = ((x - CENTRE_X).abs() - HALF, y.abs() - HALF);
    let outside = (dx.max(0.0).powi(2) + dy.max(0.0).powi(2)).sqrt();
    if outside > 0.0 {
        (outside, false)
    } else {
        (-(dx.max(dy)), true)
    }
}

/// Checks every cell against the closed form: where the true distance is above delta the
/// cell is free, where it is below delta by more than both clouds' sampling radius it is
/// occupied; cells in between are within the sampling tolerance of the boundary.
fn check(sampling: &str, truth: impl Fn(f64, f64) -> f64) {
    let f = Fixture::new();
    let task = f.ball_and_box(&format!("sampling = \"{sampling}\"\n"));
    let out = f.path("c.npz");
    run_ok(&["compute", s(&task), "--out", s(&out), "--quiet"]);
    let c = CSpace::read_npz(&out).unwrap();
    let (ax, ay) = (&c.meta().axes[0], &c.meta().axes[1]);
    assert_eq!((ax.count, ay.count), (61, 51));
    let tolerance = 3f64.sqrt() * SPACING;
    let (mut free, mut occupied, mut undecided) = (0, 0, 0);
    for i in 0..ax.count {
        for j in 0..ay.count {
            let (x, y) = (ax.value(i), ay.value(j));
            let d = truth(x, y);
            let cell = c.occupancy()[c.flat_index(&[i, j])];
            if d > DELTA {
                assert_eq!(cell, 0, "({x}, {y}) is {d} m away but marked occupied");
                free += 1;
            } else if d + tolerance <= DELTA {
                assert_eq!(cell, 1, "({x}, {y}) is {d} m away but marked free");
                occupied += 1;
            } else {
                undecided += 1;
            }
        }
    }
    assert!(
        free > 1000 && occupied > 200,
        "{free} free, {occupied} occupied"
    );
    assert!(undecided < (free + occupied) / 5, "{undecided} undecided");
}

#[test]
fn hollow_bodies_match_the_surface_distance() {
    // Hollow, as the paper's clearance: a ball deep inside the cube touches nothing.
    check("surface", |x, y| (to_cube(x, y).0 - RADIUS).max(0.0));
}

#[test]
fn solid_bodies_match_the_solid_distance() {
    check("volume", |x, y| match to_cube(x, y) {
        (_, true) => 0.0,
        (d, false) => (d - RADIUS).max(0.0),
    });
}

#[test]
fn surface_query_gives_the_exact_clearance() {
    let f = Fixture::new();
    let task = f.ball_and_box("");
    let json = |method: &str| -> f64 {
        let out = run_ok(&[
            "query",
            s(&task),
            "--config",
            "-0.2,0.05",
            "--method",
            method,
        ]);
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        v["pairs"][0]["distance"].as_f64().unwrap()
    };
    // Centre 0.4 m from the cube's face, radius 0.05: 0.35 m (a sphere and a box are
    // measured as the solids they are), never above it and at most the hull certificate's
    // tolerance below.
    let surface = json("surface");
    assert!(
        (0.35 - cspace::geometry::HULL_TOLERANCE..=0.35 + 1e-12).contains(&surface),
        "{surface}"
    );
    assert!(json("point-cloud") >= 0.35 - 1e-12);
}

/// `info TASK --json` describes the scene so that another program can rebuild it: the grid's
/// values, the shapes, and joints whose chain places the block where the URDF does.
#[test]
fn info_json_describes_the_scene_as_data() {
    let f = Fixture::new();
    let task = f.ball_and_box("");
    let out = run_ok(&["info", s(&task), "--json"]);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["safe_distance"].as_f64(), Some(DELTA));
    let axes = v["axes"].as_array().unwrap();
    assert_eq!(axes[0]["values"].as_array().unwrap().len(), 61);
    assert_eq!(axes[1]["values"].as_array().unwrap().len(), 51);
    assert!((axes[0]["values"][60].as_f64().unwrap() - 0.4).abs() < 1e-12);
    let bodies = v["bodies"].as_array().unwrap();
    let shape =
        |name: &str| bodies.iter().find(|b| b["name"] == name).unwrap()["shapes"][0].clone();
    assert_eq!(shape("ball")["type"], "sphere");
    assert_eq!(shape("ball")["radius"].as_f64(), Some(RADIUS));
    assert_eq!(shape("block")["type"], "box");
    assert_eq!(shape("block")["half_extents"][0].as_f64(), Some(HALF));
    let pairs = v["pairs"].as_array().unwrap();
    assert_eq!(pairs.len(), 1);
    // The block's path: the fixed `mount` joint, whose origin's translation is (0.3, 0, 0).
    let pair = &pairs[0];
    let block_side = if bodies[pair["a"].as_u64().unwrap() as usize]["name"] == "block" {
        &pair["path_a"]
    } else {
        &pair["path_b"]
    };
    let joints = v["joints"].as_array().unwrap();
    let mount = &joints[block_side[0].as_u64().unwrap() as usize];
    assert_eq!(mount["name"], "mount");
    assert_eq!(mount["origin"][0][3].as_f64(), Some(CENTRE_X));
}
