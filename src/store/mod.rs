//! C-spaces in Zarr (v3) stores, chunked and compressed, computed in independent units of
//! work so that shards of a batch job or the workers of a cluster can share one computation.
//!
//! A store `cs.zarr` holds `occupancy` (uint8 over the task's axes) and one array per pair
//! factor, `factor/<a>--<b>` (uint8 over the pair's axes), each compressed with zstd, and the
//! C-space's [`Meta`] as the root group's `cspace_meta` attribute once it is finished;
//! zarr-python, xarray and `dask.array.from_zarr` read them. The work is cut into units:
//! a slab of a pair factor (a range of its first axis, one chunk of the factor's array), then
//! a chunk of the occupancy (the OR of the factors over the chunk's cells). A unit is a pure
//! function of the task's inputs and its name: it writes whole chunks, then a marker under
//! `.cspace/done/` (written last, atomically), so a unit run twice writes the same bytes,
//! units run in any order on any machine, and a rerun does only the units without markers.
//! `.cspace/plan.json` records what the store computes (input hash, method, layout); a store
//! is refused for another task.
//!
//! A finished store is read without loading it ([`open`], [`StoredCSpace`]): boxes of cells
//! are assembled from chunks, each checked against its unit's marker (count and content
//! hash) as it is read, and a planner looks cells up through a bounded [`ChunkCache`].

use crate::collision::Method;
use crate::collision::{Known, Oracle, Stats, Work};
use crate::cspace::{
    combine_factors, first_difference_from_factors, CSpace, EngineStats, Meta, Regions,
};
use crate::files::available_memory;
use crate::grid::GridShape;
use crate::scene::Scene;
use crate::{Error, Result};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicU8;
use std::sync::Arc;
use zarrs::array::{Array, ArrayBuilder};
use zarrs::filesystem::FilesystemStore;
use zarrs::group::{Group, GroupBuilder};

mod stored;
mod units;

pub use stored::{ChunkCache, StoredCSpace};

/// Cells a chunk aims at (4 MiB of uint8 before compression): large enough that a store of
/// 10^9 cells has a few hundred chunks, small enough that a unit's memory stays far below
/// a worker's.
const TARGET_CHUNK_CELLS: usize = 1 << 22;

/// zstd level of every chunk: fast, and occupancy compresses well at any level.
const ZSTD_LEVEL: i32 = 3;

/// Version of the store's plan and markers.
const STORE_FORMAT: u32 = 1;

/// The plan's version with the occupancy alone wanted: versions before it know no such
/// stores, and refuse the plan rather than look for the factor units it does not have.
const OCCUPANCY_ONLY_FORMAT: u32 = 2;

/// A unit of work.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Unit {
    /// Slab `slab` (a chunk along the first axis) of pair `pair`'s factor.
    Factor {
        /// The pair (index into [`Scene::pairs`]).
        pair: usize,
        /// The slab.
        slab: usize,
    },
    /// Chunk `chunk` (flat index over the occupancy's chunk grid) of the occupancy.
    Or {
        /// The chunk.
        chunk: usize,
    },
}

impl Unit {
    /// The unit's name, as markers, shards and cluster tasks refer to it.
    pub fn name(&self) -> String {
        match self {
            Unit::Factor { pair, slab } => format!("factor-{pair}-{slab}"),
            Unit::Or { chunk } => format!("or-{chunk}"),
        }
    }
}

/// What a store computes, recorded when it is created.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Plan {
    format: u32,
    input_hash: String,
    method: String,
    certify_motion: bool,
    /// The occupancy's chunk shape.
    chunks: Vec<usize>,
    /// Per pair, its factor's slab length along its first axis.
    slabs: Vec<usize>,
    /// The occupancy alone: pairs spanning every axis the chunks cut are decided in the
    /// occupancy's units, against the chunk's cells known colliding, and store no factor.
    #[serde(default)]
    occupancy_only: bool,
}

/// What a finished unit recorded.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
struct Done {
    occupied_cells: u64,
    /// SHA-256 of the chunk the unit wrote, as its cells decode (a whole chunk, edge chunks
    /// padded with zeros): a chunk re-encoded with the same count of occupied cells is
    /// refused by it. Markers written before it have none, and their stores are refused.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    chunk_sha256: Option<String>,
    #[serde(flatten)]
    work: Work,
}

/// How a store's cells are computed, besides its scene and method.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct StoreOptions {
    /// Cells keep delta plus half a grid step's motion (`--certify-motion`).
    pub certify_motion: bool,
    /// The occupancy alone (`--occupancy-only`): a pair spanning every axis the occupancy's
    /// chunks cut is decided in the occupancy's units, chunk by chunk, only where the pairs
    /// before it left the chunk's cells free, and stores no factor; the others are computed
    /// as factor units, as without it. The same occupancy, with far fewer exact checks on
    /// arms; the finished store names no factors.
    pub occupancy_only: bool,
}

