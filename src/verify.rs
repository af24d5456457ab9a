//! Verification: a path replayed at fine resolution with an exact distance, reporting the
//! smallest clearance met, where, and between which pair.
//!
//! A grid path is only as safe as the grid: between two free cells a body can dip below
//! delta. Replaying the straight motions between the path's configurations at a fine step
//! shows what the motion really does.

use crate::collision::{PairReport, QueryReport, SurfaceReference};
use crate::geometry::PointTree;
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
/// into pieces no longer than `resolution` (task units) on any axis, and measures every
/// checked pair's distance by `method` at every piece's end.
pub fn verify(
    scene: &Scene,
    path: &[Vec<f64>],
    resolution: f64,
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
        let span = moves.iter().map(|d| d.abs()).fold(0.0, f64::max);
        let pieces = ((span / resolution).ceil() as usize).max(1);
        for p in 0..pieces {
            let t = p as f64 / pieces as f64;
            let config = w[0].iter().zip(&moves).map(|(a, d)| a + d * t).collect();
            samples.push((k as f64 + t, config));
        }
    }
    if let Some(last) = path.last() {
        samples.push(((path.len() - 1) as f64, last.clone()));
    }
    let surface = match method {
        Method::Surface { solid } => Some(SurfaceReference::new(scene, solid)),
        Method::PointCloud => None,
    };
    // Point-cloud distances from the fast engine's trees: exact (in the second body's frame)
    // and some fifty times quicker than the reference's chunked search.
    let trees: Vec<PointTree> = match method {
        Method::PointCloud => scene
            .bodies
            .iter()
            .map(|b| PointTree::new(&b.points))
            .collect(),
        Method::Surface { .. } => Vec::new(),
    };
    let query = |config: &[f64]| -> QueryReport {
        if let Some(engine) = &surface {
            return engine.query(config);
        }
        let mut q = Vec::new();
        scene.joint_values(config, &mut q);
        let pairs: Vec<PairReport> = scene
            .pairs
            .iter()
            .map(|p| {
                let (pose_a, pose_b) = (
                    scene.tree.pose_along(&p.path_a, &q),
                    scene.tree.pose_along(&p.path_b, &q),
                );
                let distance = trees[p.a].min_distance(&trees[p.b], &(pose_b.inverse() * pose_a));
                PairReport {
                    a: scene.bodies[p.a].name.clone(),
                    b: scene.bodies[p.b].name.clone(),
                    distance,
                    collision: distance <= scene.safe_distance,
                }
            })
            .collect();
        QueryReport {
            config: config.to_vec(),
            collision: pairs.iter().any(|p| p.collision),
            pairs,
        }
    };
    let measured: Vec<_> = samples
        .par_iter()
        .map(|(along, config)| {
            let report = query(config);
            let collision = report.collision;
            let pair = report
                .pairs
                .into_iter()
                .min_by(|x, y| x.distance.total_cmp(&y.distance))?;
            Some((
                pair.distance,
                *along,
                config.clone(),
                pair.a,
                pair.b,
                collision,
            ))
        })
        .collect::<Option<Vec<_>>>()?;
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
