//! Planners as a user runs them: every planner through the narrow passage, reproducible
//! continuous planners, certified motions held against dense exact checks, and grid paths
//! on motion-certified C-spaces that always verify.

use crate::fixture::{cspace, run_err, run_ok, run_ok_stderr, s, Fixture, BALL_AXES, BALL_URDF};
use cspace::plan::MotionSpace;
use cspace::scene::{LoadOptions, Scene};
use cspace::verify::Certifier;
use cspace::Method;
use proptest::prelude::*;

const START: &str = "-0.8,0.8,-0.8,-0.8";
const GOAL: &str = "0.8,-0.8,0.8,0.8";

fn rows(csv: &std::path::Path) -> Vec<Vec<f64>> {
    std::fs::read_to_string(csv)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').skip(1).map(|v| v.parse().unwrap()).collect())
        .collect()
}

#[test]
fn every_planner_crosses_the_narrow_passage_and_its_path_verifies() {
    let f = Fixture::new();
    let task = f.narrow_passage();
    let npz = f.path("np.npz");
    run_ok(&["compute", s(&task), "--out", s(&npz), "--quiet"]);
    // The same flags for every planner, as a script gives them: the continuous planners
    // say that they do not read the C-space.
    for planner in ["astar", "astar-2d2d", "rrt-connect", "rrt-star", "prm"] {
        let out = f.path(&format!("{planner}.csv"));
        let (said, noted) = run_ok_stderr(&[
            "plan",
            s(&task),
            "--cspace",
            s(&npz),
            &format!("--start={START}"),
            &format!("--goal={GOAL}"),
            "--planner",
            planner,
            "--out",
            s(&out),
        ]);
        assert!(said.contains("found"), "{planner}: {said}");
        let continuous = !planner.starts_with("astar");
        assert_eq!(
            noted.contains(&format!("note: {planner} does not read --cspace")),
            continuous,
            "{planner}: {noted}"
        );
        let path = rows(&out);
        let parse = |t: &str| -> Vec<f64> { t.split(',').map(|v| v.parse().unwrap()).collect() };
        assert_eq!(path.first().unwrap(), &parse(START), "{planner}");
        assert_eq!(path.last().unwrap(), &parse(GOAL), "{planner}");
        // Each ball crosses the wall (x = 0) through a slot.
        for ball in [0, 2] {
            assert!(path.iter().any(|c| c[ball] < -0.2) && path.iter().any(|c| c[ball] > 0.2));
        }
        let verified = run_ok(&["verify", s(&task), s(&out), "--method", "point-cloud"]);
        assert!(verified.contains("safe:"), "{planner}: {verified}");
    }
    // A grid path shortcut by certified motions: fewer configurations, still safe.
    let out = f.path("short.csv");
    let said = run_ok(&[
        "plan",
        s(&task),
        "--cspace",
        s(&npz),
        &format!("--start={START}"),
        &format!("--goal={GOAL}"),
        "--shortcut",
        "50",
        "--out",
        s(&out),
    ]);
    assert!(said.contains(" of 50 rounds"), "{said}");
    assert!(rows(&out).len() < rows(&f.path("astar.csv")).len());
    let verified = run_ok(&["verify", s(&task), s(&out), "--method", "point-cloud"]);
    assert!(verified.contains("safe:"), "{verified}");
}

