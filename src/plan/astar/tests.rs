use super::*;

fn grid(shape: &[usize], wraps: &[bool], cells: &[u8]) -> Grid<'static> {
    Grid::dense(
        GridShape {
            counts: shape.to_vec(),
            wraps: wraps.to_vec(),
        },
        Box::leak(cells.to_vec().into_boxed_slice()),
    )
}

fn unit_time(n: usize) -> Cost {
    Cost::Time {
        steps: vec![2.0; n],
        speeds: vec![2.0; n],
    }
}

#[test]
fn the_seam_of_a_circular_axis_is_one_step() {
    let g = grid(&[10], &[true], &[0; 10]);
    let PlanStatus::Found { path, cost, .. } = astar(
        &g,
        &[0],
        &[9],
        Neighbourhood::Full,
        &unit_time(1),
        Limits::default(),
    ) else {
        panic!("no path");
    };
    assert_eq!(path, vec![vec![0], vec![9]]);
    assert_eq!(cost, 1.0);
    let open = grid(&[10], &[false], &[0; 10]);
    let PlanStatus::Found { path, .. } = astar(
        &open,
        &[0],
        &[9],
        Neighbourhood::Full,
        &unit_time(1),
        Limits::default(),
    ) else {
        panic!("no path");
    };
    assert_eq!(path.len(), 10);
}

#[test]
fn diagonal_steps_do_not_cut_corners() {
    // (0, 1) occupied: the diagonal (0, 0) -> (1, 1) would pass its corner.
    let g = grid(&[2, 2], &[false, false], &[0, 1, 0, 0]);
    let PlanStatus::Found { path, cost, .. } = astar(
        &g,
        &[0, 0],
        &[1, 1],
        Neighbourhood::Full,
        &unit_time(2),
        Limits::default(),
    ) else {
        panic!("no path");
    };
    assert_eq!(path, vec![vec![0, 0], vec![1, 0], vec![1, 1]]);
    assert_eq!(cost, 2.0);
    let free = grid(&[2, 2], &[false, false], &[0; 4]);
    let PlanStatus::Found { path, cost, .. } = astar(
        &free,
        &[0, 0],
        &[1, 1],
        Neighbourhood::Full,
        &unit_time(2),
        Limits::default(),
    ) else {
        panic!("no path");
    };
    assert_eq!(
        (path.len(), cost),
        (2, 1.0),
        "axes move together: one step, one second"
    );
    let PlanStatus::Found { cost, .. } = astar(
        &free,
        &[0, 0],
        &[1, 1],
        Neighbourhood::AxisAligned,
        &unit_time(2),
        Limits::default(),
    ) else {
        panic!("no path");
    };
    assert_eq!(cost, 2.0);
}

#[test]
fn an_enclosed_start_is_proven_infeasible_quickly() {
    let n = 200;
    let mut cells = vec![0u8; n * n];
    for i in 90..=110 {
        for j in [90, 110] {
            cells[i * n + j] = 1;
            cells[j * n + i] = 1;
        }
    }
    let g = grid(&[n, n], &[false, false], &cells);
    let status = astar(
        &g,
        &[100, 100],
        &[0, 0],
        Neighbourhood::Full,
        &unit_time(2),
        Limits::default(),
    );
    let PlanStatus::Infeasible { expanded } = status else {
        panic!("{status:?}");
    };
    assert_eq!(expanded, 19 * 19, "only the enclosure is searched");
    assert!(matches!(
        astar(
            &g,
            &[90, 90],
            &[0, 0],
            Neighbourhood::Full,
            &unit_time(2),
            Limits::default()
        ),
        PlanStatus::InvalidStart(_)
    ));
    assert!(matches!(
        astar(
            &g,
            &[0, 0],
            &[0, 200],
            Neighbourhood::Full,
            &unit_time(2),
            Limits::default()
        ),
        PlanStatus::InvalidGoal(_)
    ));
}

