//! Collision engines: given a configuration, does any checked pair come within the safe
//! distance, and how far apart is each pair?
//!
//! Engines sit behind [`CollisionEngine`] so that the sweep runs any of them. The
//! `reference` engine is the paper's Algorithm 2; later engines must give its answers.
//! Every later stage asks its questions (distances, decisions, certified boxes and motions)
//! of an [`Oracle`], the one place where the method picks an engine. Engines own their
//! scene through an `Arc`.

mod fast;
pub mod matrix;
mod oracle;
mod reference;
mod surface;

pub(crate) use fast::Known;
pub use fast::{FastEngine, PairFactor, Stats, Work};
pub use oracle::{Oracle, OracleIdentity, Oracles, StateVerdict, MOTION_FLOOR};
pub use reference::{ReferenceEngine, Variant};
pub use surface::{body_triangles, SurfaceReference};

/// Added to every bound (m): rounding in poses and distances is below 1e-14 m for scenes of
/// metres, so a nanometre keeps certificates and candidate searches on the safe side.
pub(crate) const SLACK: f64 = 1e-9;

use crate::scene::Scene;
use crate::{Error, Result};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// Decides whether a configuration collides.
pub trait CollisionEngine: Sync {
    /// Per-thread working memory, reused from cell to cell.
    type Scratch: Send;

    /// Fresh working memory for one thread.
    fn scratch(&self) -> Self::Scratch;

    /// Whether any checked pair is within the safe distance at `config` (task units, one value
    /// per axis).
    fn collides(&self, config: &[f64], scratch: &mut Self::Scratch) -> bool;

    /// The engine's name, as recorded in C-space files.
    fn name(&self) -> &'static str;
}

/// One pair's result in a [`QueryReport`].
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PairReport {
    /// First body (the moving one, for moving-fixed pairs).
    pub a: String,
    /// Second body.
    pub b: String,
    /// Minimum point-to-point distance between the two clouds (m).
    pub distance: f64,
    /// Whether the pair collides.
    pub collision: bool,
}

/// Every checked pair's distance at one configuration.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct QueryReport {
    /// The configuration, task units, in axis order.
    pub config: Vec<f64>,
    /// Whether any pair collides.
    pub collision: bool,
    /// Every checked pair, in the scene's pair order.
    pub pairs: Vec<PairReport>,
}

impl QueryReport {
    /// The CSV header for [`QueryReport::csv_row`]: the axis names, one `distance:a:b` column
    /// per pair, then `collision` (0 or 1).
    pub fn csv_header(axis_names: &[&str], pairs: &[PairReport]) -> String {
        let mut cols: Vec<String> = axis_names.iter().map(|s| s.to_string()).collect();
        cols.extend(pairs.iter().map(|p| format!("distance:{}:{}", p.a, p.b)));
        cols.push("collision".into());
        cols.join(",")
    }

    /// One CSV row: the configuration, each pair's distance (m), the overall flag.
    pub fn csv_row(&self) -> String {
        let mut cols: Vec<String> = self.config.iter().map(|v| v.to_string()).collect();
        cols.extend(self.pairs.iter().map(|p| p.distance.to_string()));
        cols.push(u8::from(self.collision).to_string());
        cols.join(",")
    }
}

/// Which engine computes a C-space.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Engine {
    /// The paper's Algorithm 2 on every cell, with the given CheckLap.
    Reference(Variant),
    /// Factors and certified boxes: the reference's corrected answer, bit for bit.
    Fast,
}

/// How a pair's distance is measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(into = "&'static str")]
pub enum Method {
    /// The paper's first way: minimum point-to-point distance of the clouds.
    PointCloud,
    /// The paper's second way: minimum distance between the collision surfaces; with
    /// `solid`, a body inside another collides too.
    Surface {
        /// Count a body wholly inside a closed other as a collision.
        solid: bool,
    },
}

impl Method {
    /// The name recorded in C-space files.
    pub fn name(self) -> &'static str {
        match self {
            Method::PointCloud => "point-cloud",
            Method::Surface { solid: false } => "surface",
            Method::Surface { solid: true } => "surface-solid",
        }
    }

    /// The method a C-space file names ([`Method::name`]); `None` for a name this version
    /// does not know.
    pub fn from_name(name: &str) -> Option<Method> {
        [
            Method::PointCloud,
            Method::Surface { solid: false },
            Method::Surface { solid: true },
        ]
        .into_iter()
        .find(|m| m.name() == name)
    }
}

impl From<Method> for &'static str {
    fn from(method: Method) -> &'static str {
        method.name()
    }
}

/// The exact answers of one method for a scene, built once (the pieces of every body) and
/// asked any number of times: a caller that asks one configuration at a time (a planner in
/// Python) keeps one rather than building it per call, which cost 0.5 ms a call.
pub struct QueryEngine {
    scene: Arc<Scene>,
    engine: Answers,
}

enum Answers {
    /// The paper's CheckLap as printed: the reference engine, box by box.
    PaperLiteral(ReferenceEngine),
    /// Point clouds with the corrected CheckLap: the clouds' sphere trees, each distance
    /// searched to the end (the closest two points) and each flag decided on the placed
    /// points with the reference's formula, so the answers are the reference engine's (a
    /// test holds them so) at a few hundred times its speed.
    PointCloud(Oracle),
    Surface(SurfaceReference),
}