#[test]
fn a_goal_set_ends_at_one_of_its_goals_and_its_bad_members_are_named() {
    let f = Fixture::new();
    let task = f.narrow_passage();
    let other = "0.8,0.8,0.8,-0.8";
    let out = f.path("set.csv");
    let said = run_ok(&[
        "plan",
        s(&task),
        &format!("--start={START}"),
        &format!("--goal={GOAL}"),
        &format!("--goal={other}"),
        "--planner",
        "rrt-connect",
        "--out",
        s(&out),
    ]);
    assert!(said.contains("found"), "{said}");
    let parse = |t: &str| -> Vec<f64> { t.split(',').map(|v| v.parse().unwrap()).collect() };
    let end = rows(&out).last().unwrap().clone();
    assert!(end == parse(GOAL) || end == parse(other), "{end:?}");
    let verified = run_ok(&["verify", s(&task), s(&out)]);
    assert!(verified.contains("safe:"), "{verified}");
    // The second goal in the wall is named as the second; a grid planner takes one goal.
    let err = run_err(&[
        "plan",
        s(&task),
        &format!("--start={START}"),
        &format!("--goal={GOAL}"),
        "--goal=0,0,0.8,0.8",
        "--planner",
        "prm",
    ]);
    assert!(
        err.contains("goal 2") && err.contains("in collision"),
        "{err}"
    );
    let err = run_err(&[
        "plan",
        s(&task),
        &format!("--start={START}"),
        &format!("--goal={GOAL}"),
        "--goal=0.8,0.8,0.8,1.5",
        "--planner",
        "rrt-star",
    ]);
    assert!(err.contains("goal 2"), "{err}");
    let npz = f.path("np.npz");
    run_ok(&["compute", s(&task), "--out", s(&npz), "--quiet"]);
    let err = run_err(&[
        "plan",
        s(&task),
        "--cspace",
        s(&npz),
        &format!("--start={START}"),
        &format!("--goal={GOAL}"),
        &format!("--goal={other}"),
    ]);
    assert!(err.contains("a goal set (2 goals)"), "{err}");
}

/// A profile that passes corners without stopping, replayed: every sample keeps the safe
/// distance, though the blends leave the certified straight motions; faster than stopping
/// at every corner; never faster than its limits allow.
#[test]
fn a_blended_profile_keeps_the_safe_distance_when_replayed() {
    let f = Fixture::new();
    let task = f.narrow_passage();
    let (blended, stopping) = (f.path("blended.csv"), f.path("stopping.csv"));
    let plan = |profile: &std::path::Path, more: &[&str]| {
        let mut args = vec![
            "plan".to_string(),
            s(&task).to_string(),
            format!("--start={START}"),
            format!("--goal={GOAL}"),
            "--planner".into(),
            "rrt-connect".into(),
            "--shortcut".into(),
            "0".into(),
            "--profile".into(),
            s(profile).to_string(),
            "--max-speed".into(),
            "0.5".into(),
            "--max-accel".into(),
            "5".into(),
            "--dt".into(),
            "0.002".into(),
        ];
        args.extend(more.iter().map(|m| m.to_string()));
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        run_ok(&args)
    };
    let said = plan(&blended, &["--blend"]);
    let line = said
        .lines()
        .find(|l| l.starts_with("blended "))
        .unwrap_or_else(|| panic!("{said}"));
    let number_after = |word: &str| -> usize {
        let at = line.find(word).unwrap() + word.len();
        line[at..]
            .split_whitespace()
            .next()
            .unwrap()
            .trim_end_matches(':')
            .parse()
            .unwrap()
    };
    // Corners in the open are passed; some beside the walls are not shown clear, and the
    // balls stop there.
    assert!(
        number_after("blended ") > 0 && number_after("stopped at ") > 0,
        "{line}"
    );
    plan(&stopping, &[]);
    let positions = |csv: &std::path::Path| -> (Vec<f64>, Vec<Vec<f64>>) {
        let rows: Vec<Vec<f64>> = std::fs::read_to_string(csv)
            .unwrap()
            .lines()
            .skip(1)
            .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
            .collect();
        (
            rows.iter().map(|r| r[0]).collect(),
            rows.iter().map(|r| r[1..5].to_vec()).collect(),
        )
    };
    let (times, path) = positions(&blended);
    let (rest_times, rest_path) = positions(&stopping);
    assert!(times.last() < rest_times.last(), "{line}");
    assert_eq!(path.first(), rest_path.first());
    assert_eq!(path.last(), rest_path.last());
    for w in path.windows(2).zip(times.windows(2)) {
        let ((a, b), dt) = ((&w.0[0], &w.0[1]), w.1[1] - w.1[0]);
        for (x, y) in a.iter().zip(b) {
            assert!((y - x).abs() / dt <= 0.5 * 1.0001, "{x} -> {y} in {dt} s");
        }
    }
    let scene = std::sync::Arc::new(Scene::load(&task, &LoadOptions::default()).unwrap());
    let oracle = cspace::collision::Oracle::new(scene.clone(), Method::Surface { solid: false });
    let fine = vec![0.001; 4];
    let clearance = cspace::verify::verify(&oracle, &path, &fine)
        .unwrap()
        .unwrap();
    assert!(clearance.safe, "{clearance:?}");
}

