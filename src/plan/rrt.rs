//! Rapidly-exploring random trees: RRT-Connect (Kuffner & LaValle 2000), two trees grown
//! toward each other, and RRT* (Karaman & Frazzoli 2011, the k-nearest form), one tree whose
//! parents and branches are rewired toward shorter paths.

use super::continuous::{
    distance, found, k_nearest, nearest, prepare, sample, steer, ContinuousOptions,
    ContinuousStatus, MotionSpace,
};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A tree, or a forest of trees grown together (RRT-Connect's goal side, one root per
/// goal): a root is its own parent.
struct Tree {
    nodes: Vec<Vec<f64>>,
    parents: Vec<usize>,
}

impl Tree {
    fn new(root: &[f64]) -> Self {
        Tree::forest(std::slice::from_ref(&root.to_vec()))
    }

    fn forest(roots: &[Vec<f64>]) -> Self {
        Tree {
            nodes: roots.to_vec(),
            parents: (0..roots.len()).collect(),
        }
    }

    fn add(&mut self, q: Vec<f64>, parent: usize) -> usize {
        self.nodes.push(q);
        self.parents.push(parent);
        self.nodes.len() - 1
    }

    /// The configurations from node `i`'s root to node `i`.
    fn branch(&self, mut i: usize) -> Vec<Vec<f64>> {
        let mut out = vec![self.nodes[i].clone()];
        while self.parents[i] != i {
            i = self.parents[i];
            out.push(self.nodes[i].clone());
        }
        out.reverse();
        out
    }

    fn nearest(&self, space: &dyn MotionSpace, q: &[f64]) -> usize {
        nearest(space.ranges(), self.nodes.iter().map(|n| n.as_slice()), q)
    }
}

enum Extend {
    Reached(usize),
    Advanced(usize),
    /// No step: the tree's nearest node was this far from the target.
    Trapped(f64),
}

/// One step of `tree` toward `q`.
fn extend(space: &dyn MotionSpace, tree: &mut Tree, q: &[f64], step: f64) -> Extend {
    let near = tree.nearest(space, q);
    let new = steer(space.ranges(), &tree.nodes[near], q, step);
    if !space.valid(&new) || !space.motion_valid(&tree.nodes[near], &new) {
        return Extend::Trapped(distance(space.ranges(), &tree.nodes[near], q));
    }
    let reached = new == q;
    let i = tree.add(new, near);
    if reached {
        Extend::Reached(i)
    } else {
        Extend::Advanced(i)
    }
}

/// RRT-Connect: a tree from the start and one from the goals (a forest, one root per goal);
/// each sample extends one tree and the other tries to reach the new node in steps, then
/// they swap roles. The path ends at the goal whose tree the start's met.
pub fn rrt_connect(
    space: &dyn MotionSpace,
    start: &[f64],
    goals: &[Vec<f64>],
    options: &ContinuousOptions,
) -> ContinuousStatus {
    let (start, goals) = match prepare(space, options, start, goals) {
        Ok(ends) => ends,
        Err(done) => return done,
    };
    let ranges = space.ranges();
    let mut rng = ChaCha8Rng::seed_from_u64(options.seed);
    let mut trees = [Tree::new(&start), Tree::forest(&goals)];
    let mut closest = nearest_goal(ranges, &start, &goals);
    for iteration in 1..=options.max_iterations {
        if options.past_deadline() || options.outrun() {
            return ContinuousStatus::LimitReached {
                iterations: iteration - 1,
                timed_out: options.past_deadline(),
                closest: Some(closest),
            };
        }
        let q = sample(ranges, &mut rng);
        let (a, b) = trees.split_at_mut(1);
        let (grow, other) = if iteration % 2 == 1 {
            (&mut a[0], &mut b[0])
        } else {
            (&mut b[0], &mut a[0])
        };
        let new = match extend(space, grow, &q, options.step) {
            Extend::Trapped(_) => continue,
            Extend::Reached(i) | Extend::Advanced(i) => i,
        };
        let target = grow.nodes[new].clone();
        loop {
            match extend(space, other, &target, options.step) {
                Extend::Advanced(_) => continue,
                Extend::Trapped(gap) => {
                    closest = closest.min(gap);
                    break;
                }
                Extend::Reached(j) => {
                    let (mut from_grow, from_other) = (grow.branch(new), other.branch(j));
                    let mut path = if iteration % 2 == 1 {
                        from_grow.extend(from_other.into_iter().rev().skip(1));
                        from_grow
                    } else {
                        let mut p = from_other;
                        p.extend(from_grow.drain(..).rev().skip(1));
                        p
                    };
                    path.dedup();
                    return found(space, path, iteration);
                }
            }
        }
    }
    ContinuousStatus::LimitReached {
        iterations: options.max_iterations,
        timed_out: false,
        closest: Some(closest),
    }
}

/// How far (task units) `q` is from the nearest of `goals`.
fn nearest_goal(ranges: &[super::Range], q: &[f64], goals: &[Vec<f64>]) -> f64 {
    goals
        .iter()
        .map(|g| distance(ranges, q, g))
        .fold(f64::INFINITY, f64::min)
}

/// RRT*: one tree from the start, a sample in twenty replaced by a goal (drawn from the
/// goals when there are several). The path ends at the goal it reaches cheapest. Each new node
/// takes the cheapest parent among its `k = 2e ln n` nearest neighbours and then offers
/// itself as a cheaper parent to them. After the first solution it keeps sampling for
/// `refine_iterations` more and returns the best path found.
pub fn rrt_star(
    space: &dyn MotionSpace,
    start: &[f64],
    goals: &[Vec<f64>],
    options: &ContinuousOptions,
) -> ContinuousStatus {
    let (start, goals) = match prepare(space, options, start, goals) {
        Ok(ends) => ends,
        Err(done) => return done,
    };
    let ranges = space.ranges();
    let mut rng = ChaCha8Rng::seed_from_u64(options.seed);
    let mut tree = Tree::new(&start);
    let mut costs = vec![0.0];
    let mut children: Vec<Vec<usize>> = vec![Vec::new()];
    // Nodes that reach a goal in one certified motion, with that motion's length and the
    // goal's index.
    let mut to_goal: Vec<(usize, f64, usize)> = Vec::new();
    let mut stop_at = options.max_iterations;
    let mut closest = nearest_goal(ranges, &start, &goals);
    let mut timed_out = false;
    for iteration in 1..=options.max_iterations {
        if iteration > stop_at {
            break;
        }
        if options.past_deadline() || options.outrun() {
            // A solution found stands; refining it stops here.
            (stop_at, timed_out) = (iteration - 1, options.past_deadline());
            break;
        }
        let q = if rng.random_range(0..20) == 0 {
            // One goal draws nothing more: the same samples as before goal sets.
            match goals.len() {
                1 => goals[0].clone(),
                n => goals[rng.random_range(0..n)].clone(),
            }
        } else {
            sample(ranges, &mut rng)
        };
        let near = tree.nearest(space, &q);
        let new = steer(ranges, &tree.nodes[near], &q, options.step);
        if !space.valid(&new) {
            continue;
        }
        let k = (2.0 * std::f64::consts::E * (tree.nodes.len() as f64).ln()).ceil() as usize;
        let neighbours: Vec<(f64, usize)> = k_nearest(
            ranges,
            tree.nodes.iter().map(|n| n.as_slice()),
            &new,
            k.max(1),
        )
        .into_iter()
        .filter(|(d, _)| *d <= options.step * 2.0)
        .collect();
        // Try parents cheapest first: the first certified motion is the best parent.
        let mut offers: Vec<(f64, usize, f64)> = neighbours
            .iter()
            .map(|&(d, i)| (costs[i] + d, i, d))
            .collect();
        offers.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
        if !offers.iter().any(|o| o.1 == near) {
            let d = distance(ranges, &tree.nodes[near], &new);
            offers.push((costs[near] + d, near, d));
        }
        let Some(&(cost, parent, _)) = offers
            .iter()
            .find(|o| space.motion_valid(&tree.nodes[o.1], &new))
        else {
            continue;
        };
        let i = tree.add(new.clone(), parent);
        costs.push(cost);
        children.push(Vec::new());
        children[parent].push(i);
        for &(d, j) in &neighbours {
            if j != parent && cost + d < costs[j] && space.motion_valid(&new, &tree.nodes[j]) {
                let change = cost + d - costs[j];
                let old = tree.parents[j];
                children[old].retain(|&c| c != j);
                children[i].push(j);
                tree.parents[j] = i;
                propagate(&children, &mut costs, j, change);
            }
        }
        for (g, goal) in goals.iter().enumerate() {
            let d = distance(ranges, &new, goal);
            closest = closest.min(d);
            if d <= options.step && space.motion_valid(&new, goal) {
                if to_goal.is_empty() {
                    stop_at = iteration.saturating_add(options.refine_iterations);
                }
                to_goal.push((i, d, g));
            }
        }
    }
    let best = to_goal
        .iter()
        .map(|&(i, d, g)| (costs[i] + d, i, g))
        .min_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)).then(x.2.cmp(&y.2)));
    let iterations = stop_at.min(options.max_iterations);
    match best {
        Some((_, i, g)) => {
            let mut path = tree.branch(i);
            path.push(goals[g].clone());
            path.dedup();
            found(space, path, iterations)
        }
        None => ContinuousStatus::LimitReached {
            iterations,
            timed_out,
            closest: Some(closest),
        },
    }
}

