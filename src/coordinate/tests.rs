use super::*;
use crate::collision::Method;

/// The coordination example with `arms` arms, at a coarse slot, written to a temporary
/// directory (kept as long as the result).
fn example(arms: usize, dt: f64) -> (tempfile::TempDir, Coordination) {
    let dir = tempfile::tempdir().unwrap();
    let files = crate::scene::example::write_coordination(dir.path(), arms).unwrap();
    let text = std::fs::read_to_string(&files.task)
        .unwrap()
        .replace("dt = 0.05", &format!("dt = {dt}"));
    std::fs::write(&files.task, text).unwrap();
    let c = Coordination::load(&files.task, &LoadOptions::default()).unwrap();
    (dir, c)
}

#[test]
fn the_factors_equal_a_cell_by_cell_evaluation_of_the_dense_grid() {
    // Three arms at a coarse slot: every cell of the 3-D grid decided by every body pair
    // at it, against the factors combined.
    let (_dir, c) = example(3, 0.4);
    let oracle = Oracle::new(c.scene.clone(), Method::Surface { solid: false });
    let space = space(&c, &oracle);
    let dense = space.dense_free().unwrap();
    let grid = crate::grid::GridShape::open(&space.slots);
    let checker = space::brute_force(&c, &oracle);
    let mut blocked = 0;
    for (i, &free) in dense.iter().enumerate() {
        let cell = grid.unflat(i);
        assert_eq!(free, !checker(&cell), "cell {cell:?}");
        blocked += usize::from(!free);
    }
    assert!(
        blocked > 0 && blocked < dense.len(),
        "{blocked} of {} blocked",
        dense.len()
    );
}

#[test]
fn the_schedule_moves_forward_waits_at_rest_and_its_replay_keeps_delta() {
    let (_dir, c) = example(3, 0.1);
    let oracle = Oracle::new(c.scene.clone(), Method::Surface { solid: false });
    let space = space(&c, &oracle);
    let ScheduleOutcome::Found(s) = schedule(&c, &space) else {
        panic!("no schedule");
    };
    // Not all at once (they would meet), nor longer than one after another.
    assert!(uncoordinated(&c, &space).is_err());
    let longest = c.robots.iter().map(|r| r.slots).max().unwrap();
    let total: usize = c.robots.iter().map(|r| r.slots).sum();
    assert!(s.positions.len() - 1 > longest && s.positions.len() - 1 <= total);
    for w in s.positions.windows(2) {
        assert!(
            w[0].iter().zip(&w[1]).all(|(a, b)| b == a || *b == a + 1),
            "{w:?}"
        );
        // A robot waits only at rest, at a waypoint: its own timing there is at rest, so
        // stopping and going on keeps its acceleration limits.
        for (k, r) in c.robots.iter().enumerate() {
            assert!(
                w[1][k] > w[0][k] || r.rests_at(w[0][k]),
                "robot {k} waits under way: {w:?}"
            );
        }
    }
    let clearance = verify_schedule(&c, &oracle, &s.rows(&c)).unwrap().unwrap();
    assert!(clearance.safe, "{clearance:?}");
    assert!(!interlocks(&c, &space, &s).is_empty());
}

