//! Sweep: the grid and how it is filled. [`sweep`] is the paper's Algorithm 1 for any number
//! of axes: every cell handed to a collision engine. [`combine`] builds the same grid from
//! per-pair factors. Cells are independent, so the work is split over threads, and the
//! result is the same bytes whatever the thread count.

use crate::checkpoint::Checkpoint;
use crate::collision::Work;
use crate::collision::{CollisionEngine, PairFactor};
use crate::files::available_memory;
use crate::scene::Scene;
use crate::{Error, Result};
use rayon::prelude::*;

/// Cells handed to a thread at a time: large enough to amortise scheduling, small enough to
/// keep the progress bar moving.
const CHUNK: usize = 64;

/// Refuses, before anything is allocated, a grid whose occupancy array would not fit.
pub fn check_grid_fits(scene: &Scene) -> Result<usize> {
    let cells = scene.cell_count();
    let available = available_memory().unwrap_or(u64::MAX);
    match usize::try_from(cells) {
        Ok(n) if cells <= available => Ok(n),
        _ => Err(Error::GridTooLarge {
            cells,
            bytes: cells,
            available,
        }),
    }
}

/// Cells checkpointed together by [`sweep`]: a block of 2^20 cells takes the reference
/// engine about a minute on one core, so an interrupted run loses at most that.
pub const CHECKPOINT_BLOCK: usize = 1 << 20;

/// Fills the occupancy grid (1 = collision) in C order over the task's axes, cell by cell,
/// on the current rayon thread pool. `progress` is told how many cells were finished, chunk
/// by chunk. With a `checkpoint` (and the `key` of what decides the cells), each finished
/// block of [`CHECKPOINT_BLOCK`] cells is saved, and blocks saved by an interrupted run are
/// taken back instead of computed.
pub fn sweep<E: CollisionEngine>(
    scene: &Scene,
    engine: &E,
    progress: &(dyn Fn(u64) + Sync),
    checkpoint: Option<(&Checkpoint, &str)>,
) -> Result<Vec<u8>> {
    let cells = check_grid_fits(scene)?;
    let mut occupancy = vec![0u8; cells];
    for (b, block) in occupancy.chunks_mut(CHECKPOINT_BLOCK).enumerate() {
        let key = checkpoint.map(|(_, key)| format!("{key}/block {b} of {CHECKPOINT_BLOCK}"));
        if let (Some((c, _)), Some(key)) = (checkpoint, &key) {
            if let Some((saved, _)) = c.load(key, block.len()) {
                block.copy_from_slice(&saved);
                progress(block.len() as u64);
                continue;
            }
        }
        let first = b * CHECKPOINT_BLOCK;
        block.par_chunks_mut(CHUNK).enumerate().for_each_init(
            || (engine.scratch(), vec![0.0; scene.axes().len()]),
            |(scratch, config), (k, chunk)| {
                // A report of no work before the chunk's: where a cancelled run
                // (`ComputeOptions::cancel`) stops, before the work rather than after it, so
                // that the chunks rayon still runs after the first one stops cost nothing.
                progress(0);
                for (i, cell) in chunk.iter_mut().enumerate() {
                    scene.cell_config(first + k * CHUNK + i, config);
                    *cell = u8::from(engine.collides(config, scratch));
                }
                progress(chunk.len() as u64);
            },
        );
        if let (Some((c, _)), Some(key)) = (checkpoint, &key) {
            c.save(key, block, Work::default())?;
        }
    }
    Ok(occupancy)
}

/// The occupancy grid over all of `scene`'s axes as the OR of the pair factors, each
/// broadcast along the axes it does not depend on.
pub fn combine(scene: &Scene, factors: &[PairFactor]) -> Result<Vec<u8>> {
    let cells = check_grid_fits(scene)?;
    let factors: Vec<(&[usize], &[u8])> = factors
        .iter()
        .map(|f| (f.axes.as_slice(), f.cells.as_slice()))
        .collect();
    let occupancy = crate::cspace::combine_factors(&scene.shape(), &factors);
    debug_assert_eq!(occupancy.len(), cells);
    Ok(occupancy)
}
