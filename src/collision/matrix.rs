//! The collision matrix of a robot's SRDF: which pairs of bodies need no checking, each with
//! the evidence for it. Pairs are adjacent (joined by a joint, links without geometry seen
//! through); colliding in (nearly) every random sample of all movable joints, at the default
//! pose (every joint at 0, or the nearest limit) or not; or colliding in none of at least
//! [`MIN_SAMPLES`] samples, which bounds the share of the joint space where they collide
//! ([`never_bound`]). A pair "collides" when its bodies come within the task's safe
//! distance, the test every C-space of the task uses.
//!
//! Where MoveIt's Setup Assistant disables every pair colliding at the default pose, a pair
//! here is disabled for it only when it also collides in the `always` share of the samples:
//! on arms whose default pose is a fold at the limits (the Kinova's, the Z1's), pairs such
//! as a hand against its forearm collide there and are free in most of the workspace, and
//! disabling them would show their collisions as free. Those pairs are kept checked and
//! reported ([`Matrix::kept_default`]). Pairs with the task's `[[obstacle]]` entries are left
//! out unless asked for: an SRDF describes the robot, and an obstacle that moves would make
//! them stale. Samples are drawn from a seeded ChaCha8 stream before they are checked, so
//! the answer is the same on any number of threads.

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
    /// In collision at the default pose, and in at least the `always` share of the samples.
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

/// The fewest samples a matrix is computed from: with none of 1,000 in collision, a pair's
/// colliding share is below 0.3% at 95% confidence; with fewer, "never" says too little
/// (with one sample every pair that is free at that sample would be disabled).
pub const MIN_SAMPLES: usize = 1000;

/// The most samples: each is a check of every pair.
pub const MAX_SAMPLES: usize = 10_000_000;

/// The confidence of the bound [`never_bound`] states.
pub const CONFIDENCE: f64 = 0.95;

/// The share of the joint space below which a pair colliding in none of `samples` uniform
/// samples collides, at [`CONFIDENCE`]: the share `p` at which no collision in `samples`
/// draws has probability `1 - CONFIDENCE`, `1 - (1 - CONFIDENCE)^(1/samples)` (about
/// 3 / samples, the rule of three).
pub fn never_bound(samples: usize) -> f64 {
    1.0 - (1.0 - CONFIDENCE).powf(1.0 / samples.max(1) as f64)
}

/// Settings of [`collision_matrix`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MatrixOptions {
    /// Random configurations of all movable joints, at least [`MIN_SAMPLES`].
    pub samples: usize,
    /// The seed of their stream.
    pub seed: u64,
    /// The share of samples in collision from which a pair is "always" in collision (and
    /// from which a pair colliding at the default pose is disabled).
    pub always: f64,
    /// Whether pairs with the task's `[[obstacle]]` entries are judged too.
    pub obstacles: bool,
}

impl Default for MatrixOptions {
    fn default() -> Self {
        MatrixOptions {
            samples: 10_000,
            seed: 1,
            always: 0.95,
            obstacles: false,
        }
    }
}

impl MatrixOptions {
    /// Refuses fewer than [`MIN_SAMPLES`] or more than [`MAX_SAMPLES`] samples, and an
    /// `always` share outside (0, 1].
    pub fn check(&self) -> crate::Result<()> {
        if !(MIN_SAMPLES..=MAX_SAMPLES).contains(&self.samples) {
            return Err(crate::Setting::Samples.refuse(format!(
                "{}: give {MIN_SAMPLES} to {MAX_SAMPLES} (with none of N samples colliding, a \
                 pair collides in less than 3/N of the joint space at 95% confidence; fewer say \
                 too little)",
                self.samples
            )));
        }
        if !(self.always.is_finite() && self.always > 0.0 && self.always <= 1.0) {
            return Err(
                crate::Setting::Always.refuse(format!("{}: give a share in (0, 1]", self.always))
            );
        }
        Ok(())
    }
}

/// One pair of bodies and what the samples said of it.
#[derive(Debug, Clone, PartialEq)]
pub struct DisabledPair {
    /// First link.
    pub a: String,
    /// Second link.
    pub b: String,
    /// Why it need not be checked.
    pub reason: Reason,
    /// Samples in which the pair collided (0 for adjacent pairs, which are not sampled).
    pub colliding: usize,
    /// Samples drawn.
    pub samples: usize,
}

impl DisabledPair {
    /// The share of samples in which the pair collided.
    pub fn share(&self) -> f64 {
        self.colliding as f64 / self.samples.max(1) as f64
    }

