//! The C-space value: the occupancy grid over the task's axes and the metadata that says how
//! it was made, with its file formats (`.npz` that NumPy opens, `.npy` for the grid alone).
//!
//! In the `.npz`: `occupancy` is `uint8`, 1 = collision, shape = the axes' lengths in task
//! order, C order; `meta` is the UTF-8 bytes of a JSON document ([`Meta`]); with the fast
//! engine, `factor/<a>--<b>` holds each pair's occupancy over its own axes (listed in
//! `meta.factors`), which says which pair blocks which cell. Files are written to a temporary
//! name and renamed, so a crash never leaves half a file.

pub mod regions;
pub mod section;

pub use regions::{compare, Regions};

use crate::grid::GridShape;
use crate::scene::GridAxis;
use crate::{Error, Result};
use ndarray::{ArrayD, IxDyn};
mod npz;

#[cfg(feature = "zarr")]
pub(crate) use npz::check_meta;
pub use npz::read_npz_bytes;

use crate::files::write_atomically;
use ndarray_npy::NpzWriter;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The version of the `meta` document written by this crate. 3: the surface method measures
/// boxes, cylinders and spheres as solids (before, as hollow meshes), so surface factors of
/// earlier files are not reused.
pub const FORMAT_VERSION: u32 = 3;

/// The first format whose surface-method factors this version reuses.
pub const SURFACE_PIECES_FORMAT: u32 = 3;

/// A body as recorded in the metadata.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BodyMeta {
    /// Link name.
    pub name: String,
    /// Number of points in its cloud.
    pub points: usize,
    /// Whether an axis moves it.
    pub moving: bool,
}

/// One pair's factor as recorded in the metadata.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FactorMeta {
    /// First body.
    pub a: String,
    /// Second body.
    pub b: String,
    /// The axes (indices into `axes`) the factor spans, ascending.
    pub axes: Vec<usize>,
    /// Occupied cells of the factor.
    pub occupied_cells: u64,
    /// Hash of everything the pair's decision depends on: equal hashes, equal factors.
    pub hash: String,
    /// SHA-256 of the factor's cells, checked on read (format 2 on).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sha256: Option<String>,
}

impl FactorMeta {
    /// The array's name in the `.npz`.
    pub fn array_name(&self) -> String {
        format!("factor/{}--{}", self.a, self.b)
    }
}

/// Work counts of the fast engine.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EngineStats {
    /// Cells over all factors.
    pub factor_cells: u64,
    /// Factor cells decided by the exact check.
    pub exact_checks: u64,
    /// Boxes of cells decided whole by a certificate.
    pub certified_boxes: u64,
    /// Factors taken from an earlier file (`--reuse`).
    pub reused_factors: Vec<String>,
    /// Factors resumed from a checkpoint of an interrupted run. Not written to files: a
    /// resumed run gives the same bytes as an uninterrupted one.
    #[serde(skip)]
    pub resumed_factors: Vec<String>,
}

/// How a C-space was made.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Meta {
    /// Version of this document's layout.
    pub format: u32,
    /// Version of cspace that wrote it.
    pub cspace_version: String,
    /// The task file, as given.
    pub task: String,
    /// The robot's name.
    pub robot: String,
    /// The axes, in array order.
    pub axes: Vec<GridAxis>,
    /// delta (m).
    pub safe_distance: f64,
    /// d_m (m).
    pub point_spacing: f64,
    /// `surface` or `volume`.
    pub sampling: String,
    /// `point-cloud`.
    pub method: String,
    /// The engine that computed it.
    pub engine: String,
    /// `corrected` or `paper-literal` CheckLap.
    pub variant: String,
    /// SHA-256 of everything that determines the grid.
    pub input_hash: String,
    /// The bodies and their point counts.
    pub bodies: Vec<BodyMeta>,
    /// The checked pairs, moving body first.
    pub pairs: Vec<[String; 2]>,
    /// Number of occupied cells.
    pub occupied_cells: u64,
    /// SHA-256 of the occupancy's cells, checked on read (format 2 on).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub occupancy_sha256: Option<String>,
    /// Wall time of the sweep (s). Not written to files, so that the same inputs give the
    /// same bytes; 0 for a C-space read from a file.
    #[serde(skip)]
    pub compute_seconds: f64,
    /// Whether cells keep delta plus half a grid step's motion (`--certify-motion`).
    #[serde(default)]
    pub certify_motion: bool,
    /// The pair factors stored beside the occupancy (fast engine).
    #[serde(default)]
    pub factors: Vec<FactorMeta>,
    /// What the fast engine did.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stats: Option<EngineStats>,
}

