//! The probabilistic roadmap (Kavraki et al. 1996).
//!
//! The roadmap grows in batches of free samples, each joined to its nearest neighbours by
//! certified motions, until start and goal share a component; then Dijkstra on the roadmap.
//! Validity and motion checks of a batch run in parallel; their results are collected in
//! sample order, so the roadmap does not depend on the thread count.

use super::continuous::{
    found, k_nearest, prepare, sample, ContinuousOptions, ContinuousStatus, MotionSpace,
};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// Samples drawn per batch.
const BATCH: usize = 64;

/// A probabilistic roadmap from `start` to the nearest on the roadmap of `goals`.
pub fn prm(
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
    let mut nodes: Vec<Vec<f64>> = Vec::new();
    let mut edges: Vec<Vec<(usize, f64)>> = Vec::new();
    let mut components = UnionFind::default();
    let mut drawn = 0;
    // The start is node 0, the goals nodes 1 to `goals.len()`.
    let goal_nodes = 1..=goals.len();
    let mut pending: Vec<Vec<f64>> = std::iter::once(start).chain(goals).collect();
    loop {
        for q in pending.drain(..) {
            let i = nodes.len();
            let candidates = k_nearest(
                ranges,
                nodes.iter().map(|n| n.as_slice()),
                &q,
                options.neighbours,
            );
            let free: Vec<bool> = candidates
                .par_iter()
                .map(|&(_, j)| space.motion_valid(&nodes[j], &q))
                .collect();
            nodes.push(q);
            edges.push(Vec::new());
            components.add();
            for (&(d, j), ok) in candidates.iter().zip(free) {
                if ok {
                    edges[i].push((j, d));
                    edges[j].push((i, d));
                    components.union(i, j);
                }
            }
        }
        let start_component = components.find(0);
        if goal_nodes
            .clone()
            .any(|g| components.find(g) == start_component)
        {
            return found(space, dijkstra(&nodes, &edges, 0, &goal_nodes), drawn);
        }
        let timed_out = options.past_deadline();
        if drawn >= options.max_iterations || timed_out || options.outrun() {
            return ContinuousStatus::LimitReached {
                iterations: drawn,
                timed_out,
                closest: None,
            };
        }
        let batch: Vec<Vec<f64>> = (0..BATCH.min(options.max_iterations - drawn))
            .map(|_| sample(ranges, &mut rng))
            .collect();
        drawn += batch.len();
        let free: Vec<bool> = batch.par_iter().map(|q| space.valid(q)).collect();
        pending = batch
            .into_iter()
            .zip(free)
            .filter_map(|(q, ok)| ok.then_some(q))
            .collect();
    }
}

#[derive(Default)]
struct UnionFind {
    parent: Vec<usize>,
}

impl UnionFind {
    fn add(&mut self) {
        self.parent.push(self.parent.len());
    }

    fn find(&mut self, mut i: usize) -> usize {
        while self.parent[i] != i {
            self.parent[i] = self.parent[self.parent[i]];
            i = self.parent[i];
        }
        i
    }

    fn union(&mut self, a: usize, b: usize) {
        let (a, b) = (self.find(a), self.find(b));
        self.parent[a.max(b)] = a.min(b);
    }
}

#[derive(PartialEq)]
struct Entry(f64, usize);

impl Eq for Entry {}

impl Ord for Entry {
    fn cmp(&self, other: &Self) -> Ordering {
        other.0.total_cmp(&self.0).then(other.1.cmp(&self.1))
    }
}

impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// The shortest roadmap path from `from` to the nearest node of `targets`, one of which
/// shares its component.
fn dijkstra(
    nodes: &[Vec<f64>],
    edges: &[Vec<(usize, f64)>],
    from: usize,
    targets: &std::ops::RangeInclusive<usize>,
) -> Vec<Vec<f64>> {
    let mut best = vec![f64::INFINITY; nodes.len()];
    let mut parent = vec![usize::MAX; nodes.len()];
    let mut heap = BinaryHeap::from([Entry(0.0, from)]);
    best[from] = 0.0;
    let mut to = from;
    while let Some(Entry(d, i)) = heap.pop() {
        if targets.contains(&i) {
            to = i;
            break;
        }
        if d > best[i] {
            continue;
        }
        for &(j, w) in &edges[i] {
            if d + w < best[j] {
                best[j] = d + w;
                parent[j] = i;
                heap.push(Entry(d + w, j));
            }
        }
    }
    let mut path = vec![nodes[to].clone()];
    let mut i = to;
    while i != from {
        i = parent[i];
        path.push(nodes[i].clone());
    }
    path.reverse();
    path
}