/// `cspace plan` of the narrow passage `task` from START to GOAL by `planner` on `threads`
/// threads, with `more` arguments, the path into `out`.
fn plan_on_threads(
    task: &std::path::Path,
    threads: &str,
    planner: &str,
    more: &[&str],
    out: &std::path::Path,
) -> std::process::Output {
    cspace()
        .env("RAYON_NUM_THREADS", threads)
        .args([
            "plan",
            s(task),
            &format!("--start={START}"),
            &format!("--goal={GOAL}"),
            "--planner",
            planner,
            "--out",
            s(out),
        ])
        .args(more)
        .output()
        .unwrap()
}

#[test]
fn continuous_planners_are_reproducible_whatever_the_thread_count() {
    let f = Fixture::new();
    let task = f.narrow_passage();
    for planner in ["rrt-connect", "rrt-star", "prm"] {
        let bytes: Vec<Vec<u8>> = ["1", "2", "2"]
            .iter()
            .enumerate()
            .map(|(k, threads)| {
                let out = f.path(&format!("{planner}{k}.csv"));
                let status = plan_on_threads(&task, threads, planner, &["--seed", "5"], &out);
                assert!(status.status.success(), "{planner}");
                std::fs::read(&out).unwrap()
            })
            .collect();
        assert!(bytes.windows(2).all(|w| w[0] == w[1]), "{planner}");
    }
    let other = f.path("other.csv");
    run_ok(&[
        "plan",
        s(&task),
        &format!("--start={START}"),
        &format!("--goal={GOAL}"),
        "--planner",
        "rrt-connect",
        "--seed",
        "6",
        "--out",
        s(&other),
    ]);
    assert_ne!(
        std::fs::read(&other).unwrap(),
        std::fs::read(f.path("rrt-connect0.csv")).unwrap(),
        "another seed, another path"
    );
    // Four seeds at once: seed 5 finds a path alone, so it wins, with 5's path, on one
    // thread (the searches one after another) or two (at once).
    for threads in ["1", "2"] {
        let raced = f.path(&format!("raced{threads}.csv"));
        let said = plan_on_threads(
            &task,
            threads,
            "rrt-connect",
            &["--seed", "5", "--seeds", "4"],
            &raced,
        );
        let stdout = String::from_utf8_lossy(&said.stdout);
        assert!(stdout.contains("(rrt-connect, seed 5)"), "{stdout}");
        assert_eq!(
            std::fs::read(&raced).unwrap(),
            std::fs::read(f.path("rrt-connect0.csv")).unwrap(),
            "{threads} threads"
        );
    }
}