impl Meta {
    /// How the occupancy is laid out: the axes' lengths, and which wrap.
    pub fn grid_shape(&self) -> GridShape {
        GridShape {
            counts: self.axes.iter().map(|a| a.count).collect(),
            wraps: self.axes.iter().map(|a| a.wraps).collect(),
        }
    }

    /// The per-axis indices of the grid cell at `config` (task units), or an error naming the
    /// value that is off the grid.
    pub fn cell_of(&self, config: &[f64], location: &str) -> Result<Vec<usize>> {
        let err = |message: String| Error::Config {
            location: location.into(),
            message,
        };
        if config.len() != self.axes.len() {
            return Err(err(format!(
                "{} values given, the C-space has {} axes",
                config.len(),
                self.axes.len()
            )));
        }
        self.axes
            .iter()
            .zip(config)
            .map(|(a, &v)| {
                a.index_of(v).ok_or_else(|| {
                    let nearest = a.value(a.nearest_index(v));
                    err(format!(
                        "{}: {v} is not on the grid {}:{}:{}; the nearest grid value is {nearest}",
                        a.joint,
                        a.start,
                        a.step,
                        a.value(a.count - 1)
                    ))
                })
            })
            .collect()
    }
}

/// An occupancy grid with its metadata. Its parts are read through accessors and made
/// whole by [`CSpace::from_parts`], which seals them: the metadata's hashes always describe
/// the cells it holds, so that a file written from it reads back as it was made.
#[derive(Debug, Clone, PartialEq)]
pub struct CSpace {
    /// How it was made.
    meta: Meta,
    /// One byte per cell, C order over `meta.axes`, 1 = collision.
    occupancy: Vec<u8>,
    /// Per entry of `meta.factors`, its cells in C order over its axes.
    factors: Vec<Vec<u8>>,
}

impl CSpace {
    /// A C-space of `meta` with these cells (one byte per cell, C order over `meta.axes`,
    /// 1 = collision) and factors (per entry of `meta.factors`), sealed: the metadata's
    /// hashes are those of the cells.
    pub fn from_parts(meta: Meta, occupancy: Vec<u8>, factors: Vec<Vec<u8>>) -> CSpace {
        let mut cspace = CSpace {
            meta,
            occupancy,
            factors,
        };
        cspace.seal();
        cspace
    }

    /// How it was made.
    pub fn meta(&self) -> &Meta {
        &self.meta
    }

    /// Its cells: one byte per cell, C order over the axes, 1 = collision.
    pub fn occupancy(&self) -> &[u8] {
        &self.occupancy
    }

    /// Per entry of `meta().factors`, its cells in C order over its axes.
    pub fn factors(&self) -> &[Vec<u8>] {
        &self.factors
    }

    /// Its metadata, cells and factors, taken apart.
    pub fn into_parts(self) -> (Meta, Vec<u8>, Vec<Vec<u8>>) {
        (self.meta, self.occupancy, self.factors)
    }

    /// Its metadata edited by `edit`, then sealed again (another task path, say).
    pub fn with_meta(mut self, edit: impl FnOnce(&mut Meta)) -> CSpace {
        edit(&mut self.meta);
        self.seal();
        self
    }

    /// Its parts, mutable and left unsealed: only for tests that write damaged files on
    /// purpose, to see them refused.
    #[doc(hidden)]
    pub fn damage(&mut self) -> (&mut Meta, &mut Vec<u8>, &mut Vec<Vec<u8>>) {
        (&mut self.meta, &mut self.occupancy, &mut self.factors)
    }

    /// The axes' lengths.
    pub fn shape(&self) -> Vec<usize> {
        self.meta.axes.iter().map(|a| a.count).collect()
    }

    /// How the occupancy is laid out: the axes' lengths, and which wrap.
    pub fn grid_shape(&self) -> GridShape {
        self.meta.grid_shape()
    }

    /// The occupancy as an n-dimensional array.
    pub fn array(&self) -> ArrayD<u8> {
        ArrayD::from_shape_vec(IxDyn(&self.shape()), self.occupancy.clone())
            .expect("occupancy length matches the axes")
    }

