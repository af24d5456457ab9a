//! A finished store read a chunk at a time: [`StoredCSpace`] answers [`Regions`] (so that a
//! query, a section, a comparison, a check or an export holds a few chunks, never the grid)
//! and [`ChunkCache`] serves a planner's cell lookups from a bounded set of chunks.
//!
//! Every chunk is checked as it is read ([`super::read_checked_chunk`]): cells 0 or 1, and
//! its occupied count and content hash equal to those its unit recorded in its marker.

use super::{bad, open_finished, read_checked_chunk, zarr_error};
use crate::cspace::regions::{check_box, rows, Regions};
use crate::cspace::{CSpace, Meta};
use crate::grid::GridShape;
use crate::plan::CellLookup;
use crate::Result;
use std::cell::RefCell;
use std::collections::HashMap;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use zarrs::array::Array;
use zarrs::filesystem::FilesystemStore;

/// Bytes of chunks a store keeps once read, across its arrays: block-wise readers visit
/// occupancy chunks in order, and a factor's chunk serves several of them in a row.
const RECENT_BYTES: u64 = 64 << 20;

/// The name of the unit that wrote a chunk, by the chunk's indices.
type UnitOfChunk = Box<dyn Fn(&[usize]) -> String + Send + Sync>;

/// One array of a store.
struct StoredArray {
    /// 0 for the occupancy, `k + 1` for factor `k`.
    id: usize,
    name: String,
    array: Array<FilesystemStore>,
    counts: Vec<usize>,
    chunk: Vec<usize>,
    /// Markers' names by chunk: `or-<flat chunk>` or `factor-<pair>-<slab>`.
    unit: UnitOfChunk,
}

/// Chunks read lately, least recently used dropped first beyond [`RECENT_BYTES`].
#[derive(Default)]
struct Recent {
    entries: Vec<RecentChunk>,
    bytes: u64,
    tick: u64,
}

struct RecentChunk {
    array: usize,
    chunk: Vec<usize>,
    cells: Arc<Vec<u8>>,
    used: u64,
}

impl StoredArray {
    fn chunk_grid(&self) -> GridShape {
        GridShape::open(
            &self
                .counts
                .iter()
                .zip(&self.chunk)
                .map(|(&n, &c)| n.div_ceil(c))
                .collect::<Vec<_>>(),
        )
    }
}

/// A finished store, opened without reading its arrays.
pub struct StoredCSpace {
    path: PathBuf,
    meta: Meta,
    occupancy: StoredArray,
    factors: Vec<StoredArray>,
    recent: Mutex<Recent>,
}

