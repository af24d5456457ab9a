//! # cspace
//!
//! Configuration spaces of several robots, turrets or arms that share one workspace, computed
//! with the point-cloud method of Yerlikaya & Balkan (*Obtaining High-Dimensional
//! Configuration Space for Robotic Systems Operating in a Common Environment*).
//!
//! The pipeline, one module per stage:
//!
//! 1. [`scene`] reads a task file (TOML), its URDF robot and meshes, and builds a
//!    [`scene::Scene`]: bodies with point clouds at spacing `d_m`, the grid axes, the pairs
//!    to check.
//! 2. [`geometry`] holds shapes, sampling and bounding boxes; [`kinematics`] places links.
//! 3. [`collision`] decides whether a configuration collides: the
//!    [`collision::ReferenceEngine`] is the paper's Algorithm 2; the
//!    [`collision::FastEngine`] gives its answers from per-pair factors and certified boxes.
//!    A [`collision::Oracle`], one per method, answers every later stage's questions
//!    (distances, decisions, certified boxes, certified motions). Engines and oracles own
//!    their scene through an [`std::sync::Arc`], so that long-lived objects can hold them.
//! 4. [`sweep`] runs an engine over every cell of the grid (Algorithm 1), in parallel, or
//!    combines pair factors into the grid.
//!    [`grid::GridShape`] lays out every array of cells (C order, wrapping axes).
//! 5. [`cspace`] holds the result, a [`cspace::CSpace`], and writes `.npz` / `.npy`.
//!    `store` (feature `zarr`) holds it in a chunked Zarr store instead, computed in units
//!    that shards of a batch job or the workers of a Dask cluster run independently.
//! 6. [`plan`] finds paths: A* on the grid (n-D, or the paper's 2-D + 2-D), and RRT-Connect,
//!    RRT*, PRM over the continuous ranges through a [`plan::MotionSpace`].
//! 7. [`profile`] turns paths (and the grid sweep) into time-domain motion profiles.
//! 8. [`verify`] replays paths with exact distances, and certifies straight motions
//!    ([`verify::Certifier`], the continuous planners' motion space).
//! 9. `render` (feature `render`, on by default) draws sections, volumes, the scene and
//!    plots. The paper's case study end to end (`cspace reproduce`) and the benchmarks are
//!    the binary's (feature `cli`), not the library's.
//!
//! With `default-features = false` the library builds without the command line's and the
//! pictures' dependencies (clap, indicatif, plotters, image), as the Python package takes it.
//!
//! [`compute`] runs stages 3 to 5 in one call:
//!
//! ```no_run
//! use cspace::{scene::{LoadOptions, Scene}, ComputeOptions, Method};
//! use std::sync::Arc;
//! let scene = Arc::new(Scene::load("task.toml".as_ref(), &LoadOptions::default())?);
//! let options = ComputeOptions {
//!     method: Method::Surface { solid: false },
//!     ..ComputeOptions::default()
//! };
//! let cspace = cspace::compute(&scene, &options, &|_work_done| {})?;
//! println!("{} of {} cells collide", cspace.meta.occupied_cells, cspace.occupancy.len());
//! cspace.write_npz("dt.npz".as_ref())?;
//! # Ok::<(), cspace::Error>(())
//! ```

#![warn(missing_docs)]

pub mod checkpoint;
pub mod collision;
pub mod cspace;
mod error;
pub mod explore;
pub mod files;
#[doc(hidden)]
pub mod fuzzing;
pub mod geometry;
pub mod grid;
pub mod kinematics;
pub mod plan;
pub mod planning;
pub mod profile;
#[cfg(feature = "render")]
pub mod render;
pub mod scene;
#[cfg(feature = "zarr")]
pub mod store;
pub mod sweep;
#[cfg(test)]
mod testutil;
pub mod verify;

pub use error::{Error, Result};

use collision::{
    CollisionEngine, Known, Oracle, PairFactor, ReferenceEngine, Stats, SurfaceReference, Variant,
};
use cspace::{BodyMeta, CSpace, EngineStats, FactorMeta, Meta, FORMAT_VERSION};
use scene::Scene;
use std::sync::atomic::{AtomicBool, AtomicU8, Ordering};
use std::sync::Arc;