#[test]
fn planning_errors_are_clear() {
    let f = Fixture::new();
    let task = f.narrow_passage();
    // The ball at the origin sits in the wall.
    let err = run_err(&[
        "plan",
        s(&task),
        "--start=0,0,-0.8,-0.8",
        &format!("--goal={GOAL}"),
        "--planner",
        "rrt-connect",
    ]);
    assert!(
        err.contains("--start") && err.contains("in collision"),
        "{err}"
    );
    let err = run_err(&[
        "plan",
        s(&task),
        &format!("--start={START}"),
        &format!("--goal={GOAL}"),
    ]);
    assert!(err.contains("--cspace"), "{err}");
    let err = run_err(&[
        "plan",
        s(&task),
        "--start=-0.8,0.8,-0.8",
        &format!("--goal={GOAL}"),
        "--planner",
        "prm",
    ]);
    assert!(err.contains("3 values given"), "{err}");
    let out = cspace()
        .args([
            "plan",
            s(&task),
            &format!("--start={START}"),
            &format!("--goal={GOAL}"),
            "--planner",
            "rrt-connect",
            "--max-iterations",
            "3",
        ])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stdout).contains("cannot prove that none exists"));
    // The slots closed by a safe distance wider than their free band: a time limit ends the
    // search (10^8 samples would take hours) and says how close the trees came.
    let closed = f.write(
        "np/closed.toml",
        &std::fs::read_to_string(&task)
            .unwrap()
            .replace("safe_distance = 0.0175", "safe_distance = 0.06"),
    );
    let clock = std::time::Instant::now();
    let out = cspace()
        .args([
            "plan",
            s(&closed),
            &format!("--start={START}"),
            &format!("--goal={GOAL}"),
            "--planner",
            "rrt-connect",
            "--max-iterations",
            "100000000",
            "--time-limit",
            "0.5",
        ])
        .output()
        .unwrap();
    let said = String::from_utf8_lossy(&out.stdout);
    assert!(!out.status.success(), "{said}");
    assert!(
        said.contains("the --time-limit") && said.contains("the two trees came within"),
        "{said}"
    );
    assert!(
        clock.elapsed().as_secs() < 60,
        "the time limit ended nothing"
    );
    // Grid search limits: a status, not a hang or an abort.
    let npz = f.path("np.npz");
    run_ok(&["compute", s(&task), "--out", s(&npz), "--quiet"]);
    for (limit, value, said) in [
        ("--max-cells", "10", "gave up after 10 cells"),
        ("--memory-limit", "1", "not searched: the search needs"),
    ] {
        let out = cspace()
            .args([
                "plan",
                s(&task),
                "--cspace",
                s(&npz),
                &format!("--start={START}"),
                &format!("--goal={GOAL}"),
                limit,
                value,
            ])
            .output()
            .unwrap();
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(
            !out.status.success() && stdout.contains(said),
            "{limit}: {stdout}"
        );
    }
}

/// The ball-and-box scene, loaded through the library.
fn ball_scene(f: &Fixture) -> std::sync::Arc<Scene> {
    f.write("ball.urdf", BALL_URDF);
    let task = f.write("task.toml", &format!("robot = \"ball.urdf\"\n{BALL_AXES}"));
    std::sync::Arc::new(Scene::load(&task, &LoadOptions::default()).unwrap())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, rng_seed: proptest::test_runner::RngSeed::Fixed(11), ..ProptestConfig::default() })]

    /// A motion the certifier passes collides nowhere along it: checked at a thousand points
    /// with the exact decision.
    #[test]
    fn certified_motions_are_free_at_every_point_checked(
        a in (-0.2f64..0.4, -0.25f64..0.25),
        b in (-0.2f64..0.4, -0.25f64..0.25),
    ) {
        let f = Fixture::new();
        let scene = ball_scene(&f);
        for certifier in [
            &Certifier::new(scene.clone(), Method::PointCloud) as &dyn MotionSpace,
            &Certifier::new(scene.clone(), Method::Surface { solid: true }),
        ] {
            let (a, b) = ([a.0, a.1], [b.0, b.1]);
            if certifier.valid(&a) && certifier.valid(&b) && certifier.motion_valid(&a, &b) {
                for k in 0..=1000 {
                    let t = k as f64 / 1000.0;
                    let q = [a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t];
                    prop_assert!(certifier.valid(&q), "{q:?} on a certified motion collides");
                }
            }
        }
    }
}

#[test]
fn a_motion_through_the_box_is_refused_though_both_ends_are_free() {
    let f = Fixture::new();
    let scene = ball_scene(&f);
    let certifier = Certifier::new(scene, Method::PointCloud);
    // The cube spans x 0.2..0.4; the ball (radius 0.05) passes straight through it.
    let (a, b) = ([0.1, 0.0], [0.1, 0.2]);
    assert!(certifier.valid(&a) && certifier.valid(&[0.38, 0.2]));
    assert!(certifier.motion_valid(&a, &b));
    assert!(!certifier.motion_valid(&[0.1, 0.0], &[0.38, 0.2]));
    // Over a fixed set of motions both verdicts occur, and every certified motion is free
    // at every point checked (the property test's claim, on cases that surely certify).
    let points: Vec<[f64; 2]> = (0..5)
        .flat_map(|i| (0..5).map(move |j| [-0.2 + 0.15 * i as f64, -0.25 + 0.125 * j as f64]))
        .filter(|p| certifier.valid(p))
        .collect();
    let (mut certified, mut refused) = (0, 0);
    for a in &points {
        for b in &points {
            if !certifier.motion_valid(a, b) {
                refused += 1;
                continue;
            }
            certified += 1;
            for k in 0..=200 {
                let t = k as f64 / 200.0;
                let q = [a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t];
                assert!(
                    certifier.valid(&q),
                    "{q:?} on the certified motion {a:?} -> {b:?}"
                );
            }
        }
    }
    assert!(
        certified > 50 && refused > 50,
        "{certified} certified, {refused} refused"
    );
}

