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
//!    [`collision::ReferenceEngine`] is the paper's Algorithm 2.
//! 4. [`sweep`] runs an engine over every cell of the grid (Algorithm 1), in parallel.
//! 5. [`cspace`] holds the result, a [`cspace::CSpace`], and writes `.npz` / `.npy`.
//!
//! [`compute`] runs stages 3 to 5 in one call:
//!
//! ```no_run
//! use cspace::{collision::Variant, scene::{LoadOptions, Scene}};
//! let scene = Scene::load("task.toml".as_ref(), &LoadOptions::default())?;
//! let cspace = cspace::compute(&scene, Variant::Corrected, None, &|_cells_done| {})?;
//! println!("{} of {} cells collide", cspace.meta.occupied_cells, cspace.occupancy.len());
//! cspace.write_npz("dt.npz".as_ref())?;
//! # Ok::<(), cspace::Error>(())
//! ```

#![warn(missing_docs)]

pub mod collision;
pub mod cspace;
mod error;
pub mod geometry;
pub mod kinematics;
pub mod scene;
pub mod sweep;
#[cfg(test)]
mod testutil;

pub use error::{Error, Result};

use collision::{CollisionEngine, ReferenceEngine, Variant};
use cspace::{BodyMeta, CSpace, Meta, FORMAT_VERSION};
use scene::Scene;

/// Computes the C-space of `scene` with the reference engine and records how it was made.
///
/// `threads` limits the worker threads (all cores when `None`); `progress` is told how many
/// cells were finished, chunk by chunk.
pub fn compute(
    scene: &Scene,
    variant: Variant,
    threads: Option<usize>,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<CSpace> {
    let engine = ReferenceEngine::new(scene, variant);
    let started = std::time::Instant::now();
    let occupancy = sweep::sweep(scene, &engine, threads, progress)?;
    let compute_seconds = started.elapsed().as_secs_f64();
    let name = |i: usize| scene.bodies[i].name.clone();
    let meta = Meta {
        format: FORMAT_VERSION,
        cspace_version: env!("CARGO_PKG_VERSION").into(),
        task: scene.task_path.display().to_string(),
        robot: scene.robot_name.clone(),
        axes: scene.axes.clone(),
        safe_distance: scene.safe_distance,
        point_spacing: scene.point_spacing,
        sampling: scene.sampling.name().into(),
        method: "point-cloud".into(),
        engine: engine.name().into(),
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
        occupied_cells: occupancy.iter().filter(|&&c| c == 1).count() as u64,
        compute_seconds,
    };
    Ok(CSpace { meta, occupancy })
}