#[test]
fn two_plus_two_fails_where_the_full_search_succeeds() {
    // A wall across axis 0 in the section where axes 2 and 3 are at 0 only.
    let shape = [5, 5, 5, 5];
    let mut cells = vec![0u8; 625];
    for a1 in 0..5 {
        cells[((2 * 5 + a1) * 5) * 5] = 1;
    }
    let g = grid(&shape, &[false; 4], &cells);
    let (start, goal) = ([0, 0, 0, 0], [4, 4, 4, 4]);
    let cost = unit_time(4);
    let groups = [vec![0, 1], vec![2, 3]];
    assert!(matches!(
        decomposed(
            &g,
            &groups,
            &start,
            &goal,
            Neighbourhood::Full,
            &cost,
            Limits::default()
        ),
        PlanStatus::Infeasible { .. }
    ));
    let PlanStatus::Found { path, cost: c, .. } = astar(
        &g,
        &start,
        &goal,
        Neighbourhood::Full,
        &cost,
        Limits::default(),
    ) else {
        panic!("the full search must find a way round");
    };
    assert!(path.iter().all(|p| g.free(p)));
    assert_eq!(c, 4.0);
    // With the other order the wall is never met.
    let reversed = [vec![2, 3], vec![0, 1]];
    let PlanStatus::Found { path, cost, .. } = decomposed(
        &g,
        &reversed,
        &start,
        &goal,
        Neighbourhood::Full,
        &unit_time(4),
        Limits::default(),
    ) else {
        panic!("the reversed order should succeed");
    };
    assert_eq!((path.len(), cost), (9, 8.0));
}

/// The time cost lets axes that do not set a step's time move for free; ties in time go to
/// the shorter motion, so no axis moves without need (a Kinova plan once swung joints 2 and
/// 3 out to their limits and back). An obstacle makes the detour tempting: the way round it
/// on axis 0 alone takes as long as a way through axes 1 and 2.
#[test]
fn ties_in_time_go_to_the_shorter_motion() {
    let shape = [9, 9, 9];
    let mut cells = vec![0u8; 729];
    // A wall across axis 0 at 4, open only where axis 1 is 8 or axis 2 is 0.
    for a1 in 0..9 {
        for a2 in 0..9 {
            if a1 != 8 && a2 != 0 {
                cells[(4 * 9 + a1) * 9 + a2] = 1;
            }
        }
    }
    let g = grid(&shape, &[false; 3], &cells);
    // Axis 0 is slow: each of its steps takes 4 s, the others' 1 s.
    let cost = Cost::Time {
        steps: vec![1.0; 3],
        speeds: vec![0.25, 1.0, 1.0],
    };
    let (start, goal) = ([0, 4, 0], [8, 4, 0]);
    let PlanStatus::Found {
        path, cost: time, ..
    } = astar(
        &g,
        &start,
        &goal,
        Neighbourhood::Full,
        &cost,
        Limits::default(),
    )
    else {
        panic!("a path along axis 0 is open at axis 2 = 0");
    };
    assert_eq!(time, 32.0);
    assert!(
        path.iter().all(|p| p[1] == 4 && p[2] == 0),
        "axes 1 and 2 moved without need: {path:?}"
    );
}

#[test]
fn the_limit_is_reported() {
    let g = grid(&[50, 50], &[false, false], &[0; 2500]);
    assert!(matches!(
        astar(
            &g,
            &[0, 0],
            &[49, 49],
            Neighbourhood::AxisAligned,
            &Cost::Euclidean {
                steps: vec![1.0, 1.0]
            },
            Limits {
                cells: Some(10),
                ..Limits::default()
            }
        ),
        PlanStatus::LimitReached { expanded: 10 }
    ));
    assert_eq!(
        astar(
            &g,
            &[0, 0],
            &[49, 49],
            Neighbourhood::AxisAligned,
            &Cost::Euclidean {
                steps: vec![1.0, 1.0]
            },
            Limits {
                bytes: Some(1000),
                ..Limits::default()
            }
        ),
        PlanStatus::TooLarge {
            bytes: search_bytes(2500, 2, Neighbourhood::AxisAligned)
        }
    );
}