impl QueryEngine {
    /// The engine of `method` (point clouds with `variant`'s CheckLap, or surfaces).
    pub fn new(scene: Arc<Scene>, method: Method, variant: Variant) -> Self {
        let engine = match (method, variant) {
            (Method::PointCloud, Variant::PaperLiteral) => {
                Answers::PaperLiteral(ReferenceEngine::new(scene.clone(), variant))
            }
            (Method::PointCloud, Variant::Corrected) => {
                Answers::PointCloud(Oracle::new(scene.clone(), Method::PointCloud))
            }
            (Method::Surface { solid }, _) => {
                Answers::Surface(SurfaceReference::new(scene.clone(), solid))
            }
        };
        QueryEngine { scene, engine }
    }

    fn answer(&self, config: &[f64], parallel_pairs: bool) -> QueryReport {
        match &self.engine {
            Answers::PaperLiteral(e) => e.query(config),
            Answers::PointCloud(oracle) => {
                let pairs: Vec<PairReport> = (0..self.scene.pairs().len())
                    .map(|p| {
                        let pair = &self.scene.pairs()[p];
                        PairReport {
                            a: self.scene.bodies()[pair.a].name.clone(),
                            b: self.scene.bodies()[pair.b].name.clone(),
                            distance: oracle.pair_distance_exact(p, config),
                            collision: oracle.pair_within(p, config),
                        }
                    })
                    .collect();
                QueryReport {
                    config: config.to_vec(),
                    collision: pairs.iter().any(|p| p.collision),
                    pairs,
                }
            }
            Answers::Surface(e) => e.query_with(config, parallel_pairs),
        }
    }

    /// Every checked pair's exact distance and collision flag at each of `configs` (task
    /// units, checked with [`Scene::check_config`] first), in parallel. Stops with
    /// [`Error::Interrupted`] once `cancel` is set.
    pub fn query(
        &self,
        configs: &[Vec<f64>],
        cancel: Option<&AtomicBool>,
    ) -> Result<Vec<QueryReport>> {
        use rayon::prelude::*;
        for (k, c) in configs.iter().enumerate() {
            self.scene
                .check_config(c, &format!("configuration {}", k + 1))?;
        }
        let stopped = || cancel.is_some_and(|c| c.load(Ordering::Relaxed));
        let answer = |c: &Vec<f64>| self.answer(c, true);
        // One configuration is answered here: a parallel iterator over one item costs more
        // than the answer.
        let answered: Option<Vec<_>> = if configs.len() == 1 {
            Some(vec![answer(&configs[0])])
        } else {
            configs
                .par_iter()
                .map(|c| (!stopped()).then(|| answer(c)))
                .collect()
        };
        answered.ok_or(Error::Interrupted)
    }

    /// [`QueryEngine::query`] on the calling thread alone, one configuration after another:
    /// no hand-off to a pool's threads, whose wake-ups cost tens of microseconds a call when
    /// the answers take a fraction of a millisecond (one configuration asked at a time, with
    /// one thread to run on).
    pub fn query_here(&self, configs: &[Vec<f64>]) -> Result<Vec<QueryReport>> {
        for (k, c) in configs.iter().enumerate() {
            self.scene
                .check_config(c, &format!("configuration {}", k + 1))?;
        }
        Ok(configs.iter().map(|c| self.answer(c, false)).collect())
    }
}

/// Every checked pair's exact distance and collision flag at each of `configs` (task units,
/// checked with [`Scene::check_config`] first), in parallel: the reference engines' answers
/// for `method` (point clouds with `variant`'s CheckLap, or surfaces). Stops with
/// [`Error::Interrupted`] once `cancel` is set. Builds its engine: to ask again, keep a
/// [`QueryEngine`].
pub fn query(
    scene: &Arc<Scene>,
    method: Method,
    variant: Variant,
    configs: &[Vec<f64>],
    cancel: Option<&AtomicBool>,
) -> Result<Vec<QueryReport>> {
    QueryEngine::new(scene.clone(), method, variant).query(configs, cancel)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::{example_scene, Rng};

    #[test]
    fn point_cloud_queries_answer_as_the_reference_engine() {
        // The clouds' trees against the reference engine's chunked search and CheckLap, on
        // seeded configurations over the whole grid: the same flags, the same distances up
        // to the rounding of placing the points.
        let (_dir, scene) = example_scene(&[10.0, 10.0, 10.0, 10.0]);
        let fast = QueryEngine::new(scene.clone(), Method::PointCloud, Variant::Corrected);
        let reference = ReferenceEngine::new(scene.clone(), Variant::Corrected);
        let mut rng = Rng(0x9E37_79B9_0000_0040);
        let (mut collisions, mut free) = (0, 0);
        for _ in 0..60 {
            let config = vec![
                rng.next() * 358.0,
                -10.0 + rng.next() * 70.0,
                rng.next() * 358.0,
                -10.0 + rng.next() * 70.0,
            ];
            let ours = &fast.query_here(std::slice::from_ref(&config)).unwrap()[0];
            let theirs = reference.query(&config);
            assert_eq!(ours.collision, theirs.collision, "{config:?}");
            for (a, b) in ours.pairs.iter().zip(&theirs.pairs) {
                assert_eq!(
                    (&a.a, &a.b, a.collision),
                    (&b.a, &b.b, b.collision),
                    "{config:?}"
                );
                assert!(
                    (a.distance - b.distance).abs() <= 1e-12,
                    "{config:?}: {a:?} against {b:?}"
                );
            }
            if ours.collision {
                collisions += 1;
            } else {
                free += 1;
            }
        }
        assert!(
            collisions >= 5 && free >= 5,
            "{collisions} colliding, {free} free"
        );
    }
}