/// Which engine computes a C-space.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Engine {
    /// The paper's Algorithm 2 on every cell, with the given CheckLap.
    Reference(Variant),
    /// Factors and certified boxes: the reference's corrected answer, bit for bit.
    Fast,
}

/// How a pair's distance is measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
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

/// Options for [`compute`].
#[derive(Debug, Clone, Copy)]
pub struct ComputeOptions<'a> {
    /// The engine.
    pub engine: Engine,
    /// The distance measured.
    pub method: Method,
    /// Worker threads (all cores when `None`).
    pub threads: Option<usize>,
    /// Fast engine: keep delta plus half a grid step's motion, so that moves between
    /// neighbouring free cells are safe along their whole length.
    pub certify_motion: bool,
    /// An earlier C-space of the fast engine whose factors are taken where nothing they
    /// depend on changed (the paper's on-line case: an obstacle moved, added or removed).
    pub reuse: Option<&'a CSpace>,
    /// A directory where each finished piece (a factor of the fast engine, a block of cells
    /// of the reference engine) is saved at once, and from which a run interrupted before is
    /// resumed ([`checkpoint`]).
    pub checkpoint: Option<&'a std::path::Path>,
    /// Set from another thread (a Ctrl-C handler, a Python signal check) to stop the work at
    /// the next progress report: [`compute`] then returns [`Error::Interrupted`], with the
    /// checkpoint's finished pieces kept.
    pub cancel: Option<&'a AtomicBool>,
    /// Fast engine: the occupancy alone, without pair factors. Pairs are taken from the
    /// fewest axes up, and each decides only the cells that the pairs before it have not
    /// already marked colliding: far fewer exact checks on arms, where the C-obstacles of
    /// many pairs overlap. The occupancy is the same bytes; the file then holds no factors,
    /// so [`CSpace::blocking`] and [`cspace::regions::compare`] get no pairs from it and
    /// `reuse` nothing (planning still names a blocked end's pairs, from the scene).
    pub occupancy_only: bool,
}

impl Default for ComputeOptions<'_> {
    /// The fast engine, point clouds, all cores, nothing reused or saved.
    fn default() -> Self {
        ComputeOptions {
            engine: Engine::Fast,
            method: Method::PointCloud,
            threads: None,
            certify_motion: false,
            reuse: None,
            checkpoint: None,
            cancel: None,
            occupancy_only: false,
        }
    }
}

impl ComputeOptions<'_> {
    /// Refuses combinations that cannot mean what they say, before any work: motion
    /// certificates and reuse need the fast engine (its displacement bounds, its factors),
    /// and the paper's CheckLap as printed is the point-cloud method's. [`compute`] checks
    /// them itself.
    pub fn check(&self) -> Result<()> {
        let refuse = |location: &str, message: &str| {
            Err(Error::Setting {
                setting: location.into(),
                message: message.into(),
            })
        };
        match (self.engine, self.method) {
            _ if self.certify_motion && self.engine != Engine::Fast => refuse(
                "certify-motion",
                "certifying motions needs the fast engine's displacement bounds",
            ),
            (Engine::Reference(_), _) if self.occupancy_only => refuse(
                "occupancy-only",
                "the reference engine computes no factors: its output is the occupancy alone",
            ),
            (Engine::Reference(_), _) if self.reuse.is_some() => refuse(
                "reuse",
                "reusing factors needs the fast engine: the reference engine computes no factors",
            ),
            (Engine::Reference(Variant::PaperLiteral), Method::Surface { .. }) => refuse(
                "variant",
                "the paper's CheckLap as printed belongs to the point-cloud method: the \
                 surface method measures distances, not point boxes",
            ),
            _ => Ok(()),
        }
    }
}

/// The payload that unwinds a cancelled computation out of its workers.
struct Cancelled;

/// The units of work [`compute`] reports progress in: cells for the reference engine, cells
/// of all pair factors for the fast engine.
pub fn work(scene: &Scene, engine: Engine) -> u64 {
    match engine {
        Engine::Reference(_) => scene.cell_count(),
        Engine::Fast => scene
            .pairs
            .iter()
            .map(|p| {
                p.axes
                    .iter()
                    .map(|&k| scene.axes[k].count as u64)
                    .product::<u64>()
            })
            .sum(),
    }
}

