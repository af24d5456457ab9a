//! Computing a C-space: a scene's every cell decided by an engine ([`compute`]), with its
//! progress, cancellation, threads, checkpoint and reuse of earlier factors, and the record
//! of how it was made ([`crate::cspace::Meta`]). The sweep and the oracles do the work; this
//! module owns the choices around it, once, for the CLI, the Python package and the store.

use crate::checkpoint;
use crate::collision::{
    CollisionEngine, Engine, Known, Method, Oracle, PairFactor, ReferenceEngine, Stats,
    SurfaceReference, Variant, Work,
};
use crate::cspace::{self, BodyMeta, CSpace, EngineStats, FactorMeta, Meta, FORMAT_VERSION};
use crate::scene::Scene;
use crate::sweep;
use crate::{Error, Result, Setting};
use std::sync::atomic::{AtomicBool, AtomicU8, Ordering};
use std::sync::Arc;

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
    /// resumed; [`discard_checkpoint`] removes it once the output is written.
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
        let refuse = |setting: Setting, message: &str| Err(setting.refuse(message));
        match (self.engine, self.method) {
            _ if self.certify_motion && self.engine != Engine::Fast => refuse(
                Setting::CertifyMotion,
                "certifying motions needs the fast engine's displacement bounds",
            ),
            (Engine::Reference(_), _) if self.occupancy_only => refuse(
                Setting::OccupancyOnly,
                "the reference engine computes no factors: its output is the occupancy alone",
            ),
            (Engine::Reference(_), _) if self.reuse.is_some() => refuse(
                Setting::Reuse,
                "reusing factors needs the fast engine: the reference engine computes no factors",
            ),
            (Engine::Reference(Variant::PaperLiteral), Method::Surface { .. }) => refuse(
                Setting::PaperLiteral,
                "the paper's CheckLap as printed belongs to the point-cloud method: the \
                 surface method measures distances, not point boxes",
            ),
            _ => self.check_reuse(),
        }
    }

    /// Refuses an earlier C-space whose factors answer another question: another method,
    /// or with the safe distance widened for motions where this computation does not (or
    /// the other way round). Taking its factors would file one oracle's answers under
    /// another's. Factors of the same question whose inputs changed are recomputed, not
    /// refused.
    fn check_reuse(&self) -> Result<()> {
        let Some(old) = self.reuse else {
            return Ok(());
        };
        if old.meta().method == self.method.name()
            && old.meta().certify_motion == self.certify_motion
        {
            return Ok(());
        }
        Err(Error::Setting {
            setting: Setting::Reuse,
            message: format!(
                "the C-space to reuse was computed by method {} with certify-motion {}, this \
                 computation by method {} with certify-motion {}: its factors answer another \
                 question",
                old.meta().method,
                old.meta().certify_motion,
                self.method.name(),
                self.certify_motion
            ),
        })
    }
}

/// The payload that unwinds a cancelled computation out of its workers.
struct Cancelled;

/// The files in the checkpoint directory `dir` that no checkpoint wrote: a directory that
/// holds any is not one to use (its pieces are removed when the output is written).
pub fn checkpoint_foreign_files(dir: &std::path::Path) -> Vec<std::path::PathBuf> {
    checkpoint::Checkpoint::foreign_files(dir)
}

/// Removes the checkpoint directory `dir` of a finished computation (its pieces are in the
/// output now), and only what a checkpoint holds there.
pub fn discard_checkpoint(dir: &std::path::Path) -> Result<()> {
    checkpoint::Checkpoint::open(dir, "")?.remove()
}

