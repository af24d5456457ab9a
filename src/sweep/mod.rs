//! Sweep: the paper's Algorithm 1 for any number of axes. Every cell of the grid is handed to
//! a collision engine; cells are independent, so the work is split over threads, and the
//! result is the same bytes whatever the thread count.

use crate::collision::CollisionEngine;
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

/// Fills the occupancy grid (1 = collision) in C order over the task's axes.
///
/// `threads` limits the worker threads (all cores when `None`); `progress` is told how many
/// cells were finished, chunk by chunk.
pub fn sweep<E: CollisionEngine>(
    scene: &Scene,
    engine: &E,
    threads: Option<usize>,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Vec<u8>> {
    let cells = check_grid_fits(scene)?;
    let mut occupancy = vec![0u8; cells];
    let run = |occupancy: &mut [u8]| {
        occupancy.par_chunks_mut(CHUNK).enumerate().for_each_init(
            || (engine.scratch(), vec![0.0; scene.axes.len()]),
            |(scratch, config), (k, chunk)| {
                for (i, cell) in chunk.iter_mut().enumerate() {
                    scene.cell_config(k * CHUNK + i, config);
                    *cell = u8::from(engine.collides(config, scratch));
                }
                progress(chunk.len() as u64);
            },
        )
    };
    match threads {
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .expect("a thread pool can be built")
            .install(|| run(&mut occupancy)),
        None => run(&mut occupancy),
    }
    Ok(occupancy)
}
