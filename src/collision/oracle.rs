//! One collision oracle per method: everything the later stages ask of a scene's bodies.
//!
//! An [`Oracle`] owns its scene (an `Arc`, so that a long-lived object such as a Python
//! class, a server or a viewer holds it without borrowing) and the fast engine's trees for
//! one [`Method`], built once. It answers the four questions that the sweep, the planners,
//! the verifier and the renderer ask: a pair's exact distance, whether a pair is within the
//! safe distance, a pair's occupancy over its axes with certified boxes, and whether a
//! straight motion keeps the safe distance. The choice of method is made here, once: no
//! other module matches on it to pick an engine.

use super::fast::{FastEngine, Known, PairFactor, Stats};
use super::CollisionEngine;
use super::Method;
use super::SLACK;
use crate::geometry::Piece;
use crate::scene::Scene;
use glam::DVec3;
use rayon::prelude::*;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

/// A motion whose clearance above delta falls to this (m) is refused rather than advanced
/// in ever smaller steps: near a graze the advancement's steps shrink with the clearance.
pub const MOTION_FLOOR: f64 = 1e-4;

/// The fast engine of one method.
enum Trees {
    PointCloud(FastEngine<DVec3>),
    Surface(FastEngine<Piece>),
}

/// Runs `$body` with `$engine` bound to the oracle's fast engine, whichever method it has.
macro_rules! with_engine {
    ($oracle:expr, $engine:ident => $body:expr) => {
        match &$oracle.trees {
            Trees::PointCloud($engine) => $body,
            Trees::Surface($engine) => $body,
        }
    };
}

/// What checking an SRDF named state found ([`Oracle::check_named_states`]).
#[derive(Debug, Clone, PartialEq)]
pub enum StateVerdict {
    /// No checked pair within the safe distance.
    Free,
    /// These pairs are within it.
    Colliding(Vec<crate::scene::PairName>),
    /// The state names joints the robot lacks (an SRDF for a larger robot).
    UnknownJoints(Vec<String>),
}

/// A scene's exact answers by one method. Cheap to share between threads (`Sync`); build it
/// once per scene and method, since building samples the trees.
///
/// ```
/// use cspace::{collision::Oracle, scene::{example, LoadOptions, Scene}, Method};
/// use std::sync::Arc;
/// let dir = tempfile::tempdir()?;
/// let files = example::write_double_turret(dir.path())?;
/// let scene = Arc::new(Scene::load(&files.task, &LoadOptions::default())?);
/// let oracle = Oracle::new(scene.clone(), Method::Surface { solid: false });
/// let start = [40.0, -10.0, 160.0, 16.0];
/// let nearest = oracle.distances(&start).into_iter().fold(f64::INFINITY, f64::min);
/// assert!(nearest > scene.safe_distance());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub struct Oracle {
    method: Method,
    certify_motion: bool,
    trees: Trees,
    distance_queries: AtomicU64,
}

/// What an oracle's answers depend on besides the scene's geometry: the method, whether the
/// safe distance is widened for certified motions, the safe distance itself and the inputs'
/// hash. Stored data records it, and whoever writes into or reuses stored data compares it
/// with the oracle at hand, so that answers of one oracle are never filed under another's.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct OracleIdentity {
    /// How distances are measured.
    pub method: Method,
    /// Whether the safe distance is widened by half a grid step's motion.
    pub certify_motion: bool,
    /// The safe distance delta (m).
    pub safe_distance: f64,
    /// The scene's input hash ([`Scene::input_hash`]).
    pub input_hash: String,
}

impl std::fmt::Display for OracleIdentity {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "method {}, certify-motion {}, safe distance {} m, inputs {}",
            self.method.name(),
            self.certify_motion,
            self.safe_distance,
            &self.input_hash[..self.input_hash.len().min(12)]
        )
    }
}