    /// The per-axis indices of the grid cell at `config` (task units), or an error naming the
    /// value that is off the grid.
    pub fn cell_of(&self, config: &[f64], location: &str) -> Result<Vec<usize>> {
        self.meta.cell_of(config, location)
    }

    /// The pairs whose factor marks the cell with per-axis indices `index` (all axes).
    pub fn blocking(&self, index: &[usize]) -> Vec<&FactorMeta> {
        self.meta
            .factors
            .iter()
            .zip(&self.factors)
            .filter(|(f, cells)| cells[self.grid_shape().flat_over(&f.axes, index)] == 1)
            .map(|(f, _)| f)
            .collect()
    }

    /// The flat C-order index of a cell given per-axis indices.
    pub fn flat_index(&self, index: &[usize]) -> usize {
        self.grid_shape().flat(index)
    }

    /// Writes the `.npz` (deflate-compressed) atomically.
    pub fn write_npz(&self, path: &Path) -> Result<()> {
        write_atomically(path, |file| self.write_npz_to(file))
    }

    /// The `.npz`'s bytes, as [`CSpace::write_npz`] writes them (what Python pickles).
    pub fn npz_bytes(&self) -> Vec<u8> {
        let mut bytes = std::io::Cursor::new(Vec::new());
        self.write_npz_to(&mut bytes)
            .expect("writing into memory does not fail");
        bytes.into_inner()
    }

    fn write_npz_to<W: std::io::Write + std::io::Seek>(&self, out: W) -> std::io::Result<()> {
        let meta = serde_json::to_vec_pretty(&self.meta).expect("metadata serialises");
        let occupancy = self.array();
        // A fixed timestamp keeps the archive's bytes a function of its contents.
        let options = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated)
            .last_modified_time(zip::DateTime::default());
        let mut npz = NpzWriter::new_with_options(out, options);
        npz.add_array("occupancy", &occupancy)
            .and_then(|_| npz.add_array("meta", &ndarray::Array1::from(meta)))
            .map_err(std::io::Error::other)?;
        for (f, cells) in self.meta.factors.iter().zip(&self.factors) {
            let shape: Vec<usize> = f.axes.iter().map(|&k| self.meta.axes[k].count).collect();
            let array = ArrayD::from_shape_vec(IxDyn(&shape), cells.clone())
                .expect("factor length matches its axes");
            npz.add_array(f.array_name(), &array)
                .map_err(std::io::Error::other)?;
        }
        npz.finish().map_err(std::io::Error::other)?;
        Ok(())
    }

    /// Writes the occupancy alone as `.npy`, atomically.
    pub fn write_npy(&self, path: &Path) -> Result<()> {
        regions::write_npy(self, path)
    }

    /// Reads a `.npz` written by [`CSpace::write_npz`], refusing one whose arrays disagree
    /// with its metadata or with each other (see the `npz` module).
    ///
    /// ```
    /// use cspace::{cspace::CSpace, scene::{example, LoadOptions, Scene}, ComputeOptions};
    /// use std::sync::Arc;
    /// let dir = tempfile::tempdir()?;
    /// let files = example::write_double_turret(dir.path())?;
    /// let options = LoadOptions { steps: Some(vec![10.0]), ..LoadOptions::default() };
    /// let scene = Arc::new(Scene::load(&files.task, &options)?);
    /// let computed = cspace::compute(&scene, &ComputeOptions::default(), &|_| {})?;
    /// let file = dir.path().join("dt.npz");
    /// computed.write_npz(&file)?;
    /// let read = CSpace::read_npz(&file)?;
    /// assert_eq!(read.occupancy(), computed.occupancy());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn read_npz(path: &Path) -> Result<CSpace> {
        npz::read_npz(path)
    }

    /// Records the content hashes of the occupancy and the factors in the metadata.
    fn seal(&mut self) {
        self.meta.occupancy_sha256 = Some(sha256_hex(&self.occupancy));
        for (f, cells) in self.meta.factors.iter_mut().zip(&self.factors) {
            f.sha256 = Some(sha256_hex(cells));
        }
    }
}