impl StoredCSpace {
    /// Opens the finished store at `path`: its metadata, and its arrays' shapes and chunks
    /// checked against it. No cells are read.
    pub fn open(path: &Path) -> Result<StoredCSpace> {
        let (storage, meta) = open_finished(path)?;
        crate::cspace::check_meta(&meta).map_err(|m| bad(path, format!("cspace_meta: {m}")))?;
        if !path.join(".cspace").join("done").is_dir() {
            return Err(bad(
                path,
                "has no unit records (.cspace/done): its chunks cannot be checked; copy a store with its .cspace directory",
            ));
        }
        let counts: Vec<usize> = meta.axes.iter().map(|a| a.count).collect();
        let open =
            |id: usize, name: &str, counts: Vec<usize>, unit: UnitOfChunk| -> Result<StoredArray> {
                let array = Array::open(storage.clone(), name).map_err(|e| zarr_error(path, e))?;
                let shape: Vec<u64> = counts.iter().map(|&n| n as u64).collect();
                if array.shape() != shape.as_slice() {
                    return Err(bad(
                        path,
                        format!(
                            "{name} has shape {:?}, the metadata says {counts:?}",
                            array.shape()
                        ),
                    ));
                }
                let chunk = array
                    .chunk_shape_usize(&vec![0; counts.len()])
                    .map_err(|e| zarr_error(path, e))?;
                Ok(StoredArray {
                    id,
                    name: name.into(),
                    array,
                    counts,
                    chunk,
                    unit,
                })
            };
        let chunk_grid = {
            let array =
                Array::open(storage.clone(), "/occupancy").map_err(|e| zarr_error(path, e))?;
            GridShape::open(
                &array
                    .chunk_grid_shape()
                    .iter()
                    .map(|&n| n as usize)
                    .collect::<Vec<_>>(),
            )
        };
        let occupancy = open(
            0,
            "/occupancy",
            counts.clone(),
            Box::new(move |chunk| format!("or-{}", chunk_grid.flat(chunk))),
        )?;
        let mut factors = Vec::with_capacity(meta.factors.len());
        // A store's factor `k` is pair `k`: `Store::finish` records every pair, in order.
        for (k, f) in meta.factors.iter().enumerate() {
            if f.axes.is_empty()
                || f.axes.iter().any(|&a| a >= counts.len())
                || f.axes.windows(2).any(|w| w[0] >= w[1])
            {
                return Err(bad(
                    path,
                    format!(
                        "factor {}--{} names axes {:?}, not ascending axes of the grid",
                        f.a, f.b, f.axes
                    ),
                ));
            }
            let factor_counts = f.axes.iter().map(|&a| counts[a]).collect();
            factors.push(open(
                k + 1,
                &format!("/{}", f.array_name()),
                factor_counts,
                Box::new(move |chunk| format!("factor-{k}-{}", chunk[0])),
            )?);
        }
        Ok(StoredCSpace {
            path: path.into(),
            meta,
            occupancy,
            factors,
            recent: Mutex::default(),
        })
    }

    /// The store's directory.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The occupancy's chunk shape.
    pub fn chunk_shape(&self) -> &[usize] {
        &self.occupancy.chunk
    }

    /// Bytes of one occupancy chunk in memory.
    pub fn chunk_bytes(&self) -> u64 {
        self.occupancy.chunk.iter().map(|&c| c as u64).product()
    }

    /// Reads the whole store into memory, checked block by block as [`Regions`] reads it.
    pub fn read(&self) -> Result<CSpace> {
        let shape = self.meta.grid_shape();
        let occupancy =
            self.occupancy_in(&shape.counts.iter().map(|&n| 0..n).collect::<Vec<_>>())?;
        let factors = self
            .factors
            .iter()
            .enumerate()
            .map(|(k, f)| self.factor(k, &f.counts.iter().map(|&n| 0..n).collect::<Vec<_>>()))
            .collect::<Result<Vec<_>>>()?;
        Ok(CSpace::from_parts(self.meta.clone(), occupancy, factors))
    }

    /// Chunk `chunk` of `array` as [`Self::read_chunk`] reads it, kept among the recent.
    fn load(&self, array: &StoredArray, chunk: &[usize]) -> Result<Arc<Vec<u8>>> {
        let lock = || self.recent.lock().unwrap_or_else(|e| e.into_inner());
        {
            let mut recent = lock();
            recent.tick += 1;
            let tick = recent.tick;
            if let Some(entry) = recent
                .entries
                .iter_mut()
                .find(|e| e.array == array.id && e.chunk == chunk)
            {
                entry.used = tick;
                return Ok(entry.cells.clone());
            }
        }
        let cells = Arc::new(self.read_chunk(array, chunk)?);
        let mut recent = lock();
        let tick = recent.tick;
        recent.bytes += cells.len() as u64;
        recent.entries.push(RecentChunk {
            array: array.id,
            chunk: chunk.to_vec(),
            cells: cells.clone(),
            used: tick,
        });
        while recent.bytes > RECENT_BYTES && recent.entries.len() > 1 {
            let oldest = (0..recent.entries.len())
                .min_by_key(|&i| recent.entries[i].used)
                .expect("entries are not empty");
            let dropped = recent.entries.swap_remove(oldest);
            recent.bytes -= dropped.cells.len() as u64;
        }
        Ok(cells)
    }

