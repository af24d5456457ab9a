//! A store's units run: a factor unit's slab computed and written, an occupancy unit's chunk
//! combined (and, with the occupancy alone wanted, its pairs decided), and the finished
//! store's metadata formed from the units' markers.

use super::*;
use crate::compute::{run_piece, Piece, Pieces};

impl Store {
    /// Cells of one chunk (a slab) of pair `pair`'s factor.
    fn slab_cells(&self, pair: usize) -> usize {
        let axes = &self.scene.pairs()[pair].axes;
        self.plan.slabs[pair]
            * axes[1..]
                .iter()
                .map(|&k| self.scene.axes()[k].count)
                .product::<usize>()
    }

    /// Pair `pair`'s factor over the box `subset` (over the pair's axes), from its slabs,
    /// each checked against its unit's marker: an occupancy unit never combines a factor
    /// chunk that is not the one its unit wrote.
    fn factor_box(&self, pair: usize, subset: &[std::ops::Range<usize>]) -> Result<Vec<u8>> {
        let name = factor_name(&self.scene, pair);
        let array = self.array(&name)?;
        let axes = &self.scene.pairs()[pair].axes;
        let length = self.plan.slabs[pair];
        let mut slab_shape: Vec<usize> = axes.iter().map(|&k| self.scene.axes()[k].count).collect();
        slab_shape[0] = length;
        let slab_grid = GridShape::open(&slab_shape);
        let extent: Vec<usize> = subset.iter().map(|r| r.len()).collect();
        let out_grid = GridShape::open(&extent);
        let mut out = vec![0u8; out_grid.cells()];
        let first = &subset[0];
        for slab in first.start / length..first.end.div_ceil(length) {
            let mut chunk = vec![0; extent.len()];
            chunk[0] = slab;
            let cells = read_checked_chunk(
                &self.path,
                &array,
                &name,
                &chunk,
                &slab_shape,
                &Unit::Factor { pair, slab }.name(),
            )?;
            // The slab's part of the box, copied a run along the last axis at a time.
            let mut part: Vec<std::ops::Range<usize>> = subset.to_vec();
            part[0] = first.start.max(slab * length) - slab * length
                ..first.end.min((slab + 1) * length) - slab * length;
            let run = part[part.len() - 1].len();
            let mut to = vec![0; extent.len()];
            crate::cspace::regions::rows(&part, |start, _| {
                to[0] = start[0] + slab * length - first.start;
                for d in 1..extent.len() {
                    to[d] = start[d] - subset[d].start;
                }
                let (from, to) = (slab_grid.flat(start), out_grid.flat(&to));
                out[to..to + run].copy_from_slice(&cells[from..from + run]);
            });
        }
        Ok(out)
    }

    pub(super) fn run_factor(&self, oracle: &Oracle, pair: usize, slab: usize) -> Result<Done> {
        let scene = &self.scene;
        let p = &scene.pairs()[pair];
        let counts: Vec<usize> = p.axes.iter().map(|&k| scene.axes()[k].count).collect();
        let length = self.plan.slabs[pair];
        let start = slab * length;
        if start >= counts[0] {
            return Err(bad(&self.path, format!("factor {pair} has no slab {slab}")));
        }
        let end = (start + length).min(counts[0]);
        let stats = Stats::default();
        let piece = Piece {
            pair,
            first: start..end,
        };
        let (factor, _) = run_piece(oracle, &piece, None, Some(self), &stats, &|_| {})?;
        Ok(Done {
            occupied_cells: factor.cells.iter().filter(|&&c| c == 1).count() as u64,
            chunk_sha256: Some(chunk_sha256(&factor.cells, self.slab_cells(pair))),
            work: stats.work(),
        })
    }