/// Adds `change` to the cost of node `root` and of everything below it.
fn propagate(children: &[Vec<usize>], costs: &mut [f64], root: usize, change: f64) {
    let mut stack = vec![root];
    while let Some(n) = stack.pop() {
        costs[n] += change;
        stack.extend(&children[n]);
    }
}

#[cfg(test)]
mod tests {
    use super::super::continuous::{path_length, toy::Walls};
    use super::super::prm;
    use super::*;

    type Planner =
        fn(&dyn MotionSpace, &[f64], &[Vec<f64>], &ContinuousOptions) -> ContinuousStatus;

    const PLANNERS: [(&str, Planner); 3] = [
        ("rrt-connect", rrt_connect),
        ("rrt-star", rrt_star),
        ("prm", prm),
    ];

    fn options(seed: u64) -> ContinuousOptions {
        ContinuousOptions {
            seed,
            max_iterations: 5_000,
            step: 1.0,
            ..ContinuousOptions::default()
        }
    }

    #[test]
    fn every_planner_goes_through_the_gap_with_valid_motions_only() {
        // A wall across the square with a gap 0.4 wide at y = 5.
        let space = Walls::new(vec![[4.8, 0.0, 5.2, 4.8], [4.8, 5.2, 5.2, 10.0]]);
        let (start, goal) = ([1.0, 1.0], [9.0, 9.0]);
        for (name, plan) in PLANNERS {
            let ContinuousStatus::Found { path, length, .. } =
                plan(&space, &start, &[goal.to_vec()], &options(7))
            else {
                panic!("{name} found no path");
            };
            assert_eq!(path.first().unwrap(), &start.to_vec(), "{name}");
            assert_eq!(path.last().unwrap(), &goal.to_vec(), "{name}");
            assert!(
                path.windows(2).all(|w| space.motion_valid(&w[0], &w[1])),
                "{name}"
            );
            // Through the gap: at least the distance via (5, 5).
            let via = 2.0 * (4.0f64.powi(2) * 2.0).sqrt();
            assert!(length >= via - 1e-9, "{name}: {length}");
            let (shorter, _) = super::super::shortcut(&space, &path, 100, 1, None);
            assert!(shorter.windows(2).all(|w| space.motion_valid(&w[0], &w[1])));
            assert!(path_length(&space.ranges, &shorter) <= length + 1e-12);
            // The same seed, the same path.
            assert_eq!(
                plan(&space, &start, &[goal.to_vec()], &options(7)),
                plan(&space, &start, &[goal.to_vec()], &options(7)),
                "{name}"
            );
        }
    }

