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
//! [`compute()`] runs stages 3 to 5 in one call:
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
//! println!("{} of {} cells collide", cspace.meta().occupied_cells, cspace.occupancy().len());
//! cspace.write_npz("dt.npz".as_ref())?;
//! # Ok::<(), cspace::Error>(())
//! ```

#![warn(missing_docs)]

mod checkpoint;
/// The `cspace` command line, behind the `cli` feature: the binary's `main` and the Python
/// package's `cspace` console script both run it. Not part of the library's API.
#[cfg(feature = "cli")]
#[doc(hidden)]
pub mod cli;
pub mod collision;
pub mod compute;
pub mod coordinate;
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

pub use collision::{query, Engine, Method};
pub use compute::{compute, work, ComputeOptions, MAX_THREADS};
pub use error::{Error, Result, Setting};