/// A store being computed (or finished) for one scene and method.
pub struct Store {
    path: PathBuf,
    storage: Arc<FilesystemStore>,
    scene: Arc<Scene>,
    method: Method,
    plan: Plan,
}

/// The occupancy's default chunk shape over `counts`: the trailing axes whole while they fit
/// about 4 MiB of cells, the next one cut to fit, the leading ones a cell thick.
pub fn default_chunks(counts: &[usize]) -> Vec<usize> {
    let mut chunks = vec![1; counts.len()];
    let mut cells = 1usize;
    for k in (0..counts.len()).rev() {
        if cells.saturating_mul(counts[k]) <= TARGET_CHUNK_CELLS {
            chunks[k] = counts[k];
            cells *= counts[k];
        } else {
            chunks[k] = (TARGET_CHUNK_CELLS / cells).clamp(1, counts[k]);
            break;
        }
    }
    chunks
}

/// The most occupancy chunks a store may have: each is a file and a unit with its marker,
/// and `--chunks 1,1,1,1` on an 81 KB grid made 95,626 files in 1,476 s.
pub const MAX_STORE_CHUNKS: usize = 10_000;

/// Chunks smaller than this (cells, bytes before compression) are refused when the layout
/// makes more than [`SMALL_CHUNKS_ALLOWED`] of them: a file per few cells costs more in
/// metadata, markers and their checks than the cells it holds.
pub const MIN_CHUNK_CELLS: usize = 4096;

/// See [`MIN_CHUNK_CELLS`].
pub const SMALL_CHUNKS_ALLOWED: usize = 1000;

/// Refuses a chunk shape that is not one length per axis within the axis, or that would make
/// too many or too small chunks, suggesting the default.
fn check_chunks(chunks: &[usize], counts: &[usize]) -> Result<()> {
    let refuse = |message: String| Error::Setting {
        setting: crate::Setting::Chunks,
        message,
    };
    if chunks.len() != counts.len() || chunks.iter().zip(counts).any(|(&c, &n)| c == 0 || c > n) {
        return Err(refuse(format!(
            "{chunks:?}: give one chunk length per axis, each from 1 to the axis's {counts:?} cells"
        )));
    }
    let number: usize = chunks
        .iter()
        .zip(counts)
        .map(|(&c, &n)| n.div_ceil(c))
        .fold(1, usize::saturating_mul);
    let cells: usize = chunks.iter().product();
    let suggested = default_chunks(counts)
        .iter()
        .map(usize::to_string)
        .collect::<Vec<_>>()
        .join(",");
    if number > MAX_STORE_CHUNKS {
        return Err(refuse(format!(
            "{chunks:?} cuts the grid into {number} chunks (a file and a unit each), more than \
             {MAX_STORE_CHUNKS}: use larger chunks, e.g. the default {suggested}"
        )));
    }
    if cells < MIN_CHUNK_CELLS && number > SMALL_CHUNKS_ALLOWED {
        return Err(refuse(format!(
            "{chunks:?} makes {number} chunks of {cells} cells: chunks under {MIN_CHUNK_CELLS} \
             cells are allowed up to {SMALL_CHUNKS_ALLOWED} of them; use larger chunks, e.g. the \
             default {suggested}"
        )));
    }
    Ok(())
}

fn slab_length(counts: &[usize]) -> usize {
    let rest: usize = counts[1..].iter().product::<usize>().max(1);
    (TARGET_CHUNK_CELLS / rest).clamp(1, counts[0])
}

fn bad(path: &Path, message: impl Into<String>) -> Error {
    Error::CSpaceFile {
        path: path.into(),
        message: message.into(),
    }
}

fn zarr_error(path: &Path, e: impl std::fmt::Display) -> Error {
    bad(path, format!("zarr: {e}"))
}

/// SHA-256 in hex of a chunk of `size` cells whose first cells are `cells` and the rest
/// zeros (the padding of an edge chunk), as the store's readers decode it.
fn chunk_sha256(cells: &[u8], size: usize) -> String {
    use sha2::{Digest, Sha256};
    let mut h = Sha256::new();
    h.update(cells);
    let zeros = [0u8; 4096];
    let mut left = size.saturating_sub(cells.len());
    while left > 0 {
        let n = left.min(zeros.len());
        h.update(&zeros[..n]);
        left -= n;
    }
    h.finalize().iter().map(|b| format!("{b:02x}")).collect()
}

