//! `cspace compute` and `cspace query` on small scenes: determinism, agreement between the
//! two, the paper-literal CheckLap, and what a user sees.

use crate::fixture::{cspace, run_err, run_ok, s, Fixture};
use cspace::cspace::CSpace;

#[test]
fn same_bytes_for_one_and_two_threads() {
    let f = Fixture::new();
    let task = f.ball_and_box("");
    let (one, two) = (f.path("one.npz"), f.path("two.npz"));
    run_ok(&[
        "compute",
        s(&task),
        "--out",
        s(&one),
        "--threads",
        "1",
        "--quiet",
    ]);
    run_ok(&[
        "compute",
        s(&task),
        "--out",
        s(&two),
        "--threads",
        "2",
        "--quiet",
    ]);
    let (a, b) = (
        CSpace::read_npz(&one).unwrap(),
        CSpace::read_npz(&two).unwrap(),
    );
    assert_eq!(a.occupancy(), b.occupancy());
    let mut b_meta = b.meta().clone();
    b_meta.compute_seconds = a.meta().compute_seconds;
    assert_eq!(a.meta(), &b_meta);
    let leftovers: Vec<_> = std::fs::read_dir(f.dir.path())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
}

#[test]
fn query_flags_agree_with_the_computed_cells() {
    let f = Fixture::new();
    let task = f.ball_and_box("");
    let npz = f.path("c.npz");
    run_ok(&[
        "compute",
        s(&task),
        "--out",
        s(&npz),
        "--step",
        "0.03,0.025",
        "--quiet",
    ]);
    let c = CSpace::read_npz(&npz).unwrap();
    let (ax, ay) = (&c.meta().axes[0], &c.meta().axes[1]);
    let mut csv = String::from("x,y\n");
    for i in 0..ax.count {
        for j in 0..ay.count {
            csv += &format!("{},{}\n", ax.value(i), ay.value(j));
        }
    }
    let configs = f.write("configs.csv", &csv);
    // The point clouds, as the C-space was computed (query's default is the surfaces).
    let out = run_ok(&[
        "query",
        s(&task),
        "--configs",
        s(&configs),
        "--format",
        "csv",
        "--method",
        "point-cloud",
    ]);
    let mut lines = out.lines();
    assert_eq!(lines.next().unwrap(), "x,y,distance:ball:block,collision");
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), c.occupancy().len());
    let mut hits = 0;
    for (row, &cell) in rows.iter().zip(c.occupancy()) {
        assert_eq!(row[3] as u8, cell, "{row:?}");
        assert_eq!(row[2] <= 0.02, cell == 1, "{row:?}");
        hits += usize::from(cell);
    }
    assert!(hits > 10 && hits < rows.len() - 10);
}

const PLATES_URDF: &str = r#"<robot name="plates">
  <link name="world"/>
  <link name="moving"><collision><geometry><box size="0.001 0.2 0.2"/></geometry></collision></link>
  <link name="fixed"><collision><geometry><box size="0.001 0.2 0.2"/></geometry></collision></link>
  <joint name="slide" type="prismatic"><parent link="world"/><child link="moving"/>
    <axis xyz="1 0 0"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint>
  <joint name="mount" type="fixed"><parent link="world"/><child link="fixed"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/></joint>
</robot>"#;

#[test]
fn paper_literal_check_lap_misses_plates_closer_than_delta() {
    let f = Fixture::new();
    f.write("plates.urdf", PLATES_URDF);
    let task = f.write(
        "task.toml",
        "robot = \"plates.urdf\"\nsafe_distance = 0.005\npoint_spacing = 0.005\n\
         [[axis]]\njoint = \"slide\"\nstart = 0.0005\nend = 0.1005\nstep = 0.001\n",
    );
    let (fixed, literal) = (f.path("fixed.npz"), f.path("literal.npz"));
    run_ok(&["compute", s(&task), "--out", s(&fixed), "--quiet"]);
    run_ok(&[
        "compute",
        s(&task),
        "--out",
        s(&literal),
        "--engine",
        "reference",
        "--paper-literal",
        "--quiet",
    ]);
    let (a, b) = (
        CSpace::read_npz(&fixed).unwrap(),
        CSpace::read_npz(&literal).unwrap(),
    );
    assert_eq!(b.meta().variant, "paper-literal");
    // Cell i puts the faces 0.0985 - 0.001 i apart: within delta from i = 94, overlapping
    // (so that the literal boxes meet) from i = 99.
    let first = |c: &CSpace| c.occupancy().iter().position(|&v| v == 1).unwrap();
    assert_eq!(first(&a), 94);
    assert_eq!(first(&b), 99);
    assert!(a.occupancy()[94..].iter().all(|&v| v == 1));
}