/// The units of work [`compute`] reports progress in: cells for the reference engine, cells
/// of all pair factors for the fast engine.
pub fn work(scene: &Scene, engine: Engine) -> u64 {
    match engine {
        Engine::Reference(_) => scene.cell_count(),
        Engine::Fast => scene
            .pairs()
            .iter()
            .map(|p| {
                p.axes
                    .iter()
                    .map(|&k| scene.axes()[k].count as u64)
                    .product::<u64>()
            })
            .sum(),
    }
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
            setting: Setting::Threads,
            message: format!("{n} threads: give 1 to {MAX_THREADS}"),
        }),
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map_err(|e| Error::Setting {
                setting: Setting::Threads,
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
            .map(|c| (c, format!("{}/{name}", scene.input_hash())))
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
    let factors = factors.into_iter().map(|f| f.cells).collect();
    Ok(CSpace::from_parts(meta, occupancy, factors))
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
    let name = |i: usize| scene.bodies()[i].name.clone();
    Meta {
        format: FORMAT_VERSION,
        cspace_version: env!("CARGO_PKG_VERSION").into(),
        task: scene.task_path().display().to_string(),
        robot: scene.robot_name().to_string(),
        axes: scene.axes().to_vec(),
        safe_distance: scene.safe_distance(),
        point_spacing: scene.point_spacing(),
        sampling: scene.sampling().name().into(),
        method: method.name().into(),
        engine: engine.into(),
        variant: variant.name().into(),
        input_hash: scene.input_hash().to_string(),
        bodies: scene
            .bodies()
            .iter()
            .map(|b| BodyMeta {
                name: b.name.clone(),
                points: b.points.len(),
                moving: b.is_moving(),
            })
            .collect(),
        pairs: scene
            .pairs()
            .iter()
            .map(|p| [name(p.a), name(p.b)])
            .collect(),
        occupied_cells,
        occupancy_sha256: None,
        compute_seconds: 0.0,
        certify_motion,
        factors: factors
            .iter()
            .map(|&(pair, occupied_cells)| {
                let p = &scene.pairs()[pair];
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

/// A piece of the fast engine's work: pair `pair`'s factor over indices `first` of its first
/// axis (the whole axis for a file's factor, a slab for a store's unit).
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Piece {
    pub(crate) pair: usize,
    pub(crate) first: std::ops::Range<usize>,
}

impl Piece {
    /// Pair `pair`'s whole factor.
    pub(crate) fn whole(scene: &Scene, pair: usize) -> Piece {
        let first = scene.pairs()[pair].axes[0];
        Piece {
            pair,
            first: 0..scene.axes()[first].count,
        }
    }
}

/// Where finished pieces are kept, and found again when a run resumes: a checkpoint
/// directory beside a `.npz`, or a store.
pub(crate) trait Pieces {
    /// The cells and the work of `piece` when it was finished before, whole and checked.
    fn finished(&self, piece: &Piece) -> Result<Option<(Vec<u8>, Work)>>;
    /// Keeps finished `piece`.
    fn keep(&self, piece: &Piece, cells: &[u8], work: Work) -> Result<()>;
}

/// The one driver of the fast engine's work, for a file's factors and a store's units
/// alike: `piece` taken from `pieces` where it was finished before, otherwise computed by
/// `oracle` (with the occupancy alone wanted, over `known`'s box only where it can still
/// change the C-space) and kept; its work counted in `stats` either way. The factor, and
/// whether it was resumed.
pub(crate) fn run_piece(
    oracle: &Oracle,
    piece: &Piece,
    known: Option<&Known>,
    pieces: Option<&dyn Pieces>,
    stats: &Stats,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<(PairFactor, bool)> {
    let scene = oracle.scene();
    let axes = scene.pairs()[piece.pair].axes.clone();
    let mut shape: Vec<usize> = axes.iter().map(|&k| scene.axes()[k].count).collect();
    shape[0] = piece.first.len();
    let cells: usize = shape.iter().product();
    if let Some(pieces) = pieces {
        if let Some((found, work)) = pieces.finished(piece)? {
            if found.len() == cells {
                stats.add(work);
                progress(found.len() as u64);
                let factor = PairFactor {
                    pair: piece.pair,
                    shape,
                    axes,
                    cells: found,
                };
                return Ok((factor, true));
            }
        }
    }
    let before = stats.work();
    let whole_axis = piece.first == Piece::whole(scene, piece.pair).first;
    let factor = match known {
        Some(known) => oracle.pair_factor_unknown(piece.pair, known, stats, progress),
        None if whole_axis => oracle.pair_factor(piece.pair, stats, progress),
        None => oracle.pair_factor_slab(piece.pair, piece.first.clone(), stats, progress),
    };
    if let Some(pieces) = pieces {
        pieces.keep(piece, &factor.cells, stats.work() - before)?;
    }
    Ok((factor, false))
}

/// A checkpoint's pieces: whole factors, each found by everything its pair's decision
/// depends on (the pair's hash) and the method the checkpoint is for.
struct CheckpointPieces<'a> {
    checkpoint: &'a checkpoint::Checkpoint,
    scene: &'a Scene,
}

impl Pieces for CheckpointPieces<'_> {
    fn finished(&self, piece: &Piece) -> Result<Option<(Vec<u8>, Work)>> {
        let pair = &self.scene.pairs()[piece.pair];
        let cells = pair
            .axes
            .iter()
            .map(|&k| self.scene.axes()[k].count)
            .product();
        Ok(self.checkpoint.load(&pair.hash, cells))
    }

    fn keep(&self, piece: &Piece, cells: &[u8], work: Work) -> Result<()> {
        self.checkpoint
            .save(&self.scene.pairs()[piece.pair].hash, cells, work)
    }
}

/// The order in which pairs decide the occupancy alone, each against the cells the pairs
/// before it marked: pairs of few axes first, since their factors are small and their
/// collisions cover many cells of the pairs after them (on scene (a) of
/// bench/surface_vs_coal.py, ordering pairs of equal axes by size as well saved 3% of the
/// exact checks and no time). One order for a file and for a store's chunks.
pub(crate) fn occupancy_only_order(scene: &Scene, pairs: &mut [usize]) {
    pairs.sort_by_key(|&p| scene.pairs()[p].axes.len());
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
    // Surface factors of files that meshed primitives (before solids) are recomputed.
    let old = options.reuse.filter(|old| {
        options.method == Method::PointCloud || old.meta().format >= cspace::SURFACE_PIECES_FORMAT
    });
    let mut factors = Vec::with_capacity(scene.pairs().len());
    // The C-space so far, with the occupancy alone wanted.
    let known: Option<Vec<AtomicU8>> = options.occupancy_only.then(|| {
        let cells = usize::try_from(scene.cell_count()).expect("the grid fits (checked)");
        (0..cells).map(|_| AtomicU8::new(0)).collect()
    });
    let mut order: Vec<usize> = (0..scene.pairs().len()).collect();
    if known.is_some() {
        occupancy_only_order(scene, &mut order);
    }
    // A finished factor: kept, or with the occupancy alone wanted, marked and dropped (the
    // example's surface peak, about 93 MiB, is set by its largest factor either way).
    let whole = known.as_deref().map(|cells| Known::whole(scene, cells));
    let mut keep = |factor: PairFactor| match &whole {
        Some(known) => known.mark(&factor),
        None => factors.push(factor),
    };
    let saved = checkpoint.map(|checkpoint| CheckpointPieces { checkpoint, scene });
    for p in order {
        if let Some(cells) = reusable(scene, p, old) {
            reused.push(scene.pair_name(p).to_string());
            progress(cells.len() as u64);
            let axes = scene.pairs()[p].axes.clone();
            let shape = axes.iter().map(|&k| scene.axes()[k].count).collect();
            keep(PairFactor {
                pair: p,
                shape,
                axes,
                cells,
            });
            continue;
        }
        let piece = Piece::whole(scene, p);
        let sink = saved.as_ref().map(|s| s as &dyn Pieces);
        let (factor, was_resumed) =
            run_piece(oracle, &piece, whole.as_ref(), sink, &stats, progress)?;
        if was_resumed {
            resumed.push(scene.pair_name(p).to_string());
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
    let work = stats.work();
    let stats = EngineStats {
        factor_cells: oracle.factor_cells(),
        exact_checks: work.exact_checks,
        certified_boxes: work.certified_boxes,
        reused_factors: reused,
        resumed_factors: resumed,
    };
    Ok((occupancy, factors, stats))
}

/// The cells of pair `p`'s factor in `old`, if it has one for the same inputs.
fn reusable(scene: &Scene, p: usize, old: Option<&CSpace>) -> Option<Vec<u8>> {
    let old = old?;
    let k = old.meta().factors.iter().position(|f| {
        f.hash == scene.pairs()[p].hash
            && f.array_name() == format!("factor/{}", scene.pair_name(p))
    })?;
    Some(old.factors()[k].clone())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::example_scene;

    #[test]
    fn reuse_refuses_a_c_space_of_another_oracle() {
        let (_dir, scene) = example_scene(&[30.0, 35.0, 30.0, 35.0]);
        let old = compute(&scene, &ComputeOptions::default(), &|_| {}).unwrap();
        for (method, certify_motion) in [
            (Method::Surface { solid: false }, false),
            (Method::PointCloud, true),
        ] {
            let options = ComputeOptions {
                method,
                certify_motion,
                reuse: Some(&old),
                ..ComputeOptions::default()
            };
            let err = compute(&scene, &options, &|_| {}).unwrap_err();
            assert!(
                matches!(
                    &err,
                    Error::Setting {
                        setting: Setting::Reuse,
                        ..
                    }
                ),
                "{err}"
            );
        }
        let again = ComputeOptions {
            reuse: Some(&old),
            ..ComputeOptions::default()
        };
        let reused = compute(&scene, &again, &|_| {}).unwrap();
        assert_eq!(reused.occupancy(), old.occupancy());
        let stats = reused.meta().stats.as_ref().unwrap();
        assert_eq!(stats.reused_factors.len(), scene.pairs().len());
    }
}