/// Chunk `chunk` (chunk indices, of shape `chunk_shape`) of the array `name` in the store at
/// `path`, whole (edge chunks padded with zeros), checked against the marker of `unit`, the
/// unit that wrote it: cells 0 or 1, the occupied count and the content hash it recorded.
/// A chunk of zeros is not written (Zarr's fill value): a chunk file that went missing
/// reads as zeros, and its marker refuses it.
fn read_checked_chunk(
    path: &Path,
    array: &Array<FilesystemStore>,
    name: &str,
    chunk: &[usize],
    chunk_shape: &[usize],
    unit: &str,
) -> Result<Vec<u8>> {
    let size: usize = chunk_shape.iter().product();
    let indices: Vec<u64> = chunk.iter().map(|&i| i as u64).collect();
    let at = || format!("chunk {chunk:?} of {name}");
    let cells = array
        .retrieve_chunk_if_exists::<Vec<u8>>(&indices)
        .map_err(|e| bad(path, format!("{} cannot be read: zarr: {e}", at())))?
        .unwrap_or_else(|| vec![0; size]);
    if cells.len() != size {
        return Err(bad(
            path,
            format!("{} holds {} cells, not {size}", at(), cells.len()),
        ));
    }
    if cells.iter().any(|&c| c > 1) {
        return Err(bad(
            path,
            format!("{} holds cells other than 0 and 1", at()),
        ));
    }
    let marker = path
        .join(".cspace")
        .join("done")
        .join(format!("{unit}.json"));
    let recorded: Done = std::fs::read(&marker)
        .ok()
        .and_then(|text| serde_json::from_slice(&text).ok())
        .ok_or_else(|| {
            bad(
                path,
                format!("unit {unit}, which wrote {}, has no readable marker", at()),
            )
        })?;
    let altered = || {
        format!(
            "the store was altered (remove the marker {} and compute again)",
            marker.display()
        )
    };
    let occupied = cells.iter().filter(|&&c| c == 1).count() as u64;
    if occupied != recorded.occupied_cells {
        return Err(bad(
            path,
            format!(
                "{} holds {occupied} occupied cells, unit {unit} wrote {}: {}",
                at(),
                recorded.occupied_cells,
                altered()
            ),
        ));
    }
    let Some(recorded_sha256) = recorded.chunk_sha256 else {
        return Err(bad(
            path,
            format!(
                "unit {unit}, which wrote {}, recorded no content hash (a store written before \
                 cspace checked chunks' contents): compute it again",
                at()
            ),
        ));
    };
    if chunk_sha256(&cells, size) != recorded_sha256 {
        return Err(bad(
            path,
            format!(
                "{} is not the chunk unit {unit} wrote (its content hash differs): {}",
                at(),
                altered()
            ),
        ));
    }
    Ok(cells)
}

fn factor_name(scene: &Scene, pair: usize) -> String {
    let p = &scene.pairs()[pair];
    format!(
        "/factor/{}--{}",
        scene.bodies()[p.a].name,
        scene.bodies()[p.b].name
    )
}

/// Writes `bytes` to `path` through a temporary file and a rename, so that a reader sees
/// the whole file or none.
/// Temporaries left by processes that were killed are removed by the next writer of the
/// same file.
fn write_whole(path: &Path, bytes: &[u8]) -> Result<()> {
    use std::io::Write;
    let mut temporary = crate::files::Temporary::create(path, "tmp")?;
    temporary
        .file()
        .write_all(bytes)
        .map_err(|e| Error::io(path, e))?;
    temporary.commit_unsynced()
}

