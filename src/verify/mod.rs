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

/// The samples of `path` replayed at `resolution` (see [`trace`]), with their positions
/// along it; refused before anything is measured when the resolution is not positive or the
/// replay would measure more than [`MAX_TRACE_DISTANCES`] distances.
fn replay(scene: &Scene, path: &[Vec<f64>], resolution: &[f64]) -> Result<Vec<(f64, Vec<f64>)>> {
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
    Ok(samples)
}

/// Replays `path` (configurations in task units) with each motion between neighbours cut
/// into pieces no longer than `resolution[k]` (task units) on any axis `k`, and measures
/// every checked pair's exact distance by the oracle's method at every piece's end.
/// Refuses a resolution that is not positive, and a replay of more than
/// [`MAX_TRACE_DISTANCES`] distances, before measuring anything.
pub fn trace(oracle: &Oracle, path: &[Vec<f64>], resolution: &[f64]) -> Result<Trace> {
    let scene = oracle.scene();
    let samples = replay(scene, path, resolution)?;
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

/// The closest pair at every sample of a replayed path: what a clearance plot and
/// [`verify`] need, measured without every pair's distance at every sample.
#[derive(Debug, Clone, PartialEq)]
pub struct ClosestTrace {
    /// Per sample, the position along the path in path segments.
    pub along: Vec<f64>,
    /// Per sample, the configuration (task units; circular axes within their range).
    pub configs: Vec<Vec<f64>>,
    /// The pairs, `(a, b)`, in the scene's pair order.
    pub pairs: Vec<(String, String)>,
    /// Per sample, the smallest pair distance (m); infinite when no pair is checked.
    pub distance: Vec<f64>,
    /// Per sample, the pair at that distance (index into `pairs`; the first of equals).
    pub pair: Vec<usize>,
}

/// Samples replayed one after another with the pairs' lower bounds carried along: each run
/// starts by measuring every pair, so runs are independent (in parallel, the same answer
/// whatever the thread count).
const CLOSEST_RUN: usize = 64;

/// More than the engines' answers may fall short of the exact distance (the hulls'
/// [`crate::geometry::HULL_TOLERANCE`], GJK's [`crate::geometry::GJK_TOLERANCE`]): a pair is
/// left unmeasured only when its bound clears the closest so far by this much, so that its
/// measured distance could not have been smaller.
const CLOSEST_SLACK: f64 = 1e-5;

/// [`trace`] reduced to the closest pair at each sample, equal to the minimum of [`trace`]'s
/// row (the same distance and pair, the first of equals) but measured with fewer distances:
/// a pair's distance falls between samples by at most its displacement gains times the
/// move ([`Oracle::pair_gains`]), so a pair whose last distance, less every move since,
/// stays above the closest distance of the sample by `CLOSEST_SLACK` is not measured. On
/// the example's paths most of the 24 pairs are far and are measured once a run.
pub fn trace_closest(
    oracle: &Oracle,
    path: &[Vec<f64>],
    resolution: &[f64],
) -> Result<ClosestTrace> {
    let scene = oracle.scene();
    let samples = replay(scene, path, resolution)?;
    let ranges = axis_ranges(scene.axes());
    let pairs = scene.pairs();
    let moved = |p: usize, from: &[f64], to: &[f64]| -> f64 {
        let gains = oracle.pair_gains(p);
        let bound: f64 = pairs[p]
            .axes
            .iter()
            .zip(gains)
            .map(|(&k, g)| {
                g * scene.axes()[k]
                    .to_internal(ranges[k].delta(from[k], to[k]))
                    .abs()
            })
            .sum();
        // Rounding in the sum is not allowed to make the bound smaller than the move.
        bound * (1.0 + 1e-9)
    };
    let closest: Vec<(f64, usize)> = samples
        .par_chunks(CLOSEST_RUN)
        .flat_map_iter(|run| {
            let mut floor = vec![f64::NEG_INFINITY; pairs.len()];
            let mut previous: Option<&[f64]> = None;
            let mut order: Vec<usize> = (0..pairs.len()).collect();
            run.iter()
                .map(|(_, config)| {
                    if let Some(from) = previous {
                        for (p, f) in floor.iter_mut().enumerate() {
                            *f -= moved(p, from, config);
                        }
                    }
                    previous = Some(config);
                    // The likeliest closest first, so that the rest are skipped soonest.
                    order.sort_by(|&a, &b| floor[a].total_cmp(&floor[b]).then(a.cmp(&b)));
                    let mut best = (f64::INFINITY, 0);
                    for &p in &order {
                        if floor[p] - CLOSEST_SLACK > best.0 {
                            continue;
                        }
                        let d = oracle.pair_distance(p, config);
                        floor[p] = d;
                        if d.total_cmp(&best.0).then(p.cmp(&best.1)).is_lt() {
                            best = (d, p);
                        }
                    }
                    best
                })
                .collect::<Vec<_>>()
        })
        .collect();
    let (along, configs) = samples.into_iter().unzip();
    let (distance, pair) = closest.into_iter().unzip();
    Ok(ClosestTrace {
        along,
        configs,
        pairs: pairs
            .iter()
            .map(|p| {
                (
                    scene.bodies()[p.a].name.clone(),
                    scene.bodies()[p.b].name.clone(),
                )
            })
            .collect(),
        distance,
        pair,
    })
}

/// The smallest clearance of a path replayed by [`trace_closest`], as [`clearance`] finds
/// it in the full trace. `None` when no pair is checked.
pub fn clearance_of_closest(t: &ClosestTrace, safe_distance: f64) -> Option<Clearance> {
    if t.pairs.is_empty() {
        return None;
    }
    let (sample, distance) = t
        .distance
        .iter()
        .enumerate()
        .min_by(|x, y| x.1.total_cmp(y.1).then(x.0.cmp(&y.0)))?;
    let (a, b) = t.pairs[t.pair[sample]].clone();
    Some(Clearance {
        safe: *distance > safe_distance,
        distance: *distance,
        config: t.configs[sample].clone(),
        along: t.along[sample],
        a,
        b,
        samples: t.along.len(),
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
///
/// ```
/// use cspace::{collision::Oracle, scene::{example, LoadOptions, Scene}, verify, Method};
/// use std::sync::Arc;
/// let dir = tempfile::tempdir()?;
/// let files = example::write_double_turret(dir.path())?;
/// let scene = Arc::new(Scene::load(&files.task, &LoadOptions::default())?);
/// let oracle = Oracle::new(scene.clone(), Method::Surface { solid: false });
/// // Raise gun 2, then turn turret 1: a straight motion each.
/// let path = vec![
///     vec![40.0, -10.0, 160.0, 16.0],
///     vec![40.0, -10.0, 160.0, 40.0],
///     vec![60.0, -10.0, 160.0, 40.0],
/// ];
/// let clearance = verify::verify(&oracle, &path, &verify::default_resolution(&scene))?
///     .expect("the example checks pairs");
/// println!("{:.1} mm between {} and {}", clearance.distance * 1e3, clearance.a, clearance.b);
/// assert_eq!(clearance.safe, clearance.distance > scene.safe_distance());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn verify(oracle: &Oracle, path: &[Vec<f64>], resolution: &[f64]) -> Result<Option<Clearance>> {
    Ok(clearance_of_closest(
        &trace_closest(oracle, path, resolution)?,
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::example_scene;
    use proptest::prelude::*;
    use std::sync::{Arc, OnceLock};

    /// The example's oracles, built once: a surface one and a point-cloud one.
    fn oracles() -> &'static (tempfile::TempDir, [Arc<Oracle>; 2]) {
        static BUILT: OnceLock<(tempfile::TempDir, [Arc<Oracle>; 2])> = OnceLock::new();
        BUILT.get_or_init(|| {
            let (dir, scene) = example_scene(&[10.0, 10.0, 10.0, 10.0]);
            let surface = Arc::new(Oracle::new(scene.clone(), DEFAULT_METHOD));
            let clouds = Arc::new(Oracle::new(scene, Method::PointCloud));
            (dir, [surface, clouds])
        })
    }

    /// Every sample's row minimum of the full trace: (distance, first pair at it).
    fn row_minima(t: &Trace) -> Vec<(f64, usize)> {
        t.distances
            .iter()
            .map(|row| {
                row.iter()
                    .enumerate()
                    .map(|(p, &d)| (d, p))
                    .min_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)))
                    .unwrap()
            })
            .collect()
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(12))]
        /// The pruned replay finds, at every sample, the very distance and pair the full
        /// replay's row minimum has, by either method; and `verify` is the full trace's
        /// clearance.
        #[test]
        fn the_closest_trace_is_the_full_trace_s_minimum(
            path in prop::collection::vec(
                (0.0..358.0f64, -10.0..60.0f64, 0.0..358.0f64, -10.0..60.0f64), 2..5),
            surface in any::<bool>(),
        ) {
            let oracle = &oracles().1[usize::from(!surface)];
            let path: Vec<Vec<f64>> = path.into_iter().map(|(a, b, c, d)| vec![a, b, c, d]).collect();
            let resolution = [2.0, 2.0, 2.0, 2.0];
            let full = trace(oracle, &path, &resolution).unwrap();
            let closest = trace_closest(oracle, &path, &resolution).unwrap();
            prop_assert_eq!(&closest.along, &full.along);
            let expected = row_minima(&full);
            for (s, (d, p)) in expected.iter().enumerate() {
                prop_assert_eq!(closest.distance[s].to_bits(), d.to_bits(), "sample {}", s);
                prop_assert_eq!(closest.pair[s], *p, "sample {}", s);
            }
            let safe = oracle.scene().safe_distance();
            prop_assert_eq!(verify(oracle, &path, &resolution).unwrap(), clearance(&full, safe));
        }
    }

    #[test]
    fn the_closest_trace_measures_fewer_distances_and_does_not_depend_on_threads() {
        // An oracle of its own: the other test's questions would count in a shared one.
        let oracle = &Oracle::new(oracles().1[0].scene().clone(), DEFAULT_METHOD);
        let path = vec![
            vec![40.0, -10.0, 160.0, 16.0],
            vec![264.0, 0.0, 10.0, -10.0],
        ];
        let resolution = default_resolution(oracle.scene());
        let before = oracle.distance_queries();
        let closest = trace_closest(oracle, &path, &resolution).unwrap();
        let measured = oracle.distance_queries() - before;
        let every = (closest.along.len() * oracle.scene().pairs().len()) as u64;
        assert!(
            measured * 3 < every,
            "{measured} of {every} distances measured"
        );
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let alone = one.install(|| trace_closest(oracle, &path, &resolution).unwrap());
        assert_eq!(alone, closest);
    }
}