/// Dijkstra over every cell with the moves, the corner rule and the step costs written
/// out again from their definitions: the optimal cost A* must match.
fn brute_force_cost(
    shape: &[usize],
    wraps: &[bool],
    cells: &[u8],
    start: &[usize],
    goal: &[usize],
    full: bool,
    steps: &[f64],
) -> Option<f64> {
    let n = shape.len();
    let flat = |i: &[usize]| i.iter().zip(shape).fold(0, |f, (&i, &s)| f * s + i);
    let unflat = |mut f: usize| {
        let mut i = vec![0; n];
        for k in (0..n).rev() {
            i[k] = f % shape[k];
            f /= shape[k];
        }
        i
    };
    let moved = |i: &[usize], d: &[i64], axes: &[usize]| -> Option<Vec<usize>> {
        let mut out = i.to_vec();
        for &k in axes {
            let v = i[k] as i64 + d[k];
            let len = shape[k] as i64;
            out[k] = if wraps[k] {
                v.rem_euclid(len) as usize
            } else if (0..len).contains(&v) {
                v as usize
            } else {
                return None;
            };
        }
        Some(out)
    };
    let moves: Vec<Vec<i64>> = (0..3usize.pow(n as u32))
        .map(|c| {
            (0..n)
                .map(|k| (c / 3usize.pow(k as u32) % 3) as i64 - 1)
                .collect()
        })
        .filter(|d: &Vec<i64>| {
            let moving = d.iter().filter(|&&v| v != 0).count();
            moving > 0 && (full || moving == 1)
        })
        .collect();
    let mut best = vec![f64::INFINITY; cells.len()];
    let mut done = vec![false; cells.len()];
    best[flat(start)] = 0.0;
    loop {
        let c = (0..cells.len())
            .filter(|&c| !done[c] && best[c].is_finite())
            .min_by(|&a, &b| best[a].total_cmp(&best[b]))?;
        if c == flat(goal) {
            return Some(best[c]);
        }
        done[c] = true;
        let i = unflat(c);
        for d in &moves {
            let axes: Vec<usize> = (0..n).filter(|&k| d[k] != 0).collect();
            let Some(next) = moved(&i, d, &axes) else {
                continue;
            };
            let corners_free = (1..(1usize << axes.len()) - 1).all(|subset| {
                let some: Vec<usize> = axes
                    .iter()
                    .enumerate()
                    .filter(|(b, _)| subset & (1 << b) != 0)
                    .map(|(_, &k)| k)
                    .collect();
                moved(&i, d, &some).is_some_and(|m| cells[flat(&m)] == 0)
            });
            if cells[flat(&next)] != 0 || !corners_free {
                continue;
            }
            let step: f64 = axes.iter().map(|&k| steps[k].powi(2)).sum::<f64>().sqrt();
            let f = flat(&next);
            best[f] = best[f].min(best[c] + step);
        }
    }
}

#[test]
fn many_axes_match_a_brute_force_search() {
    use rand::{RngExt, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let shapes: [&[usize]; 4] = [&[3, 3, 3, 3, 3], &[2, 3, 2, 3, 2, 3], &[3; 6], &[2; 7]];
    let mut found = 0;
    for shape in shapes {
        let n = shape.len();
        for trial in 0..6 {
            let total: usize = shape.iter().product();
            let mut cells: Vec<u8> = (0..total).map(|_| u8::from(rng.random_bool(0.3))).collect();
            let wraps: Vec<bool> = (0..n).map(|k| k == trial % n && shape[k] > 2).collect();
            let (start, goal) = (vec![0; n], shape.iter().map(|s| s - 1).collect::<Vec<_>>());
            cells[0] = 0;
            cells[total - 1] = 0;
            let steps: Vec<f64> = (0..n).map(|k| 1.0 + k as f64 * 0.25).collect();
            let g = grid(shape, &wraps, &cells);
            for (neighbourhood, full) in [
                (Neighbourhood::Full, true),
                (Neighbourhood::AxisAligned, false),
            ] {
                let expected = brute_force_cost(shape, &wraps, &cells, &start, &goal, full, &steps);
                let cost = Cost::Euclidean {
                    steps: steps.clone(),
                };
                let got = astar(&g, &start, &goal, neighbourhood, &cost, Limits::default());
                match (got, expected) {
                    (PlanStatus::Found { path, cost, .. }, Some(e)) => {
                        assert!((cost - e).abs() < 1e-4, "{shape:?} {full}: {cost} vs {e}");
                        assert!(path.iter().all(|p| g.free(p)));
                        assert_eq!(
                            (path[0].clone(), path.last().cloned()),
                            (start.clone(), Some(goal.clone()))
                        );
                        found += 1;
                    }
                    (PlanStatus::Infeasible { .. }, None) => {}
                    (got, e) => panic!("{shape:?} full={full}: {got:?} vs brute force {e:?}"),
                }
            }
        }
    }
    assert!(
        found >= 10,
        "too few solvable grids ({found}) to test anything"
    );
}

#[test]
fn neighbourhoods_too_large_to_list_are_refused() {
    let shape = vec![1; 41];
    let cells = vec![0u8; 1];
    let g = grid(&shape, &[false; 41], &cells);
    let start = vec![0; 41];
    let status = astar(
        &g,
        &start,
        &start,
        Neighbourhood::Full,
        &Cost::Euclidean {
            steps: vec![1.0; 41],
        },
        Limits::default(),
    );
    assert!(matches!(status, PlanStatus::TooLarge { .. }), "{status:?}");
}