/// Every checked pair's exact distance and collision flag at each of `configs` (task units,
/// checked with [`Scene::check_config`] first), in parallel: the reference engines' answers
/// for `method` (point clouds with `variant`'s CheckLap, or surfaces). Stops with
/// [`Error::Interrupted`] once `cancel` is set.
pub fn query(
    scene: &Arc<Scene>,
    method: Method,
    variant: Variant,
    configs: &[Vec<f64>],
    cancel: Option<&AtomicBool>,
) -> Result<Vec<collision::QueryReport>> {
    use rayon::prelude::*;
    for (k, c) in configs.iter().enumerate() {
        scene.check_config(c, &format!("configuration {}", k + 1))?;
    }
    let stopped = || cancel.is_some_and(|c| c.load(Ordering::Relaxed));
    let answered: Option<Vec<_>> = match method {
        Method::PointCloud => {
            let engine = ReferenceEngine::new(scene.clone(), variant);
            configs
                .par_iter()
                .map(|c| (!stopped()).then(|| engine.query(c)))
                .collect()
        }
        Method::Surface { solid } => {
            let engine = SurfaceReference::new(scene.clone(), solid);
            configs
                .par_iter()
                .map(|c| (!stopped()).then(|| engine.query(c)))
                .collect()
        }
    };
    answered.ok_or(Error::Interrupted)
}

/// The most worker threads [`compute`] starts: more only add start-up time (100,000 threads
/// took minutes for a job of 0.05 s).
pub const MAX_THREADS: usize = 1024;

/// Computes the C-space of `scene` and records how it was made. `progress` is told how
/// much work ([`work`]) was finished, piece by piece.
pub fn compute(
    scene: &Arc<Scene>,
    options: &ComputeOptions,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<CSpace> {
    let Some(cancel) = options.cancel else {
        return compute_on_threads(scene, options, progress);
    };
    // rayon has no cancellation: a worker that sees the flag at a progress report unwinds
    // (without the panic hook: `resume_unwind`), rayon carries the unwinding to this thread,
    // and every other worker stops at its own next report. No loop needs a flag of its own.
    let checked = |done: u64| {
        if cancel.load(Ordering::Relaxed) {
            std::panic::resume_unwind(Box::new(Cancelled));
        }
        progress(done)
    };
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        compute_on_threads(scene, options, &checked)
    })) {
        Ok(result) => result,
        Err(payload) if payload.is::<Cancelled>() => Err(Error::Interrupted),
        Err(payload) => std::panic::resume_unwind(payload),
    }
}

