//! The collision matrix as MoveIt's Setup Assistant computes it: which pairs of bodies need
//! no checking, and why. Pairs are adjacent (joined by a joint, links without geometry seen
//! through), colliding in the default pose (every joint at 0, or the nearest limit), colliding
//! in (nearly) every random sample of all movable joints, or in none. A pair "collides" when
//! its bodies come within the task's safe distance, the test every C-space of the task uses.
//! Samples are drawn from a seeded ChaCha8 stream before they are checked, so the answer is
//! the same on any number of threads.

use super::fast::FastEngine;
use crate::kinematics::JointKind;
use crate::scene::{Pair, Scene};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use std::sync::Arc;

/// Why a pair need not be checked, in MoveIt's words.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reason {
    /// Joined by a joint.
    Adjacent,
    /// In collision at the default pose.
    Default,
    /// In collision in at least the `always` fraction of the samples.
    Always,
    /// In collision in no sample.
    Never,
}

impl Reason {
    /// The SRDF's `reason` attribute.
    pub fn name(self) -> &'static str {
        match self {
            Reason::Adjacent => "Adjacent",
            Reason::Default => "Default",
            Reason::Always => "Always",
            Reason::Never => "Never",
        }
    }
}

/// Settings of [`collision_matrix`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MatrixOptions {
    /// Random configurations of all movable joints.
    pub samples: usize,
    /// The seed of their stream.
    pub seed: u64,
    /// The share of samples in collision from which a pair is "always" in collision.
    pub always: f64,
}

impl Default for MatrixOptions {
    fn default() -> Self {
        MatrixOptions {
            samples: 10_000,
            seed: 1,
            always: 0.95,
        }
    }
}

/// One pair that need not be checked: the two link names and why.
#[derive(Debug, Clone, PartialEq)]
pub struct DisabledPair {
    /// First link.
    pub a: String,
    /// Second link.
    pub b: String,
    /// Why.
    pub reason: Reason,
    /// The share of samples in which the pair collided.
    pub colliding: f64,
}

/// Every pair of the scene's bodies that need not be checked, in body order. The task's
/// own disables and SRDF are not consulted: this is what would go into a new SRDF.
///
/// Long because it runs the Setup Assistant's passes (adjacent, default, always, never) in
/// their order over one set of samples, each pass short.
pub fn collision_matrix(scene: &Scene, options: &MatrixOptions) -> Vec<DisabledPair> {
    let tree = scene.tree();
    let mut has_geometry = vec![false; tree.links.len()];
    for b in scene.bodies() {
        has_geometry[b.link] = true;
    }
    let adjacency = tree.adjacency(&has_geometry);
    let mut pairs = Vec::new();
    let mut adjacent = Vec::new();
    for a in 0..scene.bodies().len() {
        for b in a + 1..scene.bodies().len() {
            let (la, lb) = (scene.bodies()[a].link, scene.bodies()[b].link);
            if tree.adjacent(la, lb) || adjacency.adjacent(la, lb) {
                adjacent.push((a, b));
                continue;
            }
            let frame = tree.common_ancestor(la, lb);
            // The engine bounds motion over the task's axes on the pair's paths.
            let mut axes: Vec<usize> = tree
                .joints_between(la, lb)
                .iter()
                .filter_map(|&j| {
                    scene
                        .axis_joints()
                        .iter()
                        .position(|&k| k == tree.driver(j))
                })
                .collect();
            axes.sort_unstable();
            axes.dedup();
            pairs.push(Pair {
                a,
                b,
                axes,
                frame,
                path_a: tree.path_between(frame, la),
                path_b: tree.path_between(frame, lb),
                hash: String::new(),
            });
        }
    }
    let all = Arc::new(scene.with_pairs(pairs));
    let engine = FastEngine::new(all.clone());
    let default_pose = {
        let mut q: Vec<f64> = tree
            .joints
            .iter()
            .map(|j| match j.kind.limits() {
                Some((lo, hi)) => 0.0f64.clamp(lo, hi),
                None => 0.0,
            })
            .collect();
        tree.apply_mimics(&mut q);
        q
    };
    let mut rng = ChaCha8Rng::seed_from_u64(options.seed);
    let samples: Vec<Vec<f64>> = (0..options.samples)
        .map(|_| {
            let mut q: Vec<f64> = tree
                .joints
                .iter()
                .map(|j| match (j.kind, j.mimic) {
                    (_, Some(_)) | (JointKind::Fixed, _) => 0.0,
                    (JointKind::Continuous, _) => {
                        rng.random_range(-std::f64::consts::PI..std::f64::consts::PI)
                    }
                    (kind, _) => {
                        let (lo, hi) = kind.limits().expect("limited joints have limits");
                        if hi > lo {
                            rng.random_range(lo..hi)
                        } else {
                            lo
                        }
                    }
                })
                .collect();
            tree.apply_mimics(&mut q);
            q
        })
        .collect();
    let counts: Vec<usize> = (0..all.pairs().len())
        .into_par_iter()
        .map(|p| {
            samples
                .iter()
                .filter(|q| engine.pair_collides_at(p, q))
                .count()
        })
        .collect();
    let name = |i: usize| scene.bodies()[i].name.clone();
    let mut out: Vec<DisabledPair> = adjacent
        .into_iter()
        .map(|(a, b)| DisabledPair {
            a: name(a),
            b: name(b),
            reason: Reason::Adjacent,
            colliding: f64::NAN,
        })
        .collect();
    for (k, (p, &count)) in all.pairs().iter().zip(&counts).enumerate() {
        let share = count as f64 / options.samples.max(1) as f64;
        let reason = if engine.pair_collides_at(k, &default_pose) {
            Some(Reason::Default)
        } else if share >= options.always {
            Some(Reason::Always)
        } else if count == 0 {
            Some(Reason::Never)
        } else {
            None
        };
        if let Some(reason) = reason {
            out.push(DisabledPair {
                a: name(p.a),
                b: name(p.b),
                reason,
                colliding: share,
            });
        }
    }
    let order = |d: &DisabledPair| {
        let i = |n: &str| scene.bodies().iter().position(|b| b.name == n).unwrap_or(0);
        (i(&d.a), i(&d.b))
    };
    out.sort_by_key(order);
    out
}

/// The pairs as an SRDF document for `robot`.
pub fn srdf(robot: &str, pairs: &[DisabledPair], comment: &str) -> String {
    let mut out = format!(
        "<?xml version=\"1.0\"?>\n<!-- {} -->\n<robot name=\"{robot}\">\n",
        comment.replace("--", "-")
    );
    for p in pairs {
        out += &format!(
            "  <disable_collisions link1=\"{}\" link2=\"{}\" reason=\"{}\"/>\n",
            p.a,
            p.b,
            p.reason.name()
        );
    }
    out + "</robot>\n"
}
