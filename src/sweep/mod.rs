//! Sweep: the grid and how it is filled. [`sweep`] is the paper's Algorithm 1 for any number
//! of axes: every cell handed to a collision engine. [`combine`] builds the same grid from
//! per-pair factors. Cells are independent, so the work is split over threads, and the
//! result is the same bytes whatever the thread count.

use crate::collision::{CollisionEngine, PairFactor};
use crate::scene::Scene;
use crate::{Error, Result};
use rayon::prelude::*;

/// Cells handed to a thread at a time: large enough to amortise scheduling, small enough to
/// keep the progress bar moving.
const CHUNK: usize = 64;

/// Bytes the machine can give us now, from `/proc/meminfo` where there is one.
fn available_memory() -> Option<u64> {
    let info = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = info.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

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

/// Fills the occupancy grid (1 = collision) in C order over the task's axes, cell by cell,
/// on the current rayon thread pool. `progress` is told how many cells were finished, chunk
/// by chunk.
pub fn sweep<E: CollisionEngine>(
    scene: &Scene,
    engine: &E,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Vec<u8>> {
    let cells = check_grid_fits(scene)?;
    let mut occupancy = vec![0u8; cells];
    occupancy.par_chunks_mut(CHUNK).enumerate().for_each_init(
        || (engine.scratch(), vec![0.0; scene.axes.len()]),
        |(scratch, config), (k, chunk)| {
            for (i, cell) in chunk.iter_mut().enumerate() {
                scene.cell_config(k * CHUNK + i, config);
                *cell = u8::from(engine.collides(config, scratch));
            }
            progress(chunk.len() as u64);
        },
    );
    Ok(occupancy)
}

/// The occupancy grid over all of `scene`'s axes as the OR of the pair factors, each
/// broadcast along the axes it does not depend on.
pub fn combine(scene: &Scene, factors: &[PairFactor]) -> Result<Vec<u8>> {
    let cells = check_grid_fits(scene)?;
    let shape = scene.shape();
    let n = shape.len();
    // Factors over the same axes are merged first: fewer passes over the big grid.
    let mut groups: Vec<(Vec<usize>, Vec<u8>)> = Vec::new();
    for f in factors {
        match groups.iter_mut().find(|(axes, _)| *axes == f.axes) {
            Some((_, cells)) => cells.iter_mut().zip(&f.cells).for_each(|(c, v)| *c |= v),
            None => groups.push((f.axes.clone(), f.cells.clone())),
        }
    }
    let strides: Vec<Vec<usize>> = groups
        .iter()
        .map(|(axes, _)| {
            let mut stride = vec![0; n];
            let mut s = 1;
            for &k in axes.iter().rev() {
                stride[k] = s;
                s *= shape[k];
            }
            stride
        })
        .collect();
    let row = shape[n - 1];
    let mut occupancy = vec![0u8; cells];
    occupancy
        .par_chunks_mut(row)
        .enumerate()
        .for_each(|(r, out)| {
            let mut index = vec![0; n - 1];
            let mut rest = r;
            for k in (0..n - 1).rev() {
                index[k] = rest % shape[k];
                rest /= shape[k];
            }
            for ((_, cells), stride) in groups.iter().zip(&strides) {
                let base: usize = index.iter().zip(stride).map(|(i, s)| i * s).sum();
                if stride[n - 1] == 1 {
                    // The factor runs along the last axis too: its row is contiguous.
                    for (o, v) in out.iter_mut().zip(&cells[base..base + row]) {
                        *o |= v;
                    }
                } else if cells[base] == 1 {
                    out.fill(1);
                }
            }
        });
    Ok(occupancy)
}
