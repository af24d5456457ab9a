//! Verification: a path replayed at fine resolution with an exact distance, reporting the
//! smallest clearance met, where, and between which pair; and [`Certifier`], which proves
//! whole straight motions free for the continuous planners.
//!
//! A grid path is only as safe as the grid: between two free cells a body can dip below
//! delta. Replaying the straight motions between the path's configurations at a fine step
//! shows what the motion really does.

mod motion;

pub use motion::{axis_ranges, Certifier, MOTION_FLOOR};

use crate::collision::FastEngine;
use crate::geometry::Primitive;
use crate::scene::Scene;
use crate::Method;
use rayon::prelude::*;

/// The smallest clearance along a path.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Clearance {
    /// The smallest distance met (m).
    pub distance: f64,
    /// Where: the configuration (task units).
    pub config: Vec<f64>,
    /// Where: the position along the path, in path segments (2.5 = halfway along the third).
    pub along: f64,
    /// First body of the closest pair.
    pub a: String,
    /// Second body.
    pub b: String,
    /// Configurations checked.
    pub samples: usize,
    /// Whether no sample collides (the clearance stays above the safe distance, and with
    /// `solid` no body is inside another).
    pub safe: bool,
}

/// Replays `path` (configurations in task units) with each motion between neighbours cut
/// into pieces no longer than `resolution[k]` (task units) on any axis `k`, and measures
/// every checked pair's exact distance by `method` at every piece's end.
pub fn verify(
    scene: &Scene,
    path: &[Vec<f64>],
    resolution: &[f64],
    method: Method,
) -> Option<Clearance> {
    let mut samples: Vec<(f64, Vec<f64>)> = Vec::new();
    for (k, w) in path.windows(2).enumerate() {
        // A circular axis moves the short way round: 358 to 0 is one step across the seam.
        let moves: Vec<f64> = w[0]
            .iter()
            .zip(&w[1])
            .zip(&scene.axes)
            .map(|((a, b), axis)| {
                let d = b - a;
                if axis.wraps {
                    let period = axis.count as f64 * axis.step;
                    (d + period / 2.0).rem_euclid(period) - period / 2.0
                } else {
                    d
                }
            })
            .collect();
        let pieces = moves
            .iter()
            .zip(resolution)
            .map(|(d, r)| (d.abs() / r).ceil() as usize)
            .max()
            .unwrap_or(0)
            .max(1);
        for p in 0..pieces {
            let t = p as f64 / pieces as f64;
            let config = w[0]
                .iter()
                .zip(&moves)
                .zip(&scene.axes)
                .map(|((a, d), axis)| {
                    let v = a + d * t;
                    if axis.wraps {
                        axis.start + (v - axis.start).rem_euclid(axis.count as f64 * axis.step)
                    } else {
                        v
                    }
                })
                .collect();
            samples.push((k as f64 + t, config));
        }
    }
    if let Some(last) = path.last() {
        samples.push(((path.len() - 1) as f64, last.clone()));
    }
    let measured = match method {
        Method::Surface { solid } => measure(&FastEngine::surface(scene, solid), &samples),
        Method::PointCloud => measure(&FastEngine::new(scene), &samples),
    };
    let measured = measured?;
    let collided = measured.iter().any(|m| m.5);
    let (distance, along, config, a, b, _) = measured
        .into_iter()
        .min_by(|x, y| x.0.total_cmp(&y.0).then(x.1.total_cmp(&y.1)))?;
    Some(Clearance {
        safe: !collided,
        distance,
        config,
        along,
        a,
        b,
        samples: samples.len(),
    })
}

/// Per sample: the closest pair's distance, where, which pair, and whether any pair collides.
type Measured = (f64, f64, Vec<f64>, String, String, bool);

/// Exact distances from the fast engine's trees (point clouds or surfaces): the same
/// distances as a brute-force search over all point or triangle pairs, found by branch and
/// bound.
fn measure<P: Primitive>(
    engine: &FastEngine<P>,
    samples: &[(f64, Vec<f64>)],
) -> Option<Vec<Measured>> {
    let scene = engine.scene();
    samples
        .par_iter()
        .map(|(along, config)| {
            let mut q = Vec::new();
            let pairs: Vec<(f64, usize)> = (0..scene.pairs.len())
                .map(|p| (engine.pair_distance(p, config, &mut q), p))
                .collect();
            let collision = pairs.iter().any(|(d, _)| *d <= scene.safe_distance);
            let (distance, p) = pairs
                .into_iter()
                .min_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)))?;
            let pair = &scene.pairs[p];
            Some((
                distance,
                *along,
                config.clone(),
                scene.bodies[pair.a].name.clone(),
                scene.bodies[pair.b].name.clone(),
                collision,
            ))
        })
        .collect()
}