impl Store {
    /// Opens the store at `path` for `scene` by `method`, creating it when it does not exist.
    /// `chunks` overrides the occupancy's chunk shape (it must match an existing store's).
    /// Several processes may open one new store at once: one creates it, the others wait for
    /// its plan. Refuses a store made for other inputs, another method, another layout, or
    /// with or without the occupancy alone where it was made otherwise.
    pub fn open(
        path: &Path,
        scene: Arc<Scene>,
        method: Method,
        options: StoreOptions,
        chunks: Option<Vec<usize>>,
    ) -> Result<Store> {
        let counts: Vec<usize> = scene.axes().iter().map(|a| a.count).collect();
        if let Some(c) = &chunks {
            check_chunks(c, &counts)?;
        }
        let wanted = Plan {
            format: if options.occupancy_only {
                OCCUPANCY_ONLY_FORMAT
            } else {
                STORE_FORMAT
            },
            input_hash: scene.input_hash().to_string(),
            method: method.name().into(),
            certify_motion: options.certify_motion,
            chunks: chunks.clone().unwrap_or_else(|| default_chunks(&counts)),
            slabs: scene
                .pairs()
                .iter()
                .map(|p| slab_length(&p.axes.iter().map(|&k| counts[k]).collect::<Vec<_>>()))
                .collect(),
            occupancy_only: options.occupancy_only,
        };
        let control = path.join(".cspace");
        let plan_file = control.join("plan.json");
        if path.exists() && !path.is_dir() {
            return Err(bad(path, "is not a directory: a Zarr store is one"));
        }
        std::fs::create_dir_all(path).map_err(|e| Error::io(path, e))?;
        let creator = match std::fs::create_dir(&control) {
            Ok(()) => true,
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => false,
            Err(e) => return Err(Error::io(&control, e)),
        };
        let storage = Arc::new(FilesystemStore::new(path).map_err(|e| zarr_error(path, e))?);
        let mut store = Store {
            path: path.into(),
            storage,
            scene,
            method,
            plan: wanted.clone(),
        };
        if creator {
            store.create_arrays()?;
            std::fs::create_dir_all(control.join("done")).map_err(|e| Error::io(&control, e))?;
            let text = serde_json::to_vec_pretty(&wanted).expect("the plan serialises");
            write_whole(&plan_file, &text)?;
            return Ok(store);
        }
        // Another process creates it, or did: wait for its plan (written last).
        let clock = std::time::Instant::now();
        while !plan_file.exists() {
            if clock.elapsed().as_secs() > 120 {
                return Err(bad(
                    path,
                    "has no plan after 2 minutes: its creation was interrupted; remove the store and start again",
                ));
            }
            std::thread::sleep(std::time::Duration::from_millis(50));
        }
        let text = std::fs::read(&plan_file).map_err(|e| Error::io(&plan_file, e))?;
        let found: Plan = serde_json::from_slice(&text)
            .map_err(|e| bad(&plan_file, format!("not a store plan: {e}")))?;
        let chunks_differ = chunks.is_some() && found.chunks != wanted.chunks;
        if found.format != wanted.format
            || found.input_hash != wanted.input_hash
            || found.method != wanted.method
            || found.certify_motion != wanted.certify_motion
            || found.occupancy_only != wanted.occupancy_only
            || found.slabs != wanted.slabs
            || chunks_differ
        {
            return Err(bad(
                path,
                format!(
                    "holds another computation (method {}, certify-motion {}, occupancy-only {}, \
                     chunks {:?}, inputs {}): remove it or write to another store",
                    found.method,
                    found.certify_motion,
                    found.occupancy_only,
                    found.chunks,
                    &found.input_hash[..found.input_hash.len().min(12)]
                ),
            ));
        }
        store.plan = found;
        store.check_layout(&plan_file)?;
        Ok(store)
    }

    /// Refuses a plan whose layout is not its arrays' (an edited `plan.json`): units would
    /// write chunks where the arrays' chunk grid does not put them.
    fn check_layout(&self, plan_file: &Path) -> Result<()> {
        let counts: Vec<usize> = self.scene.axes().iter().map(|a| a.count).collect();
        let chunks = &self.plan.chunks;
        let edited = |what: String| {
            bad(
                plan_file,
                format!("{what}: the plan was edited; remove the store and compute again"),
            )
        };
        if chunks.len() != counts.len()
            || chunks.iter().zip(&counts).any(|(&c, &n)| c == 0 || c > n)
        {
            return Err(edited(format!(
                "chunks {chunks:?} do not fit the grid {counts:?}"
            )));
        }
        let chunk_shape = |name: &str| -> Result<Vec<usize>> {
            let array = self.array(name)?;
            array
                .chunk_shape_usize(&vec![0; array.dimensionality()])
                .map_err(|e| zarr_error(&self.path, e))
        };
        let found = chunk_shape("/occupancy")?;
        if &found != chunks {
            return Err(edited(format!(
                "chunks {chunks:?} are not the occupancy's {found:?}"
            )));
        }
        for (p, pair) in self.scene.pairs().iter().enumerate() {
            if self.decided_in_occupancy(p) {
                continue;
            }
            let name = factor_name(&self.scene, p);
            let found = chunk_shape(&name)?;
            if found.first() != Some(&self.plan.slabs[p]) || found.len() != pair.axes.len() {
                return Err(edited(format!(
                    "the slabs of {name} are {found:?}, the plan's {}",
                    self.plan.slabs[p]
                )));
            }
        }
        Ok(())
    }