    #[test]
    fn a_goal_set_ends_at_a_goal_the_planner_can_reach() {
        // The first goal is shut in a box; the second lies behind a wall with a gap.
        let space = Walls::new(vec![
            [7.0, 7.0, 9.5, 7.2],
            [7.0, 9.3, 9.5, 9.5],
            [7.0, 7.0, 7.2, 9.5],
            [9.3, 7.0, 9.5, 9.5],
            [4.8, 0.0, 5.2, 2.8],
            [4.8, 3.2, 5.2, 6.5],
        ]);
        let start = [1.0, 1.0];
        let goals = [vec![8.0, 8.0], vec![9.0, 1.0]];
        for (name, plan) in PLANNERS {
            let ContinuousStatus::Found { path, .. } = plan(&space, &start, &goals, &options(5))
            else {
                panic!("{name} found no path");
            };
            assert_eq!(path.last().unwrap(), &goals[1], "{name}");
            assert!(
                path.windows(2).all(|w| space.motion_valid(&w[0], &w[1])),
                "{name}"
            );
            // A goal of the set in a wall refuses the set; no goal at all too.
            let walled = [vec![9.0, 1.0], vec![5.0, 1.0]];
            assert_eq!(
                plan(&space, &start, &walled, &options(5)),
                ContinuousStatus::InvalidGoal,
                "{name}"
            );
            assert_eq!(
                plan(&space, &start, &[], &options(5)),
                ContinuousStatus::InvalidGoal,
                "{name}"
            );
            // A goal in straight sight is taken at once, whatever its place in the set.
            let sighted = [vec![8.0, 8.0], vec![1.0, 4.0]];
            let ContinuousStatus::Found { path, .. } = plan(&space, &start, &sighted, &options(5))
            else {
                panic!("{name} found no path");
            };
            assert_eq!(path, vec![start.to_vec(), sighted[1].clone()], "{name}");
        }
    }