/// SHA-256 of `bytes` in hex.
pub fn sha256_hex(bytes: &[u8]) -> String {
    use sha2::{Digest, Sha256};
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// The OR of factors, row by row (a row: the cells along the last axis), without copying
/// the factors: factors over the same axes are grouped so that each group's row is found
/// once.
struct FactorRows<'f> {
    shape: GridShape,
    /// Per group: its strides over the grid's axes (0 for an axis it does not span), and
    /// its factors' cells.
    groups: Vec<(Vec<usize>, Vec<&'f [u8]>)>,
}

impl<'f> FactorRows<'f> {
    fn new(shape: GridShape, factors: &[(&[usize], &'f [u8])]) -> Self {
        let mut axes_of_groups: Vec<&[usize]> = Vec::new();
        let mut groups: Vec<(Vec<usize>, Vec<&'f [u8]>)> = Vec::new();
        for &(axes, cells) in factors {
            match axes_of_groups.iter().position(|a| *a == axes) {
                Some(g) => groups[g].1.push(cells),
                None => {
                    axes_of_groups.push(axes);
                    groups.push((shape.strides_over(axes), vec![cells]));
                }
            }
        }
        FactorRows { shape, groups }
    }

    fn row_len(&self) -> usize {
        self.shape.counts[self.shape.axes() - 1]
    }

    /// ORs row `r` of every factor into `out` (which the caller zeroes).
    fn fill(&self, r: usize, out: &mut [u8]) {
        let n = self.shape.axes();
        let row = self.row_len();
        let mut base_index = vec![0; n - 1];
        GridShape::open(&self.shape.counts[..n - 1]).unflat_into(r, &mut base_index);
        for (stride, members) in &self.groups {
            let base: usize = base_index.iter().zip(stride).map(|(i, s)| i * s).sum();
            for cells in members {
                if stride[n - 1] == 1 {
                    // The factor runs along the last axis too: its row is contiguous.
                    for (o, v) in out.iter_mut().zip(&cells[base..base + row]) {
                        *o |= v;
                    }
                } else if cells[base] == 1 {
                    out.fill(1);
                }
            }
        }
    }
}

/// The grid of `shape` as the OR of factors, each `(axes, cells)` with cells in C order over
/// its axes, broadcast along the axes it does not span.
pub fn combine_factors(shape: &[usize], factors: &[(&[usize], &[u8])]) -> Vec<u8> {
    let rows = FactorRows::new(GridShape::open(shape), factors);
    let mut occupancy = vec![0u8; shape.iter().product()];
    occupancy
        .par_chunks_mut(rows.row_len())
        .enumerate()
        .for_each(|(r, out)| rows.fill(r, out));
    occupancy
}

/// The first flat index where `occupancy` differs from the OR of `factors`, found row by
/// row without forming the OR (on the example that saves a copy of the grid and of every
/// factor when a file is read).
pub fn first_difference_from_factors(
    shape: &[usize],
    factors: &[(&[usize], &[u8])],
    occupancy: &[u8],
) -> Option<usize> {
    let rows = FactorRows::new(GridShape::open(shape), factors);
    let row = rows.row_len();
    occupancy
        .par_chunks(row)
        .enumerate()
        .find_map_first(|(r, expected)| {
            let mut out = vec![0u8; row];
            rows.fill(r, &mut out);
            out.iter()
                .zip(expected)
                .position(|(a, b)| a != b)
                .map(|i| r * row + i)
        })
}

/// One pair's share of the cells where two C-spaces differ.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PairDifference {
    /// First body.
    pub a: String,
    /// Second body.
    pub b: String,
    /// Differing cells occupied in the first file only where this pair's factors differ.
    pub only_first: u64,
    /// Differing cells occupied in the second file only where this pair's factors differ.
    pub only_second: u64,
}

/// Where two C-spaces over the same grid differ.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    /// Cells in the grid.
    pub cells: u64,
    /// Cells occupied in either.
    pub occupied_either: u64,
    /// Cells occupied in the first only.
    pub only_first: u64,
    /// Cells occupied in the second only.
    pub only_second: u64,
    /// Per pair with factors in both files, the differing cells its factors account for (a
    /// cell can be counted for several pairs).
    pub pairs: Vec<PairDifference>,
}

impl Comparison {
    /// Differing cells.
    pub fn differing(&self) -> u64 {
        self.only_first + self.only_second
    }

    /// Differing cells as a percentage of all cells.
    pub fn percent_of_cells(&self) -> f64 {
        100.0 * self.differing() as f64 / self.cells.max(1) as f64
    }

    /// Differing cells as a percentage of the cells occupied in either.
    pub fn percent_of_occupied(&self) -> f64 {
        100.0 * self.differing() as f64 / self.occupied_either.max(1) as f64
    }
}