    fn create_arrays(&self) -> Result<()> {
        let scene = &self.scene;
        let path = &self.path;
        let root = GroupBuilder::new()
            .build(self.storage.clone(), "/")
            .map_err(|e| zarr_error(path, e))?;
        root.store_metadata().map_err(|e| zarr_error(path, e))?;
        GroupBuilder::new()
            .build(self.storage.clone(), "/factor")
            .map_err(|e| zarr_error(path, e))?
            .store_metadata()
            .map_err(|e| zarr_error(path, e))?;
        let counts: Vec<u64> = scene.axes().iter().map(|a| a.count as u64).collect();
        let names: Vec<String> = scene.axes().iter().map(|a| a.joint.clone()).collect();
        self.create_array("/occupancy", counts, &self.plan.chunks, names)?;
        for (p, pair) in scene.pairs().iter().enumerate() {
            if self.decided_in_occupancy(p) {
                continue;
            }
            let counts: Vec<u64> = pair
                .axes
                .iter()
                .map(|&k| scene.axes()[k].count as u64)
                .collect();
            let mut chunks: Vec<usize> = counts.iter().map(|&n| n as usize).collect();
            chunks[0] = self.plan.slabs[p];
            let names = pair
                .axes
                .iter()
                .map(|&k| scene.axes()[k].joint.clone())
                .collect();
            self.create_array(&factor_name(scene, p), counts, &chunks, names)?;
        }
        Ok(())
    }

    fn create_array(
        &self,
        name: &str,
        shape: Vec<u64>,
        chunks: &[usize],
        dimensions: Vec<String>,
    ) -> Result<()> {
        let chunks: Vec<u64> = chunks.iter().map(|&c| c as u64).collect();
        let array = ArrayBuilder::new(shape, chunks, zarrs::array::data_type::uint8(), 0u8)
            .bytes_to_bytes_codecs(vec![Arc::new(zarrs::array::codec::ZstdCodec::new(
                ZSTD_LEVEL, true,
            ))])
            .dimension_names(Some(dimensions))
            .build(self.storage.clone(), name)
            .map_err(|e| zarr_error(&self.path, e))?;
        array
            .store_metadata()
            .map_err(|e| zarr_error(&self.path, e))
    }

    fn array(&self, name: &str) -> Result<Array<FilesystemStore>> {
        Array::open(self.storage.clone(), name).map_err(|e| zarr_error(&self.path, e))
    }

    /// The store's directory.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The occupancy's chunk shape.
    pub fn chunks(&self) -> &[usize] {
        &self.plan.chunks
    }

    fn occupancy_chunk_grid(&self) -> GridShape {
        GridShape::open(
            &self
                .scene
                .axes()
                .iter()
                .zip(&self.plan.chunks)
                .map(|(a, &c)| a.count.div_ceil(c))
                .collect::<Vec<_>>(),
        )
    }

    /// Whether pair `pair` is decided in the occupancy's units, with the occupancy alone
    /// wanted: when the chunks cut only axes the pair spans, each of the pair's cells lies in
    /// one chunk, so no cell is decided twice. A pair missing a cut axis would be decided
    /// again in every chunk along it, and is computed once, as factor units.
    fn decided_in_occupancy(&self, pair: usize) -> bool {
        let axes = &self.scene.pairs()[pair].axes;
        self.plan.occupancy_only
            && self
                .scene
                .axes()
                .iter()
                .zip(&self.plan.chunks)
                .enumerate()
                .all(|(k, (a, &c))| c >= a.count || axes.contains(&k))
    }

    /// The pairs decided in the occupancy units (none without the occupancy alone wanted).
    pub fn pairs_in_occupancy_units(&self) -> Vec<usize> {
        (0..self.scene.pairs().len())
            .filter(|&p| self.decided_in_occupancy(p))
            .collect()
    }

    /// The factor units, pair by pair: they depend on nothing.
    pub fn factor_units(&self) -> Vec<Unit> {
        self.scene
            .pairs()
            .iter()
            .enumerate()
            .filter(|&(pair, _)| !self.decided_in_occupancy(pair))
            .flat_map(|(pair, p)| {
                let n = self.scene.axes()[p.axes[0]].count;
                (0..n.div_ceil(self.plan.slabs[pair])).map(move |slab| Unit::Factor { pair, slab })
            })
            .collect()
    }

    /// The occupancy units: each needs every factor unit done (and with the occupancy alone
    /// wanted, decides the pairs that store no factor over its chunk).
    pub fn or_units(&self) -> Vec<Unit> {
        (0..self.occupancy_chunk_grid().cells())
            .map(|chunk| Unit::Or { chunk })
            .collect()
    }

    /// Every unit, factor units first.
    pub fn units(&self) -> Vec<Unit> {
        let mut all = self.factor_units();
        all.extend(self.or_units());
        all
    }

    /// The unit called `name`, if the store has one.
    pub fn unit(&self, name: &str) -> Option<Unit> {
        self.units().into_iter().find(|u| u.name() == name)
    }

    fn marker(&self, unit: Unit) -> PathBuf {
        self.path
            .join(".cspace")
            .join("done")
            .join(format!("{}.json", unit.name()))
    }

    /// Whether `unit`'s data and marker are written.
    pub fn is_done(&self, unit: Unit) -> bool {
        self.marker(unit).exists()
    }