#[test]
fn progress_is_hidden_without_a_terminal_and_the_summary_is_printed() {
    let f = Fixture::new();
    let task = f.ball_and_box("");
    let out = cspace()
        .args(["compute", s(&task), "--out", s(&f.path("c.npz"))])
        .output()
        .unwrap();
    assert!(out.status.success());
    assert!(
        out.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8(out.stdout).unwrap();
    assert!(stdout.contains("3111 cells (61 x 51)"), "{stdout}");
}

#[test]
fn a_grid_larger_than_memory_is_refused_before_allocating() {
    let f = Fixture::new();
    let task = f.ball_and_box("");
    let err = run_err(&[
        "compute",
        s(&task),
        "--out",
        s(&f.path("c.npz")),
        "--step",
        "1e-7",
    ]);
    assert!(
        err.contains("cells and needs") && err.contains("bytes"),
        "{err}"
    );
    assert!(!f.path("c.npz").exists());
}

#[test]
fn export_and_info_refuse_files_that_are_not_cspaces() {
    let f = Fixture::new();
    let junk = f.write("junk.npz", "not a zip");
    let err = run_err(&["info", s(&junk)]);
    assert!(
        err.contains("junk.npz") && err.contains("not an .npz"),
        "{err}"
    );
    let err = run_err(&[
        "export",
        s(&f.path("missing.npz")),
        "--npy",
        s(&f.path("x.npy")),
    ]);
    assert!(err.contains("missing.npz"), "{err}");
}

/// Six axes, revolute and prismatic, chained: the sweep's C-order cells are the configurations
/// an odometer over the axes gives, each decided as the engine decides it alone.
#[test]
fn a_six_axis_sweep_fills_cells_in_task_order() {
    use cspace::collision::{CollisionEngine, ReferenceEngine, Variant};
    use cspace::scene::{LoadOptions, Scene};
    let f = Fixture::new();
    let mut urdf = String::from("<robot name=\"chain\"><link name=\"l0\"/>\n");
    let kinds = [
        "revolute",
        "prismatic",
        "revolute",
        "prismatic",
        "revolute",
        "continuous",
    ];
    for (k, kind) in kinds.iter().enumerate() {
        let axis = ["0 0 1", "1 0 0", "0 1 0", "0 0 1", "1 0 0", "0 0 1"][k];
        urdf += &format!(
            "<link name=\"l{}\"/><joint name=\"j{k}\" type=\"{kind}\"><parent link=\"l{k}\"/>\
             <child link=\"l{}\"/><origin xyz=\"0.05 0 0\" rpy=\"0 0 0\"/><axis xyz=\"{axis}\"/>\
             <limit lower=\"-2\" upper=\"2\" effort=\"1\" velocity=\"1\"/></joint>\n",
            k + 1,
            k + 1
        );
    }
    urdf = urdf.replace(
        "<link name=\"l6\"/>",
        "<link name=\"l6\"><collision><geometry><box size=\"0.1 0.05 0.05\"/></geometry></collision></link>",
    );
    urdf += "<link name=\"wall\"><collision><geometry><box size=\"0.05 0.4 0.4\"/></geometry></collision></link>\
             <joint name=\"m\" type=\"fixed\"><parent link=\"l0\"/><child link=\"wall\"/>\
             <origin xyz=\"0.42 0 0\" rpy=\"0 0 0\"/></joint></robot>";
    f.write("chain.urdf", &urdf);
    let mut task =
        String::from("robot = \"chain.urdf\"\nsafe_distance = 0.01\npoint_spacing = 0.01\n");
    let ranges = [
        "-30, 30, 30",
        "0, 0.1, 0.05",
        "-20, 20, 20",
        "0, 0.04, 0.04",
        "0, 90, 45",
        "0, 180, 90",
    ];
    for (k, r) in ranges.iter().enumerate() {
        let v: Vec<&str> = r.split(", ").collect();
        task += &format!(
            "[[axis]]\njoint = \"j{k}\"\nstart = {}\nend = {}\nstep = {}\n",
            v[0], v[1], v[2]
        );
    }
    let task = f.write("task.toml", &task);
    let scene = std::sync::Arc::new(Scene::load(&task, &LoadOptions::default()).unwrap());
    assert_eq!(scene.shape(), vec![3, 3, 3, 2, 3, 3]);
    let engine = ReferenceEngine::new(scene.clone(), Variant::Corrected);
    let occupancy = cspace::sweep::sweep(&scene, &engine, &|_| {}, None).unwrap();
    let mut index = [0usize; 6];
    let mut scratch = engine.scratch();
    for &cell in &occupancy {
        let config: Vec<f64> = index
            .iter()
            .zip(scene.axes())
            .map(|(&i, a)| a.start + i as f64 * a.step)
            .collect();
        assert_eq!(
            cell,
            u8::from(engine.collides(&config, &mut scratch)),
            "{config:?}"
        );
        for k in (0..6).rev() {
            index[k] += 1;
            if index[k] < scene.axes()[k].count {
                break;
            }
            index[k] = 0;
        }
    }
    let hits = occupancy.iter().filter(|&&c| c == 1).count();
    assert!(
        hits > 0 && hits < occupancy.len(),
        "{hits} of {}",
        occupancy.len()
    );
}

/// A checkpoint piece copied over another piece's file of the same size is refused on
/// resumption, not taken for it: the resumed C-space is the same bytes as a fresh one.
#[test]
fn a_checkpoint_piece_under_another_pieces_name_is_not_resumed() {
    use cspace::scene::{LoadOptions, Scene};
    use cspace::{compute, ComputeOptions};
    let f = Fixture::new();
    let task = f.double_turret();
    let options = LoadOptions {
        steps: Some(vec![10.0]),
        ..LoadOptions::default()
    };
    let scene = std::sync::Arc::new(Scene::load(&task, &options).unwrap());
    let fresh = compute(&scene, &ComputeOptions::default(), &|_| {}).unwrap();
    let dir = f.path("ck");
    let with_checkpoint = ComputeOptions {
        checkpoint: Some(&dir),
        ..ComputeOptions::default()
    };
    compute(&scene, &with_checkpoint, &|_| {}).unwrap();
    // Two pieces of the same size, one with collisions and one without, swapped.
    let mut pieces: Vec<(std::path::PathBuf, Vec<u8>)> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| {
            let path = e.unwrap().path();
            let bytes = std::fs::read(&path).unwrap();
            (path, bytes)
        })
        .collect();
    pieces.sort();
    let (a, b) = pieces
        .iter()
        .enumerate()
        .find_map(|(i, (pa, a))| {
            pieces[i + 1..]
                .iter()
                .find(|(_, b)| b.len() == a.len() && b != a)
                .map(|(pb, _)| (pa.clone(), pb.clone()))
        })
        .expect("two pieces of one size");
    let (bytes_a, bytes_b) = (std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    std::fs::write(&a, &bytes_b).unwrap();
    std::fs::write(&b, &bytes_a).unwrap();
    let resumed = compute(&scene, &with_checkpoint, &|_| {}).unwrap();
    assert!(
        resumed.occupancy() == fresh.occupancy(),
        "the occupancy changed"
    );
    assert!(
        resumed.factors() == fresh.factors(),
        "a swapped piece was taken for the factor whose file it sat in"
    );
    let stats = resumed.meta().stats.as_ref().unwrap();
    assert_eq!(
        stats.resumed_factors.len(),
        scene.pairs().len() - 2,
        "every piece but the two swapped is resumed"
    );
}

/// A grid given by `--step` and the same grid written in the task compare as equal: the
/// file keeps the task's `end` (350 for a last value of 340 at 20°), which is not the grid.
#[test]
fn compare_takes_a_step_grid_for_the_same_grid_written_out() {
    let f = Fixture::new();
    let task = f.double_turret_at(10, 10);
    let text = std::fs::read_to_string(&task).unwrap();
    let written = f.write(
        "dt/written.toml",
        &text.replace("end = 350\nstep = 10", "end = 340\nstep = 20"),
    );
    assert_ne!(text, std::fs::read_to_string(&written).unwrap());
    let (a, b) = (f.path("a.npz"), f.path("b.npz"));
    run_ok(&["compute", s(&written), "--out", s(&a), "--quiet"]);
    run_ok(&[
        "compute",
        s(&task),
        "--step",
        "20,10,20,10",
        "--out",
        s(&b),
        "--quiet",
    ]);
    let out = run_ok(&["compare", s(&a), s(&b)]);
    assert!(out.contains("\n0 of "), "{out}");
    let other = f.path("c.npz");
    run_ok(&[
        "compute",
        s(&task),
        "--step",
        "10,10,20,10",
        "--out",
        s(&other),
        "--quiet",
    ]);
    let err = run_err(&["compare", s(&a), s(&other)]);
    assert!(err.contains("compare"), "{err}");
}