    pub(super) fn run_or(&self, oracle: &Oracle, chunk: usize) -> Result<Done> {
        let factor_units = self.factor_units();
        let missing = self.missing(&factor_units);
        if !missing.is_empty() {
            return Err(bad(
                &self.path,
                format!(
                    "occupancy chunk {chunk} needs every factor unit; {} are missing, e.g. {}",
                    missing.len(),
                    missing[0].name()
                ),
            ));
        }
        let scene = &self.scene;
        let grid = self.occupancy_chunk_grid();
        if chunk >= grid.cells() {
            return Err(bad(
                &self.path,
                format!("the occupancy has no chunk {chunk}"),
            ));
        }
        let at = grid.unflat(chunk);
        let ranges: Vec<std::ops::Range<usize>> = at
            .iter()
            .zip(&self.plan.chunks)
            .zip(scene.axes())
            .map(|((&i, &c), a)| i * c..((i + 1) * c).min(a.count))
            .collect();
        let extent: Vec<usize> = ranges.iter().map(|r| r.len()).collect();
        let mut parts = Vec::with_capacity(scene.pairs().len());
        for (p, pair) in scene.pairs().iter().enumerate() {
            if self.decided_in_occupancy(p) {
                continue;
            }
            let subset: Vec<std::ops::Range<usize>> =
                pair.axes.iter().map(|&k| ranges[k].clone()).collect();
            parts.push((pair.axes.clone(), self.factor_box(p, &subset)?));
        }
        let views: Vec<(&[usize], &[u8])> = parts
            .iter()
            .map(|(a, c)| (a.as_slice(), c.as_slice()))
            .collect();
        let mut combined = combine_factors(&extent, &views);
        let stats = Stats::default();
        let mut decided = self.pairs_in_occupancy_units();
        if !decided.is_empty() {
            crate::compute::occupancy_only_order(scene, &mut decided);
            let cells: Vec<AtomicU8> = combined.into_iter().map(AtomicU8::new).collect();
            let origin = ranges.iter().map(|r| r.start).collect();
            let known = Known::of_box(&cells, origin, &extent);
            for p in decided {
                let piece = Piece::whole(scene, p);
                let (factor, _) = run_piece(oracle, &piece, Some(&known), None, &stats, &|_| {})?;
                known.mark(&factor);
            }
            combined = cells.into_iter().map(AtomicU8::into_inner).collect();
        }
        let occupied = combined.iter().filter(|&&c| c == 1).count() as u64;
        // Place the chunk's cells into a whole (padded) chunk.
        let full = GridShape::open(&self.plan.chunks);
        let mut cells = vec![0u8; full.cells()];
        let inner = GridShape::open(&extent);
        let mut index = vec![0; extent.len()];
        for (flat, &v) in combined.iter().enumerate() {
            if v == 1 {
                inner.unflat_into(flat, &mut index);
                cells[full.flat(&index)] = 1;
            }
        }
        let at: Vec<u64> = at.iter().map(|&i| i as u64).collect();
        let sha256 = chunk_sha256(&cells, cells.len());
        self.array("/occupancy")?
            .store_chunk(&at, cells)
            .map_err(|e| zarr_error(&self.path, e))?;
        Ok(Done {
            occupied_cells: occupied,
            chunk_sha256: Some(sha256),
            work: stats.work(),
        })
    }

    /// Forms the C-space's metadata from the units' markers and writes it as the root
    /// group's `cspace_meta` attribute. Refuses, listing them, while units are missing.
    pub fn finish(&self) -> Result<Meta> {
        let units = self.units();
        let missing = self.missing(&units);
        if !missing.is_empty() {
            let names: Vec<String> = missing.iter().take(10).map(Unit::name).collect();
            return Err(bad(
                &self.path,
                format!(
                    "{} of {} units are not done: {}{}",
                    missing.len(),
                    units.len(),
                    names.join(", "),
                    if missing.len() > 10 { ", ..." } else { "" }
                ),
            ));
        }
        let scene = &self.scene;
        let mut per_pair = vec![0u64; scene.pairs().len()];
        let mut work = Work::default();
        let mut occupied = 0;
        for unit in &units {
            let done = self.done(*unit)?;
            work += done.work;
            match unit {
                Unit::Factor { pair, .. } => per_pair[*pair] += done.occupied_cells,
                Unit::Or { .. } => occupied += done.occupied_cells,
            }
        }
        let stats = EngineStats {
            factor_cells: crate::compute::work(scene, crate::collision::Engine::Fast),
            exact_checks: work.exact_checks,
            certified_boxes: work.certified_boxes,
            reused_factors: Vec::new(),
            resumed_factors: Vec::new(),
        };
        // The factors stored beside an occupancy alone are some pairs' only: it names none,
        // as a file computed with the occupancy alone does.
        let factors: Vec<(usize, u64)> = if self.plan.occupancy_only {
            Vec::new()
        } else {
            per_pair.into_iter().enumerate().collect()
        };
        let meta = crate::compute::meta_of(
            scene,
            self.method,
            self.plan.certify_motion,
            ("fast", crate::collision::Variant::Corrected),
            occupied,
            &factors,
            Some(stats),
        );
        let mut root =
            Group::open(self.storage.clone(), "/").map_err(|e| zarr_error(&self.path, e))?;
        root.attributes_mut().insert(
            "cspace_meta".into(),
            serde_json::to_value(&meta).expect("metadata serialises"),
        );
        root.store_metadata()
            .map_err(|e| zarr_error(&self.path, e))?;
        Ok(meta)
    }
}

/// A store's pieces: the slabs of its factor units, each written into its factor's chunk.
impl Pieces for Store {
    /// None: a store's units are resumed by their markers before they are run
    /// ([`Store::missing`]), and a unit asked to run is computed again, so that running a
    /// unit again repairs its chunk rather than trusting it.
    fn finished(&self, _piece: &Piece) -> Result<Option<(Vec<u8>, Work)>> {
        Ok(None)
    }

    fn keep(&self, piece: &Piece, cells: &[u8], _work: Work) -> Result<()> {
        // Edge chunks of a regular grid are whole chunks, padded beyond the array.
        let mut whole = cells.to_vec();
        whole.resize(self.slab_cells(piece.pair), 0);
        let mut index = vec![0u64; self.scene.pairs()[piece.pair].axes.len()];
        index[0] = (piece.first.start / self.plan.slabs[piece.pair]) as u64;
        self.array(&factor_name(&self.scene, piece.pair))?
            .store_chunk(&index, whole)
            .map_err(|e| zarr_error(&self.path, e))
    }
}