impl Oracle {
    /// Builds the trees of `method` for `scene`: point clouds, or surfaces (mesh triangles,
    /// whole primitives; with `solid`, a body inside another's closed mesh collides).
    pub fn new(scene: Arc<Scene>, method: Method) -> Self {
        let trees = match method {
            Method::PointCloud => Trees::PointCloud(FastEngine::new(scene)),
            Method::Surface { solid } => Trees::Surface(FastEngine::surface(scene, solid)),
        };
        Oracle {
            method,
            certify_motion: false,
            trees,
            distance_queries: AtomicU64::new(0),
        }
    }

    /// Widens every pair's safe distance by the displacement bound of half a grid step (see
    /// [`FastEngine::certify_motion`]): grid paths on the C-space it computes are safe
    /// between cells as well as at them.
    pub fn certify_motion(self) -> Self {
        let trees = match self.trees {
            Trees::PointCloud(e) => Trees::PointCloud(e.certify_motion()),
            Trees::Surface(e) => Trees::Surface(e.certify_motion()),
        };
        Oracle {
            trees,
            certify_motion: true,
            ..self
        }
    }

    /// Whether the safe distance is widened for certified motions ([`Oracle::certify_motion`]).
    pub fn certifies_motion(&self) -> bool {
        self.certify_motion
    }

    /// Everything its answers depend on besides the geometry, to be recorded with them and
    /// compared before they are mixed with stored ones.
    pub fn identity(&self) -> OracleIdentity {
        let scene = self.scene();
        OracleIdentity {
            method: self.method,
            certify_motion: self.certify_motion,
            safe_distance: scene.safe_distance(),
            input_hash: scene.input_hash().to_string(),
        }
    }

    /// The scene the oracle answers for.
    pub fn scene(&self) -> &Arc<Scene> {
        with_engine!(self, e => e.scene())
    }

    /// The method it answers by.
    pub fn method(&self) -> Method {
        self.method
    }

    /// The exact distance (m) between the bodies of pair `pair` at `config` (task units,
    /// one value per axis); 0 when, with `solid`, one body is inside the other.
    pub fn pair_distance(&self, pair: usize, config: &[f64]) -> f64 {
        self.pair_distance_capped(pair, config, f64::INFINITY)
    }

    /// [`Oracle::pair_distance`] searched to the end, without the hulls' early answer (at
    /// most 1e-7 m short): what a query reports.
    pub fn pair_distance_exact(&self, pair: usize, config: &[f64]) -> f64 {
        self.distance_queries.fetch_add(1, Ordering::Relaxed);
        let mut q = Vec::new();
        with_engine!(self, e => e.pair_distance_exact(pair, config, &mut q))
    }

    /// [`Oracle::pair_distance`] where only distances below `cap` matter: the distance when
    /// below `cap`, otherwise `cap`, found without measuring further once the bodies are
    /// known to be `cap` apart.
    pub fn pair_distance_capped(&self, pair: usize, config: &[f64], cap: f64) -> f64 {
        self.distance_queries.fetch_add(1, Ordering::Relaxed);
        let mut q = Vec::new();
        with_engine!(self, e => e.pair_distance_capped(pair, config, &mut q, cap))
    }

    /// How far (m) the bodies of pair `pair` may come closer per unit (radian or metre) of
    /// each of the pair's axes ([`crate::scene::Pair::axes`]): the displacement bound its
    /// motion certificates use, so a distance measured at one configuration bounds it at
    /// every other.
    pub fn pair_gains(&self, pair: usize) -> &[f64] {
        with_engine!(self, e => e.pair_gains(pair))
    }

    /// Every checked pair's exact distance (m) at `config`, in the scene's pair order.
    pub fn distances(&self, config: &[f64]) -> Vec<f64> {
        (0..self.scene().pairs().len())
            .map(|p| self.pair_distance(p, config))
            .collect()
    }

    /// Whether pair `pair` comes within the safe distance at `config`, decided as the
    /// reference engine of the method decides it.
    pub fn pair_within(&self, pair: usize, config: &[f64]) -> bool {
        let mut q = Vec::new();
        with_engine!(self, e => e.pair_collides(pair, config, &mut q))
    }