    /// Chunk `chunk` (chunk indices) of `array`, whole (edge chunks padded with zeros),
    /// checked against its unit's marker.
    fn read_chunk(&self, array: &StoredArray, chunk: &[usize]) -> Result<Vec<u8>> {
        read_checked_chunk(
            &self.path,
            &array.array,
            &array.name,
            chunk,
            &array.chunk,
            &(array.unit)(chunk),
        )
    }

    /// `array`'s cells over the box `ranges`, assembled from the chunks it meets.
    fn region(&self, array: &StoredArray, ranges: &[Range<usize>]) -> Result<Vec<u8>> {
        check_box(&array.counts, ranges)?;
        let extent: Vec<usize> = ranges.iter().map(|r| r.len()).collect();
        let mut out = vec![0u8; extent.iter().product()];
        if out.is_empty() {
            return Ok(out);
        }
        let out_shape = GridShape::open(&extent);
        let chunk_shape = GridShape::open(&array.chunk);
        let chunk_box: Vec<Range<usize>> = ranges
            .iter()
            .zip(&array.chunk)
            .map(|(r, &c)| r.start / c..(r.end - 1) / c + 1)
            .collect();
        let mut chunks = Vec::new();
        rows(&chunk_box, |start, _| {
            let last = chunk_box.len() - 1;
            for i in chunk_box[last].clone() {
                let mut chunk = start.to_vec();
                chunk[last] = i;
                chunks.push(chunk);
            }
        });
        for chunk in chunks {
            let cells = self.load(array, &chunk)?;
            let meet: Vec<Range<usize>> = ranges
                .iter()
                .zip(&chunk)
                .zip(&array.chunk)
                .map(|((r, &i), &c)| r.start.max(i * c)..r.end.min((i + 1) * c))
                .collect();
            let length = meet[meet.len() - 1].len();
            let mut local = vec![0; meet.len()];
            let mut within = vec![0; meet.len()];
            rows(&meet, |start, _| {
                for k in 0..start.len() {
                    local[k] = start[k] - chunk[k] * array.chunk[k];
                    within[k] = start[k] - ranges[k].start;
                }
                let (from, to) = (chunk_shape.flat(&local), out_shape.flat(&within));
                out[to..to + length].copy_from_slice(&cells[from..from + length]);
            });
        }
        Ok(out)
    }
}

impl Regions for StoredCSpace {
    fn meta(&self) -> &Meta {
        &self.meta
    }

    fn occupancy_in(&self, ranges: &[Range<usize>]) -> Result<Vec<u8>> {
        self.region(&self.occupancy, ranges)
    }

    fn factor(&self, k: usize, ranges: &[Range<usize>]) -> Result<Vec<u8>> {
        let array = self.factors.get(k).ok_or_else(|| crate::Error::Setting {
            setting: crate::Setting::Factor,
            message: format!("the store has no factor {k}"),
        })?;
        self.region(array, ranges)
    }

    fn blocks(&self) -> Vec<Vec<Range<usize>>> {
        let a = &self.occupancy;
        let grid = a.chunk_grid();
        (0..grid.cells())
            .map(|flat| {
                grid.unflat(flat)
                    .iter()
                    .zip(&a.chunk)
                    .zip(&a.counts)
                    .map(|((&i, &c), &n)| i * c..((i + 1) * c).min(n))
                    .collect()
            })
            .collect()
    }
}

/// A planner's view of a store's occupancy: cells looked up in the chunks read so far, at
/// most `capacity` of them in memory (least recently used dropped first), each kept as one
/// bit per cell: a search's frontier in six axes meets hundreds of chunks, and at a bit a
/// cell a 256 MiB cache holds a grid of two billion cells whole. A chunk that
/// cannot be read makes its cells occupied and records the error, which the caller must
/// check ([`ChunkCache::error`]) before trusting an answer of "no path".
pub struct ChunkCache {
    store: Arc<StoredCSpace>,
    chunk_counts: Vec<usize>,
    capacity: usize,
    inner: RefCell<CacheState>,
}