#[test]
fn paths_that_end_in_each_other_s_way_are_infeasible_with_the_robots_named() {
    let (dir, _) = example(2, 0.2);
    // Both arms end pointing at the middle of the table: they can never both be there.
    for name in ["a", "b"] {
        std::fs::write(
            dir.path().join(format!("{name}.csv")),
            format!("{name}_shoulder,{name}_elbow\n-60,110\n0,0\n"),
        )
        .unwrap();
    }
    let c = Coordination::load(&dir.path().join("task.toml"), &LoadOptions::default()).unwrap();
    let oracle = Oracle::new(c.scene.clone(), Method::Surface { solid: false });
    let space = space(&c, &oracle);
    match schedule(&c, &space) {
        ScheduleOutcome::Infeasible { positions, blocked } => {
            assert!(!blocked.is_empty(), "{positions:?}");
            assert!(blocked.iter().any(|(_, by)| by.is_some()), "{blocked:?}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn the_schedule_has_as_few_slots_as_a_search_of_the_dense_grid_finds() {
    // Breadth first over every state of the dense grid, each slot's boxes decided cell by
    // cell by every body pair: the fewest slots, against the schedule's.
    let (_dir, c) = example(3, 0.12);
    let oracle = Oracle::new(c.scene.clone(), Method::Surface { solid: false });
    let space = space(&c, &oracle);
    let ScheduleOutcome::Found(s) = schedule(&c, &space) else {
        panic!("no schedule");
    };
    let brute = space::brute_force(&c, &oracle);
    let ends: Vec<usize> = space.slots.clone();
    let mut seen = std::collections::HashSet::new();
    let mut frontier = vec![vec![0usize; 3]];
    seen.insert(frontier[0].clone());
    let mut depth = 0;
    while !frontier.contains(&ends) {
        let mut next = Vec::new();
        for p in &frontier {
            for mask in 1u32..8 {
                // Within its path, and a robot between waypoints keeps moving.
                if (0..3).any(|k| {
                    let moving = mask & (1 << k) != 0;
                    (moving && p[k] == ends[k]) || (!moving && !c.robots[k].rests_at(p[k]))
                }) {
                    continue;
                }
                let to: Vec<usize> = (0..3)
                    .map(|k| p[k] + usize::from(mask & (1 << k) != 0))
                    .collect();
                if !brute(&slot_boxes(&space, p, mask)) && seen.insert(to.clone()) {
                    next.push(to);
                }
            }
        }
        assert!(!next.is_empty(), "the dense search finds no schedule");
        frontier = next;
        depth += 1;
    }
    assert_eq!(s.positions.len() - 1, depth);
}

#[test]
fn a_cell_called_free_is_free_at_every_sample_within_it() {
    let (_dir, c) = example(2, 0.2);
    let oracle = Oracle::new(c.scene.clone(), Method::Surface { solid: false });
    let space = space(&c, &oracle);
    let factor = space.factor(0, 1);
    let delta = c.scene.safe_distance();
    let mut checked = 0;
    for a in 0..space.slots[0] {
        for b in 0..space.slots[1] {
            if factor[a * space.slots[1] + b] == 1
                || space.alone[0][a] == 1
                || space.alone[1][b] == 1
            {
                continue;
            }
            for i in 0..=4 {
                for j in 0..=4 {
                    let times = [
                        c.robots[0].slot_time(a as f64 + i as f64 / 4.0),
                        c.robots[1].slot_time(b as f64 + j as f64 / 4.0),
                    ];
                    let config = c.config_at(&times);
                    let closest = oracle
                        .distances(&config)
                        .into_iter()
                        .fold(f64::INFINITY, f64::min);
                    assert!(closest > delta, "cell ({a}, {b}) at {times:?}: {closest}");
                    checked += 1;
                }
            }
        }
    }
    assert!(checked > 1000, "{checked}");
}

#[test]
fn prioritised_planning_gives_an_allowed_schedule_no_shorter_than_the_fewest() {
    let (_dir, c) = example(3, 0.1);
    let oracle = Oracle::new(c.scene.clone(), Method::Surface { solid: false });
    let space = space(&c, &oracle);
    let ScheduleOutcome::Found(best) = schedule(&c, &space) else {
        panic!("no schedule");
    };
    let s = prioritised(&c, &space).expect("a prioritised schedule");
    assert!(s.bound.is_infinite(), "no bound until a search gives one");
    assert_eq!(s.positions[0], vec![0; 3]);
    assert_eq!(s.positions[s.positions.len() - 1], space.slots);
    for w in s.positions.windows(2) {
        assert!(slot_allowed(&c, &space, &w[0], &w[1]), "{w:?}");
    }
    assert!(s.positions.len() >= best.positions.len());
    assert!(
        verify_schedule(&c, &oracle, &s.rows(&c))
            .unwrap()
            .unwrap()
            .safe
    );
}

/// `npz` rewritten with `edit` applied to its array `name` (u8 or u32 cells).
fn rewrite_npz(npz: &Path, edit: impl Fn(&str, &mut Vec<u64>)) {
    use ndarray::{ArrayD, IxDyn};
    let names = ndarray_npy::NpzReader::new(std::fs::File::open(npz).unwrap())
        .unwrap()
        .names()
        .unwrap();
    let mut reader = ndarray_npy::NpzReader::new(std::fs::File::open(npz).unwrap()).unwrap();
    let out = npz.with_extension("edited");
    let mut writer = ndarray_npy::NpzWriter::new(std::fs::File::create(&out).unwrap());
    for name in names {
        let key = name.trim_end_matches(".npy").to_string();
        macro_rules! pass {
            ($t:ty) => {
                if let Ok(a) = reader.by_name::<ndarray::OwnedRepr<$t>, IxDyn>(&name) {
                    let shape = a.shape().to_vec();
                    let mut values: Vec<u64> = a.iter().map(|&v| v as u64).collect();
                    edit(&key, &mut values);
                    let cells: Vec<$t> = values.iter().map(|&v| v as $t).collect();
                    writer
                        .add_array(
                            key.as_str(),
                            &ArrayD::from_shape_vec(IxDyn(&shape), cells).unwrap(),
                        )
                        .unwrap();
                    continue;
                }
            };
        }
        pass!(u8);
        pass!(u32);
        pass!(u64);
        let a: ArrayD<f64> = reader.by_name(&name).unwrap();
        writer.add_array(key.as_str(), &a).unwrap();
    }
    writer.finish().unwrap();
    std::fs::rename(out, npz).unwrap();
}

#[test]
fn a_plan_reads_back_as_written_and_an_altered_one_is_refused() {
    let (dir, c) = example(3, 0.2);
    let report = coordinate(&c).unwrap();
    let ScheduleOutcome::Found(s) = &report.outcome else {
        panic!("no schedule");
    };
    let plan = dir.path().join("plan");
    write_plan(&c, &report, s, &plan).unwrap();
    let (space, schedule) = read_plan(&c, &plan).unwrap();
    assert_eq!(schedule, *s);
    assert_eq!(
        (
            &space.slots,
            &space.alone,
            &space.pairs,
            &space.labels,
            space.unproven
        ),
        (
            &report.space.slots,
            &report.space.alone,
            &report.space.pairs,
            &report.space.labels,
            report.space.unproven
        )
    );
    let npz = plan.join(PLAN_FILE);
    let written = std::fs::read(&npz).unwrap();
    let refused = |edit: &dyn Fn(&str, &mut Vec<u64>), expect: &str| {
        std::fs::write(&npz, &written).unwrap();
        rewrite_npz(&npz, edit);
        let e = read_plan(&c, &plan).unwrap_err().to_string();
        assert!(e.contains(expect), "{expect}: {e}");
    };
    // A blocked cell the schedule passes near, freed without its label.
    let (a, b) = (0, 1);
    let slots_b = c.robots[b].slots;
    let cell = s
        .positions
        .iter()
        .flat_map(|p| {
            [p[a].saturating_sub(1), p[a], p[a] + 1]
                .into_iter()
                .map(move |x| (x, p[b]))
        })
        .map(|(x, y)| x.min(c.robots[a].slots - 1) * slots_b + y.min(slots_b - 1))
        .find(|&i| report.space.pairs[0].1[i] == 1)
        .expect("the schedule passes near a blocked cell of a and b");
    refused(
        &|name, v| {
            if name == "pair/a--b" {
                v[cell] = 0;
            }
        },
        "does not name the pair blocking",
    );
    refused(
        &|name, v| {
            if name == "pair/a--b" {
                v[cell] = 2
            }
        },
        "0 or 1",
    );
    // The schedule altered: a robot skipping a slot, then every cell on the schedule
    // blocked (labels too) so that its slots meet.
    refused(
        &|name, v| {
            if name == "schedule" {
                v[3 * 3] += 1;
            }
        },
        "is not allowed by the factors",
    );
    refused(
        &|name, v| {
            if name == "pair/a--b" || name == "labels/a--b" {
                v.iter_mut().for_each(|x| *x = 1);
            }
        },
        "is not allowed by the factors",
    );
    refused(
        &|name, v| {
            if name == "version" {
                v[0] = 9
            }
        },
        "version [9]",
    );
    refused(
        &|name, v| {
            if name == "inputs" {
                v[0] ^= 1
            }
        },
        "written for other inputs",
    );
    refused(
        &|name, v| {
            if name == "slots" {
                v[0] += 1
            }
        },
        "slots",
    );
}

#[test]
fn a_joint_axis_beside_the_paths_is_the_path_from_its_start_to_its_end() {
    // Arm c's shoulder as a joint axis (a turret slewing from -60 to 60 degrees, its elbow
    // held) against the same motion as a two-waypoint path file.
    let (dir, _) = example(3, 0.2);
    let task = dir.path().join("task.toml");
    let text = std::fs::read_to_string(&task)
        .unwrap()
        .replace("[coordination]", "[joints]\nc_elbow = 20\n\n[coordination]");
    let as_path = text.replace("\"c.csv\"", "\"turret.csv\"");
    std::fs::write(dir.path().join("turret.csv"), "c_shoulder\n-60\n60\n").unwrap();
    let as_joint = text.replace(
        "[[axis]]\npath = \"c.csv\"\n",
        "[[axis]]\njoint = \"c_shoulder\"\nstart = -60\nend = 60\n",
    );
    let load = |text: &str, name: &str| {
        let file = dir.path().join(name);
        std::fs::write(&file, text).unwrap();
        Coordination::load(&file, &LoadOptions::default()).unwrap()
    };
    let (by_path, by_joint) = (load(&as_path, "path.toml"), load(&as_joint, "joint.toml"));
    assert_eq!(by_joint.robots[2].name, "c_shoulder");
    assert_eq!(by_joint.robots[2].waypoints, by_path.robots[2].waypoints);
    assert_eq!(by_joint.robots[2].times, by_path.robots[2].times);
    let oracle = |c: &Coordination| Oracle::new(c.scene.clone(), Method::Surface { solid: false });
    let (a, b) = (
        space(&by_path, &oracle(&by_path)),
        space(&by_joint, &oracle(&by_joint)),
    );
    assert_eq!((&a.pairs, &a.alone), (&b.pairs, &b.alone));
    assert!(
        a.pairs.iter().any(|((_, r), f)| *r == 2 && f.contains(&1)),
        "the turret meets an arm"
    );
    assert_eq!(schedule(&by_path, &a), schedule(&by_joint, &b));
}