    /// The evidence for disabling the pair, in words (the SRDF's comment on it).
    pub fn evidence(&self) -> String {
        let (n, pct) = (self.samples, 100.0 * self.share());
        match self.reason {
            Reason::Adjacent => "joined by a joint".into(),
            Reason::Default => format!(
                "colliding at the default pose and in {} of {n} samples ({pct:.1}%)",
                self.colliding
            ),
            Reason::Always => format!(
                "colliding in {} of {n} samples ({pct:.1}%)",
                self.colliding
            ),
            Reason::Never => format!(
                "colliding in none of {n} samples: in less than {:.3}% of the joint space at {:.0}% confidence",
                100.0 * never_bound(n),
                100.0 * CONFIDENCE
            ),
        }
    }
}

/// The collision matrix: the pairs disabled, and what was judged and kept.
#[derive(Debug, Clone, PartialEq)]
pub struct Matrix {
    /// The pairs that need no checking, in body order.
    pub disabled: Vec<DisabledPair>,
    /// Pairs colliding at the default pose but free in more than `1 - always` of the
    /// samples, kept checked (their `reason` is [`Reason::Default`], their counts the
    /// samples').
    pub kept_default: Vec<DisabledPair>,
    /// Pairs of bodies of which one is an obstacle, left out (not judged).
    pub obstacle_pairs: usize,
    /// Every pair of bodies.
    pub pairs: usize,
}

/// Every pair of the scene's bodies that need not be checked, in body order. The task's
/// own disables and SRDF are not consulted: this is what would go into a new SRDF. Refuses
/// options [`MatrixOptions::check`] refuses.
///
/// Long because it runs the passes (adjacent, then default, always and never over one set of
/// samples) in their order, each pass short.
pub fn collision_matrix(scene: &Scene, options: &MatrixOptions) -> crate::Result<Matrix> {
    options.check()?;
    let tree = scene.tree();
    let mut has_geometry = vec![false; tree.links.len()];
    for b in scene.bodies() {
        has_geometry[b.link] = true;
    }
    let adjacency = tree.adjacency(&has_geometry);
    let mut pairs = Vec::new();
    let mut adjacent = Vec::new();
    let mut obstacle_pairs = 0;
    let bodies = scene.bodies().len();
    for a in 0..bodies {
        for b in a + 1..bodies {
            if !options.obstacles && (scene.is_obstacle(a) || scene.is_obstacle(b)) {
                obstacle_pairs += 1;
                continue;
            }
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
    let mut disabled: Vec<DisabledPair> = adjacent
        .into_iter()
        .map(|(a, b)| DisabledPair {
            a: name(a),
            b: name(b),
            reason: Reason::Adjacent,
            colliding: 0,
            samples: options.samples,
        })
        .collect();
    let mut kept_default = Vec::new();
    for (k, (p, &count)) in all.pairs().iter().zip(&counts).enumerate() {
        let share = count as f64 / options.samples as f64;
        let at_default = engine.pair_collides_at(k, &default_pose);
        let judged = |reason| DisabledPair {
            a: name(p.a),
            b: name(p.b),
            reason,
            colliding: count,
            samples: options.samples,
        };
        if at_default && share < options.always {
            kept_default.push(judged(Reason::Default));
        } else if at_default {
            disabled.push(judged(Reason::Default));
        } else if share >= options.always {
            disabled.push(judged(Reason::Always));
        } else if count == 0 {
            disabled.push(judged(Reason::Never));
        }
    }
    let index = |n: &str| scene.bodies().iter().position(|b| b.name == n).unwrap_or(0);
    disabled.sort_by_key(|d| (index(&d.a), index(&d.b)));
    Ok(Matrix {
        disabled,
        kept_default,
        obstacle_pairs,
        pairs: bodies * bodies.saturating_sub(1) / 2,
    })
}

/// The disabled pairs as an SRDF document for `robot`, each with its evidence in a comment.
pub fn srdf(robot: &str, matrix: &Matrix, comment: &str) -> String {
    // An XML comment may not hold "--".
    let safe = |text: &str| text.replace("--", "-");
    let mut out = format!(
        "<?xml version=\"1.0\"?>\n<!-- {} -->\n<robot name=\"{}\">\n",
        safe(comment),
        xml_escape(robot)
    );
    for p in &matrix.disabled {
        out += &format!(
            "  <!-- {} -->\n  <disable_collisions link1=\"{}\" link2=\"{}\" reason=\"{}\"/>\n",
            safe(&p.evidence()),
            xml_escape(&p.a),
            xml_escape(&p.b),
            p.reason.name()
        );
    }
    for p in &matrix.kept_default {
        out += &format!(
            "  <!-- kept checked: {} and {} collide at the default pose but are free in {:.1}% of {} samples -->\n",
            safe(&p.a),
            safe(&p.b),
            100.0 * (1.0 - p.share()),
            p.samples
        );
    }
    out + "</robot>\n"
}

fn xml_escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('"', "&quot;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}