    #[test]
    fn rrt_star_comes_close_to_the_shortest_path() {
        let space = Walls::new(vec![[4.0, 2.0, 6.0, 8.0]]);
        let (start, goal) = ([1.0, 5.0], [9.0, 5.0]);
        let length = |s: ContinuousStatus| match s {
            ContinuousStatus::Found { length, .. } => length,
            other => panic!("{other:?}"),
        };
        let star = length(rrt_star(&space, &start, &[goal.to_vec()], &options(3)));
        // Over the wall's corners (4, 8) and (6, 8).
        let optimum = 2.0 * (9.0f64 + 9.0).sqrt() + 2.0;
        assert!(
            star >= optimum - 1e-9 && star < optimum * 1.1,
            "rrt* {star} vs optimum {optimum}"
        );
    }

    #[test]
    fn an_enclosed_goal_exhausts_the_budget_and_a_blocked_start_is_reported() {
        let boxed = Walls::new(vec![
            [7.0, 7.0, 9.5, 7.2],
            [7.0, 9.3, 9.5, 9.5],
            [7.0, 7.0, 7.2, 9.5],
            [9.3, 7.0, 9.5, 9.5],
        ]);
        for (name, plan) in PLANNERS {
            let small = ContinuousOptions {
                max_iterations: 300,
                ..options(1)
            };
            assert!(
                matches!(
                    plan(&boxed, &[1.0, 1.0], &[vec![8.0, 8.0]], &small),
                    ContinuousStatus::LimitReached { .. }
                ),
                "{name}"
            );
            assert_eq!(
                plan(&boxed, &[7.1, 8.0], &[vec![1.0, 1.0]], &small),
                ContinuousStatus::InvalidStart,
                "{name}"
            );
            assert_eq!(
                plan(&boxed, &[1.0, 1.0], &[vec![11.0, 1.0]], &small),
                ContinuousStatus::InvalidGoal,
                "{name}"
            );
        }
    }
}