fn compute_on_threads(
    scene: &Arc<Scene>,
    options: &ComputeOptions,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<CSpace> {
    match options.threads {
        Some(n) if n == 0 || n > MAX_THREADS => Err(Error::Setting {
            setting: "threads".into(),
            message: format!("{n} threads: give 1 to {MAX_THREADS}"),
        }),
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map_err(|e| Error::Setting {
                setting: "threads".into(),
                message: e.to_string(),
            })?
            .install(|| compute_here(scene, options, progress)),
        None => compute_here(scene, options, progress),
    }
}

fn compute_here(
    scene: &Arc<Scene>,
    options: &ComputeOptions,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<CSpace> {
    sweep::check_grid_fits(scene)?;
    options.check()?;
    let started = std::time::Instant::now();
    let checkpoint = match options.checkpoint {
        Some(dir) => Some(checkpoint::Checkpoint::open(
            dir,
            &checkpoint_method(options),
        )?),
        None => None,
    };
    let blocks = |name: &str| {
        checkpoint
            .as_ref()
            .map(|c| (c, format!("{}/{name}", scene.input_hash)))
    };
    let (occupancy, factors, stats, engine_name, variant) = match (options.engine, options.method) {
        (Engine::Reference(variant), Method::PointCloud) => {
            let engine = ReferenceEngine::new(scene.clone(), variant);
            let key = blocks(variant.name());
            let key = key.as_ref().map(|(c, k)| (*c, k.as_str()));
            let occupancy = sweep::sweep(scene, &engine, progress, key)?;
            (occupancy, Vec::new(), None, engine.name(), variant)
        }
        (Engine::Reference(_), Method::Surface { solid }) => {
            let engine = SurfaceReference::new(scene.clone(), solid);
            let key = blocks("surface-reference");
            let key = key.as_ref().map(|(c, k)| (*c, k.as_str()));
            let occupancy = sweep::sweep(scene, &engine, progress, key)?;
            (
                occupancy,
                Vec::new(),
                None,
                engine.name(),
                Variant::Corrected,
            )
        }
        (Engine::Fast, method) => {
            let mut oracle = Oracle::new(scene.clone(), method);
            if options.certify_motion {
                oracle = oracle.certify_motion();
            }
            let (o, f, s) = fast(scene, &oracle, options, checkpoint.as_ref(), progress)?;
            (o, f, Some(s), oracle.name(), Variant::Corrected)
        }
    };
    let compute_seconds = started.elapsed().as_secs_f64();
    let factor_counts: Vec<(usize, u64)> = factors
        .iter()
        .map(|f| (f.pair, f.cells.iter().filter(|&&c| c == 1).count() as u64))
        .collect();
    let mut meta = meta_of(
        scene,
        options.method,
        options.certify_motion,
        (engine_name, variant),
        occupancy.iter().filter(|&&c| c == 1).count() as u64,
        &factor_counts,
        stats,
    );
    meta.compute_seconds = compute_seconds;
    let mut cspace = CSpace {
        meta,
        occupancy,
        factors: factors.into_iter().map(|f| f.cells).collect(),
    };
    cspace.seal();
    Ok(cspace)
}

/// How a C-space of `scene` was made: `factors` lists each factor's pair and occupied
/// cells, in file order. Hashes are left to [`CSpace::seal`] and the time to the caller.
pub(crate) fn meta_of(
    scene: &Scene,
    method: Method,
    certify_motion: bool,
    (engine, variant): (&str, Variant),
    occupied_cells: u64,
    factors: &[(usize, u64)],
    stats: Option<EngineStats>,
) -> Meta {
    let name = |i: usize| scene.bodies[i].name.clone();
    Meta {
        format: FORMAT_VERSION,
        cspace_version: env!("CARGO_PKG_VERSION").into(),
        task: scene.task_path.display().to_string(),
        robot: scene.robot_name.clone(),
        axes: scene.axes.clone(),
        safe_distance: scene.safe_distance,
        point_spacing: scene.point_spacing,
        sampling: scene.sampling.name().into(),
        method: method.name().into(),
        engine: engine.into(),
        variant: variant.name().into(),
        input_hash: scene.input_hash.clone(),
        bodies: scene
            .bodies
            .iter()
            .map(|b| BodyMeta {
                name: b.name.clone(),
                points: b.points.len(),
                moving: b.is_moving(),
            })
            .collect(),
        pairs: scene.pairs.iter().map(|p| [name(p.a), name(p.b)]).collect(),
        occupied_cells,
        occupancy_sha256: None,
        compute_seconds: 0.0,
        certify_motion,
        factors: factors
            .iter()
            .map(|&(pair, occupied_cells)| {
                let p = &scene.pairs[pair];
                FactorMeta {
                    a: name(p.a),
                    b: name(p.b),
                    axes: p.axes.clone(),
                    occupied_cells,
                    hash: p.hash.clone(),
                    sha256: None,
                }
            })
            .collect(),
        stats,
    }
}

/// What a checkpoint's pieces were computed by, besides the scene.
fn checkpoint_method(options: &ComputeOptions) -> String {
    format!(
        "{}{}{}{}",
        options.method.name(),
        // Surface pieces saved before primitives were solids are not resumed.
        if options.method == Method::PointCloud {
            ""
        } else {
            "+pieces"
        },
        if options.certify_motion {
            "+certify-motion"
        } else {
            ""
        },
        // Factors left undecided where earlier pairs collide are resumed only by a run
        // that leaves the same cells undecided.
        if options.occupancy_only {
            "+occupancy-only"
        } else {
            ""
        }
    )
}

/// The fast engine's factors (taken from `options.reuse` or the checkpoint where possible,
/// each new one saved to the checkpoint), the grid they give, and the work done.
fn fast(
    scene: &Scene,
    oracle: &Oracle,
    options: &ComputeOptions,
    checkpoint: Option<&checkpoint::Checkpoint>,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<(Vec<u8>, Vec<PairFactor>, EngineStats)> {
    let stats = Stats::default();
    let mut reused = Vec::new();
    let mut resumed = Vec::new();
    let old = options.reuse.filter(|old| {
        old.meta.method == options.method.name()
            && old.meta.certify_motion == options.certify_motion
            && (options.method == Method::PointCloud
                || old.meta.format >= cspace::SURFACE_PIECES_FORMAT)
    });
    let mut factors = Vec::with_capacity(scene.pairs.len());
    // The C-space so far, with the occupancy alone wanted.
    let known: Option<Vec<AtomicU8>> = options.occupancy_only.then(|| {
        let cells = usize::try_from(scene.cell_count()).expect("the grid fits (checked)");
        (0..cells).map(|_| AtomicU8::new(0)).collect()
    });
    let mut order: Vec<usize> = (0..scene.pairs.len()).collect();
    if known.is_some() {
        // Pairs of few axes first: their factors are small, and their collisions cover many
        // cells of the pairs after them (on scene (a) of bench/surface_vs_coal.py, ordering
        // pairs of equal axes by size as well saved 3% of the exact checks and no time).
        order.sort_by_key(|&p| scene.pairs[p].axes.len());
    }
    // A finished factor: kept, or with the occupancy alone wanted, marked and dropped (the
    // example's surface peak, about 93 MiB, is set by its largest factor either way).
    let whole = known.as_deref().map(|cells| Known::whole(scene, cells));
    let mut keep = |factor: PairFactor| match &whole {
        Some(known) => known.mark(&factor),
        None => factors.push(factor),
    };
    for p in order {
        let axes = scene.pairs[p].axes.clone();
        let shape: Vec<usize> = axes.iter().map(|&k| scene.axes[k].count).collect();
        let cells: usize = shape.iter().product();
        let hash = &scene.pairs[p].hash;
        let taken = match reusable(scene, p, old) {
            Some(cells) => {
                reused.push(pair_name(scene, p));
                Some(cells)
            }
            None => checkpoint
                .and_then(|c| c.load(hash, cells))
                .map(|(cells, work)| {
                    resumed.push(pair_name(scene, p));
                    stats
                        .exact_checks
                        .fetch_add(work.exact_checks, Ordering::Relaxed);
                    stats
                        .certified_boxes
                        .fetch_add(work.certified_boxes, Ordering::Relaxed);
                    cells
                }),
        };
        if let Some(cells) = taken {
            progress(cells.len() as u64);
            keep(PairFactor {
                pair: p,
                shape,
                axes,
                cells,
            });
            continue;
        }
        let before = (
            stats.exact_checks.load(Ordering::Relaxed),
            stats.certified_boxes.load(Ordering::Relaxed),
        );
        let factor = match &whole {
            Some(known) => oracle.pair_factor_unknown(p, known, &stats, progress),
            None => oracle.pair_factor(p, &stats, progress),
        };
        if let Some(c) = checkpoint {
            let work = checkpoint::FactorWork {
                exact_checks: stats.exact_checks.load(Ordering::Relaxed) - before.0,
                certified_boxes: stats.certified_boxes.load(Ordering::Relaxed) - before.1,
            };
            c.save(hash, &factor.cells, work)?;
        }
        keep(factor);
    }
    let (occupancy, factors) = match known {
        Some(known) => (
            known.into_iter().map(AtomicU8::into_inner).collect(),
            factors,
        ),
        None => (sweep::combine(scene, &factors)?, factors),
    };
    let stats = EngineStats {
        factor_cells: oracle.factor_cells(),
        exact_checks: stats.exact_checks.load(Ordering::Relaxed),
        certified_boxes: stats.certified_boxes.load(Ordering::Relaxed),
        reused_factors: reused,
        resumed_factors: resumed,
    };
    Ok((occupancy, factors, stats))
}

fn pair_name(scene: &Scene, p: usize) -> String {
    let pair = &scene.pairs[p];
    format!(
        "{}--{}",
        scene.bodies[pair.a].name, scene.bodies[pair.b].name
    )
}

/// The cells of pair `p`'s factor in `old`, if it has one for the same inputs.
fn reusable(scene: &Scene, p: usize, old: Option<&CSpace>) -> Option<Vec<u8>> {
    let old = old?;
    let k = old.meta.factors.iter().position(|f| {
        f.hash == scene.pairs[p].hash && f.array_name() == format!("factor/{}", pair_name(scene, p))
    })?;
    Some(old.factors[k].clone())
}
