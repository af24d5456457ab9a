//! Looking inside a C-space, one question at a time, for interactive tools (`cspace view`, a
//! notebook): a section computed on demand from the scene when no C-space is stored, and one
//! configuration's pairs (distances, the blocking ones, the closest pair's nearest points).
//! Answers are plain data; what draws them is the caller's business.

use crate::collision::Oracle;
pub use crate::cspace::section::check_section;
use crate::cspace::section::Section;
use crate::cspace::Regions;
use crate::grid::GridShape;
use crate::planning::contradicted;
use crate::Result;
use glam::DVec3;
use rayon::prelude::*;

/// The section over `axes` through grid cell `at` (its values on `axes` ignored), decided
/// by `oracle` from the scene: each cell labelled 0 when free, else `k + 1` for the first
/// pair `k` (in pair order) within delta, as [`Section::new`] labels a stored C-space. Each
/// pair is decided only over the section axes it depends on (once for the whole section
/// when it depends on neither), as the fast engine factors pairs over their axes.
pub fn section(oracle: &Oracle, axes: &[usize], at: &[usize]) -> Result<Section> {
    let scene = oracle.scene();
    let grid = GridShape {
        counts: scene.axes().iter().map(|a| a.count).collect(),
        wraps: scene.axes().iter().map(|a| a.wraps).collect(),
    };
    check_section(&grid, axes, at)?;
    let shape = grid.over(axes).counts;
    let cells: usize = shape.iter().product();
    // Per pair, its occupancy over the section axes it depends on (C order over them).
    let factors: Vec<(Vec<usize>, Vec<bool>)> = scene
        .pairs()
        .par_iter()
        .enumerate()
        .map(|(p, pair)| {
            let own: Vec<usize> = axes
                .iter()
                .copied()
                .filter(|k| pair.axes.contains(k))
                .collect();
            let sub = grid.over(&own);
            let occupied = (0..sub.cells())
                .into_par_iter()
                .map(|flat| {
                    let mut index = at.to_vec();
                    grid.unflat_over(&own, flat, &mut index);
                    oracle.pair_within(p, &values(scene, &index))
                })
                .collect();
            (own, occupied)
        })
        .collect();
    let mut index = at.to_vec();
    let labels = (0..cells)
        .map(|flat| {
            grid.unflat_over(axes, flat, &mut index);
            factors
                .iter()
                .position(|(own, occupied)| occupied[grid.flat_over(own, &index)])
                .map_or(0, |p| p as u16 + 1)
        })
        .collect();
    Ok(Section::labelled(
        axes,
        shape,
        labels,
        pair_names(oracle),
        at,
    ))
}

/// The section of a stored C-space over `axes` through grid cell `at` (see
/// [`Section::read`]), each occupied cell labelled by its first blocking pair: from the
/// factors, or, for a C-space without them, by `naming` (its
/// [`BlockingPairs::naming_oracle`](crate::planning::BlockingPairs::naming_oracle)), as
/// [`section`] labels them, names then being the scene's pairs. Refused where that oracle
/// contradicts the stored occupancy; without factors or oracle, occupied cells stay
/// [`UNKNOWN`](crate::cspace::section::UNKNOWN).
pub fn stored_section(
    cspace: &dyn Regions,
    naming: Option<&Oracle>,
    axes: &[usize],
    at: &[usize],
) -> Result<Section> {
    let mut stored = Section::read(cspace, axes, at)?;
    let Some(oracle) = naming.filter(|_| cspace.meta().factors.is_empty()) else {
        return Ok(stored);
    };
    let named = section(oracle, axes, at)?;
    for (flat, (label, &by_oracle)) in stored.labels.iter_mut().zip(&named.labels).enumerate() {
        if (*label == 0) != (by_oracle == 0) {
            let mut index = at.to_vec();
            cspace
                .meta()
                .grid_shape()
                .unflat_over(axes, flat, &mut index);
            return Err(contradicted(cspace.meta(), &index, *label != 0));
        }
        *label = by_oracle;
    }
    stored.names = named.names;
    Ok(stored)
}

/// One checked pair at a configuration.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PairState {
    /// `a-b`.
    pub name: String,
    /// The exact distance (m) by the oracle's method.
    pub distance: f64,
    /// Whether it is within delta (decided as the reference decides).
    pub blocking: bool,
}

/// Every checked pair at one configuration, and the closest pair's nearest points.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ConfigState {
    /// The configuration (task units).
    pub config: Vec<f64>,
    /// Each pair, in pair order.
    pub pairs: Vec<PairState>,
    /// The closest pair (index into `pairs`) and its two nearest points (world frame, m):
    /// between the bodies' point clouds, which stand for their surfaces to within the
    /// spacing. `None` when no pair is checked.
    pub closest: Option<(usize, [[f64; 3]; 2])>,
}

