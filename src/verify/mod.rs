//! Verification: a path replayed at fine resolution with an exact distance, reporting the
//! smallest clearance met, where, and between which pair; and [`Certifier`], which proves
//! whole straight motions free for the continuous planners.
//!
//! A grid path is only as safe as the grid: between two free cells a body can dip below
//! delta. Replaying the straight motions between the path's configurations at a fine step
//! shows what the motion really does.

mod motion;

pub use motion::{axis_ranges, Certifier};

use crate::collision::{Method, Oracle};
use crate::plan::interpolate;
use crate::scene::Scene;
use crate::{Error, Result};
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

/// Every checked pair's distance along a replayed path.
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    /// Per sample, the position along the path in path segments.
    pub along: Vec<f64>,
    /// Per sample, the configuration (task units; circular axes within their range).
    pub configs: Vec<Vec<f64>>,
    /// The pairs, `(a, b)`, in the scene's pair order.
    pub pairs: Vec<(String, String)>,
    /// Per sample, per pair, the exact distance (m); 0 for a body inside another (`solid`).
    pub distances: Vec<Vec<f64>>,
}

/// Refuses a replay of more than this many pair distances (samples times pairs): some
/// 400 MB of distances, and hours of exact checks.
pub const MAX_TRACE_DISTANCES: u64 = 50_000_000;

/// How many samples [`trace`] takes along `path` at `resolution`, saturating at `u64::MAX`.
pub fn trace_samples(scene: &Scene, path: &[Vec<f64>], resolution: &[f64]) -> u64 {
    let ranges = axis_ranges(scene.axes());
    path.windows(2)
        .map(|w| pieces(&ranges, &w[0], &w[1], resolution))
        .fold(1u64, |n, p| n.saturating_add(p))
}

/// Pieces of the motion from `a` to `b`: a circular axis moves the short way round, so
/// 358 to 0 is one step across the seam. Saturates at `u64::MAX`.
fn pieces(ranges: &[crate::plan::Range], a: &[f64], b: &[f64], resolution: &[f64]) -> u64 {
    ranges
        .iter()
        .zip(a.iter().zip(b))
        .zip(resolution)
        .map(|((range, (a, b)), r)| {
            let p = (range.delta(*a, *b).abs() / r).ceil();
            if p.is_finite() && p < u64::MAX as f64 {
                p as u64
            } else {
                u64::MAX
            }
        })
        .max()
        .unwrap_or(0)
        .max(1)
}

/// Replays `path` (configurations in task units) with each motion between neighbours cut
/// into pieces no longer than `resolution[k]` (task units) on any axis `k`, and measures
/// every checked pair's exact distance by the oracle's method at every piece's end.
/// Refuses a resolution that is not positive, and a replay of more than
/// [`MAX_TRACE_DISTANCES`] distances, before measuring anything.
pub fn trace(oracle: &Oracle, path: &[Vec<f64>], resolution: &[f64]) -> Result<Trace> {
    let scene = oracle.scene();
    if let Some((k, r)) = resolution
        .iter()
        .enumerate()
        .find(|(_, r)| !(r.is_finite() && **r > 0.0))
    {
        return Err(crate::Setting::Resolution.refuse(format!(
            "axis {}: {r} is not a positive step",
            scene.axes()[k].joint
        )));
    }
    let distances =
        trace_samples(scene, path, resolution).saturating_mul(scene.pairs().len().max(1) as u64);
    if distances > MAX_TRACE_DISTANCES {
        return Err(Error::TooLarge {
            what: format!("replaying the path ({} configurations)", path.len()),
            estimate: format!("{distances} pair distances"),
            limit: format!("{MAX_TRACE_DISTANCES} pair distances"),
            advice: "use a coarser resolution".into(),
        });
    }
    let ranges = axis_ranges(scene.axes());
    let mut samples: Vec<(f64, Vec<f64>)> = Vec::new();
    for (k, w) in path.windows(2).enumerate() {
        let pieces = pieces(&ranges, &w[0], &w[1], resolution) as usize;
        for p in 0..pieces {
            let t = p as f64 / pieces as f64;
            samples.push((k as f64 + t, interpolate(&ranges, &w[0], &w[1], t)));
        }
    }
    if let Some(last) = path.last() {
        samples.push(((path.len() - 1) as f64, last.clone()));
    }
    let distances = samples
        .par_iter()
        .map(|(_, config)| oracle.distances(config))
        .collect();
    let (along, configs) = samples.into_iter().unzip();
    Ok(Trace {
        along,
        configs,
        pairs: scene
            .pairs()
            .iter()
            .map(|p| {
                (
                    scene.bodies()[p.a].name.clone(),
                    scene.bodies()[p.b].name.clone(),
                )
            })
            .collect(),
        distances,
    })
}

/// How paths are verified and motions certified when the caller does not say: the exact
/// surfaces. They are what the robot is (point clouds only sample it), and they answer
/// some 300 times faster than the point clouds on the example (0.15 ms against 48 ms a
/// configuration). The CLI's `verify` and `plan`, the viewer and Python all take it.
pub const DEFAULT_METHOD: Method = Method::Surface { solid: false };

/// The replay resolution when the caller gives none: a tenth of each axis's grid step.
pub fn default_resolution(scene: &Scene) -> Vec<f64> {
    scene.axes().iter().map(|a| a.step / 10.0).collect()
}

/// The smallest clearance along `path`, replayed as [`trace`] replays it; `None` when no
/// pair is checked.
pub fn verify(oracle: &Oracle, path: &[Vec<f64>], resolution: &[f64]) -> Result<Option<Clearance>> {
    Ok(clearance(
        &trace(oracle, path, resolution)?,
        oracle.scene().safe_distance(),
    ))
}

/// The smallest clearance of a replayed path; it is safe when no distance is at most
/// `safe_distance`. `None` when no pair is checked.
pub fn clearance(t: &Trace, safe_distance: f64) -> Option<Clearance> {
    let collided = t.distances.iter().flatten().any(|&d| d <= safe_distance);
    let (distance, sample, pair) = t
        .distances
        .iter()
        .enumerate()
        .flat_map(|(s, row)| row.iter().enumerate().map(move |(p, &d)| (d, s, p)))
        .min_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)).then(x.2.cmp(&y.2)))?;
    let (a, b) = t.pairs[pair].clone();
    Some(Clearance {
        safe: !collided,
        distance,
        config: t.configs[sample].clone(),
        along: t.along[sample],
        a,
        b,
        samples: t.along.len(),
    })
}