    fn done(&self, unit: Unit) -> Result<Done> {
        let file = self.marker(unit);
        let text = std::fs::read(&file).map_err(|e| Error::io(&file, e))?;
        serde_json::from_slice(&text).map_err(|e| bad(&file, format!("not a unit marker: {e}")))
    }

    /// The units of `units` without markers.
    pub fn missing(&self, units: &[Unit]) -> Vec<Unit> {
        units
            .iter()
            .copied()
            .filter(|&u| !self.is_done(u))
            .collect()
    }

    /// Runs `unit` (whatever its marker says) with `oracle`, built for the store's scene and
    /// method: writes its chunks, then its marker. An occupancy unit refuses to run before
    /// every factor unit is done.
    pub fn run(&self, oracle: &Oracle, unit: Unit) -> Result<()> {
        let given = oracle.identity();
        let wanted = self.oracle_identity();
        if given != wanted {
            return Err(bad(
                &self.path,
                format!(
                    "is computed by another oracle ({wanted}) than the one given ({given}): its \
                     chunks would be filed under a computation they are not"
                ),
            ));
        }
        let done = match unit {
            Unit::Factor { pair, slab } => self.run_factor(oracle, pair, slab)?,
            Unit::Or { chunk } => self.run_or(oracle, chunk)?,
        };
        let text = serde_json::to_vec(&done).expect("a marker serialises");
        write_whole(&self.marker(unit), &text)
    }

    /// The identity of the oracle the store's chunks are computed by: its scene's, its
    /// method and its motion certification.
    pub fn oracle_identity(&self) -> crate::collision::OracleIdentity {
        crate::collision::OracleIdentity {
            method: self.method,
            certify_motion: self.plan.certify_motion,
            safe_distance: self.scene.safe_distance(),
            input_hash: self.scene.input_hash().to_string(),
        }
    }

    /// An oracle for this store: its scene, method and motion certification.
    pub fn oracle(&self) -> Oracle {
        let oracle = Oracle::new(self.scene.clone(), self.method);
        if self.plan.certify_motion {
            oracle.certify_motion()
        } else {
            oracle
        }
    }
}

/// Whether `path` names a Zarr store (a `.zarr` name, or a directory holding `zarr.json`).
pub fn is_zarr(path: &Path) -> bool {
    path.extension().is_some_and(|e| e == "zarr") || path.join("zarr.json").is_file()
}

/// The metadata of the finished store at `path` and its storage.
fn open_finished(path: &Path) -> Result<(Arc<FilesystemStore>, Meta)> {
    if !path.is_dir() {
        return Err(bad(path, "is not a Zarr store (no such directory)"));
    }
    let storage = Arc::new(FilesystemStore::new(path).map_err(|e| zarr_error(path, e))?);
    let root = Group::open(storage.clone(), "/").map_err(|e| zarr_error(path, e))?;
    let meta: Meta = match root.attributes().get("cspace_meta") {
        Some(v) => serde_json::from_value(v.clone())
            .map_err(|e| bad(path, format!("cspace_meta is not C-space metadata: {e}")))?,
        None => {
            return Err(bad(
                path,
                "is not finished (no cspace_meta): run `cspace compute TASK --out STORE --finish` once every unit is done",
            ))
        }
    };
    Ok((storage, meta))
}

fn refuse_beyond_memory(path: &Path, bytes: u64, advice: &str) -> Result<()> {
    match available_memory() {
        Some(free) if bytes > free => Err(Error::TooLarge {
            what: format!("reading {}", path.display()),
            estimate: format!("{bytes} bytes"),
            limit: format!("{free} bytes of free memory"),
            advice: advice.into(),
        }),
        _ => Ok(()),
    }
}

/// A C-space opened to be read a region at a time ([`Regions`]) and searched: a finished
/// Zarr store stays on disk (its chunks are read and checked as they are needed), a `.npz`
/// (one compressed archive) is read and checked whole.
pub enum Opened {
    /// A `.npz`, in memory.
    Memory(Box<CSpace>),
    /// A finished store, on disk.
    Store(Arc<StoredCSpace>),
}

/// Opens the `.npz` or finished Zarr store at `path`.
pub fn open(path: &Path) -> Result<Opened> {
    if is_zarr(path) {
        Ok(Opened::Store(Arc::new(StoredCSpace::open(path)?)))
    } else {
        Ok(Opened::Memory(Box::new(CSpace::read_npz(path)?)))
    }
}

impl Regions for Opened {
    fn meta(&self) -> &Meta {
        match self {
            Opened::Memory(c) => c.meta(),
            Opened::Store(s) => s.meta(),
        }
    }

    fn occupancy_in(&self, ranges: &[std::ops::Range<usize>]) -> Result<Vec<u8>> {
        match self {
            Opened::Memory(c) => c.occupancy_in(ranges),
            Opened::Store(s) => s.occupancy_in(ranges),
        }
    }