/// The pairs of the oracle's scene at `config` (task units, checked first).
pub fn config_state(oracle: &Oracle, config: &[f64]) -> Result<ConfigState> {
    let scene = oracle.scene();
    scene.check_config(config, "config")?;
    let names = pair_names(oracle);
    let pairs: Vec<PairState> = (0..scene.pairs().len())
        .into_par_iter()
        .map(|p| PairState {
            name: names[p].clone(),
            distance: oracle.pair_distance(p, config),
            blocking: oracle.pair_within(p, config),
        })
        .collect();
    let closest = pairs
        .iter()
        .enumerate()
        .min_by(|x, y| x.1.distance.total_cmp(&y.1.distance).then(x.0.cmp(&y.0)))
        .map(|(p, _)| (p, nearest_points(oracle, p, config)));
    Ok(ConfigState {
        config: config.to_vec(),
        pairs,
        closest,
    })
}

/// The nearest two points of pair `p`'s point clouds at `config`, placed in the world.
pub fn nearest_points(oracle: &Oracle, p: usize, config: &[f64]) -> [[f64; 3]; 2] {
    let scene = oracle.scene();
    let poses = scene.link_poses(config);
    let pair = &scene.pairs()[p];
    let place = |body: usize| -> Vec<DVec3> {
        let b = &scene.bodies()[body];
        b.points
            .iter()
            .map(|&q| poses[b.link].transform_point3(q))
            .collect()
    };
    let (a, b) = (place(pair.a), place(pair.b));
    // One pair, once: all point pairs in parallel are quick enough.
    let best = a
        .par_iter()
        .enumerate()
        .map(|(i, pa)| {
            let (d, j) = b
                .iter()
                .enumerate()
                .map(|(j, pb)| (pa.distance_squared(*pb), j))
                .min_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)))
                .unwrap_or((f64::INFINITY, 0));
            (d, i, j)
        })
        .min_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
    match best {
        Some((_, i, j)) if j < b.len() => [a[i].to_array(), b[j].to_array()],
        _ => [[0.0; 3]; 2],
    }
}

/// The task values of grid cell `index`.
fn values(scene: &crate::scene::Scene, index: &[usize]) -> Vec<f64> {
    index
        .iter()
        .zip(scene.axes())
        .map(|(&i, a)| a.value(i))
        .collect()
}

/// Each checked pair's name, `a-b`, in pair order.
pub fn pair_names(oracle: &Oracle) -> Vec<String> {
    let scene = oracle.scene();
    (0..scene.pairs().len())
        .map(|p| scene.pair_name(p).to_string())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::collision::Method;
    use crate::compute::{compute, ComputeOptions};
    use crate::testutil::example_scene;
    use crate::Error;

    #[test]
    fn a_section_on_demand_equals_the_stored_c_space_section() {
        let (_dir, scene) = example_scene(&[12.0, 10.0, 12.0, 10.0]);
        let stored = compute(&scene, &ComputeOptions::default(), &|_| {}).unwrap();
        let oracle = Oracle::new(scene.clone(), Method::PointCloud);
        for (axes, at) in [
            (vec![0, 2], vec![0, 3, 0, 2]),
            (vec![2, 1], vec![5, 0, 0, 1]),
            (vec![1, 3], vec![7, 0, 11, 0]),
        ] {
            let fresh = section(&oracle, &axes, &at).unwrap();
            let from_file = Section::new(&stored, &axes, &at);
            assert_eq!(fresh, from_file, "section over {axes:?} at {at:?}");
            assert!(fresh.labels.iter().any(|&l| l != 0) || axes == [1, 3]);
        }
    }

    #[test]
    fn bad_sections_are_refused() {
        let (_dir, scene) = example_scene(&[30.0, 35.0, 30.0, 35.0]);
        let oracle = Oracle::new(scene, Method::PointCloud);
        for axes in [vec![], vec![0, 0], vec![0, 4]] {
            assert!(matches!(
                section(&oracle, &axes, &[0, 0, 0, 0]),
                Err(Error::Setting { .. })
            ));
        }
        for at in [vec![0, 0, 0], vec![0, 99, 0, 0]] {
            assert!(matches!(
                section(&oracle, &[0, 2], &at),
                Err(Error::Config { .. })
            ));
        }
    }

    #[test]
    fn a_configuration_names_its_blocking_pairs_and_closest_points() {
        let (_dir, scene) = example_scene(&[30.0, 35.0, 30.0, 35.0]);
        let oracle = Oracle::new(scene.clone(), Method::PointCloud);
        let free = config_state(&oracle, &[40.0, -10.0, 150.0, 20.0]).unwrap();
        assert!(free.pairs.iter().all(|p| !p.blocking));
        let (p, [a, b]) = free.closest.unwrap();
        let gap = DVec3::from(a).distance(DVec3::from(b));
        assert!((gap - free.pairs[p].distance).abs() < 1e-12, "{gap}");
        assert!(config_state(&oracle, &[40.0, -10.0, 150.0]).is_err());
        assert!(config_state(&oracle, &[40.0, f64::NAN, 150.0, 20.0]).is_err());
    }
}