    /// The pairs (indices into [`Scene::pairs`]) within the safe distance at `config`.
    pub fn blocking(&self, config: &[f64]) -> Vec<usize> {
        (0..self.scene().pairs().len())
            .filter(|&p| self.pair_within(p, config))
            .collect()
    }

    /// The pairs within the safe distance at the joint values `q` (internal units, every
    /// joint, mimics applied: [`Scene::state_joint_values`]), decided as
    /// [`Oracle::pair_within`] decides them. Only the scene's checked pairs are asked: pairs
    /// that no axis moves apart are not, though `q` may move them.
    pub fn blocking_at_joints(&self, q: &[f64]) -> Vec<usize> {
        (0..self.scene().pairs().len())
            .filter(|&p| with_engine!(self, e => e.pair_collides_at(p, q)))
            .collect()
    }

    /// Each of the SRDF's named states ([`Scene::named_states`]) checked: free, in collision
    /// (with the pairs), or not checkable (joints the robot lacks).
    pub fn check_named_states(&self) -> Vec<(String, StateVerdict)> {
        let scene = self.scene();
        scene
            .named_states()
            .iter()
            .map(|state| {
                let verdict = match scene.state_joint_values(state) {
                    Err(unknown) => StateVerdict::UnknownJoints(unknown),
                    Ok(q) => match self.blocking_at_joints(&q) {
                        pairs if pairs.is_empty() => StateVerdict::Free,
                        pairs => StateVerdict::Colliding(
                            pairs.into_iter().map(|p| scene.pair_name(p)).collect(),
                        ),
                    },
                };
                (state.name.clone(), verdict)
            })
            .collect()
    }

    /// The occupancy of pair `pair` over its own axes, boxes certified whole where the
    /// displacement bounds allow. `progress` is told how many cells were decided.
    pub fn pair_factor(
        &self,
        pair: usize,
        stats: &Stats,
        progress: &(dyn Fn(u64) + Sync),
    ) -> PairFactor {
        with_engine!(self, e => e.pair_factor(pair, stats, progress))
    }

    /// The slab of pair `pair`'s factor over indices `first` of the pair's first axis (see
    /// [`FastEngine::pair_factor_slab`]): a unit of work on its own.
    pub fn pair_factor_slab(
        &self,
        pair: usize,
        first: std::ops::Range<usize>,
        stats: &Stats,
        progress: &(dyn Fn(u64) + Sync),
    ) -> PairFactor {
        with_engine!(self, e => e.pair_factor_slab(pair, first.clone(), stats, progress))
    }

    /// Pair `pair`'s factor over `known`'s box where `known` (the box's C-space so far)
    /// does not already mark every cell it would decide (see
    /// [`FastEngine::pair_factor_unknown`]).
    pub(crate) fn pair_factor_unknown(
        &self,
        pair: usize,
        known: &Known,
        stats: &Stats,
        progress: &(dyn Fn(u64) + Sync),
    ) -> PairFactor {
        with_engine!(self, e => e.pair_factor_unknown(pair, known, stats, progress))
    }

    /// The cells of all pair factors together: the work of a whole compute.
    pub fn factor_cells(&self) -> u64 {
        with_engine!(self, e => e.factor_cells())
    }