    fn factor(&self, k: usize, ranges: &[std::ops::Range<usize>]) -> Result<Vec<u8>> {
        match self {
            Opened::Memory(c) => c.factor(k, ranges),
            Opened::Store(s) => s.factor(k, ranges),
        }
    }

    fn blocks(&self) -> Vec<Vec<std::ops::Range<usize>>> {
        match self {
            Opened::Memory(c) => c.blocks(),
            Opened::Store(s) => s.blocks(),
        }
    }
}

/// Reads a C-space from a `.npz` file or a finished Zarr store, checking either whole (the
/// store's occupancy against the OR of its factors, and its counts against its metadata).
/// A store is read into memory: refused up front when it would not fit.
pub fn read(path: &Path) -> Result<CSpace> {
    if !is_zarr(path) {
        return CSpace::read_npz(path);
    }
    let (_, meta) = open_finished(path)?;
    let cells: u64 = meta.axes.iter().map(|a| a.count as u64).product();
    let factor_cells: u64 = meta
        .factors
        .iter()
        .map(|f| {
            f.axes
                .iter()
                .map(|&k| meta.axes.get(k).map_or(0, |a| a.count as u64))
                .product::<u64>()
        })
        .sum();
    refuse_beyond_memory(
        path,
        cells.saturating_add(factor_cells),
        "the CLI's commands read a store chunk by chunk; from Python, read it with zarr-python or dask.array.from_zarr",
    )?;
    let (meta, occupancy, factors) = StoredCSpace::open(path)?.read()?.into_parts();
    let count = |cells: &[u8]| cells.iter().filter(|&&c| c == 1).count() as u64;
    if count(&occupancy) != meta.occupied_cells
        || meta
            .factors
            .iter()
            .zip(&factors)
            .any(|(f, c)| count(c) != f.occupied_cells)
    {
        return Err(bad(path, "its occupied cells do not match its metadata"));
    }
    let shape: Vec<usize> = meta.axes.iter().map(|a| a.count).collect();
    let views: Vec<(&[usize], &[u8])> = meta
        .factors
        .iter()
        .zip(&factors)
        .map(|(f, c)| (f.axes.as_slice(), c.as_slice()))
        .collect();
    if !views.is_empty() {
        if let Some(at) = first_difference_from_factors(&shape, &views, &occupancy) {
            return Err(bad(
                path,
                format!("its occupancy differs from the OR of its factors at cell {at}"),
            ));
        }
    }
    Ok(CSpace::from_parts(meta, occupancy, factors))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::example_scene;

    #[test]
    fn a_store_refuses_chunks_of_another_oracle() {
        let (dir, scene) = example_scene(&[30.0, 35.0, 30.0, 35.0]);
        let path = dir.path().join("dt.zarr");
        let certified = StoreOptions {
            certify_motion: true,
            ..StoreOptions::default()
        };
        let store = Store::open(&path, scene.clone(), Method::PointCloud, certified, None).unwrap();
        let unit = store.factor_units()[0];
        let plain = Oracle::new(scene.clone(), Method::PointCloud);
        let surface = Oracle::new(scene.clone(), Method::Surface { solid: false }).certify_motion();
        for wrong in [&plain, &surface] {
            let err = store.run(wrong, unit).unwrap_err().to_string();
            assert!(err.contains("another oracle"), "{err}");
            assert!(
                !store.is_done(unit),
                "nothing is written for a refused oracle"
            );
        }
        assert_eq!(store.oracle().identity(), store.oracle_identity());
        store.run(&store.oracle(), unit).unwrap();
        assert!(store.is_done(unit));
    }

    /// A finished store of the example at 30° and 35° in chunks of 2 x 3 x 12 x 3 cells
    /// (its files, in order), its C-space in memory and a copy to alter; made once.
    fn template() -> &'static (
        tempfile::TempDir,
        std::path::PathBuf,
        Vec<std::path::PathBuf>,
        CSpace,
    ) {
        static TEMPLATE: std::sync::OnceLock<(
            tempfile::TempDir,
            std::path::PathBuf,
            Vec<std::path::PathBuf>,
            CSpace,
        )> = std::sync::OnceLock::new();
        TEMPLATE.get_or_init(|| {
            let (dir, scene) = example_scene(&[30.0, 35.0, 30.0, 35.0]);
            let path = dir.path().join("t.zarr");
            let counts: Vec<usize> = scene.axes().iter().map(|a| a.count).collect();
            let chunks = vec![2, counts[1], counts[2], counts[3]];
            let store = Store::open(
                &path,
                scene.clone(),
                Method::PointCloud,
                StoreOptions::default(),
                Some(chunks),
            )
            .unwrap();
            for unit in store.units() {
                store.run(&store.oracle(), unit).unwrap();
            }
            store.finish().unwrap();
            let truth = read(&path).unwrap();
            let mut files = Vec::new();
            let mut dirs = vec![path.clone()];
            while let Some(d) = dirs.pop() {
                for e in std::fs::read_dir(&d).unwrap().flatten() {
                    if e.path().is_dir() {
                        dirs.push(e.path());
                    } else {
                        files.push(e.path().strip_prefix(&path).unwrap().to_path_buf());
                    }
                }
            }
            files.sort();
            (dir, path, files, truth)
        })
    }

    /// Every way cspace reads a store's cells: whole, region by region, and cell by cell
    /// through a planner's cache; each either refuses or gives cells.
    fn every_reading(path: &Path) -> Vec<Result<Vec<u8>>> {
        let mut out = vec![read(path).map(|c| c.occupancy().to_vec())];
        if let Ok(opened) = StoredCSpace::open(path) {
            let all: Vec<std::ops::Range<usize>> =
                opened.meta().axes.iter().map(|a| 0..a.count).collect();
            out.push(opened.occupancy_in(&all));
            let shape = opened.meta().grid_shape();
            let opened = Arc::new(opened);
            let cache = ChunkCache::new(opened, 1 << 20);
            let mut index = vec![0; shape.counts.len()];
            let cells: Vec<u8> = (0..shape.cells())
                .map(|flat| {
                    shape.unflat_into(flat, &mut index);
                    u8::from(crate::plan::CellLookup::occupied(&cache, &index))
                })
                .collect();
            out.push(match cache.error() {
                Some(e) => Err(e),
                None => Ok(cells),
            });
        }
        out
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig { cases: 48, rng_seed: proptest::test_runner::RngSeed::Fixed(37), ..Default::default() })]

        /// One file of a finished store altered (its bytes changed, swapped with another
        /// file, or a chunk re-encoded with its cells permuted and their count kept): every
        /// reader refuses it or reads the cells the store was written with; none reads a
        /// cell free that the C-space holds occupied.
        #[test]
        fn an_altered_store_never_reads_an_occupied_cell_free(
            pick in 0usize..1000,
            other in 0usize..1000,
            how in 0u8..3,
            at in 0usize..4096,
            mask in 1u8..=255,
            shift in 1usize..50,
        ) {
            let (_, path, files, truth) = template();
            let dir = tempfile::tempdir().unwrap();
            let copy = dir.path().join("t.zarr");
            for f in files {
                std::fs::create_dir_all(copy.join(f).parent().unwrap()).unwrap();
                std::fs::copy(path.join(f), copy.join(f)).unwrap();
            }
            let chunk_files: Vec<&std::path::PathBuf> =
                files.iter().filter(|f| f.components().any(|c| c.as_os_str() == "c")).collect();
            match how {
                0 => {
                    let target = copy.join(&files[pick % files.len()]);
                    let mut bytes = std::fs::read(&target).unwrap();
                    if !bytes.is_empty() {
                        let i = at % bytes.len();
                        bytes[i] ^= mask;
                    }
                    std::fs::write(&target, bytes).unwrap();
                }
                1 => {
                    let a = copy.join(chunk_files[pick % chunk_files.len()]);
                    let b = copy.join(chunk_files[other % chunk_files.len()]);
                    let (x, y) = (std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
                    std::fs::write(&a, y).unwrap();
                    std::fs::write(&b, x).unwrap();
                }
                _ => {
                    // A chunk decoded, its cells rolled, encoded again: the count kept.
                    let storage = Arc::new(FilesystemStore::new(&copy).unwrap());
                    let occupancy = Array::open(storage, "/occupancy").unwrap();
                    let grid: Vec<u64> = occupancy.chunk_grid_shape().to_vec();
                    let flat = (pick as u64) % grid.iter().product::<u64>();
                    let indices = GridShape::open(&grid.iter().map(|&n| n as usize).collect::<Vec<_>>())
                        .unflat(flat as usize)
                        .into_iter()
                        .map(|i| i as u64)
                        .collect::<Vec<_>>();
                    let mut cells: Vec<u8> = occupancy.retrieve_chunk(&indices).unwrap();
                    let n = cells.len();
                    cells.rotate_right(shift % n.max(1));
                    occupancy.store_chunk(&indices, cells).unwrap();
                }
            }
            for cells in every_reading(&copy).into_iter().flatten() {
                proptest::prop_assert!(
                    cells == truth.occupancy(),
                    "an altered store read as another C-space ({} cells differ)",
                    cells.iter().zip(truth.occupancy()).filter(|(a, b)| a != b).count()
                );
            }
        }
    }
}