/// On a C-space computed with --certify-motion, every grid path verifies at fine resolution.
#[test]
fn grid_paths_on_a_motion_certified_cspace_always_verify() {
    let f = Fixture::new();
    let task = f.ball_and_box("");
    let npz = f.path("certified.npz");
    run_ok(&[
        "compute",
        s(&task),
        "--out",
        s(&npz),
        "--certify-motion",
        "--quiet",
    ]);
    // Ends around the box, so that paths hug it; all pairs of them.
    let ends = [
        "0.1,0.2",
        "0.1,-0.2",
        "0.35,0.2",
        "0.35,-0.2",
        "0.1,0",
        "0.3,0.22",
    ];
    let mut planned = 0;
    for (i, a) in ends.iter().enumerate() {
        for b in &ends[i + 1..] {
            for neighbourhood in ["full", "axis"] {
                let out = f.path("p.csv");
                let said = cspace()
                    .args([
                        "plan",
                        s(&task),
                        "--cspace",
                        s(&npz),
                        &format!("--start={a}"),
                        &format!("--goal={b}"),
                        "--neighbourhood",
                        neighbourhood,
                        "--out",
                        s(&out),
                    ])
                    .output()
                    .unwrap();
                if !said.status.success() {
                    continue;
                }
                planned += 1;
                let v = run_ok(&["verify", s(&task), s(&out), "--method", "point-cloud"]);
                assert!(v.contains("safe:"), "{a} -> {b}: {v}");
                let v = run_ok(&[
                    "verify",
                    s(&task),
                    s(&out),
                    "--method",
                    "surface",
                    "--solid",
                ]);
                assert!(v.contains("safe:"), "{a} -> {b}: {v}");
            }
        }
    }
    assert!(planned >= 20, "only {planned} paths planned");
}

/// The grid sweep as time-domain profiles: one row per cell in C order without smoothing
/// (the inner axis jumps back), and within the limits with it.
#[test]
fn sweep_profiles_follow_the_nested_loops() {
    let f = Fixture::new();
    let task = f.ball_and_box("");
    let steps = f.path("steps.csv");
    run_ok(&[
        "sweep-profile",
        s(&task),
        "--out",
        s(&steps),
        "--dwell",
        "0.5",
    ]);
    let text = std::fs::read_to_string(&steps).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "time,x,y,cell");
    // 61 x 51 cells, x outermost.
    assert_eq!(lines.len(), 1 + 61 * 51);
    assert_eq!(lines[1], "0,-0.2,-0.25,0");
    assert!(lines[52].starts_with("25.5,-0.19") && lines[52].ends_with(",-0.25,51"));
    let smooth = f.path("smooth.csv");
    run_ok(&[
        "sweep-profile",
        s(&task),
        "--out",
        s(&smooth),
        "--smooth",
        "--max-speed",
        "0.1",
        "--max-accel",
        "0.5",
        "--dt",
        "0.02",
        "--dwell",
        "0.2",
    ]);
    let text = std::fs::read_to_string(&smooth).unwrap();
    let rows: Vec<Vec<&str>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    let num = |r: &[&str], k: usize| -> f64 { r[k].parse().unwrap() };
    let mut cells = 0;
    for w in rows.windows(2) {
        let dt = num(&w[1], 0) - num(&w[0], 0);
        assert!(dt > 0.0);
        for k in [1, 2] {
            let v = (num(&w[1], k) - num(&w[0], k)).abs() / dt;
            assert!(v <= 0.1 * 1.0001, "speed {v} at {}", w[0][0]);
        }
        if !w[1][3].is_empty() && w[1][3] != w[0][3] {
            cells += 1;
        }
    }
    assert_eq!(cells + 1, 61 * 51);
    assert!(!f.path("smooth.csv.partial").exists());
}