    /// Whether pair `pair` keeps the safe distance over the whole straight motion
    /// `from + moves * t`, `t` in 0..=1 (task units). A pair's relative displacement is at
    /// most `rate * dt` over a fraction `dt` of the motion (`rate` the displacement gains
    /// times each axis's move), so a distance of delta plus `spare` frees the motion for
    /// `spare / rate`; the check advances by that much and measures again (conservative
    /// advancement) until it passes the end. Refused when the spare falls to
    /// [`MOTION_FLOOR`]. The certificate covers every configuration, not samples.
    pub fn pair_motion_free(&self, pair: usize, from: &[f64], moves: &[f64]) -> bool {
        let scene = self.scene();
        let p = &scene.pairs()[pair];
        let gains = self.pair_gains(pair);
        let rate: f64 = p
            .axes
            .iter()
            .zip(gains)
            .map(|(&k, g)| g * scene.axes()[k].to_internal(moves[k]).abs())
            .sum();
        let mut t: f64 = 0.0;
        loop {
            let config: Vec<f64> = from.iter().zip(moves).map(|(x, m)| x + m * t).collect();
            // A distance that would carry the advancement past the end finishes the motion
            // as well as any larger one: the search stops there.
            let finish = scene.safe_distance()
                + SLACK
                + (rate * (1.0 - t) * (1.0 + 1e-9)).max(2.0 * MOTION_FLOOR);
            let spare =
                self.pair_distance_capped(pair, &config, finish) - scene.safe_distance() - SLACK;
            if spare <= MOTION_FLOOR {
                return false;
            }
            if rate == 0.0 {
                return true;
            }
            t += spare / rate;
            if t >= 1.0 {
                return true;
            }
        }
    }

    /// Whether every pair keeps the safe distance over the straight motion
    /// `from + moves * t` (see [`Oracle::pair_motion_free`]), pairs in parallel.
    pub fn motion_free(&self, from: &[f64], moves: &[f64]) -> bool {
        (0..self.scene().pairs().len())
            .into_par_iter()
            .all(|p| self.pair_motion_free(p, from, moves))
    }

    /// Exact pair distances measured so far, by every question.
    pub fn distance_queries(&self) -> u64 {
        self.distance_queries.load(Ordering::Relaxed)
    }
}

/// Cell by cell, for the sweep: each pair decided exactly.
impl CollisionEngine for Oracle {
    type Scratch = Vec<f64>;

    fn scratch(&self) -> Vec<f64> {
        Vec::new()
    }

    fn collides(&self, config: &[f64], q: &mut Vec<f64>) -> bool {
        with_engine!(self, e => e.collides(config, q))
    }

    fn name(&self) -> &'static str {
        "fast"
    }
}

/// A scene's oracles, one per method and motion certification, each built the first time it
/// is asked for and kept (building samples the trees): what a long-lived front end (a Python
/// `Scene`, the viewer's server) holds so that repeated calls share them.
pub struct Oracles {
    scene: Arc<Scene>,
    /// One slot per method and motion certification, each filled on first use: building
    /// one oracle never holds up a caller of another (the viewer serves sections from one
    /// while a plan builds another).
    built: [std::sync::OnceLock<Arc<Oracle>>; 6],
}

impl Oracles {
    /// No oracle built yet for `scene`.
    pub fn new(scene: Arc<Scene>) -> Self {
        Oracles {
            scene,
            built: Default::default(),
        }
    }

    /// The scene they answer for.
    pub fn scene(&self) -> &Arc<Scene> {
        &self.scene
    }

    /// The oracle of `method`, its safe distance widened when `certify_motion`.
    pub fn get(&self, method: Method, certify_motion: bool) -> Arc<Oracle> {
        let slot = match method {
            Method::PointCloud => 0,
            Method::Surface { solid: false } => 2,
            Method::Surface { solid: true } => 4,
        } + usize::from(certify_motion);
        if let Some(built) = self.built[slot].get() {
            return built.clone();
        }
        // Built with no lock held, then offered: `get_or_init` would hold the cell while the
        // trees are built on rayon, whose waiting thread may steal the job of another call
        // that asks for the same oracle, and that call would then wait on the cell from
        // inside the build it waits for (two Dask units at once hung so in CI). Two calls
        // may both build; the first to finish is kept, and the same inputs give the same
        // oracle either way.
        let oracle = Oracle::new(self.scene.clone(), method);
        let oracle = Arc::new(if certify_motion {
            oracle.certify_motion()
        } else {
            oracle
        });
        let _ = self.built[slot].set(oracle);
        self.built[slot]
            .get()
            .expect("set by this call or another")
            .clone()
    }
}