#[derive(Default)]
struct CacheState {
    chunks: HashMap<usize, (Arc<Vec<u64>>, u64)>,
    tick: u64,
    last: Option<(usize, Arc<Vec<u64>>)>,
    loads: u64,
    error: Option<crate::Error>,
}

impl ChunkCache {
    /// A cache over `store` holding about `bytes` of chunks (at least one chunk).
    pub fn new(store: Arc<StoredCSpace>, bytes: u64) -> Self {
        let chunks = store.occupancy.chunk_grid();
        // More room than the store's chunks holds nothing more: it would only count against
        // the search's memory.
        let capacity =
            (bytes / bit_bytes(store.chunk_bytes())).clamp(1, chunks.cells() as u64) as usize;
        ChunkCache {
            chunk_counts: chunks.counts,
            capacity,
            store,
            inner: RefCell::default(),
        }
    }

    /// The store.
    pub fn store(&self) -> &StoredCSpace {
        &self.store
    }

    /// Chunks held at most.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// Bytes the cache holds at most: its chunks, and the one it may still hold as the last
    /// read.
    pub fn bytes(&self) -> u64 {
        (self.capacity as u64 + 1).saturating_mul(bit_bytes(self.store.chunk_bytes()))
    }

    /// Chunks read from disk so far (a chunk dropped and needed again counts again).
    pub fn loads(&self) -> u64 {
        self.inner.borrow().loads
    }

    /// The first chunk that could not be read, if any: its cells were taken as occupied.
    pub fn error(&self) -> Option<crate::Error> {
        self.inner.borrow_mut().error.take()
    }

    fn chunk(&self, flat: usize) -> Option<Arc<Vec<u64>>> {
        let mut state = self.inner.borrow_mut();
        state.tick += 1;
        let tick = state.tick;
        if let Some((cells, used)) = state.chunks.get_mut(&flat) {
            *used = tick;
            let cells = cells.clone();
            state.last = Some((flat, cells.clone()));
            return Some(cells);
        }
        let at = GridShape::open(&self.chunk_counts).unflat(flat);
        let cells = match self.store.read_chunk(&self.store.occupancy, &at) {
            Ok(cells) => Arc::new(bits(&cells)),
            Err(e) => {
                state.error.get_or_insert(e);
                return None;
            }
        };
        state.loads += 1;
        if state.chunks.len() >= self.capacity {
            // Capacity is a few hundred chunks at most: a scan on a miss costs less than
            // keeping an order on every hit.
            if let Some(&oldest) = state
                .chunks
                .iter()
                .min_by_key(|(_, (_, used))| *used)
                .map(|(k, _)| k)
            {
                state.chunks.remove(&oldest);
            }
        }
        state.chunks.insert(flat, (cells.clone(), tick));
        state.last = Some((flat, cells.clone()));
        Some(cells)
    }
}

/// Bytes of a chunk of `cells` cells at a bit a cell.
fn bit_bytes(cells: u64) -> u64 {
    cells.div_ceil(64).max(1) * 8
}

/// 0/1 cells as bits, cell `i` at bit `i % 64` of word `i / 64`.
fn bits(cells: &[u8]) -> Vec<u64> {
    cells
        .chunks(64)
        .map(|word| {
            word.iter()
                .enumerate()
                .fold(0u64, |w, (i, &c)| w | (u64::from(c) << i))
        })
        .collect()
}

impl CellLookup for ChunkCache {
    fn occupied(&self, index: &[usize]) -> bool {
        let chunk = &self.store.occupancy.chunk;
        let (mut flat, mut local) = (0, 0);
        for ((&i, &c), &n) in index.iter().zip(chunk).zip(&self.chunk_counts) {
            flat = flat * n + i / c;
            local = local * c + i % c;
        }
        let bit = |cells: &[u64]| cells[local / 64] >> (local % 64) & 1 == 1;
        if let Some((at, cells)) = self.inner.borrow().last.as_ref() {
            if *at == flat {
                return bit(cells);
            }
        }
        self.chunk(flat).is_none_or(|cells| bit(&cells))
    }
}
